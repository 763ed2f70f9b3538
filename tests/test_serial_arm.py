"""The serial arm's asset: its kinematics match the physics, its joints have the dead zone,
and the same torque moves the hand another way in another pose."""

import mujoco
import numpy as np
import pytest
import torch

from devlearn.task import TaskConfig
from devlearn.task.trials import make_trials
from devlearn.world.serial_arm import SERIAL_ARM, SerialArmWorld
from devlearn.world.serial_kinematics import SerialArm, load_model
from devlearn.world.world import WorldConfig

MODEL = load_model()
ARM = SerialArm.from_model(MODEL)
SERIAL = WorldConfig(world="serial_arm")
GEOMETRY = SERIAL_ARM.geometry()


def posed(angles, torques=(0.0, 0.0), seconds=0.0):
    data = mujoco.MjData(MODEL)
    data.qpos[:2] = angles
    data.qpos[2] = -np.sum(angles)  # the wrist holding the hand level
    mujoco.mj_forward(MODEL, data)
    data.ctrl[:] = torques
    mujoco.mj_step(MODEL, data, nstep=int(round(seconds / MODEL.opt.timestep)))
    return data


def test_forward_kinematics_match_the_physics_and_inverse_kinematics_undo_them():
    angles = np.array([[0.3, 1.2], [1.5, 0.4], [-0.5, 2.5], [2.0, 1.0]])
    for q in angles:
        site = posed(q).site("hand").xpos[:2]
        assert np.allclose(ARM.forward(q), site, atol=1e-9)
    back, reachable = ARM.inverse(ARM.forward(angles))
    assert reachable.all() and np.allclose(back, angles, atol=1e-9)
    _, reachable = ARM.inverse(np.array([[0.0, 13.0], [0.0, -16.0], [30.0, 0.0]]))  # far, at the shoulder, far
    assert not reachable.any()


def test_a_pose_at_a_joint_limit_is_told_from_one_inside_them():
    shoulder, elbow = ARM.shoulder_range, ARM.elbow_range
    poses = np.array(
        [
            [shoulder[0], 1.0],
            [0.5, elbow[1]],
            [shoulder[1] - 0.01, 1.0],
            [0.5, 1.0],
            [shoulder[0] + 0.2, elbow[1] - 0.2],
        ]
    )
    assert ARM.at_limit(poses).tolist() == [True, True, True, False, False]
    back, _ = ARM.inverse(ARM.forward(poses[:2]))  # read back from the hand's place, as the ladder reads a trial's end
    assert ARM.at_limit(back).all()


@pytest.mark.parametrize("joint", [0, 1])
def test_a_torque_inside_the_dead_zone_moves_no_joint_and_one_past_it_does(joint):
    start = np.array([0.8, 1.4])
    torques = np.zeros(2)
    for torque, moves in ((299.0, False), (450.0, True)):
        torques[joint] = torque
        moved = np.abs(posed(start, torques, seconds=1.0).qpos[:2] - start).max()
        assert (moved > 0.05) == moves, (torque, moved)


def test_the_same_shoulder_torque_moves_the_hand_another_way_in_another_pose():
    """The serial arm's defining property (paper section 6): with the elbow bent little or
    much the shoulder's torque moves the hand in directions more than 45 degrees apart, and
    the hand farther from the shoulder moves faster."""
    moves = {}
    for elbow in (0.4, 2.4):
        start = posed((0.5, elbow))
        before = start.site("hand").xpos[:2].copy()
        after = posed((0.5, elbow), (800.0, 0.0), seconds=0.5).site("hand").xpos[:2]
        moves[elbow] = after - before
    a, b = moves[0.4], moves[2.4]
    cosine = a @ b / (np.linalg.norm(a) * np.linalg.norm(b))
    assert cosine < np.cos(np.pi / 4)
    assert np.linalg.norm(a) > 1.5 * np.linalg.norm(b)  # extended: the hand is farther from the turning joint


# ---------------------------------------------------------------- the world


