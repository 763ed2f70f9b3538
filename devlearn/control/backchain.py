"""Backchaining (paper section 2; Mugan & Kuipers 2007a): bring about one event.

A motor event is set directly: the motor takes a random real value inside the event's
qualitative value (the landmark itself for a landmark value). Any other event E is brought
about through a rule <C : E1 => E> whose consequent lies inside E: the rule most likely to
succeed in the current state (highest P_r) whose antecedent can itself be brought about,
recursively, down to a motor, at most `depth` rules deep. The answer is the motor command
to hold; the caller holds it until E happens or its time limit passes.

Where no rule chain reaches a motor, an event `v -> a` on a magnitude variable with a
direction-of-change variable v' (cx and cx', d and d', ...) is brought about by moving v
toward a: bringing about `v' -> (0, inf)` if v is below a now, `v' -> (-inf, 0)` if above,
through v''s own rules (the motor -> hand-motion rules the agent learns first). Our choice
(docs/interpretation.md, "The acting agent"): the paper's backchaining reaches only events
some rule predicts, and a position such as "the hand right of the block" is rarely a rule's
consequent, while its direction of change almost always is.
"""

from __future__ import annotations

import numpy as np
import torch

from devlearn.model.context import ContextTables
from devlearn.model.rules import RuleSet
from devlearn.qualitative.quantity_space import QuantitySpaces


def motor_range(spaces: QuantitySpaces, motor: int, code: int, bounds: tuple[float, float]) -> tuple[float, float]:
    """The real values of `motor` a qualitative value stands for, within the motor's physical
    range (an open end of the quantity space stops there)."""
    low, high = spaces.value_range(motor, code)
    return max(low, bounds[0]), min(high, bounds[1])


def sample_motor(
    spaces: QuantitySpaces,
    motor: int,
    low_code: int,
    high_code: int,
    bounds: tuple[float, float],
    generator: torch.Generator,
) -> float:
    """A random real value of `motor` inside the qualitative values low_code..high_code."""
    code = int(torch.randint(low_code, high_code + 1, (), generator=generator))
    low, high = motor_range(spaces, motor, code, bounds)
    if low >= high:  # a landmark value, or an interval outside the motor's range
        return float(min(low, bounds[1]))
    return low + (high - low) * float(torch.rand((), generator=generator, dtype=torch.float64))


class Backchainer:
    def __init__(
        self,
        motors: list[int],
        bounds: tuple[float, float],
        rest: float = 0.0,
        depth: int = 3,
        rates: dict[int, int] | None = None,
    ):
        self.motors = motors
        self.bounds = bounds
        self.rest = rest  # the command of a motor the chain does not set (inside the dead zone)
        self.depth = depth
        self.rates = rates or {}  # magnitude variable -> its direction-of-change variable (empty: rules only)
        # per rule set (the rules change only in a learning pass): each event's predictors, and
        # whether any state could bring it about within d links; a chain search skips a link that
        # none could, so it never searches a dead subtree (its answer, and its draws, are the same)
        self._rules_seen: tuple | None = None
        self._predictors: dict[tuple[int, int, int], torch.Tensor] = {}
        self._possible: dict[tuple[tuple[int, int, int], int], bool] = {}

    def _for(self, rules: RuleSet) -> None:
        """Forget what was read of another rule set (or of this one before it changed)."""
        seen = (id(rules), rules.generation)
        if seen != self._rules_seen:
            self._rules_seen, self._predictors, self._possible = seen, {}, {}

    def predictors(self, rules: RuleSet, event: tuple[int, int, int]) -> torch.Tensor:
        """Rules whose consequent lies inside the event's code range."""
        self._for(rules)
        return self._predictors_of(rules, tuple(int(x) for x in event))

    def _predictors_of(self, rules: RuleSet, event: tuple[int, int, int]) -> torch.Tensor:
        found = self._predictors.get(event)
        if found is None:
            variable, low, high = event
            e2 = rules.e2.numpy()
            found = torch.from_numpy(np.flatnonzero((e2[:, 0] == variable) & (e2[:, 1] >= low) & (e2[:, 2] <= high)))
            self._predictors[event] = found
        return found

    def possible(self, rules: RuleSet, spaces: QuantitySpaces, event: tuple[int, int, int], depth: int) -> bool:
        """Whether some state could bring `event` about within `depth` links: a motor event; a
        predictor whose antecedent could, one link less; or, on a magnitude, its direction of
        change either way (the state decides which). An upper bound of `command`'s reach."""
        self._for(rules)
        return self._possible_of(rules, spaces, event, depth)

    def _possible_of(self, rules: RuleSet, spaces: QuantitySpaces, event: tuple[int, int, int], depth: int) -> bool:
        key = (event, depth)
        known = self._possible.get(key)
        if known is not None:
            return known
        variable = event[0]
        if variable in self.motors:
            found = True
        elif depth == 0:
            found = False
        else:
            self._possible[key] = False  # a cycle through this event adds nothing
            e1 = rules.e1.numpy()
            found = any(
                self._possible_of(rules, spaces, tuple(int(x) for x in e1[r]), depth - 1)
                for r in self._predictors_of(rules, event).tolist()
            )
            rate = self.rates.get(variable)
            if not found and rate is not None:
                found = any(
                    self._possible_of(rules, spaces, (rate, *spaces.codes_with_sign(rate, sign)), depth)
                    for sign in (-1, 1)
                )
        self._possible[key] = found
        return found

    def command(
        self,
        event: tuple[int, int, int],
        rules: RuleSet,
        tables: ContextTables,
        spaces: QuantitySpaces,
        codes: torch.Tensor,
        generator: torch.Generator,
        predicted: torch.Tensor | None = None,
    ) -> torch.Tensor | None:
        """[len(motors)] motor command that brings about `event`, or None if no chain reaches
        a motor. codes: [V] the current qualitative state; predicted: [R] P_r there (computed
        from codes when not given)."""
        if predicted is None and len(rules):
            predicted = tables.predicted(codes)
        self._for(rules)
        return self._command(
            tuple(int(x) for x in event), rules, predicted, spaces, codes, generator, self.depth, set()
        )

    def _command(self, event, rules, predicted, spaces, codes, generator, depth, visited):
        variable, low, high = event
        if variable in self.motors:
            command = torch.full((len(self.motors),), self.rest, dtype=torch.float64)
            command[self.motors.index(variable)] = sample_motor(spaces, variable, low, high, self.bounds, generator)
            return command
        if depth == 0 or predicted is None or event in visited:
            return None
        visited = visited | {event}
        candidates = self._predictors_of(rules, event).numpy()
        # most likely to succeed here first (ties in rule order): a stable sort of -P_r
        order = candidates[np.argsort(-predicted.numpy()[candidates], kind="stable")]
        e1 = rules.e1.numpy()
        for rule in order.tolist():
            antecedent = tuple(int(x) for x in e1[rule])
            if not self._possible_of(rules, spaces, antecedent, depth - 1):
                continue  # no state brings it about: the search below would find nothing
            command = self._command(antecedent, rules, predicted, spaces, codes, generator, depth - 1, visited)
            if command is not None:
                return command
        rate = self.rates.get(variable)
        now = int(codes[variable])
        if rate is None or low <= now <= high:  # no direction to move in (or already there)
            return None
        toward = (rate, *spaces.codes_with_sign(rate, 1 if now < low else -1))
        return self._command(toward, rules, predicted, spaces, codes, generator, depth, visited)
