"""The controller's transitions (devlearn/control/explore.py), hand-built knowledge: one world
read through `OneWorld`, and N worlds acted on together as N one-world controllers would.

Modes: IDLE -> BABBLE | FIRE (empty context, or already in Good) | REACH (one-variable
context) | RL (several context variables); REACH and RL -> FIRE on entering Good; FIRE ->
IDLE once E1 happened and the follow-through passed, or its time ran out; any mode -> IDLE
when its rule is dropped. Each test drives `Controller.act` itself, as the agent's loop does.
"""

from types import SimpleNamespace

import numpy as np
import pytest
import torch

from devlearn.control.explore import Controller, ExploreSettings, Knowledge, Mode
from devlearn.control.rl_problem import RLSettings
from devlearn.model.abstraction import Abstraction, AbstractionConfig, LearningPass
from devlearn.world import perception
from devlearn.world.arm_block import ARM_BLOCK
from devlearn.world.physics import Geometry, load_model

UX, UY, CX, CY, HX_DOT = perception.indices(["ux", "uy", "cx", "cy", "hx_dot"])
GEOMETRY = Geometry.from_model(load_model())


class OneWorld:
    """The batched controller in one world, its state read as scalars."""

    def __init__(self, knowledge, generator):
        self.batched = Controller(knowledge, generator, 1)
        self.knowledge = knowledge

    def act(self, codes, values, goal=None, explore=True):
        return self.batched.act(codes[None], values[None], None if goal is None else [goal], explore)[0]

    def idle(self):
        self.batched.idle()

    @property
    def mode(self):
        return Mode(int(self.batched.mode[0]))

    @property
    def age(self):
        return int(self.batched.age[0])

    @property
    def limit(self):
        return int(self.batched.limit[0])

    @property
    def fired_at(self):
        return None if self.batched.fired_at[0] < 0 else int(self.batched.fired_at[0])

    @property
    def activations(self):
        return self.batched.activations

    @property
    def babbles(self):
        return self.batched.babbles

    @property
    def rl(self):
        c = self.batched
        if c.rl_problem[0] is None:
            return None
        return SimpleNamespace(
            problem=c.rl_problem[0],
            state=int(c.rl_state[0]),
            action=int(c.rl_action[0]),
            taken=int(c.rl_taken[0]),
            still=int(c.rl_still[0]),
        )


def knowledge_with(
    context: list[int], explore: ExploreSettings | None = None, movable: bool = False, rl: RLSettings | None = None
):
    """One rule <C : ux -> (300, inf) => hx' -> (0, inf)> that succeeds exactly when every
    context variable is > 0 (landmarks at 0 on cx, cy and +-300 on the motors), 100
    activations planted over the four quadrants of (cx, cy). movable: a second rule, for
    cx' -> (0, inf), lets backchaining move cx (into a one-variable Good set)."""
    model = Abstraction(AbstractionConfig(variable_ranges=ARM_BLOCK.ranges(GEOMETRY)), ARM_BLOCK.variables)
    for motor in (UX, UY):
        for value in (-300.0, 300.0):
            model.insert_landmark(motor, value)
    model.insert_landmark(CX, 0.0)
    model.insert_landmark(CY, 0.0)
    spaces = model.spaces
    push = 2 * spaces.values(UX).index(300.0) + 2  # (300, inf)
    model.rules.add(torch.tensor([[UX, push, push]]), torch.tensor([[HX_DOT, *spaces.codes_with_sign(HX_DOT, 1)]]), 0)
    values = torch.zeros(100, perception.N_VARIABLES, dtype=torch.float64)
    values[:, CX] = torch.tensor([1.0, -1.0]).repeat(50)
    values[:, CY] = torch.tensor([1.0, 1.0, -1.0, -1.0]).repeat(25)
    success = (values[:, context] > 0).all(dim=1)[:, None]
    model.rules.record(torch.ones(100, 1, dtype=torch.bool), success, values)
    model.rules.context[0, : len(context)] = torch.tensor(context)
    if movable:
        cx_dot = perception.index("cx_dot")
        model.rules.add(
            torch.tensor([[UX, push, push]]), torch.tensor([[cx_dot, *spaces.codes_with_sign(cx_dot, 1)]]), 0
        )
    knowledge = Knowledge(
        model,
        [UX, UY],
        (GEOMETRY.motor_low, GEOMETRY.motor_high),
        rl or RLSettings(),
        explore or ExploreSettings(babble_probability=0.0),
    )
    return model, knowledge


def state(model, cx: float, cy: float, ux: float = 0.0):
    values = torch.zeros(perception.N_VARIABLES, dtype=torch.float64)
    values[CX], values[CY], values[UX] = cx, cy, ux
    return model.spaces.code(values), values


