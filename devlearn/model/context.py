"""Contexts (paper 2, design §5): which variables predict when a rule succeeds, its CPT and
Good set, all in one place.

  reliability_estimate   Pr(succeeds) from few activations (the Wilson lower bound)
  ContextTables          CPT(r) = Pr(succeeds(r) | C) of every rule at once, P_r (eq. 3) and
                         Good(CPT(r)) = {q : Pr(succeeds(r) | q) > theta_sr} (eq. 1)
  learn_contexts         the greedy context search from a rule's stored activations
  best_cell_reliability  the best reliability of a CPT over one variable (a landmark's gain)

The acting agent reads `Abstraction.context_tables()`, never these settings.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import torch

from devlearn.qualitative import cells
from devlearn.qualitative.quantity_space import QuantitySpaces

if TYPE_CHECKING:
    from devlearn.model.rules import RuleSet


@dataclass
class ContextSettings:
    """conf/agent/autonomous.yaml: abstraction.contexts (each knob's source is there)."""

    theta_sr: float = 0.6
    min_activations: int = 30
    min_gain: float = 0.05
    min_count: int = 20
    max_variables: int = 3
    positions_only: bool = False  # contexts over magnitude and boolean variables only, no direction of change
    within_plan: bool = False  # a rule whose plan has brought E1 about learns its context among the plan's variables


def reliability_estimate(successes: torch.Tensor, counts: torch.Tensor, z: float = 1.0) -> torch.Tensor:
    """Pr(succeeds) as the lower end of the Wilson score interval (z = 1: about one standard
    error). The best reliability is a maximum over cells; with plain rates a cell of five
    lucky activations would look certain (5/5 -> 0.83 here, 50/50 -> 0.98)."""
    n = counts.clamp(min=1)
    p = successes / n
    centre = p + z * z / (2 * n)
    spread = z * torch.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return torch.where(counts > 0, (centre - spread) / (1 + z * z / n), torch.zeros_like(p))


def best_cell_reliability(codes: torch.Tensor, success: torch.Tensor, min_count: int) -> float:
    """The best reliability of a CPT over one variable: [n] codes of the activations, [n]
    succeeded -> the highest estimate among cells with >= min_count activations (0 if none)."""
    counts = torch.bincount(codes)
    wins = torch.bincount(codes, weights=success.to(torch.float64), minlength=len(counts))
    rate = torch.where(
        counts >= min_count, reliability_estimate(wins, counts.to(torch.float64)), torch.zeros_like(wins)
    )
    return float(rate.max())


class ContextTables:
    """CPT(r) = Pr(succeeds(r) | C) of every rule at once, from its stored activations.

    Cells are the joint qualitative values of the context (devlearn/qualitative/cells.py);
    all rules' cells lie in one flat tensor at per-rule offsets, so the predicted reliability
    P_r of every rule in the current state (paper eq. 3) and membership of Good(CPT(r))
    (eq. 1) are one gather. Built once per learning pass; a cell with fewer than
    `settings.min_count` activations is unknown (NaN), and P_r there falls back to the rule's
    overall estimate."""

    def __init__(
        self, rules: "RuleSet", spaces: QuantitySpaces, settings: ContextSettings, subset: list[int] | None = None
    ):
        # subset: the tables of those rules only (table i is rule subset[i])
        self.theta = settings.theta_sr
        pick = slice(None) if subset is None else torch.tensor(subset, dtype=torch.long)
        context, stored = rules.context[pick], rules.stored[pick]
        n_rules, memory = len(context), rules.memory
        present = context >= 0  # [R, C]
        self.context = context.clamp(min=0)
        self.present = present
        self.sizes = torch.where(present, spaces.n_values()[self.context], torch.ones_like(self.context))
        self.strides = cells.strides(self.sizes)
        self.cells = self.sizes.prod(dim=1)
        self.offsets = self.cells.cumsum(0) - self.cells
        total = int(self.cells.sum()) if n_rules else 0
        values = rules.values[pick].gather(2, self.context[:, None, :].expand(n_rules, memory, -1))  # [R, M, C]
        width = self.context.shape[1]
        codes = spaces.code_rows(values.transpose(1, 2).reshape(n_rules * width, memory), self.context.reshape(-1))
        codes = codes.reshape(n_rules, width, memory).transpose(1, 2) * present[:, None, :]
        cell = (codes * self.strides[:, None, :]).sum(-1) + self.offsets[:, None]  # [R, M]
        stored = torch.arange(memory)[None, :] < stored[:, None]
        success = rules.success[pick][stored].to(torch.float64)
        self.counts = torch.bincount(cell[stored], minlength=total).to(torch.float64)
        self.wins = torch.bincount(cell[stored], weights=success, minlength=total).to(torch.float64)  # (Long if empty)
        estimate = reliability_estimate(self.wins, self.counts)
        self.probability = torch.where(
            self.counts >= settings.min_count, estimate, torch.full_like(estimate, float("nan"))
        )
        self.overall = reliability_estimate(
            rules.successes[pick].to(torch.float64), rules.activations[pick].to(torch.float64)
        )
        self._good: dict[int, list[list[int]]] = {}  # rule -> Good(CPT(r)) as codes, read once
        self._good_cells: dict[int, np.ndarray] = {}  # ... and as an array
        self.owner = torch.repeat_interleave(torch.arange(n_rules), self.cells)  # [cells] the rule of each
        self.best_known = torch.full((n_rules,), -1.0, dtype=torch.float64).scatter_reduce(
            0, self.owner, torch.nan_to_num(self.probability, nan=-1.0), "amax"
        )  # [R] the best known cell's Pr(succeeds), -1: no cell known

    def __len__(self) -> int:
        return len(self.cells)

    def cell(self, codes: torch.Tensor) -> torch.Tensor:
        """[..., V] codes of the current state -> [..., R] each rule's context cell."""
        context_codes = codes[..., self.context] * self.present  # [..., R, C]
        return (context_codes * self.strides).sum(-1)

    def predicted(self, codes: torch.Tensor) -> torch.Tensor:
        """[V] codes -> [R] P_r = Pr(succeeds(r) | C, s) (paper eq. 3)."""
        p = self.probability[self.offsets + self.cell(codes)]
        return torch.where(torch.isnan(p), self.overall, p)

    def in_good(self, codes: torch.Tensor) -> torch.Tensor:
        """[V] codes -> [R] bool: the state lies in Good(CPT(r)) (an empty context: the rule's
        one cell)."""
        return self.probability[self.offsets + self.cell(codes)] > self.theta

    def good_mask(self, rule: int) -> torch.Tensor:
        """[cells] bool: Good(CPT(r)) = {q : Pr(succeeds(r) | q) > theta_sr} (paper eq. 1)."""
        start = int(self.offsets[rule])
        return self.probability[start : start + int(self.cells[rule])] > self.theta

    def cell_codes(self, rule: int, cell: int) -> list[int]:
        """The context codes of one cell of a rule's table."""
        n = int(self.present[rule].sum())
        return cells.cell_codes(cell, self.sizes[rule, :n].tolist())

    def best(self) -> torch.Tensor:
        """[R] best reliability of each rule's current context: its best known cell, or the
        estimate over all its stored activations when no cell has enough."""
        counts = torch.zeros(len(self.cells), dtype=torch.float64).index_add_(0, self.owner, self.counts)
        wins = torch.zeros(len(self.cells), dtype=torch.float64).index_add_(0, self.owner, self.wins)
        return torch.where(self.best_known < 0, reliability_estimate(wins, counts), self.best_known)

    def good_cells(self, rule: int) -> np.ndarray:
        """[G, C] Good(CPT(r)) as an array of context codes, one row per cell."""
        found = self._good_cells.get(rule)
        if found is None:
            good = self.good(rule)
            width = int(self.present[rule].sum())
            found = self._good_cells[rule] = np.array(good, dtype=np.int64).reshape(len(good), width)
        return found

    def good(self, rule: int) -> list[list[int]]:
        """Good(CPT(r)) as lists of context codes (read once per rule: the tables are fixed)."""
        found = self._good.get(rule)
        if found is None:
            found = self._good[rule] = [
                self.cell_codes(rule, c) for c in self.good_mask(rule).nonzero().reshape(-1).tolist()
            ]
        return [list(cell) for cell in found]


def learn_contexts(
    rules: "RuleSet",
    due: list[int],
    spaces: QuantitySpaces,
    allowed: torch.Tensor,
    settings: ContextSettings,
    batch: int = 32,
) -> torch.Tensor:
    """Grow each due rule's context greedily (from empty) with the variable that most raises
    its best reliability, while the gain is at least `settings.min_gain` (allowed [K, V]: the
    candidate variables of each rule), up to `settings.max_variables`. Rules with the same
    number of stored activations are scored together, `batch` at a time, one bincount per
    greedy step. Writes the rules' contexts and best reliabilities; returns the latter.

    A rule keeps the context it has unless the new one is better by `min_gain` on the
    same activations (our choice): contexts that flip on noise would re-pose the rule's
    RL problem over another state space each time."""
    min_gain = settings.min_gain
    result = torch.zeros(len(due), dtype=torch.float64)
    previous = rules.context[due].clone()
    previous_best = ContextTables(rules, spaces, settings, due).best()
    groups: dict[int, list[int]] = {}
    for position, rule in enumerate(due):
        groups.setdefault(int(rules.stored[rule]), []).append(position)
    sizes = spaces.n_values()
    for n, positions in groups.items():
        for start in range(0, len(positions), batch):
            chunk = positions[start : start + batch]
            result[chunk] = _greedy_contexts(rules, [due[p] for p in chunk], n, spaces, sizes, allowed[chunk], settings)
    had = (previous >= 0).any(dim=1)
    changed = (rules.context[due] != previous).any(dim=1)
    keep = had & changed & (result < previous_best + min_gain)
    if keep.any():
        kept = torch.tensor(due)[keep]
        rules.context[kept] = previous[keep]
        rules.best_reliability[kept] = previous_best[keep]
        result[keep] = previous_best[keep]
    return result


def _greedy_contexts(
    rules: "RuleSet",
    members: list[int],
    n: int,
    spaces: QuantitySpaces,
    sizes: torch.Tensor,
    allowed: torch.Tensor,
    settings: ContextSettings,
) -> torch.Tensor:
    """The greedy search for rules that all have n stored activations; returns the best cell
    reliability of the context found."""
    min_count, min_gain = settings.min_count, settings.min_gain
    k, v = len(members), rules.n_variables
    values = rules.values[members, :n].to(torch.float64)  # [K, n, V]
    success = rules.success[members, :n].to(torch.float64)  # [K, n]
    codes = spaces.code(values)  # [K, n, V]
    allowed = allowed & (sizes > 1)[None, :]
    best = reliability_estimate(success.sum(1), torch.full((k,), float(n), dtype=torch.float64))
    base = torch.zeros(k, n, dtype=torch.long)  # each sample's context cell, ranked within its rule
    contexts = [[] for _ in range(k)]
    active = torch.ones(k, dtype=torch.bool)
    rows = torch.arange(k)
    for _ in range(rules.max_context):
        if n == 0 or not active.any():
            break
        width = (int(base.max()) + 1) * int(sizes.max())  # cells in use x values of a new variable
        joint = base[:, :, None] * sizes[None, None, :] + codes  # [K, n, V] < width
        flat = ((rows[:, None, None] * v + torch.arange(v)[None, None, :]) * width + joint).reshape(-1)
        counts = torch.bincount(flat, minlength=k * v * width)
        wins = torch.bincount(flat, weights=success[:, :, None].expand(k, n, v).reshape(-1), minlength=k * v * width)
        # only cells with enough activations count (at most n / min_count per rule and variable)
        known = (counts >= min_count).nonzero().reshape(-1)
        rate = reliability_estimate(wins[known], counts[known].to(torch.float64))
        score = torch.full((k * v,), -1.0, dtype=torch.float64).scatter_reduce(0, known // width, rate, "amax")
        score = score.reshape(k, v).masked_fill(~allowed, -1.0)  # [K, V]
        score, choice = score.max(dim=1)
        take = active & (score >= best + min_gain)
        if not take.any():
            break
        for r in take.nonzero().reshape(-1).tolist():
            variable = int(choice[r])
            contexts[r].append(variable)
            allowed[r, variable] = False
            cell = base[r] * sizes[variable] + codes[r, :, variable]
            base[r] = torch.unique(cell, return_inverse=True)[1]  # re-rank: cells stay < n
            best[r] = score[r]
        active &= take
    for r, rule in enumerate(members):
        rules.context[rule] = -1
        if contexts[r]:
            rules.context[rule, : len(contexts[r])] = torch.tensor(contexts[r])
        rules.best_reliability[rule] = best[r]
    return best
