"""The arm/block world as a dm_control suite-style environment: MJCF asset + a small Task.

Physics (the asset) and task logic (placement, motor clipping, perception) stay apart;
the Task reuses the same perception and placement code as the batched world, so the
dm_control environment and `ArmBlockWorld` produce the same numbers for the same motors
(a test checks this). The world itself sets no task, so the reward is always 0.
"""

from __future__ import annotations

import collections
import os

# Nothing here renders; without this dm_control probes GLFW and warns on headless machines.
os.environ.setdefault("MUJOCO_GL", "disable")

import numpy as np  # noqa: E402
import torch  # noqa: E402
from dm_control import mujoco as dm_mujoco
from dm_control.rl import control
from dm_control.suite import base

from devlearn.world import perception
from devlearn.world.physics import ASSET_PATH, BLOCK_X, BLOCK_Z, HAND_X, Geometry
from devlearn.world.placement import Placement
from devlearn.world.world import WorldConfig, clip_motors


class Physics(dm_mujoco.Physics):
    """Physics with the world's positions in the batched world's qpos layout."""

    def positions(self) -> np.ndarray:
        return self.data.qpos.copy()


class ArmBlockTask(base.Task):
    """Places block and hand at random within reach; observes the 17 variables by name."""

    def __init__(self, config: WorldConfig | None = None, random=None):
        super().__init__(random=random)
        self.config = config or WorldConfig()
        self._previous: torch.Tensor | None = None
        self._motors = np.zeros(2)
        self._geometry: Geometry | None = None

    def initialize_episode(self, physics: Physics) -> None:
        self._geometry = Geometry.from_model(physics.model.ptr)
        generator = torch.Generator().manual_seed(int(self.random.randint(2**31 - 1)))
        placement = Placement(self._geometry, self.config.placement_margin, self.config.start_gap)
        hand, block = placement.draw(1, generator)
        with physics.reset_context():
            physics.data.qpos[HAND_X : HAND_X + 2] = hand[0].numpy()
            physics.data.qpos[BLOCK_X : BLOCK_X + 2] = block[0].numpy()
            physics.data.qpos[BLOCK_Z] = 0.0
        self._motors = np.zeros(2)
        self._previous = None
        self._previous = self._variables(physics)  # at a reset the changes read 0

    def before_step(self, action, physics: Physics) -> None:
        self._motors = clip_motors(np.asarray(action).reshape(1, 2), self._geometry, 1)[0].numpy()
        physics.set_control(self._motors)

    def after_step(self, physics: Physics) -> None:
        self._previous = self._variables(physics)

    def _variables(self, physics: Physics) -> torch.Tensor:
        qpos = torch.from_numpy(physics.positions())[None]
        motors = torch.from_numpy(self._motors)[None]
        return perception.perceive(qpos, motors, self._previous, self._geometry)

    def get_observation(self, physics: Physics):
        values = self._previous  # the variables of the step just taken
        return collections.OrderedDict(
            (name, np.array([values[0, i].item()])) for i, name in enumerate(perception.NAMES)
        )

    def get_reward(self, physics: Physics) -> float:
        return 0.0


def make_environment(config: WorldConfig | None = None, seed: int | None = 0, time_limit: float = float("inf")):
    """A dm_control `control.Environment` for one arm/block world."""
    config = config or WorldConfig()
    physics = Physics.from_xml_path(str(ASSET_PATH))
    task = ArmBlockTask(config, random=seed)
    return control.Environment(physics, task, time_limit=time_limit, control_timestep=config.control_timestep)
