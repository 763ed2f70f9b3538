"""Options learned from all experience (devlearn/control/options.py) and the RL problems' life
cycle: planted grids for value iteration, the real world for the transition model."""

import pytest
import torch

from devlearn.control import options
from devlearn.control.explore import Knowledge
from devlearn.control.rl_problem import RLProblem, RLSettings
from devlearn.model.abstraction import Abstraction, AbstractionConfig, LearningPass
from devlearn.model.babble import babble
from devlearn.qualitative import cells
from devlearn.world import perception
from devlearn.world.arm_block import ARM_BLOCK
from devlearn.world.physics import Geometry, load_model
from devlearn.world.world import WorldConfig

SIDE = 6  # a 6 x 6 grid of cells; actions: one code per motor, 0 = minus, 1 = rest, 2 = plus


class GoodCells:
    """What `plan` reads of a rule's CPT: its Good cells."""

    def __init__(self, good: torch.Tensor):
        self.good = good

    def good_mask(self, rule: int) -> torch.Tensor:
        return self.good


def grid_step(state: int, action: int, generator: torch.Generator) -> int:
    """The planted world: each motor moves its coordinate by one cell with probability 0.3 a
    step (0.7 stays: time inside a cell), walls at the edges."""
    x, y = divmod(state, SIDE)
    dx, dy = divmod(action, 3)
    if float(torch.rand((), generator=generator)) < 0.3:
        x = min(max(x + dx - 1, 0), SIDE - 1)
    if float(torch.rand((), generator=generator)) < 0.3:
        y = min(max(y + dy - 1, 0), SIDE - 1)
    return x * SIDE + y


def planted_problem(steps: int, seed: int, outcome_cells: dict[int, int] | None = None) -> RLProblem:
    """A problem over the grid whose model has seen `steps` random-action timesteps; with
    outcome_cells {cell: outcome}, entering such a cell is the rule's E1 with that outcome."""
    problem = RLProblem(0, [0, 1], [SIDE, SIDE], [2, 3], [3, 3], RLSettings(learner="model"))
    generator = torch.Generator().manual_seed(seed)
    states, actions, following = [], [], []
    state = 0
    for _ in range(steps):
        action = int(torch.randint(9, (), generator=generator))
        after = grid_step(state, action, generator)
        states.append(state), actions.append(action)
        if outcome_cells and after in outcome_cells:
            following.append(problem.n_states + outcome_cells[after])
            after = int(torch.randint(problem.n_states, (), generator=generator))  # placed afresh
        else:
            following.append(after)
        state = after
    problem.model.add(torch.tensor(states), torch.tensor(actions), torch.tensor(following), problem.n_states, 9)
    return problem


def greedy_trials(problem: RLProblem, done, trials: int = 200, seed: int = 1) -> float:
    """Share of greedy runs from random cells that end `done` within 20 primitive actions."""
    generator = torch.Generator().manual_seed(seed)
    reached = 0
    for _ in range(trials):
        state = int(torch.randint(problem.n_states, (), generator=generator))
        for _ in range(20):
            if done(state) is not None:
                break
            action = problem.choose(state, explore=False, generator=generator)
            after = state
            for _ in range(100):  # held until the state changes (paper 3)
                after = grid_step(after, action, generator)
                if after != state:
                    break
            state = after
        reached += done(state) is True
    return reached / trials


def test_value_iteration_on_a_planted_grid_reaches_good():
    problem = planted_problem(20_000, seed=0)
    good = torch.zeros(problem.n_states, dtype=torch.bool)
    good[SIDE * SIDE - 1] = True  # the far corner
    options.plan([problem], GoodCells(good), {0: 0}, gamma=0.98, iterations=30, reward="good")
    rate = greedy_trials(problem, lambda s: True if good[s] else None)
    assert rate >= 0.95, rate
    # a rest action (both motors at code 1) never moves: the plan never chooses it
    assert all(problem.choose(s, False, torch.Generator()) != 4 for s in range(problem.n_states - 1))


