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
            {"timestep": int(r["timestep"]), "regime": r["regime"], "successes": int(r["successes"]),
             "trials": int(r["trials"]), "success_rate": float(r["success_rate"])}
            for r in csv.DictReader(handle)
        ]
