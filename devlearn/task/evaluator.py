"""The shared evaluator (design §4; paper 5): every learner is scored here.

A trial gives the learner `task.steps` (300) timesteps. It succeeds when the block first
moves in the goal's direction; it fails when the block first moves in a wrong direction, or
when time runs out. All trials of a checkpoint run side by side in one batched world; the
learner acts greedily. A trial's world stops at its outcome: it is no longer stepped, and the
learner is told (`Learner.end_trials`), so an evaluation costs what its live trials do.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import torch

from devlearn.task.config import TaskConfig
from devlearn.task.goals import block_outcomes, goal_events
from devlearn.task.trials import Trials
from devlearn.world.declaration import world_named
from devlearn.world.world import WorldConfig

if TYPE_CHECKING:
    from devlearn.learner import Learner


@dataclass
class EvaluationResult:
    outcome: torch.Tensor  # [n] +1 success, -1 wrong direction first, 0 time ran out
    steps: torch.Tensor  # [n] timestep of the outcome (the time limit for time-outs)
    block_motion: torch.Tensor  # [n, 2] block displacement from its start at the outcome (or the end)
    trials: Trials
    path: torch.Tensor | None = None  # [steps + 1, n, 4] hx, hy, bx, by at the start and after each step (record=True)

    def trial_path(self, trial: int) -> torch.Tensor:
        """[outcome step + 1, 4]: one row at the start, then one per step until the trial's
        outcome (the time limit for a time-out)."""
        if self.path is None:
            raise ValueError("this evaluation kept no paths; evaluate(..., record=True) keeps them")
        return self.path[: int(self.steps[trial]) + 1, trial]

    @property
    def successes(self) -> int:
        return int((self.outcome == 1).sum())

    @property
    def success_rate(self) -> float:
        return self.successes / len(self.outcome)

    def summary(self) -> dict:
        per_goal = {}
        for i, goal in enumerate(self.trials.goals):
            mask = self.trials.goal == i
            per_goal[goal.name] = {"trials": int(mask.sum()), "successes": int((self.outcome[mask] == 1).sum())}
        return {
            "regime": self.trials.regime,
            "trials": len(self.outcome),
            "successes": self.successes,
            "success_rate": self.success_rate,
            "wrong_direction": int((self.outcome == -1).sum()),
            "timeouts": int((self.outcome == 0).sum()),
            "per_goal": per_goal,
        }


def evaluate(
    learner: Learner,
    trials: Trials,
    world_config: WorldConfig,
    task: TaskConfig | None = None,
    world=None,
    record: bool = False,
) -> EvaluationResult:
    """Run every trial side by side in one batched world (of the declared world
    `world_config.world` names, built here unless given); the learner acts greedily. `record`
    keeps each trial's hand and block positions step by step (trial replays)."""
    task = task or TaskConfig()
    steps, motion_threshold = task.steps, task.motion_threshold
    n = len(trials)
    declared = world_named(world_config.world)
    world = world or declared.task_worlds(n, world_config, trials.seed)
    events = goal_events(trials.goals, declared)
    variables = world.reset(hand_xy=trials.hand, block_xy=trials.block)
    learner.begin_trials()
    learner.reset(torch.ones(n, dtype=torch.bool))
    outcome = torch.zeros(n, dtype=torch.long)
    when = torch.full((n,), steps, dtype=torch.long)
    done = torch.zeros(n, dtype=torch.bool)
    block_columns = declared.indices(["bx", "by"])
    block_start = variables[:, block_columns].clone()
    block_motion = torch.zeros(n, 2, dtype=torch.float64)
    positions = declared.indices(["hx", "hy", "bx", "by"])
    path = [variables[:, positions].clone()] if record else None
    for t in range(1, steps + 1):
        motors = learner.act(variables.clone(), trials.goal, explore=False)
        motors = torch.where(done[:, None], torch.zeros_like(motors), motors)
        live = ~done
        variables = world.step(motors, live)  # a finished trial's world stands still
        now = block_outcomes(variables, trials.goal, events, motion_threshold)
        fresh = live & (now != 0)
        outcome[fresh], when[fresh] = now[fresh], t
        block_motion[live] = variables[live][:, block_columns] - block_start[live]
        done |= fresh
        if fresh.any():
            learner.end_trials(fresh)
        if record:
            path.append(variables[:, positions].clone())
        if done.all():
            break
    return EvaluationResult(outcome, when, block_motion, trials, torch.stack(path) if record else None)
