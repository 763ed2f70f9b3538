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
    if rows:
        axes.legend()
    else:  # train.regimes empty: trained, never evaluated
        axes.text(0.5, 0.5, "not evaluated (train.regimes is empty)", ha="center", transform=axes.transAxes)
    axes.grid(alpha=0.3)
    figure.tight_layout()
    out_path = Path(out_path)
    figure.savefig(out_path, dpi=100)
    plt.close(figure)
    return out_path


# ---------------------------------------------------------------------------- sweeps
FIGURES = {"hard": "figure5_hard", "uniform": "figure6_uniform"}


def run_world(run_dir: Path) -> str | None:
    """The world a run was trained in: its config.yaml's env.world (arm_block in a config from
    before worlds were declared); None without a config."""
    from omegaconf import OmegaConf

    config_path = run_dir / "config.yaml"
    if not config_path.exists():
        return None
    return OmegaConf.select(OmegaConf.load(config_path), "env.world", default="arm_block")


def sweep_runs(sweep_dir: str | Path, finished_only: bool = True) -> list[tuple[Path, str, int]]:
    """(run directory, agent, seed) of every run (a directory with curve.csv) under sweep_dir
    in the sweep's world. A run without summary.json is unfinished and left out, unless
    `finished_only` is false: then it is named by its directories, `<agent>/seed_K`. A sweep
    compares learners on one world, that of its runs nearest its top: a sweep of another world
    inside it (results/serial_arm inside results) is left out; a run without a config is kept."""
    import json

    found = []
    for curve_path in sorted(Path(sweep_dir).rglob("curve.csv")):
        run_dir = curve_path.parent
        summary_path = run_dir / "summary.json"
        if summary_path.exists():
            summary = json.loads(summary_path.read_text())
            agent, seed = summary["agent"], int(summary["seed"])
        elif not finished_only and run_dir.name.startswith("seed_"):
            agent, seed = run_dir.parent.name, int(run_dir.name.removeprefix("seed_"))
        else:
            continue  # unfinished run
        found.append((run_dir, agent, seed, run_world(run_dir), len(run_dir.relative_to(sweep_dir).parts)))
    if not found:
        return []
    top = min(depth for *_, depth in found)
    worlds = {world for *_, world, depth in found if depth == top and world is not None}
    if len(worlds) > 1:
        named = ", ".join(sorted(str(w) for w in worlds))
        raise ValueError(f"{sweep_dir} holds runs of several worlds side by side ({named}): plot each apart")
    return [(run_dir, agent, seed) for run_dir, agent, seed, w, _ in found if w is None or w in worlds]


def collect(sweep_dir: str | Path, finished_only: bool = True) -> dict[str, dict[int, list[dict]]]:
    """{agent: {seed: curve rows}} for every run of the sweep (`sweep_runs`)."""
    runs: dict[str, dict[int, list[dict]]] = {}
    for run_dir, agent, seed in sweep_runs(sweep_dir, finished_only):
        runs.setdefault(agent, {})[seed] = read_curve(run_dir / "curve.csv")
    return runs


def final_rates(curves: dict[int, list[dict]], regime: str) -> list[float]:
    """Each seed's success rate at its last checkpoint under `regime` (seeds without one left out)."""
    values = []
    for rows in curves.values():
        mine = [r for r in rows if r["regime"] == regime]
        if mine:
            values.append(max(mine, key=lambda r: r["timestep"])["success_rate"])
    return values


def worst_falls(curves: dict[int, list[dict]], regime: str) -> list[float]:
    """Each seed's worst fall from its best so far under `regime`: the largest drop, at any
    checkpoint, below the best rate the run had reached by then (0 for a curve that never falls)."""
    falls = []
    for rows in curves.values():
        best, worst = float("-inf"), 0.0
        for row in sorted((r for r in rows if r["regime"] == regime), key=lambda r: r["timestep"]):
            best = max(best, row["success_rate"])
            worst = max(worst, best - row["success_rate"])
        if best > float("-inf"):
            falls.append(worst)
    return falls


def aggregate(curves: dict[int, list[dict]], regime: str):
    """timesteps, mean success rate, standard error over seeds (n - 1 in the deviation)."""
    import numpy as np

    by_step: dict[int, list[float]] = {}
    for rows in curves.values():
        for row in rows:
            if row["regime"] == regime:
                by_step.setdefault(row["timestep"], []).append(row["success_rate"])
    steps = sorted(by_step)
    means = np.array([np.mean(by_step[s]) for s in steps])
    errors = np.array(
        [np.std(by_step[s], ddof=1) / np.sqrt(len(by_step[s])) if len(by_step[s]) > 1 else 0.0 for s in steps]
    )
    return steps, means, errors


