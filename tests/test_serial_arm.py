"""The serial arm's asset: its kinematics match the physics, its joints have the dead zone,
and the same torque moves the hand another way in another pose."""

import mujoco
import numpy as np
import pytest

from devlearn.world.serial_kinematics import SerialArm, load_model

MODEL = load_model()
ARM = SerialArm.from_model(MODEL)


def posed(angles, torques=(0.0, 0.0), seconds=0.0):
    data = mujoco.MjData(MODEL)
    data.qpos[:2] = angles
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