def goal(model):
    return (HX_DOT, *model.spaces.codes_with_sign(HX_DOT, 1))


def test_an_empty_context_fires_e1_at_once_then_follows_through_and_idles():
    model, knowledge = knowledge_with([])
    controller = OneWorld(knowledge, torch.Generator().manual_seed(0))
    command = controller.act(*state(model, -1.0, -1.0), goal(model), explore=False)
    assert controller.mode is Mode.FIRE and 300 < float(command[0]) <= 1000 and float(command[1]) == 0.0
    codes, values = state(model, -1.0, -1.0, ux=float(command[0]))  # E1: ux entered (300, inf)
    controller.act(codes, values, goal(model), explore=False)
    assert controller.fired_at is not None
    for _ in range(knowledge.explore.follow_through - 1):
        controller.act(codes, values, goal(model), explore=False)
        assert controller.mode is Mode.FIRE
    controller.act(codes, values, goal(model), explore=False)
    assert controller.mode is Mode.FIRE and controller.activations == 2  # idled, then began the next activation


def test_fire_gives_up_when_e1_never_happens():
    model, knowledge = knowledge_with([])
    controller = OneWorld(knowledge, torch.Generator().manual_seed(0))
    codes, values = state(model, -1.0, -1.0)  # ux stays at rest: E1 never happens
    controller.act(codes, values, goal(model), explore=False)
    ages = []
    for _ in range(knowledge.explore.backchain_limit + 1):
        controller.act(codes, values, goal(model), explore=False)
        ages.append(controller.age)
    assert max(ages) == knowledge.explore.backchain_limit and controller.age < knowledge.explore.backchain_limit


def test_one_context_variable_reaches_into_good_then_fires():
    model, knowledge = knowledge_with([CX], movable=True)
    controller = OneWorld(knowledge, torch.Generator().manual_seed(0))
    command = controller.act(*state(model, -1.0, 1.0), goal(model), explore=False)
    assert controller.mode is Mode.REACH and float(command[0]) > 300  # cx rises by pushing right
    controller.act(*state(model, 1.0, 1.0), goal(model), explore=False)  # cx > 0: Good
    assert controller.mode is Mode.FIRE


def test_several_context_variables_take_rl_actions_into_good_and_learn_from_reaching_it():
    model, knowledge = knowledge_with([CX, CY])
    problem = knowledge.problems.get(int(model.rules.uid[0]))
    assert problem is not None and problem.context == [CX, CY]  # posed: |C| = 2, Good non-empty
    controller = OneWorld(knowledge, torch.Generator().manual_seed(0))
    start = state(model, -1.0, -1.0)
    controller.act(*start, None, explore=True)  # training: exploration picks the one rule
    assert controller.mode is Mode.RL and controller.rl.taken == 0 and problem.episodes == 1
    first_state, first_action = controller.rl.state, controller.rl.action
    controller.act(*start, None, explore=True)  # the state has not changed: the action goes on
    assert controller.mode is Mode.RL and controller.rl.still >= 0
    controller.act(*state(model, 1.0, 1.0), None, explore=True)  # now in Good
    assert controller.mode is Mode.FIRE and problem.reached == 1
    assert float(problem.values(first_state)[first_action]) == 1.0  # alpha = 1 / n = 1: Q <- reward


def test_a_plan_aimed_at_e2_keeps_control_on_entering_good():
    """rl.learner = model, rl.reward = e2: the plan brings E1 about itself, so entering Good
    does not hand over to backchaining (the hand would be steered by the chain's best rule,
    not the plan: rung 0 with the babbled landmarks lost every forward push to it)."""
    model, knowledge = knowledge_with([CX, CY], rl=RLSettings(learner="model", reward="e2"))
    controller = OneWorld(knowledge, torch.Generator().manual_seed(0))
    controller.act(*state(model, -1.0, -1.0), goal(model), explore=False)
    assert controller.mode is Mode.RL
    controller.act(*state(model, 1.0, 1.0), goal(model), explore=False)  # Good, E1 not yet happened
    assert controller.mode is Mode.RL


def test_where_the_plan_knows_no_way_on_the_controller_backchains_toward_good():
    """rl.reach_unplanned: the plan has no data (every Q is 0), so from (cx < 0, cy < 0) the
    command moves cx toward the Good cell (cx > 0, cy > 0) through the cx' rule: ux > 300.
    Once an action has value there, the plan's action is taken instead."""
    settings = RLSettings(learner="model", reward="e2", reach_unplanned=True)
    model, knowledge = knowledge_with([CX, CY], movable=True, rl=settings)
    problem = knowledge.problems.get(int(model.rules.uid[0]))
    start = state(model, -1.0, -1.0)
    for seed in range(5):
        command = OneWorld(knowledge, torch.Generator().manual_seed(seed)).act(*start, goal(model), explore=False)
        assert float(command[0]) > 300 and float(command[1]) == 0.0
    spaces = model.spaces
    down = 3 * problem.action_sizes[1] + 0  # ux = 0 (at rest), uy -> (-inf, -300)
    row = problem.row(problem.state(start[0]))
    problem.q[row, down], problem.visits[row, down] = 0.5, 1
    command = OneWorld(knowledge, torch.Generator().manual_seed(0)).act(*start, goal(model), explore=False)
    assert float(command[0]) == 0.0 and float(command[1]) < -300
    assert spaces.values(UX)[1] == 0.0  # code 3 is the landmark 0 (between -300 and 300)


