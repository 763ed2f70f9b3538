"""The arm/block world: dead zone, tray edges, geometry of the 17 variables, stability,
agreement between the batched world and the dm_control, torchrl and gymnasium faces."""

import numpy as np
import pytest
import torch

from devlearn.world import perception
from devlearn.world.world import RESET_CAUSES, ArmBlockWorld, WorldConfig
from tests.conftest import xy

HX, HY, BX, BY, BA, CX, CY, D = perception.indices(["hx", "hy", "bx", "by", "ba", "cx", "cy", "d"])
ONE_SECOND = 20  # control steps of 0.05 s


def hold(world, motors, steps):
    motors = torch.as_tensor(motors, dtype=torch.float64).reshape(world.n_worlds, 2)
    for _ in range(steps):
        variables = world.step(motors)
    return variables


def test_seventeen_variables_one_table():
    assert len(perception.VARIABLES) == 17
    kinds = [v.kind for v in perception.VARIABLES]
    assert kinds.count("motor") == 2 and kinds.count("direction") == 7 and kinds.count("magnitude") == 7
    with pytest.raises(KeyError, match="unknown variable"):
        perception.index("hz")


def test_dead_zone_below_300_moves_nothing_above_moves_faster_with_force():
    commands = [(299, 0), (-299, 0), (0, 299), (0, -250), (299, -299), (150, 0), (400, 0), (700, 0), (0, -400)]
    world = ArmBlockWorld(len(commands))
    start = world.reset(hand_xy=xy(*[(0, -5)] * len(commands)), block_xy=xy(*[(0, 5)] * len(commands)))[
        :, [HX, HY]
    ].clone()
    moved = (hold(world, commands, ONE_SECOND)[:, [HX, HY]] - start).norm(dim=1)
    assert (moved[:6] < 1e-3).all(), moved
    assert moved[6] > 0.5 and moved[8] > 0.5
    assert moved[7] > 2 * moved[6]  # more force, faster


@pytest.mark.parametrize("axis,sign", [(0, 1), (0, -1), (1, 1), (1, -1)])
def test_block_falls_off_each_edge_and_goes_out_of_view(axis, sign, geometry):
    edge = geometry.reach_high[axis] if sign > 0 else geometry.reach_low[axis]
    block = [0.0, 0.0]
    hand = [0.0, 0.0]
    block[axis] = edge - sign * 1.0
    hand[axis] = edge - sign * 4.0
    world = ArmBlockWorld(1)
    world.reset(hand_xy=xy(hand), block_xy=xy(block))
    assert world.variables[0, BA] == 1.0
    push = [0.0, 0.0]
    push[axis] = sign * 1000.0
    variables = hold(world, [push], 3 * ONE_SECOND)
    assert variables[0, BA] == 0.0
    assert abs(variables[0, BX + axis]) > geometry.tray_half[axis]


def test_relation_variables_agree_with_geometry():
    hands = xy((0, 0), (0, 0), (3, -1), (-7, 6), (2.0, 1.5))
    blocks = xy((4, 0), (5, 7), (0, 2), (-7, 3), (0, 0))
    world = ArmBlockWorld(len(hands))
    v = world.reset(hand_xy=hands, block_xy=blocks)
    assert torch.allclose(v[:, CX], hands[:, 0] - blocks[:, 0])
    assert torch.allclose(v[:, CY], hands[:, 1] - blocks[:, 1])
    expected = torch.tensor([2.0, (3.0**2 + 5.0**2) ** 0.5, 2.0**0.5, 1.0, 0.0], dtype=torch.float64)
    assert torch.allclose(v[:, D], expected)


def test_distance_is_zero_exactly_while_touching():
    world = ArmBlockWorld(1)
    world.reset(hand_xy=xy((0, 0)), block_xy=xy((5, 0)))
    distances, gaps = [], []
    for _ in range(30):
        v = world.step(xy((600, 0)))
        distances.append(v[0, D].item())
        gaps.append(v[0, CX].abs().item() - 2.0)
    touching = [d for d, g in zip(distances, gaps) if g <= 0]
    apart = [d for d, g in zip(distances, gaps) if g > 0]
    assert touching and apart
    assert all(d == 0.0 for d in touching)
    assert all(d > 0.0 for d in apart)
    assert v[0, BX] > 5.5  # the push moved the block


def test_direction_of_change_is_the_per_step_change():
    world = ArmBlockWorld(2)
    before = world.reset().clone()
    after = world.step(xy((800, -800), (0, 500)))
    for name, source in perception.DIRECTION_OF.items():
        i, j = perception.index(name), perception.index(source)
        assert torch.allclose(after[:, i], after[:, j] - before[:, j])


