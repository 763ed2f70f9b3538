"""`python -m devlearn.inspect CHECKPOINT [--json] [--rules N] [--problems N] [--figures DIR]`: what an agent knows.

Prints the landmarks per variable, the rules <C : E1 => E2> with their contexts, best
reliabilities, activation counts and Good sets, and (for the autonomous agent) its RL
problems: the rule each serves, its state space, episodes, and the greedy policy over the
context states it has visited. CHECKPOINT is a file written by
`devlearn.model.save_abstraction` or a training checkpoint of the autonomous agent.
"""

from __future__ import annotations

import argparse
import json
import sys

from devlearn.checkpoints import read_checkpoint
from devlearn.control.rl_problem import RLProblem, RLSettings
from devlearn.model.abstraction import Abstraction, AbstractionConfig
from devlearn.qualitative import cells
from devlearn.world.declaration import WorldDeclaration, world_with_names


def load_knowledge(path, world: WorldDeclaration | None = None, payload=None) -> tuple[Abstraction, list[RLProblem]]:
    """A checkpoint's abstraction and RL problems, read with `world`'s variables (when not given, the
    declared world whose variables the abstraction was learned over); `payload`: the file at `path`
    already read (`read_checkpoint`), so a caller that needs more of it reads it once."""
    payload = read_checkpoint(path) if payload is None else payload
    state = payload["learner"].get("abstraction") if isinstance(payload["learner"], dict) else None
    if state is None:
        raise ValueError(f"checkpoint {path} holds a {payload['agent']!r} learner, which has no learned abstraction")
    try:
        config = AbstractionConfig.from_dict(state["config"])
    except (TypeError, ValueError) as error:
        raise ValueError(f"checkpoint {path} was written by another version of the abstraction ({error})") from None
    abstraction = Abstraction(config, (world or world_with_names(state["names"])).variables)
    abstraction.load_state_dict(state)
    problems = payload["learner"].get("problems", {"problems": []})["problems"]
    return abstraction, [RLProblem.from_state(p, RLSettings()) for p in problems]


def acts_through_motor_map(payload: dict) -> bool:
    """Whether a checkpoint's agent (its `read_checkpoint` payload) acts through a fitted motor map
    (agent.motor_map): its motors then command the effector's motion."""
    learner = payload["learner"]
    return isinstance(learner, dict) and bool(learner.get("motor_map"))


def describe_problems(abstraction: Abstraction, problems: list[RLProblem]) -> list[dict]:
    """Each RL problem as plain data: its rule, state space, episodes and greedy policy."""
    rule_of = {uid: r for r, uid in enumerate(abstraction.rules.uid.tolist())}
    spaces, names = abstraction.spaces, abstraction.names
    described = []
    for problem in problems:
        rule = rule_of.get(problem.rule_uid)
        policy = []
        for state, action in problem.greedy_policy().items():
            codes = cells.cell_codes(state, problem.state_sizes)
            policy.append(
                {
                    "state": {names[v]: spaces.describe(v, c) for v, c in zip(problem.context, codes)},
                    "action": {
                        names[m]: spaces.describe(m, c) for m, c in zip(problem.motors, problem.action_codes(action))
                    },
                    "value": round(float(problem.values(state)[action]), 4),
                }
            )
        described.append(
            {
                "rule": None if rule is None else abstraction.describe_rule(rule),
                "context": [names[v] for v in problem.context],
                "states": problem.n_states,
                "actions": problem.n_actions,
                "episodes": problem.episodes,
                "reached_good": problem.reached,
                "greedy_policy": policy,
            }
        )
    return described


def render(knowledge: dict, limit: int | None, problem_limit: int | None = 10) -> str:
    lines = [
        f"timestep {knowledge['timestep']}: {len(knowledge['rules'])} rules, {knowledge['events']} events, "
        f"{knowledge['contingency_pairs']} contingency pairs with counts",
        "",
        "landmarks:",
    ]
    for name, values in knowledge["landmarks"].items():
        lines.append(f"  {name:7s} " + (", ".join(f"{v:.4g}" for v in values) if values else "-"))
    lines += ["", "rules (best reliability, activations, Good set):"]
    rules = sorted(knowledge["rules"], key=lambda r: (-r["best_reliability"], -r["activations"]))
    for rule in rules[:limit]:
        good = "; ".join("(" + ", ".join(cell) + ")" for cell in rule["good"]) or "-"
        lines.append(f"  {rule['rule']}  brel={rule['best_reliability']:.3f}  n={rule['activations']}  Good: {good}")
    if limit is not None and len(rules) > limit:
        lines.append(f"  ... {len(rules) - limit} more (--rules 0 for all)")
    problems = sorted(knowledge.get("rl_problems", []), key=lambda p: -p["episodes"])
    if problems:
        lines += [
            "",
            f"RL problems ({len(problems)}; episodes, episodes that reached Good, greedy policy "
            "over the visited context states):",
        ]
    for problem in problems[:problem_limit]:
        lines.append(
            f"  {problem['rule']}  states={problem['states']} actions={problem['actions']} "
            f"episodes={problem['episodes']} reached={problem['reached_good']}"
        )
        for entry in problem["greedy_policy"]:
            state = ", ".join(f"{k}={v}" for k, v in entry["state"].items())
            action = ", ".join(f"{k}={v}" for k, v in entry["action"].items())
            lines.append(f"      {state}  ->  {action}  (Q={entry['value']:.3f})")
    if problem_limit is not None and len(problems) > problem_limit:
        lines.append(f"  ... {len(problems) - problem_limit} more (--problems 0 for all)")
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint")
    parser.add_argument("--json", action="store_true", help="machine-readable output")
    parser.add_argument("--rules", type=int, default=40, help="rules to list (0 = all)")
    parser.add_argument("--problems", type=int, default=10, help="RL problems to list, most practised first (0 = all)")
    parser.add_argument(
        "--figures",
        default=None,
        metavar="DIR",
        help="also draw each two-variable CPT (the paper's Figure 2c) as a PNG in DIR",
    )
    args = parser.parse_args(argv)
    try:
        payload = read_checkpoint(args.checkpoint)
        abstraction, problems = load_knowledge(args.checkpoint, payload=payload)
        knowledge = {**abstraction.knowledge(), "rl_problems": describe_problems(abstraction, problems)}
    except (ValueError, FileNotFoundError) as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)
    if args.figures:
        from devlearn.pictures import draw_knowledge

        geometry = world_with_names(abstraction.names).geometry()
        mapped = acts_through_motor_map(payload)
        for path in draw_knowledge(abstraction, args.figures, problems, geometry, mapped=mapped):
            print(path, file=sys.stderr)
    if args.json:
        print(json.dumps(knowledge))
    else:
        print(render(knowledge, args.rules or None, args.problems or None))


if __name__ == "__main__":
    main()
