"""The worlds. A world is a declaration (declaration.py: its variables, their kinds and spans,
its geometry and batched world); `env.world` names one. The arm/block world, the default
(arm_block.py declares it): MJCF asset + physics (physics.py, arm_block.xml), perception (the
17 variables), the batched world (world.py), the dm_control suite-style environment
(suite.py) and the gymnasium face of the world alone (gym_env.py). The serial arm's asset and
kinematics (serial_arm.xml, serial_kinematics.py). Importing it registers nothing:
devlearn/gym_envs.py registers the gymnasium ids."""

from devlearn.world.perception import NAMES, VARIABLES, index  # noqa: F401
