"""`python -m benchmarks.serial_arm_rules RUN_DIR... [--step N] [--markdown]`

What the autonomous agent learned on the serial arm (docs/serial_arm.md), read from each run's
checkpoint at timestep N (default: its last):

* what the motors are: the torques, or (the default agent, `agent.motor_map`) commands of the
  hand's motion through its motor map, the joints then reading 0 to the rules;
* the motor rules: a motor turning its own joint (`tau1 -> ... => q1' -> ...`), and a motor
  moving the hand (`tau2 -> ... => hy' -> ...`, E2 on hx', hy', cx' or cy'), with how many of
  the latter hold a joint angle (q1, q2) or the hand's place (hx, hy) in their context: where
  the same torque moves the hand another way, a rule needs the pose to be reliable;
* the landmarks on the torques and the joint angles;
* the contact rules (`d -> 0 => bx' / by' -> ...`: a touch moves the block): reliability,
  activations and Good set, and their RL problems' size and practice.

One JSON line per run; `--markdown` prints the tables docs/serial_arm.md shows instead.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from devlearn.checkpoints import read_checkpoint
from devlearn.inspect import acts_through_motor_map, describe_problems, load_knowledge
from devlearn.world.declaration import world_with_names

HAND_MOTION = ("hx_dot", "hy_dot", "cx_dot", "cy_dot")
POSE, HAND_PLACE = ("q1", "q2"), ("hx", "hy")


def checkpoint_at(run_dir: Path, step: int | None) -> Path:
    checkpoints = run_dir / "checkpoints"
    if step is None:
        return checkpoints / json.loads((checkpoints / "latest.json").read_text())["file"]
    path = checkpoints / f"step_{step:07d}.pt"
    if not path.exists():
        raise SystemExit(f"error: {run_dir} has no checkpoint at {step}")
    return path


def read_run(run_dir: Path, step: int | None = None) -> dict:
    checkpoint = checkpoint_at(run_dir, step)
    payload = read_checkpoint(checkpoint)
    abstraction, problems = load_knowledge(checkpoint, payload=payload)
    world = world_with_names(abstraction.names)
    if world.name != "serial_arm":
        raise SystemExit(f"error: {run_dir} is a run on {world.name!r}, not the serial arm")
    knowledge = abstraction.knowledge()
    motors, names, rules = set(world.motors), abstraction.names, abstraction.rules
    d = world.index("d")
    touch = (d, *[abstraction.spaces.code_value(d, 0.0)] * 2)  # E1 `d -> 0`: (variable, low code, high code)
    joint_rules, hand_rules, contact_rules = [], [], []
    for r, rule in enumerate(knowledge["rules"]):  # knowledge() lists the rules in their order
        cause, effect = names[int(rules.e1[r, 0])], names[int(rules.e2[r, 0])]
        entry = {k: rule[k] for k in ("rule", "context", "best_reliability", "activations", "good")}
        if cause in motors and effect in ("q1_dot", "q2_dot"):
            joint_rules.append(entry)
        elif cause in motors and effect in HAND_MOTION:
            hand_rules.append(entry)
        elif tuple(rules.e1[r].tolist()) == touch and effect in ("bx_dot", "by_dot"):
            contact_rules.append(entry)
    contact_uids = {r["rule"] for r in contact_rules}
    contact_problems = [
        {k: p[k] for k in ("rule", "context", "states", "actions", "episodes", "reached_good")}
        for p in describe_problems(abstraction, problems)
        if p["rule"] in contact_uids
    ]

    def best(rules):
        return max(rules, key=lambda r: r["best_reliability"], default=None)

    return {
        "run": str(run_dir),
        "timestep": knowledge["timestep"],
        "motors": "hand motion (map)" if acts_through_motor_map(payload) else "torques",
        "rules": len(knowledge["rules"]),
        "torque_joint_rules": len(joint_rules),
        "best_torque_joint_rule": best(joint_rules),
        "torque_hand_rules": len(hand_rules),
        "torque_hand_rules_with_joint_angle": sum(any(v in POSE for v in r["context"]) for r in hand_rules),
        "torque_hand_rules_with_hand_place": sum(any(v in HAND_PLACE for v in r["context"]) for r in hand_rules),
        "torque_hand_rules_without_context": sum(not r["context"] for r in hand_rules),
        "best_torque_hand_rule": best(hand_rules),
        "landmarks": {name: knowledge["landmarks"][name] for name in (*world.motors, *POSE)},
        "contact_rules": sorted(contact_rules, key=lambda r: -r["best_reliability"]),
        "contact_problems": contact_problems,
    }


def rounded(values: list[float], digits: int) -> str:
    return ", ".join(f"{v:.{digits}f}" for v in values)


def markdown(rows: list[dict]) -> str:
    header = "| run | motors | rules | motor → joint | motor → hand (with q1/q2; hx/hy; none) | its most reliable |"
    lines = [header, "|---|---|---:|---:|---|---|"]
    for row in rows:
        best = row["best_torque_hand_rule"]
        told = f"`{best['rule']}` ({best['best_reliability']:.2f}, {best['activations']:,})" if best else "none"
        lines.append(
            f"| {Path(row['run']).name} | {row['motors']} | {row['rules']} | {row['torque_joint_rules']} "
            f"| {row['torque_hand_rules']} "
            f"({row['torque_hand_rules_with_joint_angle']}; {row['torque_hand_rules_with_hand_place']}; "
            f"{row['torque_hand_rules_without_context']}) | {told} |"
        )
    lines += ["", "| run | landmarks on tau1 / tau2 | on q1 / q2 (count, lowest to highest) |", "|---|---|---|"]
    for row in rows:
        marks = row["landmarks"]
        q1, q2 = marks["q1"], marks["q2"]
        lines.append(
            f"| {Path(row['run']).name} | {rounded(marks['tau1'], 0)} / {rounded(marks['tau2'], 0)} | "
            f"{len(q1)}, {min(q1, default=0):.2f} to {max(q1, default=0):.2f} / "
            f"{len(q2)}, {min(q2, default=0):.2f} to {max(q2, default=0):.2f} |"
        )
    lines += [
        "",
        "| run | contact rule | reliability | activations | its plan: states, actions, episodes, reached Good |",
        "|---|---|---:|---:|---|",
    ]
    for row in rows:
        problems = {p["rule"]: p for p in row["contact_problems"]}
        for rule in row["contact_rules"]:
            plan = problems.get(rule["rule"])
            planned = (
                f"{plan['states']:,}, {plan['actions']}, {plan['episodes']}, {plan['reached_good']}" if plan else "none"
            )
            lines.append(
                f"| {Path(row['run']).name} | `{rule['rule']}` | {rule['best_reliability']:.2f} | "
                f"{rule['activations']:,} | {planned} |"
            )
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="autonomous agents' run directories on the serial arm")
    parser.add_argument("--step", type=int, default=None, help="the checkpoint's timestep (default: the last)")
    parser.add_argument("--markdown", action="store_true", help="the tables, not JSON lines")
    args = parser.parse_args(argv)
    rows = [read_run(Path(run), args.step) for run in args.runs]
    if args.markdown:
        print(markdown(rows))
    else:
        for row in rows:
            print(json.dumps(row))


if __name__ == "__main__":
    main()
