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

One `Controller` drives N worlds at once (evaluation's trials, or training's one world); they
share one `Knowledge`.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np
import torch

from devlearn.control.backchain import Backchainer, sample_motor
from devlearn.control.planner import make_planner
from devlearn.control.rl_problem import GoalPlan, Policy, RLProblem, RLProblems, RLSettings
from devlearn.model.abstraction import Abstraction, LearningPass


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
    avoid_stuck: bool = False  # an RL action that ended in its own state is not chosen again from it this episode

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
    """What every controller reads: the abstraction, its rules' CPTs, the RL problems. A
    learning pass's changes reach it through `absorb` (devlearn/agent.py routes them)."""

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
        self.problems = RLProblems(motors, rl, abstraction.rates)
        self.planner = make_planner(rl)  # how the problems' plans learn Q (rl.learner, rl.reward)
        self.backchainer = Backchainer(motors, bounds, depth=explore.backchain_depth, rates=abstraction.rates)
        # explore.competence_progress: each rule's last attempts in training (did E2 follow the
        # E1 the controller set out to bring about?), by rule uid, and CP_r from them
        self.attempts: dict[int, list[bool]] = {}
        self.progress: dict[int, float] = {}
        # rl.goal_prior_failures: each problem's plan for acting on a goal, planned when first
        # asked for after a learning pass (the problems' own Q are the exploring plans)
        self.goal_plans: dict[int, GoalPlan] | None = None
        self.refresh()

    def absorb(self, learned: LearningPass) -> None:
        """A learning pass's changes, in the order they happened: the stream it resolved feeds
        every problem's transition model (rl.learner = model: every timestep lived), each new
        landmark splits the problems' axes over its variable, and after the pass every table
        is read again."""
        if learned.stream is not None:
            self.planner.observe(self.problems.problems.values(), self.index_of, learned.stream)
        for insertion in learned.insertions:
            self.problems.remap(insertion)
        if learned.learned:
            self.refresh()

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

    def rule_indices(self, uids: np.ndarray) -> np.ndarray:
        """[N] rule uids (-1: none) -> their indices as of the last learning pass (-1: none, or gone)."""
        return np.array([self.index_of.get(uid, -1) for uid in uids.tolist()], dtype=np.int64)

    def plans_to_e2(self, problem) -> bool:
        """A problem whose plan aims at E2 itself (rl.learner = model, rl.reward = e2): its policy
        brings E1 about too, so reaching Good does not hand over to backchaining."""
        return problem is not None and self.planner.aims_at_e2

    def refresh(self) -> None:
        model = self.abstraction
        self.tables = model.context_tables()
        self.problems.sync(model.rules, self.tables, model.spaces)
        if model.config.contexts.within_plan:
            reached = {uid: frozenset(p.context) for uid, p in self.problems.problems.items() if p.reached}
            model.reached_plans(reached)
        self.index_of = {uid: i for i, uid in enumerate(model.rules.uid.tolist())}
        self.contexts = [model.rules.context_of(r) for r in range(len(model.rules))]  # each rule's C
        self.e1, self.e2 = model.rules.e1.numpy(), model.rules.e2.numpy()  # each rule's events, read every step
        self.improvement = model.rules.improvement()
        self.goal_plans = None
        self.planner.replan(self.problems.problems.values(), self.tables, self.index_of)

    def policy(self, problem: RLProblem, for_goals: bool) -> Policy:
        """The plan to act on: the problem's own, or acting greedily for a goal, its goal plan
        where the planner makes one (rl.goal_prior_failures), planned when first asked for
        after a learning pass."""
        if not for_goals:
            return problem
        if self.goal_plans is None:
            self.goal_plans = self.planner.goal_plans(self.problems.problems.values(), self.tables, self.index_of)
        return self.goal_plans.get(id(problem), problem)  # a problem without data: its own


