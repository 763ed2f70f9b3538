"""Planted-truth tests of the learned abstraction: cutpoints, contingencies, contexts."""

import pytest
import torch

from devlearn.model import Abstraction, AbstractionConfig
from devlearn.model.abstraction import RuleSettings, StreamSettings
from devlearn.qualitative import QuantitySpaces, best_cutpoints
from devlearn.world.arm_block import ARM_BLOCK
from devlearn.world.declaration import Variable
from devlearn.world.world import WorldConfig


def test_cutpoint_lands_where_success_flips():
    generator = torch.Generator().manual_seed(0)
    values = torch.rand(200, 1, generator=generator, dtype=torch.float64) * 8 - 2
    cut, gain, accepted = best_cutpoints(values, values[:, 0] > 2.0)
    assert accepted[0] and abs(float(cut[0]) - 2.0) < 0.1


def test_mdl_rejects_cuts_on_independent_labels():
    generator = torch.Generator().manual_seed(1)
    rejected = 0
    for _ in range(200):
        values = torch.rand(200, 1, generator=generator, dtype=torch.float64)
        labels = torch.rand(200, generator=generator) < 0.5
        rejected += int(not best_cutpoints(values, labels)[2][0])
    assert rejected >= 190  # at least 95% of 200 draws


def test_quantity_space_codes_and_insertion_map():
    spaces = QuantitySpaces(1, torch.tensor([1e-3]), max_landmarks=4)
    spaces.insert(0, 0.0)
    insertion = spaces.insert(0, 2.0)
    codes = spaces.code(torch.tensor([[-1.0], [0.0005], [1.0], [2.0], [3.0]], dtype=torch.float64))
    assert codes[:, 0].tolist() == [0, 1, 2, 3, 4]
    assert insertion.split_code == 2
    assert insertion.new_range(0, 0) == (0, 0) and insertion.new_range(2, 2) == (2, 4)
    assert insertion.new_range(1, 2) == (1, 4) and insertion.new_range(0, 1) == (0, 1)


def test_one_value_codes_as_the_batched_coder_does():
    """Values on, near (inside and just outside the tolerance) and between landmarks."""
    spaces = QuantitySpaces(2, torch.tensor([1e-3, 0.5]), max_landmarks=4)
    for variable, value in ((0, -1.0), (0, 2.0), (1, 0.0), (1, 3.0), (1, 7.5)):
        spaces.insert(variable, value)
    generator = torch.Generator().manual_seed(0)
    marks = torch.tensor([-1.0, 2.0, 0.0, 3.0, 7.5], dtype=torch.float64)
    offsets = torch.tensor([0.0, 1e-3, -1e-3, 1.1e-3, 0.5, -0.5, 0.51, 0.3])
    values = torch.cat([marks[:, None] + offsets[None, :] * scale for scale in (1.0, 1.0 + 1e-9)]).reshape(-1)
    values = torch.cat([values, torch.empty(200).uniform_(-10, 10, generator=generator).double()])
    for variable in (0, 1):
        batched = spaces.code_rows(values[None, :], torch.tensor([variable]))[0].tolist()
        assert [spaces.code_value(variable, float(v)) for v in values] == batched
    # one observation of every variable (the per-step path), and a few at once, as the batch does
    pairs = torch.stack([values, values.flip(0)], 1)  # [n, V]
    batched = spaces.code(pairs)
    assert torch.equal(torch.stack([spaces.code(row) for row in pairs]), batched)
    assert torch.equal(torch.cat([spaces.code(pairs[i : i + 5]) for i in range(0, len(pairs), 5)]), batched)


MOTOR = Variable("m", "m", "motor", "planted motor")
RESPONSE = Variable("x_dot", "x'", "direction", "follows m -> (0, inf)")
NOISE = Variable("y_dot", "y'", "direction", "independent of m")
CONTEXT = Variable("c", "c", "magnitude", "gates the response")