def test_an_rl_episode_ends_after_its_last_action_without_reaching_good():
    model, knowledge = knowledge_with([CX, CY], ExploreSettings(babble_probability=0.0, still_steps=1))
    controller = OneWorld(knowledge, torch.Generator().manual_seed(0))
    outside = [state(model, -1.0, -1.0), state(model, -1.0, 1.0)]  # two cells, neither in Good
    controller.act(*outside[0], None, explore=True)
    problem = knowledge.problems.get(int(model.rules.uid[0]))
    last = RLSettings().max_actions
    for t in range(1, last):  # each step changes the state: one primitive action ends
        controller.act(*outside[t % 2], None, explore=True)
        assert controller.mode is Mode.RL and controller.rl.taken == t and problem.episodes == 1
    controller.act(*outside[last % 2], None, explore=True)
    # the 20th action ended the episode (idle); the controller at once chose the rule again
    assert problem.reached == 0 and problem.episodes == 2 and controller.rl.taken == 0


def test_a_dropped_rule_sends_the_controller_back_to_idle():
    model, knowledge = knowledge_with([CX], movable=True)
    controller = OneWorld(knowledge, torch.Generator().manual_seed(0))
    command = controller.act(*state(model, -1.0, 1.0), goal(model), explore=False)
    assert controller.mode is Mode.REACH and float(command[0]) > 300  # cx rises by pushing right
    model.rules.keep(torch.tensor([False, True]))
    changes = LearningPass(learned=True)  # as a learning pass that dropped the rule reports it
    knowledge.absorb(changes)
    controller.batched.after_learning(changes)
    assert controller.mode is Mode.IDLE
    controller.act(*state(model, -1.0, 1.0), goal(model), explore=False)
    assert controller.mode is Mode.BABBLE  # idle, and with no rule for the goal it babbles


def test_babbling_holds_a_random_command_then_chooses_again():
    model, knowledge = knowledge_with([], ExploreSettings(babble_probability=1.0))
    controller = OneWorld(knowledge, torch.Generator().manual_seed(0))
    codes, values = state(model, -1.0, -1.0)
    first = controller.act(codes, values, None, explore=True).clone()
    assert controller.mode is Mode.BABBLE
    limit = controller.limit
    assert knowledge.explore.babble_hold_min <= limit <= knowledge.explore.babble_hold_max
    for _ in range(limit - 1):
        assert torch.equal(controller.act(codes, values, None, explore=True), first)
    again = controller.act(codes, values, None, explore=True)
    assert controller.mode is Mode.BABBLE and controller.babbles == 2 and not torch.equal(again, first)


def test_rung_0_knowledge_with_the_real_controller_hits_the_block_the_right_way():
    """End to end, the chain the agent uses at evaluation (goal -> rule -> Good -> E1) on
    perfect knowledge (benchmarks.ladder rung 0: Figure 2's landmarks and rules, CPTs
    counted from 20,000 timesteps of scripted strokes), planned from that experience
    (rl.learner = model, rl.reward = e2): >= 0.9 of 30 hard trials. Measured at 20,000 steps:
    0.94 hard / 0.96 uniform on 100 trials (seed 100)."""
    from hydra import compose, initialize_config_dir

    from benchmarks.ladder import perfect_knowledge
    from devlearn import config as project_config
    from devlearn.config import CONF_DIR
    from devlearn.registry import make_learner
    from devlearn.task.evaluator import evaluate

    overrides = [
        "agent=autonomous_2008",
        "seed=100",
        "eval.trials=30",
        "agent.abstraction.rules.state_before_e1=true",
        "agent.rl.learner=model",
        "agent.rl.reward=e2",
    ]
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=overrides)
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    perfect_knowledge(learner, 20_000, seed=100)
    result = evaluate(
        learner, project_config.trials(cfg, "hard"), project_config.world_config(cfg), project_config.task(cfg)
    )
    assert result.success_rate >= 0.9, result.summary()


