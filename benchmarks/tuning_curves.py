"""The tuning runs' curves, kept: `python -m benchmarks.tuning_curves add NAME RUN_DIR...` and
`python -m benchmarks.tuning_curves compare A B [--late T]`.

A rung-2 run (`python -m benchmarks.ladder --rung 2 --seed K --run-dir D ...`) takes about seven
minutes, and a switch is judged on ten tuning seeds against the default on the same ten. The
run directories are scratch; their curves are small. `add` stores each run's curve
(curve.csv: success rate per checkpoint and regime) in benchmarks/tuning_curves.csv under a
configuration name, so a later change compares a new switch with the stored default
instead of re-running it (and a re-run at the head can be checked against the stored one).
Only tuning seeds (>= 100) are kept: the results' seeds 0-4 stay unseen until the final sweep.

`compare A B` prints, per seed both hold and paired: the final success rate and the mean over
the checkpoints from `--late` on (240,000 by default: six checkpoints, less at the mercy of
one checkpoint's swing than the final alone), B - A, and the paired t statistic with its
two-sided p (scipy). The final rate decides a switch; the late mean is a second view. A
third, the curves' swings: the drops of at least `--drop` (0.2 by default) from one checkpoint
to the next, counted over the paired seeds (a plan that a landmark or a context change broke).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
from pathlib import Path

from omegaconf import OmegaConf
from scipy import stats

from devlearn.checkpoints import atomic_write_text

STORE = Path(__file__).with_name("tuning_curves.csv")
COLUMNS = ["configuration", "seed", "timestep", "regime", "success_rate"]
REGIMES = ("hard", "uniform")
FIRST_TUNING_SEED = 100


def read(store: Path = STORE) -> list[dict]:
    if not store.exists():
        return []
    with store.open(newline="") as handle:
        return [
            {
                **row,
                "seed": int(row["seed"]),
                "timestep": int(row["timestep"]),
                "success_rate": float(row["success_rate"]),
            }
            for row in csv.DictReader(handle)
        ]


def run_rows(name: str, run_dir: Path) -> list[dict]:
    """One run's curve as store rows; refuses an unfinished run or a results seed."""
    config = OmegaConf.load(run_dir / "config.yaml")
    seed = int(config.seed)
    if seed < FIRST_TUNING_SEED:
        raise SystemExit(f"{run_dir}: seed {seed} is a results seed; only tuning seeds (>= 100) are kept")
    summary = run_dir / "summary.json"
    if not summary.exists():
        raise SystemExit(f"{run_dir}: no summary.json (the run has not finished)")
    steps = int(json.loads(summary.read_text())["steps"])
    with (run_dir / "curve.csv").open(newline="") as handle:
        curve = list(csv.DictReader(handle))
    if not curve or max(int(row["timestep"]) for row in curve) != steps:
        raise SystemExit(f"{run_dir}: its curve does not reach its {steps} steps")
    return [
        {
            "configuration": name,
            "seed": seed,
            "timestep": int(row["timestep"]),
            "regime": row["regime"],
            "success_rate": float(row["success_rate"]),
        }
        for row in curve
    ]


def add(name: str, run_dirs: list[Path], store: Path = STORE) -> list[int]:
    """Store these runs under `name`, replacing that configuration's rows for the same seeds."""
    new = [row for run_dir in run_dirs for row in run_rows(name, run_dir)]
    seeds = {row["seed"] for row in new}
    kept = [row for row in read(store) if not (row["configuration"] == name and row["seed"] in seeds)]
    rows = sorted(kept + new, key=lambda r: (r["configuration"], r["seed"], r["regime"], r["timestep"]))
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(store, text.getvalue())
    return sorted(seeds)


