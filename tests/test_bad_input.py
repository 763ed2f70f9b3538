"""Bad input is refused with one clear line: non-finite motor commands through every
environment, malformed goals and unknown goal names given to `devlearn.train` (exit 2, nothing
written), and checkpoints whose tensors fit no table of the agent."""

import copy
import subprocess
import sys

import numpy as np
import pytest
import torch

BAD_COMMANDS = [float("nan"), float("inf"), -float("inf")]


@pytest.mark.parametrize("bad", BAD_COMMANDS, ids=["nan", "inf", "-inf"])
def test_the_torchrl_envs_refuse_a_non_finite_motor_command(bad):
    from devlearn.task.config import TaskConfig
    from devlearn.task.envs import HitBlockEnv
    from devlearn.world.torchrl_env import ArmBlockEnv
    from devlearn.world.world import WorldConfig

    arm, task = ArmBlockEnv(2), HitBlockEnv(2, WorldConfig(), TaskConfig())
    for env, world in ((arm, arm.world), (task, task.task.world)):
        td = env.reset()
        before = world.variables.clone()
        td.set("action", torch.tensor([[bad, 0.0], [0.0, 0.0]], dtype=env.action_spec.dtype))
        with pytest.raises(ValueError, match="NaN or infinity") as refused:
            env.step(td)
        assert len(str(refused.value).splitlines()) == 1
        assert torch.equal(world.variables, before)  # nothing stepped, in any world


@pytest.mark.parametrize("bad", BAD_COMMANDS, ids=["nan", "inf", "-inf"])
def test_the_gymnasium_envs_refuse_a_non_finite_motor_command(bad):
    import gymnasium as gym

    for name in ("devlearn/ArmBlock-v0", "devlearn/HitBlock-v0"):
        env = gym.make(f"devlearn.gym_envs:{name}")
        env.reset(seed=0)
        action = np.array([bad, 0.0], dtype=env.action_space.dtype)
        with pytest.raises(ValueError, match="NaN or infinity") as refused:
            env.step(action)
        assert len(str(refused.value).splitlines()) == 1
        env.close()


@pytest.mark.parametrize(
    "override, said",
    [
        ("task.goal_names=[up]", "unknown goal 'up'"),
        ("task.goals.left.target=[bx_dot]", "target must be [variable, sign]"),
        ("task.goals.left.target=[bz_dot,-1]", "unknown variable 'bz_dot'"),
        ("task.goals.left.target=[bx_dot,2]", "sign must be -1 or 1"),
        ("+task.goals.up.wrong=[[bx_dot,1]]", "lacks target"),
    ],
    ids=["unknown-goal", "short-target", "unknown-variable", "bad-sign", "no-target"],
)
def test_train_refuses_a_malformed_or_unknown_goal_in_one_line_and_writes_nothing(tmp_path, override, said):
    run_dir = tmp_path / "run"
    done = subprocess.run(
        [sys.executable, "-m", "devlearn.train", "+experiment=smoke", f"train.run_dir={run_dir}", override],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and said in lines[0], done.stderr
    assert not run_dir.exists() and list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def agent_checkpoint(tmp_path_factory):
    """A default agent's checkpoint after 1,500 timesteps (rules, a contingency table, plans)."""
    from hydra import compose, initialize_config_dir

    from devlearn.config import CONF_DIR
    from devlearn.train import run

    run_dir = tmp_path_factory.mktemp("agent")
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(
            config_name="config",
            overrides=[
                f"train.run_dir={run_dir}",
                "train.steps=1500",
                "train.checkpoint_every=1500",
                "train.evaluate_at_start=false",
                "train.progress=false",
                "eval.trials=2",
                "wandb.mode=disabled",
            ],
        )
    run(cfg)
    return torch.load(run_dir / "checkpoints" / "step_0001500.pt", weights_only=True)


def _misshapen(payload, where: str):
    bad = copy.deepcopy(payload)
    abstraction = bad["learner"]["abstraction"]
    if where == "rules":
        abstraction["rules"]["values"] = abstraction["rules"]["values"][:, :, :5]
    elif where == "table":
        abstraction["table"]["pair_counts"] = abstraction["table"]["pair_counts"][:3]
    elif where == "spaces":
        abstraction["spaces"]["landmarks"] = abstraction["spaces"]["landmarks"][:, :4]
    return bad


@pytest.mark.parametrize("where", ["rules", "table", "spaces"])
def test_a_checkpoint_whose_tensors_have_the_wrong_shape_is_refused_in_one_line(agent_checkpoint, tmp_path, where):
    assert len(agent_checkpoint["learner"]["abstraction"]["rules"]["uid"]) > 0  # a checkpoint with rules
    path = tmp_path / "misshapen.pt"
    torch.save(_misshapen(agent_checkpoint, where), path)
    done = subprocess.run(
        [sys.executable, "-m", "devlearn.evaluate", "agent=autonomous", f"checkpoint={path}", "eval.trials=2"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "shape" in lines[0] and done.stdout == "", done.stderr


def test_a_misshapen_rl_problem_is_refused_by_name():
    from devlearn.control.rl_problem import RLProblem, RLSettings

    problem = RLProblem(0, [0, 1], [3, 3], [2, 3], [3, 3], RLSettings())
    problem.row(4)
    state = problem.state_dict()
    state["q"] = state["q"][:, :2]
    with pytest.raises(ValueError, match=r"RL problem's q has shape \[1, 2\], expected \[1, 9\]"):
        RLProblem.from_state(state, RLSettings())
