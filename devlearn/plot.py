"""Success-rate curves: one run's curve.png now; sweeps (Figures 5 and 6) aggregate seeds."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from devlearn.results import read_curve  # noqa: E402


def plot_run(curve_path: str | Path, out_path: str | Path, title: str = "") -> Path:
    rows = read_curve(curve_path)
    figure, axes = plt.subplots(figsize=(6, 4))
    for regime in sorted({r["regime"] for r in rows}):
        mine = [r for r in rows if r["regime"] == regime]
        axes.plot([r["timestep"] for r in mine], [r["success_rate"] for r in mine], marker="o", label=regime)
    axes.set_xlabel("timesteps")
    axes.set_ylabel("success rate")
    axes.set_ylim(0, 1)
    axes.set_title(title)
    axes.legend()
    axes.grid(alpha=0.3)
    figure.tight_layout()
    out_path = Path(out_path)
    figure.savefig(out_path, dpi=100)
    plt.close(figure)
    return out_path
