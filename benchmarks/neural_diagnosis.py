"""`python -m benchmarks.neural_diagnosis RUN_DIR [--regime hard] [--out FILE.md]`

Why a neural reference (ppo, dqn) does or does not learn the task, read off a
training run's checkpoints. At each checkpoint the learner plays the run's own evaluation
trials twice: greedy (as the evaluator scores it) and sampling as it trains, and we count

  still     the share of timesteps (until each trial's outcome) whose motor command moves
            nothing: both |ux| and |uy| inside the dead zone (|u| < 300)
  outcomes  success / wrong direction / time-out over the trials
  V(s0)     the learner's value of the trials' start states (PPO's critic, DQN's max Q)

and, from knowledge.jsonl, the training episodes of the interval before the checkpoint:
how many there were and the share that ended in a success or in a wrong direction (a touch).
Run it on tuning seeds (100 and up) only: the results' evaluation trials stay unseen.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import torch
from omegaconf import OmegaConf

from devlearn import config as project_config
from devlearn.checkpoints import load_learner_state
from devlearn.registry import make_learner
from devlearn.task.evaluator import evaluate


def play(learner, trials, world_config, task, explore: bool, dead_zone: float) -> dict:
    """One pass over the trials, greedy or sampling; commands and start values recorded."""
    act, commands, start_values = learner.act, [], []

    def recording_act(variables, goals, **_):
        if not commands:
            observation = learner.observation(variables, goals).to(torch.float32)
            with torch.no_grad():
                start_values.append(learner.state_value(learner.normalise(observation)))
        motors = act(variables, goals, explore=explore)
        commands.append(motors.clone())
        return motors

    learner.act = recording_act
    try:
        result = evaluate(learner, trials, world_config, task)
    finally:
        del learner.act  # the bound method again
    motors = torch.stack(commands)  # [T, n, 2]
    live = torch.arange(len(motors))[:, None] < result.steps[None, :]
    still = (motors.abs() < dead_zone).all(-1)
    n = len(result.outcome)
    return {
        "success": int((result.outcome == 1).sum()) / n,
        "wrong": int((result.outcome == -1).sum()) / n,
        "timeout": int((result.outcome == 0).sum()) / n,
        "still": float(still[live].float().mean()),
        "start_value": float(start_values[0].mean()),
    }


def diagnose(run_dir: Path, regime: str) -> list[dict]:
    cfg = OmegaConf.load(run_dir / "config.yaml")
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    trials = project_config.trials(cfg, regime)
    world_config, task = project_config.world_config(cfg), project_config.task(cfg)
    dead_zone = project_config.world(cfg).geometry().dead_zone
    training = {row["timestep"]: row.get("training", {}) for row in map(json.loads, open(run_dir / "knowledge.jsonl"))}
    rows, before = [], {}
    for checkpoint in sorted((run_dir / "checkpoints").glob("step_*.pt")):
        load_learner_state(learner, checkpoint)
        timestep = int(checkpoint.stem.split("_")[1])
        now = training.get(timestep, {})
        episodes = now.get("episodes", 0) - before.get("episodes", 0)
        touched = {
            key: (now.get(f"training_{key}", 0) - before.get(f"training_{key}", 0)) / max(episodes, 1)
            for key in ("successes", "wrong")
        }
        before = now
        rows.append(
            {
                "timestep": timestep,
                "greedy": play(learner, trials, world_config, task, False, dead_zone),
                "sampling": play(learner, trials, world_config, task, True, dead_zone),
                "training_episodes": episodes,
                "training_success_share": touched["successes"],
                "training_wrong_share": touched["wrong"],
            }
        )
    return rows


def table(rows: list[dict], title: str) -> str:
    lines = [
        f"### {title}",
        "",
        "| timestep | greedy: success / wrong / time-out | greedy still | sampling: success / wrong / time-out "
        "| sampling still | V(s0) | training episodes | of them success / wrong |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        g, s = row["greedy"], row["sampling"]
        lines.append(
            f"| {row['timestep']:,} | {g['success']:.2f} / {g['wrong']:.2f} / {g['timeout']:.2f} | {g['still']:.2f} "
            f"| {s['success']:.2f} / {s['wrong']:.2f} / {s['timeout']:.2f} | {s['still']:.2f} "
            f"| {g['start_value']:+.3f} "
            f"| {row['training_episodes']} | {row['training_success_share']:.2f} / {row['training_wrong_share']:.2f} |"
        )
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("--regime", default="hard")
    parser.add_argument("--out", type=Path, help="append the table to this markdown file")
    parser.add_argument("--title", help="the table's heading (default: the run directory)")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    with project_config.one_line_errors():
        rows = diagnose(args.run_dir, args.regime)
    text = table(rows, args.title or f"{args.run_dir} ({args.regime})")
    print(text)
    if args.out:
        with open(args.out, "a") as handle:
            handle.write(text + "\n")


if __name__ == "__main__":
    main()