def test_the_serial_world_perceives_its_21_variables_with_the_hand_where_its_angles_put_it():
    world = SerialArmWorld(2, SERIAL, seed=0)
    hand, block = torch.tensor([[4.0, 0.0], [0.0, -3.0]], dtype=torch.float64), torch.zeros(2, 2, dtype=torch.float64)
    before = world.reset(hand_xy=hand, block_xy=block).clone()
    index = SERIAL_ARM.index
    assert before.shape == (2, 21) and SERIAL_ARM.names[:4] == ("tau1", "tau2", "q1", "q2")
    assert torch.allclose(before[:, [index("hx"), index("hy")]], hand, atol=1e-9)
    angles = before[:, [index("q1"), index("q2")]].numpy()
    assert np.allclose(ARM.forward(angles), hand.numpy(), atol=1e-9)
    assert before[0, index("d")] == pytest.approx(2.0)  # centres 4 apart, less the two half-sides
    after = world.step(torch.tensor([[600.0, 0.0], [0.0, -600.0]], dtype=torch.float64))
    for name in ("q1", "hx", "cx", "d"):
        assert torch.allclose(after[:, index(name + "_dot")], after[:, index(name)] - before[:, index(name)])
    assert torch.allclose(after[:, index("cx")], after[:, index("hx")] - after[:, index("bx")])


def test_the_hand_stays_level_in_every_pose_the_torques_turn_it_to():
    """The linkage (a tendon equality on the wrist) keeps the square hand's edges along the
    tray's axes however the shoulder and elbow turn, so it meets a face flat."""
    for torques in ((800.0, 0.0), (0.0, -800.0), (-700.0, 900.0)):
        data = posed((0.8, 1.4), torques, seconds=1.0)
        assert np.abs(data.qpos[:2] - (0.8, 1.4)).max() > 0.2  # the arm turned
        heading = np.arctan2(data.xmat[MODEL.body("hand").id][3], data.xmat[MODEL.body("hand").id][0])
        assert abs(heading) < 2e-3, (torques, heading)


def test_the_hand_touching_a_face_reads_d_zero_and_pushes_the_block_straight():
    """Level with the block's corner (1.6 off its centre line, where a round hand meets the
    corner and pushes the block aside as much as along), the level hand pushed along -x moves
    the block along -x."""
    from baselines.scripted import torques_along

    world = SerialArmWorld(1, SERIAL, seed=0)
    start = world.reset(
        hand_xy=torch.tensor([[2.5, -1.6]], dtype=torch.float64), block_xy=torch.zeros(1, 2, dtype=torch.float64)
    )
    index, touched = SERIAL_ARM.index, False
    angles = SERIAL_ARM.indices(["q1", "q2"])
    for _ in range(40):
        jacobian = torch.from_numpy(ARM.jacobian(world.variables[:, angles].numpy()))
        torques = torques_along(jacobian, torch.tensor([[-1.0, 0.0]], dtype=torch.float64), 300.0, 400.0)
        values = world.step(torques)[0]
        touched |= float(values[index("d")]) < 0.05
    moved = values[[index("bx"), index("by")]] - start[0, [index("bx"), index("by")]]
    assert touched and float(moved[0]) < -1.0, moved
    assert abs(float(moved[1])) < 0.1 * abs(float(moved[0])), moved


def test_serial_placement_and_trials_put_every_hand_where_the_arm_reaches():
    world = SerialArmWorld(64, WorldConfig(world="serial_arm", block_resets=True), seed=3)
    world.reset()
    hands = world.variables[:, [SERIAL_ARM.index("hx"), SERIAL_ARM.index("hy")]]
    assert bool(GEOMETRY.within_reach(hands).all())
    for regime in ("hard", "uniform"):
        trials = make_trials(100, regime, 100, TaskConfig(), GEOMETRY, SERIAL)
        assert bool(GEOMETRY.within_reach(trials.hand).all())
        stand = trials.block - 2.5 * torch.tensor([trials.goals[g].direction for g in trials.goal.tolist()])
        assert bool(GEOMETRY.within_reach(stand).all())  # the hand can get behind the block for its goal


