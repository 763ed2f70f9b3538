"""The learned abstraction, online (paper section 2; design §5), read top to bottom:

  observe(v, u)      the stream: every variable and the motor command issued then, whoever
                     chose it; buffered and processed a chunk at a time (a few tensor ops
                     per chunk), each chunk ending in a learning pass whose changes it
                     returns (`LearningPass`: the agent routes them to its plans).
  _update()          codes -> atomic events -> contingency counts; rule activations and
                     whether each succeeded -> the rules' activation memories.
  learn()            for each rule with enough new activations: a Fayyad-Irani landmark
                     (which remaps every table over its variable), then a greedy context
                     and best reliability (devlearn/model/context.py); drop rules that stay unreliable; turn
                     contingencies into rules (clearly above base rate, enough evidence,
                     and E1 a motor event or reliably predicted by a rule) so learning
                     spreads outward from the motors.

The motor columns of a row are the command issued at that timestep (its effect shows from
the next one), so "ux -> (0, inf) => hx' -> (0, inf)" has the motor event first.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import asdict, dataclass, field, fields
from typing import ClassVar, Mapping, Sequence

import numpy as np
import torch

from devlearn.model.context import ContextSettings, ContextTables, best_cell_reliability, learn_contexts
from devlearn.model.contingency import ContingencyTable, EventIndex
from devlearn.model.rules import RuleSet
from devlearn.qualitative import cells
from devlearn.qualitative.cutpoint import best_cutpoints
from devlearn.qualitative.quantity_space import Insertion, QuantitySpaces
from devlearn.world.declaration import Variable, rates_of


@dataclass
class StreamStretch:
    """A resolved stretch of the stream: codes [T + 1, V] of rows 0..T (row t -> t + 1 under
    row t's command), and for the rules as they stood, activated and succeeded [T, R] (E1 seen
    at row t + 1, and E2 within the window after) and which rules' E1 is a motor event [R]."""

    codes: torch.Tensor
    activated: torch.Tensor
    succeeded: torch.Tensor
    motor_e1: torch.Tensor


@dataclass
class LearningPass:
    """What the abstraction changed since the last one was returned: the stretch of stream it
    resolved (before learning from it), the landmarks it inserted, in order (every table over
    their variables renumbers), and whether a learning pass ran (rules, contexts and CPTs may
    all have changed: whatever reads them reads them again)."""

    stream: StreamStretch | None = None
    insertions: list[Insertion] = field(default_factory=list)
    learned: bool = False


@dataclass
class StreamSettings:
    """How the stream is read: qualitative values, events, the contingency window."""

    window: int = 5
    chunk: int = 500
    tolerance_fraction: float = 1e-3
    direction_dead_band: float = 0.01
    break_at_resets: bool = False


@dataclass
class ContingencySettings:
    """When E1 => E2 is a contingency: clearly above base rate, on enough evidence."""

    min_occurrences: int = 25
    min_cooccurrences: int = 5
    margin: float = 0.05
    min_z: float = 3.0
    identity_threshold: float = 0.9


@dataclass
class LandmarkSettings:
    """New landmarks from the rules' activations (Fayyad-Irani)."""

    min_activations: int = 100
    min_gain: float = 0.05
    separation_fraction: float = 0.02
    max_per_variable: int = 16
    move_nearby: bool = False  # a cut too near another rule's landmark may move it
    move_cost: str = "strength"  # move_nearby: a move's cost, the landmark's strength or the rules' loss now
    beside_good_fraction: float = 0.0  # move_nearby: a cut by another rule's Good bound goes in beside it (0: moves it)

    def __post_init__(self) -> None:
        if self.move_cost not in ("strength", "rules"):
            raise ValueError(f"landmarks.move_cost must be 'strength' or 'rules', got {self.move_cost!r}")
        if not 0.0 <= self.beside_good_fraction < self.separation_fraction or (
            self.beside_good_fraction > 0 and not self.move_nearby
        ):
            raise ValueError(
                "landmarks.beside_good_fraction must be >= 0, below separation_fraction, and needs move_nearby;"
                f" got {self.beside_good_fraction}"
            )


@dataclass
class RuleSettings:
    """Rules: their activation memory, which contingencies become rules, which rules go."""

    memory: int = 200
    search_every: int = 20
    tau: int = 20
    predicted_reliability: float = 0.6
    state_before_e1: bool = False
    drop_reliability: float = 0.3
    drop_after: int = 200
    max_rules: int = 300
    max_new_rules: int = 10
    replace_outpredicted: bool = False  # a replaced rule's consequent has a predictor at least as reliable
    reject_for: int = 0  # timesteps a dropped contingency stays out (0: for good)
    judge_since_reliable: bool = False  # a rule is judged on drop_after activations since it was last reliable


