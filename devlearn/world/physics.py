"""The arm/block physics: the MJCF asset, its geometry, and N worlds stepped in one call.

The asset (`arm_block.xml`) is the single source of truth for sizes, reach and motor
range; `Geometry` reads them off the compiled model so no number is written twice.
`BatchedPhysics` keeps the full physics state of N independent worlds in one array and
advances them with MuJoCo's threaded `rollout`, one C call per control step.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout

ASSET_PATH = Path(__file__).with_name("arm_block.xml")
STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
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
    physics_timestep: float

    @property
    def contact_distance(self) -> float:
        """Centre-to-centre distance (per axis) at which hand and block touch: 2.0."""
        return self.hand_half + self.block_half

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
            physics_timestep=float(model.opt.timestep),
        )


def default_threads() -> int:
    return max(1, min(4, os.cpu_count() or 1))


class BatchedPhysics:
    """N independent arm/block worlds, advanced together one control step at a time."""

    def __init__(self, n_worlds: int, control_timestep: float = 0.05, threads: int | None = None):
        if n_worlds < 1:
            raise ValueError(f"n_worlds must be >= 1, got {n_worlds}")
        self.model = load_model()
        self.geometry = Geometry.from_model(self.model)
        substeps = control_timestep / self.model.opt.timestep
        if abs(substeps - round(substeps)) > 1e-9 or round(substeps) < 1:
            raise ValueError(
                f"control_timestep {control_timestep} is not a whole number of physics steps "
                f"of {self.model.opt.timestep}"
            )
        self.n_worlds = n_worlds
        self.substeps = int(round(substeps))
        self.threads = min(threads or default_threads(), n_worlds)
        self._scratch = [mujoco.MjData(self.model) for _ in range(self.threads)]
        self._rollout = rollout.Rollout(nthread=self.threads) if self.threads > 1 else None
        initial = mujoco.MjData(self.model)
        state = np.empty(mujoco.mj_stateSize(self.model, STATE_SPEC))
        mujoco.mj_getState(self.model, initial, state, STATE_SPEC)
        self.state = np.tile(state, (n_worlds, 1))
        self._qpos = slice(1, 1 + self.model.nq)  # FULLPHYSICS = [time, qpos, qvel, act]
        self._qvel = slice(1 + self.model.nq, 1 + self.model.nq + self.model.nv)

    @property
    def qpos(self) -> np.ndarray:
        """[N, 5] positions: hand_x, hand_y, block_x, block_y, block_z (a view)."""
        return self.state[:, self._qpos]

    @property
    def qvel(self) -> np.ndarray:
        return self.state[:, self._qvel]

    def place(self, worlds: np.ndarray, hand_xy: np.ndarray | None, block_xy: np.ndarray | None) -> None:
        """Teleport hand and/or block of the given worlds; velocities are zeroed."""
        worlds = np.asarray(worlds)
        qpos, qvel = self.qpos, self.qvel
        if hand_xy is not None:
            qpos[worlds, HAND_X : HAND_Y + 1] = hand_xy
            qvel[worlds, HAND_X : HAND_Y + 1] = 0.0
        if block_xy is not None:
            qpos[worlds, BLOCK_X : BLOCK_Y + 1] = block_xy
            qpos[worlds, BLOCK_Z] = 0.0  # the slide joint is measured from the resting height
            qvel[worlds, BLOCK_X : BLOCK_Z + 1] = 0.0
        self.state[:, self._qpos] = qpos
        self.state[:, self._qvel] = qvel

    def step(self, motors: np.ndarray) -> None:
        """Hold the motor forces [N, 2] for one control timestep in every world."""
        control = np.ascontiguousarray(motors, dtype=np.float64).reshape(self.n_worlds, 1, 2)
        run = self._rollout.rollout if self._rollout is not None else rollout.rollout
        states, _ = run(self.model, self._scratch, self.state, control, nstep=self.substeps)
        self.state = np.ascontiguousarray(states[:, -1])

    def close(self) -> None:
        if self._rollout is not None:
            self._rollout.close()
            self._rollout = None