def test_figure_2c_draws_a_planted_rules_good_cells_where_they_were_planted(tmp_path):
    """The rule planted to succeed exactly when cx > 0 and cy > 0: its one Good cell is drawn
    as the rectangle from (0, 0) up, the others are not outlined, and the PNG is written."""
    from devlearn.pictures import cells_in_good, cpt_cells, draw_cpt

    model, _ = knowledge_with([CX, CY])
    good = cells_in_good(model, 0)
    assert len(good) == 1
    (x_low, x_high), (y_low, y_high) = good[0].tolist()
    assert x_low == 0.0 and y_low == 0.0 and x_high > 0 and y_high > 0
    cells, names, _ = cpt_cells(model, 0)
    assert names == ("cx", "cy")
    assert sum(cell.count for cell in cells) == 100  # every planted activation is in a cell
    assert all(cell.probability < 0.6 for cell in cells if not cell.good and cell.count >= 20)
    path = draw_cpt(model, 0, tmp_path / "cpt.png")
    assert path.stat().st_size > 1000


def test_figure_3_arrows_point_the_way_the_chosen_action_moves_the_hand(tmp_path):
    """In the cell left of and below the planted Good cell, the policy's action ux -> (300,
    inf) with uy at rest is drawn as an arrow along +cx; an action inside the dead zone as no
    arrow; the PNG is written."""
    from devlearn.pictures import draw_policy, policy_arrows

    model, knowledge = knowledge_with([CX, CY])
    problem = knowledge.problems.get(int(model.rules.uid[0]))
    spaces = model.spaces
    push_right = (2 * spaces.values(UX).index(300.0) + 2) * problem.action_sizes[1] + 3  # uy = 0: at rest
    rest = 3 * problem.action_sizes[1] + 3  # ux = 0, uy = 0
    left_low, right_low = problem.state(state(model, -1.0, -1.0)[0]), problem.state(state(model, 1.0, -1.0)[0])
    for s, a in ((left_low, push_right), (right_low, rest)):
        row = problem.row(s)
        problem.q[row, a] = 1.0
        problem.visits[row, a] = 1
    arrows = {arrow.codes: arrow for arrow in policy_arrows(model, problem, GEOMETRY)[0]}
    assert arrows[(0, 0)].direction == (1.0, 0.0) and not arrows[(0, 0)].good
    assert arrows[(2, 0)].direction == (0.0, 0.0)
    assert draw_policy(model, problem, GEOMETRY, tmp_path / "policy.png").stat().st_size > 1000
    # a checkpoint's pictures are logged to wandb as one list, shown at one size: drawn alike
    from PIL import Image

    from devlearn.pictures import draw_cpt

    with Image.open(tmp_path / "policy.png") as policy, Image.open(draw_cpt(model, 0, tmp_path / "cpt.png")) as cpt:
        assert policy.size == cpt.size


def test_a_one_variable_context_gets_a_plan_widened_by_its_siblings_contexts():
    """rl.plan_variables = 2 (model, reward e2): the rule <{cx} : ux -> (300, inf) => hx' ...>
    shares its antecedent with a rule whose context is {cy, cx}; its plan is posed over
    [cx, cy] and the controller takes RL actions for it instead of reaching a cx value. Off
    (0), no problem is posed for the one-variable context."""

    def posed(plan_variables: int):
        settings = RLSettings(learner="model", reward="e2", plan_variables=plan_variables)
        model, knowledge = knowledge_with([CX], movable=True, rl=settings)  # the sibling: cx' -> (0, inf)
        model.rules.context[1, :2] = torch.tensor([CY, CX])
        knowledge.refresh()
        return model, knowledge, knowledge.problems.get(int(model.rules.uid[0]))

    model, knowledge, problem = posed(2)
    assert problem is not None and problem.context == [CX, CY]
    controller = OneWorld(knowledge, torch.Generator().manual_seed(0))
    controller.act(*state(model, -1.0, -1.0), goal(model), explore=False)
    assert controller.mode is Mode.RL and controller.rl.problem is problem
    assert posed(0)[2] is None


def test_a_plan_action_takes_a_random_value_inside_its_cells():
    """Paper 3: the motors' landmarks at -300, 0, 300 make seven values, (-inf, -300), -300,
    (-300, 0), 0, ...; a plan action's command lies inside its action's cells (within the
    motor range [-1000, 1000]), and an interval action takes many values."""
    model, knowledge = knowledge_with([CX, CY])
    problem = knowledge.problems.get(int(model.rules.uid[0]))
    controller = OneWorld(knowledge, torch.Generator().manual_seed(0))
    commands: dict[tuple[int, ...], set[tuple[float, float]]] = {}
    for _ in range(200):
        controller.idle()
        command = controller.act(*state(model, -1.0, -1.0), None, explore=True)
        assert controller.mode is Mode.RL
        codes = tuple(problem.action_codes(controller.rl.action))
        commands.setdefault(codes, set()).add(tuple(command.tolist()))
    assert len(commands) >= 10  # epsilon-greedy over an untrained plan tries many actions
    for codes, values in commands.items():
        for motor, code in enumerate(codes):
            low, high = model.spaces.value_range(problem.motors[motor], code)
            low, high = max(low, -1000.0), min(high, 1000.0)
            assert all(low <= value[motor] <= high for value in values), (codes, values)
    assert [values for codes, values in commands.items() if codes[0] % 2 == 0 and len(values) > 1]


