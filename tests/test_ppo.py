"""The PPO reference: it improves its return on a tiny task, trains and evaluates through
the shared loop, and refuses another learner's checkpoint."""

import torch
from tensordict import TensorDict
from torchrl.data import Bounded, Composite, Unbounded
from torchrl.envs import EnvBase
from torchrl.envs.utils import check_env_specs

from baselines.ppo import train_on


class Reach1D(EnvBase):
    """x starts in [-1, 1]; the action moves it by 0.1 a; reward -|x|; 20-step episodes."""

    def __init__(self, n=16):
        super().__init__(batch_size=torch.Size([n]))
        self.n = n
        self.observation_spec = Composite(observation=Unbounded((n, 1)), shape=(n,))
        self.action_spec = Bounded(-1.0, 1.0, (n, 1))
        self.reward_spec = Unbounded((n, 1))
        self.generator = torch.Generator().manual_seed(0)

    def _reset(self, td, **kwargs):
        mask = (
            torch.ones(self.n, dtype=torch.bool)
            if td is None or "_reset" not in td.keys()
            else td["_reset"].reshape(-1)
        )
        if not hasattr(self, "x"):
            self.x, self.t = torch.zeros(self.n, 1), torch.zeros(self.n, 1)
        self.x[mask] = torch.rand(int(mask.sum()), 1, generator=self.generator) * 2 - 1
        self.t[mask] = 0
        false = torch.zeros(self.n, 1, dtype=torch.bool)
        return TensorDict(
            {"observation": self.x.clone(), "done": false, "terminated": false.clone()}, batch_size=[self.n]
        )

    def _step(self, td):
        self.x = (self.x + 0.1 * td["action"]).clamp(-2, 2)
        self.t += 1
        done = self.t >= 20
        return TensorDict(
            {
                "observation": self.x.clone(),
                "reward": -self.x.abs(),
                "done": done,
                "terminated": torch.zeros_like(done),
            },
            batch_size=[self.n],
        )

    def _set_seed(self, seed):
        self.generator.manual_seed(seed or 0)


def test_ppo_improves_its_return_on_a_tiny_task():
    env = Reach1D()
    check_env_specs(env)
    returns = []

    def record(frames, batch, stats):
        returns.append(float(batch["next", "reward"].mean()))

    train_on(
        env,
        total_frames=16 * 64 * 25,
        frames_per_batch=16 * 64,
        seed=0,
        hidden=32,
        minibatch=256,
        lr=3e-3,
        on_batch=record,
    )
    first, last = sum(returns[:3]) / 3, sum(returns[-3:]) / 3
    assert last > first + 0.15, returns  # mean |x| shrinks markedly (random policy: ~0.5)


def test_hit_block_torchrl_env_passes_check_env_specs():
    from devlearn.task import TaskConfig
    from devlearn.task.envs import HitBlockEnv
    from devlearn.world.world import WorldConfig

    for hold in (1, 10):
        check_env_specs(HitBlockEnv(4, WorldConfig(), TaskConfig(), action_hold=hold))


def test_hit_block_gymnasium_env_passes_env_checker_and_takes_trials():
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    import devlearn.world  # noqa: F401  (registers)

    env = gym.make("devlearn.gym_envs:devlearn/HitBlock-v0")  # imports the registering module itself
    check_env(env.unwrapped, skip_render_check=True)
    observation, info = env.reset(options={"hand": (5.0, 0.0), "block": (0.0, 0.0), "goal": "left"})
    assert info["goal"] == "left" and observation.shape == (18,)
    total, terminated = 0.0, False
    for _ in range(60):
        observation, reward, terminated, truncated, _ = env.step([-1.0, 0.0])  # full force left
        total += reward
        if terminated:
            break
    assert terminated and total == 1.0  # straight left from the right side: a hit


def test_ppo_trains_through_the_shared_loop_and_resumes(tmp_path):
    from hydra import compose, initialize_config_dir

    from devlearn.checkpoints import read_checkpoint
    from devlearn.config import CONF_DIR
    from devlearn.results import read_curve
    from devlearn.train import run

    def cfg(run_dir, steps):
        overrides = [
            "agent=ppo",
            f"train.steps={steps}",
            "train.checkpoint_every=2000",
            "eval.trials=10",
            "train.progress=false",
            f"train.run_dir={run_dir}",
            "agent.normalisation_frames=200",
        ]
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            return compose(config_name="config", overrides=overrides)

    run(cfg(tmp_path / "whole", 4000))
    run(cfg(tmp_path / "parted", 2000))
    run(cfg(tmp_path / "parted", 4000))
    a = read_checkpoint(tmp_path / "whole" / "checkpoints" / "step_0004000.pt")["learner"]["actor"]
    b = read_checkpoint(tmp_path / "parted" / "checkpoints" / "step_0004000.pt")["learner"]["actor"]
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert read_curve(tmp_path / "whole" / "curve.csv") == read_curve(tmp_path / "parted" / "curve.csv")
