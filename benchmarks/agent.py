"""`python -m benchmarks.agent [--steps N] [--agent autonomous|autonomous_2008]`: the autonomous
learner's training speed (timesteps/s with everything on: world, activation loop, abstraction
learning, RL problems) and where the time goes, measured by timing the session's own parts
(nothing re-implemented here).

Prints one line per report period and a breakdown at the end."""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

import torch
from hydra import compose, initialize_config_dir

from devlearn import config as project_config
from devlearn.learner import TrainingSetup
from devlearn.registry import make_learner


def timed(seconds: dict, name: str, function):
    def wrapper(*args, **kwargs):
        start = time.perf_counter()
        try:
            return function(*args, **kwargs)
        finally:
            seconds[name] += time.perf_counter() - start

    return wrapper


def main() -> None:
    parser = argparse.ArgumentParser(description=" ".join(__doc__.split("\n\n")[0].split()))
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--report-every", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--agent", choices=["autonomous", "autonomous_2008"], default="autonomous")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. agent.abstraction.stream.chunk=100")
    args = parser.parse_args()
    with initialize_config_dir(config_dir=str(project_config.CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"agent={args.agent}", f"seed={args.seed}", *args.overrides])
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    session = learner.training_session(
        TrainingSetup(project_config.world_config(cfg), project_config.task(cfg), args.seed)
    )
    seconds: dict[str, float] = defaultdict(float)
    model = learner.abstraction
    session.world.step = timed(seconds, "world (physics + perception)", session.world.step)
    session.controller.act = timed(seconds, "activation loop (backchaining, RL problems)", session.controller.act)
    model._update = timed(seconds, "abstraction: events, contingency counts, activations", model._update)
    model.learn = timed(seconds, "abstraction: learning pass (landmarks, contexts, rules)", model.learn)
    model.on_learning_pass[:] = [
        timed(seconds, "CPT tables + RL problem sync", refresh) for refresh in model.on_learning_pass
    ]
    model.spaces.code = timed(seconds, "qualitative coding", model.spaces.code)
    print(f"{'timestep':>9s} {'rules':>6s} {'landmarks':>10s} {'RL problems':>12s} {'steps/s':>8s}")
    start, done = time.perf_counter(), 0
    while done < args.steps:
        chunk = min(args.report_every, args.steps - done)
        session.advance(chunk)
        done += chunk
        stats = learner.statistics()
        print(
            f"{done:9d} {stats['rules']:6d} {stats['landmarks']:10d} {stats['rl_problems']:12d} "
            f"{done / (time.perf_counter() - start):8.0f}",
            flush=True,
        )
    total = time.perf_counter() - start
    print(f"\n{args.steps / total:.0f} timesteps/s over {args.steps} steps ({total:.1f} s); where the time goes:")
    for name, value in sorted(seconds.items(), key=lambda item: -item[1]):
        print(f"  {value / total:6.1%}  {value:7.1f} s  {name}")
    print("  (coding is also counted inside the parts that call it)")


if __name__ == "__main__":
    torch.set_num_threads(1)
    main()
