"""The autonomous agent's acting half: backchaining, its RL problems, exploration, training."""

import dataclasses

import pytest
import torch
from hydra import compose, initialize_config_dir

from devlearn.checkpoints import read_checkpoint
from devlearn.config import CONF_DIR
from devlearn.control.backchain import Backchainer
from devlearn.control.explore import exploration_weights
from devlearn.control.planner import Sarsa, ValueIteration, make_planner
from devlearn.control.rl_problem import RLProblem, RLSettings
from devlearn.model.abstraction import Abstraction, AbstractionConfig
from devlearn.model.context import ContextSettings, ContextTables, reliability_estimate
from devlearn.model.rules import RuleSet
from devlearn.qualitative import cells
from devlearn.qualitative.quantity_space import QuantitySpaces
from devlearn.results import read_curve
from devlearn.train import run
from devlearn.world import perception
from devlearn.world.arm_block import ARM_BLOCK
from devlearn.world.world import RESET_CAUSES, ArmBlockWorld, WorldConfig

UX, UY, HX_DOT, CX_DOT = perception.indices(["ux", "uy", "hx_dot", "cx_dot"])


def _model_with_dead_zone(world):
    model = Abstraction(AbstractionConfig(variable_ranges=ARM_BLOCK.ranges(world.geometry)), ARM_BLOCK.variables)
    for motor in (UX, UY):
        for value in (-300.0, 300.0):
            model.insert_landmark(motor, value)
    return model


def test_backchaining_brings_about_hand_motion_from_a_standing_start():
    """Two rules chained: ux -> (300, inf) => hx' -> (0, inf) => cx' -> (0, inf). Asked for
    cx' > 0 with the hand at rest, the backchainer reaches the motor through both rules and
    its command makes the event happen in the real world."""
    world = ArmBlockWorld(1, seed=3)
    variables = world.reset(hand_xy=torch.tensor([[-5.0, 0.0]]), block_xy=torch.tensor([[5.0, 5.0]]))
    model = _model_with_dead_zone(world)
    spaces = model.spaces
    positive_ux = 2 * spaces.values(UX).index(300.0) + 2
    positive = {v: spaces.codes_with_sign(v, +1) for v in (HX_DOT, CX_DOT)}
    model.rules.add(
        torch.tensor([[UX, positive_ux, positive_ux], [HX_DOT, *positive[HX_DOT]]]),
        torch.tensor([[HX_DOT, *positive[HX_DOT]], [CX_DOT, *positive[CX_DOT]]]),
        0,
    )
    tables = ContextTables(model.rules, spaces, ContextSettings(min_count=5))
    chain = Backchainer([UX, UY], (world.geometry.motor_low, world.geometry.motor_high))
    codes = spaces.code(variables[0])
    assert codes[CX_DOT] == spaces.values(CX_DOT).index(0.0) * 2 + 1  # at rest: cx' = 0
    command = chain.command(
        (CX_DOT, *positive[CX_DOT]), model.rules, tables, spaces, codes, torch.Generator().manual_seed(0)
    )
    assert command is not None and 300 < command[0] <= 1000 and command[1] == 0.0
    happened = False
    for _ in range(10):
        variables = world.step(command[None])
        code = int(spaces.code(variables[0])[CX_DOT])
        happened |= positive[CX_DOT][0] <= code <= positive[CX_DOT][1]
    assert happened
    # nothing predicts the block's motion: no chain, no command
    bx_dot = perception.index("bx_dot")
    assert (
        chain.command(
            (bx_dot, *spaces.codes_with_sign(bx_dot, -1)), model.rules, tables, spaces, codes, torch.Generator()
        )
        is None
    )


