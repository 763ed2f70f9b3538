"""`python -m devlearn.train [+experiment=hard] [agent=NAME] [seed=K] [train.steps=N]`

The one training loop for every learner. The learner's own `training_session` gathers
experience (on the task for the baselines, in the open world for the autonomous agent);
this loop advances it in chunks, and at every checkpoint (every 20,000 timesteps) saves
the learner's knowledge atomically, evaluates it with the shared evaluator under each
regime, and rewrites the curve file. A run restarted with the same config resumes from its
last checkpoint. The run directory holds config.yaml, curve.csv, checkpoints/, summary.json
and curve.png.
"""

from __future__ import annotations

import importlib.metadata
import json
import platform
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import hydra
import torch
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from devlearn import config as project_config
from devlearn.checkpoints import atomic_write_text, load_learner_state, save_checkpoint
from devlearn.learner import TrainingSetup
from devlearn.registry import make_learner
from devlearn.results import write_curve
from devlearn.task.evaluator import evaluate

# module name in provenance.json -> its distribution on the package index
PROVENANCE_PACKAGES = {
    "torch": "torch",
    "torchrl": "torchrl",
    "tensordict": "tensordict",
    "mujoco": "mujoco",
    "dm_control": "dm-control",
    "gymnasium": "gymnasium",
    "hydra": "hydra-core",
    "numpy": "numpy",
}


