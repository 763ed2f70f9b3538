import pytest
import torch

from devlearn.learner import LearnerContext
from devlearn.task import PAPER_GOALS, TaskConfig, goals_from_config
from devlearn.world.physics import Geometry, load_model
from devlearn.world.world import WorldConfig

torch.set_num_threads(1)  # as every entry point does (train.threads): the tests see the runs' numbers

GOALS = PAPER_GOALS


@pytest.fixture(scope="session")
def geometry():
    return Geometry.from_model(load_model())


@pytest.fixture(scope="session")
def goals():
    return goals_from_config(GOALS)


@pytest.fixture
def task():
    return TaskConfig()


@pytest.fixture
def world_config():
    return WorldConfig()


@pytest.fixture
def context(geometry, goals):
    return LearnerContext(geometry, goals, seed=0)


def xy(*pairs):
    return torch.tensor(pairs, dtype=torch.float64)
