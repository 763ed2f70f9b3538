"""Trial replays: any learner's evaluation trials drawn top-down, as the evaluator ran them.

`evaluate(..., record=True)` keeps the hand's and the block's positions at the start and
after every step. From them, `trial_gif` draws one trial as an animation, one frame per
row: the tray, the block, the hand, the hand's path so far, the goal as an arrow from the
block's start and, on the last frame, the outcome. `trial_grid` draws the first trials'
whole paths as one PNG (the README's picture). `python -m devlearn.evaluate ... --replay DIR`
writes both; training logs one replay to wandb at each checkpoint (devlearn/train.py).

Frames are drawn with Pillow, not MuJoCo's renderer: offscreen OpenGL is missing on most
headless machines, and a flat top-down view is what the task is about.
"""

from __future__ import annotations

import math
from pathlib import Path

from devlearn.task.evaluator import EvaluationResult
from devlearn.world.physics import Geometry

OUTCOMES = {1: "success", -1: "wrong direction", 0: "time ran out"}
OUTCOME_COLOURS = {1: (30, 140, 60), -1: (200, 40, 40), 0: (110, 110, 110)}
TRAY, BLOCK, HAND, PATH, GOAL = (225, 215, 190), (139, 90, 43), (40, 90, 200), (90, 140, 230), (230, 120, 0)


def goal_arrow(result: EvaluationResult, trial: int) -> tuple[float, float] | None:
    """The direction the trial's goal asks the block to move (None for a goal that is not a
    block motion)."""
    goal = result.trials.goals[int(result.trials.goal[trial])]
    try:
        return goal.direction
    except ValueError:
        return None


def _unit(colour: tuple[int, int, int]) -> tuple[float, ...]:
    """A 0-255 colour as matplotlib takes it."""
    return tuple(c / 255 for c in colour)


class _View:
    """World (x right, y away from the agent) to pixels (y up), the tray filling the frame."""

    def __init__(self, geometry: Geometry, size: int):
        self.half = max(geometry.tray_half) + 1.0
        self.size = size

    def __call__(self, x: float, y: float) -> tuple[float, float]:
        scale = self.size / (2 * self.half)
        return ((x + self.half) * scale, (self.half - y) * scale)

    def square(self, x: float, y: float, half: float) -> list[float]:
        left, top = self(x - half, y + half)
        right, bottom = self(x + half, y - half)
        return [left, top, right, bottom]


def trial_frames(result: EvaluationResult, trial: int, geometry: Geometry, size: int = 160) -> list:
    """One PIL image per row of the trial's path (the start, then one per step to the outcome)."""
    from PIL import Image, ImageDraw

    path = result.trial_path(trial).tolist()
    view = _View(geometry, size)
    arrow = goal_arrow(result, trial)
    outcome = int(result.outcome[trial])
    goal_name = result.trials.goals[int(result.trials.goal[trial])].name
    background = Image.new("RGB", (size, size), "white")
    draw = ImageDraw.Draw(background)
    draw.rectangle(view.square(0.0, 0.0, geometry.tray_half[0]), fill=TRAY)
    block_x, block_y = path[0][2], path[0][3]
    draw.rectangle(view.square(block_x, block_y, geometry.block_half), outline=BLOCK)  # where the block started
    if arrow is not None:
        start = view(block_x, block_y)
        end = view(block_x + 4 * arrow[0], block_y + 4 * arrow[1])
        draw.line([start, end], fill=GOAL, width=3)
        angle = math.atan2(end[1] - start[1], end[0] - start[0])
        head = [(end[0] + 6 * math.cos(angle + a), end[1] + 6 * math.sin(angle + a)) for a in (0.0, 2.5, -2.5)]
        draw.polygon(head, fill=GOAL)
    draw.text((4, 2), f"goal: {goal_name}", fill=(0, 0, 0))
    frames = []
    for row, (hand_x, hand_y, block_x, block_y) in enumerate(path):
        frame = background.copy()
        draw = ImageDraw.Draw(frame)
        if row:
            draw.line([view(x, y) for x, y, _, _ in path[: row + 1]], fill=PATH, width=1)
        draw.rectangle(view.square(block_x, block_y, geometry.block_half), fill=BLOCK)
        draw.rectangle(view.square(hand_x, hand_y, geometry.hand_half), outline=HAND, width=2)
        label = f"step {row}"
        if row == len(path) - 1:
            label += f": {OUTCOMES[outcome]}"
        draw.text((4, size - 14), label, fill=OUTCOME_COLOURS[outcome] if row == len(path) - 1 else (0, 0, 0))
        frames.append(frame)
    return frames