# the reference levels drawn dashed in Figures 5 and 6: learners that need no training
REFERENCES = {"random": "random motors (floor)", "scripted": "scripted controller (ceiling)"}


def reference_levels(sweep_dir: str | Path) -> dict[str, dict[str, list[float]]]:
    """{reference: {regime: [success rate per seed]}}: random motors and the scripted
    controller on the very trials the sweep's runs were scored on (each seed's trial sets,
    rebuilt from one of its finished runs' config.yaml)."""
    import torch
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from devlearn import config as project_config
    from devlearn.registry import make_learner
    from devlearn.task.evaluator import evaluate

    configs = {}
    for run_dir, _, _ in sweep_runs(sweep_dir):
        if (run_dir / "config.yaml").exists():
            run_config = OmegaConf.load(run_dir / "config.yaml")
            configs.setdefault(int(run_config.seed), run_config)
    agents = {}
    with initialize_config_dir(config_dir=str(project_config.CONF_DIR), version_base="1.3"):
        for name in REFERENCES:
            agents[name] = compose(config_name="config", overrides=[f"agent={name}"]).agent
    levels: dict[str, dict[str, list[float]]] = {name: {} for name in REFERENCES}
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # every tensor here is small
    try:
        for _, run_config in sorted(configs.items()):
            context = project_config.learner_context(run_config)
            for regime in run_config.train.regimes:
                trials = project_config.trials(run_config, regime)
                for name, agent in agents.items():
                    result = evaluate(
                        make_learner(agent, context),
                        trials,
                        project_config.world_config(run_config),
                        project_config.task(run_config),
                    )
                    levels[name].setdefault(regime, []).append(result.success_rate)
    finally:
        torch.set_num_threads(threads)
    return levels


