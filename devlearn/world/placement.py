"""Where blocks and hands are put: at random within reach, never touching each other."""

from __future__ import annotations

import torch

from devlearn.world.physics import Geometry


class Placement:
    """Draws block and hand positions.

    The block goes anywhere in the hand's reach box shrunk by `placement_margin` (so "within
    reach" leaves the hand room to touch it) where the world's geometry allows a block
    (`placeable`); the hand anywhere in the box that it can reach (`within_reach`). Either
    one is at least `start_gap` (Chebyshev, between the shapes' edges) from the other. Draws
    are redrawn, row by row, until they hold (the arm/block world's box is its reach: nothing
    is redrawn but a touch).
    """

    def __init__(self, geometry: Geometry, placement_margin: float, start_gap: float):
        self.geometry = geometry
        self.reach_low = torch.tensor(geometry.reach_low, dtype=torch.float64)
        self.reach_high = torch.tensor(geometry.reach_high, dtype=torch.float64)
        self.margin = placement_margin
        self.clearance = geometry.contact_distance + start_gap

    def _uniform(self, n: int, low: torch.Tensor, high: torch.Tensor, generator) -> torch.Tensor:
        return low + (high - low) * torch.rand(n, 2, generator=generator, dtype=torch.float64)

    def _drawn(self, n: int, low, high, refused, generator, other: torch.Tensor | None = None) -> torch.Tensor:
        # Rejection sampling: redraw only the rows refused (or still touching `other`).
        drawn = torch.empty(n, 2, dtype=torch.float64)
        todo = torch.ones(n, dtype=torch.bool)
        while todo.any():
            drawn[todo] = self._uniform(int(todo.sum()), low, high, generator)
            todo &= (
                refused(drawn)
                if other is None
                else refused(drawn) | ((drawn - other).abs().amax(dim=1) < self.clearance)
            )
        return drawn

    def _hand_refused(self, hands: torch.Tensor) -> torch.Tensor:
        return ~self.geometry.within_reach(hands)

    def _block_refused(self, blocks: torch.Tensor) -> torch.Tensor:
        return ~self.geometry.placeable(blocks, self.margin)

    def hand_for(self, block: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
        return self._drawn(len(block), self.reach_low, self.reach_high, self._hand_refused, generator, block)

    def block_for(self, hand: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
        low, high = self.reach_low + self.margin, self.reach_high - self.margin
        return self._drawn(len(hand), low, high, self._block_refused, generator, hand)

    def draw(self, n: int, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
        """(hand [n, 2], block [n, 2]): block first, then a hand start clear of it."""
        low, high = self.reach_low + self.margin, self.reach_high - self.margin
        block = self._drawn(n, low, high, self._block_refused, generator)
        return self.hand_for(block, generator), block
