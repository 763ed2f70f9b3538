"""A torchrl PPO reference trained on the task itself (design §6), from torchrl's own parts.

Reads top to bottom:
  1. make_networks   -- a ProbabilisticActor (TanhNormal squashed onto the motor range,
                        loc/scale from an MLP through NormalParamExtractor; or, for discrete
                        motor choices, a OneHotCategorical over the MLP's logits) and a
                        ValueOperator critic.
  2. PPOUpdate       -- torchrl's GAE and ClipPPOLoss with Adam; one call updates on one
                        batch (epochs x minibatches).
  3. PPO             -- the learner behind the shared protocol (baselines/neural.py): observation
                        = the 15 sensor variables + the goal one-hot, normalised by torchrl's
                        ObservationNorm statistics; deterministic actions at evaluation (the
                        squashed mean, or the most probable choice).
  4. PPOTraining     -- the session: a torchrl Collector over the batched HitBlockEnv
                        (the tile coder's rewards and episode ends, shared code).
`train_on(env, ...)` runs the same networks and update on any torchrl env (the
InvertedPendulum sanity benchmark uses it).
"""

from __future__ import annotations

import torch
from tensordict import TensorDict
from tensordict.nn import NormalParamExtractor, TensorDictModule
from torch import nn
from torchrl.collectors import Collector
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import MLP, OneHotCategorical, ProbabilisticActor, TanhNormal, ValueOperator
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

from baselines.neural import CollectorTraining, NeuralLearner
from devlearn.learner import LearnerContext, TrainingSession, TrainingSetup


# ---------------------------------------------------------------------------- 1. networks
def make_networks(
    observation_size: int,
    action_low: torch.Tensor,
    action_high: torch.Tensor,
    hidden: int,
    layers: int,
    n_choices: int | None = None,
):
    """Continuous forces in [low, high] (n_choices None), or one of n_choices discrete actions."""
    if n_choices is None:
        action_size = action_low.numel()
        policy_net = nn.Sequential(
            MLP(
                in_features=observation_size,
                out_features=2 * action_size,
                num_cells=[hidden] * layers,
                activation_class=nn.Tanh,
            ),
            NormalParamExtractor(),
        )
        actor = ProbabilisticActor(
            TensorDictModule(policy_net, in_keys=["observation"], out_keys=["loc", "scale"]),
            in_keys=["loc", "scale"],
            distribution_class=TanhNormal,
            distribution_kwargs={"low": action_low, "high": action_high},
            return_log_prob=True,
            default_interaction_type=ExplorationType.RANDOM,
        )
    else:
        policy_net = MLP(
            in_features=observation_size, out_features=n_choices, num_cells=[hidden] * layers, activation_class=nn.Tanh
        )
        actor = ProbabilisticActor(
            TensorDictModule(policy_net, in_keys=["observation"], out_keys=["logits"]),
            in_keys=["logits"],
            distribution_class=OneHotCategorical,
            return_log_prob=True,
            default_interaction_type=ExplorationType.RANDOM,
        )
    critic = ValueOperator(
        MLP(in_features=observation_size, out_features=1, num_cells=[hidden] * layers, activation_class=nn.Tanh),
        in_keys=["observation"],
    )
    return actor, critic


# ---------------------------------------------------------------------------- 2. the update
class PPOUpdate:
    def __init__(
        self,
        actor,
        critic,
        gamma: float,
        lmbda: float,
        clip_epsilon: float,
        entropy_coeff: float,
        critic_coeff: float,
        lr: float,
        epochs: int,
        minibatch: int,
        max_grad_norm: float,
        generator: torch.Generator,
    ):
        self.advantage = GAE(gamma=gamma, lmbda=lmbda, value_network=critic, average_gae=True)
        self.loss = ClipPPOLoss(
            actor,
            critic,
            clip_epsilon=clip_epsilon,
            entropy_bonus=entropy_coeff > 0,
            entropy_coeff=entropy_coeff,
            critic_coeff=critic_coeff,
            loss_critic_type="smooth_l1",
        )
        self.optimizer = torch.optim.Adam(self.loss.parameters(), lr=lr)
        self.epochs, self.minibatch, self.max_grad_norm = epochs, minibatch, max_grad_norm
        self.generator = generator

    def __call__(self, batch: TensorDict) -> dict:
        batch = batch.reshape(-1)
        losses = []
        for _ in range(self.epochs):
            with torch.no_grad():
                self.advantage(batch)  # recomputed each epoch with the current critic
            order = torch.randperm(len(batch), generator=self.generator)
            for start in range(0, len(batch), self.minibatch):
                sample = batch[order[start : start + self.minibatch]]
                out = self.loss(sample)
                total = out["loss_objective"] + out["loss_critic"] + out.get("loss_entropy", torch.tensor(0.0))
                self.optimizer.zero_grad()
                total.backward()
                nn.utils.clip_grad_norm_(self.loss.parameters(), self.max_grad_norm)
                self.optimizer.step()
                losses.append(total.detach().item())
        return {"loss": sum(losses) / max(len(losses), 1)}