@dataclass
class AbstractionConfig:
    """Every threshold, by concern; conf/agent/autonomous.yaml gives each one's source."""

    not_configured: ClassVar[tuple] = ("variable_ranges",)  # filled from the world's declaration (its spans)

    stream: StreamSettings = field(default_factory=StreamSettings)
    contingencies: ContingencySettings = field(default_factory=ContingencySettings)
    landmarks: LandmarkSettings = field(default_factory=LandmarkSettings)
    contexts: ContextSettings = field(default_factory=ContextSettings)
    rules: RuleSettings = field(default_factory=RuleSettings)
    variable_ranges: dict = field(default_factory=dict)

    @classmethod
    def from_dict(cls, values: dict) -> "AbstractionConfig":
        """From nested plain data (a config section, or a checkpoint's); one clear error for a
        key this version does not know."""
        sections = {f.name: f.type for f in fields(cls)}
        unknown = sorted(set(values) - set(sections))
        if unknown:
            raise ValueError(
                f"unknown abstraction setting(s): {', '.join(unknown)}; the sections are {', '.join(sections)}"
            )
        built = {}
        for name, value in values.items():
            if name == "variable_ranges":
                built[name] = dict(value)
                continue
            section = _SECTIONS[name]
            known = {f.name for f in fields(section)}
            if not isinstance(value, Mapping) or set(value) - known:
                bad = sorted(set(value) - known) if isinstance(value, Mapping) else [repr(value)]
                raise ValueError(
                    f"unknown abstraction.{name} setting(s): {', '.join(bad)}; known: {', '.join(sorted(known))}"
                )
            built[name] = section(**value)
        return cls(**built)


_SECTIONS = {
    "stream": StreamSettings,
    "contingencies": ContingencySettings,
    "landmarks": LandmarkSettings,
    "contexts": ContextSettings,
    "rules": RuleSettings,
}