def planted_stream(steps, seed, gate=False, probability=0.9):
    """m switches sign at random; x_dot goes positive within 2 steps of m -> (0, inf) with
    `probability` (only when c > 0 if gate), else it is rarely positive; y_dot is independent."""
    generator = torch.Generator().manual_seed(seed)
    rows = torch.zeros(steps, 4, dtype=torch.float64)  # m, x_dot, y_dot, c
    m = -500.0
    pending = -1
    for t in range(steps):
        c = float(torch.rand(1, generator=generator) * 10 - 5)
        if float(torch.rand(1, generator=generator)) < 0.2:
            new = float(torch.rand(1, generator=generator) * 2000 - 1000)
            if m <= 0 < new:
                fires = float(torch.rand(1, generator=generator)) < probability and (not gate or c > 0)
                if fires:
                    pending = t + 1 + int(torch.randint(0, 2, (1,), generator=generator))
            m = new
        x = 1.0 if t == pending or (t == pending + 1 and pending >= 0) else 0.0
        if float(torch.rand(1, generator=generator)) < 0.003:
            x = 1.0  # E2 otherwise rare
        y = 1.0 if float(torch.rand(1, generator=generator)) < 0.1 else 0.0
        rows[t] = torch.tensor([m, x, y, c])
    return rows


def settings(ranges, **rules) -> AbstractionConfig:
    """Learning every 100 timesteps on these short planted streams."""
    return AbstractionConfig(stream=StreamSettings(chunk=100), rules=RuleSettings(**rules), variable_ranges=ranges)


def abstraction(variables):
    return Abstraction(settings({"m": 2000.0, "x_dot": 2.0, "y_dot": 2.0, "c": 10.0}), variables)


def feed(model, rows):
    """A planted stream's rows carry their motor command in the motor columns."""
    model.observe(rows, rows[:, model.motor])


def test_planted_contingency_becomes_a_rule_and_an_independent_pair_does_not():
    model = abstraction([MOTOR, RESPONSE, NOISE, CONTEXT])
    feed(model, planted_stream(20_000, seed=2))
    model.flush()
    described = [model.describe_rule(r) for r in range(len(model.rules))]
    assert any("m -> (0, inf) => x' -> (0, inf)" in d for d in described), described
    assert not any("=> y'" in d for d in described), described


def test_context_sign_learns_landmark_and_good_side():
    model = abstraction([MOTOR, RESPONSE, CONTEXT])
    stream = planted_stream(30_000, seed=3, gate=True)
    feed(model, stream[:, [0, 1, 3]])
    model.flush()
    rules = model.find_rules(e1=("m", None), e2=("x_dot", None))
    rules = [r for r in rules if "x' -> (0, inf)" in model.describe_rule(r)]
    assert rules, [model.describe_rule(r) for r in range(len(model.rules))]
    rule = rules[0]
    landmarks = model.spaces.values(2)
    assert any(abs(mark) < 0.3 for mark in landmarks), landmarks
    assert model.rules.context_of(rule) == [2]
    good = model.context_tables().good(rule)
    zero = next(i for i, mark in enumerate(landmarks) if abs(mark) < 0.3)
    right_side = {2 * i for i in range(zero + 1, len(landmarks) + 1)}  # intervals above the landmark
    assert good and {cell[0] for cell in good} <= right_side | {2 * zero + 2}
    assert all(cell[0] > 2 * zero + 1 for cell in good)


def test_checkpoint_round_trip_keeps_the_knowledge(tmp_path):
    model = abstraction([MOTOR, RESPONSE, NOISE, CONTEXT])
    feed(model, planted_stream(5_000, seed=4))
    state = model.state_dict()
    torch.save(state, tmp_path / "model.pt")
    again = abstraction([MOTOR, RESPONSE, NOISE, CONTEXT])
    again.load_state_dict(torch.load(tmp_path / "model.pt", weights_only=True))
    assert again.knowledge() == model.knowledge()
    more = planted_stream(2_000, seed=5)
    feed(model, more), feed(again, more)
    model.flush(), again.flush()
    assert again.knowledge() == model.knowledge()


