import pytest
import torch

from devlearn.learner import LearnerContext
from devlearn.task import PAPER_GOALS, TaskConfig, goals_from_config
from devlearn.world.physics import Geometry, load_model
from devlearn.world.world import WorldConfig

torch.set_num_threads(1)  # as every entry point does (train.threads): the tests see the runs' numbers

GOALS = PAPER_GOALS


def pytest_collection_modifyitems(items):
    """The slow tests first (a stable sort keeps the rest in order): with two workers a
    multi-minute test that starts last is the suite's whole tail."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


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


def autonomous_config(run_dir, *overrides, wandb: str = "disabled", agent: str = "autonomous_2008"):
    """A short training run of the autonomous agent (devlearn.train's config), quiet; the
    paper's configuration unless `agent` names the default (autonomous)."""
    from hydra import compose, initialize_config_dir

    from devlearn.config import CONF_DIR

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(
            config_name="config",
            overrides=[
                f"agent={agent}",
                "train.progress=false",
                f"wandb.mode={wandb}",
                f"train.run_dir={run_dir}",
                *overrides,
            ],
        )


@pytest.fixture(scope="session")
def babbled_knowledge(tmp_path_factory):
    """The babbling benchmark's knowledge alone (`benchmarks.abstraction --out`), 3,000 steps."""
    import subprocess
    import sys

    path = tmp_path_factory.mktemp("babble") / "babble.pt"
    done = subprocess.run(
        [sys.executable, "-m", "benchmarks.abstraction", "--steps", "3000", "--out", str(path)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    return path
