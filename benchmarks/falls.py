"""`python -m benchmarks.falls RUN_DIR [RUN_DIR ...] [--drop 0.1] [--regimes hard uniform] | --reread JSONL...`

What breaks when an autonomous run's success falls. For every drop of at least `--drop`
between two consecutive checkpoints of a run's curve (curve.csv), both checkpoints are
loaded and compared along each goal's chain, as the evaluator's controller walks it:

* the goal's rule (the most reliable predictor of the goal's event): made, dropped, replaced
  by another (the old one gone, or still there and outranked), or the same;
* its context (the variables of CPT(r)); the variables of its plan (a one-variable context
  is planned over two), or the plan made or gone; the landmarks on the context, inserted or
  moved;
* Good(CPT(r)) (the cells the plan aims at) and the plan (its states, episodes, and the
  states where the goal plan knows a way on);
* the rule that would bring its E1 about (the backchainer's most reliable predictor), for a
  sensor E1;

and the drop's trials are run again on both checkpoints (the same trials the curve was
made on) to say which trials went from success to failure, and how (a wrong-way hit or a
time-out). `--pair A B` compares two checkpoint files of one run instead. Prints one JSON line
per drop, then a table of the causes found, with their counts: the first change along the
chain, in the order above, of each goal that lost trials. `--reread JSONL...` reads the causes
of stored reports (those JSON lines) again, without the checkpoints. Evaluation is read-only: the tool
learns nothing and writes nothing.
"""

from __future__ import annotations

import argparse
import csv
import json
from collections import Counter
from pathlib import Path

import torch
from omegaconf import OmegaConf

from devlearn import config as project_config
from devlearn.checkpoints import load_learner_state
from devlearn.registry import make_learner
from devlearn.task.evaluator import evaluate

# the order a goal's chain is read in; a goal's cause is the first of these that changed
CAUSES = (
    "no rule for the goal",
    "rule made",
    "rule dropped, an older one took over",
    "rule replaced, the old one gone",
    "rule outranked, the old one still there",
    "context changed",
    "plan's variables changed, or its plan made or gone",
    "landmarks on the context inserted or moved",
    "Good cells changed",
    "plan changed",
    "E1's rule changed",
    "nothing along the chain changed",
)


def drops(curve: Path, threshold: float, regimes: list[str]) -> list[dict]:
    """Consecutive checkpoints of curve.csv whose success rate fell by at least `threshold`."""
    rates: dict[str, list[tuple[int, float]]] = {}
    with curve.open() as f:
        for row in csv.DictReader(f):
            rates.setdefault(row["regime"], []).append((int(row["timestep"]), float(row["success_rate"])))
    found = []
    for regime in regimes:
        points = sorted(rates.get(regime, []))
        for (before, rate_before), (after, rate_after) in zip(points, points[1:]):
            if rate_before - rate_after >= threshold - 1e-9:
                found.append({"regime": regime, "from": before, "to": after, "rates": [rate_before, rate_after]})
    return found


def load(run_dir: Path, checkpoint: Path):
    """The run's learner (its own config.yaml) with the checkpoint's knowledge, and that config."""
    cfg = OmegaConf.load(run_dir / "config.yaml")
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    load_learner_state(learner, checkpoint)
    return learner, cfg


def checkpoint_at(run_dir: Path, step: int) -> Path:
    path = run_dir / "checkpoints" / f"step_{step:07d}.pt"
    if not path.exists():
        raise SystemExit(f"error: {path} is missing (the run's checkpoints are needed, not only results/)")
    return path