def test_babbling_in_the_real_world_finds_the_dead_zone_and_motor_rules(tmp_path):
    """Under random motor babbling the abstraction discovers that it takes a force of about
    300 to move the hand (landmarks on ux and uy near +-300) and learns rules from motor
    events to hand motion."""
    import subprocess
    import sys

    from benchmarks.abstraction import make_abstraction
    from devlearn.model import save_abstraction
    from devlearn.model.babble import babble

    model, babbling = make_abstraction()
    babble(model, ARM_BLOCK.training_world(WorldConfig(), 0), 8_000, seed=0, **babbling)
    for motor in ("ux", "uy"):
        marks = model.spaces.values(model.names.index(motor))
        for side in (300.0, -300.0):
            assert any(abs(m - side) < 35 for m in marks), (motor, marks)  # within ~12%
    described = [model.describe_rule(r) for r in range(len(model.rules))]
    assert any(d.split(" : ")[1].startswith("ux -> (") and "=> hx' -> (0, inf)" in d for d in described)
    assert any(d.split(" : ")[1].startswith("uy -> (") and "=> hy' -> (-inf, 0)" in d for d in described)

    path = tmp_path / "knowledge.pt"
    save_abstraction(path, model)
    shown = subprocess.run(
        [sys.executable, "-m", "devlearn.inspect", str(path), "--rules", "5"], capture_output=True, text=True
    )
    assert shown.returncode == 0 and "landmarks:" in shown.stdout and "ux" in shown.stdout
    bad = subprocess.run(
        [sys.executable, "-m", "devlearn.inspect", str(tmp_path / "none.pt")], capture_output=True, text=True
    )
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


def _full_rule_set(reliabilities=(0.8, 0.4)):
    """Two judged rules fill the set (max_rules = 2), both predicting y' -> (0, inf) from an
    event that never happens (c has no landmark yet, so c never changes value)."""
    model = Abstraction(
        settings({"m": 2000.0, "x_dot": 2.0, "y_dot": 2.0, "c": 10.0}, max_rules=2), [MOTOR, RESPONSE, NOISE, CONTEXT]
    )
    y_up = model.spaces.codes_with_sign(2, +1)
    model.rules.add(torch.tensor([[3, 0, 0], [3, 0, 0]]), torch.tensor([[2, *y_up], [2, *y_up]]), 0)
    model.rules.activations[:] = 250
    model.rules.best_reliability[:] = torch.tensor(reliabilities, dtype=torch.float64)
    return model


def test_a_full_rule_set_makes_room_for_an_event_no_rule_predicts():
    """With the rule set full, a planted contingency m -> (0, inf) => x' -> ... (an event no
    rule predicts) replaces the less reliable of two rules for the same event; while y' is
    still served by an unjudged rule, no room is made."""
    model = _full_rule_set()
    feed(model, planted_stream(20_000, seed=2))
    model.flush()
    described = [model.describe_rule(r) for r in range(len(model.rules))]
    assert len(model.rules) == 2
    assert any(": m -> (0, inf) => x' -> " in d for d in described), described
    assert model.rules.best_reliability.tolist().count(0.8) == 1  # the more reliable one stays
    assert any(h["kind"] == "replaced" for h in model.history)
    kept = _full_rule_set()
    kept.rules.activations[:] = 10  # neither rule judged yet: neither may be replaced
    feed(kept, planted_stream(20_000, seed=2))
    kept.flush()
    assert not any("=> x'" in kept.describe_rule(r) for r in range(len(kept.rules)))


