"""The shared evaluator (DESIGN section 4; paper section 5): every learner is scored here.

A trial places the block at random within reach and the hand at random clear of it,
picks a goal, and gives the learner 300 timesteps. The trial succeeds when the block
first moves in the goal's direction; it fails when the block first moves in a wrong
direction, or when time runs out. The trial set is a pure function of (seed, regime, n),
so every learner meets the same trials, and all trials of a checkpoint run side by side
in one batched world.

Regimes filter goals with two geometric predicates:
  possible(goal): the hand can stand behind the block's face opposite the goal
    direction: the point block - (2.0 + approach_margin) * direction lies within reach.
  easy(goal): one straight-line motion does it: the hand starts wholly behind that face,
    (hand - block) . (-direction) >= 2.0, so a straight line to the face touches nothing
    else first. (The reach box is convex, so that line stays within reach.)
uniform draws uniformly among possible goals; hard among possible goals that are not
easy. A placement with no goal left is redrawn.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from typing import Mapping, Sequence

import torch

from devlearn.learner import Goal, Learner
from devlearn.world import perception
from devlearn.world.physics import Geometry
from devlearn.world.placement import Placement
from devlearn.world.world import ArmBlockWorld, WorldConfig

REGIMES = ("uniform", "hard")
_CHUNK = 256  # placements are drawn in fixed chunks so a smaller n gives a prefix of a larger one


def goals_from_config(goals: Mapping[str, Mapping]) -> list[Goal]:
    """Goals from config entries {name: {target: [var, sign], wrong: [[var, sign], ...]}}."""
    parsed = []
    for name, entry in goals.items():
        def event(pair, what):
            variable, sign = pair
            perception.index(variable)  # unknown variable: clear error
            if sign not in (-1, 1):
                raise ValueError(f"goal {name!r}: {what} sign must be -1 or 1, got {sign!r}")
            return (str(variable), int(sign))

        parsed.append(Goal(name, event(entry["target"], "target"), tuple(event(w, "wrong") for w in entry["wrong"])))
    if not parsed:
        raise ValueError("no goals configured")
    return parsed


def select_goals(goals: Sequence[Goal], names: Sequence[str] | None) -> list[Goal]:
    if not names:
        return list(goals)
    by_name = {g.name: g for g in goals}
    unknown = [n for n in names if n not in by_name]
    if unknown:
        raise ValueError(f"unknown goal {unknown[0]!r}; the goals are {', '.join(by_name)}")
    return [by_name[n] for n in names]


def _directions(goals: Sequence[Goal]) -> torch.Tensor:
    return torch.tensor([g.direction for g in goals], dtype=torch.float64)  # [G, 2]


def possible(goals: Sequence[Goal], hand: torch.Tensor, block: torch.Tensor, geometry: Geometry, approach_margin: float) -> torch.Tensor:
    """[n, G] bool: the hand can get behind the block for each goal."""
    del hand  # possibility depends on the block alone: the hand can always go round it
    stand = block[:, None, :] - (geometry.contact_distance + approach_margin) * _directions(goals)[None]
    low = torch.tensor(geometry.reach_low, dtype=torch.float64)
    high = torch.tensor(geometry.reach_high, dtype=torch.float64)
    return ((stand >= low) & (stand <= high)).all(dim=2)


def easy(goals: Sequence[Goal], hand: torch.Tensor, block: torch.Tensor, geometry: Geometry) -> torch.Tensor:
    """[n, G] bool: a single straight-line motion from the hand's start achieves the goal."""
    behind = ((hand - block)[:, None, :] * -_directions(goals)[None]).sum(dim=2)
    return behind >= geometry.contact_distance


@dataclass
class Trials:
    hand: torch.Tensor  # [n, 2] hand start
    block: torch.Tensor  # [n, 2] block position
    goal: torch.Tensor  # [n] index into goals
    goals: Sequence[Goal]
    regime: str
    seed: int

    def __len__(self) -> int:
        return len(self.goal)


