#!/usr/bin/python3
"""Figures of `assistopt robot ablation` (paper figs. 16-19 and 22) from its traces/.

Usage: plots/washing_figures.py ABLATION_DIR   (reads ABLATION_DIR/traces/*.csv, writes
ABLATION_DIR/fig16_p_pred.png, fig17_u_error.png, fig18_s_error.png, fig19_efforts.png and
fig22_abort.png). The figure episodes are the first test object and scene seed of each
phase, one per condition (traces/<phase>_<object>_s<seed>_t<k>_<condition>_<solver>.csv);
fig22 is the first episode of the run that aborted (p_pred >= the threshold, the dish
placed, the robot back at its start, the phase started over).
Bad or missing input: a message naming the file, line and column; exit status 1.
"""
import glob
import os
import re

import figure_io
from figure_io import InputError, plt

CONDITIONS = ["no_bp", "bp_without_p", "bp_without_u", "bp_without_s", "full_bp"]
NAME = re.compile(r"^(rinse|scrub)_(.+)_s(\d+)_t(\d+)_(no_bp|bp_without_p|bp_without_u|"
                  r"bp_without_s|full_bp)_(.+)\.csv$")


COLUMNS = ["attempt", "step", "time", "p_pred", "p_true", "u_error", "s_obj_error", "aborted"] + [
    f"effort{j}" for j in range(14)]


def load(path):
    rows = figure_io.read_csv(path, COLUMNS)
    return [{k: figure_io.number(path, r, k) for k in COLUMNS} for r in rows]


def legend_outside(ax, **kwargs):
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, **kwargs)


def main(directory):
    traces = {}
    for path in sorted(glob.glob(os.path.join(directory, "traces", "*.csv"))):
        m = NAME.match(os.path.basename(path))
        if m:
            phase, obj, seed, train, condition, solver = m.groups()
            traces.setdefault(phase, []).append(
                dict(object=obj, seed=int(seed), condition=condition, solver=solver,
                     rows=load(path)))
    if not traces:
        raise InputError(f"{os.path.join(directory, 'traces')}: no trace "
                         "(<phase>_<object>_s<seed>_t<k>_<condition>_<solver>.csv)")
    phases = [p for p in ("rinse", "scrub") if p in traces]
    # The figure episodes: per phase the first object/seed, the default solver (nsgd).
    figure = {}
    for phase in phases:
        first = min(traces[phase], key=lambda t: (t["seed"], t["object"]))
        figure[phase] = {t["condition"]: t for t in traces[phase]
                         if t["object"] == first["object"] and t["seed"] == first["seed"]
                         and t["solver"] == "nsgd"} or {first["condition"]: first}
    for key, ylabel, name in [("p_pred", "predicted assistance p_pred", "fig16_p_pred.png"),
                              ("u_error", "|u - u_ref| (rad, optimised arm)", "fig17_u_error.png"),
                              ("s_obj_error", "|s_obj - s_obj^ref| (box)", "fig18_s_error.png")]:
        fig, axes = plt.subplots(1, len(phases), figsize=(6 * len(phases), 3.6), squeeze=False)
        for ax, phase in zip(axes[0], phases):
            for i, condition in enumerate(CONDITIONS):
                t = figure[phase].get(condition)
                if not t:
                    continue
                rows = [r for r in t["rows"] if r["attempt"] == 0]
                ax.plot([r["step"] / 2 for r in rows], [r[key] for r in rows], color=f"C{i}",
                        label=condition)
            full = figure[phase].get("full_bp")
            if full and key == "p_pred":
                for r in full["rows"]:
                    if r["attempt"] == 0 and r["p_true"] > 0.5:
                        ax.axvspan(r["step"] / 2, r["step"] / 2 + 0.5, color="grey", alpha=0.2,
                                   lw=0)
            ax.set_xlabel("time (s)")
            ax.set_ylabel(ylabel)
            first = next(iter(figure[phase].values()))
            ax.set_title(f"{phase}, {first['object']}, seed {first['seed']}")
            ax.grid(True, alpha=0.3)
        legend_outside(axes[0][-1], fontsize=8)
        if key == "p_pred":
            fig.text(0.01, -0.04, "grey: steps the person pushed during the full-BP episode",
                     fontsize=8)
        fig.tight_layout()
        figure_io.save(fig, directory, name)
    # Fig 19: efforts of both arms, full BP.
    fig, axes = plt.subplots(2, len(phases), figsize=(6 * len(phases), 6), squeeze=False)
    for col, phase in enumerate(phases):
        t = figure[phase].get("full_bp")
        if not t:
            continue
        rows = [r for r in t["rows"] if r["attempt"] == 0]
        for row, (arm, offset) in enumerate([("right", 0), ("left", 7)]):
            ax = axes[row][col]
            for j in range(7):
                ax.plot([r["step"] / 2 for r in rows], [r[f"effort{offset + j}"] for r in rows],
                        lw=1, label=f"joint {j}")
            ax.set_title(f"{phase}, full BP: {arm} arm efforts")
            ax.set_xlabel("time (s)")
            ax.set_ylabel("N m")
            ax.grid(True, alpha=0.3)
    legend_outside(axes[0][-1], fontsize=7)
    fig.tight_layout()
    figure_io.save(fig, directory, "fig19_efforts.png")
    # Fig 22: an aborted episode's p_pred over its attempts.
    aborted = [t for phase in phases for t in traces[phase]
               if any(r["aborted"] > 0 for r in t["rows"])]
    if aborted:
        t = aborted[0]
        fig, ax = plt.subplots(figsize=(7, 3.4))
        for attempt in sorted({int(r["attempt"]) for r in t["rows"]}):
            rows = [r for r in t["rows"] if r["attempt"] == attempt]
            ax.plot([r["time"] for r in rows], [r["p_pred"] for r in rows], color=f"C{attempt}",
                    label=f"attempt {attempt + 1}")
            for r in rows:
                if r["aborted"] > 0:
                    ax.axvline(r["time"], color="red", ls="--", lw=1)
        ax.axhline(0.8, color="grey", ls=":", label="abort threshold")
        ax.set_xlabel("simulator time (s); gaps: place the dish, return, start over")
        ax.set_ylabel("p_pred")
        ax.set_title(f"abort and recovery: {t['object']} seed {t['seed']}, {t['condition']}, "
                     f"{t['solver']}")
        legend_outside(ax, fontsize=8)
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        figure_io.save(fig, directory, "fig22_abort.png")


if __name__ == "__main__":
    figure_io.run(main, __doc__)
