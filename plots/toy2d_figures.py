#!/usr/bin/python3
"""Figures of `assistopt toy2d reproduce` from the data it wrote.

Usage: plots/toy2d_figures.py RESULTS_DIR
  reads  RESULTS_DIR/figure_episodes.csv  (one evaluation seed, the four conditions)
         RESULTS_DIR/path_planning.json   (config.game: arena, start, goal, radii)
         RESULTS_DIR/learning_curve.csv   (every model's losses per epoch)
  writes RESULTS_DIR/trajectories.png     the paths in the arena, one panel per condition
                                          (paper orientation: start top left, goal bottom
                                          right; agent red, obstacle green, thicker where the
                                          human steered, rings where they touched)
         RESULTS_DIR/assistance.png       predicted assistance p_pred over time per condition
         RESULTS_DIR/learning_curve.png   training and validation loss, one panel per dataset
Bad or missing input: a message naming the file, line, column or field; exit status 1.
"""
import os

import figure_io
from figure_io import InputError, plt
from matplotlib.lines import Line2D
from matplotlib.patches import Circle
from matplotlib.ticker import MaxNLocator


EPISODE_COLUMNS = ["condition", "label", "seed", "outcome", "t", "agent_x", "agent_y",
                   "obstacle_x", "obstacle_y", "touching", "u_x", "u_y", "p", "p_pred"]
CURVE_COLUMNS = ["collection_first_seed", "training_seed", "epoch", "train_loss",
                 "validation_loss"]
AGENT, HUMAN, OBSTACLE, GOAL, START = "#d62728", "#7b0323", "#2ca02c", "#1f77b4", "#555555"


def load_game(directory):
    path = os.path.join(directory, "path_planning.json")
    j = figure_io.read_json(path)
    game = {k: float(figure_io.field(path, j, "config", "game", k))
            for k in ("arena_size", "start_x", "start_y", "goal_x", "goal_y", "goal_radius",
                      "agent_radius", "obstacle_radius")}
    if game["arena_size"] <= 0:
        raise InputError(f"{path}: field config.game.arena_size = {game['arena_size']} must be "
                         "> 0")
    return game


def load_episodes(directory):
    path = os.path.join(directory, "figure_episodes.csv")
    episodes = {}
    for row in figure_io.read_csv(path, EPISODE_COLUMNS):
        e = episodes.setdefault(row["condition"], dict(
            label=row["label"], seed=row["seed"], outcome=row["outcome"], t=[], agent=[],
            obstacle=[], touching=[], p=[], p_pred=[]))
        t = figure_io.number(path, row, "t")
        if t != len(e["t"]):
            raise InputError(f"{path}:{row['_line']}: column t = {row['t']} (expected "
                             f"{len(e['t'])} for condition {row['condition']})")
        e["t"].append(int(t))
        e["agent"].append((figure_io.number(path, row, "agent_x"),
                           figure_io.number(path, row, "agent_y")))
        e["obstacle"].append((figure_io.number(path, row, "obstacle_x"),
                              figure_io.number(path, row, "obstacle_y")))
        e["touching"].append(figure_io.number(path, row, "touching") > 0.5)
        e["p"].append(figure_io.number(path, row, "p", empty_ok=True))
        e["p_pred"].append(figure_io.number(path, row, "p_pred", empty_ok=True))
    return path, episodes


def trajectories(directory, game, episodes):
    n = len(episodes)
    fig, axes = plt.subplots(1, n, figsize=(3.3 * n, 3.9), squeeze=False)
    size = game["arena_size"]
    any_steered = any_touch = False
    for ax, e in zip(axes[0], episodes.values()):
        ax.set_facecolor("#f6f6f6")  # the axes are the arena
        ax.add_patch(Circle((game["goal_x"], game["goal_y"]), game["goal_radius"] + 1,
                            color=GOAL, alpha=0.3, lw=0, zorder=1, clip_on=False))
        ax.plot(game["start_x"], game["start_y"], "o", color=START, ms=5, zorder=2,
                clip_on=False)
        ox, oy = zip(*e["obstacle"])
        ax.plot(ox, oy, color=OBSTACLE, lw=1.3, alpha=0.9, zorder=3)
        ax_, ay = zip(*e["agent"])
        ax.plot(ax_, ay, color=AGENT, lw=1.3, alpha=0.9, zorder=4)
        steered = 0
        for t in range(len(e["t"]) - 1):  # the human's steps, thicker
            if e["p"][t] is not None and e["p"][t] > 0.5:
                steered += 1
                ax.plot(ax_[t:t + 2], ay[t:t + 2], color=HUMAN, lw=3.5, solid_capstyle="butt",
                        zorder=5)
        any_steered = any_steered or steered > 0
        touch = [a for a, touching in zip(e["agent"], e["touching"]) if touching]
        any_touch = any_touch or bool(touch)
        if touch:
            tx, ty = zip(*touch)
            ax.plot(tx, ty, "o", mfc="none", mec="black", ms=6, mew=1, zorder=6)
        ax.add_patch(Circle(e["obstacle"][-1], game["obstacle_radius"], facecolor=OBSTACLE,
                            edgecolor=OBSTACLE, alpha=0.45, zorder=3, clip_on=False))
        ax.add_patch(Circle(e["agent"][-1], game["agent_radius"], facecolor=AGENT,
                            edgecolor=AGENT, alpha=0.45, zorder=4, clip_on=False))
        ax.set_xlim(0, size)
        ax.set_ylim(size, 0)  # y down: the paper's view
        ax.set_aspect("equal")
        ticks = [size * k / 4 for k in range(5)]
        ax.set_xticks(ticks)
        ax.set_yticks(ticks)
        ax.tick_params(labelsize=8)
        steps = len(e["t"]) - 1
        sub = f"seed {e['seed']}: {e['outcome'].replace('_', ' ')}, {steps} steps"
        if steered:
            sub += f", p = 1 on {steered}"
        ax.set_title(f"{e['label']}\n{sub}", fontsize=9)
    handles = [Line2D([], [], color=AGENT, lw=1.5, label="agent path")]
    if any_steered:
        handles.append(Line2D([], [], color=HUMAN, lw=3.5, label="human steered (p = 1)"))
    handles.append(Line2D([], [], color=OBSTACLE, lw=1.5, label="obstacle path"))
    if any_touch:
        handles.append(Line2D([], [], ls="none", marker="o", mfc="none", mec="black",
                              label="touching"))
    handles += [Line2D([], [], ls="none", marker="o", color=START, label="start"),
               Line2D([], [], ls="none", marker="o", color=GOAL, alpha=0.4, ms=10,
                      label="goal"),
               Line2D([], [], ls="none", marker="o", color="#999999", alpha=0.6, ms=9,
                      label="bodies at the last step")]
    fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.02), ncol=len(handles),
               frameon=False, fontsize=8)
    fig.tight_layout()
    figure_io.save(fig, directory, "trajectories.png")


