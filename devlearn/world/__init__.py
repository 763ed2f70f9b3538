"""The arm/block world: MJCF asset + physics (physics.py, arm_block.xml), perception (the 17
variables), the batched world (world.py), the dm_control suite-style environment (suite.py)
and the gymnasium face of the world alone (gym_env.py). Importing it registers nothing:
devlearn/gym_envs.py registers the gymnasium ids."""

from devlearn.world.perception import NAMES, VARIABLES, index  # noqa: F401
