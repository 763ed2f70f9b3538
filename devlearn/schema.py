"""Structured configs: the types of every knob in conf/, registered in Hydra's ConfigStore.

A wrong key or a value of the wrong type fails while Hydra composes the config, before
anything runs (`devlearn.config.check_overrides` prints it as one line). The world's knobs
are `WorldConfig` itself; each agent's are read from its learner's constructor (and, for
the autonomous agent, from the dataclasses of its sections), so a knob is declared once, in
the code that uses it.
"""

from __future__ import annotations

import collections.abc
import dataclasses
import importlib
import inspect
import types
import typing
from dataclasses import dataclass, field
from typing import Any, List, Optional

from hydra.core.config_store import ConfigStore

from devlearn.task.config import TaskConfig
from devlearn.world.world import WorldConfig


@dataclass
class EvalConf:
    regime: str = "uniform"
    trials: int = 100
    replay_dir: Optional[str] = None
    replay_trials: int = 4
    replay_grid: int = 12


@dataclass
class TrainConf:
    steps: int = 340_000
    checkpoint_every: int = 20_000
    keep_checkpoints: Optional[int] = None
    regimes: List[str] = field(default_factory=lambda: ["hard", "uniform"])
    evaluate_at_start: bool = True
    resume: bool = True
    progress: bool = True
    threads: Optional[int] = 1
    run_dir: str = "runs/${experiment_name}/${agent.name}/seed_${seed}"


@dataclass
class WandbConf:
    mode: str = "offline"
    project: str = "devlearn"
    entity: Optional[str] = None
    media: bool = True
    media_rules: int = 4


@dataclass
class TuneConf:
    seeds: List[int] = field(default_factory=lambda: [100, 101, 102])


@dataclass
class Config:
    env: WorldConfig = field(default_factory=WorldConfig)
    eval: EvalConf = field(default_factory=EvalConf)
    task: Any = None  # typed by TaskConfig's own schema (task_schema, registered below)
    train: TrainConf = field(default_factory=TrainConf)
    wandb: WandbConf = field(default_factory=WandbConf)
    tune: TuneConf = field(default_factory=TuneConf)
    agent: Any = None  # typed by conf/agent/<name>.yaml's own schema (agent_schema)
    seed: int = 0
    checkpoint: Optional[str] = None
    experiment_name: str = "default"


def _omegaconf_type(annotation):
    """An annotation OmegaConf accepts for a constructor argument (dict/list/unions as Any)."""
    if annotation in (int, float, bool, str):
        return annotation
    origin = typing.get_origin(annotation)
    args = [a for a in typing.get_args(annotation) if a is not type(None)]
    if origin in (typing.Union, types.UnionType) and len(args) == 1:
        inner = _omegaconf_type(args[0])
        return Optional[inner] if inner is not Any else Any
    if origin in (list, tuple, collections.abc.Sequence) and args and args[0] in (int, float, str):
        return List[args[0]]
    return Any


def _section_schema(cls) -> type:
    """A dataclass's fields as config knobs, minus the ones filled in code. Container defaults
    start empty: their values come from conf/ (a default dict would be merged with conf/'s, so
    goals removed in conf/ would stay)."""
    hints = typing.get_type_hints(cls)
    fields = []
    for f in dataclasses.fields(cls):
        if f.name in getattr(cls, "not_configured", ()):
            continue
        if dataclasses.is_dataclass(hints[f.name]):  # a nested section (the abstraction's concerns)
            section = _section_schema(hints[f.name])
            fields.append((f.name, section, field(default_factory=section)))
            continue
        kind = _omegaconf_type(hints[f.name])
        if f.default is not dataclasses.MISSING:
            fields.append((f.name, kind, field(default=f.default)))
        elif f.default_factory is not dataclasses.MISSING:
            empty = type(f.default_factory())
            fields.append((f.name, kind, field(default_factory=list if issubclass(empty, (list, tuple)) else dict)))
    return dataclasses.make_dataclass(f"{cls.__name__}Conf", fields)


def agent_schema(name: str, learner_class: type) -> type:
    """A dataclass of `name` plus the learner's constructor arguments after `context`."""
    hints = typing.get_type_hints(learner_class.__init__)
    sections = getattr(learner_class, "config_sections", {})
    fields: list = [("name", str, field(default=name))]
    for parameter in list(inspect.signature(learner_class.__init__).parameters.values())[2:]:
        if parameter.name in sections:
            schema = _section_schema(sections[parameter.name])
            fields.append((parameter.name, schema, field(default_factory=schema)))
            continue
        default = parameter.default
        kind = _omegaconf_type(hints.get(parameter.name, Any))
        if isinstance(default, (list, tuple, dict)):
            value = list(default) if isinstance(default, tuple) else default
            fields.append((parameter.name, kind, field(default_factory=lambda d=value: d)))
        else:
            fields.append((parameter.name, kind, field(default=default)))
    return dataclasses.make_dataclass(f"{learner_class.__name__}_{name}_Conf", fields)


def register() -> None:
    """Store the schemas (idempotent); conf/config.yaml and conf/agent/*.yaml name them."""
    from devlearn.registry import REGISTRY

    store = ConfigStore.instance()
    store.store(name="config_schema", node=Config)
    store.store(group="task", name="task_schema", node=_section_schema(TaskConfig))
    for name, target in REGISTRY.items():
        module, cls = target.split(":")
        store.store(
            group="agent", name=f"{name}_schema", node=agent_schema(name, getattr(importlib.import_module(module), cls))
        )
