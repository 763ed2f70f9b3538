"""The shared evaluator: goal filters, paired trial sets, outcomes, and the two reference
controllers (scripted solves the tasks, random does not)."""

import json
import subprocess
import sys

import pytest
import torch

from baselines.scripted import RandomMotors, ScriptedController
from devlearn.learner import Learner
from devlearn.task import TaskConfig, block_outcomes, goal_events
from devlearn.task.evaluator import evaluate
from devlearn.task.trials import easy, make_trials, possible
from devlearn.world import perception
from devlearn.world.arm_block import ARM_BLOCK
from tests.conftest import xy

LEFT, RIGHT, FORWARD = 0, 1, 2


def trials(seed, regime, n, goals, geometry, world_config):
    task = TaskConfig(goals={g.name: {"target": list(g.target), "wrong": [list(w) for w in g.wrong]} for g in goals})
    return make_trials(seed, regime, n, task, geometry, world_config)


def test_far_left_block_has_no_right_goal(goals, geometry):
    block = xy((geometry.reach_low[0] + 1.0, 0.0))  # hand cannot get to its left side
    allowed = possible(goals, xy((5.0, 0.0)), block, geometry, 0.5)[0]
    assert not allowed[RIGHT] and allowed[LEFT] and allowed[FORWARD]
    far_front = xy((0.0, geometry.reach_low[1] + 1.0))
    assert not possible(goals, xy((5.0, 5.0)), far_front, geometry, 0.5)[0, FORWARD]


def test_hand_right_of_and_level_with_block_makes_left_easy(goals, geometry):
    block = xy((0.0, 0.0))
    right_level = xy((5.0, 0.5))
    assert easy(goals, right_level, block, geometry)[0].tolist() == [True, False, False]
    left_of_block = xy((-5.0, 0.0))
    assert easy(goals, left_of_block, block, geometry)[0].tolist() == [False, True, False]
    below = xy((0.0, -5.0))
    assert easy(goals, below, block, geometry)[0].tolist() == [False, False, True]
    above = xy((0.0, 5.0))
    assert not easy(goals, above, block, geometry)[0].any()


@pytest.mark.parametrize("regime", ["uniform", "hard"])
def test_trials_respect_their_regime(regime, goals, geometry, world_config):
    t = trials(3, regime, 300, goals, geometry, world_config)
    rows = torch.arange(len(t))
    assert possible(goals, t.hand, t.block, geometry, 0.5)[rows, t.goal].all()
    if regime == "hard":
        assert not easy(goals, t.hand, t.block, geometry)[rows, t.goal].any()
    else:
        assert easy(goals, t.hand, t.block, geometry)[rows, t.goal].any()  # uniform keeps easy ones
    assert set(t.goal.tolist()) == {0, 1, 2}


def test_trial_sets_are_a_function_of_seed_regime_and_n(goals, geometry, world_config):
    a = trials(1, "hard", 100, goals, geometry, world_config)
    b = trials(1, "hard", 100, goals, geometry, world_config)
    assert torch.equal(a.block, b.block) and torch.equal(a.hand, b.hand) and torch.equal(a.goal, b.goal)
    prefix = trials(1, "hard", 40, goals, geometry, world_config)
    assert torch.equal(prefix.block, a.block[:40])
    assert not torch.equal(trials(2, "hard", 100, goals, geometry, world_config).block, a.block)
    assert not torch.equal(trials(1, "uniform", 100, goals, geometry, world_config).block, a.block)
    with pytest.raises(ValueError, match="positive"):
        trials(1, "hard", 0, goals, geometry, world_config)
    with pytest.raises(ValueError, match="unknown regime"):
        trials(1, "easy", 10, goals, geometry, world_config)


def test_block_outcomes_target_wrong_and_ties(goals):
    v = torch.zeros(4, perception.N_VARIABLES, dtype=torch.float64)
    bx_dot, by_dot = perception.index("bx_dot"), perception.index("by_dot")
    v[0, bx_dot] = -0.5  # left, goal left: success
    v[1, bx_dot] = -0.5  # left, goal right: wrong
    v[2, bx_dot], v[2, by_dot] = -0.3, 0.4  # both fire, forward larger: goal left fails
    v[3, bx_dot] = -0.01  # below the threshold: nothing yet
    outcome = block_outcomes(v, torch.tensor([LEFT, RIGHT, LEFT, LEFT]), goal_events(goals, ARM_BLOCK), threshold=0.02)
    assert outcome.tolist() == [1, -1, -1, 0]


class StandStill(Learner):
    name = "still"

    def act(self, variables, goals, explore=False):
        return torch.zeros(len(variables), 2, dtype=torch.float64)


def test_no_success_without_the_block_moving(context, goals, geometry, world_config):
    t = trials(0, "uniform", 20, goals, geometry, world_config)
    result = evaluate(StandStill(context), t, world_config, TaskConfig(steps=50))
    assert result.successes == 0 and (result.outcome == 0).all()


@pytest.mark.parametrize("regime,floor", [("uniform", 0.95), ("hard", 0.90)])
def test_scripted_solves_the_task_and_random_does_not(regime, floor, context, goals, geometry, world_config):
    t = trials(0, regime, 100, goals, geometry, world_config)
    scripted = evaluate(ScriptedController(context), t, world_config)
    assert scripted.success_rate >= floor
    # Every success moved the block in its goal's direction.
    direction = torch.tensor([g.direction for g in goals], dtype=torch.float64)[t.goal]
    wins = scripted.outcome == 1
    assert ((scripted.block_motion[wins] * direction[wins]).sum(dim=1) > 0).all()
    random = evaluate(RandomMotors(context), t, world_config)
    assert random.success_rate < scripted.success_rate - 0.5


def test_same_seed_same_results(context, goals, geometry, world_config):
    t = trials(4, "uniform", 30, goals, geometry, world_config)
    first = evaluate(RandomMotors(context), t, world_config)
    second = evaluate(RandomMotors(context), t, world_config)
    assert torch.equal(first.outcome, second.outcome) and torch.equal(first.steps, second.steps)


def run_cli(*arguments):
    return subprocess.run([sys.executable, "-m", "devlearn.evaluate", *arguments], capture_output=True, text=True)


def test_cli_prints_one_json_line():
    done = run_cli("agent=scripted", "eval.regime=hard", "eval.trials=10", "seed=0")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert len(lines) == 1
    record = json.loads(lines[0])
    assert record["agent"] == "scripted" and record["regime"] == "hard" and record["trials"] == 10
    assert record["success_rate"] == record["successes"] / 10


@pytest.mark.parametrize(
    "arguments,message",
    [
        (["agent=nobody"], "unknown agent 'nobody'"),
        (["eval.trials=0"], "positive"),
        (["task.goal_names=[up]"], "unknown goal 'up'"),
        (["eval.regime=easy"], "unknown regime"),
    ],
)
def test_cli_bad_input_gives_one_clear_line(arguments, message):
    done = run_cli(*arguments)
    assert done.returncode == 2
    assert done.stdout == "" and len(done.stderr.strip().splitlines()) == 1 and message in done.stderr