def test_backchaining_moves_a_position_no_rule_predicts():
    """Asked for cx -> (-8, inf) with the hand at cx = -10 and only the rule
    ux -> (300, inf) => cx' -> (0, inf), the backchainer moves cx up through its direction of
    change, and the hand gets there in the real world; without the direction route, no command."""
    world = ArmBlockWorld(1, seed=3)
    variables = world.reset(hand_xy=torch.tensor([[-5.0, 0.0]]), block_xy=torch.tensor([[5.0, 5.0]]))
    model = _model_with_dead_zone(world)
    spaces = model.spaces
    cx = perception.index("cx")
    model.insert_landmark(cx, -8.0)
    positive_ux = 2 * spaces.values(UX).index(300.0) + 2
    model.rules.add(
        torch.tensor([[UX, positive_ux, positive_ux]]), torch.tensor([[CX_DOT, *spaces.codes_with_sign(CX_DOT, +1)]]), 0
    )
    tables = ContextTables(model.rules, spaces, ContextSettings(min_count=5))
    above = 2 * spaces.values(cx).index(-8.0) + 2
    target = (cx, above, above)
    codes = spaces.code(variables[0])
    assert int(codes[cx]) < above
    bounds = (world.geometry.motor_low, world.geometry.motor_high)
    command = Backchainer([UX, UY], bounds, rates=model.rates).command(
        target, model.rules, tables, spaces, codes, torch.Generator().manual_seed(0)
    )
    assert command is not None and command[0] > 300 and command[1] == 0.0
    reached = False
    for _ in range(40):
        variables = world.step(command[None])
        reached |= int(spaces.code(variables[0])[cx]) == above
    assert reached
    assert Backchainer([UX, UY], bounds).command(target, model.rules, tables, spaces, codes, torch.Generator()) is None


def _grid_problem(sizes=(5, 5)):
    """A planted world: state = two qualitative values, actions = (-, 0, +) per motor."""
    return RLProblem(0, [0, 1], list(sizes), [2, 3], [3, 3], RLSettings())


def _run_episode(problem, generator, start, goal, explore, learn=True):
    state = list(start)
    index = cells.cell_index(state, problem.state_sizes)
    action = problem.choose(index, explore, generator)
    if learn:
        problem.start_episode()
    for _ in range(problem.settings.max_actions):
        moves = problem.action_codes(action)
        state = [min(max(s + m - 1, 0), size - 1) for s, m, size in zip(state, moves, problem.state_sizes)]
        new = cells.cell_index(state, problem.state_sizes)
        if tuple(state) == goal:
            if learn:
                Sarsa(problem.settings).update(problem, index, action, 1.0, None, None)
            return True
        next_action = problem.choose(new, explore, generator)
        if learn:
            Sarsa(problem.settings).update(problem, index, action, 0.0, new, next_action)
        index, action = new, next_action
    return False


def test_rl_problem_over_two_context_variables_learns_to_reach_good():
    problem, generator = _grid_problem(), torch.Generator().manual_seed(0)
    goal = (4, 1)

    def starts(n):
        cells = torch.randint(5, (n, 2), generator=generator).tolist()
        return [tuple(c) for c in cells if tuple(c) != goal]

    for start in starts(400):
        _run_episode(problem, generator, start, goal, explore=True)
    trials = starts(200)
    reached = sum(_run_episode(problem, generator, s, goal, explore=False, learn=False) for s in trials)
    assert reached / len(trials) >= 0.9
    untrained = _grid_problem()
    reached_untrained = sum(_run_episode(untrained, generator, s, goal, explore=False, learn=False) for s in trials)
    assert reached_untrained / len(trials) < 0.6  # the task is not trivial for a policy that knows nothing


def test_a_landmark_mid_learning_keeps_the_unaffected_cells_exactly():
    problem, generator = _grid_problem(), torch.Generator().manual_seed(1)
    for _ in range(50):
        _run_episode(problem, generator, (0, 0), (4, 4), explore=True)

    def dense(problem):
        q = torch.stack([problem.values(state) for state in range(problem.n_states)])
        visits = torch.zeros_like(q, dtype=torch.long)
        for state, row in problem.row_of.items():
            visits[state] = problem.visits[row]
        return q.reshape(*problem.state_sizes, -1), visits.reshape(*problem.state_sizes, -1)

    q, visits = dense(problem)
    assert (visits.sum(-1) > 0).sum() > 5  # several states learned
    spaces = QuantitySpaces(4, torch.full((4,), 1e-6))
    for value in (1.0, 2.0):
        spaces.insert(0, value)  # variable 0 has codes 0..4
    insertion = spaces.insert(0, 1.5)  # splits the interval (1, 2), code 2
    assert insertion.split_code == 2
    problem.remap(insertion)
    new_q, new_visits = dense(problem)
    assert problem.state_sizes == [7, 5] and problem.n_states == 35
    for old, new in ((0, 0), (1, 1), (3, 5), (4, 6)):
        assert torch.equal(new_q[new], q[old]) and torch.equal(new_visits[new], visits[old])
    for new in (2, 3, 4):  # the three cells replacing the split one inherit its values and counts
        assert torch.equal(new_q[new], q[2]) and torch.equal(new_visits[new], visits[2])
    motor_insertion = QuantitySpaces(4, torch.full((4,), 1e-6))
    motor_insertion.insert(2, 0.0)
    problem.remap(motor_insertion.insert(2, 5.0))  # motor 2: 3 values -> 5, action axis split
    assert problem.action_sizes == [5, 3]
    after, _ = dense(problem)
    assert torch.equal(after.reshape(7, 5, 5, 3)[:, :, :2], new_q.reshape(7, 5, 3, 3)[:, :, :2])
    assert torch.equal(after.reshape(7, 5, 5, 3)[:, :, 4], new_q.reshape(7, 5, 3, 3)[:, :, 2])