def test_a_position_is_reachable_once_its_direction_is_predicted_both_ways():
    """Every event on c counts as a possible antecedent once rules reliably
    predict c' -> (-inf, 0) and c' -> (0, inf); one sign alone is not enough."""
    position = Variable("c", "c", "magnitude", "a position")
    rate = Variable("c_dot", "c'", "direction", "its change")
    model = Abstraction(settings({"m": 2000.0, "c": 10.0, "c_dot": 2.0}), [MOTOR, position, rate])
    model.insert_landmark(1, 2.0)
    on_c = model.table.index.variable_of == 1
    down, up = (model.spaces.codes_with_sign(2, sign) for sign in (-1, +1))
    m_down, m_up = (model.spaces.codes_with_sign(0, sign) for sign in (-1, +1))
    model.rules.add(torch.tensor([[0, *m_up]]), torch.tensor([[2, *up]]), 0)
    model.rules.best_reliability[:] = 0.9
    assert not model.reachable()[on_c].any()
    model.rules.add(torch.tensor([[0, *m_down]]), torch.tensor([[2, *down]]), 0)
    model.rules.best_reliability[:] = 0.9
    assert model.reachable()[on_c].all()
    model.rules.best_reliability[1] = 0.5  # no longer reliable
    assert not model.reachable()[on_c].any()


@pytest.mark.slow
def test_babbling_in_the_real_world_finds_contact_rules_with_the_hand_block_context():
    """Within 100,000 babbling timesteps the abstraction learns that touching
    the block moves it (rules d -> 0 => bx' / by' -> ...), with the hand's position relative to
    the block (cx or cy) as context and a landmark on cx within 0.1 of -2.0, where the two
    squares touch. (A context cell counts from 20 activations: at 50,000 steps the contact
    rules still have only the hand's motion as context.)"""
    from benchmarks.abstraction import make_abstraction
    from devlearn.model.babble import babble

    model, babbling = make_abstraction()
    babble(model, ARM_BLOCK.training_world(WorldConfig(), 0), 100_000, seed=0, **babbling)
    touching = 1  # the code of d's landmark 0
    contact = [r for name in ("bx_dot", "by_dot") for r in model.find_rules(e1=("d", touching), e2=(name, None))]
    described = [model.describe_rule(r) for r in contact]
    hand_block = {model.names.index("cx"), model.names.index("cy")}
    assert any(
        hand_block & set(model.rules.context_of(r)) and float(model.rules.best_reliability[r]) >= 0.6 for r in contact
    ), described
    assert any(abs(mark + 2.0) < 0.1 for mark in model.spaces.values(model.names.index("cx")))
    # and each push's Good lies on the side of the block that pushes it that way: the hand
    # right of it (cx > 0) for bx' < 0, left for bx' > 0, below (cy < 0) for by' > 0, above
    tables = model.context_tables()
    for name, axis in (("bx_dot", "cx"), ("by_dot", "cy")):
        variable, along = model.names.index(name), model.names.index(axis)
        for sign in (-1, 1):
            low, high = model.spaces.codes_with_sign(variable, sign)
            pushes = [
                r
                for r in contact
                if int(model.rules.e2[r, 0]) == variable
                and int(model.rules.e2[r, 1]) >= low
                and int(model.rules.e2[r, 2]) <= high
            ]
            sided = [r for r in pushes if along in model.rules.context_of(r) and tables.good(r)]
            assert sided, (name, sign, described)
            for r in sided:
                position = model.rules.context_of(r).index(along)
                for cell in tables.good(r):
                    lowest, highest = model.spaces.value_range(along, cell[position])
                    assert (lowest >= 0.0) if sign < 0 else (highest <= 0.0), (model.describe_rule(r), cell)


def test_inspect_names_a_checkpoint_from_another_version_in_one_line(tmp_path):
    import subprocess
    import sys

    from benchmarks.abstraction import make_abstraction
    from devlearn.checkpoints import atomic_write
    from devlearn.model import save_abstraction

    path = tmp_path / "knowledge.pt"
    save_abstraction(path, make_abstraction()[0])
    payload = torch.load(path, weights_only=True)
    payload["learner"]["abstraction"]["config"]["contexts"]["a_setting_from_the_future"] = 1
    atomic_write(path, lambda tmp: torch.save(payload, tmp))
    shown = subprocess.run([sys.executable, "-m", "devlearn.inspect", str(path)], capture_output=True, text=True)
    assert shown.returncode == 2 and len(shown.stderr.strip().splitlines()) == 1
    assert "a_setting_from_the_future" in shown.stderr


