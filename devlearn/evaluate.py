"""`python -m devlearn.evaluate agent=NAME eval.regime=REGIME eval.trials=N seed=K [checkpoint=PATH] [--replay DIR]`

Scores one learner on the shared evaluator and prints one JSON line. With `--replay DIR`
(`eval.replay_dir=DIR`) it also draws the trials there (devlearn/replays.py): a GIF of each
of the first `eval.replay_trials` and the first `eval.replay_grid` trials' paths in one PNG.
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
    replay_dir = cfg.eval.replay_dir
    result = evaluate(
        learner, trials, project_config.world_config(cfg), project_config.task(cfg), record=replay_dir is not None
    )
    summary = {"agent": learner.name, "seed": int(cfg.seed), "checkpoint": cfg.checkpoint, **result.summary()}
    # what was evaluated: the learner's knowledge counts (rules, landmarks, ... for the agent)
    counts = {k: v for k, v in learner.knowledge_summary().items() if isinstance(v, (int, float))}
    if counts:
        summary["knowledge"] = counts
    if replay_dir is not None:
        from devlearn.replays import write_replays

        title = f"{learner.name}, seed {cfg.seed}, {trials.regime} trials"
        written = write_replays(
            result, context.geometry, replay_dir, int(cfg.eval.replay_trials), int(cfg.eval.replay_grid), title
        )
        summary["replays"] = [str(path) for path in written]
    return summary


def replay_flag(argv: list[str]) -> list[str]:
    """`--replay DIR` (or `--replay=DIR`) as the Hydra override eval.replay_dir=DIR."""
    out, arguments = [], iter(argv)
    for argument in arguments:
        if argument == "--replay":
            folder = next(arguments, None)
            if folder is None:
                print("error: --replay needs a folder", file=sys.stderr)
                sys.exit(2)
            out.append(f"eval.replay_dir={folder}")
        elif argument.startswith("--replay="):
            out.append(f"eval.replay_dir={argument.split('=', 1)[1]}")
        else:
            out.append(argument)
    return out


@hydra.main(version_base="1.3", config_path="../conf", config_name="evaluate")
def main(cfg: DictConfig) -> None:
    with project_config.one_line_errors():
        print(json.dumps(run(cfg)))


if __name__ == "__main__":
    sys.argv[1:] = replay_flag(sys.argv[1:])
    project_config.check_overrides(sys.argv[1:], "evaluate")
    main()
