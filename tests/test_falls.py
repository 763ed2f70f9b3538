"""benchmarks.falls: a fall between two checkpoints is read along each goal's chain, and the
first change found is the one planted."""

import torch

from benchmarks.falls import CAUSES, cause, drops, goal_chain, reread
from devlearn.agent import AutonomousLearner
from devlearn.world import perception

index = perception.index


def event(abstraction, name, sign):
    variable = index(name)
    return [variable, *abstraction.spaces.codes_with_sign(variable, sign)]


def plant_push_left(learner, reliability, context=("cx",)):
    """<{context} : d -> 0 => bx' -> (-inf, 0)>, the paper's push left, with a planted best reliability."""
    abstraction = learner.abstraction
    d = index("d")
    touching = [d, 1, 1]  # d at its landmark 0 (code 2i + 1 is landmark i)
    abstraction.rules.add(torch.tensor([touching]), torch.tensor([event(abstraction, "bx_dot", -1)]), timestep=0)
    rule = len(abstraction.rules) - 1
    for slot, name in enumerate(context):
        abstraction.rules.context[rule, slot] = index(name)
    abstraction.rules.best_reliability[rule] = reliability
    learner.knowledge.refresh()
    return rule


def test_each_planted_change_is_the_cause_found(context):
    learner = AutonomousLearner(context)
    left = [g.name for g in context.goals].index("left")
    assert goal_chain(learner, left) is None
    plant_push_left(learner, 0.7)
    first = goal_chain(learner, left)
    assert first["rule"].startswith("<{cx} : d -> 0 => bx' -> (-inf, 0)") and first["context"] == ["cx"]
    assert cause(None, first) == "rule made" and cause(first, None) == "no rule for the goal"
    assert cause(first, goal_chain(learner, left)) == "nothing along the chain changed"

    learner.abstraction.insert_landmark(index("cx"), 2.0)  # a landmark on the goal rule's context
    learner.knowledge.refresh()
    cut = goal_chain(learner, left)
    assert cut["landmarks"]["cx"] == [2.0]
    assert cause(first, cut) == "landmarks on the context inserted or moved"

    learner.abstraction.rules.context[0, 1] = index("cy")
    learner.knowledge.refresh()
    assert cause(cut, goal_chain(learner, left)) == "context changed"
    widened = goal_chain(learner, left)

    plant_push_left(learner, 0.9, context=("cy",))  # a more reliable predictor of the same goal
    outranked = goal_chain(learner, left)
    assert outranked["uid"] != widened["uid"] and cause(widened, outranked) == "rule outranked, the old one still there"


def test_only_falls_of_at_least_the_threshold_are_read(tmp_path):
    curve = tmp_path / "curve.csv"
    rows = ["timestep,regime,successes,trials,success_rate"]
    for step, hard, uniform in ((0, 0.1, 0.1), (20000, 0.9, 0.5), (40000, 0.75, 0.45), (60000, 0.8, 0.5)):
        rows += [f"{step},hard,0,100,{hard}", f"{step},uniform,0,100,{uniform}"]
    curve.write_text("\n".join(rows) + "\n")
    assert drops(curve, 0.1, ["hard", "uniform"]) == [
        {"regime": "hard", "from": 20000, "to": 40000, "rates": [0.9, 0.75]}
    ]
    assert len(drops(curve, 0.05, ["hard", "uniform"])) == 2


def chain(plan_variables, landmarks=(2.0,), uid=7):
    """A goal's chain as the tool stores it: the rule {cx}, its plan over plan_variables (None: no plan)."""
    plan = (
        None
        if plan_variables is None
        else {"variables": list(plan_variables), "states": 81, "states_knowing_a_way": 60}
    )
    return {
        "uid": uid,
        "context": ["cx"],
        "landmarks": {"cx": list(landmarks)},
        "good": ["cx (2.0, inf)"],
        "plan": plan,
        "e1_rule": None,
        "uids": {uid},
    }


def test_a_plan_widened_over_another_variable_or_gone_is_found_before_a_landmark_moved():
    """A one-variable context is planned over two; the second changing (cy to the block's bx) or
    the plan going is a change of the plan's space, read before the landmarks on the context."""
    before = chain(("cx", "cy"))
    assert cause(before, chain(("cx", "bx"), landmarks=(2.2,))) == "plan's variables changed, or its plan made or gone"
    assert cause(before, chain(None)) == "plan's variables changed, or its plan made or gone"
    assert cause(before, chain(("cx", "cy"), landmarks=(2.2,))) == "landmarks on the context inserted or moved"
    assert cause(before, chain(("cx", "cy"))) == "nothing along the chain changed"
    assert {
        cause(before, chain(v, landmarks=lm)) for v in (None, ("cx", "bx"), ("cx", "cy")) for lm in ((2.0,), (3.0,))
    } <= set(CAUSES)


def test_a_stored_report_is_read_again_and_a_changed_rule_keeps_its_stored_cause():
    public = {k: v for k, v in chain(("cx", "cy")).items() if k != "uids"}
    moved = {**public, "plan": None}
    other = {**public, "uid": 8}
    report = {
        "goals": {
            "left": {
                "cause": "landmarks on the context inserted or moved",
                "lost": 3,
                "before": public,
                "after": moved,
            },
            "right": {"cause": "rule replaced, the old one gone", "lost": 2, "before": public, "after": other},
        }
    }
    found = reread(report)["goals"]
    assert found["left"]["cause"] == "plan's variables changed, or its plan made or gone"
    assert found["right"]["cause"] == "rule replaced, the old one gone"
