"""The one protocol every learner implements; the training loop and evaluator know only this.

Worlds run in batches of N. A learner sees the [N, V] variables (order: its world's declaration, `context.world.names`)
and, when a task is set, each world's goal as an index into the configured goals; it
answers with [N, 2] motor forces. It never touches the physics.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass, field
from typing import Any, ClassVar, Sequence

import torch

from devlearn.task.config import TaskConfig
from devlearn.task.goals import Goal
from devlearn.world.declaration import WorldDeclaration, world_named
from devlearn.world.physics import Geometry


@dataclass(frozen=True)
class LearnerContext:
    """What a learner may know of its world before acting: its declaration (variables, kinds,
    spans, motors), its sizes and the goal list."""

    geometry: Geometry
    goals: Sequence[Goal]
    seed: int = 0
    world: WorldDeclaration = field(default_factory=lambda: world_named("arm_block"))  # the default world


@dataclass(frozen=True)
class TrainingSetup:
    """What a training session is built from (devlearn.train fills it from the config)."""

    world_config: Any  # devlearn.world.world.WorldConfig
    task_config: TaskConfig  # the task, for learners trained on it (the autonomous agent never reads it)
    seed: int = 0


class TrainingSession(abc.ABC):
    """A learner's own way of gathering experience, advanced in chunks by devlearn.train."""

    @abc.abstractmethod
    def advance(self, steps: int) -> dict[str, Any]:
        """Run `steps` environment timesteps (summed over worlds); return running statistics."""

    def end_episodes(self) -> None:
        """Called at each checkpoint: close running episodes so a resumed run continues alike."""

    def state_dict(self) -> dict[str, Any]:
        return {}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        pass

    def close(self) -> None:
        pass


class HeldActions:
    """Each world's current action, held for `hold` timesteps (paper 5.1: "a new action every
    10 timesteps"); shared by every learner that acts at a slower rate than the world."""

    def __init__(self, n_worlds: int, hold: int, shape: tuple[int, ...] = (), dtype=torch.long):
        if hold < 1:
            raise ValueError(f"an action must be held for >= 1 timestep, got {hold}")
        self.hold = hold
        self.action = torch.zeros(n_worlds, *shape, dtype=dtype)
        self.age = torch.full((n_worlds,), hold, dtype=torch.long)  # >= hold: decide now

    def __len__(self) -> int:
        return len(self.age)

    def due(self) -> torch.Tensor:
        return self.age >= self.hold

    def set(self, rows: torch.Tensor, actions: torch.Tensor) -> None:
        self.action[rows] = actions
        self.age[rows] = 0

    def tick(self) -> None:
        self.age += 1

    def restart(self, worlds: torch.Tensor) -> None:
        """Decide afresh at the next step in these worlds."""
        self.age[worlds] = self.hold


class Learner(abc.ABC):
    name: ClassVar[str]
    evaluation_seed_offset: ClassVar[int] = 7  # the evaluation generator's seed: context.seed + this
    also_loads: ClassVar[tuple[str, ...]] = ()  # checkpoints of these other kinds load into it too

    def __init__(self, context: LearnerContext):
        self.context = context
        # the randomness of acting in an evaluation (ties, values inside a discrete action), kept
        # apart from training's and restarted with every set of trials: an evaluation neither
        # depends on nor changes what ran before it, so a checkpoint evaluated later repeats the
        # number its training curve shows
        self.evaluation_generator = torch.Generator()
        self.begin_trials()

    def begin_trials(self) -> None:
        """A new set of trials begins (the evaluator calls this before its first step)."""
        self.evaluation_generator.manual_seed(self.context.seed + self.evaluation_seed_offset)

    def reset(self, worlds: torch.Tensor) -> None:
        """Episodes (or trials) begin anew in the worlds where `worlds` [N] bool is True."""

    def end_trials(self, worlds: torch.Tensor) -> None:
        """The trials in the worlds where `worlds` [N] bool is True are over: those worlds no
        longer move, and what the learner commands there is ignored until they are reset. A
        learner that decides world by world may stop deciding there."""

    @abc.abstractmethod
    def act(self, variables: torch.Tensor, goals: torch.Tensor, explore: bool = False) -> torch.Tensor:
        """[N, 17] variables and [N] goal indices -> [N, 2] motor forces."""

    def state_dict(self) -> dict[str, Any]:
        return {}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        pass

    def training_session(self, setup: TrainingSetup) -> TrainingSession:
        """How this learner trains; learners that do not learn refuse."""
        raise ValueError(f"agent {self.name!r} does not learn: evaluate it with devlearn.evaluate")

    def knowledge_summary(self) -> dict[str, Any]:
        """What the learner knows, as plain data logged at every checkpoint (knowledge.jsonl)."""
        return {}

    def pictures(self, directory, limit: int | None = None) -> list:
        """Pictures of what the learner knows, written under `directory` (logged to wandb at each
        checkpoint); `limit` bounds how many. A learner with nothing to draw draws nothing."""
        return []