def test_value_iteration_solves_the_docstrings_equation_on_a_planted_grid():
    """The sweeps (sparse, on every problem at once) against the equation itself, dense: Q(s, a)
    = sum_{s' != s} p(s' | s, a) target(s') / (1 - g p(s | s, a)), target = 1 in Good, else
    g max_a Q(s', a); two problems planned together, each as if alone."""
    first, second = planted_problem(3_000, seed=3), planted_problem(500, seed=4)
    second.rule_uid = 1
    good = torch.zeros(first.n_states, dtype=torch.bool)
    good[[SIDE * SIDE - 1, 2]] = True
    gamma, n, a = 0.98, first.n_states, first.n_actions
    options.plan([first, second], GoodCells(good), {0: 0, 1: 1}, gamma, 30, "good")
    for problem in (first, second):
        states, actions, after = problem.model.decode(n, a)
        counts = torch.zeros(n, a, n, dtype=torch.float64)
        counts.index_put_((states, actions, after), problem.model.counts, accumulate=True)
        seen = counts.sum(-1) > 0
        p = counts / counts.sum(-1, keepdim=True).clamp(min=1)
        stay = p[torch.arange(n), :, torch.arange(n)]  # [S, A] p(s | s, a)
        leave = p * (1 - torch.eye(n, dtype=torch.float64))[:, None, :]
        value = torch.zeros(n, dtype=torch.float64)
        for _ in range(30):
            target = torch.where(good, 1.0, gamma * value)
            q = (leave * target).sum(-1) / (1 - gamma * stay)
            value = torch.where(seen.any(1), torch.where(seen, q, 0.0).amax(1), 0.0)
        for state in range(n):
            if seen[state].any():
                planned = problem.values(state)
                assert torch.allclose(planned[seen[state]], q[state][seen[state]], atol=1e-12), state


def test_a_model_that_only_ever_stayed_plans_nothing():
    """Every transition seen stayed in its cell (held, an action is worth only a way out): each
    pair's Q is 0, with no way out to sum over."""
    problem = RLProblem(0, [0, 1], [SIDE, SIDE], [2, 3], [3, 3], RLSettings(learner="model"))
    problem.model.add(torch.tensor([0, 0, 7]), torch.tensor([4, 1, 2]), torch.tensor([0, 0, 7]), problem.n_states, 9)
    options.plan([problem], GoodCells(torch.ones(problem.n_states, dtype=torch.bool)), {0: 0}, 0.98, 30, "e2")
    assert problem.values(0).tolist() == [0.0] * 9 and problem.values(7).dtype == torch.float64


def test_a_plan_aimed_at_e2_goes_round_a_failing_cell():
    """reward e2: entering the corner is E1 followed by E2 (success), entering the cell on the
    straight diagonal next to it is E1 without E2. The plan reaches the corner and passes
    the failing cell by; with reward 'good' on the same model it does not know to."""
    corner, trap = SIDE * SIDE - 1, (SIDE - 2) * SIDE + (SIDE - 2)
    problem = planted_problem(40_000, seed=0, outcome_cells={corner: 1, trap: 0})
    options.plan([problem], GoodCells(torch.zeros(problem.n_states, dtype=torch.bool)), {0: 0}, 0.98, 30, "e2")
    outcome = {corner: True, trap: False}
    rate = greedy_trials(problem, lambda s: outcome.get(s))
    assert rate >= 0.95, rate
    # reward "good": both cells where E1 happens are Good (Good says nothing of the way in), so
    # the plan takes whichever is nearer, and the trap lies on the way to the corner
    blind = planted_problem(40_000, seed=0)
    good = torch.zeros(blind.n_states, dtype=torch.bool)
    good[[corner, trap]] = True
    options.plan([blind], GoodCells(good), {0: 0}, 0.98, 30, "good")
    blind_rate = greedy_trials(blind, lambda s: outcome.get(s))
    assert blind_rate <= rate - 0.3, (blind_rate, rate)


def test_prior_failures_trusts_a_tried_way_over_one_lucky_transition():
    """rl.goal_prior_failures: from one cell, action 8 was seen once and led to E1 then E2; action
    2 was seen 10 times, E1 then E2 in 9 of them. The counts alone take the lucky one (1.0
    against 0.9); one phantom failure per (s, a) takes the tried way (1/2 against 9/11).
    On the planted grid the plan still reaches Good with it."""
    problem = RLProblem(0, [0, 1], [SIDE, SIDE], [2, 3], [3, 3], RLSettings(learner="model"))
    success, failure = problem.n_states + 1, problem.n_states
    problem.model.add(
        torch.zeros(11, dtype=torch.long),
        torch.tensor([8] + [2] * 10),
        torch.tensor([success] + [success] * 9 + [failure]),
        problem.n_states,
        9,
    )
    no_good = GoodCells(torch.zeros(problem.n_states, dtype=torch.bool))
    options.plan([problem], no_good, {0: 0}, 0.98, 30, "e2")
    assert problem.choose(0, False, torch.Generator()) == 8
    options.plan([problem], no_good, {0: 0}, 0.98, 30, "e2", prior_failures=1.0)
    assert problem.choose(0, False, torch.Generator()) == 2
    assert float(problem.values(0)[2]) == pytest.approx(9 / 11)
    assert float(problem.values(0)[8]) == pytest.approx(1 / 2)

    grid = planted_problem(20_000, seed=0)
    good = torch.zeros(grid.n_states, dtype=torch.bool)
    good[SIDE * SIDE - 1] = True
    options.plan([grid], GoodCells(good), {0: 0}, 0.98, 30, "good", prior_failures=1.0)
    assert greedy_trials(grid, lambda s: True if good[s] else None) >= 0.95


