"""Tuning studies (devlearn/tune.py): a trial's score is the mean final success over its tuning
seeds, the results' seeds are refused, and Hydra's Optuna sweeper runs trials end to end."""

import json
import subprocess
import sys

import pytest
from hydra import compose, initialize_config_dir

from devlearn.config import CONF_DIR
from devlearn.tune import report, trial

SHORT = ["train.steps=1600", "train.checkpoint_every=800", "eval.trials=4", "train.progress=false"]


def _config(*overrides):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=["agent=tile_sarsa", "wandb.mode=disabled", *SHORT, *overrides])


def test_a_trial_scores_the_mean_final_success_over_its_tuning_seeds(tmp_path):
    result = trial(_config("tune.seeds=[100,101]", "eval.trials=10"), tmp_path)
    summaries = [json.loads((tmp_path / f"seed_{s}" / "summary.json").read_text()) for s in (100, 101)]
    rates = [r for s in summaries for r in s["final_success_rate"].values()]
    assert [s["seed"] for s in summaries] == [100, 101] and len(rates) == 4
    assert result["score"] == pytest.approx(sum(rates) / 4)
    assert result["finals"][100] == summaries[0]["final_success_rate"]


def test_tuning_refuses_the_results_seeds(tmp_path):
    with pytest.raises(ValueError, match="100 and up"):
        trial(_config("tune.seeds=[100,3]"), tmp_path)
    with pytest.raises(ValueError, match="empty"):
        trial(_config("tune.seeds=[]"), tmp_path)


def test_the_optuna_sweep_runs_its_trials_and_the_report_lists_them(tmp_path):
    command = [
        sys.executable, "-m", "devlearn.tune", "-m", "+experiment=tune_tile_sarsa", *SHORT,
        "tune.seeds=[100]", "hydra.sweeper.n_trials=2", "hydra.launcher.n_jobs=1", f"hydra.sweep.dir={tmp_path}",
    ]  # fmt: skip
    subprocess.run(command, check=True, capture_output=True, timeout=600)
    trials = sorted(tmp_path.glob("*/trial.json"))
    assert len(trials) == 2
    table = report(tmp_path)
    rows = [line for line in table.splitlines() if line.startswith("| ") and not line.startswith("| trial")]
    assert [row.split(" | ")[0] for row in rows] == ["| 0", "| 1"] and "Best (the sweeper's" in table
    swept = [json.loads(t.read_text())["agent"]["tile_widths"] for t in trials]
    assert all(w["cx"] in (1.0, 2.0, 4.0) and w["cy"] in (1.0, 2.0, 4.0) for w in swept)
