"""The evaluation task as a batched RL problem, for learners trained on the task itself.

N worlds each run episodes: at an episode's start a regime is drawn at random (paper 5:
"a goal selection regime was randomly chosen at the beginning of each episode"), then a
trial of that regime (block, hand start, goal) exactly as the evaluator draws them. The
episode ends as a trial does: success (the block first moves in the goal direction),
failure (a wrong direction first) or the time limit (a truncation, not a terminal state).
Trials, goals and rewards come from one `TaskConfig` (conf/task). The tile coder, PPO and
the environments of devlearn/task/envs.py all use this one class.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from devlearn.task.config import TaskConfig
from devlearn.task.goals import block_outcomes, goal_events
from devlearn.task.trials import draw_trials
from devlearn.world.declaration import WorldDeclaration, world_named
from devlearn.world.physics import Geometry
from devlearn.world.placement import Placement
from devlearn.world.world import WorldConfig


class TaskObservation:
    """The observation of the learners trained on the task: the world's sensors (every variable
    but the motors, in its declaration's order; the arm/block world's 15) and the goal, one-hot."""

    def __init__(self, world: WorldDeclaration, n_goals: int):
        self.sensors = [i for i, v in enumerate(world.variables) if v.kind != "motor"]
        self.names = [world.variables[i].name for i in self.sensors]
        self.n_goals = n_goals
        self.size = len(self.sensors) + n_goals  # the sensors plus one slot per goal

    def __call__(self, variables: torch.Tensor, goals: torch.Tensor) -> torch.Tensor:
        one_hot = torch.nn.functional.one_hot(goals.long(), self.n_goals).to(variables.dtype)
        return torch.cat([variables[:, self.sensors], one_hot], dim=1)

    def bounds(self, geometry: Geometry) -> tuple[torch.Tensor, torch.Tensor]:
        """Finite (low, high) of the observation, for libraries that want a bounded box: the hand
        in its reach, the block on the tray (an episode ends at its first motion), the relation
        their difference, a per-step change no larger than its variable's span, goal slots in [0, 1]."""
        low, high = hand_block_bounds(geometry)
        lows = torch.tensor([low[n] for n in self.names] + [0.0] * self.n_goals, dtype=torch.float64)
        highs = torch.tensor([high[n] for n in self.names] + [1.0] * self.n_goals, dtype=torch.float64)
        return lows, highs


def hand_block_bounds(geometry: Geometry) -> tuple[dict[str, float], dict[str, float]]:
    """Where the hand, the block, their relation, the joint angles (a serial arm's) and the
    changes of each can lie, by name."""
    low, high = {}, {}
    hand_low, hand_high = geometry.hand_box()
    for axis, (h, b) in enumerate((("hx", "bx"), ("hy", "by"))):
        low[h], high[h] = hand_low[axis], hand_high[axis]
        low[b], high[b] = (
            -geometry.tray_half[axis] - geometry.block_half,
            geometry.tray_half[axis] + geometry.block_half,
        )
        c = "cx" if axis == 0 else "cy"
        low[c], high[c] = low[h] - high[b], high[h] - low[b]
    low["d"], high["d"] = 0.0, float(torch.tensor([high["cx"] - low["cx"], high["cy"] - low["cy"]]).norm())
    low["ba"], high["ba"] = 0.0, 1.0
    for name, (joint_low, joint_high) in geometry.joint_ranges.items():
        low[name], high[name] = joint_low, joint_high
    for name in ("hx", "hy", "bx", "by", "cx", "cy", "d", *geometry.joint_ranges):
        span = high[name] - low[name]
        low[f"{name}_dot"], high[f"{name}_dot"] = -span, span
    return low, high


@dataclass
class TaskStep:
    variables: torch.Tensor  # [N, V] after the step
    reward: torch.Tensor  # [N] float64
    terminated: torch.Tensor  # [N] bool: success or wrong direction
    truncated: torch.Tensor  # [N] bool: the time limit, not terminated
    outcome: torch.Tensor  # [N] +1 / -1 / 0 this step


class HitBlockTask:
    def __init__(self, n_worlds: int, world_config: WorldConfig, config: TaskConfig, seed: int = 0):
        self.declaration = world_named(world_config.world)
        self.world = self.declaration.task_worlds(n_worlds, world_config, seed)
        self.geometry: Geometry = self.world.geometry
        self.goals, self.config, self.n_worlds = config.goal_list(), config, n_worlds
        self.events = goal_events(self.goals, self.declaration)
        self.observation = TaskObservation(self.declaration, len(self.goals))
        self.generator = torch.Generator().manual_seed(seed + 7919)
        self.placement = Placement(self.geometry, world_config.placement_margin, world_config.start_gap)
        self.goal = torch.zeros(n_worlds, dtype=torch.long)
        self.regime = torch.zeros(n_worlds, dtype=torch.long)  # index into config.regimes
        self.elapsed = torch.zeros(n_worlds, dtype=torch.long)

    @property
    def variables(self) -> torch.Tensor:
        return self.world.variables

    def reset(self, worlds: torch.Tensor | None = None, trial: dict | None = None) -> torch.Tensor:
        """Start new episodes in `worlds` ([N] bool; all by default). `trial` may fix them:
        {"hand": [k, 2], "block": [k, 2], "goal": [k]} for the k worlds reset."""
        worlds = torch.ones(self.n_worlds, dtype=torch.bool) if worlds is None else worlds
        rows = worlds.nonzero().reshape(-1)
        if len(rows) == 0:
            return self.variables
        if trial is not None:
            hand, block, goal = (torch.as_tensor(trial[k]) for k in ("hand", "block", "goal"))
        else:
            regime = torch.randint(len(self.config.regimes), (len(rows),), generator=self.generator)
            hand = torch.empty(len(rows), 2, dtype=torch.float64)
            block, goal = torch.empty_like(hand), torch.empty(len(rows), dtype=torch.long)
            for r, name in enumerate(self.config.regimes):
                mine = regime == r
                if mine.any():
                    hand[mine], block[mine], goal[mine] = draw_trials(
                        self.generator,
                        name,
                        int(mine.sum()),
                        self.goals,
                        self.geometry,
                        self.placement,
                        self.config.approach_margin,
                    )
            self.regime[rows] = regime
        self.goal[rows] = goal.long()
        self.elapsed[rows] = 0
        return self.world.reset(rows, hand_xy=hand, block_xy=block)

    def step(self, motors: torch.Tensor) -> TaskStep:
        variables = self.world.step(motors)
        self.elapsed += 1
        outcome = block_outcomes(variables, self.goal, self.events, self.config.motion_threshold)
        reward = torch.full((self.n_worlds,), self.config.step_reward, dtype=torch.float64)
        reward = torch.where(outcome == 1, self.config.success_reward, reward)
        reward = torch.where(outcome == -1, self.config.wrong_reward, reward)
        terminated = outcome != 0
        truncated = (~terminated) & (self.elapsed >= self.config.steps)
        return TaskStep(variables, reward, terminated, truncated, outcome)

    def state_dict(self) -> dict:
        return {"generator": self.generator.get_state(), "world_generator": self.world.generator.get_state()}

    def load_state_dict(self, state: dict) -> None:
        self.generator.set_state(state["generator"])
        self.world.generator.set_state(state["world_generator"])