def test_a_goal_prior_below_zero_is_refused():
    with pytest.raises(ValueError, match="rl.goal_prior_failures must be >= 0, got -1.0"):
        RLSettings(goal_prior_failures=-1.0)


def _hand_cells(hand_landmarks):
    """A frozen abstraction with the motors' landmarks at +-300 and the hand's (hx, hy) at
    `hand_landmarks`; returns it and a maker of model-learned problems over the hand's cells."""
    geometry = Geometry.from_model(load_model())
    config = AbstractionConfig(variable_ranges=ARM_BLOCK.ranges(geometry))
    model = Abstraction(config, ARM_BLOCK.variables)
    model.learning = False
    hx, hy, ux, uy = perception.indices(["hx", "hy", "ux", "uy"])
    for motor in (ux, uy):
        for value in (-300.0, 300.0):
            model.insert_landmark(motor, value)
    for variable in (hx, hy):
        for value in hand_landmarks:
            model.insert_landmark(variable, value)
    sizes = model.spaces.n_values()

    def problem():
        return RLProblem(
            0,
            [hx, hy],
            [int(sizes[hx]), int(sizes[hy])],
            [ux, uy],
            [int(sizes[ux]), int(sizes[uy])],
            RLSettings(learner="model"),
        )

    return model, problem


def test_a_transition_model_learned_from_babbling_predicts_the_hand_cells():
    """A problem over (hx, hy) with landmarks at -5, 0, 5, its model fed by 40,000 babbling
    timesteps. On 10,000 more, wherever the hand changed cell under a command the model has
    seen leave that cell >= 5 times: the cell it entered had probability >= 0.05 under the
    model (given that the hand leaves) in >= 90% of the changes, and under a command that
    moves one motor only (the other inside the dead zone) it was the model's likeliest
    next cell in >= 75% (a guess among the 3-4 cells next to it: about 30%). Measured: 92%
    and 82%. The rest is real: the way out of a cell depends on where in it the hand is (a
    thin landmark cell is entered at one step's phase and jumped over at another)."""
    model, hand_problem = _hand_cells((-5.0, 0.0, 5.0))
    hx, hy, ux, uy = perception.indices(["hx", "hy", "ux", "uy"])
    sizes = model.spaces.n_values()
    problem = hand_problem()
    no_rules = torch.zeros(0, dtype=torch.bool)

    def count(changes):
        if changes.stream is not None:
            stream = changes.stream
            options.observe([problem], {0: 0}, no_rules, stream.codes, stream.activated, stream.succeeded, False)

    babble(model, ARM_BLOCK.training_world(WorldConfig(), 0), 40_000, seed=0, learned=count)
    chunks = []
    babble(
        model,
        ARM_BLOCK.training_world(WorldConfig(), 1),
        10_000,
        seed=1,
        learned=lambda changes: changes.stream is not None and chunks.append(changes.stream.codes),
    )
    known_states, known_actions, known_next = problem.model.decode(problem.n_states, problem.n_actions)
    dead_zone = 2  # the code of (-300, 300) on each motor
    likely = changes = single = single_right = 0
    for codes in chunks:
        states = codes[:, hx] * int(sizes[hy]) + codes[:, hy]
        actions = codes[:-1, ux] * int(sizes[uy]) + codes[:-1, uy]
        for t in (states[1:] != states[:-1]).nonzero().reshape(-1).tolist():
            mine = (known_states == states[t]) & (known_actions == actions[t])
            counts, following = problem.model.counts[mine], known_next[mine]
            moving = following != states[t]
            if counts[moving].sum() < 5:  # the model has seen too few ways out of here to say
                continue
            changes += 1
            # the model's chance of that cell, given that the hand leaves this one
            likely += float(counts[following == states[t + 1]].sum() / counts[moving].sum()) >= 0.05
            if (codes[t, ux] == dead_zone) != (codes[t, uy] == dead_zone) and moving.any():
                single += 1
                single_right += int(following[moving][counts[moving].argmax()]) == int(states[t + 1])
    assert likely >= 200 and likely / changes >= 0.9, (likely, changes)
    assert single >= 30 and single_right / single >= 0.75, (single_right, single)