def draw_trials(
    generator: torch.Generator,
    regime: str,
    n: int,
    goals: Sequence[Goal],
    geometry: Geometry,
    placement: Placement,
    approach_margin: float,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """n trials (hand [n, 2], block [n, 2], goal [n]) of `regime`, drawn from `generator`."""
    if regime not in REGIMES:
        raise ValueError(f"unknown regime {regime!r}; the regimes are {', '.join(REGIMES)}")
    if n <= 0:
        raise ValueError(f"the number of trials must be positive, got {n}")
    hands, blocks, chosen = [], [], []
    count = 0
    while count < n:
        hand, block = placement.draw(_CHUNK, generator)
        allowed = possible(goals, hand, block, geometry, approach_margin)
        if regime == "hard":
            allowed &= ~easy(goals, hand, block, geometry)
        # A uniform choice among the allowed goals (drawn for every row to keep streams aligned).
        scores = torch.rand(_CHUNK, len(goals), generator=generator, dtype=torch.float64)
        goal = torch.where(allowed, scores, torch.full_like(scores, -1.0)).argmax(dim=1)
        keep = allowed.any(dim=1)
        hands.append(hand[keep]), blocks.append(block[keep]), chosen.append(goal[keep])
        count += int(keep.sum())
    return torch.cat(hands)[:n], torch.cat(blocks)[:n], torch.cat(chosen)[:n]


def make_trials(
    seed: int,
    regime: str,
    n: int,
    goals: Sequence[Goal],
    geometry: Geometry,
    world_config: WorldConfig,
    approach_margin: float,
) -> Trials:
    """The trial set for (seed, regime, n): identical for every learner and every call."""
    generator = torch.Generator().manual_seed(int(seed) * 1_000_003 + zlib.crc32(regime.encode()))
    placement = Placement(geometry, world_config.placement_margin, world_config.start_gap)
    hand, block, goal = draw_trials(generator, regime, n, goals, geometry, placement, approach_margin)
    return Trials(hand, block, goal, list(goals), regime, seed)


@dataclass
class EvaluationResult:
    outcome: torch.Tensor  # [n] +1 success, -1 wrong direction first, 0 time ran out
    steps: torch.Tensor  # [n] timestep of the outcome (the time limit for time-outs)
    block_motion: torch.Tensor  # [n, 2] block displacement from its start at the outcome (or the end)
    trials: Trials

    @property
    def successes(self) -> int:
        return int((self.outcome == 1).sum())

    @property
    def success_rate(self) -> float:
        return self.successes / len(self.outcome)

    def summary(self) -> dict:
        per_goal = {}
        for i, goal in enumerate(self.trials.goals):
            mask = self.trials.goal == i
            per_goal[goal.name] = {"trials": int(mask.sum()), "successes": int((self.outcome[mask] == 1).sum())}
        return {
            "regime": self.trials.regime,
            "trials": len(self.outcome),
            "successes": self.successes,
            "success_rate": self.success_rate,
            "wrong_direction": int((self.outcome == -1).sum()),
            "timeouts": int((self.outcome == 0).sum()),
            "per_goal": per_goal,
        }


def _event_columns(goals: Sequence[Goal]) -> tuple[torch.Tensor, torch.Tensor]:
    """[G, 1 + W] variable columns and signs; column 0 is the target event."""
    width = 1 + max(len(g.wrong) for g in goals)
    columns = torch.zeros(len(goals), width, dtype=torch.long)
    signs = torch.zeros(len(goals), width, dtype=torch.float64)  # sign 0 pads: never fires
    for i, goal in enumerate(goals):
        for j, (variable, sign) in enumerate((goal.target, *goal.wrong)):
            columns[i, j] = perception.index(variable)
            signs[i, j] = sign
    return columns, signs


def block_outcomes(variables: torch.Tensor, goal: torch.Tensor, goals: Sequence[Goal], threshold: float) -> torch.Tensor:
    """[N] +1 the target event fired, -1 a wrong one did, 0 neither, at this step.

    Events fire when sign * value > threshold; if several fire at once, the largest wins.
    """
    columns, signs = _event_columns(goals)
    values = torch.gather(variables, 1, columns[goal]) * signs[goal]
    fired = values > threshold
    winner = values.masked_fill(~fired, float("-inf")).argmax(dim=1)
    outcome = torch.where(winner == 0, 1, -1)
    return torch.where(fired.any(dim=1), outcome, torch.zeros_like(outcome))


def evaluate(
    learner: Learner,
    trials: Trials,
    world_config: WorldConfig,
    steps: int = 300,
    motion_threshold: float = 0.02,
    world: ArmBlockWorld | None = None,
) -> EvaluationResult:
    """Run every trial side by side in one batched world; the learner acts greedily."""
    n = len(trials)
    world_config = WorldConfig(**{**world_config.__dict__, "block_resets": False})
    world = world or ArmBlockWorld(n, world_config, seed=trials.seed)
    variables = world.reset(hand_xy=trials.hand, block_xy=trials.block)
    learner.begin_trials()
    learner.reset(torch.ones(n, dtype=torch.bool))
    outcome = torch.zeros(n, dtype=torch.long)
    when = torch.full((n,), steps, dtype=torch.long)
    done = torch.zeros(n, dtype=torch.bool)
    block_columns = perception.indices(["bx", "by"])
    block_start = variables[:, block_columns].clone()
    block_motion = torch.zeros(n, 2, dtype=torch.float64)
    for t in range(1, steps + 1):
        motors = learner.act(variables.clone(), trials.goal, explore=False)
        motors = torch.where(done[:, None], torch.zeros_like(motors), motors)
        variables = world.step(motors)
        now = block_outcomes(variables, trials.goal, trials.goals, motion_threshold)
        fresh = (~done) & (now != 0)
        outcome[fresh], when[fresh] = now[fresh], t
        live = ~done
        block_motion[live] = variables[live][:, block_columns] - block_start[live]
        done |= fresh
        if done.all():
            break
    return EvaluationResult(outcome, when, block_motion, trials)
