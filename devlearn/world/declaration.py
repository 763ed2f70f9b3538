"""A world is a declaration: what the learners may know of it before they act.

A world declares its variables (name, the paper's symbol, kind and meaning, and any landmark
it starts with), the span of each in its geometry, and how to build N of it. The abstraction,
the controllers and every learner take names, kinds, spans and motors from the declaration, so
no learner's code names a world's variables. `world_named` finds a declared world by the name
`env.world` gives it (conf/env/).
"""

from __future__ import annotations

import dataclasses
import importlib
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

KINDS = ("motor", "magnitude", "boolean", "direction")
# the declared worlds: name -> module:attribute of its declaration (imported when asked for)
DECLARED = {"arm_block": "devlearn.world.arm_block:ARM_BLOCK", "serial_arm": "devlearn.world.serial_arm:SERIAL_ARM"}


@dataclass(frozen=True)
class Variable:
    name: str  # identifier used in code, configs and observation keys
    symbol: str  # the paper's notation
    kind: str  # motor | magnitude | boolean | direction (`x_dot` is the direction of change of `x`)
    meaning: str
    landmarks: tuple[float, ...] | None = None  # its first landmarks; None: those of its kind

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"variable {self.name!r}: unknown kind {self.kind!r}; the kinds are {', '.join(KINDS)}")

    @property
    def initial_landmarks(self) -> tuple[float, ...]:
        """Where its quantity space starts cut: a motor or a direction of change at 0 (its sign,
        paper 2.1), a boolean between false and true, a magnitude nowhere unless declared."""
        if self.landmarks is not None:
            return self.landmarks
        return {"motor": (0.0,), "direction": (0.0,), "boolean": (0.5,)}.get(self.kind, ())


def rates_of(variables) -> dict[int, int]:
    """Positions of (magnitude variable -> its direction-of-change variable) in a variable list,
    by the naming rule (`x_dot` is the direction of change of `x`)."""
    names = [v.name for v in variables]
    return {
        names.index(v.name[: -len("_dot")]): i
        for i, v in enumerate(variables)
        if v.kind == "direction" and v.name.endswith("_dot") and v.name[: -len("_dot")] in names
    }


@dataclass(frozen=True)
class WorldDeclaration:
    """One world as the learners may know it: its variables in the order of the [N, V] tensor
    its perception returns, their spans in its geometry, its builder and its geometry."""

    name: str
    variables: tuple[Variable, ...]
    spans: Callable[[Any], dict[str, float]]  # geometry -> span of each motor, magnitude and boolean
    make: Callable[..., Any]  # (n_worlds, world config, seed) -> the batched world
    geometry: Callable[[], Any]  # its sizes, read off its asset
    # its variables grouped by their distance from the motors, nearest first (the developmental
    # timeline's rows, devlearn/timeline.py); empty: one group per kind
    groups: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    # the variables each motor moves alone, whatever the rest (the arm/block world's forces move the
    # hand along one axis); empty where a motor's effect depends on other variables (the serial arm)
    motor_moves: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    # a world whose motors each turn a joint: the joints' angles, the effector they move and the
    # positions it acts on in the effector's axes (agent.motor_map, devlearn/model/motor_map.py);
    # empty where each motor moves the effector itself (the arm/block world)
    joints: tuple[str, ...] = ()
    effector: tuple[str, ...] = ()
    effector_targets: tuple[str, ...] = ()
    # the variables each motor moves alone once the motor map makes it a command of the effector's
    # motion (the serial arm's tau1: hx and cx), as `motor_moves` for a world without joints
    mapped_motor_moves: Mapping[str, tuple[str, ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        grouped = sorted(name for names in self.groups.values() for name in names)
        if self.groups and grouped != sorted(self.names):
            raise ValueError(f"world {self.name!r}: its groups must hold each of its variables once")

    @property
    def variable_groups(self) -> dict[str, tuple[str, ...]]:
        """The declared groups, or one group per kind of variable when none are declared."""
        if self.groups:
            return dict(self.groups)
        return {kind: names for kind in KINDS if (names := tuple(v.name for v in self.variables if v.kind == kind))}

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables)

    @property
    def motors(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables if v.kind == "motor")

    def index(self, name: str) -> int:
        """Column of a variable in the [N, V] tensor; a clear error for an unknown name."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(
                f"unknown variable {name!r} in world {self.name!r}; its variables are {', '.join(self.names)}"
            ) from None

    def indices(self, names) -> list[int]:
        return [self.index(n) for n in names]

    def training_world(self, config, seed: int):
        """One world as undirected training sees it: its config with the block resets on (paper 5)."""
        return self.make(1, dataclasses.replace(config, block_resets=True), seed=seed)

    def task_worlds(self, n_worlds: int, config, seed: int):
        """N worlds as the task's trials and episodes see them: the block resets off (a trial ends
        at the block's first motion)."""
        return self.make(n_worlds, dataclasses.replace(config, block_resets=False), seed=seed)

    def ranges(self, geometry) -> dict[str, float]:
        """Span of every variable in this geometry, for the abstraction's tolerances and landmark
        spacing: a direction of change spans what its magnitude spans."""
        ranges = dict(self.spans(geometry))
        for magnitude, rate in rates_of(self.variables).items():
            ranges[self.variables[rate].name] = ranges[self.variables[magnitude].name]
        return ranges


def for_world(setting, world: str, what: str):
    """A setting given per world (a mapping from world names) -> `world`'s value; any other
    setting as given. A per-world setting that does not name `world` is refused in one line."""
    if not isinstance(setting, Mapping):
        return setting
    if world not in setting:
        raise ValueError(f"{what} given for {', '.join(setting)}, not for world {world!r}")
    return setting[world]


def world_named(name: str) -> WorldDeclaration:
    """The declared world of that name; a clear error for an unknown one."""
    if name not in DECLARED:
        raise ValueError(f"unknown world {name!r}; the worlds are {', '.join(sorted(DECLARED))}")
    module, attribute = DECLARED[name].split(":")
    return getattr(importlib.import_module(module), attribute)


def world_with_names(names) -> WorldDeclaration:
    """The declared world whose variables are these names, in this order (a checkpoint's
    abstraction stores its names); a clear error when no world declares them."""
    names = tuple(names)
    for name in DECLARED:
        world = world_named(name)
        if world.names == names:
            return world
    raise ValueError(
        f"no declared world has the variables {', '.join(names)}; the worlds are {', '.join(sorted(DECLARED))}"
    )
