"""The developmental timeline (devlearn/timeline.py): rules and landmarks placed in their
group at the timestep they appeared, and exploration's share per group per interval."""

import json
import subprocess
import sys

import pytest

from devlearn.timeline import GROUP_OF, GROUPS, appearances, consequent_variable, exploration_shares, summarise
from devlearn.world import perception
from tests.conftest import autonomous_config


def test_every_variable_has_one_group():
    assert sorted(GROUP_OF) == sorted(perception.NAMES)
    assert sum(len(names) for names in GROUPS.values()) == perception.N_VARIABLES


def test_a_rule_is_grouped_by_its_consequent():
    assert consequent_variable("<{cx, cy} : d -> 0 => bx' -> (-inf, 0)>") == "bx_dot"
    assert consequent_variable("<{} : ux -> (300, inf) => hx' -> (0, inf)>") == "hx_dot"
    assert consequent_variable("<{bx} : bx -> (11.5, inf) => ba -> 0>") == "ba"
    with pytest.raises(ValueError, match="not a rule"):
        consequent_variable("ux -> 0")


def test_a_planted_history_is_laid_out_where_it_was_planted():
    history = [
        {"timestep": 1000, "kind": "rule", "rule": "<{} : ux -> (0, inf) => hx' -> (0, inf)>"},
        {"timestep": 1500, "kind": "landmark", "variable": "ux", "value": 300.0, "from_rule": None},
        {"timestep": 9000, "kind": "rule", "rule": "<{cx} : ux -> (0, inf) => d' -> (-inf, 0)>"},
        {"timestep": 9000, "kind": "replaced", "rule": "<{} : uy -> (0, inf) => hy' -> (0, inf)>"},
        {"timestep": 40000, "kind": "rule", "rule": "<{cx, cy} : d -> 0 => bx' -> (-inf, 0)>"},
        {"timestep": 60000, "kind": "landmark", "variable": "bx", "value": 11.5, "from_rule": "..."},
    ]
    found = appearances(history)
    assert [(a["timestep"], a["group"]) for a in found] == [
        (1000, "hand motion"),
        (1500, "motor"),
        (9000, "hand-block relation"),
        (40000, "block motion"),
        (60000, "block motion"),
    ]
    # cumulative counts per checkpoint: the agent sets out for the hand first, the block later
    rows = [
        {"timestep": 0, "training": {}},
        {"timestep": 20000, "training": {"explored": {"hx_dot": 90, "d_dot": 10}}},
        {"timestep": 40000, "training": {"explored": {"hx_dot": 120, "d_dot": 40, "bx_dot": 40}}},
    ]
    shares = exploration_shares(rows)
    assert [s["timestep"] for s in shares] == [20000, 40000]
    assert shares[0]["activations"] == 100 and shares[0]["share"]["hand motion"] == pytest.approx(0.9)
    assert shares[1]["activations"] == 100  # the interval's own, not the running total
    assert shares[1]["share"]["hand motion"] == pytest.approx(0.3)
    assert shares[1]["share"]["block motion"] == pytest.approx(0.4)
    summary = summarise(found, shares)["groups"]
    assert summary["hand motion"]["first_rule"] == 1000 and summary["block motion"]["first_rule"] == 40000
    assert summary["block motion"]["first_landmark"] == 60000 and summary["block in view"]["first_rule"] is None
    assert summary["hand motion"]["share_first"] == pytest.approx(0.9)


def test_a_serial_arm_history_is_grouped_by_its_own_declaration():
    """The serial arm's rules read in its own symbols: a torque turning its joint is the arm's
    pose, the hand's motion under a torque the hand's; the arm/block world knows no q1'."""
    from devlearn.world.serial_arm import SERIAL_ARM

    history = [
        {"timestep": 500, "kind": "rule", "rule": "<{} : tau1 -> (500, inf) => q1' -> (0, inf)>"},
        {"timestep": 700, "kind": "landmark", "variable": "q2", "value": 2.85, "from_rule": "..."},
        {"timestep": 8000, "kind": "rule", "rule": "<{q1, q2} : tau2 -> (-inf, -500) => hy' -> (0, inf)>"},
    ]
    found = appearances(history, SERIAL_ARM)
    assert [(a["timestep"], a["group"]) for a in found] == [(500, "arm pose"), (700, "arm pose"), (8000, "hand motion")]
    shares = exploration_shares([{"timestep": 20000, "training": {"explored": {"q1_dot": 3, "hy_dot": 1}}}], SERIAL_ARM)
    assert shares[0]["share"]["arm pose"] == pytest.approx(0.75) and shares[0]["share"]["hand motion"] == 0.25
    summary = summarise(found, shares, SERIAL_ARM)["groups"]
    assert list(summary)[:3] == ["motor", "arm pose", "hand motion"] and summary["arm pose"]["first_rule"] == 500
    with pytest.raises(ValueError, match="not a rule description in world 'arm_block'"):
        consequent_variable(history[0]["rule"])


