"""`python -m devlearn.inspect CHECKPOINT [--json] [--rules N]`: what an agent has learned.

Prints the landmarks per variable and the rules <C : E1 => E2> with their contexts, best
reliabilities, activation counts and Good sets. CHECKPOINT is a file written by
`devlearn.model.save_abstraction` (or a training checkpoint of a learner holding one).
"""

from __future__ import annotations

import argparse
import json
import sys

from devlearn.checkpoints import read_checkpoint
from devlearn.model.abstraction import Abstraction, AbstractionConfig


def load_abstraction(path) -> Abstraction:
    payload = read_checkpoint(path)
    state = payload["learner"].get("abstraction") if isinstance(payload["learner"], dict) else None
    if state is None:
        raise ValueError(f"checkpoint {path} holds a {payload['agent']!r} learner, which has no learned abstraction")
    config = AbstractionConfig(**state["config"])
    abstraction = Abstraction(config)
    abstraction.load_state_dict(state)
    return abstraction


def render(knowledge: dict, limit: int | None) -> str:
    lines = [f"timestep {knowledge['timestep']}: {len(knowledge['rules'])} rules, {knowledge['events']} events, "
             f"{knowledge['contingency_pairs']} contingency pairs with counts", "", "landmarks:"]
    for name, values in knowledge["landmarks"].items():
        lines.append(f"  {name:7s} " + (", ".join(f"{v:.4g}" for v in values) if values else "-"))
    lines += ["", "rules (best reliability, activations, Good set):"]
    rules = sorted(knowledge["rules"], key=lambda r: (-r["best_reliability"], -r["activations"]))
    for rule in rules[:limit]:
        good = "; ".join("(" + ", ".join(cell) + ")" for cell in rule["good"]) or "-"
        lines.append(f"  {rule['rule']}  brel={rule['best_reliability']:.3f}  n={rule['activations']}  Good: {good}")
    if limit is not None and len(rules) > limit:
        lines.append(f"  ... {len(rules) - limit} more (--rules 0 for all)")
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint")
    parser.add_argument("--json", action="store_true", help="machine-readable output")
    parser.add_argument("--rules", type=int, default=40, help="rules to list (0 = all)")
    args = parser.parse_args(argv)
    try:
        knowledge = load_abstraction(args.checkpoint).knowledge()
    except (ValueError, FileNotFoundError) as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)
    if args.json:
        print(json.dumps(knowledge))
    else:
        print(render(knowledge, args.rules or None))


if __name__ == "__main__":
    main()