def test_exploration_weights_follow_the_formula_on_hand_built_rules():
    rules = RuleSet(n_variables=3, memory=200, max_context=3, tau=4)
    event = torch.tensor([[0, 2, 2]] * 3)
    rules.add(event, torch.tensor([[1, 0, 0]] * 3), 0)
    spaces = QuantitySpaces(3, torch.full((3,), 1e-6))
    spaces.insert(2, 0.0)  # context variable 2: codes 0 (< 0), 1 (= 0), 2 (> 0)
    rules.context[:, 0] = torch.tensor([2, 2, -1])
    # rule 0 succeeds when v2 > 0 (40 of 40) and fails when v2 < 0; rule 1 succeeds 50/50 everywhere;
    # rule 2 (no context) 30 of 40
    values = torch.zeros(80, 3)
    values[:40, 2], values[40:, 2] = 1.0, -1.0
    success = torch.zeros(80, 3, dtype=torch.bool)
    success[:40, 0] = True
    success[::2, 1] = True
    success[:60, 2] = True
    for t in range(80):
        rules.best_reliability = torch.tensor([0.1 + 0.01 * t, 0.5, 0.3], dtype=torch.float64)
        rules.record(torch.ones(1, 3, dtype=torch.bool), success[t : t + 1], values[t : t + 1])
    tables = ContextTables(rules, spaces, ContextSettings(min_count=5))
    state = spaces.code(torch.tensor([0.0, 0.0, 2.0]))  # v2 > 0
    improvement = rules.improvement()
    # I_r = brel now - brel tau = 4 activations ago (logged at activation 76)
    expected_i = torch.tensor([0.1 + 0.79 - (0.1 + 0.76), 0.0, 0.0], dtype=torch.float64)
    rules.best_reliability = torch.tensor([0.1 + 0.79, 0.5, 0.3], dtype=torch.float64)
    assert torch.allclose(rules.improvement(), expected_i)
    assert torch.allclose(improvement[1:], torch.zeros(2, dtype=torch.float64))
    predicted = tables.predicted(state)
    wilson = reliability_estimate(
        torch.tensor([40.0, 20.0, 60.0], dtype=torch.float64), torch.tensor([40.0, 40.0, 80.0], dtype=torch.float64)
    )
    assert torch.allclose(predicted, wilson)
    weights = exploration_weights(rules.improvement(), predicted, 0.001)
    assert torch.allclose(weights, torch.tensor([0.03 * float(wilson[0]), 0.001, 0.001], dtype=torch.float64))
    assert tables.in_good(state).tolist() == [True, False, True]
    assert tables.in_good(spaces.code(torch.tensor([0.0, 0.0, -2.0]))).tolist() == [False, False, True]


TINY = [
    "agent=autonomous_2008",
    "eval.trials=10",
    "train.checkpoint_every=1000",
    "train.progress=false",
    "wandb.mode=disabled",
]


def _config(run_dir, *overrides):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=[*TINY, f"train.run_dir={run_dir}", *overrides])


def _knowledge(run_dir, step):
    state = read_checkpoint(run_dir / "checkpoints" / f"step_{step:07d}.pt")["learner"]
    return state["abstraction"], state["problems"]


