"""Trial replays (devlearn/replays.py): the recorded path is the trial the evaluator ran, a
GIF has one frame per step of the trial, and the hand is drawn where the path puts it."""

import json
import subprocess
import sys

import numpy as np
import pytest
import torch
from PIL import Image

from baselines.scripted import ScriptedController
from devlearn.replays import HAND, _View, trial_frames, write_replays
from devlearn.task import TaskConfig
from devlearn.task.evaluator import evaluate
from devlearn.task.trials import make_trials


@pytest.fixture(scope="module")
def recorded(geometry, goals):
    from devlearn.learner import LearnerContext
    from devlearn.world.world import WorldConfig

    task = TaskConfig()
    trials = make_trials(3, "hard", 6, task, geometry, WorldConfig())
    result = evaluate(ScriptedController(LearnerContext(geometry, goals, 0)), trials, WorldConfig(), record=True)
    return trials, result


def test_the_recorded_path_starts_where_the_trial_does_and_ends_at_its_outcome(recorded):
    trials, result = recorded
    for trial in range(len(trials)):
        path = result.trial_path(trial)
        assert len(path) == int(result.steps[trial]) + 1  # the start, then one row per step
        assert torch.allclose(path[0, :2], trials.hand[trial]) and torch.allclose(path[0, 2:], trials.block[trial])
        # the block moved as the evaluator measured it
        assert torch.allclose(path[-1, 2:] - path[0, 2:], result.block_motion[trial])
    # the scripted controller succeeds, so each trial's block ends moved its goal's way
    assert (result.outcome == 1).all()
    for trial in range(len(trials)):
        direction = torch.tensor(trials.goals[int(trials.goal[trial])].direction, dtype=torch.float64)
        assert float((result.block_motion[trial] * direction).sum()) > 0


def test_an_evaluation_that_recorded_nothing_says_so(geometry, goals, recorded):
    trials, _ = recorded
    from devlearn.learner import LearnerContext
    from devlearn.world.world import WorldConfig

    plain = evaluate(ScriptedController(LearnerContext(geometry, goals, 0)), trials, WorldConfig())
    with pytest.raises(ValueError, match="record=True"):
        plain.trial_path(0)


def test_a_replay_has_one_frame_per_step_and_draws_the_hand_where_it_was(recorded, geometry, tmp_path):
    trials, result = recorded
    written = write_replays(result, geometry, tmp_path, trials=2, grid=4)
    assert [p.name for p in written] == ["trial_000_hard.gif", "trial_001_hard.gif", "trials_hard.png"]
    for trial in range(2):
        with Image.open(written[trial]) as gif:
            assert gif.n_frames == int(result.steps[trial]) + 1
    frames = trial_frames(result, 0, geometry, size=200)
    view = _View(geometry, 200)
    path = result.trial_path(0)
    for row in (0, len(path) // 2, len(path) - 1):
        pixels = np.asarray(frames[row])
        ys, xs = np.nonzero((pixels == HAND).all(axis=2))
        # the hand's outline is centred where the path puts the hand in this frame
        centre = view(*path[row, :2].tolist())
        assert abs((xs.min() + xs.max()) / 2 - centre[0]) <= 1.5 and abs((ys.min() + ys.max()) / 2 - centre[1]) <= 1.5


def test_the_cli_writes_replays_when_asked(tmp_path):
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "devlearn.evaluate",
            "agent=random",
            "eval.regime=uniform",
            "eval.trials=3",
            "eval.replay_grid=3",
            "eval.replay_trials=1",
            "--replay",
            str(tmp_path / "replays"),
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout.strip().splitlines()[-1])
    assert sorted(p.rsplit("/", 1)[1] for p in record["replays"]) == ["trial_000_uniform.gif", "trials_uniform.png"]
    with Image.open(tmp_path / "replays" / "trial_000_uniform.gif") as gif:
        assert gif.n_frames >= 2


def test_the_babbling_benchmarks_knowledge_is_evaluated_and_replayed_as_the_agent_would(babbled_knowledge, tmp_path):
    """benchmarks.abstraction --out writes the abstraction alone; devlearn.evaluate loads it into
    the autonomous agent (its RL problems posed afresh) and draws its trials."""
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "devlearn.evaluate",
            "agent=autonomous_2008",
            f"checkpoint={babbled_knowledge}",
            "eval.trials=3",
            "eval.replay_trials=1",
            "eval.replay_grid=3",
            f"--replay={tmp_path / 'replays'}",
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout.strip().splitlines()[-1])
    with Image.open(tmp_path / "replays" / "trial_000_uniform.gif") as gif:
        first_trial_steps = gif.n_frames - 1
    assert record["trials"] == 3 and 1 <= first_trial_steps <= 300
    # the knowledge evaluated is the checkpoint's, not an empty agent's
    saved = torch.load(babbled_knowledge, weights_only=True)["learner"]["abstraction"]["rules"]["e1"]
    assert record["knowledge"]["rules"] == len(saved) > 0
