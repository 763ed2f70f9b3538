"""One source of defaults: what conf/ says is what the code does when conf/ is not read.

Every learner's constructor defaults (for the autonomous agent, its sections' dataclasses)
equal its conf/agent file, and the world, task, training, evaluation and wandb dataclasses
equal their conf/ groups. A named variant (tile_sarsa_paper; autonomous, the default, against
the paper's autonomous_2008) differs only in what it names."""

import dataclasses

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from devlearn.config import CONF_DIR
from devlearn.registry import REGISTRY, learner_class
from devlearn.schema import EvalConf, TrainConf, TuneConf, WandbConf, agent_schema
from devlearn.task import TaskConfig
from devlearn.world.world import WorldConfig

VARIANTS = {  # what each variant changes
    "tile_sarsa_paper": {"state_variables.arm_block", "state_variables.serial_arm", "tile_widths.cx", "tile_widths.cy"},
    "autonomous": {  # the default: the paper's mechanisms with the measured switches
        "abstraction.stream.break_at_resets",
        "abstraction.landmarks.move_nearby",
        "abstraction.landmarks.move_cost",
        "abstraction.contexts.positions_only",
        "abstraction.rules.state_before_e1",
        "abstraction.rules.replace_outpredicted",
        "abstraction.rules.reject_for",
        "abstraction.rules.judge_since_reliable",
        "rl.learner",
        "rl.reward",
        "rl.reach_unplanned",
        "rl.plan_variables",
        "rl.settle_steps",
        "rl.goal_prior_failures",
        "rl.keep_reordered",
        "rl.inherit_splits",
        "rl.shelve_plans",
        "explore.competence_progress",
        "motor_map.babble_steps",
    },
}


def differences(conf, code, path=""):
    if isinstance(conf, dict) and isinstance(code, dict):
        found = [f"{path}.{k}: only in {'conf/' if k in conf else 'the code'}" for k in set(conf) ^ set(code)]
        for key in set(conf) & set(code):
            found += differences(conf[key], code[key], f"{path}.{key}")
        return found
    if isinstance(conf, (list, tuple)) and isinstance(code, (list, tuple)):
        conf, code = list(conf), list(code)
    return [] if conf == code else [f"{path}: conf/ {conf!r}, code {code!r}"]


def composed(*overrides):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides))


@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_each_learner_defaults_equal_its_conf_file(name):
    conf = OmegaConf.to_container(composed(f"agent={name}").agent, resolve=True)
    code = OmegaConf.to_container(OmegaConf.structured(agent_schema(name, learner_class(name))))
    found = differences(conf, code)
    allowed = VARIANTS.get(name, set())
    assert [d for d in found if d.split(":")[0].lstrip(".") not in allowed] == []
    assert len(found) == len(allowed)  # the variant does change what it names


@pytest.mark.parametrize(
    "group,cls",
    [
        ("env", WorldConfig),
        ("task", TaskConfig),
        ("train", TrainConf),
        ("eval", EvalConf),
        ("wandb", WandbConf),
        ("tune", TuneConf),
    ],
)
def test_each_config_group_equals_its_dataclass(group, cls):
    conf = OmegaConf.to_container(composed()[group], resolve=False)
    assert differences(conf, dataclasses.asdict(cls())) == []


def test_a_changed_default_is_caught():
    """The comparison has teeth: a knob changed in the config shows as a difference."""
    conf = OmegaConf.to_container(composed("agent=ppo", "agent.action_hold=1").agent, resolve=True)
    code = OmegaConf.to_container(OmegaConf.structured(agent_schema("ppo", learner_class("ppo"))))
    assert differences(conf, code) == [".action_hold: conf/ 1, code 10"]