def trial_gif(result: EvaluationResult, trial: int, geometry: Geometry, path: str | Path, size: int = 160) -> Path:
    """One trial as an animated GIF, 50 ms a frame (the world's control timestep: real time)."""
    frames = trial_frames(result, trial, geometry, size)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # the last frame, with the outcome, is held a second
    durations = [50] * (len(frames) - 1) + [1000]
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=durations, loop=0, optimize=True)
    return path


def trial_grid(
    result: EvaluationResult, geometry: Geometry, path: str | Path, count: int = 12, title: str = ""
) -> Path:
    """The first `count` trials' whole paths, one panel each, as one PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    from devlearn.pictures import save_figure

    count = min(count, len(result.outcome))
    columns = min(count, 4)
    rows = math.ceil(count / columns)
    figure, grid = plt.subplots(rows, columns, figsize=(2.2 * columns, 2.35 * rows), squeeze=False)
    half = max(geometry.tray_half) + 1.0
    for trial, axes in enumerate(grid.flat):
        axes.set_axis_off()
        if trial >= count:
            continue
        track = result.trial_path(trial)
        outcome = int(result.outcome[trial])
        tray = geometry.tray_half
        axes.add_patch(Rectangle((-tray[0], -tray[1]), 2 * tray[0], 2 * tray[1], color=_unit(TRAY)))
        for (x, y), filled in ((track[0, 2:].tolist(), False), (track[-1, 2:].tolist(), True)):
            side = geometry.block_half
            axes.add_patch(Rectangle((x - side, y - side), 2 * side, 2 * side, fill=filled, color=_unit(BLOCK)))
        axes.plot(track[:, 0], track[:, 1], color=_unit(PATH), lw=1)
        axes.plot(track[0, 0], track[0, 1], "o", color=_unit(HAND), ms=3)
        x, y = track[-1, :2].tolist()
        side = geometry.hand_half
        axes.add_patch(Rectangle((x - side, y - side), 2 * side, 2 * side, fill=False, color=_unit(HAND)))
        arrow = goal_arrow(result, trial)
        if arrow is not None:
            x, y = track[0, 2:].tolist()
            axes.annotate(
                "", (x + 4 * arrow[0], y + 4 * arrow[1]), (x, y), arrowprops={"arrowstyle": "->", "color": "darkorange"}
            )
        goal = result.trials.goals[int(result.trials.goal[trial])].name
        colour = _unit(OUTCOME_COLOURS[outcome])
        axes.set_title(f"{goal}: {OUTCOMES[outcome]} ({int(result.steps[trial])})", fontsize=7, color=colour)
        axes.set_xlim(-half, half)
        axes.set_ylim(-half, half)
        axes.set_aspect("equal")
    if title:
        figure.suptitle(title, fontsize=9)
    return save_figure(figure, path)


def write_replays(
    result: EvaluationResult,
    geometry: Geometry,
    directory: str | Path,
    trials: int = 4,
    grid: int = 12,
    title: str = "",
) -> list[Path]:
    """GIFs of the first `trials` trials and a grid of the first `grid`, under `directory`."""
    if trials < 0 or grid < 0:
        raise ValueError(f"replay counts must be >= 0, got trials={trials}, grid={grid}")
    directory = Path(directory)
    written = [
        trial_gif(result, trial, geometry, directory / f"trial_{trial:03d}_{result.trials.regime}.gif")
        for trial in range(min(trials, len(result.outcome)))
    ]
    if grid:
        written.append(trial_grid(result, geometry, directory / f"trials_{result.trials.regime}.png", grid, title))
    return written


def one_trial_gif(result: EvaluationResult, geometry: Geometry, path: str | Path) -> Path:
    """The replay logged at a checkpoint: the first successful trial if there is one (what the
    learner can do), else the first."""
    successes = (result.outcome == 1).nonzero().reshape(-1)
    trial = int(successes[0]) if len(successes) else 0
    return trial_gif(result, trial, geometry, path)
