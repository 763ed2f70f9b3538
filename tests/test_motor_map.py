"""The agent's motor map (devlearn/model/motor_map.py, agent.motor_map): fitted to babbled steps
it finds a planted Jacobian and joint damping; through it the serial arm's hand moves along the
agent's command and the joints are hidden from the rules; a run with it learns rules from the
effector's commands and resumes as it runs."""

import json
import math

import pytest
import torch

from devlearn.checkpoints import read_checkpoint
from devlearn.model.motor_map import (
    EffectorCommands,
    LearnedMotorMap,
    MotorMapSettings,
    TorqueBabble,
    babbled_row,
)
from devlearn.train import run
from devlearn.world.serial_arm import SERIAL_ARM, SerialArmWorld
from devlearn.world.world import WorldConfig
from tests.conftest import autonomous_config

DT = 0.05


def planted_jacobian(angles: torch.Tensor) -> torch.Tensor:
    """A two-link arm's with links of 10: d(x, y) / d(q1, q2), turning with the pose."""
    q1, q12 = angles[:, 0], angles[:, 0] + angles[:, 1]
    return torch.stack(
        [
            torch.stack([-10 * torch.sin(q1) - 10 * torch.sin(q12), -10 * torch.sin(q12)], dim=1),
            torch.stack([10 * torch.cos(q1) + 10 * torch.cos(q12), 10 * torch.cos(q12)], dim=1),
        ],
        dim=1,
    )


def test_a_map_fitted_to_babbled_rows_finds_the_planted_jacobian_and_torque_per_speed():
    generator = torch.Generator().manual_seed(0)
    n = 6000
    angles = torch.stack([torch.rand(n, generator=generator) * 2.0, 0.3 + torch.rand(n, generator=generator) * 2.0], 1)
    angles = angles.to(torch.float64)
    speeds = (torch.rand(n, 2, generator=generator, dtype=torch.float64) - 0.5) * 1.6  # rad/s
    turns = speeds * DT
    moves = (planted_jacobian(angles) @ turns[:, :, None])[:, :, 0]
    torques = torch.sign(speeds) * (300.0 + 1000.0 * speeds.abs())  # dry friction 300, damping 1000
    held = torch.full((n, 2), 5.0, dtype=torch.float64)
    learned = LearnedMotorMap(torch.cat([angles, turns, moves, torques, held], dim=1), DT)
    assert learned.map.gain == pytest.approx(1000.0, rel=0.01) and learned.map.dead_zone == pytest.approx(300, abs=3)
    poses = torch.tensor([[0.5, 1.0], [1.5, 0.6], [0.2, 2.0]], dtype=torch.float64)
    error = (learned.jacobian(poses) - planted_jacobian(poses)).norm(dim=(1, 2)) / planted_jacobian(poses).norm(
        dim=(1, 2)
    )
    assert float(error.max()) < 0.05, error


def serial_commands(steps: int = 3000, workspace: bool = True):
    """EffectorCommands fitted to `steps` babbled steps on the serial arm, as the agent's stage
    fits it; and the world."""
    world = SerialArmWorld(1, WorldConfig(world="serial_arm", block_resets=True), seed=2)
    commands = EffectorCommands(SERIAL_ARM, world.geometry, MotorMapSettings(babble_steps=steps, workspace=workspace))
    babble, generator = TorqueBabble(world.geometry.motor_low, world.geometry.motor_high, 2), torch.Generator()
    generator.manual_seed(3)
    variables, rows, targets = world.reset()[0], [], torch.zeros(2, dtype=torch.float64)
    for _ in range(steps):
        torques, held = babble.next(generator)
        after = world.step(torques[None])[0]
        if not bool(world.resets[0]):
            rows.append(babbled_row(variables, after, torques, held, commands.joints, commands.effector))
            targets = torch.maximum(targets, after[commands.targets].abs())
        variables = after
    commands.fit(torch.stack(rows), targets, DT)
    return commands, world


def test_through_the_map_the_serial_arms_hand_moves_along_the_command_and_the_joints_are_hidden():
    commands, _ = serial_commands()
    world = SerialArmWorld(3, WorldConfig(world="serial_arm", block_resets=False), seed=1)
    starts = torch.tensor([[0.0, 0.0], [6.0, -6.0], [-6.0, 4.0]], dtype=torch.float64)
    variables = world.reset(hand_xy=starts, block_xy=torch.tensor([[9.0, 9.0], [-9.0, 9.0], [9.0, 9.0]]))
    command = torch.tensor([[800.0, 0.0]] * 3, dtype=torch.float64)
    for _ in range(10):
        variables = world.step(commands.torques(command, variables))
    moved = variables[:, SERIAL_ARM.indices(["hx", "hy"])] - starts
    expected = 10 * DT * (800 - 300) / 70  # the arm/block hand's speed for that command
    assert bool(((moved[:, 0] - expected).abs() < 0.25 * expected).all()), moved
    assert bool((moved[:, 1].abs() < 0.25 * moved[:, 0]).all()), moved
    seen = commands.seen(variables, command)
    hidden = SERIAL_ARM.indices(["q1", "q2", "q1_dot", "q2_dot"])
    assert bool((seen[:, hidden] == 0).all()) and bool((variables[:, hidden] != 0).any())
    assert seen[:, SERIAL_ARM.indices(["tau1", "tau2"])].tolist() == command.tolist()
    others = [i for i in range(len(SERIAL_ARM.names)) if i not in hidden + SERIAL_ARM.indices(["tau1", "tau2"])]
    assert torch.equal(seen[:, others], variables[:, others])


