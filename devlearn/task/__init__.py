"""The evaluation task in one place (design §4; paper 5): hit the block left, right or forward.

config.py     TaskConfig: goals, trial length, success rule, rewards (conf/task)
goals.py      goals as data and the block-motion events that decide a trial
trials.py     the regimes' geometric filters and the seeded trial sets every learner meets
evaluator.py  the shared evaluator: all trials of a checkpoint in one batched world
hit_block.py  the task as a batched RL problem, for the learners trained on it
envs.py       the same as a torchrl EnvBase and the gymnasium `devlearn/HitBlock-v0`
"""

from devlearn.task.config import PAPER_GOALS, REGIMES, TaskConfig
from devlearn.task.goals import Goal, GoalEvents, block_outcomes, goal_events, goals_from_config, select_goals

__all__ = [
    "PAPER_GOALS",
    "REGIMES",
    "TaskConfig",
    "Goal",
    "GoalEvents",
    "block_outcomes",
    "goal_events",
    "goals_from_config",
    "select_goals",
]