def _rule_with_context(model, context):
    ux, hx_dot = perception.indices(["ux", "hx_dot"])
    push = 2 * model.spaces.values(ux).index(300.0) + 2
    model.rules.add(
        torch.tensor([[ux, push, push]]), torch.tensor([[hx_dot, *model.spaces.codes_with_sign(hx_dot, 1)]]), 0
    )
    values = torch.zeros(100, perception.N_VARIABLES, dtype=torch.float64)
    values[:, context[0]] = torch.tensor([1.0, -1.0]).repeat(50)
    model.rules.record(torch.ones(100, 1, dtype=torch.bool), (values[:, context[0]] > 0)[:, None], values)
    model.rules.context[-1, : len(context)] = torch.tensor(context)


def test_rl_problems_are_posed_reposed_on_a_new_context_and_gone_with_their_rule():
    geometry = Geometry.from_model(load_model())
    model = Abstraction(AbstractionConfig(variable_ranges=ARM_BLOCK.ranges(geometry)), ARM_BLOCK.variables)
    cx, cy, d, ux, uy = perception.indices(["cx", "cy", "d", "ux", "uy"])
    for motor in (ux, uy):
        model.insert_landmark(motor, 300.0)
    model.insert_landmark(cx, 0.0)
    model.insert_landmark(cy, 0.0)
    _rule_with_context(model, [cx])  # one context variable: no RL problem (backchaining does it)
    knowledge = Knowledge(model, [ux, uy], (-1000.0, 1000.0), RLSettings(), _explore())
    assert len(knowledge.problems) == 0
    model.rules.context[0, :2] = torch.tensor([cx, cy])  # two: posed over Q(cx) x Q(cy)
    knowledge.refresh()
    uid = int(model.rules.uid[0])
    first = knowledge.problems.get(uid)
    assert first is not None and first.context == [cx, cy] and first.n_states == 9
    knowledge.refresh()
    assert knowledge.problems.get(uid) is first and knowledge.problems.generated == 1  # kept while the context is
    model.rules.context[0, :2] = torch.tensor([cx, d])
    knowledge.refresh()
    second = knowledge.problems.get(uid)
    assert second is not first and second.context == [cx, d] and knowledge.problems.generated == 2
    knowledge.absorb(LearningPass(insertions=[model.insert_landmark(cx, 2.0)]))  # the problem's axis splits at once
    assert second.state_sizes == [5, 3]
    model.rules.keep(torch.zeros(1, dtype=torch.bool))
    knowledge.refresh()
    assert len(knowledge.problems) == 0


@pytest.mark.parametrize("goal_prior_failures", [0.0, 1.0, 3.0])
def test_the_plans_for_a_goal_hold_the_goal_prior_and_the_exploring_plans_none(goal_prior_failures):
    """One (s, a) seen twice, E1 then E2 both times: exploring, Q = 1; acting for a goal, its
    goal plan's Q = 2 / (2 + rl.goal_prior_failures), the exploring plan still Q = 1."""
    geometry = Geometry.from_model(load_model())
    model = Abstraction(AbstractionConfig(variable_ranges=ARM_BLOCK.ranges(geometry)), ARM_BLOCK.variables)
    cx, cy, ux, uy = perception.indices(["cx", "cy", "ux", "uy"])
    for variable, landmark in ((ux, 300.0), (uy, 300.0), (cx, 0.0), (cy, 0.0)):
        model.insert_landmark(variable, landmark)
    _rule_with_context(model, [cx, cy])
    settings = RLSettings(learner="model", reward="e2", goal_prior_failures=goal_prior_failures)
    knowledge = Knowledge(model, [ux, uy], (-1000.0, 1000.0), settings, _explore())
    problem = knowledge.problems.get(int(model.rules.uid[0]))
    problem.model.add(
        torch.tensor([0, 0]),
        torch.tensor([3, 3]),
        torch.tensor([problem.n_states + 1] * 2),
        problem.n_states,
        problem.n_actions,
    )
    knowledge.refresh()
    assert float(problem.values(0)[3]) == 1.0
    assert knowledge.policy(problem, for_goals=False) is problem
    for_goal = knowledge.policy(problem, for_goals=True)
    assert float(for_goal.values(0)[3]) == pytest.approx(2 / (2 + goal_prior_failures))
    assert (for_goal is problem) == (goal_prior_failures == 0.0)
    assert float(problem.values(0)[3]) == 1.0  # the exploring plan, untouched


