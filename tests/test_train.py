"""The shared training loop: checkpoints, curve, resume after a stop, and clear errors."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir

from devlearn.checkpoints import read_checkpoint, save_checkpoint
from devlearn.config import CONF_DIR
from devlearn.results import read_curve, read_wandb_history
from devlearn.train import run
from tests.conftest import autonomous_config

TINY = [
    "agent=tile_sarsa",
    "agent.training_worlds=4",
    "eval.trials=10",
    "train.checkpoint_every=400",
    "train.progress=false",
    "wandb.mode=disabled",
]


def config(run_dir, *overrides):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=[*TINY, f"train.run_dir={run_dir}", *overrides])


def test_training_writes_checkpoints_curve_and_summary(tmp_path):
    summary = run(config(tmp_path, "train.steps=800"))
    curve = read_curve(tmp_path / "curve.csv")
    assert [(r["timestep"], r["regime"]) for r in curve] == [
        (t, regime) for t in (0, 400, 800) for regime in ("hard", "uniform")
    ]
    assert all(r["trials"] == 10 for r in curve)
    assert (tmp_path / "checkpoints" / "step_0000800.pt").exists()
    assert json.loads((tmp_path / "summary.json").read_text())["steps"] == 800
    assert summary["figure"] and (tmp_path / "curve.png").exists()
    assert json.loads((tmp_path / "provenance.json").read_text())["packages"]["torch"]


def test_a_stopped_run_resumes_and_ends_like_an_uninterrupted_one(tmp_path):
    whole = tmp_path / "whole"
    run(config(whole, "train.steps=1200"))
    parted = tmp_path / "parted"
    run(config(parted, "train.steps=400"))  # stopped after its first checkpoint
    run(config(parted, "train.steps=1200"))  # restarted: resumes from step 400
    a = read_checkpoint(whole / "checkpoints" / "step_0001200.pt")
    b = read_checkpoint(parted / "checkpoints" / "step_0001200.pt")
    assert torch.equal(a["learner"]["weights"], b["learner"]["weights"])
    assert read_curve(whole / "curve.csv") == read_curve(parted / "curve.csv")


def test_a_run_keeping_its_last_checkpoints_resumes_and_ends_like_one_keeping_all(tmp_path):
    whole = tmp_path / "whole"
    run(config(whole, "train.steps=1200"))
    lean = tmp_path / "lean"
    run(config(lean, "train.steps=800", "train.keep_checkpoints=2"))
    assert sorted(p.name for p in (lean / "checkpoints").glob("step_*.pt")) == ["step_0000400.pt", "step_0000800.pt"]
    run(config(lean, "train.steps=1200", "train.keep_checkpoints=1"))  # resumes from step 800
    assert [p.name for p in (lean / "checkpoints").glob("step_*.pt")] == ["step_0001200.pt"]
    a = read_checkpoint(whole / "checkpoints" / "step_0001200.pt")
    b = read_checkpoint(lean / "checkpoints" / "step_0001200.pt")
    assert torch.equal(a["learner"]["weights"], b["learner"]["weights"])
    assert read_curve(whole / "curve.csv") == read_curve(lean / "curve.csv")
    assert (whole / "knowledge.jsonl").read_text() == (lean / "knowledge.jsonl").read_text()


def test_same_seed_same_curve_other_seed_other_weights(tmp_path):
    run(config(tmp_path / "a", "train.steps=400", "train.evaluate_at_start=false"))
    run(config(tmp_path / "b", "train.steps=400", "train.evaluate_at_start=false"))
    run(config(tmp_path / "c", "train.steps=400", "train.evaluate_at_start=false", "seed=1"))
    weights = [read_checkpoint(tmp_path / x / "checkpoints" / "step_0000400.pt")["learner"]["weights"] for x in "abc"]
    assert torch.equal(weights[0], weights[1]) and not torch.equal(weights[0], weights[2])


def cli(module, *arguments):
    return subprocess.run([sys.executable, "-m", module, *arguments], capture_output=True, text=True)


@pytest.mark.slow
def test_bad_input_gives_one_clear_line(tmp_path, context):
    from baselines.scripted import ScriptedController

    checks = [
        (cli("devlearn.train", "agent=nobody"), "unknown agent 'nobody'"),
        (cli("devlearn.train", "train.steps=-5", f"train.run_dir={tmp_path}/neg"), "train.steps must be positive"),
        (cli("devlearn.train", "agent=scripted", f"train.run_dir={tmp_path}/s"), "does not learn"),
        (
            cli("devlearn.train", "train.keep_checkpoints=0", f"train.run_dir={tmp_path}/k"),
            "train.keep_checkpoints must be null",
        ),
        (cli("devlearn.train", "train.stepz=5"), "Could not override 'train.stepz'"),
        (
            cli("devlearn.train", "agent=autonomous", "agent.rl.epsilon_typo=0.1", f"train.run_dir={tmp_path}/a"),
            "epsilon_typo",
        ),
    ]
    other = tmp_path / "scripted.pt"
    save_checkpoint(other, ScriptedController(context))
    checks.append((cli("devlearn.evaluate", "agent=tile_sarsa", f"checkpoint={other}"), "holds a 'scripted' learner"))
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"\x00not a checkpoint")
    checks.append((cli("devlearn.evaluate", "agent=tile_sarsa", f"checkpoint={corrupt}"), "corrupt"))
    checks.append((cli("devlearn.evaluate", "agent=tile_sarsa", f"checkpoint={tmp_path}/missing.pt"), "no checkpoint"))
    for done, message in checks:
        assert done.returncode == 2, done.stderr
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and message in lines[0], done.stderr


class _ShellCommand:
    """A pickled callable: unpickling it runs `touch marker` (what a crafted checkpoint could do)."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        import os

        return (os.system, (f"touch {self.marker}",))