def assistance(directory, path, episodes):
    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    drawn = False
    for i, e in enumerate(episodes.values()):
        colour = f"C{i}"
        steps = [t for t, v in zip(e["t"], e["p_pred"]) if v is not None]
        if steps:
            ax.plot(steps, [v for v in e["p_pred"] if v is not None], color=colour,
                    label=f"{e['label']}: p_pred")
            drawn = True
        executed = [(t, v) for t, v in zip(e["t"], e["p"]) if v is not None]
        if any(v > 0.5 for _, v in executed):
            ts, vs = zip(*executed)
            ax.step(ts, vs, where="post", color=colour, ls=":", lw=1,
                    label=f"{e['label']}: p executed")
            drawn = True
    if not drawn:
        raise InputError(f"{path}: column p_pred is empty in every row and p is never 1: "
                         "nothing to draw")
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel("step t")
    ax.set_ylabel("predicted assistance p_pred")
    ax.set_title("p over one evaluation game per condition", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False, fontsize=8)
    fig.tight_layout()
    figure_io.save(fig, directory, "assistance.png")


def learning_curves(directory):
    path = os.path.join(directory, "learning_curve.csv")
    curves = {}
    for row in figure_io.read_csv(path, CURVE_COLUMNS):
        key = (int(figure_io.number(path, row, "collection_first_seed")),
               int(figure_io.number(path, row, "training_seed")))
        c = curves.setdefault(key, dict(epoch=[], train=[], validation=[]))
        c["epoch"].append(figure_io.number(path, row, "epoch"))
        c["train"].append(figure_io.number(path, row, "train_loss"))
        c["validation"].append(figure_io.number(path, row, "validation_loss", empty_ok=True))
        if c["train"][-1] <= 0 or (c["validation"][-1] is not None and c["validation"][-1] <= 0):
            raise InputError(f"{path}:{row['_line']}: a loss <= 0 (a loss is positive)")
    losses = [v for c in curves.values() for v in c["train"] + c["validation"] if v is not None]
    log_y = max(losses) > 10 * min(losses)  # within a decade a linear axis reads better
    datasets = sorted({d for d, _ in curves})
    seeds = sorted({s for _, s in curves})
    n = len(datasets)
    cols = min(n, 3)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols, 3.0 * rows), squeeze=False,
                             sharey=True)
    for k, dataset in enumerate(datasets):
        ax = axes[k // cols][k % cols]
        for (d, seed), c in curves.items():
            if d != dataset:
                continue
            colour = f"C{seeds.index(seed) % 10}"
            ax.plot(c["epoch"], c["train"], color=colour, lw=1.2)
            pairs = [(x, v) for x, v in zip(c["epoch"], c["validation"]) if v is not None]
            if pairs:
                ax.plot(*zip(*pairs), color=colour, lw=1.2, ls="--")
        if log_y:
            figure_io.log_y(ax)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_title(f"dataset from game {dataset}", fontsize=9)
        ax.set_xlabel("epoch")
        ax.grid(True, which="both", alpha=0.25)
        if k % cols == 0:
            ax.set_ylabel("loss  a_s MSE(s) + a_u MSE(u) + a_p BCE(p)", fontsize=8)
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].set_visible(False)
    handles = [Line2D([], [], color=f"C{i % 10}", lw=1.5, label=f"training seed {s}")
               for i, s in enumerate(seeds)]
    handles += [Line2D([], [], color="black", lw=1.2, label="training loss"),
                Line2D([], [], color="black", lw=1.2, ls="--", label="validation loss")]
    fig.legend(handles=handles, loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False,
               fontsize=8)
    fig.tight_layout()
    figure_io.save(fig, directory, "learning_curve.png")


def main(directory):
    game = load_game(directory)
    path, episodes = load_episodes(directory)
    trajectories(directory, game, episodes)
    assistance(directory, path, episodes)
    learning_curves(directory)


if __name__ == "__main__":
    figure_io.run(main, __doc__)
