"""The arm/block world: MJCF asset + physics, perception, dm_control task, torchrl and
gymnasium environments. Importing it registers `devlearn/ArmBlock-v0` (the world) and
`devlearn/HitBlock-v0` (the evaluation task) with gymnasium."""

import gymnasium

from devlearn.world.perception import NAMES, VARIABLES, index  # noqa: F401

if "devlearn/ArmBlock-v0" not in gymnasium.registry:
    gymnasium.register(
        id="devlearn/ArmBlock-v0",
        entry_point="devlearn.world.gym_env:ArmBlockGymEnv",
        max_episode_steps=1000,
    )

if "devlearn/HitBlock-v0" not in gymnasium.registry:
    gymnasium.register(id="devlearn/HitBlock-v0", entry_point="devlearn.world.hit_env:HitBlockGymEnv")
