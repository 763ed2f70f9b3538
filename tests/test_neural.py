"""The neural references' shared parts and the DQN: discrete motor choices, the
task's rewards and episode ends as they train on them, DQN learning a small planted task,
resuming bit for bit, and HitBlock-v0 usable by an off-the-shelf library."""

import pytest
import torch
from omegaconf import open_dict
from tensordict import TensorDict
from torchrl.data import Bounded, Composite, Unbounded
from torchrl.envs import EnvBase, TransformedEnv
from torchrl.envs.utils import check_env_specs

from devlearn.task import TaskConfig
from devlearn.task.envs import DiscreteMotors, HitBlockEnv, motor_choices
from devlearn.world import perception
from devlearn.world.world import WorldConfig

HX_DOT, HY_DOT = perception.indices(["hx_dot", "hy_dot"])


def test_motor_choices_signs_all_leave_the_dead_zone_and_bins_are_the_tile_coders(geometry, context):
    from baselines.tile_coding import TileSarsa

    signs = motor_choices(geometry, "signs")
    assert signs.shape == (9, 2)
    moving = signs[(signs != 0).any(1)]
    assert len(moving) == 8 and bool((moving.abs().max(1).values > geometry.dead_zone).all())
    # bins: every pair of the centres of 10 equal-width bins over each motor's range (paper 5.1)
    low, high = geometry.motor_low, geometry.motor_high
    centres = low + (torch.arange(10, dtype=torch.float64) + 0.5) * (high - low) / 10
    bins = motor_choices(geometry, "bins", 10)
    assert bins.shape == (100, 2) and len(torch.unique(bins, dim=0)) == 100
    for motor in range(2):
        assert torch.allclose(torch.unique(bins[:, motor]).to(torch.float64), centres)
    assert torch.equal(bins, TileSarsa(context).actions)  # the tile coder's actions are these
    with pytest.raises(ValueError, match="bins"):
        motor_choices(geometry, "thirds")


def test_a_discrete_choice_drives_the_hand_its_way():
    base = HitBlockEnv(2, WorldConfig(), TaskConfig(), action_hold=10)
    table = motor_choices(base.task.geometry, "signs")
    env = TransformedEnv(base, DiscreteMotors(table))
    check_env_specs(env)
    env.reset()
    names = [g.name for g in base.task.goals]
    # hands in the middle, blocks out of the way: world 0 (+full, 0) moves right, world 1 (0, -full) toward
    trial = {
        "hand": torch.zeros(2, 2, dtype=torch.float64),
        "block": torch.tensor([[-6.0, -6.0], [6.0, 6.0]], dtype=torch.float64),
        "goal": torch.tensor([names.index("left")] * 2),
    }
    base.task.reset(trial=trial)
    right = int(((table[:, 0] > 0) & (table[:, 1] == 0)).nonzero())
    toward = int(((table[:, 0] == 0) & (table[:, 1] < 0)).nonzero())
    hand = base.task.variables[:, perception.indices(["hx", "hy"])].clone()
    action = torch.nn.functional.one_hot(torch.tensor([right, toward]), len(table))
    env.step(TensorDict({"action": action}, batch_size=[2]))
    moved = base.task.variables[:, perception.indices(["hx", "hy"])] - hand
    assert moved[0, 0] > 1.0 and abs(moved[0, 1]) < 1e-6
    assert moved[1, 1] < -1.0 and abs(moved[1, 0]) < 1e-6


def test_the_task_pays_minus_one_for_a_wrong_direction_and_truncates_at_300_steps():
    task = TaskConfig()
    env = HitBlockEnv(2, WorldConfig(), task, action_hold=1)
    env.reset()
    names = [g.name for g in env.task.goals]
    # world 0: right of the block, goal "right", pushed left (a wrong direction); world 1: stays still
    trial = {
        "hand": torch.tensor([[5.0, 0.0], [5.0, 5.0]], dtype=torch.float64),
        "block": torch.tensor([[0.0, 0.0], [-5.0, -5.0]], dtype=torch.float64),
        "goal": torch.tensor([names.index("right"), names.index("left")]),
    }
    env.task.reset(trial=trial)
    push = torch.tensor([[-1000.0, 0.0], [0.0, 0.0]])
    rewards, ends = [], []
    for _ in range(task.steps):
        out = env.step(TensorDict({"action": push}, batch_size=[2]))["next"]
        rewards.append(out["reward"][:, 0])
        ends.append(torch.stack([out["terminated"][:, 0], out["truncated"][:, 0]], 1))
        if bool(out["terminated"][0, 0]):
            push[0] = 0.0  # world 0's episode is over; keep world 1 running to the limit
    rewards, ends = torch.stack(rewards), torch.stack(ends)  # [T, 2], [T, 2, 2]
    hit = int(ends[:, 0, 0].nonzero()[0])
    assert rewards[hit, 0] == task.wrong_reward == -1.0 and not bool(ends[hit, 0, 1])
    assert bool((rewards[:, 1] == 0).all()) and not bool(ends[:, 1, 0].any())  # still: nothing, no terminal
    assert not bool(ends[: task.steps - 1, 1, 1].any()) and bool(ends[task.steps - 1, 1, 1])  # truncated at 300


