"""The evaluation task in one config: its goals, its trials' length and success rule, and the
rewards of the learners trained on it (conf/task/hit_block.yaml gives each knob's source)."""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

from devlearn.task.goals import Goal, goals_from_config, select_goals

REGIMES = ("uniform", "hard")

# paper 5: hit the block left, right or forward; the other block motions count as wrong
PAPER_GOALS = {
    "left": {"target": ["bx_dot", -1], "wrong": [["bx_dot", 1], ["by_dot", 1], ["by_dot", -1]]},
    "right": {"target": ["bx_dot", 1], "wrong": [["bx_dot", -1], ["by_dot", 1], ["by_dot", -1]]},
    "forward": {"target": ["by_dot", 1], "wrong": [["by_dot", -1], ["bx_dot", 1], ["bx_dot", -1]]},
}


@dataclass
class TaskConfig:
    goals: Dict[str, Any] = field(default_factory=lambda: copy.deepcopy(PAPER_GOALS))
    goal_names: Optional[List[str]] = None  # restrict to these goals (None: all)
    steps: int = 300  # a trial's length (paper 5)
    motion_threshold: float = 0.02  # the block moves in a direction when its per-step change exceeds this
    approach_margin: float = 0.5  # a goal is possible when the hand fits 2.0 + this behind the block
    success_reward: float = 1.0
    wrong_reward: float = -1.0
    step_reward: float = 0.0
    regimes: List[str] = field(default_factory=lambda: list(REGIMES))  # a training episode draws one

    def __post_init__(self) -> None:
        for regime in self.regimes:
            if regime not in REGIMES:
                raise ValueError(f"unknown regime {regime!r}; the regimes are {', '.join(REGIMES)}")

    def goal_list(self) -> list[Goal]:
        return select_goals(goals_from_config(self.goals), self.goal_names)