def plot_sweep(sweep_dir: str | Path, out_dir: str | Path | None = None, references: bool = True) -> list[Path]:
    """Figures 5 and 6 (PNG and PDF) and a table of final success rates (markdown); with
    `references`, random motors' and the scripted controller's levels on the same trials as
    dashed lines and rows."""
    import numpy as np
    from scipy import stats

    runs = collect(sweep_dir)
    if not runs:
        raise ValueError(f"no finished runs (curve.csv + summary.json) under {sweep_dir}")
    levels = reference_levels(sweep_dir) if references else {}
    out_dir = Path(out_dir or sweep_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for regime, stem in FIGURES.items():
        figure, axes = plt.subplots(figsize=(6.5, 4.2))
        for agent, curves in sorted(runs.items()):
            steps, means, errors = aggregate(curves, regime)
            if steps:
                axes.errorbar(
                    steps, means, yerr=errors, marker="o", markersize=3, capsize=3, label=f"{agent} (n={len(curves)})"
                )
        for (name, label), style in zip(REFERENCES.items(), ("--", ":")):
            values = levels.get(name, {}).get(regime)
            if values:
                axes.axhline(
                    float(np.mean(values)), color="grey", ls=style, lw=1.2, label=f"{label}: {np.mean(values):.2f}"
                )
        axes.set_xlabel("timesteps")
        axes.set_ylabel("success rate")
        axes.set_ylim(0, 1.02)
        axes.set_title(f"{regime} goal selection (mean ± standard error over seeds)")
        axes.grid(alpha=0.3)
        axes.legend()
        figure.tight_layout()
        for suffix in (".png", ".pdf"):
            path = out_dir / f"{stem}{suffix}"
            # no creation date in a PDF: the same curves make the same bytes
            figure.savefig(path, dpi=110, metadata={"CreationDate": None} if suffix == ".pdf" else None)
            written.append(path)
        plt.close(figure)
    lines = [
        "| learner | regime | seeds | final success rate (mean ± s.e.) "
        "| worst fall from the run's best so far (mean; worst seed) |",
        "|---|---|---|---|---|",
    ]
    finals: dict[tuple[str, str], list[float]] = {}
    for agent, curves in sorted(runs.items()):
        for regime in FIGURES:
            values = final_rates(curves, regime)
            if values:
                finals[(agent, regime)] = values
                error = np.std(values, ddof=1) / np.sqrt(len(values)) if len(values) > 1 else 0.0
                falls = worst_falls(curves, regime)
                lines.append(
                    f"| {agent} | {regime} | {len(values)} | {np.mean(values):.3f} ± {error:.3f} | "
                    f"{np.mean(falls):.2f}; {max(falls):.2f} |"
                )
    for name, label in REFERENCES.items():
        for regime in FIGURES:
            values = levels.get(name, {}).get(regime)
            if values:
                error = np.std(values, ddof=1) / np.sqrt(len(values)) if len(values) > 1 else 0.0
                row = f"| {label}, untrained, the same trials | {regime} | {len(values)} |"
                lines.append(f"{row} {np.mean(values):.3f} ± {error:.3f} | — |")
    agents = sorted(runs)
    tests = []
    for regime in FIGURES:
        for i, a in enumerate(agents):
            for b in agents[i + 1 :]:
                x, y = finals.get((a, regime), []), finals.get((b, regime), [])
                if len(x) > 1 and len(y) > 1:
                    result = stats.ttest_ind(x, y, equal_var=False)
                    tests.append(f"| {a} vs {b} | {regime} | {result.statistic:.2f} | {result.pvalue:.3g} |")
    if tests:
        lines += [
            "",
            "Welch's two-sample t-test on final success rates:",
            "",
            "| pair | regime | t | p |",
            "|---|---|---|---|",
            *tests,
        ]
    table = out_dir / "final_success_rates.md"
    from devlearn.checkpoints import atomic_write_text

    atomic_write_text(table, "\n".join(lines) + "\n")
    written.append(table)
    return written


# a README's results table of a sweep sits between these two lines; `python -m devlearn.plot
# SWEEP --readme README.md` rewrites what is between them, and a test checks each against results/
def table_start(sweep_dir: str | Path) -> str:
    return f"<!-- results table: python -m devlearn.plot {Path(sweep_dir).as_posix()} --readme README.md -->"


TABLE_END = "<!-- end -->"


def readme_table(sweep_dir: str | Path) -> str:
    """The final success rates at a glance (markdown): one row per learner, hard and uniform
    as mean ± s.e. over its seeds, then the untrained reference levels as `plot_sweep` scored
    them on the same trials (read back from its final_success_rates.md)."""
    import numpy as np

    def cell(values: list[float]) -> str:
        error = np.std(values, ddof=1) / np.sqrt(len(values)) if len(values) > 1 else 0.0
        return f"{np.mean(values):.3f} ± {error:.3f}"

    runs = collect(sweep_dir)
    if not runs:
        raise ValueError(f"no finished runs (curve.csv + summary.json) under {sweep_dir}")
    lines = ["| learner | seeds | hard, final (mean ± s.e.) | uniform, final |", "|---|---|---|---|"]
    for agent, curves in sorted(runs.items(), key=lambda item: -np.mean(final_rates(item[1], "hard"))):
        lines.append(
            f"| `{agent}` | {len(curves)} | " + " | ".join(cell(final_rates(curves, r)) for r in FIGURES) + " |"
        )
    table = Path(sweep_dir) / "final_success_rates.md"
    if table.exists():  # the references' rows, as plot_sweep wrote them
        levels: dict[str, dict[str, str]] = {}
        for row in table.read_text().splitlines():
            parts = [part.strip() for part in row.strip("|").split("|")]
            if len(parts) >= 4 and parts[0].endswith("untrained, the same trials"):
                levels.setdefault(parts[0].removesuffix(", untrained, the same trials"), {})[parts[1]] = parts
        for label, by_regime in levels.items():
            seeds = next(iter(by_regime.values()))[2]
            values = " | ".join(by_regime[r][3] if r in by_regime else "—" for r in FIGURES)
            lines.append(f"| {label}, untrained | {seeds} | {values} |")
    return "\n".join(lines) + "\n"


def write_readme_table(sweep_dir: str | Path, readme: str | Path) -> Path:
    """Replace the table between table_start(sweep_dir) and TABLE_END in `readme` by readme_table(sweep_dir)."""
    from devlearn.results import write_block

    return write_block(readme, table_start(sweep_dir), TABLE_END, readme_table(sweep_dir))


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser(description="Figures 5 and 6 from a directory of runs")
    parser.add_argument("sweep_dir")
    parser.add_argument("--out", default=None, help="where to write (default: the sweep directory)")
    parser.add_argument(
        "--no-references", action="store_true", help="leave out the random-motor and scripted reference levels"
    )
    parser.add_argument(
        "--readme", default=None, help="only rewrite this markdown file's results table from the sweep (no figures)"
    )
    args = parser.parse_args()
    try:
        if args.readme:
            print(write_readme_table(args.sweep_dir, args.readme))
            return
        for path in plot_sweep(args.sweep_dir, args.out, references=not args.no_references):
            print(path)
    except ValueError as error:
        raise SystemExit(f"error: {error}") from None


if __name__ == "__main__":
    main()
