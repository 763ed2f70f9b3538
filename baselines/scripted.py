"""A hand-written controller from the world's geometry, and a random-motor floor.

The scripted controller proves the evaluation tasks solvable and the evaluator right.
For the goal direction g it works in the block's frame: `behind` = (hand - block) . (-g)
(how far the hand is on the side it must push from) and `across` = the perpendicular
offset. It goes round the block (out sideways, back along -g), lines up, and strikes
with full force along g. It touches the block only in the strike. On a serial arm (a
geometry with an `arm`) the hand's moves become the joints' through the arm's Jacobian,
and the hand goes behind the block down a passing lane (its reach is no box).
"""

from __future__ import annotations

import torch

from devlearn.learner import HeldActions, Learner, LearnerContext
from devlearn.model.motor_map import torques_for_turns


def force_towards(error: torch.Tensor, dead_zone: float, gain: float, tolerance: float, high: float) -> torch.Tensor:
    """Force that moves the hand by `error` (per axis): past the dead zone, proportional."""
    force = torch.sign(error) * (dead_zone + gain * error.abs()).clamp(max=high)
    return torch.where(error.abs() > tolerance, force, torch.zeros_like(force))


def torques_along(jacobian: torch.Tensor, direction: torch.Tensor, dead_zone: float, strength: float) -> torch.Tensor:
    """[N, 2, 2] a serial arm's Jacobians, [N, 2] hand directions -> [N, 2] torques that move
    its hand along each direction: the joint that turns most at `dead_zone` + `strength`, the
    other past the dead zone in the ratio of the turns."""
    way = torch.linalg.solve(jacobian, direction[:, :, None])[:, :, 0]
    most = way.abs().amax(dim=1, keepdim=True).clamp(min=1e-9)
    return torch.sign(way) * (dead_zone + strength * way.abs() / most)


class ScriptedController(Learner):
    name = "scripted"

    def __init__(
        self,
        context: LearnerContext,
        stand_off: float = 0.5,
        line_up: float = 0.3,
        clearance: float = 0.7,
        gain: float = 700.0,
        tolerance: float = 0.05,
        joint_gain: float = 10000.0,
    ):
        super().__init__(context)
        self.stand_off = stand_off  # how far behind the face the hand lines up
        self.line_up = line_up  # |across| below this counts as level with the block
        self.clearance = clearance  # sideways gap kept while going round the block
        self.gain, self.tolerance, self.joint_gain = gain, tolerance, joint_gain
        self.directions = torch.tensor([g.direction for g in context.goals], dtype=torch.float64)
        self.hand_columns, self.block_columns = context.world.indices(["hx", "hy"]), context.world.indices(["bx", "by"])
        # a world whose hand is on a serial arm is driven through the arm's Jacobian
        self.arm = getattr(context.geometry, "arm", None)
        self.angle_columns = context.world.indices(["q1", "q2"]) if self.arm is not None else None

    def act(self, variables: torch.Tensor, goals: torch.Tensor, explore: bool = False) -> torch.Tensor:
        geometry = self.context.geometry
        touch = geometry.contact_distance
        g = self.directions[goals]  # [N, 2]
        perpendicular = torch.stack([-g[:, 1], g[:, 0]], dim=1)
        hand, block = variables[:, self.hand_columns], variables[:, self.block_columns]
        relative = hand - block
        behind = (relative * -g).sum(dim=1)
        across = (relative * perpendicular).sum(dim=1)

        # Which side to pass the block on: the hand's own side, unless reach forbids it.
        side = torch.where(across >= 0, 1.0, -1.0)
        # Aim past the `clear_sideways` threshold by twice the tolerance, so the hand stops
        # (within tolerance of its aim) on the far side of the threshold.
        passing = touch + self.clearance + 2 * self.tolerance
        waypoint = block + passing * side[:, None] * perpendicular
        blocked = ~geometry.within_reach(waypoint)
        side = torch.where(blocked, -side, side)

        in_position = behind >= touch + 0.5 * self.stand_off
        level = across.abs() <= self.line_up
        clear_sideways = across.abs() >= touch + self.clearance

        target_behind = torch.where(in_position | clear_sideways, touch + self.stand_off, behind)
        target_across = torch.where(
            in_position, torch.zeros_like(across), torch.where(clear_sideways, across, side * passing)
        )
        if self.arm is not None:  # the arm's reach is no box: go behind on a straight line down the passing lane
            lane = torch.where(across >= 0, passing + self.clearance, -passing - self.clearance)
            target_across = torch.where(clear_sideways & ~in_position, lane, target_across)
        # Going round: first sideways (keep `behind`), then back along -g (keep `across`).
        error_behind = target_behind - behind
        error_across = target_across - across
        error_behind = torch.where(~in_position & ~clear_sideways, torch.zeros_like(error_behind), error_behind)
        along, sideways = -g * error_behind[:, None], perpendicular * error_across[:, None]
        move = along + sideways
        # Once lined up, keep striking until contact: the strike itself shrinks `behind`.
        strike = level & (behind >= 0.5 * touch)
        if self.arm is not None:
            return self._joint_torques(variables[:, self.angle_columns], move, g, strike)
        motors = force_towards(move, geometry.dead_zone, self.gain, self.tolerance, geometry.motor_high)
        motors = torch.where(strike[:, None], g * geometry.motor_high, motors)
        return motors

    def _joint_torques(self, angles: torch.Tensor, move: torch.Tensor, g: torch.Tensor, strike: torch.Tensor):
        """The serial arm: the hand's move becomes the joints' (inverse Jacobian, the elbow kept
        off straight by its limit), each driven past the dead zone in proportion (the joints' damping
        is `joint_gain` / `gain` times the hand's in the arm/block world); a strike turns them at
        full torque in the ratio that moves the hand along the goal."""
        geometry, arm = self.context.geometry, self.arm
        jacobian = torch.from_numpy(arm.jacobian(angles.numpy()))  # [N, 2 (x, y), 2 (joints)]
        turn = torch.linalg.solve(jacobian, move[:, :, None])[:, :, 0]
        moving = turn.abs() > self.tolerance / (arm.upper_arm + arm.forearm)
        torques = torques_for_turns(turn, self.joint_gain, geometry.dead_zone, geometry.motor_high, moving)
        full = torques_along(jacobian, g, geometry.dead_zone, geometry.motor_high - geometry.dead_zone)
        return torch.where(strike[:, None], full, torques)


class RandomMotors(Learner):
    """The floor: uniform random motor forces, each held for `hold` timesteps."""

    name = "random"

    def __init__(self, context: LearnerContext, hold: int = 10):
        super().__init__(context)
        self.hold = hold
        self.held = HeldActions(1, hold, (2,), torch.float64)  # checks hold >= 1
        self.generator = torch.Generator().manual_seed(context.seed)

    def reset(self, worlds: torch.Tensor) -> None:
        if len(self.held) != len(worlds):
            self.held = HeldActions(len(worlds), self.hold, (2,), torch.float64)
        self.held.restart(worlds)

    def act(self, variables: torch.Tensor, goals: torch.Tensor, explore: bool = False) -> torch.Tensor:
        n = len(variables)
        geometry = self.context.geometry
        if len(self.held) != n:
            self.reset(torch.ones(n, dtype=torch.bool))
        # draw for every world each step (a fixed random stream), keep the draws of those due
        draw = geometry.motor_low + (geometry.motor_high - geometry.motor_low) * torch.rand(
            n, 2, generator=self.generator, dtype=torch.float64
        )
        due = self.held.due()
        self.held.set(due, draw[due])
        self.held.tick()
        return self.held.action.clone()
