"""The arm/block world's declaration (`env.world: arm_block`, the default): the 17 variables of
paper Fig. 4 (devlearn/world/perception.py), their spans in the asset's geometry, and its
batched world (devlearn/world/world.py)."""

from __future__ import annotations

from devlearn.world.declaration import WorldDeclaration
from devlearn.world.perception import VARIABLES
from devlearn.world.physics import Geometry, load_model
from devlearn.world.world import ArmBlockWorld


def hand_and_block_spans(reach: float, tray: float) -> dict[str, float]:
    """The spans of a hand over a tray and a block on it (every world that pushes this block):
    a hand position the hand's reach, a block position the tray, a hand-block relation both."""
    return {
        "hx": reach,
        "hy": reach,
        "bx": tray,
        "by": tray,
        "ba": 1.0,
        "cx": reach + tray,
        "cy": reach + tray,
        "d": (2**0.5) * (reach + tray),
    }


def spans(geometry: Geometry) -> dict[str, float]:
    """Span of each motor, magnitude and boolean: a motor its force range, the rest the hand's
    and the block's (`hand_and_block_spans`)."""
    reach = max(high - low for low, high in zip(geometry.reach_low, geometry.reach_high))
    motor = geometry.motor_high - geometry.motor_low
    return {"ux": motor, "uy": motor, **hand_and_block_spans(reach, 2 * max(geometry.tray_half))}


def geometry() -> Geometry:
    return Geometry.from_model(load_model())


# what a motor moves first, then how the hand stands to the block, then the block, then whether
# the block is there at all
GROUPS = {
    "motor": ("ux", "uy"),
    "hand motion": ("hx", "hy", "hx_dot", "hy_dot"),
    "hand-block relation": ("cx", "cy", "d", "cx_dot", "cy_dot", "d_dot"),
    "block motion": ("bx", "by", "bx_dot", "by_dot"),
    "block in view": ("ba",),
}
# each force moves the hand, and so the relation, along its own axis
MOTOR_MOVES = {"ux": ("hx", "cx"), "uy": ("hy", "cy")}
ARM_BLOCK = WorldDeclaration("arm_block", VARIABLES, spans, ArmBlockWorld, geometry, GROUPS, MOTOR_MOVES)
