"""A torchrl DQN reference trained on the task itself: the neural counterpart of the tile
coder's Q-learning (paper 5.1), from all 15 sensors and the goal rather than from cx, cy.

Reads top to bottom:
  1. make_q_network -- an MLP from the observation to one value per motor choice, as
                       torchrl's QValueActor (greedy action = argmax Q).
  2. DQNUpdate      -- torchrl's DQNLoss (double DQN: the online network picks a', the target
                       network values it; Huber loss), Adam, and a SoftUpdate of the target.
  3. DQN            -- the learner behind the shared protocol (baselines/neural.py): the same
                       normalised observation as PPO, a motor choice held `action_hold`
                       timesteps; greedy at evaluation.
  4. DQNTraining    -- the session: a torchrl Collector over the batched HitBlockEnv with an
                       EGreedyModule (epsilon annealed from eps_init to eps_end), a replay
                       buffer of every decision (LazyTensorStorage), `updates_per_decision`
                       gradient steps per decision collected, once `learning_starts` are in.

One transition is one decision: R is the reward gathered while the choice was held and gamma
is per decision, as in the tile coder's semi-MDP. A success or a wrong direction ends the
episode as terminal (no bootstrap); the 300-step limit is a truncation (bootstrapped).
"""

from __future__ import annotations

import time

import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictSequential
from torch import nn
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, OneHot, ReplayBuffer
from torchrl.modules import MLP, EGreedyModule, QValueActor
from torchrl.objectives import DQNLoss, SoftUpdate

from baselines.neural import NeuralLearner, task_env
from devlearn.learner import LearnerContext, TrainingSession, TrainingSetup


# ---------------------------------------------------------------------------- 1. network
def make_q_network(observation_size: int, n_choices: int, hidden: int, layers: int) -> QValueActor:
    net = MLP(
        in_features=observation_size, out_features=n_choices, num_cells=[hidden] * layers, activation_class=nn.ReLU
    )
    return QValueActor(net, in_keys=["observation"], spec=OneHot(n_choices, dtype=torch.long))


# ---------------------------------------------------------------------------- 2. the update
class DQNUpdate:
    def __init__(self, q_network: QValueActor, gamma: float, lr: float, tau: float, max_grad_norm: float):
        self.loss = DQNLoss(q_network, loss_function="smooth_l1", delay_value=True, double_dqn=True)
        self.loss.make_value_estimator(gamma=gamma)
        self.target = SoftUpdate(self.loss, tau=tau)
        self.optimizer = torch.optim.Adam(self.loss.parameters(), lr=lr)
        self.max_grad_norm = max_grad_norm

    def __call__(self, sample: TensorDict) -> float:
        loss = self.loss(sample)["loss"]
        self.optimizer.zero_grad()
        loss.backward()
        nn.utils.clip_grad_norm_(self.loss.parameters(), self.max_grad_norm)
        self.optimizer.step()
        self.target.step()
        return loss.detach().item()