def test_an_activation_records_the_state_before_e1_when_asked():
    """E1 = c -> (0, inf), brought about by a command issued at c = -3 and held while c rises
    -3, -2, -1, +1: the activation stores c = +1 (the row E1 is seen, the paper's reading) or
    -1 (state_before_e1: the row before), also when E1 is seen in a later chunk of the stream."""
    position = Variable("c", "c", "magnitude", "a position")
    rate = Variable("c_dot", "c'", "direction", "its change")

    def stored(chunk: int, **rules) -> float:
        config = AbstractionConfig(
            stream=StreamSettings(chunk=chunk),
            rules=RuleSettings(**rules),
            variable_ranges={"m": 2000.0, "c": 10.0, "c_dot": 2.0},
        )
        model = Abstraction(config, [MOTOR, position, rate])
        model.insert_landmark(1, 0.0)
        above = model.spaces.codes_with_sign(1, 1)[1]  # c in (0, inf)
        model.rules.add(torch.tensor([[1, above, above]]), torch.tensor([[2, *model.spaces.codes_with_sign(2, 1)]]), 0)
        path = [(-500.0, -3.0), (-500.0, -3.0), (500.0, -3.0), (500.0, -2.0), (500.0, -1.0), (500.0, 1.0)]
        path += [(500.0, 1.5)] * 8
        rows = torch.tensor([[m, c, 0.0] for m, c in path], dtype=torch.float64)
        model.observe(rows, rows[:, :1])
        model.flush()
        values, _ = model.rules.samples(0)
        assert len(values) == 1
        return float(values[0, 1])

    for chunk in (100, 4):  # one pass, or the command's row in an earlier chunk than E1
        assert stored(chunk) == 1.0
        assert stored(chunk, state_before_e1=True) == -1.0


def test_positions_only_keeps_directions_of_change_out_of_contexts():
    """The planted stream gated by c > 0, with the gate moved into a direction of change (y'
    = +1 where c > 0, -1 elsewhere; c itself shuffled): the rule m -> (0, inf) => x' -> ...
    takes y' as its context, unless contexts.positions_only keeps every direction out."""
    from devlearn.model.context import ContextSettings

    rows = planted_stream(20_000, seed=3, gate=True)
    rows[:, 2] = torch.where(rows[:, 3] > 0, 1.0, -1.0)
    rows[:, 3] = rows[torch.randperm(len(rows), generator=torch.Generator().manual_seed(0)), 3]

    def contexts(positions_only: bool) -> list[set[int]]:
        config = AbstractionConfig(
            stream=StreamSettings(chunk=100),
            contexts=ContextSettings(positions_only=positions_only),
            variable_ranges={"m": 2000.0, "x_dot": 2.0, "y_dot": 2.0, "c": 10.0},
        )
        model = Abstraction(config, [MOTOR, RESPONSE, NOISE, CONTEXT])
        feed(model, rows)
        model.flush()
        found = model.find_rules(e1=("m", None), e2=("x_dot", None))
        assert found
        return [set(model.rules.context_of(r)) for r in found]

    assert any(2 in context for context in contexts(False))
    assert not any(2 in context for context in contexts(True))