def test_autonomous_training_resumes_to_the_same_knowledge(tmp_path):
    whole, parted = tmp_path / "whole", tmp_path / "parted"
    run(_config(whole, "train.steps=3000"))
    run(_config(parted, "train.steps=1000"))  # stopped after its first checkpoint
    run(_config(parted, "train.steps=3000"))
    assert read_curve(whole / "curve.csv") == read_curve(parted / "curve.csv")
    (a, problems_a), (b, problems_b) = _knowledge(whole, 3000), _knowledge(parted, 3000)
    assert a["timestep"] == b["timestep"] == 3000
    for name in ("e1", "e2", "context", "values", "activations", "best_reliability"):
        assert torch.equal(a["rules"][name], b["rules"][name])
    assert torch.equal(a["spaces"]["landmarks"], b["spaces"]["landmarks"])
    assert len(a["rules"]["e1"]) > 0  # it learned something from its own activity
    assert problems_a["generated"] == problems_b["generated"]


def test_a_training_checkpoint_without_resets_by_cause_is_refused_in_one_line(tmp_path):
    """A checkpoint from the world where a block could not fall holds no reset counts by cause:
    resuming it says so, rather than mixing two worlds in one run."""
    run(_config(tmp_path, "train.steps=1000"))
    path = tmp_path / "checkpoints" / "step_0001000.pt"
    payload = read_checkpoint(path)
    del payload["extra"]["session"]["block_resets_by_cause"]
    torch.save(payload, path)
    with pytest.raises(ValueError, match="before block resets were counted by cause"):
        run(_config(tmp_path, "train.steps=2000"))


def test_a_resumed_run_keeps_its_training_attempts_for_competence_progress(tmp_path):
    """explore.competence_progress: the attempts' outcomes travel in the checkpoint, so a run
    stopped at 1,000 steps and resumed ends with the same attempts and knowledge as one run
    through."""
    whole, parted = tmp_path / "whole", tmp_path / "parted"
    on = "agent.explore.competence_progress=true"
    run(_config(whole, "train.steps=3000", on))
    run(_config(parted, "train.steps=1000", on))
    run(_config(parted, "train.steps=3000", on))
    a, b = (read_checkpoint(d / "checkpoints" / "step_0003000.pt")["learner"] for d in (whole, parted))
    assert sum(len(outcomes) for outcomes in a["attempts"].values()) > 20  # it attempted rules
    assert a["attempts"] == b["attempts"]
    assert torch.equal(a["abstraction"]["rules"]["activations"], b["abstraction"]["rules"]["activations"])


def test_the_goals_prior_leaves_training_as_it_was(tmp_path):
    """rl.goal_prior_failures acts only when the agent acts greedily for a goal: a run with it
    learns exactly what a run without does, evaluations in between included, and its
    checkpoints hold the exploring plans. So `benchmarks.ladder --rescore` may score a run's
    checkpoints again under it, and does, where it refuses a setting that trains."""
    from benchmarks import ladder
    from devlearn import config as project_config
    from devlearn.checkpoints import load_learner_state
    from devlearn.registry import make_learner

    model = ["agent.rl.learner=model", "agent.rl.reward=e2", "agent.rl.plan_variables=2", "train.steps=4000"]
    plain, shrunk = tmp_path / "plain", tmp_path / "shrunk"
    run(_config(plain, *model))
    run(_config(shrunk, *model, "agent.rl.goal_prior_failures=2"))
    for step in (3000, 4000):
        a, b = (read_checkpoint(d / "checkpoints" / f"step_{step:07d}.pt")["learner"] for d in (plain, shrunk))
        for name in ("e1", "e2", "context", "values", "activations"):
            assert torch.equal(a["abstraction"]["rules"][name], b["abstraction"]["rules"][name])
        planned = [(p["q"], q["q"]) for p, q in zip(a["problems"]["problems"], b["problems"]["problems"])]
        assert len(planned) == len(b["problems"]["problems"]) > 0 and any(x.abs().sum() > 0 for x, _ in planned)
        assert all(torch.equal(x, y) for x, y in planned)
    # ... and acting for a goal, the goal plans do take the prior; the exploring plans stay
    cfg = _config(shrunk, *model, "agent.rl.goal_prior_failures=2")
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    load_learner_state(learner, shrunk / "checkpoints" / "step_0004000.pt")
    problems = list(learner.knowledge.problems.problems.values())
    exploring = [p.q.clone() for p in problems]
    for_goals = [learner.knowledge.policy(p, for_goals=True) for p in problems]
    assert any(not torch.equal(g.q[: len(q)], q) for g, q in zip(for_goals, exploring))
    assert all(bool((g.q[: len(q)] <= q + 1e-12).all()) for g, q in zip(for_goals, exploring))  # shrunk toward 0
    assert all(torch.equal(p.q, q) for p, q in zip(problems, exploring))
    with pytest.raises(SystemExit, match="leave training alone"):
        ladder.main(["--rung", "2", "--rescore", str(plain), "agent.rl.epsilon=0.1"])


