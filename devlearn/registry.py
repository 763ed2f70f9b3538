"""Learners by name: the agent config's `name` picks the class, the rest are its arguments."""

from __future__ import annotations

import importlib
from typing import Mapping

from devlearn.learner import Learner, LearnerContext

REGISTRY: dict[str, str] = {
    "scripted": "baselines.scripted:ScriptedController",
    "random": "baselines.scripted:RandomMotors",
    "tile_sarsa": "baselines.tile_coding:TileSarsa",
    "tile_sarsa_paper": "baselines.tile_coding:TileSarsa",
    "ppo": "baselines.ppo:PPO",
    "dqn": "baselines.dqn:DQN",
    "autonomous": "devlearn.agent:AutonomousLearner",
    "autonomous_2008": "devlearn.agent:AutonomousLearner",
}


def learner_class(name: str) -> type[Learner]:
    if name not in REGISTRY:
        raise ValueError(f"unknown agent {name!r}; the agents are {', '.join(sorted(REGISTRY))}")
    module, cls = REGISTRY[name].split(":")
    return getattr(importlib.import_module(module), cls)


def make_learner(agent: Mapping, context: LearnerContext) -> Learner:
    """Build the learner an agent config describes (`name` plus constructor arguments)."""
    arguments = {k: v for k, v in dict(agent).items() if k != "name"}
    cls = learner_class(str(agent["name"]))
    try:
        learner = cls(context, **arguments)
    except TypeError as error:
        raise ValueError(f"agent {agent['name']!r}: bad arguments ({error})") from None
    learner.name = str(agent["name"])  # one class may serve several configs (tile_sarsa_paper, autonomous_2008)
    return learner