def test_the_serial_task_env_passes_check_env_specs():
    from torchrl.envs.utils import check_env_specs

    from devlearn.task.envs import HitBlockEnv

    env = HitBlockEnv(3, SERIAL, TaskConfig())
    check_env_specs(env)
    assert env.observation_spec["observation"].shape == (3, 19 + 3)  # 21 variables less the two torques, the goal


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory):
    """4,000 timesteps of the default agent with env=serial_arm and nothing else changed."""
    from devlearn.train import run
    from tests.conftest import autonomous_config

    run_dir = tmp_path_factory.mktemp("serial_run")
    cfg = autonomous_config(
        run_dir,
        "env=serial_arm",
        "train.steps=4000",
        "train.checkpoint_every=4000",
        "eval.trials=4",
        agent="autonomous_2008",
    )
    run(cfg)
    return run_dir


def test_the_papers_agent_learns_the_serial_arms_motor_rules_with_env_serial_arm_alone(serial_run):
    """No change of code or conf beyond env=serial_arm: 4,000 steps give the paper's agent (no
    motor map) rules whose antecedent is a torque on a joint angle's change."""
    from devlearn.checkpoints import read_checkpoint
    from devlearn.inspect import load_knowledge

    checkpoint = serial_run / "checkpoints" / "step_0004000.pt"
    assert read_checkpoint(checkpoint)["agent"] == "autonomous_2008"
    abstraction, _ = load_knowledge(checkpoint)  # the world is the one whose variables it learned over
    assert tuple(abstraction.names) == SERIAL_ARM.names
    rules = [abstraction.describe_rule(r) for r in range(len(abstraction.rules))]
    assert any(": tau1 -> " in r and "=> q1' -> " in r for r in rules)
    assert any(": tau2 -> " in r and "=> q2' -> " in r for r in rules)


def test_the_serial_arm_rules_benchmark_sorts_a_runs_rules_by_what_they_link(serial_run):
    """benchmarks.serial_arm_rules, read from the run's checkpoint: its counts are those of the
    rules' own descriptions (a torque on a joint's turn, a torque on the hand's motion, a touch
    on the block's motion), its landmarks those of the quantity spaces, and a run of the
    arm/block world or a missing checkpoint is refused."""
    from benchmarks.serial_arm_rules import markdown, read_run
    from devlearn.inspect import load_knowledge

    row = read_run(serial_run)
    abstraction, _ = load_knowledge(serial_run / "checkpoints" / "step_0004000.pt")
    rules = [abstraction.describe_rule(r) for r in range(len(abstraction.rules))]
    effect = [text.split("=> ", 1)[1] for text in rules]
    cause = [text.split(" : ", 1)[1] for text in rules]
    torque = [c.startswith("tau") for c in cause]
    assert row["timestep"] == 4000 and row["rules"] == len(rules)
    assert row["torque_joint_rules"] == sum(t and e[:3] in ("q1'", "q2'") for t, e in zip(torque, effect)) >= 2
    hand = ("hx'", "hy'", "cx'", "cy'")
    assert row["torque_hand_rules"] == sum(t and e.startswith(hand) for t, e in zip(torque, effect))
    touches = sum(c.startswith("d -> 0 =>") and e.startswith(("bx'", "by'")) for c, e in zip(cause, effect))
    assert len(row["contact_rules"]) == touches
    assert row["best_torque_joint_rule"]["rule"] in rules
    spaces = abstraction.spaces
    assert row["landmarks"]["tau1"] == pytest.approx(spaces.values(SERIAL_ARM.index("tau1")))
    assert row["motors"] == "torques"  # the paper's agent: no motor map
    assert f"| {serial_run.name} | torques | {len(rules)} | {row['torque_joint_rules']} |" in markdown([row])
    with pytest.raises(SystemExit, match="no checkpoint at 2000"):
        read_run(serial_run, step=2000)


def test_the_serial_arm_rules_benchmark_refuses_a_run_of_another_world(tmp_path):
    from benchmarks.serial_arm_rules import read_run
    from devlearn.train import run
    from tests.conftest import autonomous_config

    run(autonomous_config(tmp_path, "train.steps=500", "train.checkpoint_every=500", "eval.trials=2"))
    with pytest.raises(SystemExit, match="not the serial arm"):
        read_run(tmp_path)