def test_bad_controller_settings_are_refused():
    with pytest.raises(ValueError, match="goal_prior_failures"):
        RLSettings(goal_prior_failures=-1.0)
    with pytest.raises(ValueError, match="competence_window"):
        ExploreSettings(competence_window=0)


def _values(model, ux: float = 0.0, hx_dot: float = 0.0):
    values = torch.zeros(perception.N_VARIABLES, dtype=torch.float64)
    values[UX], values[HX_DOT] = ux, hx_dot
    return model.spaces.code(values), values


def test_a_training_attempt_counts_as_competent_when_e2_follows_the_e1_it_brought_about():
    """explore.competence_progress: the rule <ux -> (300, inf) =>
    hx' -> (0, inf)>; an attempt whose E1 (ux > 300) is followed by the hand starting to move
    right is recorded as a success, one after which the hand stays still as a failure, and an
    evaluation's attempts (explore=False) are not recorded at all."""
    outcomes = {}
    for case, moves in (("moves", True), ("still", False), ("evaluation", True)):
        explore = case != "evaluation"
        model, knowledge = knowledge_with([], ExploreSettings(babble_probability=0.0, competence_progress=True))
        controller = OneWorld(knowledge, torch.Generator().manual_seed(0))
        command = controller.act(*_values(model), goal(model) if not explore else None, explore=explore)
        assert controller.mode is Mode.FIRE
        ux = float(command[0])
        controller.act(*_values(model, ux), None, explore=explore)  # E1: ux entered (300, inf)
        controller.act(*_values(model, ux), None, explore=explore)  # the hand not yet moving
        for _ in range(knowledge.explore.follow_through):
            controller.act(*_values(model, ux, 0.5 if moves else 0.0), None, explore=explore)
        outcomes[case] = knowledge.attempts.get(int(model.rules.uid[0]), [])
    assert outcomes == {"moves": [True], "still": [False], "evaluation": []}


def test_competence_progress_weights_the_rule_whose_success_is_changing():
    """CP_r = |success of the last window attempts - of the window before| (a missing attempt
    counts as a failure): a rule that went from failing to succeeding gets CP 1, a rule that
    always succeeds or always fails gets 0, and the exploration weight adds CP_r to I_r P_r."""
    from devlearn.control.explore import competence_progress, exploration_weights

    assert competence_progress([False] * 10 + [True] * 10, 10) == 1.0
    assert competence_progress([True] * 20, 10) == 0.0 and competence_progress([False] * 20, 10) == 0.0
    assert competence_progress([True, True], 10) == 0.2  # new competence: the window before had none
    assert competence_progress([True] * 20 + [False] * 10, 10) == 1.0  # falling competence counts too
    improvement = torch.tensor([0.1, 0.1], dtype=torch.float64)
    predicted = torch.tensor([0.5, 0.5], dtype=torch.float64)
    plain = exploration_weights(improvement, predicted, 0.001)
    practised = exploration_weights(improvement, predicted, 0.001, torch.tensor([1.0, 0.0], dtype=torch.float64))
    assert plain[0] == plain[1] and torch.allclose(practised, torch.tensor([1.05, 0.05], dtype=torch.float64))


def four_worlds_and_four_one_world_controllers():
    """Planted knowledge with a plan over (cx, cy); one controller of four worlds, and four
    one-world controllers drawing in turn from one generator of the same seed."""
    model, knowledge = knowledge_with([CX, CY], movable=True, rl=RLSettings(reach_unplanned=True))
    batched = Controller(knowledge, torch.Generator().manual_seed(5), 4)
    shared = torch.Generator().manual_seed(5)
    return model, batched, [Controller(knowledge, shared, 1) for _ in range(4)]


def wandering(model, steps: int):
    """Four worlds wandering the (cx, cy) plane: each step's [4, V] codes and values."""
    walk = torch.Generator().manual_seed(1)
    positions = torch.tensor([[-1.0, -1.0], [1.0, 1.0], [-1.0, 1.0], [0.5, -2.0]], dtype=torch.float64)
    for _ in range(steps):
        positions += (torch.rand(4, 2, generator=walk, dtype=torch.float64) - 0.5) * 0.8
        rows = [state(model, float(x), float(y)) for x, y in positions]
        yield torch.stack([r[0] for r in rows]), torch.stack([r[1] for r in rows])


