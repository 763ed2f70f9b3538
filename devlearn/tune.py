"""Tuning studies with Hydra's Optuna sweeper, the same budget for every learner.

    python -m devlearn.tune -m +experiment=tune_dqn        # or tune_ppo, tune_tile_sarsa
    python -m devlearn.tune report runs/tune_dqn/multirun  # the study as a table (markdown)

Each Optuna trial is one configuration: it trains the learner on every tuning seed
(`tune.seeds`, 100-102: never the results' seeds 0-4, whose evaluation trials stay unseen)
for the full `train.steps` and returns the mean final success rate over those seeds and
`train.regimes`, which the sweeper maximises. A trial's runs land in its job directory
(`runs/<experiment>/multirun/<trial>/seed_K`, resumable like any run) with `trial.json`
(its parameters, per-seed finals, score); the sweeper writes the best parameters to
`optimization_results.yaml` beside them.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import hydra
import yaml
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf, open_dict

from devlearn import config as project_config
from devlearn.checkpoints import atomic_write_text
from devlearn.train import run


def trial(cfg: DictConfig, trial_dir: Path) -> dict:
    """Train on every tuning seed; the score is the mean final success rate."""
    if not cfg.tune.seeds:
        raise ValueError("tune.seeds is empty: a trial needs at least one tuning seed")
    if any(int(seed) < 100 for seed in cfg.tune.seeds):
        raise ValueError(f"tune.seeds {list(cfg.tune.seeds)}: tune on seeds 100 and up (0-4 are the results')")
    finals = {}
    for seed in cfg.tune.seeds:
        seed_cfg = cfg.copy()
        with open_dict(seed_cfg):
            seed_cfg.seed = int(seed)
            seed_cfg.train.run_dir = str(trial_dir / f"seed_{seed}")
        finals[int(seed)] = run(seed_cfg)["final_success_rate"]
    rates = [rate for final in finals.values() for rate in final.values()]
    return {"finals": finals, "score": sum(rates) / len(rates)}


@hydra.main(version_base="1.3", config_path="../conf", config_name="config")
def main(cfg: DictConfig) -> float:
    hydra_cfg = HydraConfig.get()
    trial_dir = Path(hydra_cfg.sweep.dir) / hydra_cfg.sweep.subdir if hydra_cfg.mode.name == "MULTIRUN" else None
    if trial_dir is None:
        trial_dir = Path(cfg.train.run_dir).parent / "single_trial"
    with project_config.one_line_errors():
        result = trial(cfg, trial_dir)
    overrides = list(hydra_cfg.overrides.task)
    record = {"overrides": overrides, **result, "agent": OmegaConf.to_container(cfg.agent, resolve=True)}
    atomic_write_text(trial_dir / "trial.json", json.dumps(record, indent=2))
    print(json.dumps({"overrides": overrides, "score": result["score"]}))
    return float(result["score"])


def _cell(value: str) -> str:
    try:
        number = float(value)
    except ValueError:
        return value
    return value if number.is_integer() else f"{number:.3g}"


def report(sweep_dir: Path) -> str:
    """The study in one markdown table: each trial's swept parameters, per-seed finals, score."""
    trials = sorted(
        (json.loads(p.read_text()) | {"dir": p.parent.name} for p in sweep_dir.glob("*/trial.json")),
        key=lambda t: int(t["dir"]) if t["dir"].isdigit() else t["dir"],
    )
    if not trials:
        raise FileNotFoundError(f"no trial.json under {sweep_dir}")
    values = [dict(o.split("=", 1) for o in t["overrides"] if "=" in o) for t in trials]
    keys = sorted({k for v in values for k in v})
    swept = [k for k in keys if len({v.get(k) for v in values}) > 1]
    fixed = [f"{k}={values[0][k]}" for k in keys if k not in swept and k in values[0]]
    seeds = sorted({int(s) for t in trials for s in t["finals"]})
    regimes = sorted({r for t in trials for f in t["finals"].values() for r in f})
    header = [f"seed {s} ({' / '.join(regimes)})" for s in seeds]
    lines = [
        "| trial | " + " | ".join(k.removeprefix("agent.") for k in swept + header) + " | score |",
        "|---" * (2 + len(swept) + len(seeds)) + "|",
    ]
    best = max(t["score"] for t in trials)
    for t, v in zip(trials, values):
        finals = [t["finals"].get(str(s), {}) for s in seeds]
        cells = [_cell(v.get(k, "")) for k in swept]
        cells += [" / ".join(f"{f.get(r, float('nan')):.2f}" for r in regimes) for f in finals]
        score = f"**{t['score']:.3f}**" if t["score"] == best else f"{t['score']:.3f}"
        lines.append(f"| {t['dir']} | " + " | ".join(cells) + f" | {score} |")
    lines += ["", f"Every trial: {' '.join(fixed)}; score = mean final success over the seeds and regimes."]
    results = sweep_dir / "optimization_results.yaml"
    if results.exists():
        best_found = yaml.safe_load(results.read_text())
        lines.append(
            f"Best (the sweeper's optimization_results.yaml): {best_found.get('best_params')} "
            f"-> {best_found.get('best_value')}"
        )
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "report":
        with project_config.one_line_errors():
            if len(sys.argv) != 3:
                raise ValueError("usage: python -m devlearn.tune report SWEEP_DIR")
            print(report(Path(sys.argv[2])), end="")
    else:
        project_config.check_overrides(sys.argv[1:], "config")
        main()