def test_a_crafted_checkpoint_is_refused_without_running_its_payload(tmp_path):
    marker = tmp_path / "payload_ran"
    crafted = tmp_path / "crafted.pt"
    torch.save(
        {
            "format": "devlearn-checkpoint",
            "version": 2,
            "agent": "tile_sarsa",
            "learner": {"weights": _ShellCommand(marker)},
            "extra": {},
        },
        crafted,
    )
    done = cli("devlearn.evaluate", "agent=tile_sarsa", f"checkpoint={crafted}")
    assert not marker.exists(), "loading the checkpoint ran its payload"
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "refused" in lines[0] and "nothing in it was run" in lines[0], done.stderr
    with pytest.raises(ValueError, match="refused"):
        read_checkpoint(crafted)
    assert not marker.exists()


def test_evaluate_reads_a_trained_checkpoint(tmp_path):
    """devlearn.evaluate of a checkpoint repeats the training curve's evaluation at it, which
    differs from the untrained learner's on these trials (so the checkpoint was read)."""
    from devlearn import evaluate as evaluate_cli

    run(config(tmp_path, "train.steps=4000", "train.checkpoint_every=4000", "train.evaluate_at_start=false"))
    done = cli(
        "devlearn.evaluate",
        "agent=tile_sarsa",
        f"checkpoint={tmp_path}/checkpoints/step_0004000.pt",
        "eval.regime=hard",
        "eval.trials=10",
    )
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    assert record["agent"] == "tile_sarsa" and record["trials"] == 10 and record["regime"] == "hard"
    recorded = [r for r in read_curve(tmp_path / "curve.csv") if r["timestep"] == 4000 and r["regime"] == "hard"]
    assert record["successes"] == recorded[0]["successes"]
    untrained = evaluate_cli.run(config(tmp_path, "eval.regime=hard", "eval.trials=10"))
    summary = ("successes", "wrong_direction", "timeouts", "per_goal")
    assert [record[k] for k in summary] != [untrained[k] for k in summary]


@pytest.mark.parametrize(
    "agent,steps",
    [(["agent=tile_sarsa", "agent.training_worlds=4"], 400), (["agent=autonomous"], 2000)],
    ids=["tile_sarsa", "autonomous"],
)
def test_a_checkpoint_evaluated_later_repeats_its_curve(tmp_path, agent, steps):
    """An evaluation's randomness (ties, motor values inside a qualitative action) restarts
    with every set of trials: evaluating a saved checkpoint again gives every trial the same
    motor commands as the evaluation the training loop ran, and training never sees it."""
    from devlearn import config as project_config
    from devlearn.checkpoints import load_learner_state
    from devlearn.registry import make_learner
    from devlearn.task.evaluator import evaluate

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(
            config_name="config",
            overrides=[
                *agent,
                *TINY[2:],
                f"train.run_dir={tmp_path}",
                f"train.steps={steps}",
                f"train.checkpoint_every={steps}",
            ],
        )
    run(cfg)
    trials, world_config = project_config.trials(cfg, "uniform"), project_config.world_config(cfg)
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    load_learner_state(learner, tmp_path / "checkpoints" / f"step_{steps:07d}.pt")
    first = evaluate(learner, trials, world_config, project_config.task(cfg))
    again = evaluate(learner, trials, world_config, project_config.task(cfg))
    assert torch.equal(first.block_motion, again.block_motion) and torch.equal(first.steps, again.steps)
    assert first.block_motion.abs().sum() > 0  # the learner moved the block: the comparison has teeth
    recorded = [r for r in read_curve(tmp_path / "curve.csv") if r["timestep"] == steps and r["regime"] == "uniform"]
    assert recorded[0]["successes"] == first.successes