def goal_chain(learner, goal: int) -> dict | None:
    """What the controller reads for one goal, as plain data (None: no rule predicts it)."""
    abstraction, knowledge = learner.abstraction, learner.knowledge
    rules, spaces, names = abstraction.rules, abstraction.spaces, abstraction.names
    candidates = knowledge.backchainer.predictors(rules, learner.goal_event(goal))
    if len(candidates) == 0:
        return None
    rule = int(candidates[rules.best_reliability[candidates].argmax()])
    context = rules.context_of(rule)
    good = [
        ", ".join(f"{names[v]} {spaces.describe(v, c)}" for v, c in zip(context, cell))
        for cell in knowledge.tables.good(rule)
    ]
    uid = int(rules.uid[rule])
    problem = knowledge.problems.get(uid)
    plan = None
    if problem is not None:
        policy = knowledge.policy(problem, for_goals=True)
        plan = {
            "variables": [names[v] for v in problem.context],
            "states": problem.n_states,
            "episodes": problem.episodes,
            "reached": problem.reached,
            "states_knowing_a_way": sum(policy.knows_a_way(state) for state in problem.row_of),
        }
    e1 = tuple(int(x) for x in rules.e1[rule])
    e1_rule = None
    if e1[0] not in knowledge.motors:
        before = knowledge.backchainer.predictors(rules, e1)
        if len(before):
            e1_rule = abstraction.describe_rule(int(before[rules.best_reliability[before].argmax()]))
    return {
        "uid": uid,
        "rule": abstraction.describe_rule(rule),
        "best_reliability": round(float(rules.best_reliability[rule]), 4),
        "activations": int(rules.activations[rule]),
        "context": [names[v] for v in context],
        "landmarks": {names[v]: [round(x, 3) for x in spaces.values(v)] for v in context},
        "good": good,
        "plan": plan,
        "e1_rule": e1_rule,
        "uids": set(rules.uid.tolist()),  # every rule of the checkpoint: was the old goal rule kept?
    }


def cause(before: dict | None, after: dict | None) -> str:
    """The first change along one goal's chain from one checkpoint to the next (CAUSES)."""
    if after is None:
        return "no rule for the goal"
    if before is None:
        return "rule made"
    if before["uid"] != after["uid"]:
        if before["uid"] in after["uids"]:
            return "rule outranked, the old one still there"
        return (
            "rule replaced, the old one gone"
            if after["uid"] not in before["uids"]
            else "rule dropped, an older one took over"
        )
    if before["context"] != after["context"]:
        return "context changed"
    if _plan_variables(before["plan"]) != _plan_variables(after["plan"]):
        return "plan's variables changed, or its plan made or gone"
    if before["landmarks"] != after["landmarks"]:
        return "landmarks on the context inserted or moved"
    if before["good"] != after["good"]:
        return "Good cells changed"
    if _plan_shape(before["plan"]) != _plan_shape(after["plan"]):
        return "plan changed"
    if before["e1_rule"] != after["e1_rule"]:
        return "E1's rule changed"
    return "nothing along the chain changed"


def reread(report: dict) -> dict:
    """A stored report (one JSON line) with each goal's cause read again by `cause`; a goal whose
    rule changed keeps the cause it was stored with (telling those apart needs the checkpoints)."""
    for found in report["goals"].values():
        before, after = found["before"], found["after"]
        if before is None or after is None or before["uid"] == after["uid"]:
            found["cause"] = cause(before, after)
    return report


def _plan_variables(plan: dict | None):
    return None if plan is None else plan["variables"]


def _plan_shape(plan: dict | None):
    """What a plan is, not how often it was practised: its variables, states, and where it knows a way."""
    return None if plan is None else (plan["variables"], plan["states"], plan["states_knowing_a_way"])


def flips(before, after, trials) -> dict[str, dict[str, int]]:
    """Per goal: trials won at both checkpoints, lost (to a wrong-way hit or a time-out), gained."""
    names = [goal.name for goal in trials.goals]
    out = {name: Counter() for name in names}
    for trial, (a, b) in enumerate(zip(before.outcome.tolist(), after.outcome.tolist())):
        goal = names[int(trials.goal[trial])]
        if a == 1 and b == 1:
            out[goal]["kept"] += 1
        elif a == 1:
            out[goal]["lost: wrong direction" if b == -1 else "lost: time ran out"] += 1
        elif b == 1:
            out[goal]["gained"] += 1
    return {goal: dict(counts) for goal, counts in out.items()}


