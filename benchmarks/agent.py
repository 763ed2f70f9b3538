"""`python -m benchmarks.agent [--steps N] [--agent autonomous|autonomous_2008] [--from CHECKPOINT] [--evaluate]`: the
autonomous learner's training speed (timesteps/s with everything on: world, activation loop, abstraction
learning, RL problems) and where the time goes, measured by timing the session's own parts
(nothing re-implemented here).

Prints one line per report period and a breakdown at the end. With `--from CHECKPOINT` (a
training run's `checkpoints/step_N.pt`) it goes on from there instead, with that run's
config.yaml: the speed late in a run, where the knowledge is large (the rules, landmarks and
plans of 200,000 steps cost more per learning pass than those of the first 20,000). With
`--evaluate` it trains nothing and times one evaluation of the checkpoint (`eval.trials` hard
trials, 100 by default), the physics' share apart."""

from __future__ import annotations

import argparse
import time
from collections import defaultdict
from pathlib import Path

import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from devlearn import config as project_config
from devlearn.checkpoints import load_learner_state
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
    parser.add_argument("--from", dest="start", type=Path, help="a run's checkpoints/step_N.pt to go on from")
    parser.add_argument("--evaluate", action="store_true", help="time one evaluation of the checkpoint instead")
    args = parser.parse_args()
    if args.start is None:
        with initialize_config_dir(config_dir=str(project_config.CONF_DIR), version_base="1.3"):
            overrides = [f"agent={args.agent}", f"seed={args.seed}", *args.overrides]
            cfg = compose(config_name="config", overrides=overrides)
    else:  # the run's own configuration (its seed and agent), with any overrides on top
        cfg = OmegaConf.merge(
            OmegaConf.load(args.start.parent.parent / "config.yaml"), OmegaConf.from_dotlist(args.overrides)
        )
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    session = learner.training_session(
        TrainingSetup(project_config.world_config(cfg), project_config.task(cfg), int(cfg.seed))
    )
    offset = 0  # the timestep the benchmark starts at
    if args.start is not None:  # as `python -m devlearn.train` resumes a run
        extra = load_learner_state(learner, args.start)
        session.load_state_dict(extra["session"])
        offset = int(extra["step"])
        print(f"from {args.start} (seed {cfg.seed}, agent {cfg.agent.name}, timestep {offset})")
    seconds: dict[str, float] = defaultdict(float)
    if args.evaluate:
        return time_evaluation(learner, cfg, seconds)
    model = learner.abstraction
    session.world.step = timed(seconds, "world (physics + perception)", session.world.step)
    session.controller.act = timed(seconds, "activation loop (backchaining, RL problems)", session.controller.act)
    model._update = timed(seconds, "abstraction: events, contingency counts, activations", model._update)
    model.learn = timed(seconds, "abstraction: learning pass (landmarks, contexts, rules)", model.learn)
    model.spaces.code = timed(seconds, "qualitative coding", model.spaces.code)
    knowledge = learner.knowledge  # a pass's changes routed to the plans, the tables re-read
    knowledge.absorb = timed(
        seconds, "plans and CPT tables after a pass (model counts, sync, planning)", knowledge.absorb
    )
    planner = knowledge.planner
    planner.replan = timed(seconds, "plans: replanned after a pass (inside the above)", planner.replan)
    print(f"{'timestep':>9s} {'rules':>6s} {'landmarks':>10s} {'RL problems':>12s} {'steps/s':>8s}")
    start, done = time.perf_counter(), 0
    while done < args.steps:
        chunk = min(args.report_every, args.steps - done)
        session.advance(chunk)
        done += chunk
        stats = learner.statistics()
        print(
            f"{offset + done:9d} {stats['rules']:6d} {stats['landmarks']:10d} {stats['rl_problems']:12d} "
            f"{done / (time.perf_counter() - start):8.0f}",
            flush=True,
        )
    total = time.perf_counter() - start
    print(f"\n{args.steps / total:.0f} timesteps/s over {args.steps} steps ({total:.1f} s); where the time goes:")
    for name, value in sorted(seconds.items(), key=lambda item: -item[1]):
        print(f"  {value / total:6.1%}  {value:7.1f} s  {name}")
    print("  (coding is also counted inside the parts that call it, the replanning inside the plans' part)")


def time_evaluation(learner, cfg, seconds: dict) -> None:
    """One evaluation of the learner on the shared evaluator, hard trials, timed whole and in
    its physics (which steps each world until its trial's outcome)."""
    from devlearn.task.evaluator import evaluate
    from devlearn.world import physics

    physics.BatchedPhysics.step = timed(seconds, "physics", physics.BatchedPhysics.step)
    trials = project_config.trials(cfg, "hard")
    start = time.perf_counter()
    result = evaluate(learner, trials, project_config.world_config(cfg), project_config.task(cfg))
    total = time.perf_counter() - start
    print(
        f"one evaluation of {len(trials)} hard trials: {total:.2f} s, {result.successes} successes; "
        f"physics {seconds['physics']:.2f} s, the rest (the agent acting, perception, outcomes) "
        f"{total - seconds['physics']:.2f} s; {int(result.steps.max())} steps"
    )


if __name__ == "__main__":
    torch.set_num_threads(1)
    with project_config.one_line_errors():  # a run directory of another version: its unknown setting, in one line
        main()
