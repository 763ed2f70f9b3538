"""What the neural references (baselines/ppo.py, baselines/dqn.py) share.

NeuralLearner  -- the learner side: the observation (15 sensor variables + the goal
                  one-hot) normalised by statistics of a random-motor rollout, an action
                  chosen every `action_hold` timesteps and held, and the motor commands:
                  the force pair itself ("continuous") or one of a few choices
                  (`devlearn.task.envs.motor_choices`: "bins", "signs").
task_env       -- the training side: the batched torchrl HitBlockEnv with torchrl's
                  ObservationNorm (and DiscreteMotors for discrete choices) appended.
"""

from __future__ import annotations

import abc
import time

import torch
from torchrl.collectors import Collector
from torchrl.envs import ObservationNorm, TransformedEnv

from devlearn.learner import HeldActions, Learner, LearnerContext, TrainingSession, TrainingSetup
from devlearn.task.envs import DiscreteMotors, HitBlockEnv, motor_choices
from devlearn.task.hit_block import TaskObservation

MOTOR_KINDS = ("continuous", "bins", "signs")


class NeuralLearner(Learner):
    def __init__(
        self, context: LearnerContext, action_hold: int, motors: str, motor_bins: int, normalisation_frames: int
    ):
        super().__init__(context)
        if motors not in MOTOR_KINDS:
            raise ValueError(f"{self.name}: motors must be one of {MOTOR_KINDS}, got {motors!r}")
        if action_hold < 1:
            raise ValueError(f"{self.name}: action_hold must be >= 1, got {action_hold}")
        self.n_goals = len(context.goals)
        self.observation = TaskObservation(context.world, self.n_goals)
        self.observation_size = self.observation.size
        self.action_hold, self.motors, self.normalisation_frames = action_hold, motors, normalisation_frames
        self.motor_table = None if motors == "continuous" else motor_choices(context.geometry, motors, motor_bins)
        # ObservationNorm statistics, set from a random-motor rollout when training starts
        self.observation_loc = torch.zeros(self.observation_size)
        self.observation_scale = torch.ones(self.observation_size)
        self._held = None

    @property
    def normalised(self) -> bool:
        return not bool((self.observation_scale == 1).all() and (self.observation_loc == 0).all())

    def normalise(self, observation: torch.Tensor) -> torch.Tensor:
        # ObservationNorm(standard_normal=True): (x - loc) / scale
        return (observation - self.observation_loc) / self.observation_scale

    def forces(self, action: torch.Tensor) -> torch.Tensor:
        """A network's action (a force pair, or a one-hot choice) -> [k, 2] forces."""
        if self.motor_table is None:
            return action.to(torch.float64)
        return self.motor_table[action.argmax(-1)]

    @abc.abstractmethod
    def decide(self, observation: torch.Tensor, explore: bool) -> torch.Tensor:
        """[k, observation_size] normalised observations -> the network's [k, ...] actions."""

    @abc.abstractmethod
    def state_value(self, observation: torch.Tensor) -> torch.Tensor:
        """[k] the learner's estimate of the return from these normalised observations."""

    def reset(self, worlds: torch.Tensor) -> None:
        if self._held is None or len(self._held) != len(worlds):
            self._held = HeldActions(len(worlds), self.action_hold, (2,), torch.float64)
        self._held.restart(worlds)

    def act(self, variables: torch.Tensor, goals: torch.Tensor, explore: bool = False) -> torch.Tensor:
        if self._held is None or len(self._held) != len(variables):
            self.reset(torch.ones(len(variables), dtype=torch.bool))
        due = self._held.due()
        if due.any():
            observation = self.normalise(self.observation(variables[due], goals[due]).to(torch.float32))
            with torch.no_grad():
                self._held.set(due, self.forces(self.decide(observation, explore)))
        self._held.tick()
        return self._held.action.clone()

    def normalisation_state(self) -> dict:
        return {"observation_loc": self.observation_loc.clone(), "observation_scale": self.observation_scale.clone()}

    def load_normalisation_state(self, state: dict) -> None:
        self.observation_loc.copy_(state["observation_loc"])
        self.observation_scale.copy_(state["observation_scale"])