def compare(run_dir: Path, before_path: Path, after_path: Path, regime: str) -> dict:
    """Two checkpoints of one run along every goal's chain, and the regime's trials on both."""
    learners, results = [], []
    for path in (before_path, after_path):
        learner, cfg = load(run_dir, path)
        trials = project_config.trials(cfg, regime)
        results.append(evaluate(learner, trials, project_config.world_config(cfg), project_config.task(cfg)))
        learners.append(learner)
    trial_flips = flips(*results, trials)
    goals = {}
    for goal, spec in enumerate(trials.goals):
        chains = [goal_chain(learner, goal) for learner in learners]
        lost = sum(n for kind, n in trial_flips[spec.name].items() if kind.startswith("lost"))
        goals[spec.name] = {
            "cause": cause(*chains),
            "lost": lost,
            "trials": trial_flips[spec.name],
            "before": _public(chains[0]),
            "after": _public(chains[1]),
        }
    return {
        "run": str(run_dir),
        "regime": regime,
        "checkpoints": [before_path.name, after_path.name],
        "success_rates": [r.success_rate for r in results],
        "goals": goals,
    }


def _public(chain: dict | None) -> dict | None:
    return None if chain is None else {k: v for k, v in chain.items() if k != "uids"}


def table(reports: list[dict]) -> str:
    """The causes of the goals that lost trials, with how many drops and trials each explains."""
    goals, trials = Counter(), Counter()
    for report in reports:
        for found in report["goals"].values():
            if found["lost"]:
                goals[found["cause"]] += 1
                trials[found["cause"]] += found["lost"]
    lines = ["| first change along the goal's chain | goals that lost trials | trials lost |", "|---|---|---|"]
    lines += [f"| {c} | {goals[c]} | {trials[c]} |" for c in sorted(goals, key=CAUSES.index)]  # unknown: ValueError
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", type=Path, nargs="*", help="run directories with their checkpoints")
    parser.add_argument("--drop", type=float, default=0.1, help="a fall of at least this between checkpoints")
    parser.add_argument("--regimes", nargs="+", default=["hard", "uniform"])
    parser.add_argument("--pair", type=Path, nargs=2, metavar=("A", "B"), help="two checkpoints of the one run")
    parser.add_argument(
        "--reread",
        type=Path,
        nargs="+",
        metavar="JSONL",
        help="stored reports: their causes read again, no checkpoints",
    )
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    reports = []
    if bool(args.reread) == bool(args.runs):
        raise SystemExit("error: give the run directories (RUN_DIR ...) or --reread JSONL, not both")
    for path in args.reread or []:
        for line in path.read_text().splitlines():
            if line.strip():
                reports.append(reread(json.loads(line)))
                print(json.dumps(reports[-1]))
    if args.pair:
        if len(args.runs) != 1:
            raise SystemExit("error: --pair compares two checkpoints of one run: give one RUN_DIR")
        for regime in args.regimes:
            reports.append(compare(args.runs[0], *args.pair, regime))
            print(json.dumps(reports[-1]), flush=True)
    for run_dir in [] if args.pair else args.runs:
        for fall in drops(run_dir / "curve.csv", args.drop, args.regimes):
            before, after = checkpoint_at(run_dir, fall["from"]), checkpoint_at(run_dir, fall["to"])
            reports.append({**compare(run_dir, before, after, fall["regime"]), "curve": fall["rates"]})
            print(json.dumps(reports[-1]), flush=True)
    print(f"\n{len(reports)} comparisons\n")
    print(table(reports))


if __name__ == "__main__":
    with project_config.one_line_errors():
        main()
