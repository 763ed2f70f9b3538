"""`python -m benchmarks.babble_contacts [--steps N] [--seed K]`: how often babbling meets the block.

In each world (the arm/block world, the serial arm, and the serial arm driven through its own
motor map, benchmarks.ladder's HandCommandedSerialArm) N timesteps of the agent's motor babbling
(each motor uniform in its range, held 6-12 steps) in one training world, block resets on.
Counts the steps at which the hand touches the block (d = 0), is within 3 of it, and stands
outside the arm/block world's hand box ([-11, 11]^2, the tray's placement region), and the block
resets by cause. What the agent's exploration starts from: a rule about the block is learned
only from touches. Prints one JSON line per world, or a markdown table with --markdown.
"""

from __future__ import annotations

import argparse
import json

import torch

from benchmarks.ladder import HandCommandedSerialArm, babbled_commands
from devlearn.world.declaration import world_named
from devlearn.world.world import WorldConfig

HAND_BOX = 11.0  # the arm/block world's hand stays within this of the tray's centre on each axis
NEAR = 3.0  # "within reach of a touch": a hand's width and a half


def babble_contacts(world_name: str, steps: int, seed: int, hand_box: float | None = None) -> dict:
    """One world's counts (world_name: arm_block, serial_arm or hand_commanded; hand_box: the
    hand-commanded arm's wall round the tray)."""
    declared = world_named("serial_arm" if world_name == "hand_commanded" else world_name)
    config = WorldConfig(world=declared.name)
    if world_name == "hand_commanded":
        world = HandCommandedSerialArm(1, WorldConfig(world="serial_arm", block_resets=True), seed, None, hand_box)
    else:
        world = declared.training_world(config, seed)
    gap, hand = declared.index("d"), declared.indices(["hx", "hy"])
    generator = torch.Generator().manual_seed(seed + 1)
    world.reset()
    touches = near = outside = 0
    resets = dict.fromkeys(world.reset_cause_names, 0)
    for motors, _ in babbled_commands(world.geometry, steps, generator):
        variables = world.step(motors[None])[0]
        touches += int(variables[gap] <= 0.0)
        near += int(variables[gap] < NEAR)
        outside += int(bool((variables[hand].abs() > HAND_BOX).any()))
        if bool(world.resets[0]):
            resets[world.reset_cause_names[int(world.reset_causes[0]) - 1]] += 1
    world.close()
    return {
        "world": world_name,
        "steps": steps,
        "touching": touches,
        "within_3": near,
        "hand_outside_box": outside,
        "block_resets": resets,
    }


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=30_000, help="babbling timesteps per world")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--worlds", nargs="+", default=["arm_block", "serial_arm", "hand_commanded"])
    parser.add_argument("--hand-box", type=float, default=None, help="hand_commanded: a wall round the tray at B")
    parser.add_argument("--markdown", action="store_true", help="one markdown table instead of JSON lines")
    args = parser.parse_args(argv)
    if args.steps <= 0:
        raise SystemExit("need --steps > 0")
    rows = [babble_contacts(name, args.steps, args.seed, args.hand_box) for name in args.worlds]
    if not args.markdown:
        for row in rows:
            print(json.dumps(row), flush=True)
        return
    print("| world | babbling steps | touching the block | within 3 of it | hand outside [-11, 11]² | block resets |")
    print("|---|---:|---:|---:|---:|---|")
    for row in rows:
        resets = ", ".join(f"{cause} {n}" for cause, n in row["block_resets"].items())
        print(
            f"| {row['world']} | {row['steps']:,} | {row['touching']:,} | {row['within_3']:,} | "
            f"{row['hand_outside_box']:,} | {resets} |"
        )


if __name__ == "__main__":
    main()