def test_the_workspace_stops_the_hand_where_the_block_was_seen_and_lets_it_come_back():
    commands, _ = serial_commands()
    edge = float(commands.workspace[0])
    assert 9.0 < edge < 13.0  # the blocks lie on the tray (half-width 12), the hand half 1 beyond
    world = SerialArmWorld(1, WorldConfig(world="serial_arm", block_resets=False), seed=1)
    variables = world.reset(hand_xy=torch.tensor([[edge - 4.0, 0.0]]), block_xy=torch.tensor([[-8.0, 8.0]]))
    for _ in range(40):  # 10 units a second outward: far past the edge without the workspace
        variables = world.step(commands.torques(torch.tensor([[1000.0, 0.0]], dtype=torch.float64), variables))
    hx = SERIAL_ARM.index("hx")
    assert edge <= float(variables[0, hx]) < edge + 1.0
    for _ in range(10):
        variables = world.step(commands.torques(torch.tensor([[-1000.0, 0.0]], dtype=torch.float64), variables))
    assert float(variables[0, hx]) < edge - 2.0


def test_a_run_with_the_motor_map_learns_from_the_effectors_commands_and_resumes_as_it_runs(tmp_path):
    """agent.motor_map.babble_steps=1500 on the serial arm: no rule before the stage ends (its
    steps are the map's alone), none naming a joint after it, and torque -> hand rules with no
    context, as on the arm/block world; a run stopped inside the stage and resumed ends with the
    same knowledge and curve."""
    overrides = ("env=serial_arm", "agent.motor_map.babble_steps=1500", "eval.trials=6", "train.checkpoint_every=1000")
    run(autonomous_config(tmp_path / "whole", *overrides, "train.steps=4000", agent="autonomous"))
    run(
        autonomous_config(tmp_path / "parted", *overrides, "train.steps=1000", agent="autonomous")
    )  # stopped in the stage
    run(autonomous_config(tmp_path / "parted", *overrides, "train.steps=4000", agent="autonomous"))
    streams = [(tmp_path / name / "knowledge.jsonl").read_text() for name in ("whole", "parted")]
    assert streams[0] == streams[1]
    assert (tmp_path / "whole" / "curve.csv").read_text() == (tmp_path / "parted" / "curve.csv").read_text()
    records = [json.loads(line) for line in streams[0].splitlines()]
    assert [r["timestep"] for r in records] == [0, 1000, 2000, 3000, 4000]
    assert records[1]["rules"] == 0  # 1,000 steps into the 1,500 of the stage
    rules = list(records[-1]["activations_per_rule"])
    assert rules and not [r for r in rules if any(name in r for name in ("q1", "q2"))]
    assert (
        "<{} : tau1 -> (0, inf) => hx' -> (0, inf)>" in rules or "<{} : tau1 -> (-inf, 0) => hx' -> (-inf, 0)>" in rules
    )
    saved = read_checkpoint(tmp_path / "whole" / "checkpoints" / "step_0004000.pt")["learner"]["motor_map"]
    assert len(saved["rows"]) <= 1500 and math.isclose(saved["timestep"], DT)
    from benchmarks.serial_arm_rules import read_run

    assert read_run(tmp_path / "whole")["motors"] == "hand motion (map)"
    from devlearn.timeline import load_run

    _, history, _ = load_run(tmp_path / "whole")  # on the run's timesteps: all after the stage
    assert history and 1500 <= min(e["timestep"] for e in history) <= max(e["timestep"] for e in history) <= 4000


def test_a_motor_map_is_refused_where_it_has_nothing_to_map_and_with_bad_settings():
    from devlearn.world.arm_block import ARM_BLOCK

    with pytest.raises(ValueError, match="declares no joints"):
        EffectorCommands(ARM_BLOCK, ARM_BLOCK.geometry(), MotorMapSettings(babble_steps=100))
    for bad in ({"babble_steps": -1}, {"babble_steps": 10}, {"neighbours": 2}, {"hand_damping": 0.0}):
        with pytest.raises(ValueError):
            MotorMapSettings(**bad)


def test_the_default_agent_babbles_a_map_on_the_serial_arm_alone():
    """agent.motor_map.babble_steps per world: the default agent maps the serial arm's joints
    (20,000 steps) and acts by the arm/block world's own motors; a world the mapping does not
    name is refused, one number is every world's."""
    from devlearn import config as project_config
    from devlearn.registry import make_learner

    def learner(*overrides):
        cfg = autonomous_config("unused", *overrides, agent="autonomous")
        return make_learner(cfg.agent, project_config.learner_context(cfg))

    assert learner("env=serial_arm").effector_commands.settings.babble_steps == 20000
    assert learner("env=arm_block").effector_commands is None
    assert learner("env=serial_arm", "agent.motor_map.babble_steps.serial_arm=0").effector_commands is None
    assert learner("env=serial_arm", "agent.motor_map.babble_steps=500").effector_commands.settings.babble_steps == 500
    settings = MotorMapSettings(babble_steps={"serial_arm": 100})
    assert settings.for_world("serial_arm").babble_steps == 100
    with pytest.raises(ValueError, match="not for world 'arm_block'"):
        settings.for_world("arm_block")
    with pytest.raises(ValueError):
        MotorMapSettings(babble_steps={"serial_arm": 10})
