"""The scripts in plots/ on tiny fixtures this test writes: each draws non-empty PNGs (and
leaves no temporary file), redraw.py recognises each kind of results folder, and bad or
missing input ends with exit status 1 and a message naming the file (and the column, field
or value).

Usage: plots_test.py SOURCE_DIR CASE   (run by check_plots.sh, which skips without matplotlib)
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile

PNG = b"\x89PNG\r\n\x1a\n"


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def write_csv(path, header, rows):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def write_json(path, obj):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(obj, f)


def run(source, script, *args):
    r = subprocess.run([sys.executable, os.path.join(source, "plots", script), *args],
                       capture_output=True, text=True)
    return r.returncode, r.stdout + r.stderr


def expect_pngs(directory, names):
    for name in names:
        path = os.path.join(directory, name)
        check(os.path.isfile(path), f"{path} was not written")
        with open(path, "rb") as f:
            head = f.read(8)
        check(head == PNG, f"{path} is not a PNG")
        check(os.path.getsize(path) > 5000, f"{path} is only {os.path.getsize(path)} bytes")
    left = [n for n in os.listdir(directory) if n.startswith(".")]
    check(not left, f"temporary files left in {directory}: {left}")


def expect_error(source, script, directory, *needles):
    code, out = run(source, script, directory)
    check(code == 1, f"{script} {directory}: exit status {code}, not 1:\n{out}")
    for needle in needles:
        check(needle in out, f"{script} {directory}: the message does not name {needle!r}:\n{out}")
    check("Traceback" not in out, f"{script}: a traceback instead of a message:\n{out}")


# Fixtures: the smallest folders each command writes.

GAME = {"arena_size": 128.0, "start_x": 0.0, "start_y": 0.0, "goal_x": 128.0, "goal_y": 128.0,
        "goal_radius": 4.0, "agent_radius": 4.0, "obstacle_radius": 8.0}
EPISODE_HEADER = ["condition", "label", "seed", "outcome", "t", "agent_x", "agent_y",
                  "obstacle_x", "obstacle_y", "touching", "u_x", "u_y", "p", "p_pred"]


def toy2d_folder(d):
    write_json(os.path.join(d, "path_planning.json"), {"config": {"game": GAME}})
    rows = []
    for condition, label, touch in (("no_bp", "No BP", True), ("bp_up", "BP u and p", False)):
        for t in range(4):
            last = t == 3
            rows.append([condition, label, 1000000, "reached_touched" if touch else "success", t,
                         30 * t, 32 * t, 64, 60 + t, int(touch and t == 2),
                         "" if last else 30, "" if last else 32,
                         "" if last else int(t == 1), "" if last else 0.4 - 0.1 * t])
    write_csv(os.path.join(d, "figure_episodes.csv"), EPISODE_HEADER, rows)
    write_csv(os.path.join(d, "learning_curve.csv"),
              ["collection_first_seed", "training_seed", "epoch", "train_loss",
               "validation_loss"],
              [[first, seed, e, 2.0 / e, 2.2 / e] for first in (1, 10001) for seed in (1, 2)
               for e in (1, 2, 3)])


def metrics(reach, avoid):
    # At reach 1 the Wilson bound is written as 0.9999999999999998 (below the rate itself).
    # A Wilson interval stays inside [0, 1] (tradeoff.py refuses a bound outside it).
    top = min(reach + 0.05, 1.0) if reach < 1 else 0.9999999999999998
    both = avoid * reach
    return {"reach_goal": reach, "reach_goal_ci95": [max(reach - 0.05, 0.0), top],
            "avoid_obstacle": avoid,
            "avoid_obstacle_ci95": [max(avoid - 0.05, 0.0), min(avoid + 0.05, 1.0)],
            "reach_and_avoid": both,
            "reach_and_avoid_ci95": [max(both - 0.05, 0.0), min(both + 0.05, 1.0)]}


def sweep_folder(d):
    methods = []
    for i, (label, points) in enumerate([("No BP", [(1.0, 0.6)]),
                                         ("BP u+p, ratio", [(1.0, 0.5), (0.95, 0.9), (0.9, 0.8)]),
                                         ("cem", [(1.0, 0.7), (1.0, 0.72)])]):
        best = max(range(len(points)), key=lambda k: points[k][0] * points[k][1])
        methods.append({
            "label": label, "name": f"m{i}",
            "points": [{"index": k, "validation": metrics(*p)} for k, p in enumerate(points)],
            "selected": {"index": best, "validation": metrics(*points[best]),
                         "test": metrics(min(1.0, points[best][0] + 0.02 * i - 0.02),
                                         points[best][1] - 0.03)}})
    paper = {"no_bp": {"reach_goal": 0.88, "avoid_obstacle": 0.55},
             "bp_u": {"reach_goal": 1.0, "avoid_obstacle": 0.62},
             "bp_p": {"reach_goal": 0.76, "avoid_obstacle": 0.5},
             "bp_up": {"reach_goal": 0.98, "avoid_obstacle": 0.9}}
    write_json(os.path.join(d, "tradeoff.json"), {"methods": methods, "paper": paper})


JOINTS = ["shoulder_pan", "shoulder_lift", "upper_arm_roll", "elbow_flex", "forearm_roll",
          "wrist_flex", "wrist_roll"]
EFFORTS = [f"tau_{side}_{j}" for side in "rl" for j in JOINTS]


def demo_folder(d):
    write_json(os.path.join(d, "metrics.json"), {"phase": "scrub", "object": "rice_bowl",
                                                 "seed": 4})
    write_json(os.path.join(d, "dataset", "manifest.json"), {
        "layout": {"s_robot": EFFORTS, "p": "p"},
        "episodes": [{"file": "episode_0000.csv", "extra": {"period": "0.500000"}}]})
    write_csv(os.path.join(d, "dataset", "episode_0000.csv"), EFFORTS + ["q0", "p"],
              [[0.1 * j * (t % 3) for j in range(14)] + [0.0, int(t in (2, 3))]
               for t in range(8)])


def prepare_folder(d):
    write_json(os.path.join(d, "labelling.json"), {})
    write_csv(os.path.join(d, "learning_curves.csv"),
              ["phase", "seed", "epoch", "train_loss", "validation_loss"],
              [[phase, seed, e, 2.0 / e, 2.5 / e] for phase in ("rinse", "scrub")
               for seed in (1, 2) for e in (1, 2, 3)])


TRACE_HEADER = (["attempt", "step", "time", "p_pred", "p_true", "u_error", "s_obj_error",
                 "aborted"] + [f"effort{j}" for j in range(14)])


def ablation_folder(d):
    write_json(os.path.join(d, "washing.json"), {})
    for condition in ("no_bp", "full_bp"):
        rows = []
        for attempt in (0, 1) if condition == "full_bp" else (0,):
            for step in range(5):
                aborted = int(condition == "full_bp" and attempt == 0 and step == 4)
                rows.append([attempt, step, 10 * attempt + 0.5 * step, 0.2 * step, int(step == 2),
                             0.1, 0.01, aborted] + [0.1 * j for j in range(14)])
        write_csv(os.path.join(d, "traces", f"rinse_round_plate_s5001_t1_{condition}_nsgd.csv"),
                  TRACE_HEADER, rows)


# The cases.

def case_toy2d_figures(source, tmp):
    toy2d_folder(tmp)
    code, out = run(source, "toy2d_figures.py", tmp)
    check(code == 0, f"exit status {code}:\n{out}")
    expect_pngs(tmp, ["trajectories.png", "assistance.png", "learning_curve.png"])


def case_tradeoff(source, tmp):
    sweep_folder(tmp)
    code, out = run(source, "tradeoff.py", tmp)
    check(code == 0, f"exit status {code}:\n{out}")
    expect_pngs(tmp, ["tradeoff.png", "tradeoff_grid.png"])
    # The front of the selected test points: (0.93, 0.87) and (0.98, 0.69); No BP's
    # (0.98, 0.57) is dominated.
    sys.path.insert(0, os.path.join(source, "plots"))
    import tradeoff
    check(tradeoff.pareto_front([(0.98, 0.57), (0.93, 0.87), (0.98, 0.69)]) == [1, 2],
          "pareto_front")
    check(tradeoff.pareto_front([(1.0, 0.5), (1.0, 0.5)]) == [0, 1], "ties are both on the front")


def case_demo_efforts(source, tmp):
    demo_folder(tmp)
    code, out = run(source, "demo_efforts.py", tmp)
    check(code == 0, f"exit status {code}:\n{out}")
    expect_pngs(tmp, ["efforts.png"])


def case_learning_curves(source, tmp):
    prepare_folder(tmp)
    code, out = run(source, "learning_curves.py", tmp)
    check(code == 0, f"exit status {code}:\n{out}")
    expect_pngs(tmp, ["learning_curves.png"])


def case_washing_figures(source, tmp):
    ablation_folder(tmp)
    code, out = run(source, "washing_figures.py", tmp)
    check(code == 0, f"exit status {code}:\n{out}")
    expect_pngs(tmp, ["fig16_p_pred.png", "fig17_u_error.png", "fig18_s_error.png",
                      "fig19_efforts.png", "fig22_abort.png"])


def case_redraw(source, tmp):
    toy2d_folder(os.path.join(tmp, "toy2d"))
    sweep_folder(os.path.join(tmp, "toy2d"))  # a reproduction and a sweep in one folder
    demo_folder(os.path.join(tmp, "robot", "demo"))
    prepare_folder(os.path.join(tmp, "robot"))
    ablation_folder(os.path.join(tmp, "robot", "washing"))
    write_json(os.path.join(tmp, "old", "path_planning.json"), {"config": {"game": GAME}})
    code, out = run(source, "redraw.py", tmp)
    check(code == 1 and "no results folder recognised" in out, f"not recursive:\n{out}")
    code, out = run(source, "redraw.py", "-r", tmp)
    check(code == 0, f"exit status {code}:\n{out}")
    check("5 script(s) ran, 0 failed, 1 folder(s) skipped" in out, out)
    check(f"skipped {os.path.join(tmp, 'old')} (toy2d reproduce): no figure_episodes.csv" in out,
          out)
    expect_pngs(os.path.join(tmp, "toy2d"), ["trajectories.png", "assistance.png",
                                            "learning_curve.png", "tradeoff.png",
                                            "tradeoff_grid.png"])
    expect_pngs(os.path.join(tmp, "robot", "demo"), ["efforts.png"])
    expect_pngs(os.path.join(tmp, "robot"), ["learning_curves.png"])
    expect_pngs(os.path.join(tmp, "robot", "washing"), ["fig16_p_pred.png"])
    check(not os.path.exists(os.path.join(tmp, "robot", "demo", "dataset", "efforts.png")),
          "redraw went into dataset/")
    # A script that fails makes redraw fail.
    with open(os.path.join(tmp, "robot", "demo", "metrics.json"), "w") as f:
        f.write("{")
    code, out = run(source, "redraw.py", os.path.join(tmp, "robot", "demo"))
    check(code == 1 and "FAILED: plots/demo_efforts.py" in out, out)


def case_bad_input(source, tmp):
    def folder(name, make):
        d = os.path.join(tmp, name)
        make(d)
        return d

    # Missing files: the message names the file.
    d = folder("no_episodes", toy2d_folder)
    os.remove(os.path.join(d, "figure_episodes.csv"))
    expect_error(source, "toy2d_figures.py", d, os.path.join(d, "figure_episodes.csv"),
                 "cannot read")
    d = folder("no_json", sweep_folder)
    os.remove(os.path.join(d, "tradeoff.json"))
    expect_error(source, "tradeoff.py", d, os.path.join(d, "tradeoff.json"))
    d = folder("no_episode_file", demo_folder)
    os.remove(os.path.join(d, "dataset", "episode_0000.csv"))
    expect_error(source, "demo_efforts.py", d, os.path.join(d, "dataset", "episode_0000.csv"))
    d = os.path.join(tmp, "empty")
    os.makedirs(d)
    expect_error(source, "learning_curves.py", d, os.path.join(d, "learning_curves.csv"))
    expect_error(source, "washing_figures.py", d, os.path.join(d, "traces"), "no trace")
    expect_error(source, "toy2d_figures.py", os.path.join(tmp, "absent"),
                 os.path.join(tmp, "absent"), "not a folder")
    # A value that is not a number: the file, the line, the column and the value.
    d = folder("bad_value", toy2d_folder)
    path = os.path.join(d, "figure_episodes.csv")
    text = open(path).read().splitlines()
    text[2] = text[2].replace(",32,", ",abc,", 1)
    open(path, "w").write("\n".join(text) + "\n")
    expect_error(source, "toy2d_figures.py", d, f"{path}:3", "agent_y", "'abc'")
    d = folder("bad_loss", prepare_folder)
    path = os.path.join(d, "learning_curves.csv")
    open(path, "a").write("rinse,1,4,nan,0.5\n")
    expect_error(source, "learning_curves.py", d, path, "train_loss", "'nan'")
    # A missing column: the file and the column.
    d = folder("no_column", demo_folder)
    path = os.path.join(d, "dataset", "episode_0000.csv")
    rows = list(csv.reader(open(path)))
    write_csv(path, rows[0][:-1], [r[:-1] for r in rows[1:]])
    expect_error(source, "demo_efforts.py", d, path, "missing column(s) p")
    d = folder("no_trace_column", ablation_folder)
    path = os.path.join(d, "traces", "rinse_round_plate_s5001_t1_no_bp_nsgd.csv")
    rows = list(csv.reader(open(path)))
    write_csv(path, rows[0][1:], [r[1:] for r in rows[1:]])
    expect_error(source, "washing_figures.py", d, path, "attempt")
    # JSON: malformed, a missing field, a field of the wrong type.
    d = folder("bad_json", sweep_folder)
    open(os.path.join(d, "tradeoff.json"), "w").write('{"methods": [')
    expect_error(source, "tradeoff.py", d, os.path.join(d, "tradeoff.json"), "not valid JSON")
    d = folder("no_paper", sweep_folder)
    j = json.load(open(os.path.join(d, "tradeoff.json")))
    del j["paper"]["bp_up"]
    write_json(os.path.join(d, "tradeoff.json"), j)
    expect_error(source, "tradeoff.py", d, os.path.join(d, "tradeoff.json"), "paper.bp_up")
    # Hostile input (2026-12-24): a rate of 1e308 drew "avoid inf%"; a repeated key kept its
    # last value; JSON nested 100000 deep or a FIFO in place of the file ended in a traceback
    # or blocked for ever.
    d = folder("huge_rate", sweep_folder)
    j = json.load(open(os.path.join(d, "tradeoff.json")))
    j["methods"][0]["points"][0]["validation"]["avoid_obstacle"] = 1e308
    write_json(os.path.join(d, "tradeoff.json"), j)
    expect_error(source, "tradeoff.py", d, "avoid_obstacle = 1e+308 is not a rate in [0, 1]")
    d = folder("repeated_key", sweep_folder)
    text = open(os.path.join(d, "tradeoff.json")).read()
    open(os.path.join(d, "tradeoff.json"), "w").write('{"paper": {}, ' + text.lstrip()[1:])
    expect_error(source, "tradeoff.py", d, "key 'paper' appears twice")
    d = folder("deep", sweep_folder)
    open(os.path.join(d, "tradeoff.json"), "w").write("[" * 100000 + "]" * 100000)
    expect_error(source, "tradeoff.py", d, os.path.join(d, "tradeoff.json"))
    d = folder("fifo", sweep_folder)
    os.remove(os.path.join(d, "tradeoff.json"))
    os.mkfifo(os.path.join(d, "tradeoff.json"))
    expect_error(source, "tradeoff.py", d, "not a regular file")
    d = folder("bad_game", toy2d_folder)
    write_json(os.path.join(d, "path_planning.json"),
               {"config": {"game": dict(GAME, agent_radius="big")}})
    expect_error(source, "toy2d_figures.py", d, os.path.join(d, "path_planning.json"),
                 "config.game.agent_radius", "'big'")
    d = folder("bad_period", demo_folder)
    path = os.path.join(d, "dataset", "manifest.json")
    j = json.load(open(path))
    j["episodes"][0]["extra"]["period"] = "-1"
    write_json(path, j)
    expect_error(source, "demo_efforts.py", d, path, "episodes.0.extra.period", "'-1'")


CASES = {"Toy2dFigures": case_toy2d_figures, "Tradeoff": case_tradeoff,
         "DemoEfforts": case_demo_efforts, "LearningCurves": case_learning_curves,
         "WashingFigures": case_washing_figures, "Redraw": case_redraw,
         "BadInputIsNamed": case_bad_input}


def main():
    if len(sys.argv) != 3 or sys.argv[2] not in CASES:
        sys.exit(f"usage: plots_test.py SOURCE_DIR {{{','.join(CASES)}}}")
    source, name = sys.argv[1], sys.argv[2]
    tmp = tempfile.mkdtemp(prefix=f"plots_test_{name}_")
    try:
        CASES[name](source, tmp)
    except Failure as e:
        print(f"FAILED {name}: {e}")
        return 1
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"passed {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
