"""`python -m benchmarks.same_knowledge A B`: are two runs (or two checkpoints) the same, tensor
for tensor? The check a refactor owes (a change that keeps behaviour keeps every number).

A and B are run directories (`runs/.../seed_K`: curve.csv, knowledge.jsonl and every
checkpoint are compared) or two checkpoint files. Settings (`config` entries), the
checkpoint format's version and wall-clock timings are not compared: a refactor may
reorganise or bump them; the knowledge they produced must not move.
`--ignore KEY` leaves out more keys (e.g. a field a change adds: `--ignore model`).
Prints `IDENTICAL` or the first differences, and exits 1 when they differ.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import torch

IGNORED = {"config", "version", "train_seconds", "collect_seconds", "update_seconds"}


def flatten(value, path: str = "", ignored: frozenset = frozenset(IGNORED)) -> dict[str, object]:
    """Nested dicts/lists/tuples -> {dotted path: leaf}; ignored keys are left out."""
    if isinstance(value, dict):
        leaves = {}
        for key, item in value.items():
            if key in ignored:
                continue
            leaves.update(flatten(item, f"{path}.{key}" if path else str(key), ignored))
        return leaves
    if isinstance(value, (list, tuple)):
        leaves = {}
        for i, item in enumerate(value):
            leaves.update(flatten(item, f"{path}[{i}]", ignored))
        return leaves
    return {path: value}


def same(a, b) -> bool:
    if isinstance(a, torch.Tensor) or isinstance(b, torch.Tensor):
        return (
            isinstance(a, torch.Tensor)
            and isinstance(b, torch.Tensor)
            and a.dtype == b.dtype
            and a.shape == b.shape
            and bool(
                torch.equal(a, b) or (a.is_floating_point() and torch.allclose(a, b, rtol=0, atol=0, equal_nan=True))
            )
        )
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True  # a loss before any update is NaN in both: the same number
    return type(a) is type(b) and a == b


def differences(a, b, limit: int = 10, ignored: frozenset = frozenset(IGNORED)) -> list[str]:
    left, right = flatten(a, ignored=ignored), flatten(b, ignored=ignored)
    found = [f"only in A: {k}" for k in sorted(set(left) - set(right))]
    found += [f"only in B: {k}" for k in sorted(set(right) - set(left))]
    found += [f"differs: {k}" for k in sorted(set(left) & set(right)) if not same(left[k], right[k])]
    return found[:limit]


def load(path: Path):
    return torch.load(path, map_location="cpu", weights_only=True)


def compare(a: Path, b: Path, ignored: frozenset = frozenset(IGNORED)) -> list[str]:
    if a.is_file():
        return differences(load(a), load(b), ignored=ignored)
    found = []
    if (a / "curve.csv").read_text() != (b / "curve.csv").read_text():
        found.append("curve.csv differs")
    # knowledge.jsonl line by line, its timings left out like the checkpoints'
    rows = [[json.loads(line) for line in (run / "knowledge.jsonl").read_text().splitlines()] for run in (a, b)]
    found += [f"knowledge.jsonl: {d}" for d in differences(rows[0], rows[1], ignored=ignored)]
    names = sorted(p.name for p in (a / "checkpoints").glob("step_*.pt"))
    if names != sorted(p.name for p in (b / "checkpoints").glob("step_*.pt")):
        found.append("the checkpoints differ in number")
    for name in names:
        found += [
            f"{name}: {d}"
            for d in differences(load(a / "checkpoints" / name), load(b / "checkpoints" / name), ignored=ignored)
        ]
    return found


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a", type=Path)
    parser.add_argument("b", type=Path)
    parser.add_argument("--ignore", action="append", default=[], metavar="KEY", help="a key to leave out too")
    args = parser.parse_args(argv)
    found = compare(args.a, args.b, frozenset(IGNORED | set(args.ignore)))
    print("IDENTICAL" if not found else "\n".join(found))
    sys.exit(1 if found else 0)


if __name__ == "__main__":
    main()