def test_cells_reorder_moves_each_digit_and_leaves_its_input_alone():
    """cells.reorder on a 3 x 4 x 5 grid: every cell's codes come back in the new order, and the
    caller's tensor of cells is as it was (an in-place //= once divided it down to zeros)."""
    sizes, order = [3, 4, 5], [2, 0, 1]
    index = torch.arange(60)
    moved = cells.reorder(index, sizes, order)
    assert torch.equal(index, torch.arange(60))
    for old, new in zip(index.tolist(), moved.tolist()):
        codes = cells.cell_codes(old, sizes)
        assert cells.cell_codes(new, [sizes[i] for i in order]) == [codes[i] for i in order]
    assert sorted(moved.tolist()) == list(range(60))


def test_a_plan_over_its_variables_in_another_order_is_the_same_plan():
    """rl.keep_reordered: the planted grid's problem, planned, then its axes swapped: every
    cell's Q is where the swapped cell is, its model planned again gives the same values, and
    the agent keeps the problem (with its model) when a rule's context comes back reordered,
    where it used to pose a new one from nothing."""
    problem = planted_problem(20_000, seed=0, outcome_cells={SIDE * SIDE - 1: 1, 7: 0})
    no_good = GoodCells(torch.zeros(problem.n_states, dtype=torch.bool))
    options.plan([problem], no_good, {0: 0}, 0.98, 30, "e2")
    before = {(x, y): problem.values(x * SIDE + y).clone() for x in range(SIDE) for y in range(SIDE)}
    transitions = float(problem.model.counts.sum())
    problem.reorder([1, 0])
    assert problem.context == [1, 0] and float(problem.model.counts.sum()) == transitions
    for replanned in (False, True):
        if replanned:
            options.plan([problem], no_good, {0: 0}, 0.98, 30, "e2")
        for (x, y), values in before.items():
            assert torch.allclose(problem.values(y * SIDE + x), values), (x, y, replanned)
    with pytest.raises(ValueError, match="reordering"):
        problem.reorder([0, 2])

    geometry = Geometry.from_model(load_model())
    for keep in (False, True):
        model = Abstraction(AbstractionConfig(variable_ranges=ARM_BLOCK.ranges(geometry)), ARM_BLOCK.variables)
        cx, cy, ux, uy = perception.indices(["cx", "cy", "ux", "uy"])
        for variable, landmark in ((ux, 300.0), (uy, 300.0), (cx, 0.0), (cy, 0.0)):
            model.insert_landmark(variable, landmark)
        _rule_with_context(model, [cx, cy])
        knowledge = Knowledge(model, [ux, uy], (-1000.0, 1000.0), RLSettings(keep_reordered=keep), _explore())
        first = knowledge.problems.get(int(model.rules.uid[0]))
        first.model.add(torch.tensor([1]), torch.tensor([3]), torch.tensor([5]), first.n_states, first.n_actions)
        model.rules.context[0, :2] = torch.tensor([cy, cx])
        knowledge.refresh()
        now = knowledge.problems.get(int(model.rules.uid[0]))
        assert now.context == [cy, cx] and (now is first) == keep
        # (cx, cy) codes (0, 1) -> (1, 2) is (cy, cx) codes (1, 0) -> (2, 1)
        assert now.model.decode(9, now.n_actions)[0].tolist() == ([3] if keep else [])


