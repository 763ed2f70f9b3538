"""How a rule's plan learns Q(s, a): one interface, two planners (rl.learner).

* `Sarsa` (rl.learner sarsa, paper 3): Q is learned on line, one update each time a
  primitive RL action ends, by Sarsa(lambda) with replacing traces.
* `ValueIteration` (rl.learner model, devlearn/control/options.py): every timestep lived
  counts into each problem's transition model n(s, a, s'), and after each learning pass Q is
  planned from it by value iteration. What the plan aims at, entering Good(CPT(r)) (paper 3)
  or the rule's outcome E2 itself, is its reward setting (rl.reward).

`Knowledge` (devlearn/control/explore.py) calls `observe` with each learning pass's stream and
`replan` after the pass; the controller calls `update` when an RL action ends; `goal_plans`
gives the plans acted on for a goal where they differ from the exploring ones. An RL
problem (devlearn/control/rl_problem.py) holds the tables either planner writes.
"""

from __future__ import annotations

import torch

from devlearn.control import options
from devlearn.control.rl_problem import GoalPlan, RLProblem, RLSettings


class Planner:
    """What both planners share: an episode that ended in Good is counted (the problem's
    `reached`, read by contexts.within_plan); nothing is learned from the stream."""

    aims_at_e2 = False  # the plan's reward is the rule's outcome, so it brings E1 about too

    def __init__(self, settings: RLSettings):
        self.settings = settings

    def observe(self, problems, rule_of: dict[int, int], stream) -> None:
        """A learning pass's resolved stretch of the stream (`LearningPass.stream`)."""

    def replan(self, problems, tables, rule_of: dict[int, int]) -> None:
        """After a learning pass: the problems' exploring plans, as the tables now stand."""

    def goal_plans(self, problems, tables, rule_of: dict[int, int]) -> dict[int, GoalPlan]:
        """{id(problem): its plan for acting on a goal} where that is not the problem's own."""
        return {}

    def update(self, problem: RLProblem, state: int, action: int, reward: float, next_state, next_action) -> None:
        """An RL action's end: (s, a) -> r, s' (then a'); next_state None = Good reached (terminal)."""
        problem.reached += next_state is None


class Sarsa(Planner):
    """On-line Sarsa(lambda) (paper 3, rl.lam, rl.gamma)."""

    def update(self, problem: RLProblem, state: int, action: int, reward: float, next_state, next_action) -> None:
        """delta = r + gamma Q(s', a') - Q(s, a); e(s, a) = 1 (replacing traces); every traced
        cell moves by alpha(s, a) delta e(s, a) with alpha = 1 / n(s, a); traces decay by
        gamma lambda."""
        settings = self.settings
        row = problem.row(state)
        problem.visits[row, action] += 1
        future = 0.0 if next_state is None else settings.gamma * float(problem.values(next_state)[next_action])
        delta = reward + future - float(problem.q[row, action])
        problem.trace[row, action] = 1.0
        # only the cells visited this episode carry a trace: update those, not the whole table
        cell = row * problem.n_actions + action
        if cell not in problem.traced:
            problem.traced.append(cell)
        traced = torch.tensor(problem.traced)
        q, trace, visits = problem.q.view(-1), problem.trace.view(-1), problem.visits.view(-1)
        q[traced] += delta * trace[traced] / visits[traced].to(torch.float64)
        trace[traced] *= settings.gamma * settings.lam
        super().update(problem, state, action, reward, next_state, next_action)


class ValueIteration(Planner):
    """Q planned from each problem's transition model (devlearn/control/options.py): rl.reward,
    rl.step_gamma, rl.iterations, rl.settle_steps; rl.goal_prior_failures for the goal plans."""

    def __init__(self, settings: RLSettings):
        super().__init__(settings)
        self.aims_at_e2 = settings.aims_at_e2

    def observe(self, problems, rule_of: dict[int, int], stream) -> None:
        options.observe(
            problems,
            rule_of,  # the rules the stream's columns are: those of the last pass
            stream.motor_e1,
            stream.codes,
            stream.activated,
            stream.succeeded,
            with_outcomes=self.aims_at_e2,
            settle_steps=self.settings.settle_steps,
        )

    def replan(self, problems, tables, rule_of: dict[int, int]) -> None:
        """Every problem's exploring plan from its model at once (no prior), written into it."""
        settings = self.settings
        options.plan(problems, tables, rule_of, settings.step_gamma, settings.iterations, settings.reward)

    def goal_plans(self, problems, tables, rule_of: dict[int, int]) -> dict[int, GoalPlan]:
        """With rl.goal_prior_failures, each problem's plan again with the prior: exploration
        should try the way a lucky transition suggests (it is how the model learns it was luck);
        a goal should take the way tried often."""
        settings = self.settings
        if settings.goal_prior_failures == 0.0:
            return {}
        plans = options.solve(
            problems,
            tables,
            rule_of,
            settings.step_gamma,
            settings.iterations,
            settings.reward,
            settings.goal_prior_failures,
        )
        return {id(plan[0]): GoalPlan(*plan[:4]) for plan in plans}  # (problem, states, actions, Q, n)


def make_planner(settings: RLSettings) -> Planner:
    """The planner rl.learner names."""
    return ValueIteration(settings) if settings.learner == "model" else Sarsa(settings)