class Mode(IntEnum):
    """Where one world's activation stands."""

    IDLE = 0  # choose what to do next
    BABBLE = 1  # a random motor command, held
    REACH = 2  # backchaining into a one-variable Good set
    RL = 3  # the rule's RL policy on the way into Good(CPT(r))
    FIRE = 4  # bringing about E1, then holding on so E2 can follow
    DONE = 5  # the world's trial is over (evaluation): nothing to decide until it is reset


IDLE, BABBLE, REACH, RL, FIRE, DONE = (int(mode) for mode in Mode)  # as plain ints: compared every step
NONE = np.zeros(0, dtype=np.int64)  # no world


class Controller:
    """The activations in progress of N worlds, acted on together: each world's Mode, rule, age,
    time limit, the age E1 happened at, its command, and the primitive RL action under way
    (paper 3: its problem, state, action, actions taken so far, steps its context stood still),
    as arrays [N].

    One `act` reads every world's state at once: which BABBLE worlds are done, which REACH
    worlds are in Good, which RL actions are over (the state changed or the context's real values
    stood still), which FIRE worlds saw E1. The worlds with a decision to make then make it in
    world order, each drawing from the one generator in the order one world after another
    would: the draws, and so every number, are those of a loop of one-world controllers. A
    learning pass reaches it through `after_learning` (a dropped rule's world is idle)."""

    def __init__(self, knowledge: Knowledge, generator: torch.Generator, n_worlds: int = 1):
        if n_worlds < 1:
            raise ValueError(f"a controller acts in >= 1 world, got {n_worlds}")
        self.knowledge = knowledge
        self.generator = generator
        self.n_worlds = n = n_worlds
        self.command = np.zeros((n, len(knowledge.motors)))
        self.mode = np.zeros(n, dtype=np.int64)
        self.rule_uid = np.full(n, -1, dtype=np.int64)  # the rule being activated (-1: none) ...
        self.rule = np.full(n, -1, dtype=np.int64)  # ... and its index among the rules as they stand
        self.age = np.zeros(n, dtype=np.int64)
        self.limit = np.zeros(n, dtype=np.int64)
        self.fired_at = np.full(n, -1, dtype=np.int64)  # the age at which E1 happened (-1: not yet)
        # the primitive RL action under way (paper 3): held until the context's state changes or
        # its real values stop changing
        self.rl_problem: list[RLProblem | None] = [None] * n
        self.rl_state = np.zeros(n, dtype=np.int64)
        self.rl_action = np.zeros(n, dtype=np.int64)
        self.rl_taken = np.zeros(n, dtype=np.int64)  # primitive actions completed this episode before this one
        self.rl_still = np.zeros(n, dtype=np.int64)  # steps the context's real values have not moved
        self.rl_previous: list[np.ndarray | None] = [None] * n  # the context's real values a step ago
        # rl.actions motions: the codes each world's motion command was chosen in (None: not a motion)
        self.rl_executed: list[np.ndarray | None] = [None] * n
        self.rl_stuck: list[frozenset] = [frozenset()] * n  # explore.avoid_stuck: actions that ended where they began
        # training attempts (competence progress): the rule uid under way (-1: none), whether E2
        # has followed its E1, and whether E2's variable was in E2's range at the last step after E1
        self.attempt = np.full(n, -1, dtype=np.int64)
        self.attempt_succeeded = np.zeros(n, dtype=bool)
        self.e2_was_inside = np.full(n, -1, dtype=np.int64)  # -1: not seen yet, 0: outside, 1: inside
        self.activations = 0  # rules these worlds set out to activate
        # ... counted by the variable of their E2 (how far from the motors it set out to go:
        # devlearn.timeline reads it per checkpoint)
        self.explored = torch.zeros(len(knowledge.abstraction.names), dtype=torch.long)
        self.babbles = 0
        self.steps = 0  # calls of `act` so far
        self.trace: list[dict] | None = None  # when a list, each RL action taken is appended (ladder --trace)

    def idle(self, worlds=None) -> None:
        """These worlds (all by default) choose what to do at their next step."""
        chosen = range(self.n_worlds) if worlds is None else np.asarray(worlds, dtype=np.int64).reshape(-1)
        for w in chosen:
            self._idle(int(w))

    def _idle(self, w: int) -> None:
        if self.attempt[w] >= 0:  # a training attempt ends: competence progress counts it
            self.knowledge.record_attempt(int(self.attempt[w]), bool(self.attempt_succeeded[w]))
        self.attempt[w], self.attempt_succeeded[w], self.e2_was_inside[w] = -1, False, -1
        self.mode[w], self.rule_uid[w], self.rule[w], self.age[w], self.limit[w] = IDLE, -1, -1, 0, 0
        self.fired_at[w] = -1
        self.rl_problem[w] = None

    def stop(self, worlds) -> None:
        """These worlds' trials are over: they rest and decide nothing (draw nothing) until
        `idle` starts them again."""
        for w in np.asarray(worlds, dtype=np.int64).reshape(-1):
            self._idle(int(w))
            self.mode[w] = DONE
            self.command[w] = 0.0

    def after_learning(self, learned: LearningPass) -> None:
        """A learning pass changed the knowledge: each world's rule is found again among the
        rules (a world whose rule was dropped is idle), and a new landmark voids every RL
        action under way (its state and action indices no longer mean what they did)."""
        if not (learned.learned or learned.insertions):
            return
        self.rule = self.knowledge.rule_indices(self.rule_uid)
        for w in np.nonzero(np.isin(self.mode, (REACH, RL, FIRE)) & (self.rule < 0))[0]:
            self._idle(int(w))  # the rule was dropped under us
        if learned.insertions:
            for w in np.nonzero(self.mode == RL)[0]:
                self._idle(int(w))

    # ------------------------------------------------------------------ one timestep
    def act(self, codes: torch.Tensor, values: torch.Tensor, goals=None, explore: bool = True) -> torch.Tensor:
        """[N, V] codes and real values of the worlds now, each world's goal event (or None:
        exploring) -> [N, motors] commands to apply."""
        knowledge = self.knowledge
        step = _Step(knowledge, codes, values)
        rule, mode = self.rule, self.mode
        present = set(mode.tolist())  # the modes some world is in (often one: skip the others)
        if BABBLE in present:
            for w in np.nonzero((mode == BABBLE) & (self.age >= self.limit))[0]:
                self._idle(int(w))
        decide: dict[int, str] = {}  # world -> what it decides this step, after the reads below
        # each world in one mode's branch this step, as its mode stands now
        reaching, planning, firing = (np.nonzero(mode == m)[0] if m in present else NONE for m in (REACH, RL, FIRE))
        if len(reaching):
            good = step.in_good[reaching, rule[reaching]]
            for w in reaching[good]:
                decide[int(w)] = "fire"
            for w in reaching[~good & (self.age[reaching] >= self.limit[reaching])]:
                self._idle(int(w))
        if len(planning):
            self._rl_reads(planning, rule, step, explore, decide)
        if len(firing):
            self._fire_reads(firing, rule, step, explore)
        idle = np.nonzero(mode == IDLE)[0].tolist()
        for w in sorted({*decide, *idle}):  # decisions draw in world order
            kind = decide.get(w)
            if kind == "fire":
                self._fire(w, int(rule[w]), step)
            elif kind == "rl":
                self._rl_next(w, int(rule[w]), step, explore)
            elif kind == "move":
                self._keep_moving(w, self.rl_problem[w], step)
            if self.mode[w] == IDLE:
                self._choose(w, step, None if goals is None else goals[w], explore)
        self.age += 1
        self.steps += 1
        return torch.from_numpy(self.command.copy())

    def _rl_reads(self, planning: np.ndarray, rule: np.ndarray, step: "_Step", explore: bool, decide: dict) -> None:
        """The RL worlds: a plan aimed at E2 that brought E1 about holds on so E2 can follow; an
        action continues until the context's state changes, its real values stand still
        `still_steps` steps, or `max_action_steps`."""
        knowledge, settings = self.knowledge, self.knowledge.explore
        if knowledge.planner.aims_at_e2:
            e1 = knowledge.e1[rule[planning]]
            now = step.codes_np[planning, e1[:, 0]]
            fired = (e1[:, 1] <= now) & (now <= e1[:, 2])  # the plan brought E1 about
            for w in planning[fired]:
                if explore:
                    knowledge.planner.update(
                        self.rl_problem[w], int(self.rl_state[w]), int(self.rl_action[w]), 1.0, None, None
                    )
                self.mode[w], self.fired_at[w], self.limit[w] = FIRE, self.age[w], settings.backchain_limit
            planning = planning[~fired]
        tolerances = knowledge.abstraction.spaces.tolerances.numpy()
        for problem, worlds in _by_problem(self.rl_problem, planning):
            context = problem.context
            now = step.values_np[worlds][:, context]  # [K, C] the context's real values
            previous = [self.rl_previous[w] for w in worlds]
            for row, w in enumerate(worlds):
                if previous[row] is not None:
                    still = bool((np.abs(now[row] - previous[row]) <= tolerances[context]).all())
                    self.rl_still[w] = self.rl_still[w] + 1 if still else 0
                self.rl_previous[w] = now[row]
            states = step.states(problem, worlds)
            going = (
                (states == self.rl_state[worlds])
                & (self.rl_still[worlds] < settings.still_steps)
                & (self.age[worlds] < settings.max_action_steps)
            )
            for w, state in zip(worlds[~going], states[~going]):
                step.new_state[int(w)] = int(state)
                decide[int(w)] = "rl"
            if problem.by_motion:  # a motion is carried out anew wherever the state has changed
                for w in worlds[going]:
                    executed = self.rl_executed[w]  # None: the action is not a motion (reach_unplanned's)
                    if executed is not None and not np.array_equal(executed, step.codes_np[w]):
                        decide[int(w)] = "move"

    def _fire_reads(self, firing: np.ndarray, rule: np.ndarray, step: "_Step", explore: bool) -> None:
        """The FIRE worlds: a training attempt succeeds when E2 enters after E1; E1 seen starts the
        follow-through, after which (or at the time limit without E1) the world is idle."""
        knowledge = self.knowledge
        tracked = NONE
        if explore and knowledge.explore.competence_progress:  # attempts are tracked only then
            tracked = firing[
                (self.attempt[firing] >= 0) & (self.fired_at[firing] >= 0) & ~self.attempt_succeeded[firing]
            ]
        if len(tracked):
            e2 = knowledge.e2[rule[tracked]]
            now = step.codes_np[tracked, e2[:, 0]]
            inside = (e2[:, 1] <= now) & (now <= e2[:, 2])
            self.attempt_succeeded[tracked] = inside & (self.e2_was_inside[tracked] == 0)  # the event E2 followed E1
            self.e2_was_inside[tracked] = inside
        e1 = knowledge.e1[rule[firing]]
        now = step.codes_np[firing, e1[:, 0]]
        seen = (self.fired_at[firing] < 0) & (e1[:, 1] <= now) & (now <= e1[:, 2])
        self.fired_at[firing[seen]] = self.age[firing[seen]]  # E1 happened: hold on so E2 can follow
        fired_at, age = self.fired_at[firing], self.age[firing]
        done = np.where(fired_at >= 0, age - fired_at >= knowledge.explore.follow_through, age >= self.limit[firing])
        for w in firing[done]:
            self._idle(int(w))

    # ------------------------------------------------------------------ choosing what to do
    def _choose(self, w: int, step: "_Step", goal, explore: bool) -> None:
        knowledge, settings = self.knowledge, self.knowledge.explore
        rules = knowledge.abstraction.rules
        if goal is not None:
            candidates = knowledge.backchainer.predictors(rules, goal)
            if len(candidates) == 0:
                return self._babble(w)
            predicted = step.predicted(w)[candidates]
            score = rules.best_reliability[candidates] + 1e-3 * predicted  # most reliable; P_r breaks ties
            return self._begin(w, int(candidates[score.argmax()]), step, explore)
        if len(rules) == 0 or float(torch.rand((), generator=self.generator)) < settings.babble_probability:
            return self._babble(w)
        progress = knowledge.competence() if settings.competence_progress else None
        weights = exploration_weights(knowledge.improvement, step.predicted(w), settings.min_weight, progress)
        self._begin(w, int(torch.multinomial(weights, 1, generator=self.generator)), step, explore)

    def _babble(self, w: int) -> None:
        settings, low, high = self.knowledge.explore, *self.knowledge.bounds
        self.mode[w], self.age[w] = BABBLE, 0
        self.limit[w] = int(
            torch.randint(settings.babble_hold_min, settings.babble_hold_max + 1, (), generator=self.generator)
        )
        motors = self.command.shape[1]
        self.command[w] = (
            low + (high - low) * torch.rand(motors, generator=self.generator, dtype=torch.float64)
        ).numpy()
        self.babbles += 1

    def _begin(self, w: int, rule: int, step: "_Step", explore: bool) -> None:
        knowledge = self.knowledge
        rules = knowledge.abstraction.rules
        self.activations += 1
        self.explored[int(rules.e2[rule, 0])] += 1
        self.rule_uid[w] = uid = int(rules.uid[rule])
        self.rule[w] = rule
        if explore and knowledge.explore.competence_progress:
            self.attempt[w], self.attempt_succeeded[w] = uid, False
        context = knowledge.contexts[rule]
        problem = knowledge.problems.get(uid) if context else None  # |C| = 1: a widened plan's
        if not context or (not knowledge.plans_to_e2(problem) and bool(step.in_good[w, rule])):
            return self._fire(w, rule, step)
        if len(context) == 1 and problem is None:
            good = knowledge.tables.good(rule)
            if not good:
                return self._fire(w, rule, step)  # nowhere better known: activate here
            target = good[int(torch.randint(len(good), (), generator=self.generator))][0]
            command = step.backchain((context[0], target, target), w, self.generator)
            if command is None:
                return self._fire(w, rule, step)
            self.mode[w], self.age[w], self.limit[w] = REACH, 0, knowledge.explore.reach_limit
            self.command[w] = command.numpy()
            return
        if problem is None:  # Good(CPT(r)) empty: no RL problem posed
            return self._fire(w, rule, step)
        if explore:
            problem.start_episode()
        self.rl_stuck[w] = frozenset()
        state = problem.state(step.codes[w])
        action = knowledge.policy(problem, not explore).choose(state, explore, self.generator)
        self.mode[w] = RL
        self._take(w, problem, state, action, 0, rule, step, explore)

    # ------------------------------------------------------------------ getting into Good with RL
    def _take(
        self, w: int, problem, state: int, action: int, taken: int, rule: int, step: "_Step", explore: bool
    ) -> None:
        knowledge = self.knowledge
        spaces = knowledge.abstraction.spaces
        reach = problem.settings.reach_unplanned
        toward = self._toward_good(w, problem, state, rule, step, explore) if reach else None
        self.rl_executed[w] = None
        if toward is not None:
            self.command[w] = toward.numpy()
        elif problem.by_motion:
            self.command[w] = self._motion_command(w, problem, action, step)
            self.rl_executed[w] = step.codes_np[w].copy()
        else:
            motor_codes = zip(problem.motors, problem.action_codes(action))
            motor_values = [sample_motor(spaces, m, c, c, knowledge.bounds, self.generator) for m, c in motor_codes]
            self.command[w] = motor_values
        self.age[w] = 0
        self.rl_problem[w], self.rl_state[w], self.rl_action[w], self.rl_taken[w] = problem, state, action, taken
        self.rl_still[w], self.rl_previous[w] = 0, None
        if self.trace is not None:
            self.trace.append(
                {
                    "step": self.steps,
                    "world": w,
                    "rule": int(knowledge.abstraction.rules.uid[rule]),
                    "context": list(problem.context),
                    "cell": step.codes_np[w, problem.context].tolist(),
                    "values": step.values_np[w, problem.context].tolist(),
                    "action": problem.action_codes(action),
                    "q": knowledge.policy(problem, not explore).values(state).tolist(),
                    "toward_good": toward is not None,
                    "command": self.command[w].tolist(),
                }
            )

    def _motion_command(self, w: int, problem, action: int, step: "_Step") -> np.ndarray:
        """rl.actions motions: the command that makes the action's motion here, each moving
        direction (cx' -> (0, inf), ...) brought about by backchaining, through the rule most
        likely to succeed in this state (so where a motor's effect depends on the pose, the
        rules' pose contexts choose the motor); a direction at 0, or one no chain reaches, sets
        no motor. The first direction to set a motor keeps it; the others rest."""
        knowledge = self.knowledge
        spaces = knowledge.abstraction.spaces
        command = np.full(len(knowledge.motors), knowledge.backchainer.rest)
        chosen = np.zeros(len(knowledge.motors), dtype=bool)
        for variable, code in zip(problem.motors, problem.action_codes(action)):
            if code == spaces.code_value(variable, 0.0):
                continue  # this direction stays at 0: nothing to bring about
            moved = step.backchain((variable, code, code), w, self.generator)
            if moved is None:
                continue
            moved = moved.numpy()
            setting = (moved != knowledge.backchainer.rest) & ~chosen
            command[setting] = moved[setting]
            chosen |= setting
        return command

    def _keep_moving(self, w: int, problem, step: "_Step") -> None:
        """A motion under way, in a state other than the one its command was chosen in (the pose
        may have moved on): chosen again, the command kept where each motor's qualitative value
        is the same (its real value is not drawn anew)."""
        self.rl_executed[w] = step.codes_np[w].copy()
        command = self._motion_command(w, problem, int(self.rl_action[w]), step)
        spaces, motors = self.knowledge.abstraction.spaces, self.knowledge.motors
        for i, motor in enumerate(motors):
            if spaces.code_value(motor, float(command[i])) != spaces.code_value(motor, float(self.command[w, i])):
                self.command[w, i] = command[i]

    def _toward_good(self, w: int, problem, state: int, rule: int, step: "_Step", explore: bool) -> torch.Tensor | None:
        """rl.reach_unplanned: where the plan knows no way on (no action of this state has value),
        the command that moves the context variable farthest from the nearest Good cell toward
        it, by backchaining (as a one-variable context is reached); None where the plan has a
        way, Good is empty or no chain moves that variable."""
        knowledge = self.knowledge
        if knowledge.policy(problem, not explore).knows_a_way(state):
            return None
        context = knowledge.contexts[rule]  # Good's variables: the plan's first ones
        if not context or problem.context[: len(context)] != context:
            return None  # a learning pass changed the rule's context under this episode (or emptied it)
        cells = knowledge.tables.good_cells(rule)
        if not len(cells):
            return None
        gaps = cells - step.codes_np[w, context]
        nearest = int(np.abs(gaps).sum(1).argmin())  # the first of the nearest, as torch's argmin
        farthest = int(np.abs(gaps[nearest]).argmax())
        if int(gaps[nearest, farthest]) == 0:
            return None  # in Good already: the plan's own choice
        target = int(cells[nearest, farthest])
        return step.backchain((context[farthest], target, target), w, self.generator)

    def _rl_next(self, w: int, rule: int, step: "_Step", explore: bool) -> None:
        """The RL action is over: into Good (then E1), the episode's end, or the next action."""
        knowledge = self.knowledge
        problem, state, action = self.rl_problem[w], int(self.rl_state[w]), int(self.rl_action[w])
        new_state = step.new_state[w]
        taken = int(self.rl_taken[w]) + 1
        if not knowledge.plans_to_e2(problem) and bool(step.in_good[w, rule]):
            if explore:
                knowledge.planner.update(problem, state, action, 1.0, None, None)
            return self._fire(w, rule, step)
        if knowledge.explore.avoid_stuck:  # an action that ended where it began is not taken again from here
            settings = knowledge.explore
            stuck = new_state == state and (
                self.rl_still[w] >= settings.still_steps or self.age[w] >= settings.max_action_steps
            )
            self.rl_stuck[w] = (self.rl_stuck[w] | {action}) if stuck else frozenset()
        policy = knowledge.policy(problem, not explore)
        next_action = policy.choose(new_state, explore, self.generator, self.rl_stuck[w])
        if explore:
            knowledge.planner.update(problem, state, action, 0.0, new_state, next_action)
        if taken >= problem.settings.max_actions:
            return self._idle(w)  # the episode ends without reaching Good
        self._take(w, problem, new_state, next_action, taken, rule, step, explore)

    # ------------------------------------------------------------------ bringing about E1
    def _fire(self, w: int, rule: int, step: "_Step") -> None:
        knowledge = self.knowledge
        event = tuple(knowledge.abstraction.rules.e1[rule].tolist())
        command = step.backchain(event, w, self.generator)
        if command is None:  # no chain reaches a motor from here: babble rather than stand still
            return self._babble(w)
        self.mode[w], self.age[w], self.fired_at[w] = FIRE, 0, -1
        self.command[w] = command.numpy()
        self.limit[w] = knowledge.explore.backchain_limit


