"""Goals as data (design §4): a goal names the block motion it asks for and the motions that
count as wrong; `block_outcomes` says, step by step, which of them fired.

An event (variable, sign) fires when sign * variable exceeds the motion threshold, e.g.
("bx_dot", -1): the block moves left. A goal added in conf/task is a goal everywhere: the
evaluator scores it, the task learners train on it, the autonomous agent receives it as an
event.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import torch

from devlearn.world.declaration import WorldDeclaration


@dataclass(frozen=True)
class Goal:
    """A task goal as data: the target event and the block motions that count as wrong."""

    name: str
    target: tuple[str, int]
    wrong: tuple[tuple[str, int], ...]

    @property
    def direction(self) -> tuple[float, float]:
        """Unit vector of the block motion the goal asks for (for geometric predicates)."""
        variable, sign = self.target
        axes = {"bx_dot": (1.0, 0.0), "by_dot": (0.0, 1.0)}
        if variable not in axes:
            raise ValueError(
                f"goal {self.name!r}: geometric filters need a block-motion target (bx_dot or by_dot), got {variable!r}"
            )
        return (sign * axes[variable][0], sign * axes[variable][1])


def _goal_event(goal: str, pair, what: str) -> tuple[str, int]:
    if isinstance(pair, (str, bytes)) or not isinstance(pair, Sequence) or len(pair) != 2:
        raise ValueError(f"goal {goal!r}: {what} must be [variable, sign], e.g. [bx_dot, -1]; got {pair!r}")
    variable, sign = pair
    if sign not in (-1, 1):
        raise ValueError(f"goal {goal!r}: {what} sign must be -1 or 1, got {sign!r}")
    return (str(variable), int(sign))


def goals_from_config(goals: Mapping[str, Mapping]) -> list[Goal]:
    """Goals from config entries {name: {target: [var, sign], wrong: [[var, sign], ...]}}."""
    parsed = []
    for name, entry in goals.items():
        missing = [key for key in ("target", "wrong") if not isinstance(entry, Mapping) or key not in entry]
        if missing:
            raise ValueError(f"goal {name!r} needs a target and a list of wrong motions; it lacks {', '.join(missing)}")
        target = _goal_event(name, entry["target"], "target")
        parsed.append(Goal(name, target, tuple(_goal_event(name, w, "wrong") for w in entry["wrong"])))
    if not parsed:
        raise ValueError("no goals configured")
    return parsed


def select_goals(goals: Sequence[Goal], names: Sequence[str] | None) -> list[Goal]:
    if not names:
        return list(goals)
    by_name = {g.name: g for g in goals}
    unknown = [n for n in names if n not in by_name]
    if unknown:
        raise ValueError(f"unknown goal {unknown[0]!r}; the goals are {', '.join(by_name)}")
    return [by_name[n] for n in names]


@dataclass(frozen=True)
class GoalEvents:
    """The goals' events in one world's columns: [G, 1 + W] variable columns and signs,
    column 0 the target event (a sign of 0 pads: it never fires)."""

    columns: torch.Tensor
    signs: torch.Tensor


def goal_events(goals: Sequence[Goal], world: WorldDeclaration) -> GoalEvents:
    """The goals' events in `world`'s variables; a clear error for a variable it does not have."""
    width = 1 + max(len(g.wrong) for g in goals)
    columns = torch.zeros(len(goals), width, dtype=torch.long)
    signs = torch.zeros(len(goals), width, dtype=torch.float64)
    for i, goal in enumerate(goals):
        for j, (variable, sign) in enumerate((goal.target, *goal.wrong)):
            columns[i, j] = world.index(variable)
            signs[i, j] = sign
    return GoalEvents(columns, signs)


def block_outcomes(variables: torch.Tensor, goal: torch.Tensor, events: GoalEvents, threshold: float) -> torch.Tensor:
    """[N] +1 the target event fired, -1 a wrong one did, 0 neither, at this step.

    Events fire when sign * value > threshold; if several fire at once, the largest wins.
    """
    columns, signs = events.columns, events.signs
    values = torch.gather(variables, 1, columns[goal]) * signs[goal]
    fired = values > threshold
    winner = values.masked_fill(~fired, float("-inf")).argmax(dim=1)
    outcome = torch.where(winner == 0, 1, -1)
    return torch.where(fired.any(dim=1), outcome, torch.zeros_like(outcome))