def provenance() -> dict:
    """Git commit and package versions, recorded in every run directory."""
    try:
        commit = (
            subprocess.run(
                ["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=Path(__file__).parent, timeout=10
            ).stdout.strip()
            or None
        )
    except (OSError, subprocess.SubprocessError):
        commit = None
    versions = {}
    for package, distribution in PROVENANCE_PACKAGES.items():
        try:  # the installed distribution's version: dm_control's module has no __version__
            versions[package] = importlib.metadata.version(distribution)
        except importlib.metadata.PackageNotFoundError:  # a missing package only loses its line
            versions[package] = None
    return {"git_commit": commit, "python": platform.python_version(), "packages": versions}


def start_wandb(cfg: DictConfig, run_dir: Path, agent: str):
    """An offline (by default) wandb run for this training run, or None when disabled."""
    mode = str(cfg.wandb.mode)
    if mode not in ("offline", "online", "disabled"):
        raise ValueError(f"wandb.mode must be offline, online or disabled, got {mode!r}")
    if mode == "disabled":
        return None
    import wandb

    return wandb.init(
        mode=mode,
        project=cfg.wandb.project,
        entity=cfg.wandb.entity,
        dir=str(run_dir),
        group=str(cfg.experiment_name),
        tags=[agent, f"seed_{cfg.seed}"],
        name=f"{agent}-seed{cfg.seed}",
        config=OmegaConf.to_container(cfg, resolve=True),
        settings=wandb.Settings(console="off"),
    )


def check(cfg: DictConfig) -> None:
    project_config.check_task(cfg)
    if int(cfg.train.steps) <= 0:
        raise ValueError(f"train.steps must be positive, got {cfg.train.steps}")
    if int(cfg.train.checkpoint_every) <= 0:
        raise ValueError(f"train.checkpoint_every must be positive, got {cfg.train.checkpoint_every}")
    keep = cfg.train.get("keep_checkpoints")
    if keep is not None and int(keep) < 1:
        raise ValueError(f"train.keep_checkpoints must be null (keep all) or at least 1, got {keep}")
    for regime in cfg.train.regimes:
        if regime not in ("uniform", "hard"):
            raise ValueError(f"unknown regime {regime!r} in train.regimes; the regimes are uniform, hard")


def finished_run(run_dir: Path, cfg: DictConfig) -> dict | None:
    """The summary of a run that already reached train.steps (a restarted sweep skips it)."""
    summary = run_dir / "summary.json"
    if not (cfg.train.resume and summary.exists()):
        return None
    done = json.loads(summary.read_text())
    if done.get("steps") != int(cfg.train.steps) or done.get("agent") != cfg.agent.name:
        return None
    print(f"{run_dir}: already finished ({done['steps']} steps), skipped", file=sys.stderr)
    return done


@dataclass
class Progress:
    """Where a run stands: the timestep reached, the curve so far, the last training statistics,
    the seconds spent training (evaluations apart), one knowledge record per checkpoint."""

    step: int = 0
    curve: list = field(default_factory=list)
    stats: dict = field(default_factory=dict)
    train_seconds: float = 0.0
    knowledge: list = field(default_factory=list)


def run(cfg: DictConfig) -> dict:
    """Train the configured learner to train.steps, a checkpoint and an evaluation under each
    regime every train.checkpoint_every timesteps; resume from the last checkpoint if there is one."""
    check(cfg)
    project_config.apply_threads(cfg)
    torch.manual_seed(int(cfg.seed))
    run_dir = Path(cfg.train.run_dir)
    finished = finished_run(run_dir, cfg)
    if finished is not None:
        return finished
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    world_config, task = project_config.world_config(cfg), project_config.task(cfg)
    session = learner.training_session(TrainingSetup(world_config, task, int(cfg.seed)))
    trial_sets = {regime: project_config.trials(cfg, regime) for regime in cfg.train.regimes}
    progress = resume(cfg, run_dir, learner, session)
    logger = start_wandb(cfg, run_dir, learner.name)
    checkpoint = Checkpointing(cfg, run_dir, learner, session, trial_sets, logger)
    if progress.step == 0 and not progress.curve and cfg.train.evaluate_at_start:
        checkpoint(progress)
    total, every = int(cfg.train.steps), int(cfg.train.checkpoint_every)
    bar = tqdm(
        total=total,
        initial=progress.step,
        disable=not cfg.train.progress,
        unit="step",
        dynamic_ncols=True,
        desc=f"{learner.name} seed {cfg.seed}",
    )
    while progress.step < total:
        chunk = min(every - progress.step % every, total - progress.step)
        start = time.perf_counter()
        progress.stats = session.advance(chunk)
        session.end_episodes()
        progress.train_seconds += time.perf_counter() - start
        progress.step += chunk
        checkpoint(progress)
        bar.update(chunk)
        bar.set_postfix_str(f"episodes={progress.stats.get('episodes', '-')} {latest_rates(progress.curve)}")
    bar.close()
    session.close()
    if logger is not None:
        final = {row["regime"]: row["success_rate"] for row in progress.curve if row["timestep"] == progress.step}
        logger.summary.update({f"final/{regime}": rate for regime, rate in final.items()})
        logger.finish()
    return write_summary(run_dir, learner, cfg, progress)


def resume(cfg: DictConfig, run_dir: Path, learner, session) -> Progress:
    """The progress of the run directory's last checkpoint, loaded into the learner and its
    session (train.resume); or a fresh start, its config and provenance written."""
    latest = run_dir / "checkpoints" / "latest.json"
    if cfg.train.resume and latest.exists():
        extra = load_learner_state(learner, run_dir / "checkpoints" / json.loads(latest.read_text())["file"])
        session.load_state_dict(extra["session"])
        return Progress(
            extra["step"], extra["curve"], extra["stats"], extra["train_seconds"], extra.get("knowledge", [])
        )
    run_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_text(run_dir / "config.yaml", OmegaConf.to_yaml(cfg, resolve=True))
    atomic_write_text(run_dir / "provenance.json", json.dumps(provenance(), indent=2))
    return Progress()


class Checkpointing:
    """At a checkpoint: evaluate under each regime, record what the learner knows, save the
    learner and the progress atomically, rewrite the curve, log to wandb."""

    def __init__(self, cfg: DictConfig, run_dir: Path, learner, session, trial_sets: dict, logger):
        self.cfg, self.run_dir, self.learner, self.session, self.logger = cfg, run_dir, learner, session, logger
        self.world_config, self.task = project_config.world_config(cfg), project_config.task(cfg)
        self.trial_sets = trial_sets
        self.media = logger is not None and bool(cfg.wandb.media)

    def __call__(self, progress: Progress) -> None:
        at, cfg = progress.step, self.cfg
        replayed = {}  # the first regime's evaluation, with its paths (media)
        for regime, trials in self.trial_sets.items():
            record = self.media and regime == cfg.train.regimes[0]
            result = evaluate(self.learner, trials, self.world_config, self.task, record=record)
            if record:
                replayed[regime] = result
            progress.curve.append(
                {
                    "timestep": at,
                    "regime": regime,
                    "successes": result.successes,
                    "trials": len(trials),
                    "success_rate": result.success_rate,
                }
            )
        # what the learner knows at this checkpoint (rules, landmarks, RL problems, activations
        # per rule for the autonomous agent) and its training's running counts (the rules the
        # agent set out to activate, by E2 variable: devlearn.timeline), one JSON line each
        training = {k: v for k, v in progress.stats.items() if isinstance(v, (bool, int, float, str, dict))}
        progress.knowledge.append({"timestep": at, **self.learner.knowledge_summary(), "training": training})
        knowledge_lines = "".join(json.dumps(row) + "\n" for row in progress.knowledge)
        atomic_write_text(self.run_dir / "knowledge.jsonl", knowledge_lines)
        extra = {
            "step": at,
            "curve": progress.curve,
            "stats": progress.stats,
            "train_seconds": progress.train_seconds,
            "session": self.session.state_dict(),
            "knowledge": progress.knowledge,
        }
        name = f"step_{at:07d}.pt"
        checkpoints = self.run_dir / "checkpoints"
        save_checkpoint(checkpoints / name, self.learner, extra)
        atomic_write_text(checkpoints / "latest.json", json.dumps({"file": name, "step": at}))
        keep = self.cfg.train.get("keep_checkpoints")
        if keep is not None:  # removed only once latest.json names the newest, so a kill leaves a resumable run
            for old in sorted(checkpoints.glob("step_*.pt"))[: -int(keep)]:
                old.unlink()
        write_curve(self.run_dir / "curve.csv", progress.curve)
        if self.logger is not None:
            self.log(progress, replayed)

    def log(self, progress: Progress, replayed: dict) -> None:
        at, curve = progress.step, progress.curve
        record = {f"{row['regime']}/success_rate": row["success_rate"] for row in curve if row["timestep"] == at}
        record.update({f"{row['regime']}/successes": row["successes"] for row in curve if row["timestep"] == at})
        record.update({f"train/{k}": v for k, v in progress.stats.items() if isinstance(v, (int, float))})
        record.update(
            {
                f"knowledge/{k}": v
                for k, v in progress.knowledge[-1].items()
                if isinstance(v, (int, float)) and k != "timestep"
            }
        )
        if self.media:
            record.update(self.media_record(at, replayed))
        self.logger.log(record, step=at)

    def media_record(self, at: int, replayed: dict) -> dict:
        """Pictures of the learner's knowledge and one replayed trial (of the first regime),
        kept under the run directory's media/ and logged to wandb."""
        import wandb

        from devlearn.replays import one_trial_gif

        folder = self.run_dir / "media" / f"step_{at:07d}"
        pictures = self.learner.pictures(folder, limit=int(self.cfg.wandb.media_rules))
        record = {"knowledge/pictures": [wandb.Image(str(p), caption=p.stem) for p in pictures]} if pictures else {}
        for regime, result in replayed.items():
            gif = one_trial_gif(result, self.learner.context.geometry, folder / f"replay_{regime}.gif")
            record[f"{regime}/replay"] = wandb.Video(str(gif), caption=f"{regime}, timestep {at}")
        return record


def latest_rates(curve: list) -> str:
    last = [row for row in curve if row["timestep"] == curve[-1]["timestep"]] if curve else []
    return " ".join(f"{row['regime']}={row['success_rate']:.2f}" for row in last)


def write_summary(run_dir: Path, learner, cfg: DictConfig, progress: Progress) -> dict:
    """summary.json (and curve.png): the final success rates, the training speed and statistics."""
    step, curve, knowledge = progress.step, progress.curve, progress.knowledge
    final = {row["regime"]: row["success_rate"] for row in curve if row["timestep"] == step}
    # the knowledge counts as the last checkpoint holds them (knowledge.jsonl's last line), not
    # as the last chunk left them: the checkpoint's learning pass may pose more RL problems
    stats = progress.stats
    stats = {**stats, **{key: value for key, value in knowledge[-1].items() if key in stats}} if knowledge else stats
    train_seconds = progress.train_seconds
    summary = {
        "agent": learner.name,
        "seed": int(cfg.seed),
        "steps": step,
        "final_success_rate": final,
        "train_seconds": round(train_seconds, 2),
        "train_steps_per_second": round(step / train_seconds, 1) if train_seconds else None,
        "stats": stats,
        "run_dir": str(run_dir),
        "curve": str(run_dir / "curve.csv"),
        "checkpoints": str(run_dir / "checkpoints"),
    }
    try:
        from devlearn.plot import plot_run

        summary["figure"] = str(
            plot_run(run_dir / "curve.csv", run_dir / "curve.png", title=f"{learner.name}, seed {cfg.seed}")
        )
    except ImportError:
        summary["figure"] = None
    atomic_write_text(run_dir / "summary.json", json.dumps(summary, indent=2))
    return summary


@hydra.main(version_base="1.3", config_path="../conf", config_name="config")
def main(cfg: DictConfig) -> None:
    with project_config.one_line_errors():
        summary = run(cfg)
    print(f"curve:       {summary['curve']}")
    print(f"checkpoints: {summary['checkpoints']}")
    print(f"figure:      {summary['figure']}")
    print(
        json.dumps({k: summary[k] for k in ("agent", "seed", "steps", "final_success_rate", "train_steps_per_second")})
    )


if __name__ == "__main__":
    project_config.check_overrides(sys.argv[1:], "config", validate=check)
    main()