def scores(
    rows: list[dict], name: str, regime: str, late: int, drop: float = 0.2
) -> dict[int, tuple[float, float, int]]:
    """{seed: (final, mean from `late` on, drops of at least `drop` between checkpoints)} of one
    configuration and regime."""
    by_seed: dict[int, dict[int, float]] = {}
    for row in rows:
        if row["configuration"] == name and row["regime"] == regime:
            by_seed.setdefault(row["seed"], {})[row["timestep"]] = row["success_rate"]
    result = {}
    for seed, curve in by_seed.items():
        last = max(curve)
        window = [rate for step, rate in curve.items() if step >= late]
        rates = [curve[step] for step in sorted(curve)]
        drops = sum(before - after >= drop - 1e-9 for before, after in zip(rates, rates[1:]))
        result[seed] = (curve[last], sum(window) / len(window), drops)
    return result


def paired(a: list[float], b: list[float]) -> tuple[float, float, float]:
    """(mean of b - a, t, two-sided p); t and p are nan with fewer than two pairs or no spread."""
    differences = [y - x for x, y in zip(a, b)]
    mean = sum(differences) / len(differences)
    if len(differences) < 2 or len(set(differences)) < 2:
        return mean, math.nan, math.nan
    result = stats.ttest_rel(b, a)
    return mean, float(result.statistic), float(result.pvalue)


def compare(a: str, b: str, late: int, store: Path = STORE, drop: float = 0.2) -> str:
    rows = read(store)
    names = {row["configuration"] for row in rows}
    for name in (a, b):
        if name not in names:
            raise SystemExit(f"no configuration {name!r} in {store}; it holds: {', '.join(sorted(names)) or 'nothing'}")
    lines = []
    for regime in REGIMES:
        first, second = scores(rows, a, regime, late, drop), scores(rows, b, regime, late, drop)
        seeds = sorted(set(first) & set(second))
        if not seeds:
            raise SystemExit(f"{a} and {b} share no seed")
        lines += [
            f"{regime}: {b} against {a} (final / mean from {late:,} on)",
            "",
            f"| seed | {a} | {b} |",
            "|---|---|---|",
        ]
        for seed in seeds:
            (a_final, a_late, _), (b_final, b_late, _) = first[seed], second[seed]
            lines.append(f"| {seed} | {a_final:.2f} / {a_late:.2f} | {b_final:.2f} / {b_late:.2f} |")
        for index, label in ((0, "final"), (1, "late mean")):
            x, y = [first[s][index] for s in seeds], [second[s][index] for s in seeds]
            mean, t, p = paired(x, y)
            lines.append(
                f"| {label}, mean of {len(seeds)} | {sum(x) / len(x):.3f} | {sum(y) / len(y):.3f} "
                f"(paired {mean:+.3f}, t = {t:.2f}, p = {p:.3g}) |"
            )
        swings = [sum(scores_of[s][2] for s in seeds) for scores_of in (first, second)]
        lines.append(f"| drops of >= {drop:.2f} between checkpoints, {len(seeds)} seeds | {swings[0]} | {swings[1]} |")
        lines.append("")
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    adding = commands.add_parser("add", help="store finished tuning runs' curves under a configuration name")
    adding.add_argument("name")
    adding.add_argument("run_dirs", nargs="+", type=Path)
    comparing = commands.add_parser("compare", help="B against A, per seed and paired")
    comparing.add_argument("a")
    comparing.add_argument("b")
    comparing.add_argument("--late", type=int, default=240_000, help="the late mean starts at this timestep")
    comparing.add_argument(
        "--drop", type=float, default=0.2, help="a swing: a fall of at least this between checkpoints"
    )
    for command in (adding, comparing):
        command.add_argument("--store", type=Path, default=STORE)
    args = parser.parse_args(argv)
    if args.command == "add":
        seeds = add(args.name, args.run_dirs, args.store)
        print(f"{args.name}: seeds {', '.join(map(str, seeds))} stored in {args.store}")
    else:
        print(compare(args.a, args.b, args.late, args.store, args.drop))


if __name__ == "__main__":
    main()
