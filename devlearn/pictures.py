"""Pictures of what the agent knows: the paper's Figure 2(c), a rule's CPT over its context.

`cpt_cells` computes what is drawn — one rectangle per qualitative cell of a two-variable
context, cut at the landmarks, with Pr(succeeds | cell), its activations and whether it is
in Good(CPT(r)) — and `draw_cpt` draws it (colour = Pr, counts in the cells, Good outlined;
where the axes are cx, cy, the block and the contact square are drawn). A landmark's own
value is drawn as a thin band. `policy_arrows` / `draw_policy` are the paper's Figure 3: an
RL problem's greedy action per visited cell as the way it moves the hand, Good shaded.
`python -m devlearn.inspect CHECKPOINT --figures DIR` writes both for every rule with a
two-variable context, the contact rules (E1 on d) first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import torch

from devlearn.model.abstraction import Abstraction
from devlearn.qualitative import cells


@dataclass
class Cell:
    codes: tuple[int, int]  # the qualitative value of each context variable
    x: tuple[float, float]  # the rectangle drawn, in the variables' real values
    y: tuple[float, float]
    probability: float  # Pr(succeeds | cell), NaN below the context's min_count
    count: int  # stored activations in the cell
    good: bool


FIGURE_SIZE = (5.2, 4.6)  # inches, every picture: logged together, wandb shows a list at one size


def _edges(marks: list[float], code: int, low: float, high: float, band: float) -> tuple[float, float]:
    """The drawn extent of one qualitative value: an interval between landmarks (the open ends
    stop at the drawing's bounds), or a thin band around a landmark."""
    if code % 2 == 1:
        mark = marks[code // 2]
        return (mark - band, mark + band)
    i = code // 2
    return (marks[i - 1] if i > 0 else low, marks[i] if i < len(marks) else high)


def cpt_cells(abstraction: Abstraction, rule: int) -> tuple[list[Cell], tuple[str, str], tuple[tuple, tuple]]:
    """The cells of a rule's two-variable CPT as drawn; also the axes' names and bounds."""
    rules, spaces = abstraction.rules, abstraction.spaces
    context = rules.context_of(rule)
    if len(context) != 2:
        raise ValueError(f"rule {abstraction.describe_rule(rule)} has {len(context)} context variables, not 2")
    tables = abstraction.context_tables([rule])
    values, _ = rules.samples(rule)
    bounds = []
    for variable in context:
        # the middle 90% of the activations, widened to the landmarks among them
        column = values[:, variable]
        low, high = (float(column.quantile(0.05)), float(column.quantile(0.95))) if len(column) else (-1.0, 1.0)
        inner = [m for m in spaces.values(variable) if low - 2.0 <= m <= high + 2.0]
        low, high = min([low, *inner]), max([high, *inner])
        margin = max(1.0, 0.1 * (high - low))
        bounds.append((low - margin, high + margin))
    sizes = [int(spaces.n_values()[v]) for v in context]
    probability, counts = tables.probability, tables.counts
    good = tables.good_mask(0)
    found = []
    for a in range(sizes[0]):
        for b in range(sizes[1]):
            index = a * sizes[1] + b
            extents = [
                _edges(spaces.values(v), code, *bounds[axis], 0.01 * (bounds[axis][1] - bounds[axis][0]))
                for axis, (v, code) in enumerate(zip(context, (a, b)))
            ]
            found.append(
                Cell((a, b), extents[0], extents[1], float(probability[index]), int(counts[index]), bool(good[index]))
            )
    names = tuple(abstraction.names[v] for v in context)
    return found, names, tuple(bounds)


def _draw_block(axes) -> None:
    """On cx, cy axes: the block (its centre is their origin) and, dashed, where the hand's
    centre touches it."""
    from matplotlib.patches import Rectangle

    axes.add_patch(Rectangle((-1, -1), 2, 2, facecolor="saddlebrown", alpha=0.35, lw=0, zorder=3))
    axes.add_patch(Rectangle((-2, -2), 4, 4, fill=False, edgecolor="saddlebrown", ls="--", lw=1, zorder=3))


def save_figure(figure, path: str | Path) -> Path:
    """Lay out, write (creating the folder) and close a figure; returns its path."""
    import matplotlib.pyplot as plt

    figure.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def _rule_of(abstraction: Abstraction, problem) -> int | None:
    """The rule an RL problem serves (None once it is gone)."""
    matches = (abstraction.rules.uid == problem.rule_uid).nonzero().reshape(-1)
    return int(matches[0]) if len(matches) else None


def draw_cpt(abstraction: Abstraction, rule: int, path: str | Path) -> Path:
    """Figure 2(c) for one rule: its CPT over its two context variables, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    drawn, names, bounds = cpt_cells(abstraction, rule)
    figure, axes = plt.subplots(figsize=FIGURE_SIZE)
    colours = plt.get_cmap("RdYlGn")
    for cell in drawn:
        known = not math.isnan(cell.probability)
        face = colours(cell.probability) if known else (0.85, 0.85, 0.85)
        width, height = cell.x[1] - cell.x[0], cell.y[1] - cell.y[0]
        axes.add_patch(Rectangle((cell.x[0], cell.y[0]), width, height, facecolor=face, edgecolor="white", lw=0.5))
        if cell.good:
            axes.add_patch(Rectangle((cell.x[0], cell.y[0]), width, height, fill=False, edgecolor="black", lw=2.2))
        if cell.count and width > 0.05 * (bounds[0][1] - bounds[0][0]):
            axes.text(
                cell.x[0] + width / 2, cell.y[0] + height / 2, str(cell.count), ha="center", va="center", fontsize=7
            )
    if names == ("cx", "cy") or names == ("cy", "cx"):
        _draw_block(axes)
    axes.set_xlim(*bounds[0])
    axes.set_ylim(*bounds[1])
    axes.set_xlabel(names[0])
    axes.set_ylabel(names[1])
    axes.set_title(abstraction.describe_rule(rule), fontsize=8)
    mappable = plt.cm.ScalarMappable(cmap=colours, norm=matplotlib.colors.Normalize(0, 1))
    figure.colorbar(mappable, ax=axes, label="Pr(succeeds | cell); grey: too few activations; outlined: Good")
    return save_figure(figure, path)


def draw_knowledge(
    abstraction: Abstraction,
    directory: str | Path,
    problems=(),
    geometry=None,
    first: Sequence[int] = (),
    limit: int | None = None,
    mapped: bool = False,
) -> list[Path]:
    """Figure 2(c) of every rule with a two-variable context: the rules in `first` (e.g. the
    goals' rules), then the contact rules (E1 on d), then the rest, `limit` rules at most;
    with `problems` and the world's `geometry`, Figure 3 of each RL problem over a
    two-variable context beside its rule's CPT (`mapped`: the agent acted through its motor map)."""
    rules = abstraction.rules
    two = [r for r in range(len(rules)) if len(rules.context_of(r)) == 2]
    contact = [r for r in two if abstraction.names[int(rules.e1[r, 0])] == "d"]
    order = list(dict.fromkeys([*(r for r in first if r in two), *contact, *two]))[:limit]
    problem_of = {p.rule_uid: p for p in problems if len(p.context) == 2}
    paths = []
    for i, r in enumerate(order):
        uid = int(rules.uid[r])
        paths.append(draw_cpt(abstraction, r, Path(directory) / f"cpt_{i:03d}_rule{uid}.png"))
        problem = problem_of.get(uid)
        if problem is not None and geometry is not None and problem.greedy_policy():
            policy = Path(directory) / f"policy_{i:03d}_rule{uid}.png"
            paths.append(draw_policy(abstraction, problem, geometry, policy, mapped))
    return paths


def cells_in_good(abstraction: Abstraction, rule: int) -> torch.Tensor:
    """[n, 2, 2] the drawn rectangles of the rule's Good cells (x low/high, y low/high)."""
    drawn, _, _ = cpt_cells(abstraction, rule)
    return torch.tensor([[cell.x, cell.y] for cell in drawn if cell.good], dtype=torch.float64)


@dataclass
class Arrow:
    codes: tuple[int, int]  # the context cell
    at: tuple[float, float]  # where it is drawn (the cell's centre)
    direction: tuple[float, float]  # where the chosen action moves the hand (unit length, or 0)
    good: bool


def policy_arrows(
    abstraction: Abstraction, problem, geometry, mapped: bool = False
) -> tuple[list[Arrow], tuple[str, str], tuple]:
    """The paper's Figure 3: an RL problem's greedy action in every visited cell of its
    two-variable context, as the direction it moves the hand (each motor's qualitative value
    at its middle, clipped to the motor's range; below the world's dead zone it moves nothing).
    In a world whose motors move nothing alone (`WorldDeclaration.motor_moves` empty: the serial
    arm, where a torque's effect depends on the pose) the arrow is the motors' own, (first
    motor, second motor), not the hand's motion; `mapped`: the agent acted through its motor map
    (agent.motor_map), its motors the hand's motion (`mapped_motor_moves`)."""
    moved_by = motor_axes(abstraction, mapped)
    rule = _rule_of(abstraction, problem)
    if rule is None or len(problem.context) != 2:
        raise ValueError("Figure 3 needs a live rule with a two-variable context")
    drawn, names, bounds = cpt_cells(abstraction, rule)
    by_codes = {cell.codes: cell for cell in drawn}
    spaces = abstraction.spaces
    arrows = []
    for state, action in problem.greedy_policy().items():
        codes = tuple(cells.cell_codes(state, problem.state_sizes))
        cell = by_codes[codes]
        push = []
        for motor, code in zip(problem.motors, problem.action_codes(action)):
            low, high = spaces.value_range(motor, code)
            low, high = max(low, geometry.motor_low), min(high, geometry.motor_high)
            middle = (low + high) / 2
            push.append(math.copysign(max(abs(middle) - geometry.dead_zone, 0.0), middle))
        if moved_by:  # the motors move the picture's axes (the context's variables) on their own
            pushed = dict(zip((abstraction.names[m] for m in problem.motors), push))
            along = [sum(pushed.get(motor, 0.0) for motor in moved_by.get(name, ())) for name in names]
        else:
            along = push[:2]
        length = math.hypot(*along)
        direction = (along[0] / length, along[1] / length) if length else (0.0, 0.0)
        centre = ((cell.x[0] + cell.x[1]) / 2, (cell.y[0] + cell.y[1]) / 2)
        arrows.append(Arrow(codes, centre, direction, cell.good))
    return arrows, names, bounds


def motor_axes(abstraction: Abstraction, mapped: bool = False) -> dict[str, tuple[str, ...]]:
    """{variable: the motors that move it alone} in the abstraction's world (its declaration's
    `motor_moves`, or `mapped_motor_moves` for an agent acting through its motor map); empty
    where no motor moves a variable alone."""
    from devlearn.world.declaration import world_with_names

    world = world_with_names(abstraction.names)
    moved_by: dict[str, tuple[str, ...]] = {}
    for motor, moved in (world.mapped_motor_moves if mapped else world.motor_moves).items():
        for name in moved:
            moved_by[name] = (*moved_by.get(name, ()), motor)
    return moved_by


def draw_policy(abstraction: Abstraction, problem, geometry, path: str | Path, mapped: bool = False) -> Path:
    """Figure 3 for one RL problem: Good shaded, an arrow per visited cell (`mapped`: as
    `policy_arrows`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    arrows, names, bounds = policy_arrows(abstraction, problem, geometry, mapped)
    rule = _rule_of(abstraction, problem)
    drawn, _, _ = cpt_cells(abstraction, rule)
    figure, axes = plt.subplots(figsize=FIGURE_SIZE)
    for cell in drawn:
        if cell.good:
            axes.add_patch(
                Rectangle(
                    (cell.x[0], cell.y[0]),
                    cell.x[1] - cell.x[0],
                    cell.y[1] - cell.y[0],
                    facecolor="palegreen",
                    edgecolor="green",
                    lw=1,
                )
            )
    scale = 0.04 * max(bounds[0][1] - bounds[0][0], bounds[1][1] - bounds[1][0])
    for arrow in arrows:
        if arrow.direction == (0.0, 0.0):
            axes.plot(*arrow.at, "o", color="grey", ms=3)  # an action that moves nothing
        else:
            axes.arrow(
                arrow.at[0],
                arrow.at[1],
                scale * arrow.direction[0],
                scale * arrow.direction[1],
                head_width=0.4 * scale,
                color="black",
                length_includes_head=True,
            )
    if set(names) == {"cx", "cy"}:
        _draw_block(axes)
    axes.set_xlim(*bounds[0])
    axes.set_ylim(*bounds[1])
    axes.set_xlabel(names[0])
    axes.set_ylabel(names[1])
    title = f"policy of {abstraction.describe_rule(rule)}"
    if mapped:
        title += "\narrows: the hand's motion, through the motor map"
    elif not motor_axes(abstraction):
        motors = [abstraction.names[m] for m in problem.motors]
        title += f"\narrows: ({motors[0]}, {motors[1]}) as (right, up), not the hand's motion"
    axes.set_title(title, fontsize=8)
    return save_figure(figure, path)
