"""Rules r = <C : E1 => E2> (paper 2), all held in tensors indexed by rule number.

A rule's events are inclusive ranges of qualitative codes on one variable, (var, low,
high): an atomic event is a range of one code; when a landmark splits a value the range
widens so the rule keeps its meaning. Each activation (E1 fires) is stored with the real
values of every variable and whether E2 followed within the window (`succeeds(r)`); the
last `memory` activations are kept (paper 2: 200). From them come the context C (greedy),
the CPT Pr(succeeds | C), the best reliability, Good(CPT) = {q : Pr > theta_sr} (paper eq. 1)
and new landmarks (Fayyad-Irani cutpoints).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from devlearn.qualitative.cutpoint import best_cutpoints
from devlearn.qualitative.quantity_space import Insertion, QuantitySpaces


def reliability_estimate(successes: torch.Tensor, counts: torch.Tensor, z: float = 1.0) -> torch.Tensor:
    """Pr(succeeds) as the lower end of the Wilson score interval (z = 1: about one standard
    error). The best reliability is a maximum over cells; with plain rates a cell of five
    lucky activations would look certain (5/5 -> 0.83 here, 50/50 -> 0.98)."""
    n = counts.clamp(min=1)
    p = successes / n
    centre = p + z * z / (2 * n)
    spread = z * torch.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return torch.where(counts > 0, (centre - spread) / (1 + z * z / n), torch.zeros_like(p))


@dataclass
class CPT:
    variables: list[int]  # the context
    sizes: list[int]  # qualitative values per context variable
    counts: torch.Tensor  # [cells] activations per joint value
    successes: torch.Tensor  # [cells]

    def probability(self, min_count: int) -> torch.Tensor:
        """Pr(succeeds | cell) (`reliability_estimate`); NaN where a cell has fewer than
        min_count activations."""
        p = reliability_estimate(self.successes, self.counts)
        return torch.where(self.counts >= min_count, p, torch.full_like(p, float("nan")))

    def cell(self, codes: torch.Tensor) -> torch.Tensor:
        """Joint cell index of [..., len(variables)] codes (mixed radix)."""
        index = torch.zeros(codes.shape[:-1], dtype=torch.long)
        for i, size in enumerate(self.sizes):
            index = index * size + codes[..., i]
        return index

    def cells_of(self, index: int) -> list[int]:
        codes = []
        for size in reversed(self.sizes):
            codes.append(index % size)
            index //= size
        return list(reversed(codes))


class RuleSet:
    def __init__(self, n_variables: int, memory: int, max_context: int):
        self.n_variables, self.memory, self.max_context = n_variables, memory, max_context
        self.e1 = torch.zeros(0, 3, dtype=torch.long)  # (variable, low code, high code)
        self.e2 = torch.zeros(0, 3, dtype=torch.long)
        self.context = torch.zeros(0, max_context, dtype=torch.long)  # variable ids, -1 = none
        self.values = torch.zeros(0, memory, n_variables, dtype=torch.float32)
        self.success = torch.zeros(0, memory, dtype=torch.bool)
        self.stored = torch.zeros(0, dtype=torch.long)
        self.pointer = torch.zeros(0, dtype=torch.long)
        self.activations = torch.zeros(0, dtype=torch.long)
        self.successes = torch.zeros(0, dtype=torch.long)
        self.since_search = torch.zeros(0, dtype=torch.long)
        self.best_reliability = torch.zeros(0, dtype=torch.float64)
        self.born = torch.zeros(0, dtype=torch.long)  # timestep the rule was created

    def __len__(self) -> int:
        return len(self.e1)

    _PER_RULE = ("e1", "e2", "context", "values", "success", "stored", "pointer", "activations",
                 "successes", "since_search", "best_reliability", "born")

    def add(self, e1: torch.Tensor, e2: torch.Tensor, timestep: int) -> None:
        n = len(e1)
        self.e1 = torch.cat([self.e1, e1])
        self.e2 = torch.cat([self.e2, e2])
        self.context = torch.cat([self.context, torch.full((n, self.max_context), -1, dtype=torch.long)])
        self.values = torch.cat([self.values, torch.zeros(n, self.memory, self.n_variables, dtype=torch.float32)])
        self.success = torch.cat([self.success, torch.zeros(n, self.memory, dtype=torch.bool)])
        for name in ("stored", "pointer", "activations", "successes", "since_search"):
            setattr(self, name, torch.cat([getattr(self, name), torch.zeros(n, dtype=torch.long)]))
        self.best_reliability = torch.cat([self.best_reliability, torch.zeros(n, dtype=torch.float64)])
        self.born = torch.cat([self.born, torch.full((n,), timestep, dtype=torch.long)])

    def keep(self, mask: torch.Tensor) -> None:
        for name in self._PER_RULE:
            setattr(self, name, getattr(self, name)[mask])

    # -- events over a chunk
    @staticmethod
    def entered(codes: torch.Tensor, events: torch.Tensor) -> torch.Tensor:
        """codes [T + 1, V], events [R, 3] -> [T, R] bool: the variable entered the range."""
        series = codes[:, events[:, 0]]  # [T + 1, R]
        inside = (series >= events[:, 1]) & (series <= events[:, 2])
        return inside[1:] & ~inside[:-1]

    def record(self, activated: torch.Tensor, succeeded: torch.Tensor, values: torch.Tensor) -> None:
        """Store activations: activated/succeeded [T, R] bool, values [T, V] real values."""
        if not activated.any():
            return
        rank = activated.long().cumsum(0) - 1  # order of each activation within its rule
        steps, rules = activated.nonzero(as_tuple=True)
        slots = (self.pointer[rules] + rank[steps, rules]) % self.memory
        self.values[rules, slots] = values[steps].to(torch.float32)
        self.success[rules, slots] = succeeded[steps, rules]
        counts = activated.sum(0)
        self.pointer = (self.pointer + counts) % self.memory
        self.stored = (self.stored + counts).clamp(max=self.memory)
        self.activations += counts
        self.successes += (activated & succeeded).sum(0)
        self.since_search += counts

    # -- what a rule's activations say
    def samples(self, rule: int) -> tuple[torch.Tensor, torch.Tensor]:
        n = int(self.stored[rule])
        return self.values[rule, :n].to(torch.float64), self.success[rule, :n]

    def context_of(self, rule: int) -> list[int]:
        return [int(v) for v in self.context[rule] if v >= 0]

    def cpt(self, rule: int, spaces: QuantitySpaces, variables: list[int] | None = None) -> CPT:
        variables = self.context_of(rule) if variables is None else variables
        values, success = self.samples(rule)
        sizes = [int(spaces.n_values(v)) for v in variables]
        table = CPT(variables, sizes, torch.zeros(1), torch.zeros(1))
        cells = int(torch.tensor(sizes).prod()) if sizes else 1
        index = table.cell(spaces.code(values)[:, variables]) if variables else torch.zeros(len(values), dtype=torch.long)
        table.counts = torch.bincount(index, minlength=cells).to(torch.float64)
        table.successes = torch.bincount(index, weights=success.to(torch.float64), minlength=cells)
        return table

    @staticmethod
    def reliability(table: CPT, min_count: int) -> float:
        """Best reliability: the highest Pr(succeeds | cell) over cells with enough activations
        (with an empty context, the rule's overall success rate)."""
        p = table.probability(min_count)
        if torch.isnan(p).all():
            return float(reliability_estimate(table.successes.sum(), table.counts.sum()))
        return float(torch.nan_to_num(p, nan=-1.0).max())

    def learn_contexts(self, rules: list[int], spaces: QuantitySpaces, allowed: torch.Tensor, min_count: int,
                       min_gain: float, batch: int = 32) -> torch.Tensor:
        """Grow each rule's context greedily (from empty) with the variable that most raises
        its best reliability, while the gain is at least `min_gain` (allowed [K, V]: the
        candidate variables of each rule). Rules with the same number of stored activations
        are scored together, `batch` at a time, one bincount per greedy step."""
        result = torch.zeros(len(rules), dtype=torch.float64)
        groups: dict[int, list[int]] = {}
        for position, rule in enumerate(rules):
            groups.setdefault(int(self.stored[rule]), []).append(position)
        sizes = spaces.n_values()
        for n, positions in groups.items():
            for start in range(0, len(positions), batch):
                chunk = positions[start:start + batch]
                result[chunk] = self._learn_contexts([rules[p] for p in chunk], n, spaces, sizes,
                                                     allowed[chunk], min_count, min_gain)
        return result

    def _learn_contexts(self, rules, n, spaces, sizes, allowed, min_count, min_gain) -> torch.Tensor:
        k, v = len(rules), self.n_variables
        values = self.values[rules, :n].to(torch.float64)  # [K, n, V]
        success = self.success[rules, :n].to(torch.float64)  # [K, n]
        codes = spaces.code(values)  # [K, n, V]
        allowed = allowed & (sizes > 1)[None, :]
        best = reliability_estimate(success.sum(1), torch.full((k,), float(n), dtype=torch.float64))
        base = torch.zeros(k, n, dtype=torch.long)  # each sample's context cell, ranked within its rule
        contexts = [[] for _ in range(k)]
        active = torch.ones(k, dtype=torch.bool)
        rows = torch.arange(k)
        for _ in range(self.max_context):
            if n == 0 or not active.any():
                break
            width = (int(base.max()) + 1) * int(sizes.max())  # cells in use x values of a new variable
            joint = base[:, :, None] * sizes[None, None, :] + codes  # [K, n, V] < width
            flat = ((rows[:, None, None] * v + torch.arange(v)[None, None, :]) * width + joint).reshape(-1)
            counts = torch.bincount(flat, minlength=k * v * width).reshape(k, v, width)
            wins = torch.bincount(flat, weights=success[:, :, None].expand(k, n, v).reshape(-1),
                                  minlength=k * v * width).reshape(k, v, width)
            rate = torch.where(counts >= min_count, reliability_estimate(wins, counts.to(torch.float64)),
                               torch.full_like(wins, -1.0))
            score = rate.max(dim=2).values.masked_fill(~allowed, -1.0)  # [K, V]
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
        for r, rule in enumerate(rules):
            self.context[rule] = -1
            if contexts[r]:
                self.context[rule, : len(contexts[r])] = torch.tensor(contexts[r])
            self.best_reliability[rule] = best[r]
        return best

    def cutpoints(self, rules: list[int]) -> dict[int, list[tuple[float, int, float]]]:
        """Accepted Fayyad-Irani cuts of each rule's activations, best first: {rule: [(gain,
        variable, value), ...]}. Rules with the same number of activations go in one batch."""
        found: dict[int, list] = {}
        groups: dict[int, list[int]] = {}
        for rule in rules:
            groups.setdefault(int(self.stored[rule]), []).append(rule)
        for n, members in groups.items():
            values = self.values[members, :n].to(torch.float64)
            success = self.success[members, :n]
            cut, gain, accepted = best_cutpoints(values, success)
            mixed = success.any(dim=1) & ~success.all(dim=1)
            for i, rule in enumerate(members):
                ok = accepted[i] & mixed[i]
                found[rule] = sorted(((float(gain[i, j]), j, float(cut[i, j])) for j in ok.nonzero().reshape(-1).tolist()),
                                     reverse=True)
        return found

    def good(self, rule: int, spaces: QuantitySpaces, theta: float, min_count: int) -> list[list[int]]:
        """Good(CPT(r)) (paper eq. 1): the context values whose Pr(succeeds) exceeds theta_sr."""
        table = self.cpt(rule, spaces)
        p = table.probability(min_count)
        return [table.cells_of(i) for i in range(len(p)) if not torch.isnan(p[i]) and p[i] > theta]

    def remap(self, insertion: Insertion) -> None:
        for events in (self.e1, self.e2):
            on = events[:, 0] == insertion.variable
            for r in on.nonzero().reshape(-1).tolist():
                events[r, 1], events[r, 2] = insertion.new_range(int(events[r, 1]), int(events[r, 2]))

    def state_dict(self) -> dict:
        return {name: getattr(self, name).clone() for name in self._PER_RULE}

    def load_state_dict(self, state: dict) -> None:
        for name in self._PER_RULE:
            setattr(self, name, state[name].clone())
