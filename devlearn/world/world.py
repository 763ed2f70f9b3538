"""N arm/block worlds as the learners see them: motors in, the 17 variables out.

`ArmBlockWorld` joins the batched physics, perception and the world's rules: where the
block and hand are placed, motor commands checked and clipped, and (during autonomous
training) the block reset when it falls off, leaves reach, or lies idle too long
(paper section 5). Every environment wrapper, the evaluator and the training loop step
through this one class.

A fallen block is put back after it has been seen gone (`ba` false) for `fallen_steps`
steps, so the learner sees the block disappear and what follows; "out of reach" waits until
the block lies at rest on the tray where the hand cannot touch it, so a push can carry a
block over the tray's edge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from devlearn.world import perception
from devlearn.world.declaration import DECLARED
from devlearn.world.physics import BatchedPhysics, Geometry
from devlearn.world.placement import Placement

# why a block was reset: `ArmBlockWorld.reset_causes` holds a world's cause at the last step
NO_RESET = 0
RESET_CAUSES = ("fell", "out_of_reach", "idle")  # codes 1, 2, 3, in order of precedence


def refuse_non_finite(values) -> None:
    """A motor command with NaN or infinity is an error, never clipped into range."""
    if not np.isfinite(np.asarray(values, dtype=np.float64)).all():
        raise ValueError("motor command contains NaN or infinity; nothing was stepped")


def clip_motors(motors, geometry: Geometry, n_worlds: int) -> torch.Tensor:
    """Motor commands as the world applies them: NaN or infinity is rejected (nothing is
    stepped); values outside [-1000, 1000] are clipped, as MuJoCo's ctrlrange would."""
    values = motors.detach().numpy() if isinstance(motors, torch.Tensor) else motors
    values = np.asarray(values, dtype=np.float64)  # numpy: this runs every control step
    if values.shape != (n_worlds, 2):
        raise ValueError(f"motors must have shape ({n_worlds}, 2), got {tuple(values.shape)}")
    refuse_non_finite(values)
    return torch.from_numpy(np.clip(values, geometry.motor_low, geometry.motor_high))


@dataclass
class WorldConfig:
    """Knobs of the world (conf/env/arm_block.yaml documents each)."""

    world: str = "arm_block"
    control_timestep: float = 0.05
    placement_margin: float = 1.0
    start_gap: float = 1.0
    block_resets: bool = False
    out_of_reach_margin: float = 2.0
    out_of_reach_at_rest: bool = True
    fallen_steps: int = 10
    idle_steps: int = 1200
    idle_motion: float = 1e-3

    def __post_init__(self) -> None:
        if self.world not in DECLARED:
            raise ValueError(f"unknown env.world {self.world!r}; the worlds are {', '.join(sorted(DECLARED))}")
        if self.fallen_steps < 1:
            raise ValueError(
                f"env.fallen_steps must be at least 1 (the learner sees the block gone), got {self.fallen_steps}"
            )


