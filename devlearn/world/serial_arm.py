"""The serial arm world (`env.world: serial_arm`): a two-link arm beside the tray pushes the
arm/block world's block (serial_arm.xml; paper section 6's next step).

Its 21 variables: the two joint torques (`tau1` at the shoulder, `tau2` at the elbow), the two
joint angles (`q1`, `q2`), the hand's centre (`hx`, `hy`), the block's (`bx`, `by`), the block in
view (`ba`), the hand-block relation (`cx`, `cy`, `d`) and the direction of change of every
magnitude. Where the hand goes for a torque depends on both angles: the rule `tau1 -> (300, inf)
=> hx' -> ...` holds in some poses and not in others.

The world is the arm/block world's (`ArmBlockWorld`: placement, motor clipping, the training
resets) with this physics, these variables and this perception; the geometry says where the
hand reaches (the arm's inverse kinematics), so trials, placement and the out-of-reach reset
follow the arm.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import torch

from devlearn.world.arm_block import hand_and_block_spans
from devlearn.world.declaration import Variable, WorldDeclaration
from devlearn.world.perception import VARIABLES as ARM_BLOCK_VARIABLES
from devlearn.world.physics import BatchedPhysics
from devlearn.world.serial_kinematics import SerialArm, load_model
from devlearn.world.world import ArmBlockWorld

# qpos layout fixed by the asset: shoulder, elbow, wrist (held at -(shoulder + elbow)), the block's
SHOULDER, ELBOW, WRIST, BLOCK_X, BLOCK_Y, BLOCK_Z = range(6)

_SHARED = {v.name: v for v in ARM_BLOCK_VARIABLES}  # the hand's, the block's and the relation's, as there
VARIABLES: tuple[Variable, ...] = (
    Variable("tau1", "tau1", "motor", "torque on the shoulder, in [-1000, 1000]"),
    Variable("tau2", "tau2", "motor", "torque on the elbow, in [-1000, 1000]"),
    Variable("q1", "q1", "magnitude", "shoulder angle (0: the upper arm along +x)"),
    Variable("q2", "q2", "magnitude", "elbow angle (0: the forearm straight on)"),
    *(_SHARED[name] for name in ("hx", "hy", "bx", "by", "ba", "cx", "cy")),
    # its landmark at 0 is touching, as in the arm/block world
    Variable("d", "d", "magnitude", "distance between hand and block squares, 0 when touching", (0.0,)),
    Variable("q1_dot", "q1'", "direction", "per-step change of q1"),
    Variable("q2_dot", "q2'", "direction", "per-step change of q2"),
    *(_SHARED[f"{name}_dot"] for name in ("hx", "hy", "bx", "by", "cx", "cy", "d")),
)
_MAGNITUDES = [i for i, v in enumerate(VARIABLES) if v.kind == "magnitude"]
assert [VARIABLES[i].name + "_dot" for i in _MAGNITUDES] == [v.name for v in VARIABLES[12:]]

# the placement box: the hand starts over the tray, one hand's width inside its edge
_HAND_BOX = 11.0
# the out-of-reach test looks this many ways round the block for a point the hand reaches
_AROUND = np.stack([np.cos(np.arange(8) * np.pi / 4), np.sin(np.arange(8) * np.pi / 4)], axis=1)


@dataclass(frozen=True)
class SerialGeometry:
    """Sizes of the serial arm world, read off the compiled model: what the placement, the
    trials and the learners use (the names of the arm/block world's `Geometry`), and the arm."""

    hand_half: float  # half the side of the hand square (held level, so it meets a face flat)
    block_half: float
    reach_low: tuple[float, float]  # the box hands are drawn in (a hand outside the arm's reach is redrawn)
    reach_high: tuple[float, float]
    tray_half: tuple[float, float]
    block_height: float
    motor_low: float
    motor_high: float
    dead_zone: float  # the hinges' dry friction: |tau| below this turns no joint
    arm: SerialArm

    @property
    def contact_distance(self) -> float:
        """Centre distance along a face's normal at which the hand touches the block: 2.0."""
        return self.hand_half + self.block_half

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> "SerialGeometry":
        tray, motor = model.geom("tray"), model.actuator("tau1")
        return cls(
            hand_half=float(model.geom("hand").size[0]),
            block_half=float(model.geom("block").size[0]),
            reach_low=(-_HAND_BOX, -_HAND_BOX),
            reach_high=(_HAND_BOX, _HAND_BOX),
            tray_half=(float(tray.size[0]), float(tray.size[1])),
            block_height=2.0 * float(model.geom("block").size[2]),
            motor_low=float(motor.ctrlrange[0]),
            motor_high=float(motor.ctrlrange[1]),
            dead_zone=float(model.dof_frictionloss[model.joint("shoulder").dofadr[0]]),
            arm=SerialArm.from_model(model),
        )

    def hand_box(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """(low, high) of where the hand's centre can be: the arm's full reach round the shoulder."""
        reach, (x, y) = self.arm.upper_arm + self.arm.forearm, self.arm.shoulder
        return (x - reach, y - reach), (x + reach, y + reach)

    @property
    def joint_ranges(self) -> dict[str, tuple[float, float]]:
        """The joint angles' limits, by variable name."""
        return {"q1": self.arm.shoulder_range, "q2": self.arm.elbow_range}

    def within_reach(self, points: torch.Tensor) -> torch.Tensor:
        """[..., 2] hand positions -> [...] bool: the arm can put its hand there."""
        return torch.from_numpy(np.asarray(self.arm.inverse(np.asarray(points, dtype=np.float64))[1]))

    def placeable(self, blocks: torch.Tensor, margin: float) -> torch.Tensor:
        """[..., 2] block centres -> [...] bool: the hand reaches the block's centre and every
        point `margin` round it, so it can get to each of its faces."""
        centres = np.asarray(blocks, dtype=np.float64)[..., None, :]
        points = np.concatenate([centres, centres + margin * _AROUND], axis=-2)
        return torch.from_numpy(np.asarray(self.arm.inverse(points)[1].all(axis=-1)))

    def beyond_reach(self, blocks: np.ndarray, margin: float) -> np.ndarray:
        """[N, 2] block centres -> [N] bool: the hand reaches no point within `margin` of the
        block's centre (looked for at the centre and eight ways round it)."""
        points = np.concatenate([blocks[:, None, :], blocks[:, None, :] + margin * _AROUND], axis=1)
        return ~self.arm.inverse(points)[1].any(axis=1)


class SerialPhysics(BatchedPhysics):
    """N serial arm worlds: the hand is placed through the arm's inverse kinematics."""

    load_model = staticmethod(load_model)
    block_x = BLOCK_X

    @staticmethod
    def read_geometry(model: mujoco.MjModel) -> SerialGeometry:
        return SerialGeometry.from_model(model)

    def hands(self, worlds) -> np.ndarray:
        return self.geometry.arm.forward(self.qpos[worlds, SHOULDER : ELBOW + 1])

    def _place_hand(self, data: mujoco.MjData, hand_xy: np.ndarray) -> None:
        angles, reachable = self.geometry.arm.inverse(np.asarray(hand_xy, dtype=np.float64))
        if not bool(reachable):
            raise ValueError(f"the serial arm cannot put its hand at {tuple(np.round(hand_xy, 3))}")
        data.qpos[SHOULDER : ELBOW + 1] = angles
        data.qpos[WRIST] = -angles.sum()  # the hand level, as the linkage holds it
        data.qvel[SHOULDER : WRIST + 1] = 0.0


def perceive(qpos: torch.Tensor, motors: torch.Tensor, previous: torch.Tensor | None, geometry) -> torch.Tensor:
    """All 21 variables of N worlds as a [N, 21] float64 tensor (the order of `VARIABLES`)."""
    q = qpos.numpy()
    out = np.empty((len(q), len(VARIABLES)), dtype=np.float64)
    out[:, 0:2] = motors.numpy()
    out[:, 2:4] = q[:, SHOULDER : ELBOW + 1]
    out[:, 4:6] = geometry.arm.forward(q[:, SHOULDER : ELBOW + 1])
    out[:, 6], out[:, 7] = q[:, BLOCK_X], q[:, BLOCK_Y]
    out[:, 8] = q[:, BLOCK_Z] > -geometry.block_height  # out of view once it has dropped its height
    np.subtract(out[:, 4:6], out[:, 6:8], out=out[:, 9:11])  # cx, cy
    gaps = np.maximum(np.abs(out[:, 9:11]) - geometry.contact_distance, 0.0)  # two level squares
    out[:, 11] = np.sqrt((gaps * gaps).sum(axis=1))
    if previous is None:
        out[:, 12:] = 0.0
    else:
        np.subtract(out[:, _MAGNITUDES], previous.numpy()[:, _MAGNITUDES], out=out[:, 12:])
    return torch.from_numpy(out)


class SerialArmWorld(ArmBlockWorld):
    """N serial arm worlds stepped in one call; variables are a [N, 21] float64 tensor."""

    physics_class = SerialPhysics
    declared_variables = VARIABLES

    def perceive(self, qpos: torch.Tensor, motors: torch.Tensor, previous: torch.Tensor | None) -> torch.Tensor:
        return perceive(qpos, motors, previous, self.geometry)


def spans(geometry: SerialGeometry) -> dict[str, float]:
    """Span of each motor, magnitude and boolean: a torque its range, an angle its joint's, the
    rest the hand's (over its placement box) and the block's (`hand_and_block_spans`)."""
    arm, torque = geometry.arm, geometry.motor_high - geometry.motor_low
    return {
        "tau1": torque,
        "tau2": torque,
        "q1": arm.shoulder_range[1] - arm.shoulder_range[0],
        "q2": arm.elbow_range[1] - arm.elbow_range[0],
        **hand_and_block_spans(geometry.reach_high[0] - geometry.reach_low[0], 2 * max(geometry.tray_half)),
    }


def geometry() -> SerialGeometry:
    return SerialGeometry.from_model(load_model())


# the arm/block world's groups, with the joints between the motors and the hand
GROUPS = {
    "motor": ("tau1", "tau2"),
    "arm pose": ("q1", "q2", "q1_dot", "q2_dot"),
    "hand motion": ("hx", "hy", "hx_dot", "hy_dot"),
    "hand-block relation": ("cx", "cy", "d", "cx_dot", "cy_dot", "d_dot"),
    "block motion": ("bx", "by", "bx_dot", "by_dot"),
    "block in view": ("ba",),
}
SERIAL_ARM = WorldDeclaration(
    "serial_arm",
    VARIABLES,
    spans,
    SerialArmWorld,
    geometry,
    GROUPS,
    joints=("q1", "q2"),
    effector=("hx", "hy"),
    effector_targets=("bx", "by"),
    mapped_motor_moves={"tau1": ("hx", "cx"), "tau2": ("hy", "cy")},
)
