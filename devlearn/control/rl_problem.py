"""The agent's own reinforcement learning problems (paper section 3), one per rule.

For a rule r = <C : E1 => E2> with |C| > 1 and Good(CPT(r)) non-empty the agent poses:

  states   S = Q(v1) x ... x Q(vn)      the qualitative values of the context variables
                                        (the same mixed-radix cells as CPT(r):
                                        devlearn/qualitative/cells.py)
  actions  A = Q(ux) x Q(uy)            a qualitative value per motor; the motor takes a
                                        random real value inside it, held until the state
                                        changes or the context's real values stop changing
           (rl.actions motions: A = Q(v1') x ... the directions of change of the state's
           magnitudes, the motion each step saw, carried out by backchaining each moving
           direction to a motor through the rules that predict it: where what a motor does
           depends on other variables (a serial arm's pose), those rules' contexts say so,
           and the plan's state need not)
  reward   1 on reaching Good(CPT(r)) (goal-reward representation), which ends the episode
  learner  tabular Sarsa(lambda), lambda = 0.9, gamma = 0.9, alpha = 1 / n(s, a),
           epsilon-greedy with epsilon = 0.25, episodes of at most 20 actions (or planned
           from a model: rl.learner; devlearn/control/planner.py updates the tables)

Q-values, visit counts n(s, a) and eligibility traces are tensors (a row per visited
state). A new landmark on a context or motor variable splits one axis: the split cell's
values and counts are copied into the three cells that replace it, every other cell keeps
its values exactly.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import numpy as np
import torch

from devlearn.control.options import TransitionModel
from devlearn.qualitative import cells
from devlearn.qualitative.quantity_space import Insertion


@dataclass
class RLSettings:
    """Paper section 3 (conf/agent/autonomous.yaml: rl)."""

    lam: float = 0.9
    gamma: float = 0.9
    epsilon: float = 0.25
    max_actions: int = 20
    learner: str = "sarsa"  # "sarsa": on-line Sarsa(lambda) (paper 3); "model": planned (devlearn/control/options.py)
    reward: str = "good"  # model: "good" (1 on entering Good, paper 3) or "e2" (E1's outcome: 1 if E2 followed)
    iterations: int = 30  # model: value-iteration sweeps after each learning pass
    step_gamma: float = 0.98  # model: the discount per timestep
    goal_prior_failures: float = 0.0  # model: phantom failures of each (s, a) in the plans acted on for a goal
    keep_reordered: bool = False  # a plan whose variables come back in another order keeps its problem
    reach_unplanned: bool = False  # where no action has value (the plan knows no way on), backchain toward Good
    plan_variables: int = 0  # model + e2: a plan's state has at least this many variables (0: the context's)
    settle_steps: int = 0  # model: a timestep counts once its command's qualitative action was held this long
    inherit_splits: bool = False  # model: a landmark's new cells take the transitions of the cell it split
    shelve_plans: bool = False  # a rule's plan given up for a new context is kept, and taken back if it returns
    keep_plan_variables: bool = False  # a rule's plan keeps its variables while the rule's context lies within them
    actions: str = "motors"  # a plan's actions: "motors" (a qualitative value per motor, paper 3) or "motions" (below)

    @property
    def aims_at_e2(self) -> bool:
        """A planned policy whose reward is the rule's outcome, E2 (rl.reward e2), not entering Good."""
        return self.learner == "model" and self.reward == "e2"

    def __post_init__(self) -> None:
        if self.learner not in ("sarsa", "model"):
            raise ValueError(f"rl.learner must be sarsa or model, got {self.learner!r}")
        if self.reward not in ("good", "e2"):
            raise ValueError(f"rl.reward must be good or e2, got {self.reward!r}")
        if self.actions not in ("motors", "motions"):
            raise ValueError(f"rl.actions must be motors or motions, got {self.actions!r}")
        if self.actions == "motions" and self.learner != "model":
            raise ValueError("rl.actions=motions needs rl.learner=model (its actions are the motions seen)")
        if self.goal_prior_failures < 0:
            raise ValueError(f"rl.goal_prior_failures must be >= 0, got {self.goal_prior_failures}")


