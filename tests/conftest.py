import pytest
import torch

from devlearn.evaluation import goals_from_config
from devlearn.learner import LearnerContext
from devlearn.world.physics import Geometry, load_model
from devlearn.world.world import WorldConfig

GOALS = {
    "left": {"target": ["bx_dot", -1], "wrong": [["bx_dot", 1], ["by_dot", 1], ["by_dot", -1]]},
    "right": {"target": ["bx_dot", 1], "wrong": [["bx_dot", -1], ["by_dot", 1], ["by_dot", -1]]},
    "forward": {"target": ["by_dot", 1], "wrong": [["by_dot", -1], ["bx_dot", 1], ["bx_dot", -1]]},
}


@pytest.fixture(scope="session")
def geometry():
    return Geometry.from_model(load_model())


@pytest.fixture(scope="session")
def goals():
    return goals_from_config(GOALS)


@pytest.fixture
def world_config():
    return WorldConfig()


@pytest.fixture
def context(geometry, goals):
    return LearnerContext(geometry, goals, seed=0)


def xy(*pairs):
    return torch.tensor(pairs, dtype=torch.float64)
