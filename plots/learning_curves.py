#!/usr/bin/python3
"""Learning curves of `assistopt robot prepare` from its learning_curves.csv.

Usage: plots/learning_curves.py RESULTS_DIR   (reads RESULTS_DIR/learning_curves.csv,
writes RESULTS_DIR/learning_curves.png). One panel per phase, one line pair per
training seed (solid: training loss, dashed: validation loss).
Bad or missing input: a message naming the file, line and column; exit status 1.
"""
import os

import figure_io
from figure_io import plt
from matplotlib.lines import Line2D


COLUMNS = ["phase", "seed", "epoch", "train_loss", "validation_loss"]


def main(results_dir):
    path = os.path.join(results_dir, "learning_curves.csv")
    rows = figure_io.read_csv(path, COLUMNS)
    curves = {}
    for r in rows:
        c = curves.setdefault((r["phase"], int(figure_io.number(path, r, "seed"))),
                              dict(epoch=[], train=[], validation=[]))
        c["epoch"].append(figure_io.number(path, r, "epoch"))
        c["train"].append(figure_io.number(path, r, "train_loss"))
        c["validation"].append(figure_io.number(path, r, "validation_loss"))
    order = {"rinse": 0, "scrub": 1}
    phases = sorted({p for p, _ in curves}, key=lambda p: (order.get(p, 9), p))
    seeds = sorted({s for _, s in curves})
    fig, axes = plt.subplots(1, len(phases), figsize=(5.5 * len(phases), 3.8), squeeze=False)
    for ax, phase in zip(axes[0], phases):
        for (p, seed), c in curves.items():
            if p != phase:
                continue
            colour = f"C{seeds.index(seed) % 10}"
            ax.plot(c["epoch"], c["train"], color=colour)
            ax.plot(c["epoch"], c["validation"], color=colour, linestyle="--")
        figure_io.log_y(ax)
        ax.set_xlabel("epoch")
        ax.set_ylabel("loss (a_s MSE s + a_u MSE u + a_p BCE p)")
        ax.set_title(f"{phase} model")
        ax.grid(True, alpha=0.3)
    handles = [Line2D([], [], color=f"C{i % 10}", label=f"training seed {s}")
               for i, s in enumerate(seeds)]
    handles += [Line2D([], [], color="black", label="training loss"),
                Line2D([], [], color="black", linestyle="--", label="validation loss")]
    fig.legend(handles=handles, loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False)
    fig.tight_layout()
    figure_io.save(fig, results_dir, "learning_curves.png")


if __name__ == "__main__":
    figure_io.run(main, __doc__)
