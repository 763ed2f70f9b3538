"""`python -m benchmarks.task_learners [--agent NAME]`: training speed of a learner trained on
the task (tile_sarsa by default; `--agent ppo`, `--agent dqn` for the neural references).

Reports environment timesteps per second (summed over the training worlds) for training
alone and for one evaluation of 100 trials, and where the training time goes (`--profile`;
PPO and DQN also report their collection and optimisation seconds).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

import torch
from hydra import compose, initialize_config_dir

from devlearn import config as project_config
from devlearn.config import CONF_DIR
from devlearn.learner import TrainingSetup
from devlearn.registry import make_learner
from devlearn.task.evaluator import evaluate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--agent", default="tile_sarsa")
    parser.add_argument("--profile", action="store_true", help="print the top functions by cumulative time")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. agent.training_worlds=32")
    args = parser.parse_args()
    torch.set_num_threads(1)
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"agent={args.agent}", *args.overrides])
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    session = learner.training_session(TrainingSetup(project_config.world_config(cfg), project_config.task(cfg), 0))
    # warm up past one PPO batch, past the DQN's first gradient step (learning_starts decisions)
    warm_up = {"ppo": int(cfg.train.checkpoint_every) // 10}.get(args.agent, 1_600)
    if args.agent == "dqn":
        per_batch = int(cfg.agent.timesteps_per_batch)
        warm_up = -(-int(cfg.agent.learning_starts) * int(cfg.agent.action_hold) // per_batch) * per_batch + per_batch
    session.advance(warm_up)
    profiler = cProfile.Profile() if args.profile else None
    start = time.perf_counter()
    if profiler:
        profiler.enable()
    stats = session.advance(args.steps)
    if profiler:
        profiler.disable()
    train_rate = args.steps / (time.perf_counter() - start)
    trials = project_config.trials(cfg, "uniform")
    start = time.perf_counter()
    result = evaluate(learner, trials, project_config.world_config(cfg), project_config.task(cfg))
    seconds = time.perf_counter() - start
    print(f"{args.agent} training: {train_rate:,.0f} timesteps/s ({cfg.agent.training_worlds} worlds)")
    if "collect_seconds" in stats:
        print(f"  since the start: collection {stats['collect_seconds']} s, optimisation {stats['update_seconds']} s")
    print(
        f"one evaluation, 100 trials x up to 300 steps: {seconds:.2f} s "
        f"({int(result.steps.max()) * len(trials) / seconds:,.0f} timesteps/s)"
    )
    print(f"a 340,000-step run with 18 x 2 evaluations: about {340_000 / train_rate + 36 * seconds:.0f} s")
    if profiler:
        pstats.Stats(profiler).sort_stats("cumulative").print_stats(15)


if __name__ == "__main__":
    main()