def split_index(size: int, insertion: Insertion) -> torch.Tensor:
    """[size + 2] old code of each new code after `insertion` (the split cell three times)."""
    new = torch.arange(size + 2)
    split = insertion.split_code
    return torch.where(new < split, new, torch.where(new <= split + 2, torch.full_like(new, split), new - 2))


def plan_rows(row_of: dict[int, int], states: torch.Tensor) -> torch.Tensor:
    """The row of each planned state; a state new to `row_of` gets the next row, in order of
    arrival (sorted by state within one plan)."""
    planned, inverse = torch.unique(states, return_inverse=True)
    planned = planned.tolist()
    for state in planned:
        row_of.setdefault(state, len(row_of))
    return torch.tensor([row_of[s] for s in planned], dtype=torch.long)[inverse]


class Policy:
    """Q(s, a) as a [rows, A] tensor with a row per state in `row_of`, read to act:
    epsilon-greedy choice, Q(s, .), whether a state knows a way on."""

    row_of: dict[int, int]
    q: torch.Tensor
    n_actions: int
    epsilon: float

    def values(self, state: int) -> torch.Tensor:
        """[A] Q(s, .) (zeros for a state never visited)."""
        row = self.row_of.get(state)
        return torch.zeros(self.n_actions, dtype=torch.float64) if row is None else self.q[row]

    def knows_a_way(self, state: int) -> bool:
        """Whether some action of this state has value (max Q(s, .) > 0)."""
        row = self.row_of.get(state)
        return row is not None and bool(self.q.numpy()[row].max() > 0)

    def choose(self, state: int, explore: bool, generator: torch.Generator, excluded: frozenset = frozenset()) -> int:
        """epsilon-greedy (greedy when not exploring); ties broken at random. The greedy choice
        passes over the `excluded` actions (explore.avoid_stuck) unless they are all there are."""
        if explore and float(torch.rand((), generator=generator)) < self.epsilon:
            return int(torch.randint(self.n_actions, (), generator=generator))
        if len(excluded) >= self.n_actions:
            excluded = frozenset()
        row = self.row_of.get(state)
        if row is None and not excluded:  # never visited: every action ties at 0
            return int(torch.randint(self.n_actions, (), generator=generator))
        values = np.zeros(self.n_actions) if row is None else self.q.numpy()[row]
        if excluded:
            values = values.copy()
            values[list(excluded)] = -np.inf
        best = np.flatnonzero(values == values.max())  # numpy: read at every RL action, on one row
        return int(best[int(torch.randint(len(best), (), generator=generator))])


class GoalPlan(Policy):
    """A problem's plan for acting greedily on a goal (rl.goal_prior_failures): the problem's
    states and model, its own Q, planned with the goal's prior. The problem's own Q (the
    exploring plan) is never touched, so an evaluation leaves training as it was."""

    def __init__(self, problem: "RLProblem", states: torch.Tensor, actions: torch.Tensor, values: torch.Tensor):
        self.problem = problem
        self.n_actions, self.epsilon = problem.n_actions, problem.settings.epsilon
        self.row_of = dict(problem.row_of)
        rows = plan_rows(self.row_of, states)
        self.q = torch.zeros(len(self.row_of), self.n_actions, dtype=torch.float64)
        self.q[rows, actions] = values


