"""A world is a declaration: the learner's code takes every name, kind and span from it."""

import ast
from pathlib import Path

import pytest

from devlearn.model import Abstraction, AbstractionConfig
from devlearn.world.arm_block import ARM_BLOCK
from devlearn.world.declaration import DECLARED, Variable, WorldDeclaration, world_named
from devlearn.world.world import WorldConfig

PACKAGE = Path(__file__).resolve().parent.parent / "devlearn"


def test_the_arm_block_declaration_spans_every_variable_and_a_direction_spans_its_magnitude():
    geometry = ARM_BLOCK.geometry()
    ranges = ARM_BLOCK.ranges(geometry)
    assert set(ranges) == set(ARM_BLOCK.names) and len(ARM_BLOCK.names) == 17
    assert ARM_BLOCK.motors == ("ux", "uy") and ranges["ux"] == geometry.motor_high - geometry.motor_low == 2000.0
    for name in ARM_BLOCK.names:
        if name.endswith("_dot"):
            assert ranges[name] == ranges[name[: -len("_dot")]]
    assert ranges["cx"] == ranges["hx"] + ranges["bx"]


def test_initial_landmarks_come_from_the_declaration_by_kind_unless_declared():
    model = Abstraction(AbstractionConfig(variable_ranges=ARM_BLOCK.ranges(ARM_BLOCK.geometry())), ARM_BLOCK.variables)
    marks = {name: model.spaces.values(i) for i, name in enumerate(model.names)}
    assert marks["ux"] == [0.0] and marks["hx_dot"] == [0.0] and marks["ba"] == [0.5]
    assert marks["d"] == [0.0]  # declared: touching
    assert marks["hx"] == [] and marks["cx"] == []
    assert Variable("x", "x", "magnitude", "a position", landmarks=(1.0, 2.0)).initial_landmarks == (1.0, 2.0)


def test_a_declared_world_other_than_the_arm_block_drives_the_abstraction_by_its_own_names():
    """Two joint angles and a torque: the abstraction learns nothing of the arm/block names."""
    variables = (
        Variable("tau", "tau", "motor", "a torque"),
        Variable("q", "q", "magnitude", "a joint angle", landmarks=(0.5,)),
        Variable("q_dot", "q'", "direction", "its change"),
    )
    world = WorldDeclaration("hinge", variables, lambda geometry: {"tau": 4.0, "q": 3.0}, make=None, geometry=None)
    assert world.ranges(None) == {"tau": 4.0, "q": 3.0, "q_dot": 3.0}
    model = Abstraction(AbstractionConfig(variable_ranges=world.ranges(None)), world.variables)
    assert model.names == ["tau", "q", "q_dot"] and model.rates == {1: 2}
    assert model.spaces.values(1) == [0.5]
    with pytest.raises(KeyError, match="unknown variable 'hx' in world 'hinge'; its variables are tau, q, q_dot"):
        world.index("hx")
    # no groups declared: one per kind, in the kinds' order; declared groups must hold every variable once
    assert world.variable_groups == {"motor": ("tau",), "magnitude": ("q",), "direction": ("q_dot",)}
    grouped = WorldDeclaration("hinge", variables, None, None, None, {"motor": ("tau",), "joint": ("q", "q_dot")})
    assert list(grouped.variable_groups) == ["motor", "joint"]
    with pytest.raises(ValueError, match="its groups must hold each of its variables once"):
        WorldDeclaration("hinge", variables, None, None, None, {"motor": ("tau",), "joint": ("q",)})


def test_a_world_says_which_variables_a_motor_moves_alone_and_the_pictures_read_it():
    """The arm/block world's forces move the hand along one axis each; the serial arm's torques
    move nothing alone (what a torque does to the hand depends on the pose), so Figure 3 draws
    its actions as the torques themselves, unless the agent acts through its motor map."""
    from devlearn.pictures import motor_axes
    from devlearn.world.serial_arm import SERIAL_ARM

    assert ARM_BLOCK.motor_moves == {"ux": ("hx", "cx"), "uy": ("hy", "cy")} and SERIAL_ARM.motor_moves == {}
    for world, expected in (
        (ARM_BLOCK, {"hx": ("ux",), "cx": ("ux",), "hy": ("uy",), "cy": ("uy",)}),
        (SERIAL_ARM, {}),
    ):
        model = Abstraction(AbstractionConfig(variable_ranges=world.ranges(world.geometry())), world.variables)
        assert motor_axes(model) == expected
    # through the agent's motor map the serial arm's motors move the hand as the forces do
    assert motor_axes(model, mapped=True) == {"hx": ("tau1",), "cx": ("tau1",), "hy": ("tau2",), "cy": ("tau2",)}


def test_an_unknown_kind_world_or_env_world_is_refused_in_one_line():
    with pytest.raises(ValueError, match="unknown kind 'continuous'"):
        Variable("x", "x", "continuous", "a position")
    with pytest.raises(ValueError, match="unknown world 'moon'; the worlds are arm_block"):
        world_named("moon")
    with pytest.raises(ValueError, match="unknown env.world 'moon'"):
        WorldConfig(world="moon")
    assert world_named("arm_block") is ARM_BLOCK


def test_a_world_is_found_by_its_variables_names_as_a_checkpoint_stores_them():
    from devlearn.world.declaration import world_with_names

    assert world_with_names(list(ARM_BLOCK.names)) is ARM_BLOCK
    assert world_with_names(world_named("serial_arm").names).name == "serial_arm"
    with pytest.raises(ValueError, match="no declared world has the variables ux, hx"):
        world_with_names(["ux", "hx"])


def test_the_learner_packages_name_no_declared_world_variable():
    """devlearn/model, devlearn/qualitative and devlearn/control hold no string that is a
    variable name of a declared world (comments and docstrings aside): they read names from
    the declaration."""
    names = {name for world in DECLARED for name in world_named(world).names}
    found = []
    for package in ("model", "qualitative", "control"):
        for path in sorted((PACKAGE / package).glob("*.py")):
            tree = ast.parse(path.read_text())
            docstrings = {
                id(node.body[0].value)
                for node in ast.walk(tree)
                if isinstance(node, (ast.Module, ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef))
                and node.body
                and isinstance(node.body[0], ast.Expr)
                and isinstance(node.body[0].value, ast.Constant)
            }
            found += [
                f"{path.relative_to(PACKAGE)}:{node.lineno}: {node.value!r}"
                for node in ast.walk(tree)
                if isinstance(node, ast.Constant) and node.value in names and id(node) not in docstrings
            ]
    assert found == []