def test_n_worlds_acted_together_are_n_one_world_controllers_in_world_order():
    """The batched controller reads every world at once and makes the decisions in world order
    from one generator: over 60 steps of four worlds wandering the (cx, cy) plane, every command
    and mode equals that of four one-world controllers acting one after another on the same
    generator (the agent's evaluation before it was batched)."""
    model, batched, singles = four_worlds_and_four_one_world_controllers()
    modes = set()
    for codes, values in wandering(model, 60):
        together = batched.act(codes, values, [goal(model)] * 4, explore=False)
        apart = torch.stack(
            [c.act(codes[w : w + 1], values[w : w + 1], [goal(model)], explore=False)[0] for w, c in enumerate(singles)]
        )
        assert torch.equal(together, apart)
        assert batched.mode.tolist() == [int(c.mode[0]) for c in singles]
        modes |= set(batched.mode.tolist())
    assert {Mode.RL, Mode.FIRE} <= modes  # the walk took the worlds through plans and firing


def test_a_stopped_world_rests_and_draws_nothing_until_it_is_idled_again():
    """Worlds whose trials are over (`stop`, the evaluator's finished trials) command rest and
    decide nothing: the worlds still going make the decisions, and draw the numbers, of
    one-world controllers that never had the stopped ones beside them after the stop."""
    model, batched, singles = four_worlds_and_four_one_world_controllers()
    going = [0, 1, 2, 3]
    for t, (codes, values) in enumerate(wandering(model, 60)):
        if t == 20:
            batched.stop([1, 3])
            going = [0, 2]
        together = batched.act(codes, values, [goal(model)] * 4, explore=False)
        for w in going:
            alone = singles[w].act(codes[w : w + 1], values[w : w + 1], [goal(model)], explore=False)[0]
            assert torch.equal(together[w], alone)
        if t >= 20:
            assert batched.mode[[1, 3]].tolist() == [Mode.DONE, Mode.DONE]
            assert not together[[1, 3]].any()
    batched.idle([1])
    batched.act(codes, values, [goal(model)] * 4, explore=False)
    assert batched.mode[1] != Mode.DONE and batched.mode[3] == Mode.DONE


def test_a_plan_keeps_its_variables_while_its_rules_context_lies_within_them_when_asked():
    """rl.keep_plan_variables (rl.plan_variables = 2): the one-variable rule {cx} gets a plan over
    [cx, cy] from its sibling's context {cy, cx}; the sibling's context becomes {hx, cx}. With
    the switch the plan stays over [cx, cy] (the same problem, with what it learned); without,
    it is posed again over [cx, hx]. Once the rule's own context leaves the plan's variables
    ({hx}), the plan goes either way."""
    HX = perception.index("hx")

    def plans(keep: bool) -> list:
        settings = RLSettings(learner="model", reward="e2", plan_variables=2, keep_plan_variables=keep)
        model, knowledge = knowledge_with([CX], movable=True, rl=settings)  # the sibling: cx' -> (0, inf)
        model.rules.context[1, :2] = torch.tensor([CY, CX])
        knowledge.refresh()
        uid = int(model.rules.uid[0])
        first = knowledge.problems.get(uid)
        seen = [first.context]
        model.rules.context[1, :2] = torch.tensor([HX, CX])
        knowledge.refresh()
        seen += [knowledge.problems.get(uid).context, knowledge.problems.get(uid) is first]
        model.rules.context[0, 0] = HX
        knowledge.refresh()
        seen.append(knowledge.problems.get(uid) is first)
        return seen

    assert plans(keep=True) == [[CX, CY], [CX, CY], True, False]
    assert plans(keep=False) == [[CX, CY], [CX, HX], False, False]


def context_searched_on_hx(model) -> list[int]:
    """Rule 0's context after a learning pass over 200 activations that succeed exactly when
    hx > 0 (cx spread, cy fixed): a free search picks {hx}."""
    hx_column = perception.index("hx")
    hx = torch.tensor([1.0, -1.0], dtype=torch.float64).repeat(100)
    values = torch.zeros(200, perception.N_VARIABLES, dtype=torch.float64)
    values[:, hx_column], values[:, CX], values[:, CY] = hx, torch.linspace(-1.0, 1.0, 200), 1.0
    model.rules.record(torch.ones(200, 1, dtype=torch.bool), (hx > 0)[:, None], values)
    model.rules.since_search[:] = model.config.rules.search_every
    model.learn()
    return model.rules.context_of(0)


