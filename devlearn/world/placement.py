"""Where blocks and hands are put: at random within reach, never touching each other."""

from __future__ import annotations

import torch

from devlearn.world.physics import Geometry


class Placement:
    """Draws block and hand positions.

    The block goes anywhere in the hand's reach shrunk by `placement_margin` (so "within
    reach" leaves the hand room to touch it); the hand anywhere in reach. Either one is at
    least `start_gap` (Chebyshev, between the squares' edges) from the other.
    """

    def __init__(self, geometry: Geometry, placement_margin: float, start_gap: float):
        self.reach_low = torch.tensor(geometry.reach_low, dtype=torch.float64)
        self.reach_high = torch.tensor(geometry.reach_high, dtype=torch.float64)
        self.margin = placement_margin
        self.clearance = geometry.contact_distance + start_gap

    def _uniform(self, n: int, low: torch.Tensor, high: torch.Tensor, generator) -> torch.Tensor:
        return low + (high - low) * torch.rand(n, 2, generator=generator, dtype=torch.float64)

    def _away_from(self, other: torch.Tensor, low, high, generator) -> torch.Tensor:
        # Rejection sampling: redraw only the rows that still touch `other`.
        drawn = torch.empty_like(other)
        todo = torch.ones(len(other), dtype=torch.bool)
        while todo.any():
            drawn[todo] = self._uniform(int(todo.sum()), low, high, generator)
            todo &= (drawn - other).abs().amax(dim=1) < self.clearance
        return drawn

    def hand_for(self, block: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
        return self._away_from(block, self.reach_low, self.reach_high, generator)

    def block_for(self, hand: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
        return self._away_from(hand, self.reach_low + self.margin, self.reach_high - self.margin, generator)

    def draw(self, n: int, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
        """(hand [n, 2], block [n, 2]): block first, then a hand start clear of it."""
        block = self._uniform(n, self.reach_low + self.margin, self.reach_high - self.margin, generator)
        return self.hand_for(block, generator), block
