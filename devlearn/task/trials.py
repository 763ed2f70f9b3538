"""The trial sets every learner meets (design §4; paper 5).

A trial places the block at random within reach and the hand at random clear of it, and
picks a goal. The trial set is a pure function of (seed, regime, n), so every learner meets
the same trials.

Regimes filter goals with two geometric predicates:
  possible(goal): the hand can stand behind the block's face opposite the goal
    direction: the point block - (2.0 + approach_margin) * direction lies within reach
    (the world's geometry says where: `within_reach`).
  easy(goal): one straight-line motion does it: the hand starts wholly behind that face,
    (hand - block) . (-direction) >= 2.0, so a straight line to the face touches nothing
    else first. (The reach box is convex, so that line stays within reach.)
uniform draws uniformly among possible goals; hard among possible goals that are not
easy. A placement with no goal left is redrawn.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from typing import Sequence

import torch

from devlearn.task.config import REGIMES, TaskConfig
from devlearn.task.goals import Goal
from devlearn.world.physics import Geometry
from devlearn.world.placement import Placement
from devlearn.world.world import WorldConfig

_CHUNK = 256  # placements are drawn in fixed chunks so a smaller n gives a prefix of a larger one


def _directions(goals: Sequence[Goal]) -> torch.Tensor:
    return torch.tensor([g.direction for g in goals], dtype=torch.float64)  # [G, 2]


def possible(
    goals: Sequence[Goal], hand: torch.Tensor, block: torch.Tensor, geometry: Geometry, approach_margin: float
) -> torch.Tensor:
    """[n, G] bool: the hand can get behind the block for each goal."""
    del hand  # possibility depends on the block alone: the hand can always go round it
    stand = block[:, None, :] - (geometry.contact_distance + approach_margin) * _directions(goals)[None]
    return geometry.within_reach(stand)


def easy(goals: Sequence[Goal], hand: torch.Tensor, block: torch.Tensor, geometry: Geometry) -> torch.Tensor:
    """[n, G] bool: a single straight-line motion from the hand's start achieves the goal."""
    behind = ((hand - block)[:, None, :] * -_directions(goals)[None]).sum(dim=2)
    return behind >= geometry.contact_distance


@dataclass
class Trials:
    hand: torch.Tensor  # [n, 2] hand start
    block: torch.Tensor  # [n, 2] block position
    goal: torch.Tensor  # [n] index into goals
    goals: Sequence[Goal]
    regime: str
    seed: int

    def __len__(self) -> int:
        return len(self.goal)


def draw_trials(
    generator: torch.Generator,
    regime: str,
    n: int,
    goals: Sequence[Goal],
    geometry: Geometry,
    placement: Placement,
    approach_margin: float,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """n trials (hand [n, 2], block [n, 2], goal [n]) of `regime`, drawn from `generator`."""
    if regime not in REGIMES:
        raise ValueError(f"unknown regime {regime!r}; the regimes are {', '.join(REGIMES)}")
    if n <= 0:
        raise ValueError(f"the number of trials must be positive, got {n}")
    hands, blocks, chosen = [], [], []
    count = 0
    while count < n:
        hand, block = placement.draw(_CHUNK, generator)
        allowed = possible(goals, hand, block, geometry, approach_margin)
        if regime == "hard":
            allowed &= ~easy(goals, hand, block, geometry)
        # A uniform choice among the allowed goals (drawn for every row to keep streams aligned).
        scores = torch.rand(_CHUNK, len(goals), generator=generator, dtype=torch.float64)
        goal = torch.where(allowed, scores, torch.full_like(scores, -1.0)).argmax(dim=1)
        keep = allowed.any(dim=1)
        hands.append(hand[keep]), blocks.append(block[keep]), chosen.append(goal[keep])
        count += int(keep.sum())
    return torch.cat(hands)[:n], torch.cat(blocks)[:n], torch.cat(chosen)[:n]


def make_trials(
    seed: int, regime: str, n: int, task: TaskConfig, geometry: Geometry, world_config: WorldConfig
) -> Trials:
    """The trial set for (seed, regime, n) of `task`: identical for every learner and every call."""
    goals = task.goal_list()
    generator = torch.Generator().manual_seed(int(seed) * 1_000_003 + zlib.crc32(regime.encode()))
    placement = Placement(geometry, world_config.placement_margin, world_config.start_gap)
    hand, block, goal = draw_trials(generator, regime, n, goals, geometry, placement, task.approach_margin)
    return Trials(hand, block, goal, goals, regime, seed)