def test_a_rule_whose_plan_brought_e1_about_learns_its_context_among_the_plans_variables_when_asked():
    """contexts.within_plan: the rule {cx, cy} has a plan over [cx, cy]; its activations now
    succeed exactly when hx > 0, so a context search alone would pick {hx}. Once its plan has
    ended an episode at E1 (reached), the search keeps to the plan's variables; before that,
    or without the switch, the context becomes {hx}."""
    HX = perception.index("hx")

    def context_after_a_pass(within_plan: bool, reached: int) -> list[int]:
        model, knowledge = knowledge_with([CX, CY], rl=RLSettings(learner="model", reward="e2"))
        model.config.contexts.within_plan = within_plan
        model.insert_landmark(HX, 0.0)
        uid = int(model.rules.uid[0])
        knowledge.refresh()
        knowledge.problems.get(uid).reached = reached
        knowledge.refresh()
        assert model.plan_variables == ({uid: frozenset({CX, CY})} if within_plan and reached else {})
        return context_searched_on_hx(model)

    assert context_after_a_pass(within_plan=False, reached=1) == [HX]
    assert context_after_a_pass(within_plan=True, reached=0) == [HX]
    assert context_after_a_pass(within_plan=True, reached=1) == [CX, CY]  # kept: no context in its space gains more


def test_a_rule_whose_context_empties_under_an_rl_episode_ends_the_action_without_error():
    """A learning pass may leave a rule with no context while a world is in its RL episode (the
    world keeps the plan it started with); reaching toward Good from no context variable is not
    tried: the next action is the plan's own, no error."""
    settings = RLSettings(learner="model", reward="e2", reach_unplanned=True)
    model, knowledge = knowledge_with([CX, CY], rl=settings)
    controller = OneWorld(knowledge, torch.Generator().manual_seed(0))
    codes, values = state(model, -1.0, -1.0)
    controller.act(codes, values, None, explore=True)
    assert controller.mode is Mode.RL
    succeeding = torch.ones(200, 1, dtype=torch.bool)
    model.rules.record(succeeding, succeeding, values[None].repeat(200, 1))  # now it succeeds anywhere
    model.rules.context[0, :] = -1
    knowledge.refresh()
    assert knowledge.contexts[0] == [] and len(knowledge.tables.good_cells(0)) == 1  # one cell, Good
    for _ in range(knowledge.explore.still_steps + 2):  # the hand stands still: the action ends
        controller.act(codes, values, None, explore=True)
    assert controller.mode is Mode.RL and controller.rl.taken >= 1


def test_a_motion_action_moves_by_the_motor_whose_rule_succeeds_in_this_pose():
    """rl.actions motions, planted: two rules bring about cx' -> (0, inf), `<{hy} : ux -> (300,
    inf) => cx' ...>` succeeding where hy > 0 and `<{hy} : uy -> (300, inf) => cx' ...>` where
    hy < 0 (what a motor does depends on the pose). The plan over (cx, cy) acts by (cx', cy');
    its action "cx' up, cy' still" is carried out by ux above and by uy below, and anew when
    the pose crosses over in the middle of the action."""
    from devlearn.control.explore import _Step
    from devlearn.control.rl_problem import RLProblem

    HY, CX_DOT, CY_DOT = perception.indices(["hy", "cx_dot", "cy_dot"])
    model = Abstraction(AbstractionConfig(variable_ranges=ARM_BLOCK.ranges(GEOMETRY)), ARM_BLOCK.variables)
    for motor in (UX, UY):
        for value in (-300.0, 300.0):
            model.insert_landmark(motor, value)
    model.insert_landmark(HY, 0.0)
    spaces = model.spaces
    push = 2 * spaces.values(UX).index(300.0) + 2  # (300, inf)
    up = spaces.codes_with_sign(CX_DOT, 1)
    model.rules.add(torch.tensor([[UX, push, push], [UY, push, push]]), torch.tensor([[CX_DOT, *up]] * 2), 0)
    values = torch.zeros(200, perception.N_VARIABLES, dtype=torch.float64)
    values[:, HY] = torch.tensor([1.0, -1.0]).repeat(100)
    success = torch.stack([values[:, HY] > 0, values[:, HY] < 0], dim=1)
    model.rules.record(torch.ones(200, 2, dtype=torch.bool), success, values)
    model.rules.context[:, :1] = HY
    settings = RLSettings(learner="model", reward="e2", actions="motions")
    knowledge = Knowledge(
        model, [UX, UY], (GEOMETRY.motor_low, GEOMETRY.motor_high), settings, ExploreSettings(babble_probability=0.0)
    )
    controller = Controller(knowledge, torch.Generator().manual_seed(0), 2)
    problem = RLProblem(7, [CX, CY], [3, 3], [CX_DOT, CY_DOT], [3, 3], settings, by_motion=True)
    right = 2 * 3 + 1  # cx' up, cy' still
    assert problem.action_codes(right) == [2, 1]  # cx' in (0, inf), cy' at 0

    def world_states(*hy):
        rows = torch.zeros(len(hy), perception.N_VARIABLES, dtype=torch.float64)
        rows[:, HY] = torch.tensor(hy, dtype=torch.float64)
        return _Step(knowledge, spaces.code(rows), rows)

    step = world_states(1.0, -1.0)
    commands = [controller._motion_command(w, problem, right, step) for w in range(2)]
    assert commands[0][0] > 300 and commands[0][1] == 0.0  # above: ux
    assert commands[1][1] > 300 and commands[1][0] == 0.0  # below: uy
    controller._take(0, problem, 0, right, 0, 0, step, explore=False)
    controller._take(1, problem, 0, right, 0, 0, step, explore=False)
    controller.mode[:], controller.rule[:] = Mode.RL, 0
    before = controller.command.copy()
    decide = {}
    crossed = world_states(-1.0, -1.0)  # world 0's hand crosses below; world 1 stays
    controller._rl_reads(np.arange(2), controller.rule, crossed, False, decide)
    assert decide == {0: "move"}
    controller._keep_moving(0, problem, crossed)
    assert controller.command[0][1] > 300 and controller.command[0][0] == 0.0
    assert (controller.command[1] == before[1]).all()