def test_physics_stable_under_random_motors_no_nan_no_tunnelling():
    n, generator = 32, torch.Generator().manual_seed(7)
    world = ArmBlockWorld(n, WorldConfig(block_resets=True), seed=3)
    world.reset()
    worst_overlap = 0.0
    for t in range(1500):
        if t % 5 == 0:
            motors = (torch.rand(n, 2, generator=generator, dtype=torch.float64) * 2 - 1) * 1000
        v = world.step(motors)
        assert torch.isfinite(v).all()
        on_tray = v[:, BA] > 0.5
        overlap = torch.minimum(2.0 - v[:, CX].abs(), 2.0 - v[:, CY].abs())
        worst_overlap = max(worst_overlap, overlap[on_tray].max().item() if on_tray.any() else 0.0)
    # Soft contacts may interpenetrate slightly; tunnelling would show as ~2.
    assert worst_overlap < 0.1


def test_nan_rejected_nothing_stepped_and_out_of_range_clipped():
    world = ArmBlockWorld(2)
    before = world.reset(hand_xy=xy((0, 0), (0, 0)), block_xy=xy((6, 6), (6, 6))).clone()
    with pytest.raises(ValueError, match="NaN"):
        world.step(xy((float("nan"), 0), (0, 0)))
    assert torch.equal(world.variables, before)
    with pytest.raises(ValueError, match="shape"):
        world.step(torch.zeros(3, 2))
    v = hold(world, [(5000, -2000), (1000, -1000)], 10)
    assert v[0, 0] == 1000 and v[0, 1] == -1000
    assert torch.allclose(v[0], v[1])


def test_same_seed_same_numbers():
    def run(seed):
        world = ArmBlockWorld(4, WorldConfig(block_resets=True), seed=seed)
        world.reset()
        generator = torch.Generator().manual_seed(seed)
        out = []
        for _ in range(100):
            out.append(world.step((torch.rand(4, 2, generator=generator, dtype=torch.float64) * 2 - 1) * 1000).clone())
        return torch.stack(out)

    assert torch.equal(run(5), run(5))
    assert not torch.equal(run(5), run(6))


def test_only_the_live_worlds_move_the_others_stand_as_they_were():
    """`step(motors, live)`: the live worlds move exactly as in a full step, the rest keep
    their variables (the evaluator's finished trials are not stepped)."""
    generator = torch.Generator().manual_seed(3)
    motors = [(torch.rand(4, 2, generator=generator, dtype=torch.float64) * 2 - 1) * 1000 for _ in range(30)]
    full, masked = (ArmBlockWorld(4, WorldConfig(), seed=2) for _ in range(2))
    full.reset(), masked.reset()
    live = torch.tensor([True, False, True, False])
    for t, command in enumerate(motors):
        moving = live if t >= 10 else torch.ones(4, dtype=torch.bool)
        before = masked.variables.clone()
        expected = full.step(command).clone()
        got = masked.step(command, moving)
        assert torch.equal(got[moving], expected[moving])
        assert torch.equal(got[~moving], before[~moving])
    assert not torch.equal(masked.variables[~live], full.variables[~live])  # the stopped ones did stop
    resetting = ArmBlockWorld(4, WorldConfig(block_resets=True), seed=2)
    resetting.reset()
    with pytest.raises(ValueError, match="block resets"):
        resetting.step(motors[0], live)


def run_until_reset(world, motors, steps):
    """Steps under fixed motors; each world's trace of (bx, by, ba) and its first reset (step, cause)."""
    traces, first = [[] for _ in range(world.n_worlds)], [None] * world.n_worlds
    for t in range(steps):
        v = world.step(motors)
        for w in range(world.n_worlds):
            if first[w] is None:
                if world.resets[w]:
                    first[w] = (t, RESET_CAUSES[int(world.reset_causes[w]) - 1])
                else:
                    traces[w].append((float(v[w, BX]), float(v[w, BY]), float(v[w, BA])))
    return traces, first, v