def test_a_full_rule_set_replaces_only_an_outpredicted_rule_when_asked(geometry):
    """A contact rule (0.67 reliable) whose consequent a young rule also predicts, beside two
    motor rules for one consequent (0.90 and 0.95): counting predictors, the contact rule is
    the least reliable "redundant" one and goes; with `replace_outpredicted` only the motor
    rule that a better one outpredicts may."""
    from collections import Counter

    victims = {}
    for outpredicted in (False, True):
        config = AbstractionConfig(
            rules=RuleSettings(replace_outpredicted=outpredicted), variable_ranges=ARM_BLOCK.ranges(geometry)
        )
        model = Abstraction(config, ARM_BLOCK.variables)
        contact, hand = [7, 2, 2], [10, 2, 2]  # E2s: bx' -> (0, inf) (say), hx' -> (0, inf)
        model.rules.add(
            torch.tensor([[9, 1, 1], [0, 2, 2], [0, 2, 2], [2, 0, 0]]), torch.tensor([contact, hand, hand, contact]), 0
        )
        model.rules.best_reliability = torch.tensor([0.67, 0.90, 0.95, 0.10], dtype=torch.float64)
        model.rules.activations = torch.tensor([250, 400, 400, 10])  # the last is young: not judged
        predictors = Counter(tuple(b) for b in model.rules.e2.tolist())
        victims[outpredicted] = model._redundant_rule(predictors, torch.zeros(4, dtype=torch.bool))
    assert victims == {False: 0, True: 1}


def test_a_dropped_contingency_comes_back_only_after_reject_for():
    """The planted contingency m -> (0, inf) => x' -> (0, inf), judged against a bar it cannot
    pass (drop below 0.95 reliability after 60 activations), is dropped; by default it never
    returns, with `reject_for` it is made a rule again that many timesteps later."""
    ranges = {"m": 2000.0, "x_dot": 2.0, "y_dot": 2.0, "c": 10.0}
    made = {}
    for reject_for in (0, 3000):
        model = Abstraction(
            settings(ranges, drop_reliability=0.95, drop_after=60, reject_for=reject_for), [MOTOR, RESPONSE, CONTEXT]
        )
        feed(model, planted_stream(20_000, seed=2, probability=0.8)[:, [0, 1, 3]])
        model.flush()
        made[reject_for] = [
            h["timestep"]
            for h in model.history
            if h["kind"] == "rule" and "m -> (0, inf) => x' -> (0, inf)" in h["rule"]
        ]
    assert len(made[0]) == 1 and len(model.rejected) >= 1
    assert len(made[3000]) >= 2 and all(b - a >= 3000 for a, b in zip(made[3000], made[3000][1:]))


def test_a_rule_that_was_reliable_is_judged_on_the_activations_since_when_asked():
    """rules.judge_since_reliable: two rules past drop_after (200) activations. One stood
    reliable (0.8) at 250 and at 260 falls to 0.1 (its one good cell thinned below min_count
    as the memory rolled on): judged on all its activations it is dropped at once; judged
    since it was reliable it stays until 200 more go by unreliable, then goes. The other was
    never reliable: dropped at 200 either way."""

    def passes(judge_since_reliable):
        model = Abstraction(
            settings({"m": 2000.0, "x_dot": 2.0, "c": 10.0}, judge_since_reliable=judge_since_reliable),
            [MOTOR, RESPONSE, CONTEXT],
        )
        model.rules.add(torch.tensor([[0, 2, 2], [0, 0, 0]]), torch.tensor([[1, 2, 2], [1, 2, 2]]), 0)
        kept = []
        for activations, reliability in ((250, [0.8, 0.5]), (260, [0.1, 0.1]), (449, [0.1, 0.1]), (450, [0.1, 0.1])):
            model.rules.activations[:] = torch.tensor([activations, 200])[: len(model.rules)]
            model.rules.best_reliability[:] = torch.tensor(reliability, dtype=torch.float64)[: len(model.rules)]
            model._drop_rules()
            kept.append(model.rules.uid.tolist())
        return kept

    assert passes(False) == [[0, 1], [], [], []]
    assert passes(True) == [[0, 1], [0], [0], []]


