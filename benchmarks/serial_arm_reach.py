"""`python -m benchmarks.serial_arm_reach`: how much of the tray the serial arm can push from.

For block centres on a grid, and for each goal (left, right, forward), whether the arm's hand
can stand behind the block's face (its centre `contact` + `stand_off` behind the block's
centre, along the goal's direction), touch it, and push it `push` further, every one of
those points inside the arm's reach and joint limits (devlearn/world/serial_kinematics.py).
Two regions: the arm/block world's placement box (its reach, [-10, 10]^2, shrunk by the
placement margin 1) and the whole tray shrunk by the block's half-width. Prints one table.
"""

from __future__ import annotations

import argparse

import numpy as np

from devlearn.task.config import PAPER_GOALS
from devlearn.task.goals import goals_from_config
from devlearn.world.serial_kinematics import SerialArm, load_model


def reachable_share(arm: SerialArm, blocks: np.ndarray, direction, contact: float, stand_offs) -> np.ndarray:
    """[B] bool: every hand position `block - (contact + s) * direction` for s in `stand_offs`
    (behind the face, at it, past it) is reachable."""
    direction = np.asarray(direction, dtype=np.float64)
    ok = np.ones(len(blocks), dtype=bool)
    for stand_off in stand_offs:
        ok &= arm.inverse(blocks - (contact + stand_off) * direction)[1]
    return ok


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=73, help="grid points per axis")
    parser.add_argument("--stand-off", type=float, default=1.5, help="how far behind the face the hand lines up")
    parser.add_argument("--push", type=float, default=1.0, help="how far the hand pushes past the touch")
    args = parser.parse_args(argv)
    arm = SerialArm.from_model(load_model())
    goals = goals_from_config(PAPER_GOALS)
    contact = 2.0  # the hand's radius plus the block's half-width: centres this far apart touch
    stand_offs = (args.stand_off, 0.0, -args.push)
    regions = {"placement box [-9, 9]^2": 9.0, "tray [-11, 11]^2": 11.0}
    print(f"serial arm: shoulder {arm.shoulder}, links {arm.upper_arm} and {arm.forearm}, ", end="")
    print(f"shoulder {arm.shoulder_range}, elbow {arm.elbow_range} rad")
    print("| block centres | " + " | ".join(g.name for g in goals) + " | every goal |")
    print("|---|" + "---:|" * (len(goals) + 1))
    for name, half in regions.items():
        axis = np.linspace(-half, half, args.grid)
        blocks = np.stack(np.meshgrid(axis, axis, indexing="ij"), axis=-1).reshape(-1, 2)
        every = np.ones(len(blocks), dtype=bool)
        shares = []
        for goal in goals:
            ok = reachable_share(arm, blocks, goal.direction, contact, stand_offs)
            every &= ok
            shares.append(f"{ok.mean():.0%}")
        print(f"| {name} | " + " | ".join(shares) + f" | {every.mean():.0%} |")


if __name__ == "__main__":
    main()
