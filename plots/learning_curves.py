#!/usr/bin/python3
"""Learning curves of `assistopt robot prepare` from its learning_curves.csv.

Usage: plots/learning_curves.py RESULTS_DIR   (reads RESULTS_DIR/learning_curves.csv,
writes RESULTS_DIR/learning_curves.png). One panel per phase, one line pair per
training seed (solid: training loss, dashed: validation loss).
"""
import csv
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(results_dir):
    path = os.path.join(results_dir, "learning_curves.csv")
    rows = list(csv.DictReader(open(path, newline="")))
    if not rows:
        sys.exit(f"{path}: no rows")
    phases = sorted({r["phase"] for r in rows}, key=lambda p: ["rinse", "scrub"].index(p)
                    if p in ("rinse", "scrub") else 9)
    fig, axes = plt.subplots(1, len(phases), figsize=(5.5 * len(phases), 3.8), squeeze=False)
    for ax, phase in zip(axes[0], phases):
        seeds = sorted({int(r["seed"]) for r in rows if r["phase"] == phase})
        for i, seed in enumerate(seeds):
            sel = [r for r in rows if r["phase"] == phase and int(r["seed"]) == seed]
            epochs = [int(r["epoch"]) for r in sel]
            colour = f"C{i}"
            ax.plot(epochs, [float(r["train_loss"]) for r in sel], color=colour,
                    label=f"seed {seed} train")
            ax.plot(epochs, [float(r["validation_loss"]) for r in sel], color=colour,
                    linestyle="--", label=f"seed {seed} validation")
        ax.set_yscale("log")
        ax.set_xlabel("epoch")
        ax.set_ylabel("loss (a_s MSE s + a_u MSE u + a_p BCE p)")
        ax.set_title(f"{phase} model")
        ax.grid(True, alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False)
    fig.tight_layout()
    out = os.path.join(results_dir, "learning_curves.png")
    fd, tmp = tempfile.mkstemp(prefix=".learning_curves.", suffix=".png", dir=results_dir)
    os.close(fd)
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    os.replace(tmp, out)  # atomic: a reader never sees half a PNG
    print(f"wrote {out}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