class Abstraction:
    def __init__(self, config: AbstractionConfig, variables: Sequence[Variable]):
        self.config = config
        self.variables = list(variables)
        self.names = [v.name for v in self.variables]
        self.kinds = [v.kind for v in self.variables]
        n = len(self.variables)
        stream, landmarks = config.stream, config.landmarks
        ranges = torch.tensor(
            [float(config.variable_ranges.get(name, 1.0)) for name in self.names], dtype=torch.float64
        )
        tolerances = ranges * stream.tolerance_fraction
        for i, kind in enumerate(self.kinds):
            if kind == "direction":  # "0 with a small dead band" (design §5)
                tolerances[i] = stream.direction_dead_band
        self.separation = ranges * landmarks.separation_fraction
        self.beside_good = ranges * landmarks.beside_good_fraction  # in each variable's own units
        self.spaces = QuantitySpaces(n, tolerances, landmarks.max_per_variable)
        for i, variable in enumerate(self.variables):  # initial landmarks (docs/interpretation.md)
            for value in variable.initial_landmarks:
                self.spaces.insert(i, value)
        self.table = ContingencyTable(EventIndex(self.spaces.n_values()), stream.window)
        self.rules = RuleSet(n, config.rules.memory, config.contexts.max_variables, config.rules.tau)
        self.motor = torch.tensor([k == "motor" for k in self.kinds])
        # a direction of change is -, 0 or +: no speed thresholds unless configured
        self.learns_landmarks = [kind != "direction" for kind in self.kinds]
        # magnitude variable -> its direction-of-change variable: how a position is moved
        self.rates = rates_of(self.variables)
        self.motor_columns = self.motor.nonzero().reshape(-1).numpy()
        self.carry = torch.zeros(0, n, dtype=torch.float64)  # last window + 1 rows, unresolved
        self.buffer = np.zeros((stream.chunk, n), dtype=np.float64)  # rows not yet processed
        self.buffered = 0
        self.timestep = 0
        self.rejected: dict[tuple, int] = {}  # contingencies dropped as rules: (e1, e2) -> the timestep
        self.history: list[dict] = []  # landmarks and rules as they appear, with their timestep
        self.changes = LearningPass()  # what the learning pass under way changed, returned by `flush`
        self.in_pass = False  # a learning pass is under way (its landmarks go into `changes`)
        # False: the knowledge is frozen (no new landmark, context or rule); activations are
        # still recorded, so the CPTs keep counting (the ladder's rungs 0 and 1)
        self.learning = True
        # contexts.within_plan: rule uid -> the variables of its plan, for the rules whose plans
        # have ended an episode at E1 (set by the planner through `reached_plans`)
        self.plan_variables: dict[int, frozenset[int]] = {}

    # ------------------------------------------------------------------ the stream
    def observe(self, variables, command) -> list[LearningPass]:
        """The stream, one timestep or a block of them, whoever chose the motors: [V] (or [T, V])
        real values of every variable and [M] (or [T, M]) the motor command issued then (it
        replaces the motor columns; its effect shows from the next timestep). Every `chunk`
        timesteps the statistics are updated and a learning pass runs; returns the passes run."""
        variables = np.asarray(variables, dtype=np.float64).reshape(-1, len(self.variables))
        command = np.asarray(command, dtype=np.float64).reshape(len(variables), len(self.motor_columns))
        chunk, passes = len(self.buffer), []
        for row, motors in zip(variables, command):
            self.buffer[self.buffered] = row
            self.buffer[self.buffered, self.motor_columns] = motors
            self.buffered += 1
            if self.buffered == chunk:
                passes.append(self.flush())
        return passes

    def flush(self) -> LearningPass:
        """Process the rows buffered so far now, then learn; returns what changed since the last
        call (the stream resolved, the landmarks inserted, whether a pass ran)."""
        if self.buffered:
            self._update(torch.from_numpy(self.buffer[: self.buffered].copy()))
            self.buffered = 0
            if self.learning:
                self.in_pass = True
                try:
                    self.learn()
                finally:
                    self.in_pass = False
            else:  # the contexts stay; their CPTs' best cells move with the activations
                self.rules.best_reliability = self.context_tables().best()
            self.changes.learned = True
        changes, self.changes = self.changes, LearningPass()
        return changes

    def restart_stream(self) -> LearningPass:
        """The world was placed afresh: learn from what is buffered, and let no event or
        window span the jump (the last `window` rows' activations are not resolved)."""
        changes = self.flush()
        self.carry = self.carry[:0]
        return changes

    def _outcomes(self, codes: torch.Tensor, resolvable: int, rules: torch.Tensor | None = None):
        """[resolvable, R] activated (E1 entered at row t + 1) and succeeded (E2 entered within
        rows t + 1 .. t + 1 + window) of the rules (all, or those given)."""
        e1, e2 = (self.rules.e1, self.rules.e2) if rules is None else (self.rules.e1[rules], self.rules.e2[rules])
        window = self.config.stream.window
        activated = RuleSet.entered(codes, e1)
        consequent = RuleSet.entered(codes, e2).to(torch.float64)
        cumulative = torch.cat([torch.zeros(1, consequent.shape[1], dtype=torch.float64), consequent.cumsum(0)])
        steps = torch.arange(resolvable)
        succeeded = (cumulative[steps + window + 1] - cumulative[steps]) > 0
        return activated[:resolvable], succeeded

    def _update(self, rows: torch.Tensor) -> None:
        window = self.config.stream.window
        values = torch.cat([self.carry, rows])
        self.timestep += len(rows)
        if len(values) < 2:
            self.carry = values
            return
        codes = self.spaces.code(values)
        occurrences = self.table.index.occurrences(codes)  # rows 1.. of values
        # rows whose window [t, t + window] is complete; the rest wait in the carry
        resolvable = max(0, len(occurrences) - window)
        self.table.add(occurrences, resolvable)
        if len(self.rules) and resolvable:
            activated, succeeded = self._outcomes(codes, resolvable)
            if self.config.rules.state_before_e1:
                # the state E1 was brought about from: a sensor event's previous row (its cause,
                # the command, was issued there), a motor event's own row
                from_before = ~self.motor[self.rules.e1[:, 0]]
                self.rules.record(activated, succeeded, values[1:][:resolvable], values[:-1][:resolvable], from_before)
            else:
                self.rules.record(activated, succeeded, values[1:][:resolvable])
        if resolvable:
            if not len(self.rules):
                activated = succeeded = torch.zeros(resolvable, 0, dtype=torch.bool)
            motor_e1 = self.motor[self.rules.e1[:, 0]]
            self.changes.stream = StreamStretch(codes[: resolvable + 1], activated, succeeded, motor_e1)
        self.carry = values[resolvable:]

    # ------------------------------------------------------------------ learning
    def learn(self) -> None:
        config = self.config
        sensors = [
            i
            for i, kind in enumerate(self.kinds)
            if not self.motor[i] and not (config.contexts.positions_only and kind == "direction")
        ]
        due = (
            (
                (self.rules.since_search >= config.rules.search_every)
                & (self.rules.stored >= config.contexts.min_activations)
            )
            .nonzero()
            .reshape(-1)
            .tolist()
        )
        if due:
            searching = [r for r in due if int(self.rules.stored[r]) >= config.landmarks.min_activations]
            # only variables that may take a landmark are searched (direction-of-change ones keep 0)
            proposals = self.rules.cutpoints(searching, [i for i, learns in enumerate(self.learns_landmarks) if learns])
            for rule in searching:  # one at a time: each landmark changes the codes of the next
                found = self._landmark_for(rule, proposals[rule])
                if found is None:
                    continue
                variable, value, strength, moves = found
                if moves is None:
                    self.insert_landmark(variable, value, rule, strength)
                else:
                    self.move_landmark(variable, moves, value, rule, strength)
            allowed = torch.zeros(len(due), len(self.variables), dtype=torch.bool)
            allowed[:, sensors] = True
            rows = torch.arange(len(due))
            allowed[rows, self.rules.e1[due, 0]] = False
            allowed[rows, self.rules.e2[due, 0]] = False
            if config.contexts.within_plan and self.plan_variables:
                uids = self.rules.uid.tolist()
                for row, rule in enumerate(due):
                    within = self.plan_variables.get(uids[rule])
                    if within is not None:  # a plan that has worked keeps the space it learned in
                        outside = [v for v in range(len(self.variables)) if v not in within]
                        allowed[row, outside] = False
            learn_contexts(self.rules, due, self.spaces, allowed, config.contexts)
            self.rules.since_search[due] = 0
        self._drop_rules()
        self._new_rules()

    def _landmark_for(self, rule: int, proposals: list[tuple[float, int, float]], tries: int = 3):
        """A new landmark from the rule's activations, or None: (variable, value, strength, the
        index of the landmark it moves there, None for a new one; see landmarks.move_nearby).

        Fayyad-Irani proposes the best cut per variable over all stored activations; a
        proposal is kept only if it also passes the MDL test on the activations inside the
        interval it would split (the recursive Fayyad-Irani step), so a boundary the
        quantity space already draws is not drawn again a little to one side.
        """
        # a rule can use a landmark on its antecedent's variable or on a sensor (its context may
        # hold sensors only): a motor distinction comes from the rules of that motor
        antecedent = int(self.rules.e1[rule, 0])
        usable = [p for p in proposals if self.learns_landmarks[p[1]] and (not self.motor[p[1]] or p[1] == antecedent)]
        if not usable:
            return None
        values, success = self.rules.samples(rule)
        for _, variable, value in usable[:tries]:
            code = self.spaces.code_value(variable, value)
            if code % 2 == 1:
                continue
            column = self.spaces.code_rows(values[:, variable][None, :], torch.tensor([variable]))[0]
            inside = column == code
            if int(inside.sum()) < 2:
                continue
            sub_success = success[inside]
            if sub_success.all() or not sub_success.any():
                continue
            cut, _, accepted = best_cutpoints(values[inside][:, [variable]], sub_success)
            if not accepted[0]:
                continue
            value = float(cut[0])
            separation = float(self.separation[variable])
            if self.spaces.can_insert(variable, value, separation):
                # ... and it must make the rule more predictable on its own: the best reliability
                # of a CPT over this variable rises by landmark_min_gain with the new landmark
                passes, gain = self._insertion_gain(column, values[:, variable], value, success)
                if passes:
                    return variable, value, gain, None
            elif self.config.landmarks.move_nearby and not self.motor[variable]:
                # landmarks.move_nearby: a cut refused for lying within the separation of a
                # landmark another rule drew moves that landmark here, if that raises this
                # rule's best cell by min_gain and by more than the move costs (a contact rule's
                # face cut at cx = -2.0 next to another rule's -2.17)
                index = self.spaces.movable(variable, value)
                if index is None or abs(self.spaces.values(variable)[index] - value) > separation:
                    continue
                beside = float(self.beside_good[variable])
                if beside > 0 and self._bounds_good(variable, index, rule):
                    # landmarks.beside_good_fraction: the landmark stays where another rule's Good
                    # cell needs it (a face at cx = 1.95, moved to 1.55 for a corner's cut, took the
                    # block's side into push left's Good cell); the cut goes in beside it
                    if self.spaces.can_insert(variable, value, beside):
                        passes, gain = self._insertion_gain(column, values[:, variable], value, success)
                        if passes:
                            return variable, value, gain, None
                    continue
                moved = self.spaces.codes_if_moved(variable, values[:, variable], index, value)
                passes, gain = self._gain(column, moved, success)
                if passes and gain > self._move_cost(rule, variable, index, value):
                    return variable, value, gain, index
        return None

    def _move_cost(self, rule: int, variable: int, index: int, value: float) -> float:
        """landmarks.move_nearby: what moving landmark `index` of `variable` to `value` costs. With
        move_cost "strength", what the landmark gained the rule that drew (or last moved) it then,
        a rule that may be gone or no longer use it; with "rules", what it costs the other rules
        whose contexts hold the variable now: the sum of their best reliabilities' falls over
        their contexts' cells (a hand-motion rule moved push left's face at cx = 2.09 to 1.33,
        while a contact rule's face cut at -2.07 could not move a landmark at -2.55 drawn long
        ago for 0.39). A landmark given at the start (strength inf) never moves."""
        strength = float(self.spaces.strengths[variable, index])
        if self.config.landmarks.move_cost == "strength" or math.isinf(strength):
            return strength
        min_count, cost = self.config.contexts.min_count, 0.0
        users = (self.rules.context == variable).any(1)
        users[rule] = False
        for other in users.nonzero().reshape(-1).tolist():
            context = self.rules.context_of(other)
            values, success = self.rules.samples(other)
            before = self._joint_codes(values, context)
            after = self._joint_codes(values, context, moved=(variable, index, value))
            loss = best_cell_reliability(before, success, min_count) - best_cell_reliability(after, success, min_count)
            cost += max(loss, 0.0)
        return cost

    def _bounds_good(self, variable: int, index: int, rule: int) -> bool:
        """Whether landmark `index` of `variable` bounds (or is) a Good cell of a rule other than
        `rule`: moved, that rule's plans would aim at another place."""
        users = (self.rules.context == variable).any(1)
        users[rule] = False
        others = users.nonzero().reshape(-1).tolist()
        if not others:
            return False
        tables = self.context_tables(others)
        bounding = (2 * index, 2 * index + 1, 2 * index + 2)  # the landmark's code and the intervals beside it
        for table, other in enumerate(others):
            column = self.rules.context_of(other).index(variable)
            if any(cell[column] in bounding for cell in tables.good(table)):
                return True
        return False

    def reached_plans(self, plan_variables: Mapping[int, frozenset[int]]) -> None:
        """The rules (uids) whose plans have brought their E1 about, with their plans' variables,
        until the next call: with contexts.within_plan they learn their contexts among those
        variables."""
        self.plan_variables = dict(plan_variables)

    def _gain(self, before: torch.Tensor, after: torch.Tensor, success: torch.Tensor) -> tuple[bool, float]:
        """Whether the best reliability of a CPT over these cells rises by landmarks.min_gain,
        and by how much (a landmark's strength)."""
        min_count = self.config.contexts.min_count
        best_before = best_cell_reliability(before, success, min_count)
        best_after = best_cell_reliability(after, success, min_count)
        return best_after >= best_before + self.config.landmarks.min_gain, best_after - best_before

    def _insertion_gain(self, column: torch.Tensor, values: torch.Tensor, value: float, success: torch.Tensor):
        """The gain test (`_gain`) of a new landmark at `value`: the codes of one variable's
        activations before it, and with it (the interval it splits becomes three codes)."""
        return self._gain(column, column + (values > value).long() * 2, success)

    def _joint_codes(self, values: torch.Tensor, variables: list[int], moved=None) -> torch.Tensor:
        """[n, V] values -> [n] one code per joint qualitative value of these variables (the
        cell index ContextTables uses); moved = (variable, index, value): as if that landmark
        were there."""
        chosen = torch.tensor(variables)
        codes = self.spaces.code_rows(values[:, chosen].T, chosen)  # [C, n]
        if moved is not None and moved[0] in variables:
            variable, index, value = moved
            codes[variables.index(variable)] = self.spaces.codes_if_moved(variable, values[:, variable], index, value)
        return (codes.T * cells.strides(self.spaces.n_values()[chosen])).sum(-1)

    def insert_landmark(
        self, variable: int, value: float, rule: int | None = None, strength: float = float("inf")
    ) -> Insertion:
        """A new landmark; every table over its variable here is remapped. One inserted by a
        learning pass is among the pass's changes; one inserted by hand (a fixture, a benchmark's
        given landmarks) is returned, for whoever holds tables outside to remap them."""
        insertion = self.spaces.insert(variable, value, strength)
        index, matrix = self.table.index.split_matrix(insertion)
        self.table.remap(index, matrix)
        self.rules.remap(insertion)
        if self.in_pass:
            self.changes.insertions.append(insertion)
        self.rejected = {
            (tuple(self._remap_event(e1, insertion)), tuple(self._remap_event(e2, insertion))): when
            for (e1, e2), when in self.rejected.items()
        }
        self.history.append(
            {
                "timestep": self.timestep,
                "kind": "landmark",
                "variable": self.names[variable],
                "value": value,
                "from_rule": None if rule is None else self.describe_rule(rule),
            }
        )
        return insertion

    def move_landmark(self, variable: int, index: int, value: float, rule: int, strength: float) -> None:
        """landmarks.move_nearby: one landmark moves within its interval; codes keep their places,
        so no table is remapped (the stored activations hold real values: their CPTs follow)."""
        before = self.spaces.values(variable)[index]
        self.spaces.move(variable, index, value, strength)
        self.history.append(
            {
                "timestep": self.timestep,
                "kind": "landmark_moved",
                "variable": self.names[variable],
                "value": value,
                "from_value": before,
                "from_rule": self.describe_rule(rule),
            }
        )

    @staticmethod
    def _remap_event(event, insertion):
        variable, low, high = event
        if variable != insertion.variable:
            return event
        return (variable, *insertion.new_range(low, high))

    def _judged(self) -> torch.Tensor:
        """[R] bool: rules with the evidence to be judged, drop_after activations (design §5); with
        rules.judge_since_reliable, drop_after activations since the rule last stood reliable
        (best reliability >= predicted_reliability), so a rule whose one reliable cell thinned
        below min_count as its memory rolled on is not judged on the cells left."""
        rules, config = self.rules, self.config.rules
        if config.judge_since_reliable:
            return rules.activations - rules.reliable_at >= config.drop_after
        return rules.activations >= config.drop_after

    def _drop_rules(self) -> None:
        rules, config = self.rules, self.config.rules
        reliable = rules.best_reliability >= config.predicted_reliability
        rules.reliable_at = torch.where(reliable, rules.activations, rules.reliable_at)
        drop = self._judged() & (rules.best_reliability < config.drop_reliability)
        if drop.any():
            for r in drop.nonzero().reshape(-1).tolist():
                self.rejected[(tuple(rules.e1[r].tolist()), tuple(rules.e2[r].tolist()))] = self.timestep
            rules.keep(~drop)

    def predicted(self) -> torch.Tensor:
        """[E] bool: events some rule reliably predicts (best reliability >= threshold)."""
        index, rules = self.table.index, self.rules
        reliable = rules.best_reliability >= self.config.rules.predicted_reliability  # [R]
        variable, low, high = rules.e2[:, 0:1], rules.e2[:, 1:2], rules.e2[:, 2:3]  # [R, 1]
        covers = (
            (variable == index.variable_of[None, :])
            & (low <= index.code_of[None, :])
            & (index.code_of[None, :] <= high)
        )
        return (covers & reliable[:, None]).any(dim=0)

    def reachable(self) -> torch.Tensor:
        """[E] bool: events the agent can bring about, the antecedents a new rule may have
        (paper 4: learning spreads outward from the motors): motor events, events a rule
        reliably predicts, and every event on a magnitude variable whose direction of change
        is reliably predicted both ways (d -> 0 by making d' < 0)."""
        motor = self.motor[self.table.index.variable_of]
        return self._with_magnitudes(motor | self.predicted())

    def _with_magnitudes(self, reachable: torch.Tensor) -> torch.Tensor:
        index = self.table.index
        for magnitude, direction in self.rates.items():
            signs = [self.spaces.codes_with_sign(direction, sign) for sign in (-1, 1)]
            if all(
                bool(reachable[index.offsets[direction] + low : index.offsets[direction] + high + 1].any())
                for low, high in signs
            ):
                reachable = reachable | (index.variable_of == magnitude)
        return reachable

    def _new_rules(self) -> None:
        config, evidence = self.config.rules, self.config.contingencies
        table, index = self.table, self.table.index
        room = min(config.max_new_rules, config.max_rules - len(self.rules))
        replacing = room <= 0  # the rule set is full: a new rule takes a redundant rule's place
        limit = config.max_new_rules if replacing else room  # each replacement makes its own room
        base = table.base_rate()[None, :]
        lift = table.conditional() - base
        # "clearly above base rate": the margin, and a one-sided binomial z-score over the
        # E1 occurrences, so a handful of chance co-occurrences makes no rule
        spread = torch.sqrt(base * (1 - base) / table.event_counts[:, None].clamp(min=1)).clamp(min=1e-12)
        significant = lift / spread >= evidence.min_z
        antecedent_ok = self.reachable() & (table.event_counts >= evidence.min_occurrences)
        consequent_ok = ~self.motor[index.variable_of]
        different = index.variable_of[:, None] != index.variable_of[None, :]
        candidate = (
            antecedent_ok[:, None]
            & consequent_ok[None, :]
            & different
            & ~table.identities(evidence.identity_threshold)
            & (lift > evidence.margin)
            & significant
            & (table.pair_counts >= evidence.min_cooccurrences)
        )
        if not candidate.any():
            return
        if config.reject_for > 0:  # judged with the landmarks of then: after a while it may be judged again
            self.rejected = {p: t for p, t in self.rejected.items() if self.timestep - t < config.reject_for}
        existing = {(tuple(a), tuple(b)) for a, b in zip(self.rules.e1.tolist(), self.rules.e2.tolist())}
        predictors = Counter(tuple(b) for b in self.rules.e2.tolist())  # consequent -> rules predicting it
        # consequents some rule predicts reliably, or may still (not judged yet): no room is made for them
        served = {
            tuple(b)
            for b, reliability, judged in zip(
                self.rules.e2.tolist(), self.rules.best_reliability.tolist(), self._judged().tolist()
            )
            if reliability >= config.predicted_reliability or not judged
        }
        evicted = torch.zeros(len(self.rules), dtype=torch.bool)
        pairs = candidate.nonzero()
        order = lift[pairs[:, 0], pairs[:, 1]].argsort(descending=True)
        new_e1, new_e2 = [], []
        for first, second in pairs[order].tolist():
            e1 = (int(index.variable_of[first]), int(index.code_of[first]), int(index.code_of[first]))
            e2 = (int(index.variable_of[second]), int(index.code_of[second]), int(index.code_of[second]))
            if (e1, e2) in existing or (e1, e2) in self.rejected:
                continue
            if replacing:
                # the rule set is full: a contingency for an event no rule predicts reliably (every
                # rule for it judged and found wanting, or none) takes the place of the least
                # reliable judged rule among those for an event others predict too
                if e2 in served:
                    continue
                served.add(e2)  # one new rule per event and pass
                victim = self._redundant_rule(predictors, evicted)
                if victim is None:
                    break
                evicted[victim] = True
                predictors[tuple(self.rules.e2[victim].tolist())] -= 1
                self.history.append({"timestep": self.timestep, "kind": "replaced", "rule": self.describe_rule(victim)})
            new_e1.append(e1), new_e2.append(e2)
            existing.add((e1, e2))
            predictors[e2] += 1
            if len(new_e1) >= limit:
                break
        if evicted.any():
            self.rules.keep(~evicted)
        if new_e1:
            first = len(self.rules)
            self.rules.add(torch.tensor(new_e1), torch.tensor(new_e2), self.timestep)
            for r in range(first, len(self.rules)):
                self.history.append({"timestep": self.timestep, "kind": "rule", "rule": self.describe_rule(r)})

    def _redundant_rule(self, predictors: Counter, evicted: torch.Tensor) -> int | None:
        """The least reliable rule that has been judged (`_judged`: drop_after activations) and whose
        consequent at least one other rule also predicts (`rules.replace_outpredicted`: at
        least as reliably); None if there is none."""
        rules = self.rules
        if self.config.rules.replace_outpredicted:
            same = (rules.e2[:, None, :] == rules.e2[None, :, :]).all(-1) & ~evicted[None, :]
            same.fill_diagonal_(False)
            shared = (same & (rules.best_reliability[None, :] >= rules.best_reliability[:, None])).any(1)
        else:
            shared = torch.tensor([predictors[tuple(b)] >= 2 for b in rules.e2.tolist()], dtype=torch.bool)
        eligible = shared & ~evicted & self._judged()
        if not eligible.any():
            return None
        reliability = torch.where(
            eligible, rules.best_reliability, torch.full_like(rules.best_reliability, float("inf"))
        )
        return int(reliability.argmin())

    # ------------------------------------------------------------------ reading the knowledge
    def context_tables(self, subset: list[int] | None = None) -> ContextTables:
        """Every rule's CPT, P_r and Good set as they stand (what the acting agent reads)."""
        return ContextTables(self.rules, self.spaces, self.config.contexts, subset)

    def describe_event(self, event) -> str:
        variable, low, high = (int(x) for x in event)
        return f"{self.variables[variable].symbol} -> {self.spaces.describe_range(variable, low, high)}"

    def describe_rule(self, rule: int) -> str:
        context = ", ".join(self.variables[v].symbol for v in self.rules.context_of(rule))
        e1, e2 = self.describe_event(self.rules.e1[rule]), self.describe_event(self.rules.e2[rule])
        return f"<{{{context}}} : {e1} => {e2}>"

    def find_rules(self, e1: tuple[str, int] | None = None, e2: tuple[str, int] | None = None) -> list[int]:
        """Rules whose events lie on the named variables (optionally containing a code)."""
        found = []
        for r in range(len(self.rules)):
            ok = True
            for want, event in ((e1, self.rules.e1[r]), (e2, self.rules.e2[r])):
                if want is None:
                    continue
                name, code = want
                ok &= self.names[int(event[0])] == name and (code is None or int(event[1]) <= code <= int(event[2]))
            if ok:
                found.append(r)
        return found

    def knowledge(self) -> dict:
        """Everything learned, as plain data (devlearn.inspect prints it)."""
        rules = []
        tables = self.context_tables()
        for r in range(len(self.rules)):
            context = self.rules.context_of(r)
            good = tables.good(r)
            rules.append(
                {
                    "rule": self.describe_rule(r),
                    "context": [self.names[v] for v in context],
                    "best_reliability": round(float(self.rules.best_reliability[r]), 4),
                    "activations": int(self.rules.activations[r]),
                    "successes": int(self.rules.successes[r]),
                    "born": int(self.rules.born[r]),
                    "good": [[self.spaces.describe(v, c) for v, c in zip(context, cell)] for cell in good],
                }
            )
        return {
            "timestep": self.timestep,
            "landmarks": {name: self.spaces.values(i) for i, name in enumerate(self.names)},
            "events": self.table.index.n_events,
            "contingency_pairs": int((self.table.pair_counts > 0).sum()),
            "rules": rules,
            "history": self.history,
        }

    def state_dict(self) -> dict:
        self.flush()
        return {
            "config": asdict(self.config),
            "names": self.names,
            "spaces": self.spaces.state_dict(),
            "table": self.table.state_dict(),
            "rules": self.rules.state_dict(),
            "carry": self.carry.clone(),
            "timestep": self.timestep,
            "rejected": sorted(self.rejected),
            "rejected_at": [self.rejected[pair] for pair in sorted(self.rejected)],
            "history": list(self.history),
        }

    def load_state_dict(self, state: dict) -> None:
        if state["names"] != self.names:
            raise ValueError("the checkpoint's abstraction was learned over other variables")
        self.spaces.load_state_dict(state["spaces"])
        if not torch.equal(torch.as_tensor(state["table"]["n_values"]), self.spaces.n_values()):
            raise ValueError("the checkpoint's contingency table is over other quantity spaces than its landmarks")
        self.table.load_state_dict(state["table"])
        self.rules.load_state_dict(state["rules"])
        self.carry = state["carry"].clone()
        self.timestep = state["timestep"]
        when = state.get("rejected_at", [0] * len(state["rejected"]))  # older checkpoints: no timesteps
        self.rejected = {tuple(tuple(e) for e in pair): int(t) for pair, t in zip(state["rejected"], when)}
        self.history = list(state["history"])
        self.buffered = 0


def save_abstraction(path, abstraction: Abstraction) -> None:
    """Write the abstraction alone as a checkpoint `devlearn.inspect` reads."""
    from devlearn.checkpoints import FORMAT, VERSION, atomic_write

    payload = {
        "format": FORMAT,
        "version": VERSION,
        "agent": "abstraction",
        "learner": {"abstraction": abstraction.state_dict()},
        "extra": {},
    }
    atomic_write(path, lambda tmp: torch.save(payload, tmp))