def test_a_cut_near_another_rules_landmark_moves_it_when_asked():
    """A movement rule drew c = -1.65 (gaining its rule 0.06); a push succeeds exactly when
    c < -2.0, the block's face. Its cut at -2.0 is within the separation (2% of the span,
    0.88) of -1.65, so by default it is refused as a boundary already drawn. With
    move_nearby the landmark moves to the face: the codes keep their places (one landmark,
    the same tables), the rule's CPT splits cleanly, and a landmark given at the start (or
    one its rule gained more from) stays where it is."""
    from devlearn.model.abstraction import LandmarkSettings
    from devlearn.qualitative.quantity_space import QuantitySpaces

    relation = Variable("c", "c", "magnitude", "the hand in the block's frame")

    def model(move_nearby: bool, strength: float):
        landmarks = LandmarkSettings(move_nearby=move_nearby)
        config = AbstractionConfig(landmarks=landmarks, variable_ranges={"m": 2000.0, "c": 44.0})
        built = Abstraction(config, [MOTOR, relation])
        built.insert_landmark(1, -1.65, strength=strength)
        c = torch.linspace(-6.0, 4.0, 200, dtype=torch.float64)
        built.rules.add(torch.tensor([[0, 0, 0]]), torch.tensor([[1, 0, 0]]), 0)
        built.rules.record(torch.ones(200, 1, dtype=torch.bool), (c < -2.0)[:, None], torch.stack([c * 0, c], 1))
        proposals = built.rules.cutpoints([0], [1])[0]
        assert abs(proposals[0][2] + 2.0) < 0.05 and proposals[0][1] == 1
        return built, built._landmark_for(0, proposals)

    assert model(move_nearby=False, strength=0.06)[1] is None
    assert model(move_nearby=True, strength=float("inf"))[1] is None  # given landmarks stay
    built, found = model(move_nearby=True, strength=0.06)
    variable, value, gain, index = found
    assert (variable, index) == (1, 0) and abs(value + 2.0) < 0.05 and gain > 0.06
    assert model(move_nearby=True, strength=gain + 0.01)[1] is None  # its rule gained more from it
    built.move_landmark(variable, index, value, 0, gain)
    assert built.spaces.values(1) == [value] and built.history[-1]["kind"] == "landmark_moved"
    assert built.spaces.code_value(1, -1.8) == 2  # now beyond the landmark, as -1.0 is
    built.rules.context[0, 0] = 1
    tables = built.context_tables()
    assert tables.counts[:3].tolist()[0] > 0 and tables.wins[0] == tables.counts[0]  # below the face: all succeed
    assert tables.wins[2] == 0
    # a move keeps the landmark's order between its neighbours and round-trips a checkpoint
    spaces = QuantitySpaces(1, torch.tensor([1e-3]), max_landmarks=4)
    for mark, strength in ((0.0, float("inf")), (1.0, 0.1), (2.0, 0.2)):
        spaces.insert(0, mark, strength)
    assert spaces.movable(0, 1.4) == 1 and spaces.movable(0, 2.0 - 1e-4) is None
    spaces.move(0, 1, 1.4, 0.3)
    restored = QuantitySpaces(1, torch.tensor([1e-3]), max_landmarks=4)
    restored.load_state_dict(spaces.state_dict())
    assert restored.values(0) == [0.0, 1.4, 2.0] and restored.strengths[0, :3].tolist() == [float("inf"), 0.3, 0.2]


def face_cut_by_a_landmark(landmarks, strength: float, user: bool) -> Abstraction:
    """A push whose face cut at c = -2.0 lies 0.35 from a landmark at -1.65 (of this strength);
    with `user`, a second rule whose context is c succeeds exactly above -1.65."""
    relation = Variable("c", "c", "magnitude", "the hand in the block's frame")
    built = Abstraction(
        AbstractionConfig(landmarks=landmarks, variable_ranges={"m": 2000.0, "c": 44.0}), [MOTOR, relation]
    )
    built.insert_landmark(1, -1.65, strength=strength)
    c = torch.linspace(-6.0, 4.0, 200, dtype=torch.float64)
    built.rules.add(torch.tensor([[0, 0, 0]]), torch.tensor([[1, 0, 0]]), 0)
    built.rules.record(torch.ones(200, 1, dtype=torch.bool), (c < -2.0)[:, None], torch.stack([c * 0, c], 1))
    if user:
        near = torch.linspace(-2.5, -1.0, 200, dtype=torch.float64)
        built.rules.add(torch.tensor([[0, 2, 2]]), torch.tensor([[1, 2, 2]]), 0)
        activated = torch.zeros(200, 2, dtype=torch.bool)
        activated[:, 1] = True
        built.rules.record(activated, activated & (near > -1.65)[:, None], torch.stack([near * 0, near], 1))
        built.rules.context[1, 0] = 1
    return built


