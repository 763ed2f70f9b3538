"""The arm/block physics: the MJCF asset, its geometry, and N worlds stepped in one call.

The asset (`arm_block.xml`) is the single source of truth for sizes, reach and motor
range; `Geometry` reads them off the compiled model so no number is written twice.
`BatchedPhysics` keeps N independent worlds (one MjData each, so each keeps its own solver
warm start and matches a lone dm_control environment bit for bit) and advances them one
control step at a time; positions come back as one [N, 5] array.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import mujoco
import numpy as np
import torch

ASSET_PATH = Path(__file__).with_name("arm_block.xml")
# qpos layout fixed by the asset: hand_x, hand_y, block_x, block_y, block_z.
HAND_X, HAND_Y, BLOCK_X, BLOCK_Y, BLOCK_Z = range(5)


def load_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(ASSET_PATH))


@dataclass(frozen=True)
class Geometry:
    """Sizes of the world, read off the compiled model."""

    hand_half: float  # half the side of the hand square
    block_half: float  # half the side of the block square
    reach_low: tuple[float, float]  # hand centre limits (x, y)
    reach_high: tuple[float, float]
    tray_half: tuple[float, float]  # the tray spans [-tray_half, tray_half]
    block_height: float  # the block's extent in z; it has fallen once it drops this far
    motor_low: float
    motor_high: float
    dead_zone: float  # the joints' dry friction: |u| below this does not move the hand

    @property
    def contact_distance(self) -> float:
        """Centre-to-centre distance (per axis) at which hand and block touch: 2.0."""
        return self.hand_half + self.block_half

    def hand_box(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """(low, high) of where the hand's centre can be: the reach box, and a little past it (the
        joint limits are soft: the hand can press past them by about its half side)."""
        slack = self.hand_half
        return (
            (self.reach_low[0] - slack, self.reach_low[1] - slack),
            (self.reach_high[0] + slack, self.reach_high[1] + slack),
        )

    joint_ranges: ClassVar[dict[str, tuple[float, float]]] = {}  # no joint angles among its variables

    def within_reach(self, points: torch.Tensor) -> torch.Tensor:
        """[..., 2] hand positions -> [...] bool: inside the hand's reach box."""
        low = torch.tensor(self.reach_low, dtype=torch.float64)
        high = torch.tensor(self.reach_high, dtype=torch.float64)
        return ((points >= low) & (points <= high)).all(dim=-1)

    def placeable(self, blocks: torch.Tensor, margin: float) -> torch.Tensor:
        """[..., 2] block centres -> [...] bool: where a block may be put, within reach shrunk by
        `margin`. Blocks are drawn in that box already: every one is placeable."""
        return torch.ones(blocks.shape[:-1], dtype=torch.bool)

    def beyond_reach(self, blocks: np.ndarray, margin: float) -> np.ndarray:
        """[N, 2] block centres -> [N] bool: farther than `margin` past the reach box, where the
        hand cannot touch the block."""
        low = np.asarray(self.reach_low, dtype=np.float64) - margin
        high = np.asarray(self.reach_high, dtype=np.float64) + margin
        return ((blocks < low) | (blocks > high)).any(axis=1)

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> "Geometry":
        hand = model.geom("hand")
        block = model.geom("block")
        tray = model.geom("tray")
        hand_x, hand_y = model.joint("hand_x"), model.joint("hand_y")
        ux = model.actuator("ux")
        return cls(
            hand_half=float(hand.size[0]),
            block_half=float(block.size[0]),
            reach_low=(float(hand_x.range[0]), float(hand_y.range[0])),
            reach_high=(float(hand_x.range[1]), float(hand_y.range[1])),
            tray_half=(float(tray.size[0]), float(tray.size[1])),
            block_height=2.0 * float(block.size[2]),
            motor_low=float(ux.ctrlrange[0]),
            motor_high=float(ux.ctrlrange[1]),
            dead_zone=float(model.dof_frictionloss[hand_x.dofadr[0]]),
        )


class BatchedPhysics:
    """N independent arm/block worlds, advanced together one control step at a time. A world
    with another asset subclasses it: its `load_model`, `read_geometry` and hand placement."""

    load_model = staticmethod(load_model)
    block_x = BLOCK_X  # the first of the block's slide joints (x, y, z) in qpos and qvel

    @staticmethod
    def read_geometry(model: mujoco.MjModel):
        return Geometry.from_model(model)

    def __init__(self, n_worlds: int, control_timestep: float = 0.05):
        if n_worlds < 1:
            raise ValueError(f"n_worlds must be >= 1, got {n_worlds}")
        self.model = self.load_model()
        self.geometry = self.read_geometry(self.model)
        substeps = control_timestep / self.model.opt.timestep
        if abs(substeps - round(substeps)) > 1e-9 or round(substeps) < 1:
            raise ValueError(
                f"control_timestep {control_timestep} is not a whole number of physics steps "
                f"of {self.model.opt.timestep}"
            )
        self.n_worlds = n_worlds
        self.substeps = int(round(substeps))
        self.datas = [mujoco.MjData(self.model) for _ in range(n_worlds)]
        self.qpos = np.zeros((n_worlds, self.model.nq))
        self._refresh(range(n_worlds))

    def _refresh(self, worlds) -> None:
        for i in worlds:
            self.qpos[i] = self.datas[i].qpos

    def hands(self, worlds) -> np.ndarray:
        """[K, 2] the hand centres of these worlds."""
        return self.qpos[worlds, HAND_X : HAND_Y + 1].copy()

    def _place_hand(self, data: mujoco.MjData, hand_xy: np.ndarray) -> None:
        data.qpos[HAND_X : HAND_Y + 1] = hand_xy
        data.qvel[HAND_X : HAND_Y + 1] = 0.0  # the hand's two joints, the first two dofs

    def place(self, worlds, hand_xy: np.ndarray | None, block_xy: np.ndarray | None) -> None:
        """Teleport hand and/or block of the given worlds; their velocities are zeroed."""
        for row, i in enumerate(np.asarray(worlds).reshape(-1)):
            data = self.datas[i]
            if hand_xy is not None:
                self._place_hand(data, hand_xy[row])
            if block_xy is not None:
                x = self.block_x
                data.qpos[x : x + 2] = block_xy[row]
                data.qpos[x + 2] = 0.0  # the z slide joint is measured from the resting height
                data.qvel[x : x + 3] = 0.0
            data.qacc_warmstart[:] = 0.0
            mujoco.mj_forward(self.model, data)
            self.qpos[i] = data.qpos

    def step(self, motors: np.ndarray, worlds=None) -> None:
        """Hold the motor forces [N, 2] for one control timestep in every world (or only in
        `worlds`, their indices: the others stand still, unstepped)."""
        for i in range(self.n_worlds) if worlds is None else worlds:
            data = self.datas[i]
            data.ctrl[:] = motors[i]
            mujoco.mj_step(self.model, data, nstep=self.substeps)
            self.qpos[i] = data.qpos

    def close(self) -> None:
        self.datas = []