def test_a_training_run_records_what_the_agent_set_out_to_do_and_draws_its_timeline(tmp_path):
    from devlearn.train import run

    cfg = autonomous_config(tmp_path, "eval.trials=4", "train.steps=6000", "train.checkpoint_every=2000")
    run(cfg)
    rows = [json.loads(line) for line in (tmp_path / "knowledge.jsonl").read_text().splitlines()]
    trained = [row for row in rows if row["timestep"] > 0]
    for row in trained:  # every rule the controller set out to activate is counted by its E2
        assert sum(row["training"]["explored"].values()) == row["training"]["activations"]
    assert trained[-1]["training"]["activations"] > trained[0]["training"]["activations"] > 0
    done = subprocess.run(
        [sys.executable, "-m", "devlearn.timeline", str(tmp_path), "--out", str(tmp_path / "pictures")],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["intervals"] == 3 and (tmp_path / "pictures" / "timeline.png").exists()
    assert summary["groups"]["hand motion"]["rules_made"] > 0


def test_the_timeline_of_a_directory_that_is_no_run_is_one_clear_line(tmp_path):
    done = subprocess.run([sys.executable, "-m", "devlearn.timeline", str(tmp_path)], capture_output=True, text=True)
    assert done.returncode != 0 and "nor a checkpoint" in done.stderr


def test_the_paper_claims_are_read_where_planted(geometry):
    """benchmarks.paper_claims on an abstraction with the knowledge each claim asks for
    planted: landmarks at the tray's edge, the reach limit and the dead zone, a rule for the
    block leaving view and one for moving away from the block."""
    import torch

    from benchmarks.paper_claims import measure_seed
    from devlearn.model.abstraction import Abstraction, AbstractionConfig
    from devlearn.world.arm_block import ARM_BLOCK

    abstraction = Abstraction(
        AbstractionConfig.from_dict({"variable_ranges": ARM_BLOCK.ranges(geometry)}), ARM_BLOCK.variables
    )
    index = perception.index
    planted = (("ux", 305.0), ("ux", -298.0), ("uy", 310.0), ("bx", 12.8), ("bx", 10.5), ("hy", -9.9), ("hx", 4.0))
    for name, value in planted:
        abstraction.insert_landmark(index(name), value)
    spaces = abstraction.spaces

    def event(name, code):
        return [index(name), code, code]

    bx_edge = spaces.values(index("bx")).index(12.8) * 2 + 1
    away = int(spaces.n_values(index("d_dot"))) - 1  # d' -> (0, inf)
    abstraction.rules.add(
        torch.tensor([event("bx", bx_edge), event("ux", 0), event("ux", 0)]),
        torch.tensor([event("ba", 0), event("d_dot", away), event("hx_dot", 0)]),
        timestep=0,
    )
    abstraction.rules.context[2, 0] = index("hy")  # a hand-motion rule with the hand's position in its context
    abstraction.rules.context[0, 0] = index("bx")  # the block leaves view: when bx reaches the edge
    found = measure_seed(abstraction, geometry)
    assert found["motor_landmarks"]["ux"] == [-298.0, 305.0] and found["motor_landmarks"]["uy"][1] == 310.0
    # bx is the block's centre: it leaves the tray's support at 12 + 1; 10.5 is no edge
    assert found["tray_edge_landmarks"] == {"bx": [12.8], "by": []}
    [gone] = found["rules_block_leaves_view"]
    assert gone["rule"] == abstraction.describe_rule(0) and gone["context_holds_bx_or_by"]
    assert gone["best_reliability"] == round(float(abstraction.rules.best_reliability[0]), 4)
    assert found["reach_limit_landmarks"] == {"hx": [], "hy": [-9.9]}  # hx = 4.0 is no limit
    assert found["hand_motion_rules"] == 1 and found["hand_motion_rules_with_hand_position"] == 1
    assert found["rules_moving_away"] == 1 and found["rules"] == 3


def test_the_timeline_of_babbled_knowledge_has_its_appearances_and_no_exploration(babbled_knowledge, tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "devlearn.timeline", str(babbled_knowledge), "--out", str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["intervals"] == 0 and summary["groups"]["hand motion"]["first_rule"] is not None
    assert (tmp_path / "timeline.png").exists()


def test_the_learners_trained_on_the_toward_goal_are_read_from_their_curves_alone(tmp_path):
    """A toward sweep keeps curve.csv and no summary.json: each seed's final rate is read from
    its curve, and a directory with no run is refused in one line."""
    import pytest

    from benchmarks.paper_claims import trained_on_toward

    for seed, (hard, uniform) in enumerate(((0.9, 0.8), (0.7, 0.6))):
        run = tmp_path / "tile_sarsa" / f"seed_{seed}"
        run.mkdir(parents=True)
        rows = ["timestep,regime,successes,trials,success_rate", "0,hard,5,100,0.05", "0,uniform,9,100,0.09"]
        rows += [f"40000,hard,{round(hard * 100)},100,{hard}", f"40000,uniform,{round(uniform * 100)},100,{uniform}"]
        (run / "curve.csv").write_text("\n".join(rows) + "\n")
    found = trained_on_toward(tmp_path)
    assert found == {"tile_sarsa": {"hard": [0.9, 0.7], "uniform": [0.8, 0.6], "steps": 40000}}
    with pytest.raises(SystemExit, match="no <agent>/seed_K/curve.csv"):
        trained_on_toward(tmp_path / "tile_sarsa" / "seed_0" / "nothing")