def test_wandb_logs_offline_by_default_and_the_curve_reads_back(tmp_path):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[*TINY[:-1], f"train.run_dir={tmp_path}", "train.steps=800"])
    assert cfg.wandb.mode == "offline"
    run(cfg)
    runs = list((tmp_path / "wandb").glob("offline-run-*"))
    assert len(runs) == 1
    history = read_wandb_history(runs[0] / f"run-{runs[0].name.split('-')[-1]}.wandb")
    curve = read_curve(tmp_path / "curve.csv")
    logged = {
        (row["_step"], regime): row[f"{regime}/success_rate"] for row in history for regime in ("hard", "uniform")
    }
    assert logged == {(r["timestep"], r["regime"]): r["success_rate"] for r in curve}
    assert len(history) == 3 and all("train/episodes" in row for row in history[1:])


def test_wandb_logs_pictures_of_the_knowledge_and_a_replayed_trial_at_each_checkpoint(tmp_path):
    from PIL import Image

    cfg = autonomous_config(
        tmp_path,
        "eval.trials=6",
        "train.steps=8000",
        "train.checkpoint_every=4000",
        "wandb.media_rules=2",
        wandb="offline",
    )
    run(cfg)
    runs = list((tmp_path / "wandb").glob("offline-run-*"))
    history = read_wandb_history(runs[0] / f"run-{runs[0].name.split('-')[-1]}.wandb")
    assert [row["_step"] for row in history] == [0, 4000, 8000]
    # one replay per checkpoint, of the first regime (hard), kept under media/ as logged
    assert all(row["hard/replay/_type"] == "video-file" and "uniform/replay/_type" not in row for row in history)
    for row in history:
        with Image.open(tmp_path / "media" / f"step_{row['_step']:07d}" / "replay_hard.gif") as gif:
            assert 2 <= gif.n_frames <= 301  # the start, then one frame per step of the trial
    # the rules learned by 8,000 steps are drawn, at most media_rules of them (and their plans)
    drawn = history[-1]["knowledge/pictures/captions"]
    assert 1 <= len([c for c in drawn if c.startswith("cpt_")]) <= 2
    assert "knowledge/pictures/_type" not in history[0]  # no rule yet at timestep 0: nothing drawn


@pytest.mark.slow
def test_the_smoke_run_goes_end_to_end_and_learns_what_results_seed_0_learned(tmp_path):
    """The README's smoke run, from the command line; its knowledge at 0, 20,000 and 40,000
    timesteps is the first three lines of results/autonomous/seed_0/knowledge.jsonl (training
    does not depend on evaluation, and the smoke run evaluates on fewer trials), so a change of
    the default agent's behaviour cannot pass unnoticed: it must re-run results/autonomous."""
    done = cli("devlearn.train", "+experiment=smoke", f"train.run_dir={tmp_path}/smoke", "train.progress=false")
    assert done.returncode == 0, done.stderr
    assert "curve:" in done.stdout and (tmp_path / "smoke" / "curve.png").exists()
    rows = read_curve(tmp_path / "smoke" / "curve.csv")
    assert [r["timestep"] for r in rows] == [0, 0, 20000, 20000, 40000, 40000]
    assert (tmp_path / "smoke" / "checkpoints" / "step_0040000.pt").exists()
    learned = [json.loads(line) for line in (tmp_path / "smoke" / "knowledge.jsonl").read_text().splitlines()]
    committed = Path(__file__).resolve().parent.parent / "results" / "autonomous" / "seed_0" / "knowledge.jsonl"
    assert learned == [json.loads(line) for line in committed.read_text().splitlines()[:3]]