def test_the_practice_diagnostic_runs_from_a_checkpoint(tmp_path):
    """benchmarks/practice_goal_rules (the issue-5 diagnostic) runs end to end from an agent's
    checkpoint and from an abstraction alone: one JSON line per evaluation, the goals' rules
    unchanged (the knowledge is frozen), and a bad argument is refused. (Its findings need a
    full run: README, "Practice alone".)"""
    import json
    import subprocess
    import sys

    run(_config(tmp_path, "train.steps=6000", "train.checkpoint_every=6000", "train.evaluate_at_start=false"))
    checkpoint = tmp_path / "checkpoints" / "step_0006000.pt"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "benchmarks.practice_goal_rules",
            str(checkpoint),
            "--steps",
            "400",
            "--every",
            "200",
            "eval.trials=6",
            "task.steps=60",
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    lines = [json.loads(line) for line in done.stdout.splitlines()]
    assert "rules_for_each_goal" in lines[0]
    reports = lines[1:]
    assert [r["practice_steps"] for r in reports] == [0, 200, 400]
    assert all(set(r) >= {"hard", "uniform", "goal_rules"} for r in reports)
    # frozen knowledge: every goal's rules are the ones it started with, described alike
    rules_of = [
        {goal: [r["rule"] for r in rules] for goal, rules in report["goal_rules"].items()} for report in reports
    ]
    assert all(rules == rules_of[0] for rules in rules_of)
    assert rules_of[0] == {goal: rules for goal, rules in lines[0]["rules_for_each_goal"].items() if rules}
    bad = subprocess.run(
        [sys.executable, "-m", "benchmarks.practice_goal_rules", str(checkpoint), "--every", "0"],
        capture_output=True,
        text=True,
    )
    assert bad.returncode != 0 and "--every" in bad.stderr
    # an abstraction alone (benchmarks.abstraction --out) is read too: its RL problems are posed afresh
    from benchmarks.abstraction import make_abstraction
    from devlearn.model import save_abstraction
    from devlearn.model.babble import babble

    model, babbling = make_abstraction()
    babble(model, ARM_BLOCK.training_world(WorldConfig(), 0), 3000, seed=0, **babbling)
    save_abstraction(tmp_path / "abstraction.pt", model)
    alone = subprocess.run(
        [
            sys.executable,
            "-m",
            "benchmarks.practice_goal_rules",
            str(tmp_path / "abstraction.pt"),
            "--steps",
            "100",
            "--every",
            "100",
            "eval.trials=6",
            "task.steps=60",
        ],
        capture_output=True,
        text=True,
    )
    assert alone.returncode == 0, alone.stderr[-2000:]
    assert [json.loads(line).get("practice_steps") for line in alone.stdout.splitlines()] == [None, 0, 100]


def test_a_goal_added_in_the_config_reaches_the_agent_as_an_event():
    """A fourth goal ("back": the block moves toward the agent) is config data only: the agent
    turns it into by' -> (-inf, 0) and the evaluator runs it, with no agent code touched; on
    rung 0's knowledge (benchmarks.ladder: Figure 2's rules, 20,000 timesteps of strokes, the
    plan aimed at E2) it pushes the block back in >= 0.8 of 20 trials of that goal alone
    (random motors: about 0.05; measured 0.85)."""
    from devlearn import config as project_config
    from devlearn.registry import make_learner
    from devlearn.task.evaluator import evaluate

    back = "+task.goals.back={target: [by_dot, -1], wrong: [[by_dot, 1], [bx_dot, 1], [bx_dot, -1]]}"
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=["agent=autonomous_2008", back, "eval.trials=12"])
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    names = [goal.name for goal in learner.context.goals]
    assert names == ["left", "right", "forward", "back"]
    spaces, by_dot = learner.abstraction.spaces, perception.index("by_dot")
    zero = 2 * spaces.values(by_dot).index(0.0) + 1
    assert learner.goal_event(names.index("back")) == (by_dot, 0, zero - 1)
    assert learner.goal_event(names.index("forward")) == (by_dot, zero + 1, 2 * len(spaces.values(by_dot)))
    trials = project_config.trials(cfg, "uniform")
    assert (trials.goal == names.index("back")).any()
    result = evaluate(
        learner, trials, project_config.world_config(cfg), dataclasses.replace(project_config.task(cfg), steps=50)
    )
    assert len(result.outcome) == 12

    from benchmarks.ladder import perfect_knowledge

    planned = [
        "agent.rl.learner=model",
        "agent.rl.reward=e2",
        "agent.abstraction.rules.state_before_e1=true",
        "seed=100",
        "eval.trials=20",
        "task.goal_names=[back]",
    ]
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=["agent=autonomous_2008", back, *planned])
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    perfect_knowledge(learner, 20_000, seed=100)
    trials = project_config.trials(cfg, "hard")
    assert bool((trials.goal == [g.name for g in learner.context.goals].index("back")).all())
    result = evaluate(learner, trials, project_config.world_config(cfg), project_config.task(cfg))
    assert result.success_rate >= 0.8, result.summary()