def _by_problem(problems: list, worlds: np.ndarray):
    """The worlds grouped by the RL problem their action belongs to: (problem, worlds [K])."""
    groups: dict[int, tuple] = {}
    for w in worlds:
        problem = problems[w]
        groups.setdefault(id(problem), (problem, []))[1].append(int(w))
    return [(problem, np.asarray(members, dtype=np.int64)) for problem, members in groups.values()]


class _Step:
    """What one `act` reads of the worlds, computed at most once per step for all of them: the
    codes and values, Good(CPT(r)) of every rule in every world, P_r (when a decision asks), each
    RL problem's state."""

    def __init__(self, knowledge: Knowledge, codes: torch.Tensor, values: torch.Tensor):
        self.knowledge = knowledge
        self.codes, self.values = codes, values
        self.codes_np, self.values_np = codes.numpy(), values.numpy()
        self.new_state: dict[int, int] = {}  # world -> its RL context's state when its action ended
        self._in_good: np.ndarray | None = None
        self._predicted: torch.Tensor | None = None

    @property
    def in_good(self) -> np.ndarray:
        """[N, R] bool: each world's state lies in Good(CPT(r))."""
        if self._in_good is None:
            self._in_good = self.knowledge.tables.in_good(self.codes).numpy()
        return self._in_good

    def predicted(self, w: int) -> torch.Tensor:
        """[R] P_r in world w (paper eq. 3)."""
        if self._predicted is None:
            self._predicted = self.knowledge.tables.predicted(self.codes)
        return self._predicted[w]

    def states(self, problem: RLProblem, worlds: np.ndarray) -> np.ndarray:
        """[K] the problem's state in each of these worlds."""
        return self.codes_np[worlds][:, problem.context] @ problem.state_strides()

    def backchain(self, event, w: int, generator: torch.Generator) -> torch.Tensor | None:
        knowledge = self.knowledge
        model = knowledge.abstraction
        predicted = self.predicted(w) if len(model.rules) else None
        return knowledge.backchainer.command(
            event, model.rules, knowledge.tables, model.spaces, self.codes[w], generator, predicted
        )
