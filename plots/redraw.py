#!/usr/bin/python3
"""Re-draws every figure of a results folder from the data in it.

Usage: plots/redraw.py [-r] RESULTS_DIR
  -r, --recursive  also every folder below RESULTS_DIR (models, datasets and traces skipped)

A folder's kind is recognised by the files in it, and each kind's script runs on it (a
folder can be of two kinds: results/toy2d holds a reproduction and a sweep):
  path_planning.json                 assistopt toy2d reproduce  plots/toy2d_figures.py
  tradeoff.json                      assistopt sweep            plots/tradeoff.py
  labelling.json, learning_curves.csv  assistopt robot prepare  plots/learning_curves.py
  washing.json                       assistopt robot ablation   plots/washing_figures.py
  metrics.json, dataset/manifest.json  assistopt robot demo     plots/demo_efforts.py
A recognised folder that lacks the data its figures are drawn from (written by the command
since issue 12 item 7, or not kept: robot traces/ are not committed) is reported and
skipped. Exit status: 0 when every script that ran succeeded, 1 when one failed or nothing
was recognised.
"""
import argparse
import glob
import importlib.util
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SKIP = {"models", "datasets", "dataset", "traces", "episodes", "uncorrected", "taught",
        "other_person"}

# (kind, files that identify it, files or globs the figures are drawn from, script)
KINDS = [
    ("toy2d reproduce", ["path_planning.json"], ["figure_episodes.csv", "learning_curve.csv"],
     "toy2d_figures.py"),
    ("sweep", ["tradeoff.json"], [], "tradeoff.py"),
    ("robot prepare", ["labelling.json", "learning_curves.csv"], [], "learning_curves.py"),
    ("robot ablation", ["washing.json"], ["traces/*.csv"], "washing_figures.py"),
    ("robot demo", ["metrics.json", "dataset/manifest.json"], [], "demo_efforts.py"),
]


def folders(root, recursive):
    yield root
    if recursive:
        for directory, subdirs, _ in os.walk(root):
            subdirs[:] = sorted(d for d in subdirs if d not in SKIP and not d.startswith("."))
            for d in subdirs:
                yield os.path.join(directory, d)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[1],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-r", "--recursive", action="store_true")
    parser.add_argument("results_dir")
    args = parser.parse_args()
    if importlib.util.find_spec("matplotlib") is None:  # every script needs it
        sys.exit(f"redraw.py: error: {sys.executable} has no matplotlib (Debian: apt-get install "
                 "python3-matplotlib; scripts/setup.sh installs it)")
    if not os.path.isdir(args.results_dir):
        sys.exit(f"redraw.py: error: {args.results_dir}: not a folder")
    ran = failed = skipped = 0
    for directory in folders(args.results_dir, args.recursive):
        for kind, marks, data, script in KINDS:
            if not all(os.path.exists(os.path.join(directory, m)) for m in marks):
                continue
            missing = [d for d in data if not glob.glob(os.path.join(directory, d))]
            if missing:
                print(f"skipped {directory} ({kind}): no {', '.join(missing)} to draw from "
                      "(re-run the command to write it)")
                skipped += 1
                continue
            result = subprocess.run([sys.executable, os.path.join(HERE, script), directory])
            ran += 1
            if result.returncode != 0:
                print(f"FAILED: plots/{script} {directory} (exit status {result.returncode})",
                      file=sys.stderr)
                failed += 1
    if ran + skipped == 0:
        print(f"redraw.py: error: {args.results_dir}: no results folder recognised"
              f"{'' if args.recursive else ' (-r looks in the folders below)'}; it looks for "
              + "; ".join(" + ".join(marks) for _, marks, _, _ in KINDS), file=sys.stderr)
        return 1
    print(f"redraw.py: {ran} script(s) ran, {failed} failed, {skipped} folder(s) skipped")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