@pytest.mark.parametrize("regime", ["hard", "uniform"])
def test_the_scripted_controller_solves_the_serial_arms_trials(regime):
    """Inverse Jacobian to the point behind the block, then the strike: the task is solvable
    on the serial arm (50 trials of tuning seed 100)."""
    from baselines.scripted import ScriptedController
    from devlearn.learner import LearnerContext
    from devlearn.task.evaluator import evaluate

    task = TaskConfig()
    learner = ScriptedController(LearnerContext(GEOMETRY, task.goal_list(), 100, SERIAL_ARM))
    result = evaluate(learner, make_trials(100, regime, 50, task, GEOMETRY, SERIAL), SERIAL, task)
    assert result.success_rate >= 0.9


def test_the_jacobian_is_the_hand_motion_per_joint_turn():
    angles, step = np.array([[0.3, 1.2], [1.5, 0.4]]), 1e-6
    for joint in (0, 1):
        nudged = angles.copy()
        nudged[:, joint] += step
        slope = (ARM.forward(nudged) - ARM.forward(angles)) / step
        assert np.allclose(ARM.jacobian(angles)[:, :, joint], slope, atol=1e-4)


def test_one_point_is_asked_of_the_reach_as_a_batch_is():
    inside, outside = torch.tensor([0.0, 0.0]), torch.tensor([0.0, 40.0])
    assert bool(GEOMETRY.within_reach(inside)) and not bool(GEOMETRY.within_reach(outside))
    assert GEOMETRY.within_reach(torch.stack([inside, outside])).tolist() == [True, False]


def test_the_tile_coder_takes_its_inputs_for_the_world_it_is_in():
    """tile_sarsa's state_variables per world: the relation and the pose on the serial arm; "all"
    is every variable of the world; a world given no inputs is refused in one line."""
    from baselines.tile_coding import TileSarsa
    from devlearn.learner import LearnerContext

    task = TaskConfig()
    context = LearnerContext(GEOMETRY, task.goal_list(), 100, SERIAL_ARM)
    assert TileSarsa(context).state_variables == ["cx", "cy", "q1", "q2"]
    everything = TileSarsa(context, state_variables={"serial_arm": "all"})
    assert everything.state_variables == list(SERIAL_ARM.names)
    with pytest.raises(ValueError, match="tile_sarsa: inputs given for arm_block, not for world 'serial_arm'"):
        TileSarsa(context, state_variables={"arm_block": ["cx", "cy"]})


def test_rung_zero_on_the_serial_arm_writes_torque_rules_that_its_strokes_make_reliable():
    """benchmarks.ladder rung 0 in the serial arm's terms: each torque past 500 (where a joint's
    turn is seen) turns its own joint, in every pose (no context), and the strokes toward the
    block (both torques, through the inverse Jacobian) touch it, so the contact rules gather
    activations; 6,000 timesteps (measured: 0.97-0.99; 0.48-0.60 with the landmarks at the
    dead zone, 300, where a joint turns too slowly to be seen)."""
    from hydra import compose, initialize_config_dir

    from benchmarks.ladder import perfect_knowledge
    from devlearn import config as project_config
    from devlearn.config import CONF_DIR
    from devlearn.registry import make_learner

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=["agent=autonomous", "env=serial_arm", "seed=100"])
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    rules = perfect_knowledge(learner, 6_000, seed=100)
    model = learner.abstraction
    assert "<{} : tau1 -> (500, inf) => q1' -> (0, inf)>" in rules
    assert "<{} : tau2 -> (-inf, -500) => q2' -> (-inf, 0)>" in rules
    torque_rules = [r for r, text in enumerate(rules) if text.startswith("<{} : tau")]
    assert len(torque_rules) == 4
    assert all(float(model.rules.best_reliability[r]) >= 0.9 for r in torque_rules)
    contact = [r for r, text in enumerate(rules) if ": d -> 0 =>" in text]
    assert len(contact) == 4 and int(model.rules.activations[contact].sum()) > 0