class Corridor(EnvBase):
    """Positions 0..6 and a goal flag g in {0, 1}; start at 3; a one-hot action of 3 moves
    -1, 0, +1. Reaching the end the flag names pays +1, the other end -1 (both terminal);
    12-step episodes are truncated. A planted task with the hit-block task's shape: a goal in
    the observation, a wrong end that punishes, a time limit that only truncates."""

    def __init__(self, n=16):
        super().__init__(batch_size=torch.Size([n]))
        self.n = n
        self.observation_spec = Composite(observation=Unbounded((n, 3)), shape=(n,))
        self.action_spec = Bounded(-1.0, 1.0, (n, 1))
        self.reward_spec = Unbounded((n, 1))
        self.done_spec = Composite(
            done=Bounded(0, 1, (n, 1), dtype=torch.bool),
            terminated=Bounded(0, 1, (n, 1), dtype=torch.bool),
            truncated=Bounded(0, 1, (n, 1), dtype=torch.bool),
            shape=(n,),
        )
        self.generator = torch.Generator().manual_seed(0)
        self.x, self.goal, self.t = torch.full((n,), 3), torch.zeros(n, dtype=torch.long), torch.zeros(n)

    def _observe(self):
        return torch.stack([(self.x - 3) / 3.0, self.goal.float(), 1 - self.goal.float()], 1)

    def _reset(self, td, **kwargs):
        mask = torch.ones(self.n, dtype=torch.bool) if td is None or "_reset" not in td.keys() else td["_reset"][:, 0]
        self.x[mask], self.t[mask] = 3, 0
        self.goal[mask] = torch.randint(2, (int(mask.sum()),), generator=self.generator)
        false = torch.zeros(self.n, 1, dtype=torch.bool)
        return TensorDict(
            {"observation": self._observe(), "done": false, "terminated": false.clone(), "truncated": false.clone()},
            batch_size=[self.n],
        )

    def _step(self, td):
        self.x = (self.x + td["action"][:, 0].round().long()).clamp(0, 6)
        self.t += 1
        at_goal_end = torch.where(self.goal == 1, self.x == 6, self.x == 0)
        at_other_end = torch.where(self.goal == 1, self.x == 0, self.x == 6)
        terminated = at_goal_end | at_other_end
        truncated = ~terminated & (self.t >= 12)
        reward = at_goal_end.float() - at_other_end.float()
        return TensorDict(
            {
                "observation": self._observe(),
                "reward": reward[:, None],
                "done": (terminated | truncated)[:, None],
                "terminated": terminated[:, None],
                "truncated": truncated[:, None],
            },
            batch_size=[self.n],
        )

    def _set_seed(self, seed):
        self.generator.manual_seed(seed or 0)


def test_dqn_learns_a_planted_corridor_from_its_goal():
    """torchrl's collector, replay buffer and DQN loss as baselines/dqn.py wires them: after
    3,000 decisions the greedy policy walks to the end its goal flag names from the start."""
    from tensordict.nn import TensorDictSequential
    from torchrl.collectors import Collector
    from torchrl.data import LazyTensorStorage, ReplayBuffer
    from torchrl.modules import EGreedyModule

    from baselines.dqn import DQNUpdate, make_q_network

    torch.manual_seed(0)
    env = TransformedEnv(Corridor(), DiscreteMotors(torch.tensor([[-1.0], [0.0], [1.0]])))
    check_env_specs(env)
    q_network = make_q_network(3, 3, hidden=32, layers=2)
    update = DQNUpdate(q_network, gamma=0.9, lr=1e-3, tau=0.02, max_grad_norm=10.0)
    explore = EGreedyModule(env.action_spec, eps_init=1.0, eps_end=0.1, annealing_num_steps=1500)
    buffer = ReplayBuffer(storage=LazyTensorStorage(10_000), batch_size=64)
    collector = Collector(
        env,
        TensorDictSequential(q_network, explore),
        frames_per_batch=64,
        total_frames=3_008,
        auto_register_policy_transforms=False,
    )
    for batch in collector:
        explore.step(batch.numel())
        buffer.extend(batch.reshape(-1))
        for _ in range(32):
            update(buffer.sample())
    collector.shutdown()
    start = torch.tensor([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])  # x = 3; goal flag 1 (right), 0 (left)
    greedy = q_network(TensorDict({"observation": start}, batch_size=[2]))["action"].argmax(-1)
    assert greedy.tolist() == [2, 0]


