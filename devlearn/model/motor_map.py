"""The motor map: how a wanted motion of the effector becomes torques, in a world whose motors
each turn a joint (the serial arm, where what a torque does to the hand depends on the pose:
the paper's next step, section 6).

A developmental stage before any rule (docs/serial_arm.md#where-it-breaks): the agent babbles
its torques for `babble_steps` timesteps, each drawn uniformly in its range and held 7-13
steps (`TorqueBabble`), and fits from them (`LearnedMotorMap`)

* the Jacobian of the effector's place on the joint angles at a pose: least squares of the
  effector's moves on the joints' turns over the `neighbours` babbled steps nearest that pose;
* the torque that turns a joint at a speed: dead zone + gain x rad/s, fitted to the steps whose
  torque had been held 3 steps or more, away from the ends of the joint's seen range.

Afterwards (`EffectorCommands`) the agent's motors command the effector's motion along each of
its axes, as the arm/block world's forces move its hand (a speed of (|u| - dead zone) /
`hand_damping` a second), turned into torques through the map every step; the joints' angles
and turns are the map's and read 0 to the rules; with `workspace` a command carries the
effector no further than where the block was seen during the stage.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Callable

import torch

from devlearn.world.declaration import WorldDeclaration, for_world, rates_of

# one babbled step: angles before (J), the joints' turns (J), the effector's move (E), the
# torques (J) and how many steps each had been held (J); J = E = 2
ROW_FIELDS = ("angles", "turns", "moves", "torques", "held")
ROW_WIDTH = 2 * len(ROW_FIELDS)


def torques_for_turns(
    turn: torch.Tensor, gain: float, dead_zone: float, high: float, moving: torch.Tensor
) -> torch.Tensor:
    """[N, 2] joint turns -> torques: each `moving` joint past the dead zone by `gain` x its
    turn, both scaled down together when one would pass `high`, so the hand keeps its direction."""
    room = high - dead_zone
    speed = gain * turn.abs()
    speed = speed * (room / speed.amax(dim=1, keepdim=True).clamp(min=room))
    return torch.where(moving, torch.sign(turn) * (dead_zone + speed), torch.zeros_like(turn))


def effector_speed(commands, dead_zone: float, hand_damping: float, effector=None, bound=None) -> torch.Tensor:
    """[N, E] effector commands -> speeds (units a second): (|u| - dead zone) / `hand_damping`
    along each axis, as the arm/block world's forces move its hand; with `bound`, none that
    would carry the [N, E] `effector` further out than it on that axis."""
    commands = commands.to(torch.float64)
    speed = torch.sign(commands) * (commands.abs() - dead_zone).clamp(min=0.0) / hand_damping
    if bound is not None:
        speed = torch.where(effector * torch.sign(speed) >= bound, torch.zeros_like(speed), speed)
    return speed


@dataclass
class MotorMap:
    """What turns an effector motion into torques: the Jacobian of the effector's place on the
    joint angles at a pose, and the torque that turns a joint at a speed (`dead_zone` + `gain` x
    rad/s)."""

    jacobian: Callable[[torch.Tensor], torch.Tensor]  # [N, 2] joint angles -> [N, 2, 2] d(effector) / d(angles)
    gain: float
    dead_zone: float

    def torques(self, speed: torch.Tensor, angles: torch.Tensor, high: float) -> torch.Tensor:
        """[N, 2] wanted effector speeds (units a second) at [N, 2] joint angles -> [N, 2] torques."""
        turn = torch.linalg.solve(self.jacobian(angles), speed[:, :, None])[:, :, 0]  # rad/s per joint
        return torques_for_turns(turn, self.gain, self.dead_zone, high, turn != 0)


class TorqueBabble:
    """Motor babbling: each motor drawn uniformly in [low, high] and held `hold_min` + 1 to
    `hold_max` + 1 steps (a step longer than `devlearn.model.babble`'s hold); `next()` gives
    ([M] torques, [M] steps each has been held)."""

    def __init__(self, low: float, high: float, n_motors: int, hold_min: int = 6, hold_max: int = 12):
        self.low, self.high, self.hold_min, self.hold_max = low, high, hold_min, hold_max
        self.motors = torch.zeros(n_motors, dtype=torch.float64)
        self.left = torch.zeros(n_motors, dtype=torch.long)  # steps each motor still holds its command
        self.held = torch.zeros(n_motors)

    def next(self, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
        n = len(self.motors)
        redraw = self.left <= 0
        draws = self.low + (self.high - self.low) * torch.rand(n, generator=generator, dtype=torch.float64)
        holds = torch.randint(self.hold_min, self.hold_max + 1, (n,), generator=generator)
        self.motors = torch.where(redraw, draws, self.motors)
        self.left = torch.where(redraw, holds, self.left - 1)
        self.held = self.held + 1
        self.held[redraw] = 1
        return self.motors, self.held

    def state_dict(self) -> dict:
        return {"motors": self.motors.clone(), "left": self.left.clone(), "held": self.held.clone()}

    def load_state_dict(self, state: dict) -> None:
        self.motors, self.left, self.held = state["motors"].clone(), state["left"].clone(), state["held"].clone()


def babbled_row(before: torch.Tensor, after: torch.Tensor, torques, held, joints: list[int], effector: list[int]):
    """One babbled step as a row of ROW_FIELDS, from the [V] variables before and after it."""
    return torch.cat(
        [before[joints], after[joints] - before[joints], after[effector] - before[effector], torques, held]
    )


class LearnedMotorMap:
    """A motor map fitted to babbled rows ([N, ROW_WIDTH], ROW_FIELDS), `control_timestep` seconds a step:
    the Jacobian at a pose by least squares of the moves on the turns of the `neighbours` rows
    nearest it; per joint, torque = dead zone + gain x rad/s over the rows whose torque had been
    held 3 steps or more and whose joint lay 0.1 rad inside its seen range, the joints' fits
    averaged."""

    def __init__(self, rows: torch.Tensor, control_timestep: float, neighbours: int = 24):
        if len(rows) < neighbours:
            raise ValueError(f"a motor map needs at least {neighbours} babbled steps, got {len(rows)}")
        self.rows, self.neighbours = rows, neighbours
        self.angles, self.turns, self.moves = rows[:, 0:2], rows[:, 2:4], rows[:, 4:6]
        torques, held = rows[:, 6:8], rows[:, 8:10]
        gains, dead_zones = [], []
        for joint in (0, 1):  # torque `joint` turns joint `joint`
            seen = self.angles[:, joint]
            inside = (seen > seen.min() + 0.1) & (seen < seen.max() - 0.1)
            speeds = self.turns[:, joint].abs() / control_timestep
            settled = inside & (held[:, joint] >= 3) & (speeds > 0.05)
            design = torch.stack([torch.ones_like(speeds[settled]), speeds[settled]], dim=1)
            fit = torch.linalg.lstsq(design, torques[settled, joint].abs()[:, None]).solution[:, 0]
            dead_zone, gain = fit.tolist()
            gains.append(gain)
            dead_zones.append(dead_zone)
        self.gains, self.dead_zones = gains, dead_zones
        self.map = MotorMap(self.jacobian, sum(gains) / 2, sum(dead_zones) / 2)

    def jacobian(self, angles: torch.Tensor) -> torch.Tensor:
        """[N, 2] joint angles -> [N, 2, 2]: least squares of moves = J turns over the nearest
        babbled steps."""
        nearest = torch.cdist(angles.to(torch.float64), self.angles).topk(self.neighbours, largest=False).indices
        turns, moves = self.turns[nearest], self.moves[nearest]  # [N, K, 2]
        return torch.linalg.lstsq(turns, moves).solution.transpose(1, 2)


@dataclass
class MotorMapSettings:
    """agent.motor_map (conf/agent/autonomous_2008.yaml documents each). `babble_steps` is one
    number for every world or a mapping from world names (`for_world` picks one)."""

    babble_steps: int | Mapping[str, int] = 0
    neighbours: int = 24
    hand_damping: float = 70.0
    workspace: bool = True

    def __post_init__(self) -> None:
        steps = self.babble_steps.values() if isinstance(self.babble_steps, Mapping) else [self.babble_steps]
        for babble_steps in steps:
            if not isinstance(babble_steps, int) or babble_steps < 0 or 0 < babble_steps < self.neighbours:
                raise ValueError(
                    f"babble_steps must be 0 (off) or at least neighbours ({self.neighbours}), got {babble_steps!r}"
                )
        if self.neighbours < 3 or self.hand_damping <= 0:
            raise ValueError(f"need neighbours >= 3 and hand_damping > 0, got {self.neighbours}, {self.hand_damping}")

    def for_world(self, world: str) -> MotorMapSettings:
        """These settings with `babble_steps` that of `world` (given per world, one must name it)."""
        return replace(self, babble_steps=int(for_world(self.babble_steps, world, "babble_steps")))


class EffectorCommands:
    """The agent's motors as commands of its effector's motion, through a motor map learned by
    babbling (the module's docstring). Before the map is fitted its commands are the torques."""

    def __init__(self, world: WorldDeclaration, geometry, settings: MotorMapSettings):
        if not world.joints or not world.effector:
            raise ValueError(
                f"agent.motor_map: world {world.name!r} declares no joints and effector to map"
                " (set agent.motor_map.babble_steps=0)"
            )
        rates = rates_of(world.variables)
        self.settings = settings
        self.joints, self.effector = world.indices(world.joints), world.indices(world.effector)
        self.turns = [rates[j] for j in self.joints]  # the joints' directions of change
        self.targets = world.indices(world.effector_targets)  # where the block is, in the effector's axes
        self.motors = world.indices(world.motors)
        self.dead_zone, self.high = float(geometry.dead_zone), float(geometry.motor_high)
        self.effector_half = float(geometry.hand_half)
        self.learned: LearnedMotorMap | None = None
        self.workspace: torch.Tensor | None = None  # [E] half-widths the effector stays within
        self._timestep = 0.0  # seconds a babbled step lasted (the fit's)

    @property
    def fitted(self) -> bool:
        return self.learned is not None

    def fit(self, rows: torch.Tensor, targets_seen: torch.Tensor, control_timestep: float) -> None:
        """The map from the stage's babbled rows; the workspace from the largest |target| seen."""
        self.learned = LearnedMotorMap(rows, control_timestep, self.settings.neighbours)
        self.workspace = targets_seen + self.effector_half if self.settings.workspace else None
        self._timestep = control_timestep

    def seen(self, variables: torch.Tensor, commands: torch.Tensor) -> torch.Tensor:
        """[N, V] variables as the rules see them: the joints' angles and turns at 0, the motors
        the effector commands last issued."""
        if not self.fitted:
            return variables
        seen = variables.clone()
        seen[:, self.joints + self.turns] = 0.0
        seen[:, self.motors] = commands.to(seen.dtype)
        return seen

    def torques(self, commands: torch.Tensor, variables: torch.Tensor) -> torch.Tensor:
        """[N, M] effector commands at [N, V] variables (the world's own) -> [N, M] torques."""
        if not self.fitted:
            return commands
        effector = variables[:, self.effector].to(torch.float64)
        # the workspace: no further out than where the block has been seen
        speed = effector_speed(commands, self.dead_zone, self.settings.hand_damping, effector, self.workspace)
        angles = variables[:, self.joints].to(torch.float64)
        return self.learned.map.torques(speed, angles, self.high)

    def state_dict(self) -> dict:
        if not self.fitted:
            return {}
        return {"rows": self.learned.rows.clone(), "workspace": self.workspace, "timestep": self._timestep}

    def load_state_dict(self, state: dict) -> None:
        if not state:
            self.learned, self.workspace = None, None
            return
        self._timestep = state["timestep"]
        self.learned = LearnedMotorMap(state["rows"], state["timestep"], self.settings.neighbours)
        self.workspace = state["workspace"]