@pytest.mark.slow
def test_joblib_multirun_of_two_learners_and_two_seeds_gives_the_figures(tmp_path):
    sweep = tmp_path / "sweep"
    done = cli(
        "devlearn.train",
        "-m",
        "agent=tile_sarsa,tile_sarsa_paper",
        "seed=0,1",
        "hydra/launcher=local",
        "hydra.launcher.n_jobs=2",
        "train.steps=800",
        "train.checkpoint_every=400",
        "eval.trials=10",
        "train.progress=false",
        "wandb.mode=disabled",
        f"train.run_dir={sweep}/${{agent.name}}/seed_${{seed}}",
        f"hydra.sweep.dir={tmp_path}/hydra",
    )
    assert done.returncode == 0, done.stderr[-2000:]
    summaries = sorted(p.parent.relative_to(sweep).as_posix() for p in sweep.rglob("summary.json"))
    assert summaries == ["tile_sarsa/seed_0", "tile_sarsa/seed_1", "tile_sarsa_paper/seed_0", "tile_sarsa_paper/seed_1"]
    plotted = cli("devlearn.plot", str(sweep))
    assert plotted.returncode == 0, plotted.stderr
    assert (sweep / "figure5_hard.png").exists() and (sweep / "figure6_uniform.pdf").exists()
    table = (sweep / "final_success_rates.md").read_text()
    assert "| tile_sarsa | hard | 2 |" in table and "Welch" in table
    # the dashed reference levels are random motors and the scripted controller scored on the
    # runs' own trials: the same numbers devlearn.evaluate gives for those seeds and trials
    from devlearn.plot import reference_levels

    levels = reference_levels(sweep)
    for seed in (0, 1):
        evaluated = cli("devlearn.evaluate", "agent=random", f"seed={seed}", "eval.regime=hard", "eval.trials=10")
        assert levels["random"]["hard"][seed] == json.loads(evaluated.stdout)["success_rate"]
    assert min(levels["scripted"]["hard"]) >= 0.9 > max(levels["random"]["hard"]) + 0.5
    assert "| scripted controller (ceiling), untrained, the same trials | hard | 2 |" in table