def test_a_block_reset_breaks_the_stream_when_asked():
    """stream.break_at_resets: in 3,000 steps of autonomous training with the block reset after
    40 idle steps (dozens of teleports), no resolved stretch of the stream the RL problems'
    models read holds a step in which the block jumps (> 1.0 in one step); by default the
    jumps are read as motion. (A teleport learned as motion made resting look like a way
    into Good: rung 2 lost its plans to it, docs/interpretation.md.)"""
    from devlearn import config as project_config
    from devlearn.agent import AutonomousTraining
    from devlearn.learner import TrainingSetup
    from devlearn.registry import make_learner

    bx, by = perception.indices(["bx", "by"])

    def jumps(break_at_resets: bool) -> tuple[int, int]:
        overrides = [
            "agent=autonomous_2008",
            "env.idle_steps=40",
            f"agent.abstraction.stream.break_at_resets={break_at_resets}",
        ]
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose(config_name="config", overrides=overrides)
        learner = make_learner(cfg.agent, project_config.learner_context(cfg))
        model = learner.abstraction
        jumped = [0]
        original = model._update

        def update(rows):  # the rows processed together, and the carry they continue
            values = torch.cat([model.carry, rows])
            step = (values[1:, [bx, by]] - values[:-1, [bx, by]]).abs().max(dim=1).values
            jumped[0] += int((step > 1.0).sum())
            original(rows)

        model._update = update
        session = AutonomousTraining(
            learner, TrainingSetup(project_config.world_config(cfg), project_config.task(cfg), seed=0)
        )
        stats = session.advance(3000)
        session.close()
        by_cause = stats["block_resets_by_cause"]  # each reset counted once, by its cause
        assert set(by_cause) == set(RESET_CAUSES) and sum(by_cause.values()) == stats["block_resets"]
        return jumped[0], stats["block_resets"]

    broken, resets = jumps(True)
    assert resets >= 20 and broken == 0
    read_as_motion, resets = jumps(False)
    assert resets >= 20 and read_as_motion >= resets // 2


def test_a_fall_reaches_the_default_agents_contingency_counts_before_the_reset_breaks_the_stream():
    """The block pushed off the tray in training: the stream holds the block leaving view and
    enough steps after it for the fall to count as an event (the default agent breaks the
    stream at the reset). Put back at once, the fall's rows end in the unresolved window."""
    from devlearn import config as project_config
    from devlearn.agent import AutonomousTraining
    from devlearn.learner import TrainingSetup
    from devlearn.registry import make_learner

    ba = perception.index("ba")

    def falls_counted(fallen_steps: int) -> int:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose(config_name="config", overrides=[f"env.fallen_steps={fallen_steps}"])
        assert cfg.agent.abstraction.stream.break_at_resets
        learner = make_learner(cfg.agent, project_config.learner_context(cfg))
        session = AutonomousTraining(
            learner, TrainingSetup(project_config.world_config(cfg), project_config.task(cfg), seed=0)
        )
        session.world.reset(hand_xy=torch.tensor([[4.0, 0.0]]), block_xy=torch.tensor([[7.0, 0.0]]))
        session.needs_reset = False
        session.controller.act = lambda *args, **kwargs: torch.tensor([[1000.0, 0.0]])  # full force right
        stats = session.advance(60)
        session.close()
        assert stats["block_resets_by_cause"]["fell"] == 1
        table = learner.abstraction.table
        return int(table.event_counts[int(table.index.offsets[ba])])  # ba -> code 0: out of view

    assert falls_counted(10) == 1
    assert falls_counted(1) == 0


