"""`python -m devlearn.evaluate agent=NAME eval.regime=REGIME eval.trials=N seed=K [checkpoint=PATH]`

Scores one learner on the shared evaluator and prints one JSON line.
"""

from __future__ import annotations

import json
import sys

import hydra
from omegaconf import DictConfig

from devlearn import config as project_config
from devlearn.registry import make_learner
from devlearn.task.evaluator import evaluate


def run(cfg: DictConfig) -> dict:
    project_config.apply_threads(cfg)
    context = project_config.learner_context(cfg)
    learner = make_learner(cfg.agent, context)
    if cfg.checkpoint is not None:
        from devlearn.checkpoints import load_learner_state

        load_learner_state(learner, cfg.checkpoint)
    trials = project_config.trials(cfg)
    result = evaluate(learner, trials, project_config.world_config(cfg), project_config.task(cfg))
    return {"agent": learner.name, "seed": int(cfg.seed), "checkpoint": cfg.checkpoint, **result.summary()}


@hydra.main(version_base="1.3", config_path="../conf", config_name="evaluate")
def main(cfg: DictConfig) -> None:
    with project_config.one_line_errors():
        print(json.dumps(run(cfg)))


if __name__ == "__main__":
    project_config.check_overrides(sys.argv[1:], "evaluate")
    main()
