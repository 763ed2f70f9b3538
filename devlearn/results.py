"""Curves on disk: one row per (timestep, regime) evaluation, written atomically as CSV."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from devlearn.checkpoints import atomic_write_text

CURVE_FIELDS = ("timestep", "regime", "successes", "trials", "success_rate")


def write_curve(path: str | Path, rows: list[dict]) -> None:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=CURVE_FIELDS, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, buffer.getvalue())


def read_curve(path: str | Path) -> list[dict]:
    with open(path, newline="") as handle:
        return [
            {
                "timestep": int(r["timestep"]),
                "regime": r["regime"],
                "successes": int(r["successes"]),
                "trials": int(r["trials"]),
                "success_rate": float(r["success_rate"]),
            }
            for r in csv.DictReader(handle)
        ]


# wandb's offline run file (run-<id>.wandb): a 7-byte header, then protobuf `Record`s in the
# LevelDB log format (32 KiB blocks; each piece has a 4-byte checksum, a 2-byte length and a
# type: 1 whole, 2 first, 3 middle, 4 last). wandb 0.31 ships no reader, so here is one.
_WANDB_HEADER, _WANDB_BLOCK = 7, 32 * 1024


def read_wandb_history(run_file: str | Path) -> list[dict]:
    """The history rows (`wandb.log` calls) of an offline run, as {key: value} dicts."""
    import json

    from wandb.proto import wandb_internal_pb2

    data = Path(run_file).read_bytes()
    if not data.startswith(b":W&B"):
        raise ValueError(f"{run_file} is not a wandb run file")
    rows, pieces, offset = [], [], _WANDB_HEADER
    while offset + 7 <= len(data):
        room = _WANDB_BLOCK - offset % _WANDB_BLOCK
        if room < 7:  # a piece header never straddles blocks: the rest is padding
            offset += room
            continue
        length = int.from_bytes(data[offset + 4 : offset + 6], "little")
        kind = data[offset + 6]
        if kind == 0:  # zero padding to the end of the block
            offset += room
            pieces = []
            continue
        pieces.append(data[offset + 7 : offset + 7 + length])
        offset += 7 + length
        if kind in (1, 4):  # a record is complete
            record = wandb_internal_pb2.Record()
            record.ParseFromString(b"".join(pieces))
            pieces = []
            if record.WhichOneof("record_type") == "history":
                rows.append(
                    {item.key or "/".join(item.nested_key): json.loads(item.value_json) for item in record.history.item}
                )
    return rows


def write_block(path: str | Path, start: str, end: str, body: str) -> Path:
    """Replace what lies between the lines `start` and `end` of a markdown file by `body`."""
    path = Path(path)
    text = path.read_text()
    if start not in text or end not in text.split(start, 1)[1]:
        raise ValueError(f"{path} has no generated block ({start} ... {end})")
    before, rest = text.split(start, 1)
    atomic_write_text(path, f"{before}{start}\n{body}{end}{rest.split(end, 1)[1]}")
    return path


# a results directory's README.md holds its table of committed runs between these two lines;
# `python -m devlearn.results DIR --write DIR/README.md` rewrites it, and a test checks it
def runs_start(results_dir: str | Path) -> str:
    directory = Path(results_dir).as_posix()
    return f"<!-- runs table: python -m devlearn.results {directory} --write {directory}/README.md -->"


RUNS_END = "<!-- end -->"


def runs_table(results_dir: str | Path) -> str:
    """Every finished run directly under results_dir (<agent>/seed_<k>/), grouped by learner,
    commit and MuJoCo version (from its provenance.json), with the command that makes it (the
    experiment its config.yaml names)."""
    import json

    from omegaconf import OmegaConf

    groups: dict[tuple[str, str, str, str], list[int]] = {}
    for summary_path in sorted(Path(results_dir).glob("*/seed_*/summary.json")):
        summary = json.loads(summary_path.read_text())
        provenance = json.loads((summary_path.parent / "provenance.json").read_text())
        experiment = OmegaConf.load(summary_path.parent / "config.yaml").experiment_name
        key = (
            summary["agent"],
            str(provenance["git_commit"])[:7],
            str(provenance["packages"].get("mujoco")),
            experiment,
        )
        groups.setdefault(key, []).append(int(summary["seed"]))
    lines = ["| learner | seeds | commit | MuJoCo | command |", "|---|---|---|---|---|"]
    for (agent, commit, mujoco, experiment), seeds in sorted(groups.items()):
        listed = ",".join(str(s) for s in sorted(seeds))
        command = (
            f"python -m devlearn.train -m +experiment={experiment} agent={agent} seed={listed} wandb.mode=disabled"
        )
        lines.append(f"| `{agent}` | {listed} | {commit} | {mujoco} | `{command}` |")
    return "\n".join(lines) + "\n"


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser(description="the table of committed runs, from their provenance.json")
    parser.add_argument("results_dir")
    parser.add_argument("--write", default=None, help="rewrite this markdown file's runs table instead of printing it")
    args = parser.parse_args()
    if args.write:
        print(write_block(args.write, runs_start(args.results_dir), RUNS_END, runs_table(args.results_dir)))
    else:
        print(runs_table(args.results_dir), end="")


if __name__ == "__main__":
    main()
