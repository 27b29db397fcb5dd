#!/usr/bin/python3
"""Figures of `assistopt sweep` (the reach/avoid trade-off) from its tradeoff.json.

Usage: plots/tradeoff.py RESULTS_DIR
  reads  RESULTS_DIR/tradeoff.json      (methods[].points[].validation, methods[].selected.test,
                                         paper)
  writes RESULTS_DIR/tradeoff.png       avoid against reach on the test seeds: the Pareto front
                                        of the selected points (one per method), the other
                                        selected points, the paper's four points
         RESULTS_DIR/tradeoff_grid.png  reach-and-avoid of every grid point on the validation
                                        seeds, one row per method, with the selected point's
                                        test value
Bad or missing input: a message naming the file and field; exit status 1.
"""
import os

import figure_io
from figure_io import InputError, plt
from matplotlib.lines import Line2D
from matplotlib.ticker import PercentFormatter


PAPER = [("no_bp", "No BP", "s"), ("bp_u", "BP u", "^"), ("bp_p", "BP p", "v"),
         ("bp_up", "BP u and p", "D")]
GOAL = 0.9  # reach-and-avoid the sweep aims for (the paper's BP u and p avoids 90%)


def metrics(path, m, *keys):
    """reach, avoid, reach-and-avoid and their intervals of one evaluation."""
    out = {}
    for name in ("reach_goal", "avoid_obstacle", "reach_and_avoid"):
        out[name] = figure_io.rate(path, m, *keys, name)
        ci = figure_io.field(path, m, *keys, name + "_ci95", kind=list)
        if len(ci) != 2:
            raise InputError(f"{path}: field {'.'.join(map(str, keys))}.{name}_ci95 has "
                             f"{len(ci)} values, not 2")
        out[name + "_ci95"] = [figure_io.rate(path, m, *keys, name + "_ci95", k)
                               for k in (0, 1)]
    return out


def load(directory):
    path = os.path.join(directory, "tradeoff.json")
    j = figure_io.read_json(path)
    methods = []
    for i, _ in enumerate(figure_io.field(path, j, "methods", kind=list)):
        label = figure_io.field(path, j, "methods", i, "label", kind=str)
        points = []
        for k, p in enumerate(figure_io.field(path, j, "methods", i, "points", kind=list)):
            if isinstance(p, dict) and isinstance(p.get("validation"), dict):
                points.append(dict(index=figure_io.field(path, j, "methods", i, "points", k,
                                                         "index", kind=int),
                                   **metrics(path, j, "methods", i, "points", k, "validation")))
        selected = None
        s = j["methods"][i].get("selected")
        if isinstance(s, dict) and "test" in s:
            selected = dict(index=figure_io.field(path, j, "methods", i, "selected", "index",
                                                  kind=int),
                            validation=metrics(path, j, "methods", i, "selected", "validation"),
                            **metrics(path, j, "methods", i, "selected", "test"))
        methods.append(dict(label=label, points=points, selected=selected))
    paper = {key: (figure_io.field(path, j, "paper", key, "reach_goal"),
                   figure_io.field(path, j, "paper", key, "avoid_obstacle"))
             for key, _, _ in PAPER}
    if not any(m["selected"] for m in methods):
        raise InputError(f"{path}: no method has a selected point with a test evaluation "
                         "(field methods[].selected.test)")
    return methods, paper


def error_bar(m, name):
    """The 95% interval as distances below and above (>= 0: a Wilson bound at 1 can round
    to just under it)."""
    low, high = m[name + "_ci95"]
    return [[max(0.0, m[name] - low)], [max(0.0, high - m[name])]]


def pareto_front(points):
    """Indices of the points no other point beats in both reach and avoid."""
    front = []
    for i, (r, a) in enumerate(points):
        if not any((r2 >= r and a2 >= a) and (r2 > r or a2 > a) for r2, a2 in points):
            front.append(i)
    return sorted(front, key=lambda i: (points[i][0], -points[i][1]))