def test_a_cut_by_another_rules_good_bound_goes_in_beside_it_when_asked():
    """landmarks.beside_good_fraction: a push's face cut at c = -2.0 would move the landmark at
    -1.65 (strength 0.06, so the move's gain beats it). A second rule whose context is c
    succeeds exactly above -1.65: its Good cell is (-1.65, inf), bounded by that landmark. With
    the knob the landmark stays and the cut is inserted beside it, 0.35 away (0.176 allowed on a
    range of 44); the other rule's Good cell is still (-1.65, inf) afterwards. Allowed only
    0.44 off, the cut is refused; with no such rule the landmark moves as before."""
    from devlearn.model.abstraction import LandmarkSettings

    def proposal(beside: float, user: bool):
        built = face_cut_by_a_landmark(LandmarkSettings(move_nearby=True, beside_good_fraction=beside), 0.06, user)
        if user:
            assert built.context_tables([1]).good(0) == [[2]]  # Good: (-1.65, inf)
        return built, built._landmark_for(0, built.rules.cutpoints([0], [1])[0])

    with pytest.raises(ValueError, match="beside_good_fraction"):
        LandmarkSettings(move_nearby=False, beside_good_fraction=0.004)
    assert proposal(0.0, user=True)[1][3] == 0  # moved under the other rule's Good
    built, (variable, value, gain, index) = proposal(0.004, user=True)
    assert (variable, index) == (1, None) and abs(value + 2.0) < 0.05 and gain > 0.05
    built.insert_landmark(variable, value, 0, gain)
    assert built.spaces.values(1)[1] == -1.65 and len(built.spaces.values(1)) == 2
    assert built.context_tables([1]).good(0) == [[4]]  # still (-1.65, inf), beyond the new landmark too
    assert proposal(0.01, user=True)[1] is None  # too near to go in beside it
    assert proposal(0.004, user=False)[1][3] == 0  # no Good cell it bounds: it moves


def test_a_move_is_judged_by_what_it_costs_the_rules_using_the_landmark_now():
    """move_cost "rules": a landmark at c = -1.65 drawn long ago for a large gain (its strength,
    0.5) blocks a push's face cut at -2.0 under move_cost "strength", though no rule uses it
    now; judged by the rules whose contexts hold c now, it moves. A second rule whose context
    is c, and which succeeds exactly above -1.65, would lose most of its best cell to the move:
    then the move is refused under "rules" (and made under "strength", blind to it)."""
    from devlearn.model.abstraction import LandmarkSettings

    def proposal(cost: str, strength: float, user: bool):
        built = face_cut_by_a_landmark(LandmarkSettings(move_nearby=True, move_cost=cost), strength, user)
        return built._landmark_for(0, built.rules.cutpoints([0], [1])[0])

    with pytest.raises(ValueError, match="move_cost"):
        LandmarkSettings(move_cost="cheapest")
    assert proposal("strength", 0.5, user=False) is None  # the old gain outweighs the new one
    variable, value, gain, index = proposal("rules", 0.5, user=False)
    assert (variable, index) == (1, 0) and abs(value + 2.0) < 0.05 and gain < 0.5
    assert proposal("rules", 0.5, user=True) is None  # the rule using c would lose more
    assert proposal("strength", 0.06, user=True)[3] == 0  # the strength test does not see it
    assert proposal("rules", float("inf"), user=False) is None  # given landmarks stay