def test_the_serial_task_gym_env_passes_gymnasiums_checks_with_the_joint_angles_bounded():
    import gymnasium
    from gymnasium.utils.env_checker import check_env

    import devlearn.gym_envs  # noqa: F401  (registers the ids)

    env = gymnasium.make("devlearn/HitBlock-v0", world_config=SERIAL).unwrapped
    check_env(env, skip_render_check=True)
    names = env.env.task.observation.names
    low, high = env.observation_space.low, env.observation_space.high
    q1, q2 = names.index("q1"), names.index("q2")
    assert (low[q1], high[q1]) == pytest.approx(ARM.shoulder_range) and (low[q2], high[q2]) == pytest.approx(
        ARM.elbow_range
    )
    assert high[names.index("hx")] == pytest.approx(ARM.upper_arm + ARM.forearm)  # anywhere the arm reaches


def test_the_hand_commanded_fixture_moves_the_hand_along_its_command_in_every_pose():
    """benchmarks.ladder's HandCommandedSerialArm: a command (800, 0) moves the hand along +x at
    the arm/block hand's speed ((800 - 300) / 70 units a second) wherever it starts, and the
    variables report the command, not the torques."""
    from benchmarks.ladder import HandCommandedSerialArm

    world = HandCommandedSerialArm(3, WorldConfig(world="serial_arm", block_resets=True), seed=1)
    starts = torch.tensor([[0.0, 0.0], [8.0, -8.0], [-9.0, 5.0]], dtype=torch.float64)
    world.reset(hand_xy=starts, block_xy=torch.tensor([[9.0, 9.0], [-9.0, 9.0], [9.0, 9.0]], dtype=torch.float64))
    hands = SERIAL_ARM.indices(["hx", "hy"])
    for _ in range(10):
        variables = world.step(torch.tensor([[800.0, 0.0]] * 3, dtype=torch.float64))
    moved = variables[:, hands] - starts
    assert torch.allclose(moved[:, 0], torch.full((3,), 10 * 0.05 * 500 / 70, dtype=torch.float64), atol=0.2)
    assert bool((moved[:, 1].abs() < 0.15).all())
    assert variables[:, SERIAL_ARM.indices(["tau1", "tau2"])].tolist() == [[800.0, 0.0]] * 3


def test_the_hand_commanded_arm_with_its_joints_unseen_reports_them_at_0_and_moves_as_the_seen_one():
    """joints_seen=False: the joints' angles and turns read 0 in every step, while the hand, the
    block and the relation move exactly as on the arm that shows its joints."""
    from benchmarks.ladder import HandCommandedSerialArm

    config = WorldConfig(world="serial_arm", block_resets=False)
    seen, unseen = HandCommandedSerialArm(3, config, seed=1), HandCommandedSerialArm(3, config, 1, joints_seen=False)
    seen.reset(), unseen.reset()
    joints = SERIAL_ARM.indices(["q1", "q2", "q1_dot", "q2_dot"])
    others = [i for i in range(len(SERIAL_ARM.names)) if i not in joints]
    commands = torch.tensor([[800.0, 0.0], [0.0, -800.0], [600.0, 600.0]], dtype=torch.float64)
    for _ in range(20):
        shown, hidden = seen.step(commands), unseen.step(commands)
        assert bool((hidden[:, joints] == 0).all()) and torch.equal(shown[:, others], hidden[:, others])
    assert bool((shown[:, SERIAL_ARM.indices(["q1_dot", "q2_dot"])] != 0).any())  # the seen joints did turn