def test_a_plan_given_up_for_another_context_is_taken_back_when_the_context_returns():
    """rl.shelve_plans: a rule's plan over (cx, cy) holds one transition; its context flips to
    (cx, d), which poses a new problem, and a landmark on cx (5.0) comes meanwhile; then the
    context returns as (cy, cx). With the switch the rule takes its first problem back, its
    transition renumbered through the landmark and reordered; without, it starts from nothing.
    The shelf goes with its rule."""
    geometry = Geometry.from_model(load_model())
    cx, cy, d, ux, uy = perception.indices(["cx", "cy", "d", "ux", "uy"])
    for shelve in (False, True):
        model = Abstraction(AbstractionConfig(variable_ranges=ARM_BLOCK.ranges(geometry)), ARM_BLOCK.variables)
        for variable, landmark in ((ux, 300.0), (uy, 300.0), (cx, 0.0), (cy, 0.0), (d, 1.0)):
            model.insert_landmark(variable, landmark)
        _rule_with_context(model, [cx, cy])
        settings = RLSettings(keep_reordered=True, shelve_plans=shelve)
        knowledge = Knowledge(model, [ux, uy], (-1000.0, 1000.0), settings, _explore())
        uid = int(model.rules.uid[0])
        first = knowledge.problems.get(uid)
        # (cx, cy) codes (0, 1) -> (1, 2)
        first.model.add(torch.tensor([1]), torch.tensor([3]), torch.tensor([5]), first.n_states, first.n_actions)
        model.rules.context[0, :2] = torch.tensor([cx, d])
        knowledge.refresh()
        assert knowledge.problems.get(uid) is not first and knowledge.problems.get(uid).context == [cx, d]
        knowledge.absorb(LearningPass(insertions=[model.insert_landmark(cx, 5.0)]))  # cx's (0, inf) split: 5 values
        model.rules.context[0, :2] = torch.tensor([cy, cx])
        knowledge.refresh()
        back = knowledge.problems.get(uid)
        assert back.context == [cy, cx] and back.state_sizes == [3, 5] and (back is first) == shelve
        # (cy, cx) codes (1, 0) -> (2, 1) over sizes [3, 5]
        assert back.model.decode(15, back.n_actions)[0].tolist() == ([5] if shelve else [])
        assert back.model.decode(15, back.n_actions)[2].tolist() == ([11] if shelve else [])
        assert len(knowledge.problems.shelf) == int(shelve)  # (cx, d)'s plan, given up in its turn
        saved = knowledge.problems.state_dict()
        knowledge.problems.load_state_dict(saved)  # a checkpoint keeps the shelf
        assert [p.context for p in knowledge.problems.shelf.values()] == ([[cx, d]] if shelve else [])
        model.rules.keep(torch.zeros(1, dtype=torch.bool))
        knowledge.refresh()
        assert len(knowledge.problems) == 0 and len(knowledge.problems.shelf) == 0


def _explore():
    from devlearn.control.explore import ExploreSettings

    return ExploreSettings()


def test_a_landmark_renumbers_the_model_and_drops_what_crossed_the_split_cell():
    """States (x, y) of 3 x 3 cells; a landmark splits x's value 1 into three. Transitions that
    neither start nor end in x = 1 keep their counts under the new numbers; the others go."""
    from devlearn.qualitative.quantity_space import QuantitySpaces

    spaces = QuantitySpaces(1, torch.tensor([1e-6]))
    spaces.insert(0, 0.0)  # x: codes 0 (< 0), 1 (= 0), 2 (> 0)
    model = options.TransitionModel()
    # (x, y) -> cell x * 3 + y; action 0; transitions (0,0)->(2,0), (0,0)->(1,0), (2,2)->(2,1), (0,1)->E1 success
    states, following = torch.tensor([0, 0, 8, 1]), torch.tensor([6, 3, 7, 9 + 1])
    model.add(states, torch.zeros(4, dtype=torch.long), following, 9, 1)
    model.add(torch.tensor([0]), torch.tensor([0]), torch.tensor([6]), 9, 1)  # (0,0)->(2,0) twice
    insertion = spaces.insert(0, 0.5)  # splits code 2, (0, inf): x now 0, 1, 2, 3, 4
    assert insertion.split_code == 2
    model.remap(insertion, 0, True, [3, 3], [1])
    got = dict(zip(zip(*[t.tolist() for t in model.decode(15, 1)]), model.counts.tolist()))
    # kept: (0,1) -> E1 success (now s' = 15 + 1); dropped: everything touching old x = 2
    # and (0,0) -> (1,0) stays ((1,0) is x = 1: not the split value) -> new numbering (1,0) = 3
    assert got == {(0, 0, 3): 1.0, (1, 0, 16): 1.0}, got