class ArmBlockWorld:
    """N independent worlds stepped in one call; variables are a [N, 17] float64 tensor. A world
    with another body pushing the same block subclasses it: its physics, its variables
    (which name the block's `bx`, `by`, `ba`, `bx_dot`, `by_dot`) and its perception."""

    reset_cause_names = RESET_CAUSES  # a reset's cause code c names reset_cause_names[c - 1]
    physics_class = BatchedPhysics
    declared_variables = perception.VARIABLES

    def perceive(self, qpos: torch.Tensor, motors: torch.Tensor, previous: torch.Tensor | None) -> torch.Tensor:
        return perception.perceive(qpos, motors, previous, self.geometry)

    def __init__(self, n_worlds: int, config: WorldConfig | None = None, seed: int = 0):
        self.config = config or WorldConfig()
        names = [v.name for v in self.declared_variables]
        self._ba, self._block_position = names.index("ba"), [names.index("bx"), names.index("by")]
        self._block_change = [names.index("bx_dot"), names.index("by_dot")]
        self.physics = self.physics_class(n_worlds, self.config.control_timestep)
        self.geometry: Geometry = self.physics.geometry
        self.n_worlds = n_worlds
        self.generator = torch.Generator().manual_seed(seed)
        self.placement = Placement(self.geometry, self.config.placement_margin, self.config.start_gap)
        # a block whose centre lies within this of the tray's centre line rests on the tray
        self._tray_support = np.asarray(self.geometry.tray_half, dtype=np.float64) + self.geometry.block_half
        self.variables = torch.zeros(n_worlds, len(names), dtype=torch.float64)
        self.idle = torch.zeros(n_worlds, dtype=torch.long)
        self.resets = torch.zeros(n_worlds, dtype=torch.bool)  # block reset at the last step
        self.reset_causes = torch.zeros(n_worlds, dtype=torch.long)  # its cause: 1 + RESET_CAUSES index
        self.gone_steps = np.zeros(n_worlds, dtype=np.int64)  # steps the block has been seen out of view

    def reset(
        self,
        worlds: torch.Tensor | None = None,
        hand_xy: torch.Tensor | None = None,
        block_xy: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """Place hand and block in the given worlds (all by default); random where not given."""
        worlds = torch.arange(self.n_worlds) if worlds is None else torch.as_tensor(worlds).reshape(-1)
        if worlds.dtype == torch.bool:
            worlds = worlds.nonzero().reshape(-1)
        if len(worlds) == 0:
            return self.variables
        if hand_xy is None and block_xy is None:
            hand_xy, block_xy = self.placement.draw(len(worlds), self.generator)
        elif block_xy is None:
            block_xy = self.placement.block_for(torch.as_tensor(hand_xy, dtype=torch.float64), self.generator)
        elif hand_xy is None:
            hand_xy = self.placement.hand_for(torch.as_tensor(block_xy, dtype=torch.float64), self.generator)
        hand_xy = torch.as_tensor(hand_xy, dtype=torch.float64).reshape(len(worlds), 2)
        block_xy = torch.as_tensor(block_xy, dtype=torch.float64).reshape(len(worlds), 2)
        self.physics.place(worlds.numpy(), hand_xy.numpy(), block_xy.numpy())
        self._perceive_reset(worlds, torch.zeros(len(worlds), 2, dtype=torch.float64))
        self.idle[worlds] = 0
        self.gone_steps[worlds.numpy()] = 0
        return self.variables

    def _perceive_reset(self, worlds: torch.Tensor, motors: torch.Tensor) -> None:
        qpos = torch.from_numpy(self.physics.qpos[worlds.numpy()].copy())
        self.variables[worlds] = self.perceive(qpos, motors, None)

    # ----------------------------------------------------------------- stepping
    def step(self, motors: torch.Tensor, live: torch.Tensor | None = None) -> torch.Tensor:
        """Apply [N, 2] motor forces for one control timestep; returns the [N, 17] variables.
        With `live` ([N] bool) only those worlds move: the others keep their variables as they
        were, unstepped (the evaluator's finished trials; not with block resets, whose draws
        would then depend on which worlds stand)."""
        if live is not None and self.config.block_resets:
            raise ValueError("a world with block resets steps all its worlds: live must be None")
        motors = clip_motors(motors, self.geometry, self.n_worlds)
        stepped = None if live is None else np.flatnonzero(live.numpy())
        self.physics.step(motors.numpy(), stepped)
        qpos = torch.from_numpy(self.physics.qpos.copy())
        previous = self.variables
        self.variables = self.perceive(qpos, motors, previous)
        if stepped is not None and len(stepped) < self.n_worlds:
            still = ~live.numpy()
            self.variables.numpy()[still] = previous.numpy()[still]
        # bookkeeping on numpy views of the tensors: per-step torch ops on a few numbers cost
        # more than the arithmetic
        moved = np.abs(self.variables.numpy()[:, self._block_change]).max(axis=1) > self.config.idle_motion
        idle = self.idle.numpy()
        idle += 1
        idle[moved] = 0
        self.resets = torch.from_numpy(np.zeros(self.n_worlds, dtype=np.bool_))
        self.reset_causes = torch.from_numpy(np.zeros(self.n_worlds, dtype=np.int64))
        if self.config.block_resets:
            self._reset_blocks(motors, self._block_reset_causes(moved))
        gone = self.variables.numpy()[:, self._ba] < 0.5  # what the learner sees at this step
        self.gone_steps = np.where(gone, self.gone_steps + 1, 0)
        return self.variables

    def _block_reset_causes(self, moved: np.ndarray) -> np.ndarray:
        """Each world's reason to reset its block now, as a code (0: none; else 1 + the index
        in RESET_CAUSES, the first that holds): the block fell (it has been seen gone for
        `fallen_steps` steps), left reach, or has not moved for `idle_steps`."""
        values = self.variables.numpy()
        block = values[:, self._block_position]
        out_of_reach = self.geometry.beyond_reach(block, self.config.out_of_reach_margin)
        # a block still sliding or falling is not out of reach yet
        if self.config.out_of_reach_at_rest and out_of_reach.any():
            on_tray = (np.abs(block) < self._tray_support).all(axis=1) & (values[:, self._ba] > 0.5)
            out_of_reach &= ~moved & on_tray
        idle = self.idle.numpy() >= self.config.idle_steps
        fell = self.gone_steps >= self.config.fallen_steps
        causes = np.full(self.n_worlds, NO_RESET, dtype=np.int64)
        causes[idle] = 3  # the later assignment wins: fell before out of reach before idle
        causes[out_of_reach] = 2
        causes[fell] = 1
        return causes

    def _reset_blocks(self, motors: torch.Tensor, causes: np.ndarray) -> None:
        rows = np.flatnonzero(causes)  # numpy: almost always empty
        if len(rows) == 0:
            return
        worlds = torch.from_numpy(rows)
        hand = torch.from_numpy(self.physics.hands(rows))
        block = self.placement.block_for(hand, self.generator)
        self.physics.place(rows, None, block.numpy())
        # A teleported block has no direction of change: the reset step reads as rest.
        self._perceive_reset(worlds, motors[worlds])
        self.idle[worlds] = 0
        self.resets[worlds] = True
        self.reset_causes[worlds] = torch.from_numpy(causes[rows])

    def close(self) -> None:
        self.physics.close()