def _dqn_config(run_dir, steps, *extra):
    from hydra import compose, initialize_config_dir

    from devlearn.config import CONF_DIR

    overrides = [
        "agent=dqn",
        f"train.steps={steps}",
        "train.checkpoint_every=4000",
        "eval.trials=10",
        "train.progress=false",
        f"train.run_dir={run_dir}",
        "agent.normalisation_frames=200",
        "agent.learning_starts=200",
        *extra,
    ]
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=overrides)


@pytest.mark.slow
def test_dqn_trains_through_the_shared_loop_and_resumes_bit_for_bit(tmp_path):
    from devlearn.checkpoints import read_checkpoint
    from devlearn.results import read_curve
    from devlearn.train import run

    run(_dqn_config(tmp_path / "whole", 8000))
    run(_dqn_config(tmp_path / "parted", 4000))
    run(_dqn_config(tmp_path / "parted", 8000))
    whole = read_checkpoint(tmp_path / "whole" / "checkpoints" / "step_0008000.pt")
    parted = read_checkpoint(tmp_path / "parted" / "checkpoints" / "step_0008000.pt")
    a, b = whole["learner"]["loss"], parted["learner"]["loss"]
    assert set(a) == set(b) and all(torch.equal(a[k], b[k]) for k in a)
    assert whole["extra"]["session"]["updates"] == parted["extra"]["session"]["updates"] > 0
    assert read_curve(tmp_path / "whole" / "curve.csv") == read_curve(tmp_path / "parted" / "curve.csv")


def test_dqn_refuses_continuous_motors_and_another_learners_checkpoint(tmp_path, context):
    from baselines.dqn import DQN
    from baselines.ppo import PPO
    from devlearn.checkpoints import load_learner_state, save_checkpoint

    with pytest.raises(ValueError, match="discrete"):
        DQN(context, motors="continuous")
    save_checkpoint(tmp_path / "ppo.pt", PPO(context))
    with pytest.raises(ValueError, match="'ppo' learner"):
        load_learner_state(DQN(context), tmp_path / "ppo.pt")


def test_hit_block_v0_is_normalised_so_stable_baselines3_leaves_the_dead_zone():
    """Gymnasium's conventions (actions in [-1, 1], finite bounds): a few thousand steps of
    Stable-Baselines3's PPO with its defaults, and its sampled motors move the hand. With the
    action space in force units its Gaussian (std 1) would never pass |u| = 300."""
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3 import PPO as SB3PPO

    env = gym.make("devlearn.gym_envs:devlearn/HitBlock-v0")
    check_env(env.unwrapped, skip_render_check=True)
    space = env.observation_space
    assert bool((space.low > -1e3).all() and (space.high < 1e3).all())
    assert env.action_space.low.tolist() == [-1.0, -1.0] and env.action_space.high.tolist() == [1.0, 1.0]
    model = SB3PPO("MlpPolicy", env, n_steps=512, batch_size=64, seed=0, device="cpu")
    model.learn(2048)
    observation, _ = env.reset(seed=1)
    moved = []
    for _ in range(300):
        action, _ = model.predict(observation, deterministic=False)
        observation, _, terminated, truncated, _ = env.step(action)
        moved.append(bool(abs(observation[HX_DOT - 2]) > 0.01 or abs(observation[HY_DOT - 2]) > 0.01))
        if terminated or truncated:
            observation, _ = env.reset()
    assert sum(moved) / len(moved) > 0.5


@pytest.mark.slow
def test_dqn_learns_the_task_beyond_random(tmp_path):
    """A short seeded training (conf/agent/dqn.yaml's defaults, 160,000 timesteps, tuning seed
    100) lifts the DQN clearly above random motors on the same 100 hard trials, from all 15
    sensors + the goal (the 5-seed curves are in results/dqn)."""
    from baselines.scripted import RandomMotors
    from devlearn import config as project_config
    from devlearn.checkpoints import load_learner_state
    from devlearn.registry import make_learner
    from devlearn.task.evaluator import evaluate
    from devlearn.train import run

    steps = 160_000
    cfg = _dqn_config(tmp_path, steps, "seed=100", "train.evaluate_at_start=false", f"train.checkpoint_every={steps}")
    with open_dict(cfg):
        cfg.agent.learning_starts, cfg.agent.normalisation_frames = 1_000, 2_000  # the defaults again
        cfg.eval.trials = 100
    run(cfg)
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    load_learner_state(learner, tmp_path / "checkpoints" / f"step_{steps:07d}.pt")
    trials = project_config.trials(cfg, "hard")
    world_config = project_config.world_config(cfg)
    trained = evaluate(learner, trials, world_config).success_rate
    floor = evaluate(RandomMotors(project_config.learner_context(cfg)), trials, world_config).success_rate
    assert trained >= floor + 0.1, (trained, floor)