def test_inherited_splits_hand_the_split_cells_transitions_to_its_three_new_cells():
    """rl.inherit_splits: the same planted transitions as above, split the same way, but the
    transitions through old x = 2 go to the new cells: a way out of it from each of its three
    new cells, a stay within its column in the same new cell, a way into it from below to the
    low new cell. Split on the action axis, each new action does what the old one did."""
    from devlearn.qualitative.quantity_space import QuantitySpaces

    spaces = QuantitySpaces(1, torch.tensor([1e-6]))
    spaces.insert(0, 0.0)
    model = options.TransitionModel()
    # (x, y) -> x * 3 + y: (0,0)->(2,0) x2, (0,0)->(1,0), (2,2)->(2,1), (0,1)->E1 success, (2,0)->(1,0)
    states, following = torch.tensor([0, 0, 0, 8, 1, 6]), torch.tensor([6, 6, 3, 7, 9 + 1, 3])
    model.add(states, torch.zeros(6, dtype=torch.long), following, 9, 1)
    before = float(model.counts.sum())
    insertion = spaces.insert(0, 0.5)  # splits code 2: x now 0, 1, 2, 3, 4 (cells x * 3 + y of 15)
    model.remap(insertion, 0, True, [3, 3], [1], inherit=True)
    got = dict(zip(zip(*[t.tolist() for t in model.decode(15, 1)]), model.counts.tolist()))
    assert got == {
        (0, 0, 3): 1.0,  # (0,0) -> (1,0): untouched
        (1, 0, 16): 1.0,  # (0,1) -> E1 success
        (0, 0, 6): 2.0,  # (0,0) -> old (2,0), entered from below: the low new cell (2,0)
        (8, 0, 7): 1.0,  # old (2,2) -> (2,1), a stay in the split column: in each new cell
        (11, 0, 10): 1.0,
        (14, 0, 13): 1.0,
        (6, 0, 3): 1.0,  # old (2,0) -> (1,0): a way out of each new cell
        (9, 0, 3): 1.0,
        (12, 0, 3): 1.0,
    }, got
    assert float(model.counts.sum()) == before + 2 * 2  # the two ways out of the split cell, three times each

    actions = options.TransitionModel()  # one state variable of 2 cells; a motor of 3 values
    actions.add(torch.tensor([0, 0, 1]), torch.tensor([2, 1, 2]), torch.tensor([1, 0, 2 + 1]), 2, 3)
    motor = QuantitySpaces(1, torch.tensor([1e-6]))
    motor.insert(0, 0.0)
    actions.remap(motor.insert(0, 500.0), 0, False, [2], [3], inherit=True)  # splits the motor's (0, inf)
    got = dict(zip(zip(*[t.tolist() for t in actions.decode(2, 5)]), actions.counts.tolist()))
    assert got == {
        (0, 1, 0): 1.0,
        (0, 2, 1): 1.0,
        (0, 3, 1): 1.0,
        (0, 4, 1): 1.0,
        (1, 2, 3): 1.0,
        (1, 3, 3): 1.0,
        (1, 4, 3): 1.0,
    }


def test_a_plan_keeps_its_way_through_a_motor_split_only_when_the_split_is_inherited():
    """A line of 4 cells; pushing (motor code 2, u > 0) moves the hand one cell on, and the
    last cell is Good. A motor landmark at u = 500 then splits the push into three actions:
    dropped, the plan knows no way on (every value 0); inherited, each of the three pushes
    is worth what the push was."""
    from devlearn.qualitative.quantity_space import QuantitySpaces

    settings_of = {inherit: RLSettings(learner="model", inherit_splits=inherit) for inherit in (False, True)}
    values = {}
    for inherit, settings in settings_of.items():
        problem = RLProblem(0, [0], [4], [1], [3], settings)
        push = torch.tensor([2, 2, 2])
        problem.model.add(torch.tensor([0, 1, 2]), push, torch.tensor([1, 2, 3]), 4, 3)
        problem.model.add(torch.tensor([0, 1, 2]), torch.tensor([0, 1, 0]), torch.tensor([0, 1, 1]), 4, 3)
        motor = QuantitySpaces(2, torch.tensor([1e-6, 1e-6]))
        motor.insert(1, 0.0)
        problem.remap(motor.insert(1, 500.0))
        good = torch.tensor([False, False, False, True])
        options.plan([problem], GoodCells(good), {0: 0}, 0.98, 30, "good")
        values[inherit] = problem.values(0)
    assert float(values[False].max()) == 0.0
    pushes = values[True][2:5]
    assert (pushes > 0.9).all() and torch.allclose(pushes, pushes[0].expand(3))
    assert float(values[True][:2].max()) == 0.0