class RLProblem(Policy):
    """Q(s, a), n(s, a) and e(s, a) as [rows, A] tensors with a row for each state visited so
    far (a state never visited has Q = 0 and no count): a context of three variables with
    many landmarks has tens of thousands of states, of which a run visits a few hundred."""

    def __init__(
        self,
        rule_uid: int,
        context: list[int],
        state_sizes: list[int],
        motors: list[int],
        action_sizes: list[int],
        settings: RLSettings,
        by_motion: bool = False,
    ):
        self.rule_uid = rule_uid
        self.context = list(context)  # variable ids, most significant first (as CPT(r))
        self.state_sizes = list(state_sizes)
        self.motors = list(motors)  # the action's variables: the motors, or (by_motion) directions of change
        self.action_sizes = list(action_sizes)
        self.by_motion = by_motion  # an action is the motion seen (rl.actions motions), not the command
        self.settings = settings
        self.row_of: dict[int, int] = {}  # state index -> row of the tables
        self.q = torch.zeros(0, self.n_actions, dtype=torch.float64)
        self.visits = torch.zeros(0, self.n_actions, dtype=torch.long)
        self.trace = torch.zeros(0, self.n_actions, dtype=torch.float64)
        self.traced: list[int] = []  # flat (row, action) cells with a trace this episode
        self.episodes = 0
        self.reached = 0  # episodes that reached Good
        self.model = TransitionModel()  # rl.learner = model: n(s, a, s') from every timestep

    @property
    def n_states(self) -> int:
        return math.prod(self.state_sizes)

    @property
    def n_actions(self) -> int:
        return math.prod(self.action_sizes)

    # ------------------------------------------------------------------ indices
    def state(self, codes: torch.Tensor) -> int:
        """[V] codes of the current qualitative state -> state index."""
        return cells.cell_index(codes.numpy()[self.context].tolist(), self.state_sizes)

    def state_strides(self) -> np.ndarray:
        """[C] the weight of each context variable's code in the state index (cells.strides)."""
        sizes = tuple(self.state_sizes)
        if getattr(self, "_strides_of", None) != sizes:
            self._strides_of, self._strides = sizes, cells.strides(torch.tensor(sizes)).numpy()
        return self._strides

    def action_codes(self, action: int) -> list[int]:
        """Action index -> one qualitative value per action variable (motor, or direction)."""
        return cells.cell_codes(action, self.action_sizes)

    @property
    def epsilon(self) -> float:
        return self.settings.epsilon

    def row(self, state: int) -> int:
        """The state's row of the tables, a new zero row if it was never visited."""
        row = self.row_of.get(state)
        if row is None:
            row = self.row_of[state] = len(self.q)
            for name in ("q", "visits", "trace"):
                table = getattr(self, name)
                setattr(self, name, torch.cat([table, torch.zeros(1, self.n_actions, dtype=table.dtype)]))
        return row

    # ------------------------------------------------------------------ episodes and plans
    def start_episode(self) -> None:
        self.trace.zero_()
        self.traced = []
        self.episodes += 1

    def set_plan(self, states: torch.Tensor, actions: torch.Tensor, values: torch.Tensor, counts: torch.Tensor) -> None:
        """rl.learner = model: Q(s, a) and n(s, a) from the plan, for the pairs the model has seen
        (every other pair: 0)."""
        rows = plan_rows(self.row_of, states)
        grow = len(self.row_of) - len(self.q)
        if grow:
            for name in ("q", "visits", "trace"):
                table = getattr(self, name)
                setattr(self, name, torch.cat([table, torch.zeros(grow, self.n_actions, dtype=table.dtype)]))
        self.q.zero_()
        self.visits.zero_()
        self.q[rows, actions] = values
        self.visits[rows, actions] = counts.round().long()

    def greedy_policy(self) -> dict[int, int]:
        """{state: best action} over the states where some action has been tried."""
        best = self.q.argmax(dim=1).tolist()
        tried = (self.visits.sum(dim=1) > 0).tolist()
        return {state: best[row] for state, row in sorted(self.row_of.items()) if tried[row]}

    # ------------------------------------------------------------------ new landmarks
    def remap(self, insertion: Insertion) -> None:
        """Split the axis of the variable that got a landmark (context or motor): the split
        value's row (or action column) is copied into the three that replace it; the model's
        transitions through the split value are dropped, or handed to the new cells with
        rl.inherit_splits."""
        if insertion.variable in self.motors:
            axis = self.motors.index(insertion.variable)
            self.model.remap(insertion, axis, False, self.state_sizes, self.action_sizes, self.settings.inherit_splits)
            sizes = list(self.action_sizes)
            index = split_index(sizes[axis], insertion)
            for name in ("q", "visits", "trace"):
                table = getattr(self, name).reshape(len(self.q), *sizes)
                setattr(self, name, table.index_select(axis + 1, index))
            self.action_sizes[axis] += 2
            for name in ("q", "visits", "trace"):
                setattr(self, name, getattr(self, name).reshape(len(self.q), self.n_actions))
        elif insertion.variable in self.context:
            axis = self.context.index(insertion.variable)
            self.model.remap(insertion, axis, True, self.state_sizes, self.action_sizes, self.settings.inherit_splits)
            new_sizes = list(self.state_sizes)
            new_sizes[axis] += 2
            row_of, rows = {}, []
            for state, row in sorted(self.row_of.items()):
                codes = cells.cell_codes(state, self.state_sizes)
                low, high = insertion.new_range(codes[axis], codes[axis])
                for new in range(low, high + 1):
                    codes[axis] = new
                    row_of[cells.cell_index(codes, new_sizes)] = len(rows)
                    rows.append(row)
            index = torch.tensor(rows, dtype=torch.long)
            for name in ("q", "visits", "trace"):
                setattr(self, name, getattr(self, name).index_select(0, index))
            self.row_of, self.state_sizes = row_of, new_sizes
        else:
            return
        self.traced = self.trace.view(-1).nonzero().reshape(-1).tolist()

    def reorder(self, context: list[int]) -> None:
        """The same problem over its variables in another order (rl.keep_reordered): a rule whose
        context came out of the greedy search in another order, or whose plan was widened from
        the other variable, still has a plan over the same cells."""
        if sorted(context) != sorted(self.context):
            raise ValueError(f"{context} is not a reordering of {self.context}")
        order = [self.context.index(v) for v in context]
        self.model.reorder(self.state_sizes, self.n_actions, order)
        states = torch.tensor(list(self.row_of), dtype=torch.long)
        moved = cells.reorder(states, self.state_sizes, order).tolist() if len(states) else []
        self.row_of = dict(zip(moved, self.row_of.values()))
        self.context = list(context)
        self.state_sizes = [self.state_sizes[i] for i in order]

    def state_dict(self) -> dict:
        return {
            "rule_uid": self.rule_uid,
            "context": self.context,
            "state_sizes": self.state_sizes,
            "motors": self.motors,
            "action_sizes": self.action_sizes,
            "row_of": dict(self.row_of),
            "q": self.q.clone(),
            "visits": self.visits.clone(),
            "trace": self.trace.clone(),
            "episodes": self.episodes,
            "reached": self.reached,
            "model": self.model.state_dict(),
            **({"by_motion": True} if self.by_motion else {}),
        }

    @classmethod
    def from_state(cls, state: dict, settings: RLSettings) -> "RLProblem":
        problem = cls(
            state["rule_uid"],
            state["context"],
            state["state_sizes"],
            state["motors"],
            state["action_sizes"],
            settings,
            state.get("by_motion", False),
        )
        from devlearn.checkpoints import expect_shape

        problem.row_of = dict(state["row_of"])
        for name in ("q", "visits", "trace"):  # a row per state visited, a column per action
            expect_shape(f"RL problem's {name}", state[name], (len(problem.row_of), problem.n_actions))
        problem.q, problem.visits, problem.trace = state["q"].clone(), state["visits"].clone(), state["trace"].clone()
        problem.episodes, problem.reached = state["episodes"], state["reached"]
        problem.model.load_state_dict(state["model"])
        problem.traced = problem.trace.view(-1).nonzero().reshape(-1).tolist()
        return problem