def task_env(learner: NeuralLearner, setup: TrainingSetup, worlds: int) -> tuple[TransformedEnv, ObservationNorm]:
    """The task as the learner trains on it: `worlds` worlds, one env step = `action_hold`
    timesteps, observations normalised (statistics of random motors, computed once and kept in
    the learner), the learner's motor choices as the action."""
    base = HitBlockEnv(worlds, setup.world_config, setup.task_config, learner.action_hold, seed=setup.seed)
    norm = ObservationNorm(in_keys=["observation"], standard_normal=True)
    env = TransformedEnv(base, norm)
    if not learner.normalised:
        # statistics from a random-motor rollout (cat over batch and time)
        torch.manual_seed(setup.seed)
        norm.init_stats(num_iter=max(1, learner.normalisation_frames // worlds), reduce_dim=(0, 1), cat_dim=1)
        learner.observation_loc.copy_(norm.loc.reshape(-1))
        learner.observation_scale.copy_(norm.scale.reshape(-1).clamp(min=1e-3))
    norm.loc = learner.observation_loc.clone()
    norm.scale = learner.observation_scale.clone()
    if learner.motor_table is not None:
        env.append_transform(DiscreteMotors(learner.motor_table))
    return env, norm


class CollectorTraining(TrainingSession):
    """A torchrl Collector over the task env: collect `frames_per_batch` env steps over the
    learner's `training_worlds` worlds with `self.policy`, `learn` from the batch, repeat. One
    env step = `action_hold` timesteps of every world; the budget counts timesteps. A checkpoint
    ends the running episodes; the next chunk re-seeds torch from seed + timesteps, so a resumed
    run continues exactly like an uninterrupted one."""

    policy = None  # set by the subclass: the module the collector acts with

    def __init__(self, learner: NeuralLearner, setup: TrainingSetup):
        self.learner, self.setup = learner, setup
        self.env, self.norm = task_env(learner, setup, learner.training_worlds)
        self.collector = None
        self.timesteps = self.episodes = self.successes = self.wrong = 0
        self.collect_seconds = self.update_seconds = 0.0

    @abc.abstractmethod
    def learn(self, batch) -> dict:
        """Learn from one collected batch; returns running statistics."""

    def restart(self) -> None:
        """Before the collector (re)starts: after a checkpoint, or after a resume loaded state."""

    def advance(self, steps: int) -> dict:
        learner = self.learner
        per_batch = learner.frames_per_batch * learner.action_hold
        if steps % per_batch:
            raise ValueError(
                f"{learner.name} trains in batches of {per_batch} timesteps: train.checkpoint_every and "
                f"train.steps must be multiples of agent.timesteps_per_batch"
            )
        if self.collector is None:
            # the learner's statistics, which a resume may have loaded after task_env made the env
            self.norm.loc = learner.observation_loc.clone()
            self.norm.scale = learner.observation_scale.clone()
            self.restart()
            torch.manual_seed(self.setup.seed + self.timesteps)
            self.collector = Collector(
                self.env,
                self.policy,
                frames_per_batch=learner.frames_per_batch,
                total_frames=-1,
                auto_register_policy_transforms=False,
            )
            self.batches = iter(self.collector)
        stats = {}
        for _ in range(steps // per_batch):
            start = time.perf_counter()
            batch = next(self.batches)
            middle = time.perf_counter()
            stats = self.learn(batch)
            self.update_seconds += time.perf_counter() - middle
            self.collect_seconds += middle - start
            reward = batch["next", "reward"]
            self.episodes += int(batch["next", "done"].sum())
            self.successes += int((reward > 0).sum())
            self.wrong += int((reward < 0).sum())
            self.timesteps += per_batch
        return {
            "episodes": self.episodes,
            "training_successes": self.successes,
            "training_wrong": self.wrong,
            **stats,
            "collect_seconds": round(self.collect_seconds, 2),
            "update_seconds": round(self.update_seconds, 2),
        }

    def end_episodes(self) -> None:
        if self.collector is not None:
            self.collector.shutdown()
        self.collector = None  # the next chunk starts fresh episodes (a resumed run does the same)

    def state_dict(self) -> dict:
        return {
            "timesteps": self.timesteps,
            "episodes": self.episodes,
            "successes": self.successes,
            "wrong": self.wrong,
            "task": self.env.base_env.task.state_dict(),
        }

    def load_state_dict(self, state: dict) -> None:
        self.timesteps, self.episodes, self.successes = state["timesteps"], state["episodes"], state["successes"]
        self.wrong = state.get("wrong", 0)  # checkpoints older than the wrong-hit count have none
        self.env.base_env.task.load_state_dict(state["task"])

    def close(self) -> None:
        self.end_episodes()
