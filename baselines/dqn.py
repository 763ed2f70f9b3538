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

import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictSequential
from torch import nn
from torchrl.data import LazyTensorStorage, OneHot, ReplayBuffer
from torchrl.modules import MLP, EGreedyModule, QValueActor
from torchrl.objectives import DQNLoss, SoftUpdate

from baselines.neural import CollectorTraining, NeuralLearner
from devlearn.learner import LearnerContext, TrainingSession, TrainingSetup

# what a transition keeps in the replay buffer: what DQNLoss reads
STORED = (
    "observation",
    "action",
    ("next", "observation"),
    ("next", "reward"),
    ("next", "done"),
    ("next", "terminated"),
    ("next", "truncated"),
)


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
        lr: float = 5.6e-4,
        tau: float = 0.01,
        max_grad_norm: float = 10.0,
        batch_size: int = 256,
        buffer_size: int = 100_000,
        learning_starts: int = 1_000,
        updates_per_decision: float = 1.0,
        eps_init: float = 1.0,
        eps_end: float = 0.05,
        eps_timesteps: int = 50_000,
        action_hold: int = 5,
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
class DQNTraining(CollectorTraining):
    """Collect `frames_per_batch` decisions over `training_worlds` worlds epsilon-greedily, store
    them, take `updates_per_decision` gradient steps per decision on replayed samples, repeat
    (baselines/neural.py). The replay buffer and epsilon are checkpointed with the session."""

    def __init__(self, learner: DQN, setup: TrainingSetup):
        super().__init__(learner, setup)
        hyper = learner.hyper
        self.explore = EGreedyModule(
            self.env.action_spec,
            eps_init=hyper["eps_init"],
            eps_end=hyper["eps_end"],
            annealing_num_steps=hyper["eps_steps"],
        )
        self.policy = TensorDictSequential(learner.q_network, self.explore)
        self.buffer = ReplayBuffer(storage=LazyTensorStorage(hyper["buffer_size"]), batch_size=hyper["batch_size"])
        self.updates, self.loss = 0, float("nan")

    def learn(self, batch) -> dict:
        hyper = self.learner.hyper
        self.explore.step(batch.numel())
        self.buffer.extend(batch.reshape(-1).select(*STORED))
        if len(self.buffer) >= hyper["learning_starts"]:
            losses = [self.learner.update(self.buffer.sample()) for _ in range(hyper["updates_per_batch"])]
            self.loss = sum(losses) / len(losses)
            self.updates += len(losses)
        return {"updates": self.updates, "epsilon": float(self.explore.eps), "loss": self.loss}

    def state_dict(self) -> dict:
        return {
            **super().state_dict(),
            "updates": self.updates,
            "loss": self.loss,
            "epsilon": self.explore.eps.clone(),
            # the stored rows only (in storage order) and the writer's place, not the whole
            # preallocated storage: a checkpoint grows with the decisions, not with buffer_size
            "buffer": self.buffer.storage[: len(self.buffer)].clone().to_dict() if len(self.buffer) else {},
            "buffer_cursor": self.buffer.writer._cursor,
            "buffer_writes": self.buffer.writer._write_count,
        }

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        self.updates, self.loss = state["updates"], state["loss"]
        self.explore.eps.copy_(state["epsilon"])
        if state["buffer"]:
            rows = TensorDict(state["buffer"]).auto_batch_size_(batch_dims=1)
            self.buffer.extend(rows)
        self.buffer.writer._cursor, self.buffer.writer._write_count = state["buffer_cursor"], state["buffer_writes"]