class RLProblems:
    """The agent's RL problems, kept in step with its rules.

    After each learning pass `sync` poses a problem for every rule with |C| > 1 and a
    non-empty Good set; a problem stays while its rule
    lives with the same context (a rule whose context changes poses a new problem over the
    new state space: our choice, the paper is silent; with rl.keep_reordered, one over the
    same variables in another order is kept, its axes reordered). With rl.shelve_plans, the
    problem a rule gives up is put on a shelf (the last one per rule, remapped with every
    landmark, counting nothing meanwhile) and taken back when the rule's plan returns to
    its variables: contexts chosen on 200 activations flip on noise, {cx, cy} to {by, cy} and
    back, and each return otherwise starts the plan from nothing."""

    def __init__(self, motors: list[int], settings: RLSettings, rates: dict[int, int] | None = None):
        self.motors = motors
        self.settings = settings
        self.rates = rates or {}  # magnitude -> its direction of change (rl.actions motions)
        self.problems: dict[int, RLProblem] = {}
        self.shelf: dict[int, RLProblem] = {}  # rule uid -> the plan it gave up last (rl.shelve_plans)
        self.generated = 0

    def __len__(self) -> int:
        return len(self.problems)

    def get(self, rule_uid: int) -> RLProblem | None:
        return self.problems.get(rule_uid)

    def plan_contexts(self, rules) -> list[list[int]]:
        """The state variables of each rule's plan: its context, or (rl.plan_variables, with a plan
        aimed at E2) a context of 1 <= |C| < plan_variables widened by the variables most used in
        the contexts of the rules with the same E1 (ties: the lower variable index). A plan over
        {cx} alone can reach "right of the block" but not line the hand up; the rules that share
        the antecedent d -> 0 say together what decides where a touch lands ({cx, cy})."""
        contexts = [rules.context_of(r) for r in range(len(rules))]
        want = self.settings.plan_variables
        if not want or not self.settings.aims_at_e2:
            return contexts
        by_antecedent: dict[tuple, list[int]] = {}
        for r, e1 in enumerate(rules.e1.tolist()):
            by_antecedent.setdefault(tuple(e1), []).append(r)
        widened = []
        for r, context in enumerate(contexts):
            if not context or len(context) >= want:
                widened.append(context)
                continue
            own = {int(rules.e1[r, 0]), int(rules.e2[r, 0]), *context}
            uses = Counter(
                v for s in by_antecedent[tuple(rules.e1[r].tolist())] if s != r for v in contexts[s] if v not in own
            )
            extra = sorted(uses, key=lambda v: (-uses[v], v))[: want - len(context)]
            widened.append(context + extra)
        return widened

    def sync(self, rules, tables, spaces) -> list[RLProblem]:
        """Pose and drop problems as the rules stand; returns the problems newly posed."""
        alive, posed = {}, []
        sizes = spaces.n_values()
        plans = self.plan_contexts(rules)
        for r, uid in enumerate(rules.uid.tolist()):
            context = plans[r]
            existing = self.problems.get(uid)
            if existing is not None and existing.context == context:
                alive[uid] = existing
                continue
            own = rules.context_of(r)
            if existing is not None and self.settings.keep_plan_variables and own and set(own) <= set(existing.context):
                alive[uid] = existing  # a sibling's context, or the rule's own within the plan's, changed
                continue
            if existing is not None and self.settings.keep_reordered and sorted(existing.context) == sorted(context):
                existing.reorder(context)
                alive[uid] = existing
                continue
            shelved = self.shelf.get(uid)
            if existing is not None and self.settings.shelve_plans:
                self.shelf[uid] = existing  # the plan given up, in place of an older one
            if len(context) > 1 and bool(tables.good_mask(r).any()):
                if shelved is not None and sorted(shelved.context) == sorted(context):
                    if shelved.context != context:
                        shelved.reorder(context)
                    alive[uid] = shelved  # taken back with what it had learned
                    if self.shelf[uid] is shelved:
                        del self.shelf[uid]
                    continue
                actions = self.action_variables(context)
                alive[uid] = RLProblem(
                    uid,
                    context,
                    [int(sizes[v]) for v in context],
                    actions,
                    [int(sizes[m]) for m in actions],
                    self.settings,
                    actions != self.motors,
                )
                posed.append(alive[uid])
                self.generated += 1
        self.problems = alive
        living = set(rules.uid.tolist())
        self.shelf = {uid: problem for uid, problem in self.shelf.items() if uid in living}
        return posed

    def action_variables(self, context: list[int]) -> list[int]:
        """A plan's action variables: the motors, or with rl.actions motions the directions of
        change of its state's magnitudes (a plan over cx, cy acts by cx', cy'); the motors where
        its state has none."""
        if self.settings.actions == "motions":
            directions = [self.rates[v] for v in context if v in self.rates]
            if directions:
                return directions
        return self.motors

    def remap(self, insertion: Insertion) -> None:
        for problem in [*self.problems.values(), *self.shelf.values()]:
            problem.remap(insertion)

    def state_dict(self) -> dict:
        state = {"generated": self.generated, "problems": [p.state_dict() for p in self.problems.values()]}
        if self.shelf:  # absent when empty: checkpoints of runs without shelved plans stay as they were
            state["shelf"] = [p.state_dict() for p in self.shelf.values()]
        return state

    def load_state_dict(self, state: dict) -> None:
        self.generated = state["generated"]
        self.problems = {s["rule_uid"]: RLProblem.from_state(s, self.settings) for s in state["problems"]}
        self.shelf = {s["rule_uid"]: RLProblem.from_state(s, self.settings) for s in state.get("shelf", [])}
