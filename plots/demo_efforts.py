#!/usr/bin/python3
"""The efforts figure of `assistopt robot demo` from the episode it wrote.

Usage: plots/demo_efforts.py DEMO_DIR
  reads  DEMO_DIR/metrics.json            (phase, object, seed: the title)
         DEMO_DIR/dataset/manifest.json   (the layout's s_robot columns and p, the episode's
                                          file and its period, 0.5 s when absent)
         DEMO_DIR/dataset/<episode file>  (one row per period)
  writes DEMO_DIR/efforts.png             the 14 joint efforts over time, right arm and left
                                          arm, the steps with p = 1 (the person pushes) shaded
Bad or missing input: a message naming the file, line, column or field; exit status 1.
"""
import os

import figure_io
from figure_io import InputError, plt
from matplotlib.lines import Line2D
from matplotlib.patches import Patch


PUSH = "#f4a3a3"


def main(directory):
    meta_path = os.path.join(directory, "metrics.json")
    meta = figure_io.read_json(meta_path)
    title = (f"{figure_io.field(meta_path, meta, 'phase', kind=str)}, "
             f"{figure_io.field(meta_path, meta, 'object', kind=str)}, "
             f"seed {figure_io.field(meta_path, meta, 'seed', kind=int)}")
    manifest_path = os.path.join(directory, "dataset", "manifest.json")
    manifest = figure_io.read_json(manifest_path)
    efforts = figure_io.field(manifest_path, manifest, "layout", "s_robot", kind=list)
    if len(efforts) != 14 or not all(isinstance(e, str) for e in efforts):
        raise InputError(f"{manifest_path}: field layout.s_robot has {len(efforts)} entries, "
                         "not the 14 effort column names")
    p_column = figure_io.field(manifest_path, manifest, "layout", "p", kind=str)
    name = figure_io.field(manifest_path, manifest, "episodes", 0, "file", kind=str)
    extra = manifest["episodes"][0].get("extra", {})
    try:
        period = float(extra.get("period", 0.5))
    except (TypeError, ValueError):
        period = float("nan")
    if not period > 0:
        raise InputError(f"{manifest_path}: field episodes.0.extra.period = "
                         f"{extra.get('period')!r} is not a period > 0 s")
    path = os.path.join(directory, "dataset", name)
    rows = figure_io.read_csv(path, efforts + [p_column])
    # Row t is recorded at the end of its period: ((t - 1) period, t period].
    time = [(t + 1) * period for t in range(len(rows))]
    pushed = [figure_io.number(path, r, p_column) > 0.5 for r in rows]
    fig, axes = plt.subplots(2, 1, figsize=(8.5, 5.6), sharex=True)
    for arm, (ax, side) in enumerate(zip(axes, ("right", "left"))):
        for t, push in enumerate(pushed):
            if push:
                ax.axvspan(t * period, (t + 1) * period, color=PUSH, alpha=0.6, lw=0, zorder=0)
        for j in range(7):
            column = efforts[7 * arm + j]
            ax.plot(time, [figure_io.number(path, r, column) for r in rows], color=f"C{j}",
                    lw=1.2, zorder=2)
        ax.set_ylabel(f"{side} arm effort (N m)")
        ax.grid(True, alpha=0.3)
        handles = [Line2D([], [], color=f"C{j}", lw=1.5,
                          label=efforts[7 * arm + j].removeprefix("tau_"))
                   for j in range(7)]
        handles.append(Patch(color=PUSH, alpha=0.6, label="p = 1: the person pushes"))
        ax.legend(handles=handles, loc="center left", bbox_to_anchor=(1.01, 0.5),
                  frameon=False, fontsize=8)
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(f"joint efforts: {title}", fontsize=10)
    figure_io.save(fig, directory, "efforts.png")


if __name__ == "__main__":
    figure_io.run(main, __doc__)