def test_knowledge_learned_under_other_abstraction_settings_is_refused(tmp_path):
    """The babbling benchmark's knowledge (the paper's abstraction settings) loads into
    agent=autonomous_2008 and is refused by the default agent, whose contexts hold positions
    only, with a line naming the settings that differ."""
    from benchmarks.abstraction import make_abstraction
    from devlearn import config as project_config
    from devlearn.checkpoints import load_learner_state
    from devlearn.model import save_abstraction
    from devlearn.model.babble import babble
    from devlearn.registry import make_learner

    abstraction, _ = make_abstraction()
    babble(abstraction, ARM_BLOCK.training_world(WorldConfig(), 0), 500, seed=0)
    save_abstraction(tmp_path / "babble.pt", abstraction)
    for agent, refused in (("autonomous_2008", False), ("autonomous", True)):
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose(config_name="config", overrides=[f"agent={agent}"])
        learner = make_learner(cfg.agent, project_config.learner_context(cfg))
        if refused:
            with pytest.raises(ValueError, match="abstraction.contexts.positions_only"):
                load_learner_state(learner, tmp_path / "babble.pt")
        else:
            load_learner_state(learner, tmp_path / "babble.pt")
            assert learner.abstraction.timestep == 500


@pytest.mark.slow
def test_the_default_agent_learns_to_hit_the_block_from_scratch(tmp_path):
    """The whole agent, end to end: undirected training from nothing to 140,000 timesteps on
    tuning seed 105 (one evaluation, at the end), then 100 hard trials. It must beat random
    motors on the same trials by at least 0.3. (Seed 105 is one whose tuning run had learned by
    then, 0.90; not every seed has: seed 100 was still at 0.00 at 140,000.)"""
    from devlearn import evaluate as evaluate_cli

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        common = ["seed=105", "eval.trials=100", "eval.regime=hard", "wandb.mode=disabled", "train.progress=false"]
        cfg = compose(
            config_name="config",
            overrides=[
                *common,
                "agent=autonomous",
                f"train.run_dir={tmp_path}",
                "train.steps=140000",
                "train.checkpoint_every=140000",
                "train.evaluate_at_start=false",
                "train.regimes=[hard]",
            ],
        )
        random_cfg = compose(config_name="evaluate", overrides=[*common, "agent=random"])
    learned = run(cfg)["final_success_rate"]["hard"]
    chance = evaluate_cli.run(random_cfg)["success_rate"]
    assert learned >= chance + 0.3, (learned, chance)


def test_the_planner_rl_learner_names_learns_q_on_line_or_leaves_it_to_the_plan():
    """Sarsa moves Q as an action ends; value iteration leaves Q to the plan written after a
    learning pass. Both count an episode that reached Good."""
    for learner, kind in (("sarsa", Sarsa), ("model", ValueIteration)):
        problem = RLProblem(0, [0, 1], [3, 3], [2, 3], [3, 3], RLSettings(learner=learner))
        planner = make_planner(problem.settings)
        assert type(planner) is kind
        problem.start_episode()
        planner.update(problem, 4, 2, 0.0, 5, 0)
        planner.update(problem, 5, 0, 1.0, None, None)
        assert problem.reached == 1
        moved = bool(problem.q.abs().sum() > 0)
        assert moved == (learner == "sarsa")
    assert make_planner(RLSettings(learner="model", reward="e2")).aims_at_e2
    assert not make_planner(RLSettings(learner="sarsa", reward="e2")).aims_at_e2


def test_the_agent_benchmark_runs_and_says_where_the_time_goes():
    """`python -m benchmarks.agent`: a short run of the default agent prints its table and the
    share of each timed part, the planner's replanning among them (the benchmark wraps the
    agent's own methods, so a renamed one fails here, not silently on the next measurement)."""
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-m", "benchmarks.agent", "--steps", "2000", "--report-every", "1000"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert "timesteps/s over 2000 steps" in done.stdout
    for part in ("world (physics + perception)", "activation loop", "learning pass", "plans: replanned after a pass"):
        assert part in done.stdout, done.stdout