# ---------------------------------------------------------------------------- 3. the learner
class DQN(NeuralLearner):
    name = "dqn"

    def __init__(
        self,
        context: LearnerContext,
        hidden: int = 128,
        layers: int = 2,
        gamma: float = 0.95,
        lr: float = 5e-4,
        tau: float = 0.01,
        max_grad_norm: float = 10.0,
        batch_size: int = 128,
        buffer_size: int = 100_000,
        learning_starts: int = 1_000,
        updates_per_decision: float = 1.0,
        eps_init: float = 1.0,
        eps_end: float = 0.05,
        eps_timesteps: int = 100_000,
        action_hold: int = 10,
        motors: str = "signs",
        motor_bins: int = 10,
        training_worlds: int = 16,
        timesteps_per_batch: int = 800,
        normalisation_frames: int = 2000,
    ):
        super().__init__(context, action_hold, motors, motor_bins, normalisation_frames)
        if self.motor_table is None:
            raise ValueError("dqn chooses among discrete motor commands: agent.motors must be 'bins' or 'signs'")
        if not 0.0 <= eps_end <= eps_init <= 1.0:
            raise ValueError(f"dqn: need 0 <= eps_end <= eps_init <= 1, got {eps_end}, {eps_init}")
        self.frames_per_batch = timesteps_per_batch // action_hold
        if timesteps_per_batch % action_hold or self.frames_per_batch % training_worlds:
            raise ValueError("dqn: timesteps_per_batch / action_hold must be a whole multiple of training_worlds")
        torch.manual_seed(context.seed)
        self.q_network = make_q_network(self.observation_size, len(self.motor_table), hidden, layers)
        self.update = DQNUpdate(self.q_network, gamma, lr, tau, max_grad_norm)
        self.hyper = dict(
            batch_size=batch_size,
            buffer_size=buffer_size,
            learning_starts=learning_starts,
            # gradient steps after each batch: updates_per_decision per decision collected
            updates_per_batch=max(1, round(updates_per_decision * timesteps_per_batch / action_hold)),
            eps_init=eps_init,
            eps_end=eps_end,
            # EGreedyModule anneals per env step (a decision of every world)
            eps_steps=max(1, eps_timesteps // action_hold),
        )
        self.training_worlds = training_worlds

    def decide(self, observation: torch.Tensor, explore: bool) -> torch.Tensor:
        action = self.q_network(TensorDict({"observation": observation}, batch_size=[len(observation)]))["action"]
        if explore:  # epsilon-greedy at the schedule's end (training's own exploration is DQNTraining's)
            choose = torch.rand(len(action), generator=self.evaluation_generator) < self.hyper["eps_end"]
            random = torch.randint(action.shape[-1], (len(action),), generator=self.evaluation_generator)
            action = torch.where(choose[:, None], nn.functional.one_hot(random, action.shape[-1]), action)
        return action

    def state_value(self, observation: torch.Tensor) -> torch.Tensor:
        """max_a Q(s, a) of [k, observation_size] normalised observations."""
        values = self.q_network(TensorDict({"observation": observation}, batch_size=[len(observation)]))
        return values["action_value"].max(-1).values

    def state_dict(self) -> dict:
        return {
            "loss": self.update.loss.state_dict(),  # the online and the target network
            "optimizer": self.update.optimizer.state_dict(),
            **self.normalisation_state(),
        }

    def load_state_dict(self, state: dict) -> None:
        try:
            self.update.loss.load_state_dict(state["loss"])
        except (RuntimeError, KeyError) as error:
            raise ValueError(
                f"dqn checkpoint does not match this network configuration ({type(error).__name__})"
            ) from None
        self.update.optimizer.load_state_dict(state["optimizer"])
        self.load_normalisation_state(state)

    def training_session(self, setup: TrainingSetup) -> TrainingSession:
        return DQNTraining(self, setup)


# ---------------------------------------------------------------------------- 4. training
class DQNTraining(TrainingSession):
    """Collect `frames_per_batch` decisions over `training_worlds` worlds epsilon-greedily, store
    them, take `updates_per_decision` gradient steps per decision on replayed samples, repeat. The budget counts
    timesteps (one decision = `action_hold` timesteps of a world)."""

    def __init__(self, learner: DQN, setup: TrainingSetup):
        self.learner, self.setup = learner, setup
        hyper = learner.hyper
        self.env, _ = task_env(learner, setup, learner.training_worlds)
        self.explore = EGreedyModule(
            self.env.action_spec,
            eps_init=hyper["eps_init"],
            eps_end=hyper["eps_end"],
            annealing_num_steps=hyper["eps_steps"],
        )
        self.policy = TensorDictSequential(learner.q_network, self.explore)
        self.buffer = ReplayBuffer(storage=LazyTensorStorage(hyper["buffer_size"]), batch_size=hyper["batch_size"])
        self.collector = None
        self.timesteps = self.episodes = self.successes = self.wrong = self.updates = 0
        self.loss = float("nan")
        self.collect_seconds = self.update_seconds = 0.0

    def advance(self, steps: int) -> dict:
        learner, hyper = self.learner, self.learner.hyper
        per_batch = learner.frames_per_batch * learner.action_hold
        if steps % per_batch:
            raise ValueError(
                f"dqn trains in batches of {per_batch} timesteps: train.checkpoint_every and "
                f"train.steps must be multiples of agent.timesteps_per_batch"
            )
        if self.collector is None:
            # (re)start: after a checkpoint, or after a resume loaded the learner and the buffer
            torch.manual_seed(self.setup.seed + self.timesteps)
            self.collector = Collector(
                self.env,
                self.policy,
                frames_per_batch=learner.frames_per_batch,
                total_frames=-1,
                auto_register_policy_transforms=False,
            )
            self.batches = iter(self.collector)
        for _ in range(steps // per_batch):
            start = time.perf_counter()
            batch = next(self.batches)
            self.explore.step(batch.numel())
            self.buffer.extend(batch.reshape(-1))
            middle = time.perf_counter()
            if len(self.buffer) >= hyper["learning_starts"]:
                losses = [learner.update(self.buffer.sample()) for _ in range(hyper["updates_per_batch"])]
                self.loss = sum(losses) / len(losses)
                self.updates += len(losses)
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
            "updates": self.updates,
            "epsilon": float(self.explore.eps),
            "loss": self.loss,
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
            "updates": self.updates,
            "loss": self.loss,
            "epsilon": self.explore.eps.clone(),
            "buffer": self.buffer.state_dict(),
            "task": self.env.base_env.task.state_dict(),
        }

    def load_state_dict(self, state: dict) -> None:
        self.timesteps, self.episodes, self.successes = state["timesteps"], state["episodes"], state["successes"]
        self.wrong, self.updates, self.loss = state["wrong"], state["updates"], state["loss"]
        self.explore.eps.copy_(state["epsilon"])
        self.buffer.load_state_dict(state["buffer"])
        self.env.base_env.task.load_state_dict(state["task"])

    def close(self) -> None:
        self.end_episodes()