@pytest.mark.parametrize("avoid", [False, True])
def test_an_action_that_moved_nothing_is_not_taken_again_from_the_same_state_when_asked(avoid):
    """explore.avoid_stuck, planted: the plan's best action from (cx < 0, cy < 0) is "down"
    (Q 0.5), but here it moves nothing (the hand stands at a limit). Once it has stood still
    for still_steps, the greedy plan takes it again without the switch (the trap), and with it
    the next best ("right", Q 0.4), until the state changes."""
    settings = RLSettings(learner="model", reward="e2")
    explore = ExploreSettings(babble_probability=0.0, avoid_stuck=avoid)
    model, knowledge = knowledge_with([CX, CY], explore, rl=settings)
    problem = knowledge.problems.get(int(model.rules.uid[0]))
    start = state(model, -1.0, -1.0)
    down, right = 3 * problem.action_sizes[1] + 0, 6 * problem.action_sizes[1] + 3  # uy < -300; ux > 300
    row = problem.row(problem.state(start[0]))
    problem.q[row, down], problem.q[row, right] = 0.5, 0.4
    controller = OneWorld(knowledge, torch.Generator().manual_seed(0))
    controller.act(*start, goal(model), explore=False)
    assert controller.mode is Mode.RL and controller.rl.action == down
    for _ in range(explore.still_steps + 1):  # nothing moves: the action ends, still
        controller.act(*start, goal(model), explore=False)
    assert controller.mode is Mode.RL and controller.rl.taken == 1
    assert controller.rl.action == (right if avoid else down)
    if avoid:
        for _ in range(explore.still_steps + 1):  # "right" moves nothing either: the third best, untried
            controller.act(*start, goal(model), explore=False)
        assert controller.rl.action not in (down, right)
        controller.act(*state(model, 1.0, -1.0), goal(model), explore=False)  # the state changed: all again
        assert controller.batched.rl_stuck[0] == frozenset()


@pytest.mark.parametrize("avoid", [False, True])
def test_an_action_that_ran_its_time_out_in_the_same_state_is_not_taken_again_when_asked(avoid):
    """explore.avoid_stuck, planted: the best action from (cx < 0, cy < 0), "down" (Q 0.5),
    moves the hand every step but never out of the cell (a serial arm folding toward its base).
    After max_action_steps the action ends in the state it began in: without the switch the
    greedy plan takes it again, with it the next best ("right", Q 0.4)."""
    settings = RLSettings(learner="model", reward="e2")
    explore = ExploreSettings(babble_probability=0.0, avoid_stuck=avoid, max_action_steps=6)
    model, knowledge = knowledge_with([CX, CY], explore, rl=settings)
    problem = knowledge.problems.get(int(model.rules.uid[0]))
    down, right = 3 * problem.action_sizes[1] + 0, 6 * problem.action_sizes[1] + 3  # uy < -300; ux > 300
    row = problem.row(problem.state(state(model, -1.0, -1.0)[0]))
    problem.q[row, down], problem.q[row, right] = 0.5, 0.4
    controller = OneWorld(knowledge, torch.Generator().manual_seed(0))
    controller.act(*state(model, -1.0, -1.0), goal(model), explore=False)
    assert controller.mode is Mode.RL and controller.rl.action == down
    for t in range(1, explore.max_action_steps + 1):  # the hand moves on down, in the same cell
        controller.act(*state(model, -1.0, -1.0 - t), goal(model), explore=False)
    assert controller.mode is Mode.RL and controller.rl.taken == 1
    assert controller.rl.action == (right if avoid else down)
