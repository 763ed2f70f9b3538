"""From the Hydra config to the project's objects: world config, task, goals, trials, learner."""

from __future__ import annotations

import sys
from contextlib import contextmanager
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf

from devlearn import schema
from devlearn.learner import LearnerContext
from devlearn.task import Goal, TaskConfig, goal_events
from devlearn.task.trials import Trials, make_trials
from devlearn.world.declaration import WorldDeclaration, world_named
from devlearn.world.world import WorldConfig


def world_config(cfg: DictConfig) -> WorldConfig:
    return WorldConfig(**OmegaConf.to_container(cfg.env, resolve=True))


def task(cfg: DictConfig) -> TaskConfig:
    return TaskConfig(**OmegaConf.to_container(cfg.task, resolve=True))


def goals(cfg: DictConfig) -> list[Goal]:
    return task(cfg).goal_list()


def world(cfg: DictConfig) -> WorldDeclaration:
    """The declared world `env.world` names."""
    return world_named(world_config(cfg).world)


def learner_context(cfg: DictConfig) -> LearnerContext:
    declared = world(cfg)
    return LearnerContext(declared.geometry(), goals(cfg), int(cfg.seed), declared)


def apply_threads(cfg: DictConfig) -> None:
    """torch's intra-op threads for this process (train.threads; null leaves torch's default)."""
    if cfg.train.get("threads"):
        torch.set_num_threads(int(cfg.train.threads))


def trials(cfg: DictConfig, regime: str | None = None) -> Trials:
    geometry = world(cfg).geometry()
    return make_trials(
        int(cfg.seed), regime or cfg.eval.regime, int(cfg.eval.trials), task(cfg), geometry, world_config(cfg)
    )


@contextmanager
def one_line_errors():
    """Bad input ends the program with one clear line on stderr and exit status 2."""
    try:
        yield
    except (ValueError, KeyError, FileNotFoundError, TypeError) as error:
        message = error.args[0] if isinstance(error, KeyError) and error.args else error
        print(f"error: {message}", file=sys.stderr)
        sys.exit(2)


CONF_DIR = Path(__file__).resolve().parent.parent / "conf"
schema.register()  # the structured configs conf/ names (config_schema, <agent>_schema)


def check_overrides(argv: list[str], config_name: str, validate=None) -> None:
    """Before Hydra runs (and writes anything): an unknown group choice, key or value type,
    or a value `validate(cfg)` refuses (a malformed goal, say), ends the program with one line
    (Hydra itself would print a page). Sweeps (-m) and hydra.* overrides are left to Hydra."""
    check_group_choices(argv)
    if any(a in ("-m", "--multirun") or a.startswith("-") for a in argv):
        return
    overrides = [a for a in argv if not a.lstrip("+~").startswith("hydra")]
    from hydra import compose, initialize_config_dir

    try:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose(config_name=config_name, overrides=overrides)
    except Exception as error:  # hydra and omegaconf raise several kinds; all mean bad input
        print(f"error: {first_line(error)}", file=sys.stderr)
        sys.exit(2)
    if validate is not None:
        with one_line_errors():
            validate(cfg)


def check_task(cfg: DictConfig) -> None:
    """The task and world a run would use are well formed (goals, world knobs, the goals'
    variables in the world's)."""
    goal_events(goals(cfg), world(cfg))


def first_line(error: BaseException) -> str:
    """One line for a composition error: Hydra's own, plus the typed reason behind it
    ("Value 'abc' of type 'str' could not be converted to Integer") when there is one."""
    line = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
    cause = error.__cause__
    if cause is not None and str(cause).strip():
        line += f": {str(cause).strip().splitlines()[0]}"
    return line


def check_group_choices(argv: list[str]) -> None:
    """Refuse `group=choice` overrides naming no file in conf/group/, in one line.

    Hydra would print a page (search path and all); users need only the choices.
    """
    for argument in argv:
        if "=" not in argument or argument.startswith("-"):
            continue
        key, value = argument.split("=", 1)
        group = key.lstrip("+~")
        if group.startswith(("override ", "hydra")) or "." in group or not (CONF_DIR / group).is_dir():
            # hydra/* groups also hold the plugins' own choices (joblib, submitit_local, ...)
            continue
        choices = sorted(p.stem for p in (CONF_DIR / group).glob("*.yaml"))
        if value and value not in choices and "," not in value:
            print(f"error: unknown {group} {value!r}; the choices are {', '.join(choices)}", file=sys.stderr)
            sys.exit(2)