def train_on(
    env,
    total_frames: int,
    frames_per_batch: int,
    seed: int = 0,
    hidden: int = 64,
    layers: int = 2,
    gamma: float = 0.99,
    lmbda: float = 0.95,
    clip_epsilon: float = 0.2,
    entropy_coeff: float = 0.0,
    critic_coeff: float = 0.5,
    lr: float = 3e-4,
    epochs: int = 10,
    minibatch: int = 64,
    max_grad_norm: float = 0.5,
    on_batch=None,
):
    """PPO on any torchrl env with an "observation" key and a bounded action (benchmarks, tests)."""
    torch.manual_seed(seed)
    action_spec = env.action_spec
    low = torch.as_tensor(action_spec.space.low).reshape(-1)[-action_spec.shape[-1] :]
    high = torch.as_tensor(action_spec.space.high).reshape(-1)[-action_spec.shape[-1] :]
    size = env.observation_spec["observation"].shape[-1]
    actor, critic = make_networks(size, low, high, hidden, layers)
    update = PPOUpdate(
        actor,
        critic,
        gamma,
        lmbda,
        clip_epsilon,
        entropy_coeff,
        critic_coeff,
        lr,
        epochs,
        minibatch,
        max_grad_norm,
        torch.Generator().manual_seed(seed),
    )
    collector = Collector(
        env, actor, frames_per_batch=frames_per_batch, total_frames=total_frames, auto_register_policy_transforms=False
    )
    frames = 0
    for batch in collector:
        frames += batch.numel()
        stats = update(batch)
        if on_batch is not None:
            on_batch(frames, batch, stats)
    collector.shutdown()
    return actor, critic


# ---------------------------------------------------------------------------- 3. the learner
class PPO(NeuralLearner):
    name = "ppo"

    def __init__(
        self,
        context: LearnerContext,
        hidden: int = 64,
        layers: int = 2,
        gamma: float = 0.99,
        lmbda: float = 0.95,
        clip_epsilon: float = 0.2,
        entropy_coeff: float = 1e-3,
        critic_coeff: float = 0.5,
        lr: float = 3e-4,
        epochs: int = 10,
        minibatch: int = 256,
        max_grad_norm: float = 0.5,
        action_hold: int = 10,
        motors: str = "continuous",
        motor_bins: int = 10,
        training_worlds: int = 20,
        timesteps_per_batch: int = 2000,
        normalisation_frames: int = 2000,
    ):
        super().__init__(context, action_hold, motors, motor_bins, normalisation_frames)
        geometry = context.geometry
        low = torch.full((2,), geometry.motor_low)
        high = torch.full((2,), geometry.motor_high)
        torch.manual_seed(context.seed)
        n_choices = None if self.motor_table is None else len(self.motor_table)
        self.actor, self.critic = make_networks(self.observation_size, low, high, hidden, layers, n_choices)
        self.hyper = dict(
            gamma=gamma,
            lmbda=lmbda,
            clip_epsilon=clip_epsilon,
            entropy_coeff=entropy_coeff,
            critic_coeff=critic_coeff,
            lr=lr,
            epochs=epochs,
            minibatch=minibatch,
            max_grad_norm=max_grad_norm,
        )
        self.training_worlds = training_worlds
        # one env step = action_hold timesteps: a batch holds timesteps_per_batch timesteps
        self.frames_per_batch = timesteps_per_batch // action_hold
        if timesteps_per_batch % action_hold or self.frames_per_batch % training_worlds:
            raise ValueError("ppo: timesteps_per_batch / action_hold must be a whole multiple of training_worlds")
        self.generator = torch.Generator().manual_seed(context.seed)
        self.optimizer_state = None

    def decide(self, observation: torch.Tensor, explore: bool) -> torch.Tensor:
        kind = ExplorationType.RANDOM if explore else ExplorationType.DETERMINISTIC
        with set_exploration_type(kind):
            return self.actor(TensorDict({"observation": observation}, batch_size=[len(observation)]))["action"]

    def state_value(self, observation: torch.Tensor) -> torch.Tensor:
        """The critic's V(s) of [k, observation_size] normalised observations."""
        return self.critic(TensorDict({"observation": observation}, batch_size=[len(observation)]))["state_value"][:, 0]

    def state_dict(self) -> dict:
        return {
            "actor": self.actor.state_dict(),
            "critic": self.critic.state_dict(),
            **self.normalisation_state(),
            "optimizer": self.optimizer_state,
            "generator": self.generator.get_state(),
        }

    def load_state_dict(self, state: dict) -> None:
        try:
            self.actor.load_state_dict(state["actor"])
            self.critic.load_state_dict(state["critic"])
        except (RuntimeError, KeyError) as error:
            raise ValueError(
                f"ppo checkpoint does not match this network configuration ({type(error).__name__})"
            ) from None
        self.load_normalisation_state(state)
        self.optimizer_state = state["optimizer"]
        self.generator.set_state(state["generator"])

    def training_session(self, setup: TrainingSetup) -> TrainingSession:
        return PPOTraining(self, setup)


# ---------------------------------------------------------------------------- 4. training
class PPOTraining(CollectorTraining):
    """Collect `frames_per_batch` env steps over `training_worlds` worlds with the actor,
    update on the batch (epochs x minibatches), repeat (baselines/neural.py)."""

    def __init__(self, learner: PPO, setup: TrainingSetup):
        super().__init__(learner, setup)
        self.policy = learner.actor
        self.update = PPOUpdate(learner.actor, learner.critic, **learner.hyper, generator=learner.generator)

    def restart(self) -> None:
        # the optimiser from the learner's state: after a checkpoint, or after a resume loaded it
        if self.learner.optimizer_state is not None:
            self.update.optimizer.load_state_dict(self.learner.optimizer_state)

    def learn(self, batch) -> dict:
        stats = self.update(batch)
        self.learner.optimizer_state = self.update.optimizer.state_dict()
        return {"loss": stats["loss"]}
