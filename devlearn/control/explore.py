"""Exploration: the activation loop of paper section 4, and the same loop aimed at a goal.

The agent keeps activating rules. To activate r = <C : E1 => E2>:

  1. pick r with probability p_r = w_r / sum_i w_i, w_r = max(0.001, I_r P_r) (eq. 2-4):
     I_r the gain in best reliability over the last tau activations, P_r the predicted
     reliability of r in the current state; or, with probability 0.2, babble instead
     (a random motor command, held);
  2. get into Good(CPT(r)): nothing to do if already there or the context is empty;
     backchaining to a Good value if |C| = 1; the policy of r's RL problem if |C| > 1
     (learning it with Sarsa(lambda) as it goes, or planned from a model: rl.learner; with
     rl.plan_variables a one-variable context gets a plan too);
  3. bring about E1 by backchaining, and hold the command a few steps so E2 can follow.

The abstraction sees the resulting stream and records the activation, so nothing here
counts successes. Aimed at a goal (evaluation), step 1 instead picks the most reliable rule
whose consequent is the goal's event, there is no babbling and no learning, and the loop
repeats until the evaluator's clock runs out. No task-specific code: the goal arrives as
an event over one variable.

One `Controller` drives one world; all controllers share one `Knowledge`.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np
import torch

from devlearn.control import options
from devlearn.control.backchain import Backchainer, sample_motor
from devlearn.control.rl_problem import RLProblem, RLProblems, RLSettings
from devlearn.model.abstraction import Abstraction


@dataclass
class ExploreSettings:
    """conf/agent/autonomous.yaml: explore (each knob's source is there)."""

    babble_probability: float = 0.2
    min_weight: float = 0.001
    babble_hold_min: int = 6
    babble_hold_max: int = 12
    backchain_depth: int = 3
    backchain_limit: int = 40
    follow_through: int = 5
    reach_limit: int = 40
    still_steps: int = 2
    max_action_steps: int = 50
    competence_progress: bool = False  # w_r = max(epsilon, I_r P_r + CP_r): practice while competence changes
    competence_window: int = 10  # CP_r compares the success of the last this many attempts with the ones before

    def __post_init__(self) -> None:
        if self.competence_window < 1:
            raise ValueError(f"explore.competence_window must be >= 1, got {self.competence_window}")


def exploration_weights(
    improvement: torch.Tensor, predicted: torch.Tensor, min_weight: float, progress: torch.Tensor | None = None
) -> torch.Tensor:
    """w_r = max(epsilon, I_r P_r) (paper section 4, epsilon = 0.001); with competence progress
    (explore.competence_progress) w_r = max(epsilon, I_r P_r + CP_r)."""
    weights = improvement * predicted
    if progress is not None:
        weights = weights + progress
    return torch.clamp(weights, min=min_weight)


def competence_progress(outcomes: list[bool], window: int) -> float:
    """CP_r = |success over the last `window` attempts - success over the `window` before|, an
    attempt that never happened counting as a failure (as eq. 2 counts a rule's reliability
    before its first tau activations as 0): the rule is practised while its competence moves."""
    recent = outcomes[-window:]
    before = outcomes[-2 * window : -window] if len(outcomes) > window else []
    return abs(sum(recent) - sum(before)) / window


class Knowledge:
    """What every controller reads: the abstraction, its rules' CPTs, the RL problems.
    Refreshed after each learning pass (the abstraction announces it); a landmark remaps the
    RL problems at once."""

    def __init__(
        self,
        abstraction: Abstraction,
        motors: list[int],
        bounds: tuple[float, float],
        rl: RLSettings,
        explore: ExploreSettings,
    ):
        self.abstraction = abstraction
        self.motors = motors
        self.bounds = bounds
        self.explore = explore
        self.problems = RLProblems(motors, rl)
        self.backchainer = Backchainer(motors, bounds, depth=explore.backchain_depth, rates=abstraction.rates)
        self.landmarks_seen = 0  # bumped on every new landmark: in-flight RL steps are void
        # explore.competence_progress: each rule's last attempts in training (did E2 follow the
        # E1 the controller set out to bring about?), by rule uid, and CP_r from them
        self.attempts: dict[int, list[bool]] = {}
        self.progress: dict[int, float] = {}
        self.planned_for_goals = False  # rl.learner = model: the plans hold goal_prior_failures (acting greedily)
        self.exploring_plans: dict[int, tuple[torch.Tensor, torch.Tensor]] | None = None  # Q, n kept meanwhile
        abstraction.on_landmark.append(self._on_landmark)
        abstraction.on_learning_pass.append(self.refresh)
        abstraction.on_stream.append(self._on_stream)
        self.refresh()

    def _on_landmark(self, insertion) -> None:
        self.problems.remap(insertion)
        self.landmarks_seen += 1

    def _on_stream(self, codes: torch.Tensor, activated: torch.Tensor, succeeded: torch.Tensor) -> None:
        """rl.learner = model: every timestep lived feeds every problem's transition model."""
        settings = self.problems.settings
        if settings.learner == "model":
            motor_e1 = self.abstraction.motor[self.abstraction.rules.e1[:, 0]]
            options.observe(
                self.problems.problems.values(),
                self.index_of,
                motor_e1,
                codes,
                activated,
                succeeded,
                with_outcomes=settings.reward == "e2",
                settle_steps=settings.settle_steps,
            )

    def record_attempt(self, rule_uid: int, succeeded: bool) -> None:
        """One training attempt at a rule (explore.competence_progress)."""
        window = self.explore.competence_window
        outcomes = self.attempts.setdefault(rule_uid, [])
        outcomes.append(succeeded)
        del outcomes[: -2 * window]
        self.progress[rule_uid] = competence_progress(outcomes, window)

    def competence(self) -> torch.Tensor:
        """[R] CP_r of the current rules (0 for a rule never attempted)."""
        uids = self.abstraction.rules.uid.tolist()
        return torch.tensor([self.progress.get(uid, 0.0) for uid in uids], dtype=torch.float64)

    def plans_to_e2(self, problem) -> bool:
        """A problem whose plan aims at E2 itself (rl.learner = model, rl.reward = e2): its policy
        brings E1 about too, so reaching Good does not hand over to backchaining."""
        settings = self.problems.settings
        return problem is not None and settings.learner == "model" and settings.reward == "e2"

    def refresh(self) -> None:
        model = self.abstraction
        self.tables = model.context_tables()
        self.problems.sync(model.rules, self.tables, model.spaces)
        self.index_of = {uid: i for i, uid in enumerate(model.rules.uid.tolist())}
        self.improvement = model.rules.improvement()
        if self.problems.settings.learner == "model":
            self.exploring_plans = None  # planned afresh: nothing to restore
            self.plan()

    def plan(self) -> None:
        """rl.learner = model: every problem's plan from its model at once, with the prior of
        the use at hand: none exploring, rl.goal_prior_failures acting greedily for a goal."""
        settings = self.problems.settings
        options.plan(
            self.problems.problems.values(),
            self.tables,
            self.index_of,
            settings.step_gamma,
            settings.iterations,
            settings.reward,
            settings.goal_prior_failures if self.planned_for_goals else 0.0,
        )

    def use_plans(self, for_goals: bool) -> None:
        """Plan with the goal's priors while acting greedily for a goal, and give the exploring
        plans back afterwards exactly as they were, so an evaluation leaves training as it
        would have gone without it. Exploration should try the way a lucky transition suggests
        (it is how the model learns it is not one); a goal should take the way tried often."""
        settings = self.problems.settings
        if settings.learner != "model" or for_goals == self.planned_for_goals:
            return
        self.planned_for_goals = for_goals
        if settings.goal_prior_failures == 0.0:
            return
        if for_goals:
            problems = self.problems.problems
            self.exploring_plans = {uid: (p.q.clone(), p.visits.clone()) for uid, p in problems.items()}
            return self.plan()
        if self.exploring_plans is None:  # a learning pass planned meanwhile
            return self.plan()
        for uid, (q, visits) in self.exploring_plans.items():
            problem = self.problems.get(uid)
            if problem is not None:  # rows the goal's plan added hold nothing
                problem.q.zero_()
                problem.q[: len(q)] = q
                problem.visits.zero_()
                problem.visits[: len(visits)] = visits
        self.exploring_plans = None


class Mode(Enum):
    """Where one world's activation stands."""

    IDLE = "idle"  # choose what to do next
    BABBLE = "babble"  # a random motor command, held
    REACH = "reach"  # backchaining into a one-variable Good set
    RL = "rl"  # the rule's RL policy on the way into Good(CPT(r))
    FIRE = "fire"  # bringing about E1, then holding on so E2 can follow


@dataclass
class RLStep:
    """The primitive RL action under way (paper 3): held until the context's state changes or
    its real values stop changing."""

    problem: RLProblem
    state: int
    action: int
    taken: int  # primitive actions completed this episode before this one
    landmarks_seen: int  # Knowledge.landmarks_seen when it began: a landmark since voids it
    still: int = 0  # steps the context's real values have not moved
    previous: np.ndarray | None = None  # the context's real values a step ago


class Controller:
    """One world's activation in progress: its Mode, the rule, and the RL step under way."""

    def __init__(self, knowledge: Knowledge, generator: torch.Generator):
        self.knowledge = knowledge
        self.generator = generator
        self.command = torch.zeros(len(knowledge.motors), dtype=torch.float64)
        self.attempt: int | None = None  # the rule uid of the training attempt under way (competence progress)
        self.idle()
        self.activations = 0  # rules this controller set out to activate
        # ... counted by the variable of their E2 (how far from the motors it set out to go:
        # devlearn.timeline reads it per checkpoint)
        self.explored = torch.zeros(len(knowledge.abstraction.names), dtype=torch.long)
        self.babbles = 0

    def idle(self) -> None:
        if self.attempt is not None:  # a training attempt ends: competence progress counts it
            self.knowledge.record_attempt(self.attempt, self.attempt_succeeded)
        self.attempt = None
        self.attempt_succeeded = False  # ... and whether E2 has followed its E1
        self.e2_was_inside: bool | None = None  # E2's variable in E2's range at the last step after E1
        self.mode, self.rule_uid, self.age, self.limit = Mode.IDLE, None, 0, 0
        self.fired_at: int | None = None  # the age at which E1 happened
        self.rl: RLStep | None = None

    # ------------------------------------------------------------------ one timestep
    def act(
        self, codes: torch.Tensor, values: torch.Tensor, goal: tuple[int, int, int] | None = None, explore: bool = True
    ) -> torch.Tensor:
        """[V] codes and real values of this world now -> [motors] command to apply."""
        knowledge = self.knowledge
        knowledge.use_plans(for_goals=not explore)
        rule = None if self.rule_uid is None else knowledge.index_of.get(self.rule_uid)
        if self.mode in (Mode.REACH, Mode.RL, Mode.FIRE) and rule is None:
            self.idle()  # the rule was dropped under us
        elif self.mode is Mode.BABBLE and self.age >= self.limit:
            self.idle()
        elif self.mode is Mode.REACH:
            if bool(knowledge.tables.in_good(codes)[rule]):
                self._fire(rule, codes)
            elif self.age >= self.limit:
                self.idle()
        elif self.mode is Mode.RL:
            self._rl_step(rule, codes, values, explore)
        elif self.mode is Mode.FIRE:
            if self.attempt is not None and self.fired_at is not None and not self.attempt_succeeded:
                variable, low, high = knowledge.abstraction.rules.e2[rule].tolist()
                inside = low <= int(codes[variable]) <= high
                self.attempt_succeeded = inside and self.e2_was_inside is False  # the event E2 followed E1
                self.e2_was_inside = inside
            self._fire_step(rule, codes)
        if self.mode is Mode.IDLE:
            self._choose(codes, goal, explore)
        self.age += 1
        return self.command

    # ------------------------------------------------------------------ choosing what to do
    def _choose(self, codes: torch.Tensor, goal, explore: bool) -> None:
        knowledge, settings = self.knowledge, self.knowledge.explore
        rules = knowledge.abstraction.rules
        if goal is not None:
            candidates = knowledge.backchainer.predictors(rules, goal)
            if len(candidates) == 0:
                return self._babble()
            predicted = knowledge.tables.predicted(codes)[candidates]
            score = rules.best_reliability[candidates] + 1e-3 * predicted  # most reliable; P_r breaks ties
            return self._begin(int(candidates[score.argmax()]), codes, explore)
        if len(rules) == 0 or float(torch.rand((), generator=self.generator)) < settings.babble_probability:
            return self._babble()
        progress = knowledge.competence() if settings.competence_progress else None
        weights = exploration_weights(
            knowledge.improvement, knowledge.tables.predicted(codes), settings.min_weight, progress
        )
        self._begin(int(torch.multinomial(weights, 1, generator=self.generator)), codes, explore)

    def _babble(self) -> None:
        settings, low, high = self.knowledge.explore, *self.knowledge.bounds
        self.mode, self.age = Mode.BABBLE, 0
        self.limit = int(
            torch.randint(settings.babble_hold_min, settings.babble_hold_max + 1, (), generator=self.generator)
        )
        self.command = low + (high - low) * torch.rand(len(self.command), generator=self.generator, dtype=torch.float64)
        self.babbles += 1

    def _begin(self, rule: int, codes: torch.Tensor, explore: bool) -> None:
        knowledge = self.knowledge
        rules = knowledge.abstraction.rules
        self.activations += 1
        self.explored[int(rules.e2[rule, 0])] += 1
        self.rule_uid = int(rules.uid[rule])
        if explore and knowledge.explore.competence_progress:
            self.attempt, self.attempt_succeeded = self.rule_uid, False
        context = rules.context_of(rule)
        problem = knowledge.problems.get(self.rule_uid) if context else None  # |C| = 1: a widened plan's
        if not context or (not knowledge.plans_to_e2(problem) and bool(knowledge.tables.in_good(codes)[rule])):
            return self._fire(rule, codes)
        if len(context) == 1 and problem is None:
            good = knowledge.tables.good(rule)
            if not good:
                return self._fire(rule, codes)  # nowhere better known: activate here
            target = good[int(torch.randint(len(good), (), generator=self.generator))][0]
            command = knowledge.backchainer.command(
                (context[0], target, target),
                rules,
                knowledge.tables,
                knowledge.abstraction.spaces,
                codes,
                self.generator,
            )
            if command is None:
                return self._fire(rule, codes)
            self.mode, self.age, self.limit, self.command = Mode.REACH, 0, knowledge.explore.reach_limit, command
            return
        if problem is None:  # Good(CPT(r)) empty: no RL problem posed
            return self._fire(rule, codes)
        if explore:
            problem.start_episode()
        state = problem.state(codes)
        action = problem.choose(state, explore, self.generator)
        self.mode = Mode.RL
        self._take(problem, state, action, 0, rule, codes)

    # ------------------------------------------------------------------ getting into Good with RL
    def _take(self, problem, state: int, action: int, taken: int, rule: int, codes: torch.Tensor) -> None:
        knowledge = self.knowledge
        spaces = knowledge.abstraction.spaces
        toward = self._toward_good(problem, state, rule, codes) if problem.settings.reach_unplanned else None
        if toward is not None:
            self.command = toward
        else:
            motor_codes = zip(problem.motors, problem.action_codes(action))
            motor_values = [sample_motor(spaces, m, c, c, knowledge.bounds, self.generator) for m, c in motor_codes]
            self.command = torch.tensor(motor_values, dtype=torch.float64)
        self.age = 0
        self.rl = RLStep(problem, state, action, taken, knowledge.landmarks_seen)

    def _toward_good(self, problem, state: int, rule: int, codes: torch.Tensor) -> torch.Tensor | None:
        """rl.reach_unplanned: where the plan knows no way on (no action of this state has value),
        the command that moves the context variable farthest from the nearest Good cell toward
        it, by backchaining (as a one-variable context is reached); None where the plan has a
        way, Good is empty or no chain moves that variable."""
        knowledge = self.knowledge
        if float(problem.values(state).max()) > 0:
            return None
        context = knowledge.abstraction.rules.context_of(rule)  # Good's variables: the plan's first ones
        if problem.context[: len(context)] != context:
            return None  # a learning pass changed the rule's context under this episode
        good = knowledge.tables.good(rule)
        if not good:
            return None
        now = codes[context]
        cells = torch.tensor(good, dtype=torch.long)
        gaps = cells - now
        nearest = int(gaps.abs().sum(1).argmin())
        farthest = int(gaps[nearest].abs().argmax())
        if int(gaps[nearest, farthest]) == 0:
            return None  # in Good already: the plan's own choice
        target = int(cells[nearest, farthest])
        model = knowledge.abstraction
        return knowledge.backchainer.command(
            (context[farthest], target, target),
            model.rules,
            knowledge.tables,
            model.spaces,
            codes,
            self.generator,
        )

    def _rl_step(self, rule: int, codes: torch.Tensor, values: torch.Tensor, explore: bool) -> None:
        knowledge, step = self.knowledge, self.rl
        problem, state, action = step.problem, step.state, step.action
        if step.landmarks_seen != knowledge.landmarks_seen:  # a landmark re-indexed the tables under this step
            return self.idle()
        if knowledge.plans_to_e2(problem):
            variable, low, high = knowledge.abstraction.rules.e1[rule].tolist()
            if low <= int(codes[variable]) <= high:  # the plan brought E1 about: hold on so E2 can follow
                if explore:
                    problem.update(state, action, 1.0, None, None)
                self.mode, self.fired_at, self.limit = Mode.FIRE, self.age, knowledge.explore.backchain_limit
                return
        context_values = values.numpy()[problem.context]  # numpy: every step, on a few numbers
        if step.previous is not None:
            tolerance = knowledge.abstraction.spaces.tolerances.numpy()[problem.context]
            step.still = step.still + 1 if bool((np.abs(context_values - step.previous) <= tolerance).all()) else 0
        step.previous = context_values
        new_state = problem.state(codes)
        settings = knowledge.explore
        if new_state == state and step.still < settings.still_steps and self.age < settings.max_action_steps:
            return  # the action continues
        taken = step.taken + 1
        if not knowledge.plans_to_e2(problem) and bool(knowledge.tables.in_good(codes)[rule]):
            if explore:
                problem.update(state, action, 1.0, None, None)
            return self._fire(rule, codes)
        next_action = problem.choose(new_state, explore, self.generator)
        if explore:
            problem.update(state, action, 0.0, new_state, next_action)
        if taken >= problem.settings.max_actions:
            return self.idle()  # the episode ends without reaching Good
        self._take(problem, new_state, next_action, taken, rule, codes)

    # ------------------------------------------------------------------ bringing about E1
    def _fire(self, rule: int, codes: torch.Tensor) -> None:
        knowledge = self.knowledge
        model = knowledge.abstraction
        event = tuple(model.rules.e1[rule].tolist())
        command = knowledge.backchainer.command(
            event, model.rules, knowledge.tables, model.spaces, codes, self.generator
        )
        if command is None:  # no chain reaches a motor from here: babble rather than stand still
            return self._babble()
        self.mode, self.age, self.command, self.fired_at = Mode.FIRE, 0, command, None
        self.limit = knowledge.explore.backchain_limit

    def _fire_step(self, rule: int, codes: torch.Tensor) -> None:
        variable, low, high = self.knowledge.abstraction.rules.e1[rule].tolist()
        if self.fired_at is None and low <= int(codes[variable]) <= high:
            self.fired_at = self.age  # E1 happened: hold on so E2 can follow
        if self.fired_at is not None:
            if self.age - self.fired_at >= self.knowledge.explore.follow_through:
                self.idle()
        elif self.age >= self.limit:
            self.idle()
