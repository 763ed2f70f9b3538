"""Perception: the 17 variables of paper Fig. 4, one named table, computed in batch.

`VARIABLES` is the arm/block world's single source of truth for names, order and kinds (its
declaration, devlearn/world/arm_block.py, hands them to the learners); the task, the
environments and configs index variables through `index(name)`. Perception is a pure function
of the physics positions, the motor command and the previous step's values (for the
direction-of-change variables).
"""

from __future__ import annotations

import numpy as np
import torch

from devlearn.world.declaration import Variable
from devlearn.world.physics import BLOCK_X, BLOCK_Y, BLOCK_Z, HAND_X, HAND_Y, Geometry

VARIABLES: tuple[Variable, ...] = (
    Variable("ux", "ux", "motor", "force command on the hand's x joint, in [-1000, 1000]"),
    Variable("uy", "uy", "motor", "force command on the hand's y joint, in [-1000, 1000]"),
    Variable("hx", "hx", "magnitude", "hand position, x (left - / right +)"),
    Variable("hy", "hy", "magnitude", "hand position, y (toward - / away +)"),
    Variable("bx", "bx", "magnitude", "block position, x"),
    Variable("by", "by", "magnitude", "block position, y"),
    Variable("ba", "ba", "boolean", "block in view (1) or fallen off the tray (0)"),
    Variable("cx", "cx", "magnitude", "hand centre in the block's frame, x (hx - bx)"),
    Variable("cy", "cy", "magnitude", "hand centre in the block's frame, y (hy - by)"),
    # its landmark at 0 is touching (the design's initial landmark; paper Fig. 4)
    Variable("d", "d", "magnitude", "distance between hand and block squares, 0 when touching", landmarks=(0.0,)),
    Variable("hx_dot", "hx'", "direction", "per-step change of hx"),
    Variable("hy_dot", "hy'", "direction", "per-step change of hy"),
    Variable("bx_dot", "bx'", "direction", "per-step change of bx"),
    Variable("by_dot", "by'", "direction", "per-step change of by"),
    Variable("cx_dot", "cx'", "direction", "per-step change of cx"),
    Variable("cy_dot", "cy'", "direction", "per-step change of cy"),
    Variable("d_dot", "d'", "direction", "per-step change of d"),
)

NAMES: tuple[str, ...] = tuple(v.name for v in VARIABLES)
N_VARIABLES = len(VARIABLES)
_INDEX = {v.name: i for i, v in enumerate(VARIABLES)}
CONTINUOUS: tuple[str, ...] = tuple(v.name for v in VARIABLES if v.kind == "magnitude")
MOTORS: tuple[str, ...] = ("ux", "uy")
# Each direction-of-change variable follows the magnitude it differentiates.
DIRECTION_OF: dict[str, str] = {f"{name}_dot": name for name in CONTINUOUS}


def index(name: str) -> int:
    """Column of a variable in the [N, 17] tensor; a clear error for an unknown name."""
    try:
        return _INDEX[name]
    except KeyError:
        raise KeyError(f"unknown variable {name!r}; the variables are {', '.join(NAMES)}") from None


def indices(names) -> list[int]:
    return [index(n) for n in names]


def bounds(variable: Variable, geometry: Geometry) -> tuple[float, float]:
    """The range a variable can take (for environment specs): motors their force range,
    the boolean [0, 1], everything else unbounded."""
    if variable.kind == "motor":
        return geometry.motor_low, geometry.motor_high
    if variable.kind == "boolean":
        return 0.0, 1.0
    return float("-inf"), float("inf")


def perceive(
    qpos: torch.Tensor,
    motors: torch.Tensor,
    previous: torch.Tensor | None,
    geometry: Geometry,
) -> torch.Tensor:
    """All 17 variables of N worlds as a [N, 17] float64 tensor.

    qpos: [N, 5] physics positions; motors: [N, 2] commands applied this step;
    previous: last step's [N, 17] variables, or None at a reset (changes are then 0).
    """
    # numpy underneath (zero-copy views): this runs every control step, and a dozen small torch
    # ops cost more than the physics step itself
    q = qpos.numpy()
    out = np.empty((len(q), N_VARIABLES), dtype=np.float64)
    out[:, 0:2] = motors.numpy()
    out[:, 2], out[:, 3], out[:, 4], out[:, 5] = q[:, HAND_X], q[:, HAND_Y], q[:, BLOCK_X], q[:, BLOCK_Y]
    # The block is out of view once it has dropped its own height below the tray top.
    out[:, 6] = q[:, BLOCK_Z] > -geometry.block_height
    np.subtract(out[:, 2:4], out[:, 4:6], out=out[:, 7:9])  # cx, cy
    gaps = np.maximum(np.abs(out[:, 7:9]) - geometry.contact_distance, 0.0)
    out[:, 9] = np.sqrt((gaps * gaps).sum(axis=1))
    if previous is None:
        out[:, 10:] = 0.0
    else:
        np.subtract(out[:, _CONTINUOUS_COLUMNS], previous.numpy()[:, _CONTINUOUS_COLUMNS], out=out[:, 10:])
    return torch.from_numpy(out)


_CONTINUOUS_COLUMNS = indices(CONTINUOUS)
assert NAMES[:2] == MOTORS and [f"{c}_dot" for c in CONTINUOUS] == list(NAMES[10:])
assert NAMES[2:10] == ("hx", "hy", "bx", "by", "ba", "cx", "cy", "d") and _CONTINUOUS_COLUMNS == [2, 3, 4, 5, 7, 8, 9]