def test_a_motor_map_learned_from_babbling_finds_the_arms_kinematics_and_joint_damping():
    """The motor map babbled on the serial arm (benchmarks.ladder.babbled_motor_map) against the
    planted truth, the asset's: its Jacobian at poses the babbling passed through is the arm's
    within a tenth (median), and the torque it gives a joint for a speed is the asset's (dry
    friction 300 + damping 1000 x rad/s) within a tenth; the hand-commanded arm driven through it
    moves the hand along its command."""
    from benchmarks.ladder import HandCommandedSerialArm, babbled_motor_map

    learned = babbled_motor_map(4000, seed=3)
    for gain, dead_zone in zip(learned.gains, learned.dead_zones):  # the torque that turns a joint 0.2-0.7 rad/s
        for speed in (0.2, 0.45, 0.7):
            assert dead_zone + gain * speed == pytest.approx(300.0 + 1000.0 * speed, rel=0.1), (gain, dead_zone)
    poses = learned.angles[torch.randperm(len(learned.angles), generator=torch.Generator().manual_seed(0))[:200]]
    truth = torch.from_numpy(ARM.jacobian(poses.numpy()))
    error = (learned.jacobian(poses) - truth).norm(dim=(1, 2)) / truth.norm(dim=(1, 2))
    assert float(error.median()) < 0.1, float(error.median())
    world = HandCommandedSerialArm(1, WorldConfig(world="serial_arm", block_resets=True), seed=1, motor_map=learned.map)
    start = torch.tensor([[0.0, 0.0]], dtype=torch.float64)
    world.reset(hand_xy=start, block_xy=torch.tensor([[9.0, 9.0]], dtype=torch.float64))
    for _ in range(10):
        variables = world.step(torch.tensor([[800.0, 0.0]], dtype=torch.float64))
    moved = variables[0, SERIAL_ARM.indices(["hx", "hy"])] - start[0]
    assert float(moved[0]) > 0.7 * 10 * 0.05 * 500 / 70 and abs(float(moved[1])) < 0.3 * float(moved[0])


def test_rung_2_through_a_motor_map_trains_and_is_scored_on_the_hand_commanded_arm(monkeypatch):
    """benchmarks.ladder --rung 2 --hand-commanded: the world named serial_arm becomes the
    hand-commanded arm for training and the evaluator alike; the flag is refused where it has no
    meaning."""
    from benchmarks import ladder
    from devlearn.world.declaration import DECLARED, world_named

    monkeypatch.setitem(DECLARED, "serial_arm", DECLARED["serial_arm"])  # restored after the test
    ladder.declare_hand_commanded(None)
    declared = world_named("serial_arm")
    assert isinstance(declared.training_world(WorldConfig(world="serial_arm"), 0), ladder.HandCommandedSerialArm)
    assert isinstance(declared.task_worlds(3, WorldConfig(world="serial_arm"), 0), ladder.HandCommandedSerialArm)
    for argv, message in [
        (["--rung", "1", "--hand-commanded", "env=serial_arm"], "--hand-commanded is for the serial arm"),
        (["--rung", "0", "--practice", "10", "--hand-commanded", "env=serial_arm"], "--hand-commanded is for"),
        (["--rung", "2", "--hand-commanded"], "--hand-commanded is for"),
        (["--rung", "0", "--learned-motor-map", "100", "env=serial_arm"], "is for --hand-commanded"),
        (["--rung", "0", "--practice", "0", "--hand-commanded", "--hand-box", "11", "env=serial_arm"], "--hand-box"),
        (
            ["--rung", "0", "--practice", "0", "--hand-commanded", "--joints-unseen", "env=serial_arm"],
            "--joints-unseen",
        ),
        (["--rung", "2", "--joints-unseen", "env=serial_arm"], "--joints-unseen"),
    ]:
        with pytest.raises(SystemExit, match=message):
            ladder.main(argv)


def test_the_hand_commanded_arm_with_a_hand_box_stops_at_its_wall_and_comes_back():
    from benchmarks.ladder import HandCommandedSerialArm

    world = HandCommandedSerialArm(1, WorldConfig(world="serial_arm", block_resets=True), seed=1, hand_box=6.0)
    world.reset(hand_xy=torch.tensor([[3.0, 0.0]], dtype=torch.float64), block_xy=torch.tensor([[-8.0, 8.0]]))
    hand = SERIAL_ARM.indices(["hx", "hy"])
    for _ in range(30):  # 10.7 units a second toward +x: 16 units in 1.5 s without the wall
        variables = world.step(torch.tensor([[1000.0, 0.0]], dtype=torch.float64))
    assert 6.0 <= float(variables[0, hand[0]]) < 7.0
    for _ in range(10):
        variables = world.step(torch.tensor([[-1000.0, 0.0]], dtype=torch.float64))
    assert float(variables[0, hand[0]]) < 3.0


