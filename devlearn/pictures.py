"""Pictures of what the agent knows: the paper's Figure 2(c), a rule's CPT over its context.

`cpt_cells` computes what is drawn — one rectangle per qualitative cell of a two-variable
context, cut at the landmarks, with Pr(succeeds | cell), its activations and whether it is
in Good(CPT(r)) — and `draw_cpt` draws it (colour = Pr, counts in the cells, Good outlined;
where the axes are cx, cy, the block and the contact square are drawn). A landmark's own
value is drawn as a thin band. `python -m devlearn.inspect CHECKPOINT --figures DIR` writes
one PNG per rule with a two-variable context, the contact rules (E1 on d) first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import torch

from devlearn.model.abstraction import Abstraction


@dataclass
class Cell:
    codes: tuple[int, int]  # the qualitative value of each context variable
    x: tuple[float, float]  # the rectangle drawn, in the variables' real values
    y: tuple[float, float]
    probability: float  # Pr(succeeds | cell), NaN below the context's min_count
    count: int  # stored activations in the cell
    good: bool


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
    cells = []
    for a in range(sizes[0]):
        for b in range(sizes[1]):
            index = a * sizes[1] + b
            extents = [
                _edges(spaces.values(v), code, *bounds[axis], 0.01 * (bounds[axis][1] - bounds[axis][0]))
                for axis, (v, code) in enumerate(zip(context, (a, b)))
            ]
            cells.append(
                Cell((a, b), extents[0], extents[1], float(probability[index]), int(counts[index]), bool(good[index]))
            )
    names = tuple(abstraction.names[v] for v in context)
    return cells, names, tuple(bounds)


def draw_cpt(abstraction: Abstraction, rule: int, path: str | Path) -> Path:
    """Figure 2(c) for one rule: its CPT over its two context variables, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    cells, names, bounds = cpt_cells(abstraction, rule)
    figure, axes = plt.subplots(figsize=(5.2, 4.6))
    colours = plt.get_cmap("RdYlGn")
    for cell in cells:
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
        # the block (its centre is the origin of cx, cy) and, dashed, where the hand's centre touches it
        axes.add_patch(Rectangle((-1, -1), 2, 2, facecolor="saddlebrown", alpha=0.35, lw=0, zorder=3))
        axes.add_patch(Rectangle((-2, -2), 4, 4, fill=False, edgecolor="saddlebrown", ls="--", lw=1, zorder=3))
    axes.set_xlim(*bounds[0])
    axes.set_ylim(*bounds[1])
    axes.set_xlabel(names[0])
    axes.set_ylabel(names[1])
    axes.set_title(abstraction.describe_rule(rule), fontsize=8)
    mappable = plt.cm.ScalarMappable(cmap=colours, norm=matplotlib.colors.Normalize(0, 1))
    figure.colorbar(mappable, ax=axes, label="Pr(succeeds | cell); grey: too few activations; outlined: Good")
    figure.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def draw_knowledge(abstraction: Abstraction, directory: str | Path) -> list[Path]:
    """Figure 2(c) of every rule with a two-variable context, the contact rules (E1 on d) first."""
    rules = abstraction.rules
    two = [r for r in range(len(rules)) if len(rules.context_of(r)) == 2]
    contact = [r for r in two if abstraction.names[int(rules.e1[r, 0])] == "d"]
    order = contact + [r for r in two if r not in contact]
    return [
        draw_cpt(abstraction, r, Path(directory) / f"cpt_{i:03d}_rule{int(rules.uid[r])}.png")
        for i, r in enumerate(order)
    ]


def cells_in_good(abstraction: Abstraction, rule: int) -> torch.Tensor:
    """[n, 2, 2] the drawn rectangles of the rule's Good cells (x low/high, y low/high)."""
    cells, _, _ = cpt_cells(abstraction, rule)
    return torch.tensor([[cell.x, cell.y] for cell in cells if cell.good], dtype=torch.float64)
