"""`python -m benchmarks.world`: how fast the world runs, each face against raw physics.

Figures are control timesteps per second (one timestep = 10 physics substeps of 5 ms)
summed over worlds, and the ratio of each to raw `mujoco.mj_step` on the same model.
"""

from __future__ import annotations

import argparse
import json
import time

import mujoco
import numpy as np
import torch


def timed(function, steps: int, repeats: int = 3) -> float:
    """Best of `repeats` runs (the least disturbed by the rest of the machine)."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return steps / best


def raw_physics(steps: int) -> float:
    from devlearn.world.physics import load_model

    model = load_model()
    data = mujoco.MjData(model)
    data.qpos[:4] = [0.0, 0.0, 4.0, 4.0]
    motors = np.random.default_rng(0).uniform(-1000, 1000, (steps, 2))

    def run():
        for t in range(steps):
            data.ctrl[:] = motors[t]
            mujoco.mj_step(model, data, nstep=10)

    return timed(run, steps)


def dm_control_env(steps: int) -> float:
    from devlearn.world.suite import make_environment

    env = make_environment(seed=0)
    env.reset()
    motors = np.random.default_rng(0).uniform(-1000, 1000, (steps, 2))
    return timed(lambda: [env.step(motors[t]) for t in range(steps)], steps)


def torchrl_env(n_worlds: int, steps: int) -> float:

    from devlearn.world.torchrl_env import ArmBlockEnv

    env = ArmBlockEnv(n_worlds)
    td = env.reset()
    motors = (torch.rand(steps, n_worlds, 2, generator=torch.Generator().manual_seed(0)) * 2 - 1) * 1000

    def run():
        nonlocal td
        for t in range(steps):
            td.set("action", motors[t])
            td = env.step_and_maybe_reset(td)[1]

    return timed(run, steps * n_worlds)


def batched_evaluator(n_trials: int) -> tuple[float, float]:
    from baselines.scripted import ScriptedController
    from devlearn.learner import LearnerContext
    from devlearn.task import TaskConfig
    from devlearn.task.evaluator import evaluate
    from devlearn.task.trials import make_trials
    from devlearn.world.physics import Geometry, load_model
    from devlearn.world.world import WorldConfig

    task = TaskConfig()
    goals = task.goal_list()
    geometry, config = Geometry.from_model(load_model()), WorldConfig()
    trials = make_trials(0, "uniform", n_trials, task, geometry, config)

    start = time.perf_counter()
    result = evaluate(ScriptedController(LearnerContext(geometry, goals)), trials, config)
    seconds = time.perf_counter() - start
    steps = int(result.steps.sum())  # each trial's world is stepped until its outcome
    return steps / seconds, seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=5000, help="control steps per measurement")
    args = parser.parse_args()
    torch.set_num_threads(1)
    raw = raw_physics(args.steps)
    figures = {"raw mujoco.mj_step (10 substeps)": raw, "dm_control environment": dm_control_env(args.steps // 2)}
    figures["torchrl env, N = 1"] = torchrl_env(1, args.steps // 2)
    figures["torchrl env, N = 100"] = torchrl_env(100, max(10, args.steps // 100))
    evaluator_rate, evaluator_seconds = batched_evaluator(100)
    figures["batched evaluator, 100 trials (scripted)"] = evaluator_rate
    print(f"{'what':45s} {'steps/s':>10s} {'ratio to raw':>13s}")
    for name, rate in figures.items():
        print(f"{name:45s} {rate:10.0f} {rate / raw:13.2f}")
    print(f"one evaluation of 100 trials with the scripted controller: {evaluator_seconds:.2f} s")
    print(
        json.dumps({k: round(v, 1) for k, v in figures.items()} | {"evaluation_seconds": round(evaluator_seconds, 3)})
    )


if __name__ == "__main__":
    main()