def tradeoff(directory, methods, paper):
    chosen = [m for m in methods if m["selected"]]
    xy = [(m["selected"]["reach_goal"], m["selected"]["avoid_obstacle"]) for m in chosen]
    front = pareto_front(xy)
    fig, ax = plt.subplots(figsize=(6.0, 5.0))
    # Reach-and-avoid >= reach + avoid - 1 (equal where reach = 1): iso-lines of that bound.
    for c in (0.5, 0.7, 0.9):
        ax.plot([c, 1.0], [1.0, c], color="#bbbbbb", lw=0.8, ls=":", zorder=0)
    others = [i for i in range(len(chosen)) if i not in front]
    if others:
        ax.scatter([xy[i][0] for i in others], [xy[i][1] for i in others], s=22,
                   color="#b0b0b0", zorder=2)
    fx, fy = zip(*[xy[i] for i in front])
    ax.step(fx, fy, where="pre", color="#444444", lw=1, ls="--",
            zorder=1)
    handles = []
    cmap = plt.get_cmap("tab10" if len(front) <= 10 else "tab20")
    for n, i in enumerate(front):
        s = chosen[i]["selected"]
        colour = cmap(n % cmap.N)
        ax.errorbar(s["reach_goal"], s["avoid_obstacle"], xerr=error_bar(s, "reach_goal"),
                    yerr=error_bar(s, "avoid_obstacle"),
                    fmt="o", ms=7, color=colour, ecolor=colour, elinewidth=0.8, capsize=2,
                    zorder=4)
        handles.append(Line2D([], [], ls="none", marker="o", ms=7, color=colour,
                              label=f"{chosen[i]['label']}: reach {s['reach_goal']:.0%}, "
                                    f"avoid {s['avoid_obstacle']:.0%}, both "
                                    f"{s['reach_and_avoid']:.0%}"))
    if others:
        handles.append(Line2D([], [], ls="none", marker="o", ms=5, color="#b0b0b0",
                              label=f"the other {len(others)} methods' selected points "
                                    "(dominated)"))
    handles.append(Line2D([], [], color="#444444", lw=1, ls="--", label="Pareto front"))
    for key, name, marker in PAPER:
        r, a = paper[key]
        ax.plot(r, a, marker=marker, ms=8, mfc="white", mec="black", mew=1.5, ls="none",
                zorder=5)
        handles.append(Line2D([], [], ls="none", marker=marker, ms=8, mfc="white", mec="black",
                              mew=1.5, label=f"paper {name}: reach {r:.0%}, avoid {a:.0%}"))
    handles.append(Line2D([], [], color="#bbbbbb", lw=0.8, ls=":",
                          label="reach + avoid - 1 = 50, 70, 90%\n(a lower bound of "
                                "reach-and-avoid)"))
    ax.xaxis.set_major_formatter(PercentFormatter(1.0, decimals=0))
    ax.yaxis.set_major_formatter(PercentFormatter(1.0, decimals=0))
    xs = [x for x, _ in xy] + [r for r, _ in paper.values()]
    ys = [y for _, y in xy] + [a for _, a in paper.values()]
    ax.set_xlim(min(xs) - 0.03, 1.01)
    ax.set_ylim(min(ys) - 0.03, 1.01)
    ax.set_xlabel("reach goal (test seeds)")
    ax.set_ylabel("avoid obstacle (test seeds)")
    ax.set_title("Each method's selected point on the test seeds (95% intervals on the front)",
                 fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False,
              fontsize=8)
    figure_io.save(fig, directory, "tradeoff.png")  # the saved box grows to hold the legend


def grid(directory, methods):
    rows = [m for m in methods if m["points"]]
    fig, ax = plt.subplots(figsize=(5.5, 0.3 * len(rows) + 1.2))
    for y, m in enumerate(rows):
        ax.scatter([p["reach_and_avoid"] for p in m["points"]], [y] * len(m["points"]), s=14,
                   color="C0", alpha=0.6, lw=0, zorder=2)
        s = m["selected"]
        if s:
            ax.plot(s["validation"]["reach_and_avoid"], y, "o", ms=8, mfc="none", mec="C0",
                    mew=1.2, zorder=3)
            ax.plot(s["reach_and_avoid"], y, "D", ms=6, color="C3", zorder=4)
    ax.axvline(GOAL, color="#666666", ls="--", lw=1, zorder=1)
    ax.set_yticks(range(len(rows)))
    ax.set_yticklabels([f"{m['label']} ({len(m['points'])})" for m in rows], fontsize=8)
    ax.set_ylim(len(rows) - 0.5, -0.5)  # file order, top to bottom
    ax.set_xlim(0, 1)
    ax.xaxis.set_major_formatter(PercentFormatter(1.0, decimals=0))
    ax.set_xlabel("reach and avoid")
    ax.set_title("Every grid point (number of points in brackets)", fontsize=10)
    ax.grid(True, axis="x", alpha=0.3)
    handles = [Line2D([], [], ls="none", marker="o", ms=5, color="C0", alpha=0.6,
                      label="grid point, validation seeds"),
               Line2D([], [], ls="none", marker="o", ms=8, mfc="none", mec="C0", mew=1.2,
                      label="selected point, validation seeds"),
               Line2D([], [], ls="none", marker="D", ms=6, color="C3",
                      label="selected point, test seeds"),
               Line2D([], [], color="#666666", ls="--", lw=1, label=f"goal {GOAL:.0%}")]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False,
              fontsize=8)
    figure_io.save(fig, directory, "tradeoff_grid.png")


def main(directory):
    methods, paper = load(directory)
    tradeoff(directory, methods, paper)
    grid(directory, methods)


if __name__ == "__main__":
    figure_io.run(main, __doc__)
