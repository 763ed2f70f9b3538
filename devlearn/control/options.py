"""Options learned from all experience (`rl.learner: model`): each RL problem's policy is
planned from a transition model, not learned by on-line trial and error. The direction the
authors themselves took later (QLAP, Mugan & Kuipers 2012: a rule's model becomes a plan).

Model. Every timestep the agent lives, whatever it was doing, moves each RL problem's state
s (its context's cell) to s' (often s itself) under the qualitative action a = (Q(ux), Q(uy))
of the command issued; the model counts n(s, a, s'). With `rl.reward: e2` an occurrence of
the rule's E1 ends the transition instead, in one of two terminal outcomes: E2 followed
within the window, or it did not.

Plan. A primitive action is held until the state changes (paper 3), so its value is that of
holding a in s until s is left, with a discount g per timestep (`rl.step_gamma`):

    Q(s, a) = sum_{s' != s} p(s' | s, a) target(s') / (1 - g p(s | s, a))
    target(s') = 1                     s' in Good(CPT(r))           (reward "good", paper 3)
               = 1 or 0                E2 followed E1, or not       (reward "e2")
               = g * max_a Q(s', a)    otherwise

An action that moves nothing (inside the dead zone) stays in s and is worth little; one
that crosses the cell quickly is worth nearly its target. But in the step after a switch the
hand still carries the last command's motion (0.08 of a full 0.5 per step), so a rest seen
there sometimes leaves s, and held "until s is left" it is worth half a real action; with
`rl.settle_steps` k, a timestep counts only once its command's qualitative action has been
held k steps, so the model is of holding a, not of what came before it.

After each learning pass, value iteration over all problems at once (one flat tensor of every problem's transitions); a
plan aims at Good (or at E2 itself: a touch from the wrong side is a failed outcome, not a
way into Good). Q is written into each problem's table; the controller's epsilon-greedy
choice reads it as it reads Sarsa's.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from devlearn.qualitative import cells
from devlearn.qualitative.quantity_space import Insertion


class TransitionModel:
    """Counts n(s, a, s') as sorted unique flat keys ((s * A) + a) * (S + 2) + s'; s' = S is
    "E1, then no E2", s' = S + 1 "E1, then E2" (reward e2)."""

    def __init__(self):
        self.keys = torch.zeros(0, dtype=torch.long)
        self.counts = torch.zeros(0, dtype=torch.float64)

    def __len__(self) -> int:
        return len(self.keys)

    def add(
        self, states: torch.Tensor, actions: torch.Tensor, following: torch.Tensor, n_states: int, n_actions: int
    ) -> None:
        keys = (states * n_actions + actions) * (n_states + 2) + following
        merged, inverse = torch.unique(torch.cat([self.keys, keys]), return_inverse=True)
        counts = torch.cat([self.counts, torch.ones(len(keys), dtype=torch.float64)])
        self.keys = merged
        self.counts = torch.zeros(len(merged), dtype=torch.float64).index_add_(0, inverse, counts)

    def decode(self, n_states: int, n_actions: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        following = self.keys % (n_states + 2)
        pair = self.keys // (n_states + 2)
        return pair // n_actions, pair % n_actions, following

    def remap(
        self,
        insertion: Insertion,
        axis: int,
        on_states: bool,
        state_sizes: list[int],
        action_sizes: list[int],
        inherit: bool = False,
    ) -> None:
        """A landmark split one axis: the transitions that do not touch the split cell (start
        or end in it, or take it as their action) are renumbered. Those that do are dropped
        (what each of the three new cells does is not known yet), or with `inherit`
        (rl.inherit_splits) handed to the new cells, as
        Sarsa's Q copies the split row into three: a split action's transitions to each of its
        three new actions; a split state's to each of its three (a stay in the split column
        stays in the same new cell) and a way into it to the new cell on the side it came from."""
        n_states, n_actions = math.prod(state_sizes), math.prod(action_sizes)
        states, actions, following = self.decode(n_states, n_actions)
        counts = self.counts
        sizes = state_sizes if on_states else action_sizes
        new_sizes = list(sizes)
        new_sizes[axis] += 2
        strides = cells.strides(torch.tensor(sizes))
        new_strides = cells.strides(torch.tensor(new_sizes))
        split_code = insertion.split_code

        def axis_code(index: torch.Tensor) -> torch.Tensor:
            return (index // strides[axis]) % sizes[axis]

        def renumber(index: torch.Tensor, part: torch.Tensor | int = 0) -> torch.Tensor:
            """New index of each old one; the split code becomes split + part (0, 1 or 2)."""
            digits = (index[:, None] // strides) % torch.tensor(sizes)
            code = digits[:, axis]
            digits[:, axis] = torch.where(
                code > split_code, code + 2, torch.where(code == split_code, code + part, code)
            )
            return (digits * new_strides).sum(1)

        if on_states:
            terminal = following >= n_states
            new_n_states = math.prod(new_sizes)
            next_state = torch.where(terminal, torch.zeros_like(following), following)
            from_split = axis_code(states) == split_code
            into_split = ~terminal & (axis_code(next_state) == split_code)

            def moved(state_part, next_part, rows):
                return (
                    renumber(states[rows], state_part),
                    actions[rows],
                    torch.where(
                        terminal[rows], following[rows] - n_states + new_n_states, renumber(next_state[rows], next_part)
                    ),
                    counts[rows],
                )

            kept = ~from_split & ~into_split
            parts = [moved(0, 0, kept)]
            if inherit:
                for part in range(3):  # each new cell of the split state does what it did
                    parts.append(moved(part, part, from_split))
                entering = ~from_split & into_split  # from below: the low new cell; from above: the high one
                side = torch.where(axis_code(states[entering]) < split_code, 0, 2)
                parts.append(moved(0, side, entering))
            n_states = new_n_states
        else:  # outcomes (>= S) and states keep their numbers
            from_split = axis_code(actions) == split_code

            def moved(part, rows):
                return states[rows], renumber(actions[rows], part), following[rows], counts[rows]

            parts = [moved(0, ~from_split)] + ([moved(part, from_split) for part in range(3)] if inherit else [])
            n_actions = math.prod(new_sizes)
        states, actions, following, counts = (torch.cat(column) for column in zip(*parts))
        keys = (states * n_actions + actions) * (n_states + 2) + following
        self.keys, inverse = torch.unique(keys, return_inverse=True)  # sorted; copies never collide, but merge if so
        self.counts = torch.zeros(len(self.keys), dtype=torch.float64).index_add_(0, inverse, counts)

    def reorder(self, state_sizes: list[int], n_actions: int, order: list[int]) -> None:
        """The same transitions over the state's variables taken in `order` (outcomes stay)."""
        n_states = math.prod(state_sizes)
        states, actions, following = self.decode(n_states, n_actions)
        terminal = following >= n_states
        states = cells.reorder(states, state_sizes, order)
        following = torch.where(
            terminal, following, cells.reorder(following.clamp(max=n_states - 1), state_sizes, order)
        )
        keys = (states * n_actions + actions) * (n_states + 2) + following
        order_of_keys = keys.argsort()
        self.keys, self.counts = keys[order_of_keys], self.counts[order_of_keys]

    def state_dict(self) -> dict:
        return {"keys": self.keys.clone(), "counts": self.counts.clone()}

    def load_state_dict(self, state: dict) -> None:
        self.keys, self.counts = state["keys"].clone(), state["counts"].clone()


def settled(commands: torch.Tensor, steps: int) -> torch.Tensor:
    """[T] bool from the qualitative commands [T + 1, M] of rows 0..T: transition t counts when
    row t's command had been held `steps` rows already (row 0's past is unknown: not held)."""
    n = len(commands) - 1
    if steps <= 0:
        return torch.ones(n, dtype=torch.bool)
    changed = torch.ones(n, dtype=torch.bool)
    changed[1:] = (commands[1:n] != commands[: n - 1]).any(1)
    rows = torch.arange(n)
    held = rows - torch.cummax(torch.where(changed, rows, 0), 0).values
    return held >= steps


def observe(
    problems,
    rule_of: dict[int, int],
    motor_e1: torch.Tensor,
    codes: torch.Tensor,
    activated: torch.Tensor,
    succeeded: torch.Tensor,
    with_outcomes: bool,
    settle_steps: int = 0,
) -> None:
    """Feed a resolved stretch of the stream to every problem's model.

    codes [T + 1, V]: rows 0..T (the command issued at row t in its motor columns);
    activated, succeeded [T, R]: rule r's E1 seen at row t + 1, and whether E2 followed.
    Transition t goes from row t to row t + 1 under row t's command; with settle_steps k it
    counts only once that command's qualitative action has been held k rows. A problem whose
    actions are motions (rl.actions motions) takes as transition t's action the motion row
    t + 1 saw (its directions of change), every transition counted: what was seen is what
    was done, so there is no command's aftermath to settle."""
    if len(codes) < 2:
        return
    keep = None
    for problem in problems:
        rule = rule_of.get(problem.rule_uid)
        if rule is None:
            continue
        context = codes[:, problem.context]
        states = (context * cells.strides(torch.tensor(problem.state_sizes))).sum(1)
        acted = codes[1:, problem.motors] if problem.by_motion else codes[:-1, problem.motors]
        actions = (acted * cells.strides(torch.tensor(problem.action_sizes))).sum(1)
        now, following = states[:-1], states[1:]
        if with_outcomes:
            fired = activated[:, rule]
            outcome = succeeded[:, rule].long()
            if bool(motor_e1[rule]):  # a motor event is the command of its own row: transition t + 1
                fired = torch.cat([torch.zeros(1, dtype=torch.bool), fired[:-1]])
                outcome = torch.cat([torch.zeros(1, dtype=torch.long), outcome[:-1]])
            following = torch.where(fired, problem.n_states + outcome, following)
        if settle_steps > 0 and not problem.by_motion:
            if keep is None:  # every problem acting on the motors acts on the same motors
                keep = settled(codes[:, problem.motors], settle_steps)
            now, actions, following = now[keep], actions[keep], following[keep]
        problem.model.add(now, actions, following, problem.n_states, problem.n_actions)


def plan(*arguments, **settings) -> None:
    """`solve` (the same arguments), and Q and n written into the problems (their policies)."""
    for problem, states, actions, values, counts in solve(*arguments, **settings):
        problem.set_plan(states, actions, values, counts)


def solve(
    problems,
    tables,
    rule_of: dict[int, int],
    gamma: float,
    iterations: int,
    reward: str,
    prior_failures: float = 0.0,
) -> list[tuple]:
    """Value iteration over every problem's model at once; returns, per problem with data,
    (problem, states, actions, Q, n) of the (state, action) pairs its model has seen.

    gamma: the discount per timestep. prior_failures: phantom transitions of every (s, a),
    before any data, that ended the plan with nothing (value 0), so an action seen a few times
    is not trusted at once: Q(s, a) shrinks toward 0 by n / (n + prior_failures), where the max
    over 81-195 actions otherwise takes the one lucky transition seen once."""
    problems = [p for p in problems if len(p.model) and p.rule_uid in rule_of]
    if not problems:
        return []
    pair_index, pair_state, following, final, final_value, counts, stays, spans = [], [], [], [], [], [], [], []
    n_states = n_pairs = 0
    for problem in problems:
        size, n_actions = problem.n_states, problem.n_actions
        states, actions, after = problem.model.decode(size, n_actions)
        # the model's keys are sorted, so its pairs (s, a) come in order: no sort needed
        pairs, index = torch.unique_consecutive(states * n_actions + actions, return_inverse=True)
        outcome = after >= size  # E1 happened: its outcome is the value (reward "e2")
        ends = outcome.clone()
        if reward == "good":  # entering Good(CPT(r)) ends the episode with reward 1
            ends |= tables.good_mask(rule_of[problem.rule_uid])[after.clamp(max=size - 1)] & ~outcome
        stays.append(after == states)
        pair_index.append(index + n_pairs)
        pair_state.append(pairs // n_actions + n_states)
        following.append(torch.where(ends, 0, after) + n_states)
        final.append(ends)
        final_value.append(torch.where(outcome, (after - size).to(torch.float64), 1.0))
        counts.append(problem.model.counts)
        spans.append((pairs, n_pairs))
        n_states += size
        n_pairs += len(pairs)
    pair_index, pair_state, following = torch.cat(pair_index), torch.cat(pair_state), torch.cat(following)
    final, final_value, counts, stay = torch.cat(final), torch.cat(final_value), torch.cat(counts), torch.cat(stays)
    totals = torch.zeros(n_pairs, dtype=torch.float64).index_add_(0, pair_index, counts)
    weight = counts / (totals + prior_failures)[pair_index]  # p(s' | s, a); the phantom failures' share: value 0
    staying = torch.zeros(n_pairs, dtype=torch.float64).index_add_(0, pair_index, torch.where(stay, weight, 0.0))
    weight = torch.where(stay, 0.0, weight) / (1 - gamma * staying)[pair_index]  # the action held until s is left
    # the sweeps on numpy views: bincount sums each pair's transitions in order, as index_add_
    # would, and a pair's state is sorted (pairs are unique keys per problem, problems in turn),
    # so each state's best Q is one reduceat: the same numbers, 2-3x faster than torch's scatter
    starts = np.flatnonzero(np.r_[True, np.diff(pair_state.numpy()) != 0])
    planned_states = pair_state.numpy()[starts]
    # a stay carries weight 0 (held until s is left): it adds +0.0 to its pair's sum, so leave it out
    live = (weight > 0).numpy()
    sweep_weight, sweep_pair = weight.numpy()[live], pair_index.numpy()[live]
    moving = ~final.numpy()[live]  # the transitions whose target is the next state's value
    contribution = sweep_weight * final_value.numpy()[live]  # an outcome's share is the same every sweep
    moving_weight, moving_to = sweep_weight[moving], following.numpy()[live][moving]
    value = np.zeros(n_states)  # a state with no pair seen stays at 0
    q = np.zeros(n_pairs)
    for _ in range(iterations):
        contribution[moving] = moving_weight * (gamma * value[moving_to])
        q = np.bincount(sweep_pair, contribution, minlength=n_pairs).astype(np.float64, copy=False)  # int if empty
        value[planned_states] = np.maximum.reduceat(q, starts)
    q = torch.from_numpy(q)
    plans = []
    for problem, (pairs, start) in zip(problems, spans):
        mine = slice(start, start + len(pairs))
        plans.append((problem, pairs // problem.n_actions, pairs % problem.n_actions, q[mine], totals[mine]))
    return plans
