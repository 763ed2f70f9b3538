"""`python -m benchmarks.paper_claims RUNS [--agent autonomous|autonomous_2008] [--toward DIR] [--trials N]`

The paper's claims about what its agent learns (sections 5-6), each measured on a sweep's
autonomous runs: RUNS holds `<agent>/seed_K/` run directories (knowledge.jsonl and their
checkpoints, e.g. runs/paper from `python -m devlearn.train -m +experiment=paper`). Each
claim is read from the final checkpoint of every seed; `--toward DIR` adds the transfer
claim against learners trained on the new goal (`python -m devlearn.train -m
+experiment=toward agent=tile_sarsa seed=0,1,2,3,4`, DIR their runs). Prints one JSON line
per claim, then the claims as a markdown table (the README's).
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

import torch

from devlearn import timeline
from devlearn.inspect import load_knowledge
from devlearn.model.abstraction import Abstraction
from devlearn.world import perception

UX, UY, HX, HY, BX, BY, BA, D_DOT = perception.indices(["ux", "uy", "hx", "hy", "bx", "by", "ba", "d_dot"])
HAND_MOTION = set(perception.indices(["hx_dot", "hy_dot"]))
NEAR = 1.0  # a landmark "at" a place of the world: within 1.0 (the hand's half-width)


def final_checkpoints(runs: Path, agent: str = "autonomous") -> dict[int, Path]:
    """{seed: run directory} of every finished run of `agent` under RUNS."""
    found = {}
    for summary in sorted((runs / agent).glob("seed_*/summary.json")):
        found[int(json.loads(summary.read_text())["seed"])] = summary.parent
    if not found:
        raise SystemExit(f"error: no finished {agent} runs under {runs / agent}")
    return found


def last_checkpoint(run_dir: Path) -> Path:
    return run_dir / "checkpoints" / json.loads((run_dir / "checkpoints" / "latest.json").read_text())["file"]


def nearest(values: list[float], target: float) -> float | None:
    return min(values, key=lambda v: abs(v - target)) if values else None


def rules_with(abstraction: Abstraction, e2_variables: set[int]) -> list[int]:
    rules = abstraction.rules
    return [r for r in range(len(rules)) if int(rules.e2[r, 0]) in e2_variables]


def tray_edges(geometry) -> dict[str, float]:
    """Where bx, by (the block's centre) leave the tray's support: its half-width plus the block's."""
    return {"bx": geometry.tray_half[0] + geometry.block_half, "by": geometry.tray_half[1] + geometry.block_half}


def measure_seed(abstraction: Abstraction, geometry) -> dict:
    spaces, rules = abstraction.spaces, abstraction.rules
    found = {}
    # the dead zone: landmarks on the motors near +-300 (paper 6: "finds those important landmarks")
    found["motor_landmarks"] = {
        name: [nearest(spaces.values(v), -geometry.dead_zone), nearest(spaces.values(v), geometry.dead_zone)]
        for name, v in (("ux", UX), ("uy", UY))
    }
    # the tray's edges: landmarks on bx, by where the block's centre leaves the tray's support,
    # and rules whose E2 is the block leaving view (with bx or by in the context: "when b_x
    # reaches the edge")
    edges = tray_edges(geometry)
    found["tray_edge_landmarks"] = {
        name: [m for m in spaces.values(v) if abs(abs(m) - edges[name]) <= NEAR] for name, v in (("bx", BX), ("by", BY))
    }
    gone = [r for r in rules_with(abstraction, {BA}) if int(rules.e2[r, 2]) < spaces.n_values(BA) - 1]
    found["rules_block_leaves_view"] = [
        {
            "rule": abstraction.describe_rule(r),
            "context_holds_bx_or_by": bool({BX, BY} & set(rules.context_of(r))),
            "best_reliability": round(float(rules.best_reliability[r]), 4),
        }
        for r in gone
    ]
    # the reach limits: landmarks on hx, hy there, and hand-motion rules with hx or hy in the context
    limits = {
        "hx": (geometry.reach_low[0], geometry.reach_high[0]),
        "hy": (geometry.reach_low[1], geometry.reach_high[1]),
    }
    found["reach_limit_landmarks"] = {
        name: [m for m in spaces.values(v) if min(abs(m - limit) for limit in limits[name]) <= NEAR]
        for name, v in (("hx", HX), ("hy", HY))
    }
    hand = rules_with(abstraction, HAND_MOTION)
    found["hand_motion_rules"] = len(hand)
    found["hand_motion_rules_with_hand_position"] = sum(1 for r in hand if {HX, HY} & set(rules.context_of(r)))
    # moving away from the block: rules whose E2 is d' > 0 (the distance grows)
    away = [r for r in rules_with(abstraction, {D_DOT}) if int(rules.e2[r, 1]) > spaces.n_values(D_DOT) // 2]
    found["rules_moving_away"] = len(away)
    reliable = abstraction.config.rules.predicted_reliability  # theta_sr: "reliable"
    found["reliable_rules_moving_away"] = sum(1 for r in away if float(rules.best_reliability[r]) >= reliable)
    found["best_rule_moving_away"] = (
        None
        if not away
        else max(
            (
                {"rule": abstraction.describe_rule(r), "best_reliability": float(rules.best_reliability[r])}
                for r in away
            ),
            key=lambda x: x["best_reliability"],
        )
    )
    found["rules"] = len(rules)
    return found


def developmental_order(run_dir: Path) -> dict:
    rows, history, world = timeline.load_run(run_dir)
    return timeline.summarise(timeline.appearances(history, world), timeline.exploration_shares(rows, world), world)


def evaluate_on_toward(run_dir: Path, trials: int, agent: str = "autonomous") -> dict[str, float]:
    """The final checkpoint (or, for agent=random, random motors) scored on the goal of
    conf/experiment/toward.yaml, as it is, on the seed's own trials."""
    from hydra import compose, initialize_config_dir

    from devlearn.config import CONF_DIR
    from devlearn.evaluate import run

    seed = json.loads((run_dir / "summary.json").read_text())["seed"]
    rates = {}
    for regime in ("hard", "uniform"):
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose(
                config_name="evaluate",
                overrides=[
                    "+experiment=toward",
                    f"agent={agent}",
                    f"seed={seed}",
                    f"eval.regime={regime}",
                    f"eval.trials={trials}",
                    *([f"checkpoint={last_checkpoint(run_dir)}"] if agent != "random" else []),
                ],
            )
        rates[regime] = run(cfg)["success_rate"]
    return rates


def trained_on_toward(directory: Path) -> dict:
    """Learners trained on the toward goal (`<agent>/seed_K/curve.csv` under `directory`; such a
    directory keeps no summary.json): each agent's final rates per regime and its steps."""
    from devlearn.plot import collect, final_rates

    runs = collect(directory, finished_only=False)
    if not runs:
        raise SystemExit(f"--toward {directory}: no <agent>/seed_K/curve.csv under it")
    finals = {}
    for agent, curves in runs.items():
        finals[agent] = {regime: final_rates(curves, regime) for regime in ("hard", "uniform")}
        finals[agent]["steps"] = max(r["timestep"] for rows in curves.values() for r in rows)
    return finals


def mean_sd(values: list[float]) -> str:
    if len(values) < 2:
        return f"{values[0]:.2f}" if values else "-"
    return f"{statistics.mean(values):.2f} (s = {statistics.stdev(values):.2f})"


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", type=Path)
    parser.add_argument("--toward", type=Path, default=None, help="runs of learners trained on the toward goal")
    parser.add_argument("--trials", type=int, default=100, help="evaluation trials per regime on the toward goal")
    parser.add_argument("--agent", default="autonomous", help="whose runs: autonomous (default) or autonomous_2008")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    from devlearn.world.arm_block import ARM_BLOCK

    geometry = ARM_BLOCK.geometry()
    seeds = final_checkpoints(args.runs, args.agent)
    per_seed, orders, toward, floor = {}, {}, {}, {}
    for seed, run_dir in seeds.items():
        abstraction, _ = load_knowledge(last_checkpoint(run_dir))
        rows = [json.loads(line) for line in (run_dir / "knowledge.jsonl").read_text().splitlines() if line]
        per_seed[seed] = {**measure_seed(abstraction, geometry), "rl_problems": rows[-1]["rl_problems"]}
        orders[seed] = developmental_order(run_dir)
        toward[seed] = evaluate_on_toward(run_dir, args.trials, agent=args.agent)
        floor[seed] = evaluate_on_toward(run_dir, args.trials, agent="random")
    for seed in seeds:
        print(
            json.dumps(
                {
                    "seed": seed,
                    **per_seed[seed],
                    "order": orders[seed],
                    "toward": toward[seed],
                    "toward_random_motors": floor[seed],
                }
            )
        )
    trained = trained_on_toward(args.toward) if args.toward else {}
    if trained:
        print(json.dumps({"trained_on_toward": trained}))

    n = len(seeds)
    motor = [abs(x) for s in per_seed.values() for pair in s["motor_landmarks"].values() for x in pair if x is not None]
    tray = sum(1 for s in per_seed.values() if any(s["tray_edge_landmarks"].values()))
    gone = sum(1 for s in per_seed.values() if s["rules_block_leaves_view"])
    gone_at_edge = [
        max((r["best_reliability"] for r in s["rules_block_leaves_view"] if r["context_holds_bx_or_by"]), default=None)
        for s in per_seed.values()
    ]
    at_edge = [b for b in gone_at_edge if b is not None]
    reach = sum(1 for s in per_seed.values() if any(s["reach_limit_landmarks"].values()))
    reach_rules = [s["hand_motion_rules_with_hand_position"] for s in per_seed.values()]
    away = sum(1 for s in per_seed.values() if s["reliable_rules_moving_away"])
    away_rel = [s["best_rule_moving_away"]["best_reliability"] for s in per_seed.values() if s["best_rule_moving_away"]]
    first = {
        group: [
            o["groups"][group]["first_rule"] for o in orders.values() if o["groups"][group]["first_rule"] is not None
        ]
        for group in timeline.GROUPS
    }
    share = {
        group: (
            [o["groups"][group]["share_first"] for o in orders.values() if o["intervals"]],
            [o["groups"][group]["share_last"] for o in orders.values() if o["intervals"]],
        )
        for group in timeline.GROUPS
    }
    lines = ["| claim (paper) | here | measured |", "|---|---|---|"]

    def row(claim, verdict, measured):
        lines.append(f"| {claim} | {verdict} | {measured} |")

    row(
        "finds the important landmarks (±300 on the motors, 6)",
        "yes" if motor and max(abs(m - geometry.dead_zone) for m in motor) <= 50 else "partly",
        f"nearest landmarks to ±300: {min(motor):.0f}–{max(motor):.0f} in magnitude, {n} seeds",
    )
    order_text = "; ".join(f"{group}: first rule at {min(first[group]):,}" for group in timeline.GROUPS if first[group])
    share_text = ", ".join(
        f"{group} {statistics.mean(share[group][0]):.2f} → {statistics.mean(share[group][1]):.2f}"
        for group in timeline.GROUPS
        if share[group][0] and (statistics.mean(share[group][0]) or statistics.mean(share[group][1]))
    )
    # the claim's two halves: the first rules come in order of distance from the motors, and
    # the share of what the agent sets out to do moves outward over the run
    earliest = [
        min(first[g]) for g in ("hand motion", "hand-block relation", "block motion", "block in view") if first[g]
    ]
    in_order = earliest == sorted(earliest)
    outward = [g for g in ("block motion", "block in view") if share[g][0]]
    moved_out = bool(outward) and all(statistics.mean(share[g][1]) > statistics.mean(share[g][0]) for g in outward)
    row(
        "exploration begins near the motors and moves to external objects (6)",
        "yes" if in_order and moved_out else ("partly" if in_order or moved_out else "no"),
        f"{order_text} (earliest over seeds); share of the rules set out to activate, first → last 20,000 steps: "
        f"{share_text}",
    )
    row(
        "learns when the block will disappear off the tray (6)",
        "yes" if tray == n and len(at_edge) == n else ("partly" if tray or gone else "no"),
        f"landmarks on bx or by within {NEAR} of the tray's edge for the block's centre "
        f"(±{tray_edges(geometry)['bx']:g}): {tray}/{n} seeds; a rule whose E2 is the block leaving view: "
        f"{gone}/{n} seeds, with bx or by in its context: {len(at_edge)}/{n}"
        + (f" (each seed's best reliability: {min(at_edge):.2f}–{max(at_edge):.2f})" if at_edge else ""),
    )
    row(
        "learns the limits of its movement (6)",
        "yes" if reach == n and min(reach_rules) > 0 else ("partly" if reach or any(reach_rules) else "no"),
        f"landmarks on hx or hy within {NEAR} of the reach limits (±{geometry.reach_high[0]:g}): {reach}/{n} seeds; "
        f"hand-motion rules with hx or hy in the context: {min(reach_rules)}–{max(reach_rules)} per seed",
    )
    row(
        "learns to move away from the block (6)",
        "yes" if away == n else ("partly" if away else "no"),
        f"a rule whose E2 is d' > 0 with best reliability >= 0.6: {away}/{n} seeds"
        + (f" (each seed's best: {min(away_rel):.2f}–{max(away_rel):.2f})" if away_rel else ""),
    )
    problems = [s["rl_problems"] for s in per_seed.values()]
    row(
        "30.8 ± 3.77 RL problems (6)",
        "yes" if abs(statistics.mean(problems) - 30.8) <= 2 * 3.77 else "no",
        f"{mean_sd(problems)} at the end",
    )
    rules = [s["rules"] for s in per_seed.values()]
    row(
        "250–300 rules (6)",
        "yes" if 250 <= min(rules) and max(rules) <= 300 else "partly",
        f"{min(rules)}–{max(rules)} at the end (our cap: 300)",
    )
    hard = [t["hard"] for t in toward.values()]
    uniform = [t["uniform"] for t in toward.values()]
    floor_hard, floor_uniform = [f["hard"] for f in floor.values()], [f["uniform"] for f in floor.values()]
    measured = (
        f"the block pushed toward the agent, a goal added only in conf/, no retraining: {mean_sd(hard)} hard, "
        f"{mean_sd(uniform)} uniform (random motors on the same trials: "
        f"{mean_sd(floor_hard)} / {mean_sd(floor_uniform)})"
    )
    trained_level = []
    for agent, rates in trained.items():
        measured += (
            f"; {agent} trained {rates['steps']:,} steps on it: {mean_sd(rates['hard'])} / {mean_sd(rates['uniform'])}"
        )
        trained_level.append(statistics.mean(rates["hard"]))
    above_floor = statistics.mean(hard) > statistics.mean(floor_hard) + 0.05
    verdict = (
        "no"
        if not above_floor
        else ("yes" if trained_level and statistics.mean(hard) >= max(trained_level) else "partly")
    )
    row("uses the knowledge learned during one task to learn another (6)", verdict, measured)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
