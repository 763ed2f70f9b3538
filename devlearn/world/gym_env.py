"""The arm/block world as a gymnasium environment, registered as `devlearn/ArmBlock-v0`.

One world (the batched `ArmBlockWorld` with N = 1). Observations are a Dict with every
variable by name (shape (1,)); the action is the motor force pair in [-1000, 1000]^2.
The world sets no task: the reward is 0 and episodes end only by the registered time
limit. `reset(options={"hand": (x, y), "block": (x, y)})` places hand and block.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch

from devlearn.world import perception
from devlearn.world.world import ArmBlockWorld, WorldConfig


def observation_space(geometry) -> gym.spaces.Dict:
    return gym.spaces.Dict(
        {
            variable.name: gym.spaces.Box(*perception.bounds(variable, geometry), (1,), np.float64)
            for variable in perception.VARIABLES
        }
    )


def observation_dict(variables: torch.Tensor) -> dict[str, np.ndarray]:
    row = variables[0].numpy()
    return {name: row[i : i + 1].copy() for i, name in enumerate(perception.NAMES)}


class ArmBlockGymEnv(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self, config: WorldConfig | dict | None = None):
        config = WorldConfig(**config) if isinstance(config, dict) else config
        self.world = ArmBlockWorld(1, config)
        geometry = self.world.geometry
        self.observation_space = observation_space(geometry)
        self.action_space = gym.spaces.Box(geometry.motor_low, geometry.motor_high, (2,), np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self.world.generator.manual_seed(int(seed))
        options = options or {}
        hand, block = options.get("hand"), options.get("block")
        variables = self.world.reset(
            hand_xy=None if hand is None else torch.tensor([hand], dtype=torch.float64),
            block_xy=None if block is None else torch.tensor([block], dtype=torch.float64),
        )
        return observation_dict(variables), {}

    def step(self, action):
        variables = self.world.step(torch.as_tensor(np.asarray(action, dtype=np.float64)).reshape(1, 2))
        return observation_dict(variables), 0.0, False, False, {}

    def close(self) -> None:
        self.world.close()
