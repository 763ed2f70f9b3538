"""The evaluation task as environments: a batched torchrl `HitBlockEnv` and the gymnasium
`devlearn/HitBlock-v0` (registered through gymnasium's plugin entry point, pyproject.toml).

Both wrap `devlearn.task.hit_block.HitBlockTask`, so rewards, episode ends and trial draws are
the ones the tile coder trains on. Observation: the 15 sensor variables and the goal
one-hot ("observation", float32). One environment step holds the action for
`action_hold` timesteps (rewards summed; a world whose episode ends mid-hold stops there).
`DiscreteMotors` turns the force pair into a choice among a few (`motor_choices`), for
learners with discrete actions; `HitBlock-v0` takes actions in [-1, 1] (forces / 1000).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Composite, OneHot, Unbounded
from torchrl.envs import EnvBase, Transform

from devlearn.task.config import TaskConfig
from devlearn.task.hit_block import HitBlockTask
from devlearn.world.world import WorldConfig, refuse_non_finite


def motor_choices(geometry, kind: str = "bins", bins: int = 10) -> torch.Tensor:
    """A discrete set of motor commands, [n, 2] forces (ux, uy), for learners that choose:

    bins   the centres of `bins` equal-width bins per motor, every pair (paper 5.1: the tile
           coder's 10 x 10 = 100 actions; with 10 bins the centres at +-100 lie in the dead zone)
    signs  each motor at -full, 0 or +full force: 9 actions, every non-zero one past the dead zone
    """
    if kind == "bins":
        if bins < 1:
            raise ValueError(f"motor bins must be >= 1, got {bins}")
        width = (geometry.motor_high - geometry.motor_low) / bins
        levels = geometry.motor_low + width * (torch.arange(bins, dtype=torch.float64) + 0.5)
    elif kind == "signs":
        levels = torch.tensor([geometry.motor_low, 0.0, geometry.motor_high], dtype=torch.float64)
    else:
        raise ValueError(f"motor choices are 'bins' or 'signs', got {kind!r}")
    return torch.cartesian_prod(levels, levels)


class DiscreteMotors(Transform):
    """The env's action becomes a one-hot choice among the rows of `table` ([n, 2] forces)."""

    def __init__(self, table: torch.Tensor):
        super().__init__(in_keys_inv=["action"], out_keys_inv=["action"])
        self.register_buffer("table", table.to(torch.float32))

    def _inv_apply_transform(self, action: torch.Tensor) -> torch.Tensor:
        return self.table[action.argmax(-1)]

    def transform_input_spec(self, input_spec: Composite) -> Composite:
        forces = input_spec["full_action_spec", "action"]
        n = len(self.table)
        input_spec["full_action_spec", "action"] = OneHot(n, shape=(*forces.shape[:-1], n), dtype=torch.long)
        return input_spec


class HitBlockEnv(EnvBase):
    def __init__(
        self, n_worlds: int, world_config: WorldConfig, task_config: TaskConfig, action_hold: int = 1, seed: int = 0
    ):
        super().__init__(device="cpu", batch_size=torch.Size([n_worlds]))
        if action_hold < 1:
            raise ValueError(f"action_hold must be >= 1, got {action_hold}")
        self.task = HitBlockTask(n_worlds, world_config, task_config, seed=seed)
        self.n_worlds, self.action_hold, self.n_goals = n_worlds, action_hold, len(self.task.goals)
        geometry = self.task.geometry
        size = self.task.observation.size
        self.observation_spec = Composite(
            observation=Unbounded((n_worlds, size), dtype=torch.float32), shape=(n_worlds,)
        )
        self.action_spec = Bounded(geometry.motor_low, geometry.motor_high, (n_worlds, 2), dtype=torch.float32)
        self.reward_spec = Unbounded((n_worlds, 1), dtype=torch.float32)
        self.done_spec = Composite(
            done=Bounded(0, 1, (n_worlds, 1), dtype=torch.bool),
            terminated=Bounded(0, 1, (n_worlds, 1), dtype=torch.bool),
            truncated=Bounded(0, 1, (n_worlds, 1), dtype=torch.bool),
            shape=(n_worlds,),
        )

    def _observation(self) -> torch.Tensor:
        return self.task.observation(self.task.variables, self.task.goal).to(torch.float32)

    def _reset(self, tensordict: TensorDictBase | None, **kwargs) -> TensorDictBase:
        worlds = None
        if tensordict is not None and "_reset" in tensordict.keys():
            worlds = tensordict.get("_reset").reshape(-1)
        self.task.reset(worlds)
        false = torch.zeros(self.n_worlds, 1, dtype=torch.bool)
        return TensorDict(
            {
                "observation": self._observation(),
                "done": false,
                "terminated": false.clone(),
                "truncated": false.clone(),
            },
            batch_size=self.batch_size,
        )

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        motors = tensordict.get("action").detach().to(torch.float64)
        reward = torch.zeros(self.n_worlds, dtype=torch.float64)
        terminated = torch.zeros(self.n_worlds, dtype=torch.bool)
        truncated = torch.zeros(self.n_worlds, dtype=torch.bool)
        for _ in range(self.action_hold):
            ended = terminated | truncated
            step = self.task.step(torch.where(ended[:, None], torch.zeros_like(motors), motors))
            reward += torch.where(ended, torch.zeros_like(step.reward), step.reward)
            terminated |= step.terminated & ~ended
            truncated |= step.truncated & ~ended
            if (terminated | truncated).all():
                break
        done = terminated | truncated
        return TensorDict(
            {
                "observation": self._observation(),
                "reward": reward[:, None].to(torch.float32),
                "done": done[:, None],
                "terminated": terminated[:, None],
                "truncated": truncated[:, None],
            },
            batch_size=self.batch_size,
        )

    def _set_seed(self, seed: int | None) -> None:
        self.task.generator.manual_seed(0 if seed is None else int(seed))


class HitBlockGymEnv(gym.Env):
    """The task for any gymnasium RL library: one world, a regime drawn per episode;
    `reset(options={"hand": (x, y), "block": (x, y), "goal": "left"})` sets a trial.

    Gymnasium's conventions, so that an off-the-shelf library starts outside the dead zone:
    the action is in [-1, 1]^2 (forces = 1000 x action; |action| < 0.3 moves nothing) and the
    observation box is finite (`TaskObservation.bounds`; values outside it are clipped)."""

    metadata = {"render_modes": []}

    def __init__(
        self, action_hold: int = 1, world_config: WorldConfig | None = None, task_config: TaskConfig | None = None
    ):
        self.env = HitBlockEnv(1, world_config or WorldConfig(), task_config or TaskConfig(), action_hold)
        self.goals = self.env.task.goals
        geometry = self.env.task.geometry
        low, high = self.env.task.observation.bounds(geometry)
        self.observation_space = gym.spaces.Box(low.numpy().astype(np.float32), high.numpy().astype(np.float32))
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.force_scale = geometry.motor_high  # action 1 = full force

    def _observation(self) -> np.ndarray:
        observation = self.env._observation()[0].numpy()
        return np.clip(observation, self.observation_space.low, self.observation_space.high)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self.env.task.generator.manual_seed(int(seed))
            self.env.task.world.generator.manual_seed(int(seed))
        options = options or {}
        if options:
            names = [g.name for g in self.goals]
            if options.get("goal") not in names:
                raise ValueError(f"options need hand, block and one of the goals {names}")
            trial = {
                "hand": torch.tensor([options["hand"]], dtype=torch.float64),
                "block": torch.tensor([options["block"]], dtype=torch.float64),
                "goal": torch.tensor([names.index(options["goal"])]),
            }
            self.env.task.reset(trial=trial)
        else:
            self.env.task.reset()
        return self._observation(), {"goal": self.goals[int(self.env.task.goal[0])].name}

    def step(self, action):
        refuse_non_finite(action)  # before the clip, which would turn infinity into full force
        forces = np.clip(np.asarray(action, dtype=np.float32), -1.0, 1.0) * self.force_scale
        td = TensorDict({"action": torch.as_tensor(forces).reshape(1, 2)}, batch_size=[1])
        out = self.env._step(td)
        return (
            self._observation(),
            float(out["reward"][0, 0]),
            bool(out["terminated"][0, 0]),
            bool(out["truncated"][0, 0]),
            {},
        )