def test_a_hard_push_toward_an_edge_carries_the_block_off_and_it_is_reset_as_fallen(geometry):
    # world 0 pushed hard right, world 1 hard toward -y; world 2 pushed gently right (too slow to
    # slide off: it comes to rest where the hand cannot touch it); world 3 never touched (idle)
    world = ArmBlockWorld(4, WorldConfig(block_resets=True, idle_steps=150))
    world.reset(hand_xy=xy((4, 0), (0, -4), (4, 0), (-8, -8)), block_xy=xy((7, 0), (0, -7), (7, 0), (5, 5)))
    traces, first, v = run_until_reset(world, xy((1000, 0), (0, -1000), (400, 0), (0, 0)), 200)
    edge = geometry.tray_half[0] + geometry.block_half  # the block's centre past this is unsupported
    for w, axis in ((0, 0), (1, 1)):
        assert first[w][1] == "fell"
        # the learner sees the block gone for fallen_steps steps, past the edge, before it is put back
        gone = [row for row in traces[w] if row[2] == 0.0]
        assert len(gone) == world.config.fallen_steps and abs(gone[0][axis]) > edge
        assert traces[w][-len(gone) :] == gone
    # the gentle push: out of reach once it lies still, never gone from view
    assert first[2][1] == "out_of_reach" and all(ba == 1.0 for *_, ba in traces[2])
    rest = traces[2][-1][0]
    assert geometry.reach_high[0] + geometry.contact_distance < rest < edge
    assert first[3] == (149, "idle")
    # every block back on the tray within the placement box
    low, high = geometry.reach_low[0] + 1.0, geometry.reach_high[0] - 1.0
    assert (v[:, BA] == 1).all() and ((v[:, [BX, BY]] >= low) & (v[:, [BX, BY]] <= high)).all()


def test_the_old_reach_rule_resets_a_block_before_it_can_fall():
    # margin 1.0 without the at-rest condition: the block is teleported a unit past reach,
    # before its centre can reach the tray's edge, so it never falls
    world = ArmBlockWorld(1, WorldConfig(block_resets=True, out_of_reach_margin=1.0, out_of_reach_at_rest=False))
    world.reset(hand_xy=xy((4, 0)), block_xy=xy((7, 0)))
    traces, first, _ = run_until_reset(world, xy((1000, 0)), 200)
    assert first[0][1] == "out_of_reach" and all(ba == 1.0 for *_, ba in traces[0])


def test_dm_control_environment_matches_batched_world():
    from devlearn.world.suite import make_environment

    env = make_environment(seed=11)
    step = env.reset()
    hand = (step.observation["hx"][0], step.observation["hy"][0])
    block = (step.observation["bx"][0], step.observation["by"][0])
    world = ArmBlockWorld(1)
    world.reset(hand_xy=xy(hand), block_xy=xy(block))
    generator = np.random.default_rng(0)
    for _ in range(60):
        motors = generator.uniform(-1000, 1000, 2)
        step = env.step(motors)
        v = world.step(torch.from_numpy(motors).reshape(1, 2))
        dm = np.array([step.observation[name][0] for name in perception.NAMES])
        np.testing.assert_allclose(dm, v[0].numpy(), atol=1e-6)


@pytest.mark.parametrize("n", [1, 8])
def test_torchrl_env_passes_check_env_specs(n):
    from torchrl.envs.utils import check_env_specs

    from devlearn.world.torchrl_env import ArmBlockEnv

    env = ArmBlockEnv(n)
    check_env_specs(env)
    td = env.rollout(3)
    assert set(perception.NAMES) <= set(td.keys())


def test_torchrl_partial_reset_replaces_only_masked_worlds():
    from devlearn.world.torchrl_env import ArmBlockEnv

    env = ArmBlockEnv(4)
    td = env.reset()
    before = td["bx"].clone()
    td.set("_reset", torch.tensor([[True], [False], [False], [True]]))
    after = env.reset(td)["bx"]
    assert torch.equal(after[1:3], before[1:3]) and not torch.equal(after[[0, 3]], before[[0, 3]])


def test_gymnasium_registration_passes_env_checker():
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    import devlearn.world  # noqa: F401  (registers)

    env = gym.make("devlearn.gym_envs:devlearn/ArmBlock-v0")  # imports the registering module itself
    check_env(env.unwrapped, skip_render_check=True)
    observation, _ = env.reset(seed=0, options={"hand": (0.0, 0.0), "block": (4.0, 0.0)})
    assert observation["cx"][0] == -4.0 and set(observation) == set(perception.NAMES)


def test_importing_the_package_has_no_side_effects():
    """Importing devlearn (perception, the agent, the task) registers no gymnasium id and leaves
    torch's thread count alone; the ids come from devlearn.gym_envs, which gym.make imports."""
    import subprocess
    import sys

    code = (
        "import torch; before = torch.get_num_threads()\n"
        "import gymnasium, devlearn.world.perception, devlearn.agent, devlearn.task.envs\n"
        "assert 'devlearn/HitBlock-v0' not in gymnasium.registry, 'registered on import'\n"
        "assert torch.get_num_threads() == before, 'threads changed on import'\n"
        "env = gymnasium.make('devlearn.gym_envs:devlearn/HitBlock-v0')\n"
        "assert 'devlearn/HitBlock-v0' in gymnasium.registry\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_a_fallen_block_must_be_seen_gone_for_at_least_one_step():
    with pytest.raises(ValueError, match="fallen_steps"):
        WorldConfig(fallen_steps=0)