@pytest.mark.slow
def test_a_killed_run_resumes_from_its_last_checkpoint_and_ends_the_same(tmp_path):
    """SIGKILL mid-run (not a clean stop): the restart picks up the last complete checkpoint
    and ends bit-identical to an uninterrupted run."""
    import os
    import signal
    import time

    arguments = [
        "agent=tile_sarsa",
        "agent.training_worlds=4",
        "eval.trials=10",
        "train.checkpoint_every=400",
        "train.steps=4000",
        "train.progress=false",
        "wandb.mode=disabled",
    ]
    reference = cli("devlearn.train", *arguments, f"train.run_dir={tmp_path}/whole")
    assert reference.returncode == 0, reference.stderr
    killed_dir = tmp_path / "killed"
    process = subprocess.Popen(
        [sys.executable, "-m", "devlearn.train", *arguments, f"train.run_dir={killed_dir}"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.time() + 120
    while not (killed_dir / "checkpoints" / "step_0000800.pt").exists() and time.time() < deadline:
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    finished = sorted(p.name for p in (killed_dir / "checkpoints").glob("step_*.pt"))
    assert "step_0004000.pt" not in finished  # it really was cut short
    restarted = cli("devlearn.train", *arguments, f"train.run_dir={killed_dir}")
    assert restarted.returncode == 0, restarted.stderr
    a = read_checkpoint(tmp_path / "whole" / "checkpoints" / "step_0004000.pt")
    b = read_checkpoint(killed_dir / "checkpoints" / "step_0004000.pt")
    assert torch.equal(a["learner"]["weights"], b["learner"]["weights"])
    assert read_curve(tmp_path / "whole" / "curve.csv") == read_curve(killed_dir / "curve.csv")


# (no agent.* knobs: a multirun composes the default agent's schema before the sweep's choice)
SWEEP = [
    "agent=tile_sarsa",
    "eval.trials=10",
    "train.checkpoint_every=400",
    "train.progress=false",
    "wandb.mode=disabled",
]


def test_submitit_local_multirun_of_two_seeds_gives_the_figure(tmp_path):
    """The cluster path (Hydra's submitit launcher) with submitit's local executor."""
    sweep = tmp_path / "sweep"
    done = cli(
        "devlearn.train",
        "-m",
        "seed=0,1",
        "hydra/launcher=submitit_local",
        "hydra.launcher.timeout_min=10",
        *SWEEP,
        "train.steps=800",
        f"train.run_dir={sweep}/${{agent.name}}/seed_${{seed}}",
        f"hydra.sweep.dir={tmp_path}/hydra",
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert sorted(p.parent.name for p in sweep.rglob("summary.json")) == ["seed_0", "seed_1"]
    assert list((tmp_path / "hydra" / ".submitit").glob("*/*_result.pkl"))  # ran as submitit jobs
    plotted = cli("devlearn.plot", str(sweep))
    assert plotted.returncode == 0, plotted.stderr
    assert (sweep / "figure5_hard.png").exists() and "| tile_sarsa | hard | 2 |" in (
        sweep / "final_success_rates.md"
    ).read_text()


@pytest.mark.slow
def test_a_killed_sweep_restarts_without_redoing_finished_runs(tmp_path):
    """Kill a sweep (SIGKILL, process group) once seed 0 has finished and seed 1 is part-way;
    the same command again skips seed 0 untouched and resumes seed 1 from its checkpoint,
    ending exactly as seed 1 run alone from scratch."""
    import os
    import signal
    import time

    sweep = tmp_path / "sweep"
    command = [
        sys.executable,
        "-m",
        "devlearn.train",
        "-m",
        "seed=0,1",
        "hydra/launcher=local",
        "hydra.launcher.n_jobs=1",
        *SWEEP,
        "train.steps=4000",
        f"train.run_dir={sweep}/${{agent.name}}/seed_${{seed}}",
        f"hydra.sweep.dir={tmp_path}/hydra",
    ]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    part_way = sweep / "tile_sarsa" / "seed_1" / "checkpoints" / "step_0000800.pt"
    deadline = time.time() + 300
    while not part_way.exists() and time.time() < deadline:
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    first = sweep / "tile_sarsa" / "seed_0"
    assert (first / "summary.json").exists() and not (sweep / "tile_sarsa" / "seed_1" / "summary.json").exists()
    stamps = {p: p.stat().st_mtime_ns for p in first.rglob("*") if p.is_file()}
    again = subprocess.run(command, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr[-2000:]
    assert "already finished" in again.stderr
    assert {p: p.stat().st_mtime_ns for p in first.rglob("*") if p.is_file()} == stamps  # not redone
    alone = cli("devlearn.train", *SWEEP, "seed=1", "train.steps=4000", f"train.run_dir={tmp_path}/alone")
    assert alone.returncode == 0, alone.stderr
    resumed = read_checkpoint(sweep / "tile_sarsa" / "seed_1" / "checkpoints" / "step_0004000.pt")
    reference = read_checkpoint(tmp_path / "alone" / "checkpoints" / "step_0004000.pt")
    assert torch.equal(resumed["learner"]["weights"], reference["learner"]["weights"])
    assert read_curve(sweep / "tile_sarsa" / "seed_1" / "curve.csv") == read_curve(tmp_path / "alone" / "curve.csv")


@pytest.mark.parametrize("agent", ["autonomous", "autonomous_2008"])
def test_the_autonomous_agent_learns_the_same_whatever_goals_it_is_evaluated_on(tmp_path, agent):
    """Training never sees the task: 3,000 steps of the autonomous agent (the default and the
    paper's configuration), evaluated at every
    1,000 on the goal left alone or on right and forward (and a goal added only in the
    config, the block pushed toward the agent), end with the same knowledge, tensor for
    tensor, and the same stream of rules and landmarks."""
    from benchmarks.same_knowledge import differences

    toward = "+task.goals.toward={target: [by_dot, -1], wrong: [[by_dot, 1], [bx_dot, 1], [bx_dot, -1]]}"
    runs = {"left": ["task.goal_names=[left]"], "others": ["task.goal_names=[right,forward,toward]", toward]}
    learned = {}
    for name, goals in runs.items():
        cfg = autonomous_config(
            tmp_path / name, "eval.trials=6", "train.steps=3000", "train.checkpoint_every=1000", *goals, agent=agent
        )
        run(cfg)
        learned[name] = read_checkpoint(tmp_path / name / "checkpoints" / "step_0003000.pt")["learner"]
    assert len(learned["left"]["abstraction"]["rules"]["uid"]) > 0  # it learned something
    assert differences(learned["left"], learned["others"]) == []
    assert (tmp_path / "left" / "knowledge.jsonl").read_text() == (tmp_path / "others" / "knowledge.jsonl").read_text()


@pytest.mark.parametrize("agent", ["autonomous", "autonomous_2008"])
def test_the_autonomous_agent_learns_the_same_with_and_without_evaluations(tmp_path, agent):
    """Evaluation is read-only: 3,000 steps evaluated under both regimes at every 1,000, and the
    same 3,000 steps never evaluated (train.regimes empty), end with the same knowledge, tensor
    for tensor, and the same stream of rules and landmarks."""
    from benchmarks.same_knowledge import differences

    learned = {}
    for name, regimes in {"evaluated": "train.regimes=[hard,uniform]", "never": "train.regimes=[]"}.items():
        cfg = autonomous_config(
            tmp_path / name, "eval.trials=6", "train.steps=3000", "train.checkpoint_every=1000", regimes, agent=agent
        )
        run(cfg)
        learned[name] = read_checkpoint(tmp_path / name / "checkpoints" / "step_0003000.pt")["learner"]
    assert read_curve(tmp_path / "evaluated" / "curve.csv") and not read_curve(tmp_path / "never" / "curve.csv")
    assert len(learned["never"]["abstraction"]["rules"]["uid"]) > 0  # it learned something
    assert differences(learned["evaluated"], learned["never"]) == []
    streams = [(tmp_path / name / "knowledge.jsonl").read_text() for name in learned]
    assert streams[0] == streams[1]


def test_same_knowledge_reads_a_nan_in_both_as_the_same_number_and_a_changed_one_as_a_difference():
    """A DQN's loss before its first update is NaN in both runs: the same; NaN against a
    number, or a changed tensor element, differs."""
    from benchmarks.same_knowledge import differences

    nan = float("nan")
    weights = torch.tensor([1.0, nan])
    assert differences({"loss": nan, "w": weights}, {"loss": nan, "w": weights.clone()}) == []
    assert differences({"loss": nan}, {"loss": 0.5}) == ["differs: loss"]
    assert differences({"w": weights}, {"w": torch.tensor([1.5, nan])}) == ["differs: w"]


def test_the_worst_fall_is_read_from_the_runs_best_so_far():
    from devlearn.plot import worst_falls

    def curve(*rates):
        return [{"timestep": 20000 * i, "regime": "hard", "success_rate": r} for i, r in enumerate(rates)]

    # seed 0 climbs to 0.9, falls to 0.5, recovers to 0.8, dips to 0.6: the worst fall is 0.4 (0.9 -> 0.5);
    # seed 1 only climbs; the last row lists out of order, as a sweep's csv need not be sorted
    curves = {0: curve(0.1, 0.9, 0.5, 0.8, 0.6), 1: list(reversed(curve(0.0, 0.3, 0.7)))}
    assert [round(x, 6) for x in worst_falls(curves, "hard")] == [0.4, 0.0]
    assert worst_falls(curves, "uniform") == []


def test_a_sweep_of_another_world_inside_a_sweep_is_plotted_apart(tmp_path):
    """results/serial_arm inside results: each sweep's figures hold only its own world's runs."""
    from devlearn.plot import collect
    from devlearn.results import write_curve

    def run(directory, world, rate):
        rows = [{"timestep": 20000, "regime": "hard", "successes": 1, "trials": 10, "success_rate": rate}]
        write_curve(directory / "curve.csv", rows)
        (directory / "summary.json").write_text(json.dumps({"agent": "dqn", "seed": 0}))
        (directory / "config.yaml").write_text(f"seed: 0\nenv:\n  world: {world}\n")

    run(tmp_path / "dqn" / "seed_0", "arm_block", 0.9)
    run(tmp_path / "serial_arm" / "dqn" / "seed_0", "serial_arm", 0.3)
    assert collect(tmp_path)["dqn"][0][0]["success_rate"] == 0.9
    assert collect(tmp_path / "serial_arm")["dqn"][0][0]["success_rate"] == 0.3
    run(tmp_path / "other" / "seed_0", "serial_arm", 0.3)  # two worlds side by side: refused
    with pytest.raises(ValueError, match="runs of several worlds side by side"):
        collect(tmp_path)


def test_a_curve_without_its_summary_is_read_by_its_directories_only_when_asked(tmp_path):
    from devlearn.plot import collect
    from devlearn.results import write_curve

    rows = [{"timestep": 20000, "regime": "hard", "successes": 7, "trials": 10, "success_rate": 0.7}]
    write_curve(tmp_path / "tile_sarsa" / "seed_3" / "curve.csv", rows)
    write_curve(tmp_path / "scratch" / "curve.csv", rows)  # neither a summary nor a seed_K directory
    assert collect(tmp_path) == {}  # unfinished runs are left out by default
    kept = collect(tmp_path, finished_only=False)
    assert list(kept) == ["tile_sarsa"] and list(kept["tile_sarsa"]) == [3]
    assert kept["tile_sarsa"][3][0]["success_rate"] == 0.7
