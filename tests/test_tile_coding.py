"""The tile coder's properties, Sarsa(lambda) where the answer is known (MountainCar), and
the arm/block learner's features."""

import gymnasium as gym
import numpy as np
import pytest
import torch

from baselines.tile_coding import SarsaLambda, TileCoder, TileSarsa
from devlearn.world import perception

WIDTHS = {"hx": 4.0, "hy": 4.0, "bx": 4.0, "by": 4.0, "cx": 2.0, "cy": 2.0, "d": 2.0}


def test_sixteen_active_features_in_memory_and_deterministic():
    coder = TileCoder(16, 65_536)
    states = torch.rand(500, 7, dtype=torch.float64) * 20 - 10
    ints = torch.randint(0, 3, (500, 4))
    tiles = coder.tiles(states, ints)
    assert tiles.shape == (500, 16)
    assert ((tiles >= 0) & (tiles < 65_536)).all()
    assert torch.equal(tiles, TileCoder(16, 65_536).tiles(states.clone(), ints.clone()))


def test_close_states_share_at_least_15_of_16_tiles():
    coder = TileCoder(16, 65_536)
    generator = torch.Generator().manual_seed(0)
    base = torch.rand(1000, 3, generator=generator, dtype=torch.float64) * 50
    axis = torch.randint(0, 3, (1000,), generator=generator)
    shifted = base.clone()
    shifted[torch.arange(1000), axis] += torch.rand(1000, generator=generator, dtype=torch.float64) * (1 / 16) * 0.999
    shared = (coder.tiles(base) == coder.tiles(shifted)).sum(dim=1)
    assert (shared >= 15).all()


def test_far_states_share_almost_no_tiles():
    coder = TileCoder(16, 65_536)
    base = torch.rand(1000, 3, dtype=torch.float64) * 50
    far = base + 3.0  # three tile widths away on every axis
    a, b = coder.tiles(base), coder.tiles(far)
    shared = torch.tensor([len(set(x.tolist()) & set(y.tolist())) for x, y in zip(a, b)])
    assert shared.float().mean() < 0.1  # only hash collisions


def test_ints_separate_states_exactly():
    coder = TileCoder(16, 65_536)
    state = torch.full((1, 2), 0.3, dtype=torch.float64)
    a = coder.tiles(state, torch.tensor([[0]]))
    b = coder.tiles(state, torch.tensor([[1]]))
    assert len(set(a[0].tolist()) & set(b[0].tolist())) <= 1


def test_bins_fall_where_design_puts_them(context):
    learner = TileSarsa(context, tile_widths=WIDTHS)
    motors = torch.tensor([-1000.0, -800.01, -799.99, -0.01, 0.0, 199.99, 200.0, 999.99, 1000.0], dtype=torch.float64)
    assert learner.motor_bin(motors).tolist() == [0, 0, 1, 4, 5, 5, 6, 9, 9]
    changes = torch.tensor([-0.2, -0.0501, -0.05, 0.0, 0.05, 0.0501, 0.3], dtype=torch.float64)
    assert learner.direction_bin(changes).tolist() == [0, 0, 1, 1, 1, 2, 2]
    assert learner.actions.shape == (100, 2)
    assert sorted(set(learner.actions[:, 0].tolist())) == [-900.0 + 200.0 * i for i in range(10)]


def test_every_variable_and_the_goal_reach_the_features(context):
    learner = TileSarsa(context, state_variables=perception.NAMES, tile_widths=WIDTHS)
    variables = torch.zeros(1, perception.N_VARIABLES, dtype=torch.float64)
    base = learner.features(variables, torch.tensor([0]))
    assert base.shape == (1, 100, 16)
    assert not torch.equal(base, learner.features(variables, torch.tensor([1])))
    for name in perception.NAMES:
        changed = variables.clone()
        changed[0, perception.index(name)] = 500.0 if name in perception.MOTORS else 0.7
        assert not torch.equal(base, learner.features(changed, torch.tensor([0]))), name


def test_sarsa_lambda_learns_mountain_car():
    """Sutton & Barto's setting: 8 tilings of 8 x 8, lambda = 0.9, alpha = 0.5/8, gamma = 1,
    greedy with optimistic zero weights; they report about 150 steps per episode."""
    env = gym.make("MountainCar-v0").unwrapped  # no 200-step cap
    low, high = env.observation_space.low, env.observation_space.high
    coder = TileCoder(8, 4096)
    weights = torch.zeros(4096, dtype=torch.float64)
    sarsa = SarsaLambda(weights, 1, 8, alpha=0.5, gamma=1.0, lam=0.9)
    world = torch.tensor([0])
    scale = torch.tensor(8.0 / (high - low), dtype=torch.float64)

    def features(observation):
        floats = torch.tensor(observation, dtype=torch.float64)[None] * scale
        return coder.tiles(floats, variants=torch.arange(3))[0]  # [3 actions, 8]

    generator = torch.Generator().manual_seed(0)

    def greedy(q_values):
        return int((q_values + torch.rand(3, generator=generator, dtype=torch.float64) * 1e-9).argmax())

    lengths = []
    for episode in range(200):
        observation, _ = env.reset(seed=episode)
        tiles = features(observation)
        action = greedy(sarsa.q(tiles))
        sarsa.clear(world)
        sarsa.visit(world, tiles[action][None])
        for t in range(1, 20_000):  # noqa: B007 (t, the episode length, is read after the loop)
            observation, reward, terminated, _, _ = env.step(action)
            if terminated:
                sarsa.update(world, torch.tensor([reward]) - sarsa.newest_q(world))
                break
            tiles = features(observation)
            next_action = greedy(sarsa.q(tiles))
            delta = reward + sarsa.q(tiles[next_action]) - sarsa.newest_q(world)
            sarsa.update(world, delta.reshape(1))
            sarsa.visit(world, tiles[next_action][None])
            action = next_action
        lengths.append(t)
    late = float(np.mean(lengths[150:200]))
    assert late < 250, f"mean steps over episodes 150-200: {late}"


@pytest.mark.slow
def test_tile_sarsa_learns_the_task_beyond_random(tmp_path):
    """100,000 timesteps of training lift the default learner clearly above random motors
    on the same 100 uniform trials (the full curve is in results/)."""
    from hydra import compose, initialize_config_dir

    from baselines.scripted import RandomMotors
    from devlearn import config as project_config
    from devlearn.checkpoints import load_learner_state
    from devlearn.config import CONF_DIR
    from devlearn.registry import make_learner
    from devlearn.task.evaluator import evaluate
    from devlearn.train import run

    overrides = [
        "agent=tile_sarsa",
        "train.steps=100000",
        "train.checkpoint_every=100000",
        "train.evaluate_at_start=false",
        "train.progress=false",
        f"train.run_dir={tmp_path}",
    ]
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=overrides)
    run(cfg)
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    load_learner_state(learner, tmp_path / "checkpoints" / "step_0100000.pt")
    trials = project_config.trials(cfg, "uniform")
    world_config = project_config.world_config(cfg)
    trained = evaluate(learner, trials, world_config).success_rate
    floor = evaluate(RandomMotors(project_config.learner_context(cfg)), trials, world_config).success_rate
    assert trained >= floor + 0.1, (trained, floor)