def test_wrong_way_faces_name_the_face_each_wrong_way_trial_first_moved_the_block_from():
    """Planted paths: a right goal's hand rising under the block's bottom face, a left goal's
    pushing its left face, a success and a time-out (neither counted)."""
    from benchmarks.ladder import wrong_way_faces
    from devlearn.task.evaluator import EvaluationResult

    trials = make_trials(100, "hard", 4, TaskConfig(), GEOMETRY, SERIAL)
    names = [goal.name for goal in trials.goals]
    trials.goal[:] = torch.tensor([names.index("right"), names.index("left"), 0, 0])
    steps = 5
    path = torch.zeros(steps + 1, 4, 4, dtype=torch.float64)
    path[:, :, 2:] = torch.tensor([3.0, 4.0])  # every block at (3, 4) ...
    path[:, 0, :2] = torch.tensor([1.5, 2.0])  # trial 0: the hand under the bottom face, near its left corner
    path[:, 1, :2] = torch.tensor([1.0, 4.3])  # trial 1: the hand at the left face
    path[:, 2, :2] = torch.tensor([3.0, 6.0])
    path[:, 3, :2] = torch.tensor([9.0, 9.0])
    path[3:, 0, 2:] += torch.tensor([0.0, 0.02])  # ... until trial 0's moves up
    path[2:, 1, 2:] += torch.tensor([0.02, 0.0])  # and trial 1's right
    result = EvaluationResult(
        outcome=torch.tensor([-1, -1, 1, 0]),
        steps=torch.tensor([3, 2, 4, steps]),
        block_motion=torch.zeros(4, 2, dtype=torch.float64),
        trials=trials,
        path=path,
    )
    assert wrong_way_faces(result) == {"left goal, left face": 1, "right goal, bottom face": 1}


def test_the_ladders_trace_records_each_rl_action_where_its_trial_was(tmp_path):
    """benchmarks.ladder --trace on the serial arm's rung 0: every RL action of the last
    evaluation, its cell and real values those of the trial's path at that step."""
    from benchmarks import ladder

    trace_file = tmp_path / "trace.pt"
    argv = ["--rung", "0", "--seed", "100", "--agent", "autonomous", "--fill", "12000", "--practice", "0"]
    ladder.main([*argv, "--trace", str(trace_file), "env=serial_arm", "eval.trials=6"])
    trace = torch.load(trace_file, weights_only=False)
    assert trace["practice_steps"] == 0
    for regime in ("hard", "uniform"):
        run = trace[regime]
        assert len(run["goal"]) == len(run["outcome"]) == 6 and run["actions"]
        path = run["path"]  # [steps + 1, trials, (hx, hy, bx, by)]
        for action in run["actions"]:
            assert action["context"][:2] == ["cx", "cy"] and len(action["q"]) > 1
            hand, block = path[action["step"], action["world"], :2], path[action["step"], action["world"], 2:]
            assert action["values"][:2] == pytest.approx((hand - block).tolist(), abs=1e-9)
    with pytest.raises(SystemExit, match="rungs 0 and 1"):
        ladder.main(["--rung", "2", "--trace", str(trace_file)])


def test_babbling_contacts_count_what_the_worlds_hold():
    """benchmarks.babble_contacts: the arm/block hand never leaves its box (its walls), a touch
    is a step within 3 of the block too, every count is of steps babbled; --steps 0 refused."""
    from benchmarks.babble_contacts import babble_contacts, main

    for name in ("arm_block", "serial_arm"):
        row = babble_contacts(name, 600, seed=2)
        assert row["touching"] <= row["within_3"] <= row["steps"] == 600
        assert 0 <= row["hand_outside_box"] <= 600 and sum(row["block_resets"].values()) <= 600
        if name == "arm_block":
            assert row["hand_outside_box"] == 0
    with pytest.raises(SystemExit, match="--steps > 0"):
        main(["--steps", "0"])
