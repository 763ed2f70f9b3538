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


class ContextTables:
    """CPT(r) = Pr(succeeds(r) | C) of every rule at once, from its stored activations.

    Cells are the joint qualitative values of the context (mixed radix, the first context
    variable most significant); all rules' cells lie in one flat tensor at per-rule
    offsets, so the predicted reliability P_r of every rule in the current state (paper
    eq. 3) and membership of Good(CPT(r)) (eq. 1) are one gather. Built once per learning
    pass; a cell with fewer than `min_count` activations is unknown (NaN), and P_r there
    falls back to the rule's overall estimate."""

    def __init__(self, rules: "RuleSet", spaces: QuantitySpaces, min_count: int, subset: list[int] | None = None):
        # subset: the tables of those rules only (table i is rule subset[i])
        pick = slice(None) if subset is None else torch.tensor(subset, dtype=torch.long)
        context, stored = rules.context[pick], rules.stored[pick]
        n_rules, memory = len(context), rules.memory
        present = context >= 0  # [R, C]
        self.context = context.clamp(min=0)
        self.present = present
        self.sizes = torch.where(present, spaces.n_values()[self.context], torch.ones_like(self.context))
        strides = torch.ones_like(self.sizes)
        for i in range(self.sizes.shape[1] - 2, -1, -1):
            strides[:, i] = strides[:, i + 1] * self.sizes[:, i + 1]
        self.strides = strides
        self.cells = self.sizes.prod(dim=1)
        self.offsets = self.cells.cumsum(0) - self.cells
        total = int(self.cells.sum()) if n_rules else 0
        values = rules.values[pick].gather(2, self.context[:, None, :].expand(n_rules, memory, -1))  # [R, M, C]
        width = self.context.shape[1]
        codes = spaces.code_rows(values.transpose(1, 2).reshape(n_rules * width, memory), self.context.reshape(-1))
        codes = codes.reshape(n_rules, width, memory).transpose(1, 2) * present[:, None, :]
        cell = (codes * strides[:, None, :]).sum(-1) + self.offsets[:, None]  # [R, M]
        stored = torch.arange(memory)[None, :] < stored[:, None]
        success = rules.success[pick][stored].to(torch.float64)
        self.counts = torch.bincount(cell[stored], minlength=total).to(torch.float64)
        self.wins = torch.bincount(cell[stored], weights=success, minlength=total)
        estimate = reliability_estimate(self.wins, self.counts)
        self.probability = torch.where(self.counts >= min_count, estimate, torch.full_like(estimate, float("nan")))
        self.overall = reliability_estimate(rules.successes[pick].to(torch.float64), rules.activations[pick].to(torch.float64))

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

    def in_good(self, codes: torch.Tensor, theta: float) -> torch.Tensor:
        """[V] codes -> [R] bool: the state lies in Good(CPT(r)) (an empty context: the rule's
        one cell)."""
        return self.probability[self.offsets + self.cell(codes)] > theta

    def good_mask(self, rule: int, theta: float) -> torch.Tensor:
        """[cells] bool: Good(CPT(r)) = {q : Pr(succeeds(r) | q) > theta_sr} (paper eq. 1)."""
        start = int(self.offsets[rule])
        return self.probability[start:start + int(self.cells[rule])] > theta

    def cell_codes(self, rule: int, cell: int) -> list[int]:
        """The context codes of one cell of a rule's table."""
        n = int(self.present[rule].sum())
        return [(cell // int(self.strides[rule, i])) % int(self.sizes[rule, i]) for i in range(n)]

    def best(self) -> torch.Tensor:
        """[R] best reliability of each rule's current context: its best known cell, or the
        estimate over all its stored activations when no cell has enough."""
        owner = torch.repeat_interleave(torch.arange(len(self.cells)), self.cells)
        known = torch.nan_to_num(self.probability, nan=-1.0)
        best = torch.full((len(self.cells),), -1.0, dtype=torch.float64).scatter_reduce(0, owner, known, "amax")
        counts = torch.zeros(len(self.cells), dtype=torch.float64).index_add_(0, owner, self.counts)
        wins = torch.zeros(len(self.cells), dtype=torch.float64).index_add_(0, owner, self.wins)
        return torch.where(best < 0, reliability_estimate(wins, counts), best)

    def good(self, rule: int, theta: float) -> list[list[int]]:
        """Good(CPT(r)) as lists of context codes."""
        return [self.cell_codes(rule, c) for c in self.good_mask(rule, theta).nonzero().reshape(-1).tolist()]


class RuleSet:
    def __init__(self, n_variables: int, memory: int, max_context: int, tau: int = 20):
        self.n_variables, self.memory, self.max_context, self.tau = n_variables, memory, max_context, tau
        self.uid = torch.zeros(0, dtype=torch.long)  # a rule's name for life (indices shift when rules drop)
        self.next_uid = 0
        # best reliability at each of the last tau activations (paper eq. 2: I_r = brel_t - brel_{t - tau})
        self.reliability_log = torch.zeros(0, tau, dtype=torch.float64)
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

    _PER_RULE = ("uid", "e1", "e2", "context", "values", "success", "stored", "pointer", "activations",
                 "successes", "since_search", "best_reliability", "born", "reliability_log")

    def add(self, e1: torch.Tensor, e2: torch.Tensor, timestep: int) -> None:
        n = len(e1)
        self.uid = torch.cat([self.uid, torch.arange(self.next_uid, self.next_uid + n)])
        self.next_uid += n
        self.reliability_log = torch.cat([self.reliability_log, torch.zeros(n, self.tau, dtype=torch.float64)])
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
        number = self.activations[rules] + rank[steps, rules]
        self.reliability_log[rules, number % self.tau] = self.best_reliability[rules]
        self.values[rules, slots] = values[steps].to(torch.float32)
        self.success[rules, slots] = succeeded[steps, rules]
        counts = activated.sum(0)
        self.pointer = (self.pointer + counts) % self.memory
        self.stored = (self.stored + counts).clamp(max=self.memory)
        self.activations += counts
        self.successes += (activated & succeeded).sum(0)
        self.since_search += counts

    # -- what a rule's activations say
    def improvement(self) -> torch.Tensor:
        """[R] I_r = brel_t - brel_{t - tau} (paper eq. 2); a rule younger than tau activations
        is measured from 0, so a new rule looks like progress."""
        then = self.reliability_log.gather(1, (self.activations % self.tau)[:, None]).squeeze(1)
        return self.best_reliability - torch.where(self.activations >= self.tau, then, torch.zeros_like(then))

    def samples(self, rule: int) -> tuple[torch.Tensor, torch.Tensor]:
        n = int(self.stored[rule])
        return self.values[rule, :n].to(torch.float64), self.success[rule, :n]

    def context_of(self, rule: int) -> list[int]:
        return [int(v) for v in self.context[rule] if v >= 0]

    def tables(self, spaces: QuantitySpaces, min_count: int, subset: list[int] | None = None) -> ContextTables:
        return ContextTables(self, spaces, min_count, subset)

    def learn_contexts(self, rules: list[int], spaces: QuantitySpaces, allowed: torch.Tensor, min_count: int,
                       min_gain: float, batch: int = 32) -> torch.Tensor:
        """Grow each rule's context greedily (from empty) with the variable that most raises
        its best reliability, while the gain is at least `min_gain` (allowed [K, V]: the
        candidate variables of each rule). Rules with the same number of stored activations
        are scored together, `batch` at a time, one bincount per greedy step.

        A rule keeps the context it has unless the new one is better by `min_gain` on the
        same activations (our choice): contexts that flip on noise would re-pose the rule's
        RL problem over another state space each time."""
        result = torch.zeros(len(rules), dtype=torch.float64)
        previous = self.context[rules].clone()
        previous_best = self.tables(spaces, min_count, rules).best()
        groups: dict[int, list[int]] = {}
        for position, rule in enumerate(rules):
            groups.setdefault(int(self.stored[rule]), []).append(position)
        sizes = spaces.n_values()
        for n, positions in groups.items():
            for start in range(0, len(positions), batch):
                chunk = positions[start:start + batch]
                result[chunk] = self._learn_contexts([rules[p] for p in chunk], n, spaces, sizes,
                                                     allowed[chunk], min_count, min_gain)
        had = (previous >= 0).any(dim=1)
        changed = (self.context[rules] != previous).any(dim=1)
        keep = had & changed & (result < previous_best + min_gain)
        if keep.any():
            kept = torch.tensor(rules)[keep]
            self.context[kept] = previous[keep]
            self.best_reliability[kept] = previous_best[keep]
            result[keep] = previous_best[keep]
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
        for r, rule in enumerate(rules):
            self.context[rule] = -1
            if contexts[r]:
                self.context[rule, : len(contexts[r])] = torch.tensor(contexts[r])
            self.best_reliability[rule] = best[r]
        return best

    def cutpoints(self, rules: list[int], variables: list[int] | None = None) -> dict[int, list[tuple[float, int, float]]]:
        """Accepted Fayyad-Irani cuts of each rule's activations on `variables` (all by
        default), best first: {rule: [(gain, variable, value), ...]}. Rules with the same
        number of activations go in one batch."""
        variables = list(range(self.n_variables)) if variables is None else list(variables)
        found: dict[int, list] = {}
        groups: dict[int, list[int]] = {}
        for rule in rules:
            groups.setdefault(int(self.stored[rule]), []).append(rule)
        for n, members in groups.items():
            values = self.values[members, :n][:, :, variables].to(torch.float64)
            success = self.success[members, :n]
            cut, gain, accepted = best_cutpoints(values, success)
            mixed = success.any(dim=1) & ~success.all(dim=1)
            for i, rule in enumerate(members):
                ok = accepted[i] & mixed[i]
                found[rule] = sorted(((float(gain[i, j]), variables[j], float(cut[i, j]))
                                      for j in ok.nonzero().reshape(-1).tolist()), reverse=True)
        return found

    def remap(self, insertion: Insertion) -> None:
        for events in (self.e1, self.e2):
            on = events[:, 0] == insertion.variable
            for r in on.nonzero().reshape(-1).tolist():
                events[r, 1], events[r, 2] = insertion.new_range(int(events[r, 1]), int(events[r, 2]))

    def state_dict(self) -> dict:
        return {**{name: getattr(self, name).clone() for name in self._PER_RULE}, "next_uid": self.next_uid}

    def load_state_dict(self, state: dict) -> None:
        for name in self._PER_RULE:
            setattr(self, name, state[name].clone())
        self.next_uid = int(state["next_uid"])