def test_a_rest_that_only_carries_the_last_commands_motion_is_worth_nothing_once_settled():
    """A planted line of cells where a command moves the hand one cell with probability 0.3
    a step, and in the step after a switch to rest the last command's motion carries it on
    with probability 0.5; rest never moves it after that. Counted from every timestep, rest
    seems a slow way between cells and gets half a real action's value; with settle_steps 1
    the model is of holding rest, which goes nowhere."""
    cells_on_line, good = 6, 5
    generator = torch.Generator().manual_seed(3)
    rows, cell, previous = [], 0, 1
    for _ in range(400):  # babbling: a random command (0 = minus, 1 = rest, 2 = plus) held 6-12 steps
        command = int(torch.randint(3, (), generator=generator))
        for step in range(int(torch.randint(6, 13, (), generator=generator))):
            rows.append([cell, command, 1])
            if cell == good:  # seen in Good, then placed afresh
                cell = int(torch.randint(good, (), generator=generator))
                continue
            moving = command if command != 1 else (previous if step == 0 else 1)
            if moving != 1 and float(torch.rand((), generator=generator)) < (0.3 if command != 1 else 0.5):
                cell = min(max(cell + moving - 1, 0), cells_on_line - 1)
        previous = command
    rows.append([cell, 1, 1])
    codes = torch.tensor(rows)
    values = {}
    for settle in (0, 1):
        settings = RLSettings(learner="model", settle_steps=settle)
        problem = RLProblem(0, [0], [cells_on_line], [1, 2], [3, 3], settings)
        nothing = torch.zeros(len(codes) - 1, 1, dtype=torch.bool)
        options.observe([problem], {0: 0}, torch.tensor([False]), codes, nothing, nothing, False, settle)
        good_mask = torch.zeros(cells_on_line, dtype=torch.bool)
        good_mask[good] = True
        options.plan([problem], GoodCells(good_mask), {0: 0}, 0.98, 30, "good")
        values[settle] = problem.values(good - 1)
    rest, plus = 1 * 3 + 1, 2 * 3 + 1  # (motor 0 code, motor 1 code) -> action index
    assert values[0][rest] > 0.3 * values[0][plus]  # the carried motion made rest look useful
    assert values[1][rest] == 0.0 and values[1][plus] > 0.9  # settled: rest goes nowhere


def test_a_plan_over_motions_knows_the_way_a_plan_over_a_pose_dependent_command_does_not():
    """rl.actions motions, planted: on a line of cells the command "plus" moves the hand up in
    one pose and down in the other (the pose flips with each stroke, unseen by the plan's
    state), while the direction column records the way it went. Labelled by the command, the
    model of "plus" says no more than "minus" does; labelled by the motion seen, "up" leads into Good and the plan
    takes it."""
    cells_on_line, good = 6, 5
    generator = torch.Generator().manual_seed(4)
    rows, cell, pose = [], 0, 1
    for _ in range(600):  # a random command (0 = minus, 1 = rest, 2 = plus) held 6-12 steps
        command = int(torch.randint(3, (), generator=generator))
        pose = -pose
        for _ in range(int(torch.randint(6, 13, (), generator=generator))):
            moved = 0
            if cell == good:  # seen in Good, then placed afresh
                cell = int(torch.randint(good, (), generator=generator))
            elif command != 1 and float(torch.rand((), generator=generator)) < 0.3:
                after = min(max(cell + pose * (command - 1), 0), cells_on_line - 1)
                moved, cell = after - cell, after
            rows.append([cell, command, 1 + moved])  # the direction's code: 0 down, 1 still, 2 up
    codes = torch.tensor(rows)
    nothing = torch.zeros(len(codes) - 1, 1, dtype=torch.bool)
    good_mask = torch.zeros(cells_on_line, dtype=torch.bool)
    good_mask[good] = True
    into_good = {}
    for actions, by_motion in (([1], False), ([2], True)):
        settings = RLSettings(learner="model", actions="motions" if by_motion else "motors")
        problem = RLProblem(0, [0], [cells_on_line], actions, [3], settings, by_motion)
        options.observe([problem], {0: 0}, torch.tensor([False]), codes, nothing, nothing, False)
        states, taken, following = problem.model.decode(problem.n_states, problem.n_actions)
        counts = problem.model.counts
        for action in (0, 2):  # minus / down, plus / up, held in the cell below Good until it is left
            leaving = (states == good - 1) & (taken == action) & (following != good - 1)
            into_good[by_motion, action] = float(counts[leaving & (following == good)].sum() / counts[leaving].sum())
        options.plan([problem], GoodCells(good_mask), {0: 0}, 0.98, 30, "good")
        assert int(problem.values(good - 1).argmax()) == 2 or not by_motion
    assert into_good[True, 2] == 1.0 and into_good[True, 0] == 0.0  # up leads into Good, down away
    # either command: as likely one way as the other (the cell below Good is met more often on the way up)
    assert abs(into_good[False, 2] - into_good[False, 0]) < 0.2 and max(into_good[False, 0], into_good[False, 2]) < 0.9


def test_motion_actions_need_a_planned_policy_and_a_known_name():
    with pytest.raises(ValueError, match="rl.actions"):
        RLSettings(actions="torques")
    with pytest.raises(ValueError, match="rl.learner=model"):
        RLSettings(actions="motions")
