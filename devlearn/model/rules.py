"""Rules r = <C : E1 => E2> (paper 2), all held in tensors indexed by rule number.

A rule's events are inclusive ranges of qualitative codes on one variable, (var, low,
high): an atomic event is a range of one code; when a landmark splits a value the range
widens so the rule keeps its meaning. Each activation (E1 fires) is stored with the real
values of every variable and whether E2 followed within the window (`succeeds(r)`); the
last `memory` activations are kept (paper 2: 200). From them come new landmarks (Fayyad-Irani
cutpoints, here) and the context C, its CPT Pr(succeeds | C), the best reliability and
Good(CPT) = {q : Pr > theta_sr} (paper eq. 1): devlearn/model/context.py.
"""

from __future__ import annotations

import torch

from devlearn.qualitative.cutpoint import best_cutpoints
from devlearn.qualitative.quantity_space import Insertion


class RuleSet:
    def __init__(self, n_variables: int, memory: int, max_context: int, tau: int = 20):
        self.n_variables, self.memory, self.max_context, self.tau = n_variables, memory, max_context, tau
        self.uid = torch.zeros(0, dtype=torch.long)  # a rule's name for life (indices shift when rules drop)
        self.next_uid = 0
        # best reliability at each of the last tau activations (paper eq. 2: I_r = brel_t - brel_{t - tau})
        self.reliability_log = torch.zeros(0, tau, dtype=torch.float64)
        self.generation = 0  # bumped whenever the rules' events change (add, keep, remap, load): caches key on it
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
        # its activation count when it last stood reliable (rules.judge_since_reliable)
        self.reliable_at = torch.zeros(0, dtype=torch.long)

    def __len__(self) -> int:
        return len(self.e1)

    _PER_RULE = (
        "uid",
        "e1",
        "e2",
        "context",
        "values",
        "success",
        "stored",
        "pointer",
        "activations",
        "successes",
        "since_search",
        "best_reliability",
        "born",
        "reliability_log",
        "reliable_at",
    )

    def add(self, e1: torch.Tensor, e2: torch.Tensor, timestep: int) -> None:
        self.generation += 1
        n = len(e1)
        self.uid = torch.cat([self.uid, torch.arange(self.next_uid, self.next_uid + n)])
        self.next_uid += n
        self.reliability_log = torch.cat([self.reliability_log, torch.zeros(n, self.tau, dtype=torch.float64)])
        self.e1 = torch.cat([self.e1, e1])
        self.e2 = torch.cat([self.e2, e2])
        self.context = torch.cat([self.context, torch.full((n, self.max_context), -1, dtype=torch.long)])
        self.values = torch.cat([self.values, torch.zeros(n, self.memory, self.n_variables, dtype=torch.float32)])
        self.success = torch.cat([self.success, torch.zeros(n, self.memory, dtype=torch.bool)])
        for name in ("stored", "pointer", "activations", "successes", "since_search", "reliable_at"):
            setattr(self, name, torch.cat([getattr(self, name), torch.zeros(n, dtype=torch.long)]))
        self.best_reliability = torch.cat([self.best_reliability, torch.zeros(n, dtype=torch.float64)])
        self.born = torch.cat([self.born, torch.full((n,), timestep, dtype=torch.long)])

    def keep(self, mask: torch.Tensor) -> None:
        self.generation += 1
        for name in self._PER_RULE:
            setattr(self, name, getattr(self, name)[mask])

    # -- events over a chunk
    @staticmethod
    def entered(codes: torch.Tensor, events: torch.Tensor) -> torch.Tensor:
        """codes [T + 1, V], events [R, 3] -> [T, R] bool: the variable entered the range."""
        series = codes[:, events[:, 0]]  # [T + 1, R]
        inside = (series >= events[:, 1]) & (series <= events[:, 2])
        return inside[1:] & ~inside[:-1]

    def record(
        self,
        activated: torch.Tensor,
        succeeded: torch.Tensor,
        values: torch.Tensor,
        before: torch.Tensor | None = None,
        from_before: torch.Tensor | None = None,
    ) -> None:
        """Store activations: activated/succeeded [T, R] bool, values [T, V] real values at the
        step E1 is seen; before [T, V] the values a step earlier, stored instead for the rules
        where from_before [R] is True."""
        if not activated.any():
            return
        rank = activated.long().cumsum(0) - 1  # order of each activation within its rule
        steps, rules = activated.nonzero(as_tuple=True)
        slots = (self.pointer[rules] + rank[steps, rules]) % self.memory
        number = self.activations[rules] + rank[steps, rules]
        self.reliability_log[rules, number % self.tau] = self.best_reliability[rules]
        stored = values[steps]
        if from_before is not None:
            stored = torch.where(from_before[rules][:, None], before[steps], stored)
        self.values[rules, slots] = stored.to(torch.float32)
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

    def cutpoints(
        self, rules: list[int], variables: list[int] | None = None
    ) -> dict[int, list[tuple[float, int, float]]]:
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
                found[rule] = sorted(
                    ((float(gain[i, j]), variables[j], float(cut[i, j])) for j in ok.nonzero().reshape(-1).tolist()),
                    reverse=True,
                )
        return found

    def remap(self, insertion: Insertion) -> None:
        self.generation += 1
        for events in (self.e1, self.e2):
            on = events[:, 0] == insertion.variable
            for r in on.nonzero().reshape(-1).tolist():
                events[r, 1], events[r, 2] = insertion.new_range(int(events[r, 1]), int(events[r, 2]))

    def state_dict(self) -> dict:
        return {**{name: getattr(self, name).clone() for name in self._PER_RULE}, "next_uid": self.next_uid}

    def load_state_dict(self, state: dict) -> None:
        self.generation += 1
        from devlearn.checkpoints import expect_shape

        state = {"reliable_at": torch.zeros(len(state["uid"]), dtype=torch.long), **state}  # older checkpoints
        for name in self._PER_RULE:  # a row per rule; the other axes as this configuration makes them
            expect_shape(f"rules.{name}", state[name], (len(state["uid"]), *getattr(self, name).shape[1:]))
        for name in self._PER_RULE:
            setattr(self, name, state[name].clone())
        self.next_uid = int(state["next_uid"])
