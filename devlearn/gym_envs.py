"""The gymnasium ids, registered when this module is imported:

  devlearn/ArmBlock-v0   the world alone (no task, reward 0), devlearn.world.gym_env
  devlearn/HitBlock-v0   the evaluation task (goal in the observation), devlearn.task.envs

Gymnasium's own "module:id" form imports it for you, so no import statement is needed:
`gymnasium.make("devlearn.gym_envs:devlearn/HitBlock-v0")`. (Gymnasium 1.x no longer loads
plugin entry points, so an installed package cannot register ids without being imported.)
"""

import gymnasium

if "devlearn/ArmBlock-v0" not in gymnasium.registry:
    gymnasium.register(
        id="devlearn/ArmBlock-v0", entry_point="devlearn.world.gym_env:ArmBlockGymEnv", max_episode_steps=1000
    )

if "devlearn/HitBlock-v0" not in gymnasium.registry:
    gymnasium.register(id="devlearn/HitBlock-v0", entry_point="devlearn.task.envs:HitBlockGymEnv")
