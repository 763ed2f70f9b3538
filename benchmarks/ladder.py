"""`python -m benchmarks.ladder --rung 0 --seed K [--fill N] [--practice N] [--every N] [overrides]`

The autonomous agent's ladder: hand the agent's own control (goal -> rule ->
Good(CPT(r)) -> E1, devlearn/control/explore.py) knowledge of a known quality, let it learn
its RL problems' policies with its own machinery, and score it on the shared evaluator.
A failing rung says where the fault is.

  rung 0  perfect knowledge (Figure 2 written into the agent's own structures): landmarks on
          cx, cy at the block's faces (+-2.0) and at 0, on the motors at +-300; the rules that
          move the hand (motor -> hx', hy', cx', cy'; motor -> d' < 0 with context {cx, cy})
          and the contact rules <{cx, cy} : d -> 0 => bx' / by' -> ...>. Their CPTs are
          counted from a scripted stream of the world (straight strokes beside the block), never
          typed in. Then the abstraction is frozen (no new landmark, context or rule; the CPTs
          keep counting) and the agent explores as in training, learning its RL problems.
          On the serial arm (`env=serial_arm`) the motor rules are each torque turning its
          own joint (tau -> q'), the strokes toward the block both torques in the ratio that
          moves the hand that way, and `--pose q1=...` adds a joint angle to the contact
          rules' contexts (what a torque does to the hand depends on the pose).
          Where rung 1 loses, one difference at a time: `--experience babble` counts the CPTs
          and plans from babbling instead of strokes; `--babbled-landmarks` adds the landmarks
          on cx, cy that `--fill` babbling steps learn (rung 0's rules on rung 1's cells).
  rung 1  knowledge learned by random motor babbling (`--fill` timesteps, as
          benchmarks.abstraction does), then frozen the same way; the agent explores and
          learns its RL problems.
  rung 2  the autonomous agent as the paper runs it: `devlearn.train` (340,000 timesteps of
          its own exploration, the shared evaluator at every checkpoint) in `--run-dir`;
          --fill, --practice and --every do not apply. `--rescore RUN_DIR` trains nothing:
          it scores that run's checkpoints again under settings that act only when the agent
          acts for a goal (RESCORABLE; training is the same with or without them, tested), so
          a row for such a setting costs evaluations, not runs. On the serial arm
          `--hand-commanded [--learned-motor-map N]` trains and scores the run on the arm
          driven through a motor map (rung 0's fixture; a learned map is fitted before the run).

Prints one JSON line per evaluation (timestep 0 = before any practice) with `rung`, `seed`,
`practice_steps`, `hard`, `uniform` and their wrong-direction and time-out counts (on the
serial arm also the time-outs that end with a joint at its limit and the faces the wrong-way
hits first moved the block from), and a last line with the final rates. `--trace FILE` keeps
the last evaluation's trials and every RL action the controller took in them (its cell, Q(s, .),
command) for reading step by step. Overrides are Hydra's (e.g. agent.rl.epsilon=0.1), on the
paper's configuration (`--agent autonomous_2008`, which the tables' rows name their switches
against) unless `--agent autonomous` (the default agent, its measured switches on).

This is a benchmark fixture: nothing in training can reach the knowledge built here.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time

import torch
from hydra import compose, initialize_config_dir
from tqdm import tqdm

from baselines.scripted import torques_along
from devlearn import config as project_config
from devlearn.agent import AutonomousLearner, AutonomousTraining
from devlearn.config import CONF_DIR
from devlearn.learner import TrainingSetup
from devlearn.model.babble import babble
from devlearn.model.motor_map import LearnedMotorMap, MotorMap, TorqueBabble, babbled_row, effector_speed
from devlearn.qualitative import cells
from devlearn.registry import make_learner
from devlearn.task.evaluator import evaluate
from devlearn.world.declaration import DECLARED, WorldDeclaration
from devlearn.world.serial_arm import ELBOW, SERIAL_ARM, SHOULDER, SerialArmWorld
from devlearn.world.world import WorldConfig

# Rung 0's knowledge of what each motor moves whatever the pose: in the arm/block world each
# force moves the hand along one axis; on the serial arm each torque turns its own joint (the
# hand's motion depends on the pose, and is left to the plans)
MOTOR_MOTION = {
    "arm_block": {"ux": ("hx_dot", "cx_dot"), "uy": ("hy_dot", "cy_dot")},
    "serial_arm": {"tau1": ("q1_dot",), "tau2": ("q2_dot",)},
    "hand_commanded": {"tau1": ("hx_dot", "cx_dot"), "tau2": ("hy_dot", "cy_dot")},  # HandCommandedSerialArm
}
# The motor value past which the motion it makes is seen (a direction of change beyond its
# tolerance): the dead zone in the arm/block world; on the serial arm a joint turns 0.01 rad per
# step (q' tolerance) only at 300 (dry friction) + 1000 (damping) x 0.01 / 0.05 s = 500
SEEN_MOTION = {"arm_block": 300.0, "serial_arm": 500.0, "hand_commanded": 300.0}
FACES = (-2.0, 0.0, 2.0)  # the block's faces in the hand's frame (squares of side 2.0), and its centre
REST = 3  # steps at rest before each stroke
STROKE_REACH = (6.0, 3.0)  # strokes start up to this far past a face and this far off its axis


def kinematic_motor_map(world: SerialArmWorld) -> MotorMap:
    """The arm's own: its kinematics, the asset's joint damping and dry friction (hand-built)."""
    arm = world.geometry.arm
    return MotorMap(
        lambda angles: torch.from_numpy(arm.jacobian(angles.numpy())),
        float(world.physics.model.dof_damping[0]),
        world.geometry.dead_zone,
    )


def babbled_commands(geometry, steps: int, generator: torch.Generator):
    """The motor map's babbling as commands (`TorqueBabble`: each of the two motors drawn uniformly in
    its range and held 7-13 steps); yields ([2] command, [2] steps each has been held) per step."""
    babble = TorqueBabble(geometry.motor_low, geometry.motor_high, 2)
    for _ in range(steps):
        yield babble.next(generator)


def babbled_motor_map(steps: int, seed: int, neighbours: int = 24) -> LearnedMotorMap:
    """The motor map (devlearn/model/motor_map.py) fitted to `steps` babbling steps on the serial
    arm, outside any run (rungs 0 and 2 --learned-motor-map); a step across a block reset is left
    out, as the agent's stream breaks there."""
    world = SerialArmWorld(1, WorldConfig(world="serial_arm", block_resets=True), seed=seed + 307)
    generator = torch.Generator().manual_seed(seed + 311)
    angles, hands = SERIAL_ARM.indices(["q1", "q2"]), SERIAL_ARM.indices(["hx", "hy"])
    variables = world.reset()
    rows = []
    for motors, held in babbled_commands(world.geometry, steps, generator):
        before = variables[0].clone()
        variables = world.step(motors[None])
        if not bool(world.resets[0]):
            rows.append(babbled_row(before, variables[0], motors, held, angles, hands))
    return LearnedMotorMap(torch.stack(rows), world.config.control_timestep, neighbours)


class HandCommandedSerialArm(SerialArmWorld):
    """A fixture, not a world the learners are given: the serial arm whose two motors command the
    hand's motion along x and y as the arm/block world's forces do (speed (|u| - 300) / 70 a
    second per axis), turned into torques each step through a motor map's inverse Jacobian (each
    joint its dead zone + gain x its speed, scaled down together within the motors' limit): the
    arm's own kinematics (hand-built) unless a learned one is given. What rung 0 scores when a
    motor's effect no longer depends on the pose; the variables report the commands."""

    HAND_DAMPING = 70.0  # the arm/block hand's: force past the dead zone per unit of speed

    def __init__(
        self,
        n_worlds: int,
        config: WorldConfig | None = None,
        seed: int = 0,
        motor_map=None,
        hand_box: float | None = None,
        joints_seen: bool = True,
    ):
        super().__init__(n_worlds, config, seed)
        self.motor_map = motor_map or kinematic_motor_map(self)
        self.hand_box = hand_box  # a command that would carry the hand past this on either axis moves it no further
        self.joints_seen = joints_seen  # False: the variables report the joints' angles and turns as 0

    def perceive(self, qpos: torch.Tensor, motors: torch.Tensor, previous: torch.Tensor | None) -> torch.Tensor:
        variables = super().perceive(qpos, motors, previous)
        if not self.joints_seen:  # the joints are the motor map's: the learner sees them stand at 0
            variables[:, SERIAL_ARM.indices(["q1", "q2", "q1_dot", "q2_dot"])] = 0.0
        return variables

    @property
    def hand_columns(self) -> list[int]:
        return SERIAL_ARM.indices(["hx", "hy"])

    def step(self, motors: torch.Tensor, live: torch.Tensor | None = None) -> torch.Tensor:
        geometry, motor_map = self.geometry, self.motor_map
        commands = motors.to(torch.float64)
        hand = self.variables[:, self.hand_columns]  # hand_box: a wall round the tray, as the arm/block hand has
        speed = effector_speed(commands, geometry.dead_zone, self.HAND_DAMPING, hand, self.hand_box)
        angles = torch.from_numpy(self.physics.qpos[:, SHOULDER : ELBOW + 1].copy())  # seen or not
        torques = motor_map.torques(speed, angles, geometry.motor_high)
        variables = super().step(torques, live)
        if live is not None:  # a world standing still keeps the commands it last saw
            commands = torch.where(live[:, None], commands, variables[:, self.motor_columns])
        variables[:, self.motor_columns] = commands
        return variables

    @property
    def motor_columns(self) -> list[int]:
        return SERIAL_ARM.indices(["tau1", "tau2"])


def perfect_knowledge(
    learner: AutonomousLearner,
    fill_steps: int,
    seed: int,
    experience: str = "strokes",
    relation_landmarks: dict[int, list[float]] | None = None,
    pose: tuple[str, list[float]] | None = None,
    plan_pose: list[tuple[str, list[float]]] | None = None,
    hand_commanded: bool = False,
    motion_pose: list[tuple[str, list[float]]] | None = None,
    sign_strokes: bool = False,
    stroke_reach: tuple[float, float] = STROKE_REACH,
    motor_map: MotorMap | None = None,
) -> list[str]:
    """Write rung 0's landmarks and rules into the learner's abstraction, count their CPTs from
    `fill_steps` timesteps of experience, freeze the abstraction; returns the rules.

    experience: "strokes" (scripted strokes beside the block) or "babble" (random motor
    babbling, rung 1's experience); relation_landmarks: more landmarks on cx, cy (those a
    babbling run learned: rung 0's rules on rung 1's quantity spaces); pose: (variable, its
    landmarks), a third variable of the contact rules' contexts (a serial arm's joint angle, on
    which what a torque does to the hand depends); plan_pose: variables with their landmarks
    that the contact rules' plans hold beside the contexts (their Good stays over cx, cy);
    motion_pose: variables with their landmarks, the context of added rules from each motor past
    where its motion is seen to each way of cx' and cy' (`<{q1, q2} : tau1 -> (500, inf) => cx'
    -> (0, inf)>`: which torque moves the hand which way in which pose, for plans whose actions
    are motions, rl.actions motions); stroke_reach: how far from the block the strokes start
    (scripted_strokes' reach); motor_map: the hand-commanded arm's (the arm's kinematics
    unless given)."""
    model, world = learner.abstraction, learner.context.world
    model.learning = False
    kind = "hand_commanded" if hand_commanded else world.name
    spaces, seen = model.spaces, SEEN_MOTION[kind]
    motion = {world.index(m): world.indices(moved) for m, moved in MOTOR_MOTION[kind].items()}
    CX, CY, D = world.indices(["cx", "cy", "d"])
    for motor in motion:
        for value in (-seen, seen):
            model.insert_landmark(motor, value)
    for relation in (CX, CY):
        for value in FACES:
            model.insert_landmark(relation, value)
    for relation, values in (relation_landmarks or {}).items():
        for value in values:
            if all(abs(value - mark) > 0.05 for mark in spaces.values(relation)):
                model.insert_landmark(relation, value)
    contact_context = [CX, CY]
    if pose is not None:
        contact_context.append(world.index(pose[0]))
        for value in pose[1]:
            model.insert_landmark(contact_context[-1], value)

    if plan_pose:
        widen_contact_plans(learner, [(world.index(name), values) for name, values in plan_pose])

    def push(motor: int, sign: int) -> tuple[int, int, int]:
        """motor -> (seen, inf) or (-inf, -seen): past where its motion is seen."""
        code = 2 * spaces.values(motor).index(seen) + 2 if sign > 0 else 0
        return (motor, code, code)

    def direction(variable: int, sign: int) -> tuple[int, int, int]:
        return (variable, *spaces.codes_with_sign(variable, sign))

    touch = (D, 1, 1)  # d -> 0: the hand touches the block
    rules: list[tuple[tuple, tuple, list[int]]] = []
    for motor, moved in motion.items():
        for sign in (-1, 1):
            rules += [(push(motor, sign), direction(variable, sign), []) for variable in moved]
            rules.append((push(motor, sign), direction(world.index("d_dot"), -1), [CX, CY]))  # toward the block
    for block_motion in world.indices(["bx_dot", "by_dot"]):
        for sign in (-1, 1):
            rules.append((touch, direction(block_motion, sign), contact_context))
    if motion_pose:
        pose_context = [world.index(name) for name, _ in motion_pose]
        for variable, (_, values) in zip(pose_context, motion_pose):
            for value in values:
                model.insert_landmark(variable, value)
        for motor in motion:
            for sign in (-1, 1):
                for moved in world.indices(["cx_dot", "cy_dot"]):
                    for way in (-1, 1):
                        rules.append((push(motor, sign), direction(moved, way), pose_context))
    model.rules.add(torch.tensor([r[0] for r in rules]), torch.tensor([r[1] for r in rules]), 0)
    for r, (_, _, context) in enumerate(rules):
        model.rules.context[r, : len(context)] = torch.tensor(context, dtype=torch.long)
    if experience == "strokes":
        scripted_strokes(
            model,
            world,
            fill_steps,
            seed,
            learner.knowledge.absorb,
            hand_commanded,
            sign_strokes,
            stroke_reach,
            motor_map,
        )
    else:
        babble_with(learner, fill_steps, seed)
    learner.knowledge.refresh()
    return [model.describe_rule(r) for r in range(len(model.rules))]


def widen_contact_plans(learner: AutonomousLearner, pose: list[tuple[int, list[float]]]) -> None:
    """The contact rules' plans (E1 on d) hold these variables beside their contexts, cut at these
    landmarks: a plan's state that says what a torque does (a benchmark fixture, not a setting)."""
    model, problems = learner.abstraction, learner.knowledge.problems
    for variable, values in pose:
        for value in values:
            model.insert_landmark(variable, value)
    contact, added = model.names.index("d"), [variable for variable, _ in pose]
    plan_contexts = problems.plan_contexts

    def widened(rules) -> list[list[int]]:
        contexts = plan_contexts(rules)
        return [
            c + [v for v in added if v not in c] if c and int(rules.e1[r, 0]) == contact else c
            for r, c in enumerate(contexts)
        ]

    problems.plan_contexts = widened


def babble_with(learner: AutonomousLearner, steps: int, seed: int) -> None:
    """`steps` timesteps of random motor babbling into the learner's abstraction, held as its
    exploration holds a babbled command."""
    explore = learner.knowledge.explore
    babble(
        learner.abstraction,
        learner.context.world.training_world(WorldConfig(), seed),
        steps,
        seed=seed,
        hold_min=explore.babble_hold_min,
        hold_max=explore.babble_hold_max,
        learned=learner.knowledge.absorb,
    )


def babbled_relation_landmarks(cfg, steps: int, seed: int) -> dict[int, list[float]]:
    """The landmarks on cx, cy that `steps` babbling timesteps give a fresh learner (rung 1's)."""
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    babble_with(learner, steps, seed)
    relations = learner.context.world.indices(["cx", "cy"])
    return {relation: list(learner.abstraction.spaces.values(relation)) for relation in relations}


def babbled_knowledge(learner: AutonomousLearner, steps: int, seed: int) -> list[str]:
    """Rung 1: the abstraction learns from `steps` timesteps of babbling, then is frozen;
    returns the contact rules (E1 on d)."""
    babble_with(learner, steps, seed)
    learner.abstraction.learning = False
    learner.knowledge.refresh()
    model = learner.abstraction
    return [model.describe_rule(r) for r in range(len(model.rules)) if model.names[int(model.rules.e1[r, 0])] == "d"]


def scripted_strokes(
    model,
    world: WorldDeclaration,
    steps: int,
    seed: int,
    learned=lambda changes: None,
    hand_commanded: bool = False,
    sign_strokes: bool = False,
    reach: tuple[float, float] = STROKE_REACH,
    motor_map: MotorMap | None = None,
) -> None:
    """The world under straight strokes: the hand placed beside one of the block's four faces
    (0.2 to reach[0] beyond it, up to reach[1] off its axis: STROKE_REACH unless asked), a few steps
    at rest, then held 10-40 steps: half the time a stroke toward the block (a touch from that
    side, or a miss when off its axis; on a serial arm both torques, in the ratio that moves the
    hand that way), the other half one motor pushed past where its motion is seen (SEEN_MOTION),
    the other at rest, any way."""
    if hand_commanded:
        config = WorldConfig(world="serial_arm", block_resets=True)
        batched = HandCommandedSerialArm(1, config, seed=seed + 211, motor_map=motor_map)
    else:
        batched = world.training_world(WorldConfig(), seed + 211)
    generator = torch.Generator().manual_seed(seed + 223)
    geometry = batched.geometry
    arm = None if hand_commanded else getattr(geometry, "arm", None)
    angles = world.indices(["q1", "q2"]) if arm is not None else None
    low, high = torch.tensor(geometry.reach_low), torch.tensor(geometry.reach_high)

    def uniform(a: float, b: float) -> float:
        return a + (b - a) * float(torch.rand((), generator=generator, dtype=torch.float64))

    rest = torch.zeros(2, dtype=torch.float64)
    done = 0
    while done < steps:
        block = low + 1.0 + (high - low - 2.0) * torch.rand(2, generator=generator, dtype=torch.float64)
        axis, side = int(torch.randint(2, (), generator=generator)), 1.0 if uniform(0, 1) < 0.5 else -1.0
        offset = torch.zeros(2, dtype=torch.float64)
        offset[axis] = side * (geometry.contact_distance + uniform(0.2, reach[0]))
        offset[1 - axis] = uniform(-reach[1], reach[1])
        hand = (block + offset).clamp(low, high)
        if bool(((hand - block).abs() < geometry.contact_distance + 0.2).all()):
            continue  # the reach clipped the hand onto the block
        if not bool(geometry.within_reach(hand)):
            continue  # the serial arm cannot put its hand there
        variables = batched.reset(hand_xy=hand[None], block_xy=block[None])[0]
        learned(model.restart_stream())
        command = rest.clone()
        toward_block = uniform(0, 1) < 0.5
        if toward_block:
            push = axis, -side
        else:
            push = int(torch.randint(2, (), generator=generator)), 1.0 if uniform(0, 1) < 0.5 else -1.0
        # the strongest motor past where its motion is seen
        strength = uniform(SEEN_MOTION["hand_commanded" if hand_commanded else world.name], geometry.motor_high)
        if arm is not None and toward_block:
            toward = torch.zeros(1, 2, dtype=torch.float64)
            toward[0, axis] = -side
            jacobian = torch.from_numpy(arm.jacobian(variables[angles][None].numpy()))
            command = torques_along(jacobian, toward, geometry.dead_zone, strength - geometry.dead_zone)[0]
            if sign_strokes:  # the torques' ways only, each at its own strength: what a rule can ask
                strengths = torch.tensor(
                    [uniform(SEEN_MOTION[world.name], geometry.motor_high) for _ in range(2)], dtype=torch.float64
                )
                command = torch.sign(command) * strengths
        else:
            command[push[0]] = push[1] * strength
        hold = int(torch.randint(10, 41, (), generator=generator))
        for t in range(REST + hold):  # at rest first, so the stroke's motor event happens in the stream
            issued = command if t >= REST else rest
            for changes in model.observe(variables, issued):
                learned(changes)
            variables = batched.step(issued[None])[0]
            done += 1
    learned(model.restart_stream())
    batched.close()


def reachable_hand(geometry, generator: torch.Generator) -> torch.Tensor:
    """[1, 2] a hand position drawn uniformly over the placement box where the arm reaches."""
    low, high = torch.tensor(geometry.reach_low), torch.tensor(geometry.reach_high)
    while True:
        hand = (low + (high - low) * torch.rand(2, generator=generator, dtype=torch.float64))[None]
        if bool(geometry.within_reach(hand)):
            return hand


def motion_fidelity(learner, seed: int, hands: int = 300, steps: int = 3) -> dict:
    """rl.actions motions: how the controller carries out each motion of a plan over (cx, cy).
    From `hands` hand positions drawn over the placement box (the block out of the way), each
    of the eight moving motions' command (`Controller._motion_command`, as a plan would issue
    it) held `steps` steps: the share that moved the hand exactly that way (each direction of
    the motion, and no other, past 0.03 a step on average), and the share whose moving
    directions were right whatever the still one did. Keyed "cx' cy'" by sign (+, 0, -)."""
    from devlearn.control.explore import Controller, _Step
    from devlearn.control.rl_problem import RLProblem

    knowledge, world = learner.knowledge, learner.context.world
    spaces = knowledge.abstraction.spaces
    directions, hand_columns = world.indices(["cx_dot", "cy_dot"]), world.indices(["hx", "hy"])
    problem = RLProblem(-1, world.indices(["cx", "cy"]), [1, 1], directions, [3, 3], knowledge.problems.settings, True)
    controller = Controller(knowledge, torch.Generator().manual_seed(seed + 5), 1)
    batched = world.training_world(WorldConfig(), seed + 7)
    generator = torch.Generator().manual_seed(seed + 11)
    exact, moving = {}, {}
    for _ in range(hands):
        hand = reachable_hand(batched.geometry, generator)
        for action in range(9):
            wanted = [c - 1 for c in problem.action_codes(action)]
            if wanted == [0, 0]:
                continue
            before = batched.reset(hand_xy=hand, block_xy=hand + 8.0)  # the block far enough away
            command = controller._motion_command(0, problem, action, _Step(knowledge, spaces.code(before), before))
            after = before
            for _ in range(steps):
                after = batched.step(torch.from_numpy(command)[None])
            moved = ((after - before)[0, hand_columns] / steps).numpy()
            seen = [0 if abs(m) <= 0.03 else (1 if m > 0 else -1) for m in moved]
            key = " ".join("+0-"[1 - w] for w in wanted)
            exact[key] = exact.get(key, 0) + (seen == wanted)
            moving[key] = moving.get(key, 0) + all(s_ == w for s_, w in zip(seen, wanted) if w)
    batched.close()
    return {
        key: {"exact": round(exact[key] / hands, 2), "moving_right": round(moving[key] / hands, 2)} for key in exact
    }


def diagonal_motions_only(learner) -> None:
    """A fixture for rung 0 with rl.actions=motions: each motion plan's model forgets the steps
    whose motion was straight (one direction still, the other not), so its plans move the hand
    diagonally or not at all, the motions a pair of torque ways can make."""
    for problem in learner.knowledge.problems.problems.values():
        if not problem.by_motion:
            continue
        _, actions, _ = problem.model.decode(problem.n_states, problem.n_actions)
        ways = torch.stack([actions // 3, actions % 3], dim=1)  # each direction's code: 0 down, 1 still, 2 up
        straight = (ways == 1).sum(1) == 1
        problem.model.keys, problem.model.counts = problem.model.keys[~straight], problem.model.counts[~straight]
    learner.knowledge.refresh()


class JointMotions:
    """A fixture for rung 0 with rl.actions=motions: a motion's command chosen for all its
    directions together, from counts of what each pair of torque ways did in each pose cell.
    `steps` timesteps of the world under torque pairs (each torque still, or past where its
    motion is seen either way, at its own strength; held 6-12 steps from reachable hands) count
    n(pose cell, the torques' ways, the motion seen next: signs of cx', cy'); a motion is then
    carried out by the pair of ways that made it most often in the pose cell it is asked in
    (at least `min_count` tries), each torque at a random strength inside its way. What the
    controller could do if its rules held both torques in their antecedent."""

    def __init__(self, learner, pose: list[tuple[str, list[float]]], steps: int, seed: int, min_count: int = 5):
        world, spaces = learner.context.world, learner.abstraction.spaces
        self.pose = [world.index(name) for name, _ in pose]
        self.directions = world.indices(["cx_dot", "cy_dot"])
        self.spaces, self.min_count, self.seen = spaces, min_count, SEEN_MOTION[world.name]
        self.sizes = [spaces.n_values(v) for v in self.pose]
        self.counts = torch.zeros(math.prod(self.sizes), 9, 9)  # pose cell, ways (3 x 3), motion (3 x 3)
        self.generator = torch.Generator().manual_seed(seed + 31)
        batched = world.training_world(WorldConfig(), seed + 37)
        self.high = batched.geometry.motor_high
        done = 0
        while done < steps:
            hand = reachable_hand(batched.geometry, self.generator)
            variables = batched.reset(hand_xy=hand, block_xy=hand + 8.0)[0]
            ways = torch.randint(3, (2,), generator=self.generator)
            command = self.command_for(ways)
            codes = spaces.code(variables)
            for _ in range(int(torch.randint(6, 13, (), generator=self.generator))):
                cell = self.cell(codes)
                codes = spaces.code(batched.step(command[None])[0])
                moved = torch.sign(codes[self.directions] - 1)  # a direction's codes: 0, 1 (still), 2
                self.counts[cell, int(ways[0] * 3 + ways[1]), int((moved[0] + 1) * 3 + moved[1] + 1)] += 1
                done += 1
        batched.close()

    def cell(self, codes) -> int:
        return cells.cell_index([int(codes[v]) for v in self.pose], self.sizes)

    def command_for(self, ways: torch.Tensor) -> torch.Tensor:
        """Ways (0 back, 1 still, 2 forward) -> torques: still 0, else past where motion is seen."""
        strength = self.seen + (self.high - self.seen) * torch.rand(2, generator=self.generator, dtype=torch.float64)
        return (ways.to(torch.float64) - 1.0) * strength

    def install(self) -> None:
        """Every Controller in this process carries out motions this way (a fixture, not a setting)."""
        from devlearn.control.explore import Controller

        fixture = self

        def _motion_command(controller, w, problem, action, step):
            codes = [c - 1 for c in problem.action_codes(action)]
            tried = fixture.counts[fixture.cell(step.codes_np[w])]  # [ways, motion]
            totals = tried.sum(1)
            share = tried[:, (codes[0] + 1) * 3 + codes[1] + 1] / totals.clamp(min=1)
            share[totals < fixture.min_count] = -1.0
            best = int(share.argmax())
            return fixture.command_for(torch.tensor([best // 3, best % 3])).numpy()

        Controller._motion_command = _motion_command


def wrong_way_faces(result) -> dict[str, int]:
    """How many wrong-way trials first moved the block from each face, by goal ("left goal, bottom
    face": the hand's place relative to the block when the block first moved, 0.005 from its
    start; the face across the larger of |cx|, |cy|). Needs the evaluation's paths."""
    faces: dict[str, int] = {}
    for trial in torch.nonzero(result.outcome == -1).flatten().tolist():
        path = result.trial_path(trial)  # [steps + 1, (hx, hy, bx, by)]
        moved = (path[:, 2:] - path[0, 2:]).norm(dim=1) > 0.005
        first = path[int(moved.int().argmax())]
        cx, cy = (first[:2] - first[2:]).tolist()
        face = ("right" if cx > 0 else "left") if abs(cx) > abs(cy) else ("top" if cy > 0 else "bottom")
        key = f"{result.trials.goals[int(result.trials.goal[trial])].name} goal, {face} face"
        faces[key] = faces.get(key, 0) + 1
    return dict(sorted(faces.items()))


def evaluation(
    learner, cfg, hand_commanded: bool = False, trace: dict | None = None, motor_map: MotorMap | None = None
) -> dict:
    """One evaluation's row; `trace` (a dict) receives per regime each trial's outcome and path
    and every RL action the controller took (Controller.trace)."""
    row = {}
    arm = getattr(learner.context.geometry, "arm", None)  # a serial arm: where its time-outs end
    for regime in ("hard", "uniform"):
        trials, world_config = project_config.trials(cfg, regime), project_config.world_config(cfg)
        world = None
        if hand_commanded:
            world = HandCommandedSerialArm(
                len(trials), dataclasses.replace(world_config, block_resets=False), trials.seed, motor_map
            )
        if trace is not None:
            learner.reset(torch.ones(len(trials), dtype=torch.bool))  # the evaluation's controller, kept
            learner.controller.trace, start = [], learner.controller.steps
        record = arm is not None or trace is not None
        result = evaluate(learner, trials, world_config, project_config.task(cfg), world=world, record=record)
        summary = result.summary()
        row[regime] = summary["success_rate"]
        row[f"{regime}_wrong"], row[f"{regime}_timeouts"] = summary["wrong_direction"], summary["timeouts"]
        if arm is not None:  # a joint against its limit, or not
            angles, _ = arm.inverse(result.path[-1, :, :2].numpy())
            row[f"{regime}_timeouts_at_limit"] = int((arm.at_limit(angles) & (result.outcome == 0).numpy()).sum())
            row[f"{regime}_wrong_faces"] = wrong_way_faces(result)
        if trace is not None:
            actions = [{**a, "step": a["step"] - start} for a in learner.controller.trace]
            learner.controller.trace = None
            names = learner.abstraction.names
            for action in actions:
                action["context"] = [names[v] for v in action["context"]]
            trace[regime] = {
                "goal": [trials.goals[g].name for g in trials.goal.tolist()],
                "outcome": result.outcome.tolist(),
                "path": result.path,
                "actions": actions,
            }
    return row


HAND_COMMANDED_ARM: WorldDeclaration | None = None  # rung 2 --hand-commanded: this process's serial arm


def declare_hand_commanded(motor_map: MotorMap | None, hand_box: float | None = None, joints_seen: bool = True) -> None:
    """Rung 2 through a motor map: for the rest of this process the world named serial_arm, in
    training and in the evaluator alike, is the hand-commanded arm (a fixture, never a setting)."""
    global HAND_COMMANDED_ARM

    def make(n, config=None, seed=0):
        return HandCommandedSerialArm(n, config, seed, motor_map, hand_box, joints_seen)

    HAND_COMMANDED_ARM = dataclasses.replace(SERIAL_ARM, make=make)
    DECLARED["serial_arm"] = f"{__name__}:HAND_COMMANDED_ARM"  # this module, run as __main__ or imported


def fitted_motor_map(args) -> MotorMap | None:
    """--learned-motor-map N: the map fitted to N babbling steps, its fits printed as a JSON line;
    None otherwise (the hand-commanded arm then takes the arm's own)."""
    if not args.learned_motor_map:
        return None
    learned = babbled_motor_map(args.learned_motor_map, args.seed)
    fits = {"motor_map_steps": args.learned_motor_map, "gains": learned.gains, "dead_zones": learned.dead_zones}
    print(json.dumps(fits), flush=True)
    return learned.map


def full_run(args, motor_map: MotorMap | None = None) -> None:
    """Rung 2: a training run of the autonomous agent; one JSON line per checkpoint, then the
    final rates. With --hand-commanded, on the arm driven through `motor_map`."""
    from devlearn.results import read_curve
    from devlearn.train import run

    run_dir = args.run_dir or f"runs/ladder/seed_{args.seed}"
    if args.hand_commanded:
        declare_hand_commanded(motor_map, args.hand_box, not args.joints_unseen)
    overrides = [
        f"agent={args.agent}",
        f"seed={args.seed}",
        f"train.run_dir={run_dir}",
        "wandb.mode=disabled",
        # the hand-commanded arm is the map: the agent babbles none of its own
        *(["agent.motor_map.babble_steps=0"] if args.hand_commanded else []),
        *args.overrides,
    ]
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=overrides)
    summary = run(cfg)
    rows: dict[int, dict] = {}
    for row in read_curve(f"{run_dir}/curve.csv"):
        rows.setdefault(row["timestep"], {"rung": 2, "seed": args.seed, "timestep": row["timestep"]})
        rows[row["timestep"]][row["regime"]] = row["success_rate"]
    for row in rows.values():
        print(json.dumps(row), flush=True)
    print(json.dumps({"rung": 2, "seed": args.seed, **summary["final_success_rate"], "run_dir": run_dir}), flush=True)


RESCORABLE = ("agent.rl.goal_prior_failures",)  # acts only for a goal: a run's training is the same under any value


def rescore(args) -> None:
    """Rung 2 again from a run's checkpoints: its own config, `args.overrides` (RESCORABLE
    keys only), the shared evaluator at every checkpoint; one JSON line each, then the final."""
    from pathlib import Path

    from omegaconf import OmegaConf

    from devlearn.checkpoints import load_learner_state

    keys = [override.split("=", 1)[0].lstrip("+") for override in args.overrides]
    refused = [key for key in keys if key not in RESCORABLE]
    if refused:
        raise SystemExit(
            f"--rescore takes only settings that leave training alone ({', '.join(RESCORABLE)}), got {refused}"
        )
    run_dir = Path(args.rescore)
    checkpoints = sorted((run_dir / "checkpoints").glob("step_*.pt"))
    if not checkpoints:
        raise SystemExit(f"no checkpoints in {run_dir / 'checkpoints'}")
    cfg = OmegaConf.merge(OmegaConf.load(run_dir / "config.yaml"), OmegaConf.from_dotlist(args.overrides))
    torch.set_num_threads(1)
    seed = int(cfg.seed)
    row = {}
    for path in tqdm(checkpoints, desc=f"rescore {run_dir.name}", disable=not cfg.train.progress):
        learner = make_learner(cfg.agent, project_config.learner_context(cfg))
        load_learner_state(learner, path)
        row = {"rung": 2, "seed": seed, "timestep": int(path.stem.split("_")[1]), **evaluation(learner, cfg)}
        print(json.dumps(row), flush=True)
    final = {"rung": 2, "seed": seed, "hard": row["hard"], "uniform": row["uniform"], "run_dir": str(run_dir)}
    print(json.dumps({**final, "rescored": args.overrides}), flush=True)


def parse_pose(text: str) -> tuple[str, list[float]]:
    """ "q1=0,0.5,1" -> ("q1", [0.0, 0.5, 1.0])."""
    name, _, values = text.partition("=")
    try:
        return name, [float(v) for v in values.split(",") if v]
    except ValueError:
        raise SystemExit(f"--pose / --plan-pose: expected VARIABLE=V1,V2,..., got {text!r}") from None


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rung", type=int, choices=[0, 1, 2], required=True)
    parser.add_argument("--seed", type=int, default=0, help="trials, strokes, practice")
    parser.add_argument(
        "--agent",
        choices=["autonomous_2008", "autonomous"],
        default="autonomous_2008",
        help="the configuration the overrides change: the paper's (the ladder's tables) or the default",
    )
    parser.add_argument(
        "--fill",
        type=int,
        default=100_000,
        help="timesteps of experience before practice: scripted strokes (rung 0), babbling (rung 1)",
    )
    parser.add_argument(
        "--experience",
        choices=["strokes", "babble"],
        default="strokes",
        help="rung 0: the experience its CPTs and plans are counted from",
    )
    parser.add_argument(
        "--babbled-landmarks",
        action="store_true",
        help="rung 0: add the landmarks on cx, cy that --fill babbling steps learn (rung 1's quantity spaces)",
    )
    parser.add_argument(
        "--pose",
        default=None,
        metavar="VARIABLE=V1,V2,...",
        help="rung 0: the contact rules' contexts also hold this variable, with these landmarks (e.g. q1=0,0.5,1,1.5)",
    )
    parser.add_argument(
        "--plan-pose",
        action="append",
        default=[],
        metavar="VARIABLE=V1,V2,...",
        help="rung 0: the contact rules' plans also hold this variable, with these landmarks (repeatable)",
    )
    parser.add_argument(
        "--motion-rules",
        action="append",
        default=[],
        metavar="VARIABLE=V1,V2,...",
        help="rung 0: rules from each motor to each way of cx', cy' with this variable (repeatable) in their context",
    )
    parser.add_argument(
        "--diagonal-motions",
        action="store_true",
        help="rung 0, rl.actions=motions: the plans forget straight motions (diagonal_motions_only)",
    )
    parser.add_argument(
        "--joint-motions",
        type=int,
        default=0,
        metavar="STEPS",
        help="rung 0, rl.actions=motions: motions carried out by torque pairs counted over STEPS steps",
    )
    parser.add_argument(
        "--motion-fidelity",
        action="store_true",
        help="rung 0 with rl.actions=motions: how often each motion's command moves the hand that way",
    )
    parser.add_argument(
        "--sign-strokes",
        action="store_true",
        help="rung 0, serial arm: strokes toward the block take the torques' ways, each at its own strength",
    )
    parser.add_argument(
        "--stroke-reach",
        type=float,
        nargs=2,
        default=STROKE_REACH,
        metavar=("BEYOND", "OFF"),
        help="rung 0: strokes start up to BEYOND past a face and up to OFF off its axis",
    )
    parser.add_argument(
        "--relation-landmarks",
        default=None,
        metavar="V1,V2,...",
        help="rung 0: more landmarks on cx and cy, beside the faces' (e.g. -6,6)",
    )
    parser.add_argument(
        "--landmarks",
        action="append",
        default=[],
        metavar="VARIABLE=V1,V2,...",
        help="rung 0: more landmarks on this variable before the strokes (repeatable; e.g. tau1=-800,-650,650,800)",
    )
    parser.add_argument(
        "--hand-commanded",
        action="store_true",
        help="serial arm, rung 0 (--practice 0) or 2: its motors command the hand's motion (HandCommandedSerialArm)",
    )
    parser.add_argument(
        "--hand-box",
        type=float,
        default=None,
        metavar="B",
        help="rung 2 --hand-commanded: the hand moves no further than B from the tray's centre on either axis",
    )
    parser.add_argument(
        "--joints-unseen",
        action="store_true",
        help="rung 2 --hand-commanded: the variables report the joints' angles and turns as 0 (the map's alone)",
    )
    parser.add_argument(
        "--learned-motor-map",
        type=int,
        default=0,
        metavar="N",
        help="with --hand-commanded: the motor map fitted to N babbling steps (babbled_motor_map), not the arm's",
    )
    parser.add_argument("--practice", type=int, default=100_000, help="timesteps the agent explores, knowledge frozen")
    parser.add_argument("--every", type=int, default=20_000, help="evaluate every this many practice timesteps")
    parser.add_argument("--run-dir", default=None, help="rung 2: the run directory (default runs/ladder/seed_K)")
    parser.add_argument(
        "--rescore",
        default=None,
        metavar="RUN_DIR",
        help="rung 2: score this run's checkpoints again (RESCORABLE overrides)",
    )
    parser.add_argument(
        "--figures", default=None, metavar="DIR", help="rungs 0, 1: draw the two-variable CPTs at the end"
    )
    parser.add_argument(
        "--trace",
        default=None,
        metavar="FILE",
        help="rungs 0, 1: save the last evaluation's trials and every RL action taken in them (torch.save)",
    )
    parser.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. agent.rl.epsilon=0.1 eval.trials=50")
    args = parser.parse_intermixed_args(argv)
    if args.learned_motor_map and not args.hand_commanded:
        raise SystemExit("--learned-motor-map is for --hand-commanded")
    if args.hand_box is not None and not (args.hand_commanded and args.rung == 2 and args.hand_box > 0):
        raise SystemExit("--hand-box is for rung 2 --hand-commanded, and positive")
    if args.joints_unseen and not (args.hand_commanded and args.rung == 2):
        raise SystemExit("--joints-unseen is for rung 2 --hand-commanded")
    if args.hand_commanded and (
        "env=serial_arm" not in args.overrides or args.rung == 1 or (args.rung == 0 and args.practice) or args.rescore
    ):
        raise SystemExit(
            "--hand-commanded is for the serial arm (env=serial_arm): rung 0 with --practice 0, or a rung 2 run"
        )
    if args.rung == 2:
        if args.trace:
            raise SystemExit("--trace is for rungs 0 and 1 (rung 2's runs are read by devlearn.evaluate --replay)")
        return rescore(args) if args.rescore else full_run(args, fitted_motor_map(args))
    if args.fill <= 0 or args.practice < 0 or args.every <= 0:
        raise SystemExit("need --fill > 0, --practice >= 0 and --every > 0")
    motor_map = fitted_motor_map(args)
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"agent={args.agent}", f"seed={args.seed}", *args.overrides])
    project_config.apply_threads(cfg)
    learner = make_learner(cfg.agent, project_config.learner_context(cfg))
    start = time.perf_counter()
    if args.rung == 0:
        landmarks = babbled_relation_landmarks(cfg, args.fill, args.seed) if args.babbled_landmarks else None
        if args.relation_landmarks:
            values = [float(v) for v in args.relation_landmarks.split(",")]
            landmarks = {**(landmarks or {}), **{r: values for r in learner.context.world.indices(["cx", "cy"])}}
        for name, values in map(parse_pose, args.landmarks):
            landmarks = {**(landmarks or {}), learner.context.world.index(name): values}
        pose = parse_pose(args.pose) if args.pose else None
        plan_pose = [parse_pose(text) for text in args.plan_pose]
        motion_pose = [parse_pose(text) for text in args.motion_rules]
        rules = perfect_knowledge(
            learner,
            args.fill,
            args.seed,
            args.experience,
            landmarks,
            pose,
            plan_pose,
            args.hand_commanded,
            motion_pose,
            args.sign_strokes,
            tuple(args.stroke_reach),
            motor_map,
        )
    else:
        rules = babbled_knowledge(learner, args.fill, args.seed)
    print(
        json.dumps(
            {"rung": args.rung, "seed": args.seed, "rules": rules, "rl_problems": len(learner.knowledge.problems)}
        ),
        flush=True,
    )
    if args.diagonal_motions:
        diagonal_motions_only(learner)
    if args.joint_motions:
        JointMotions(learner, motion_pose, args.joint_motions, args.seed).install()
    if args.motion_fidelity:
        print(
            json.dumps({"rung": args.rung, "seed": args.seed, "motion_fidelity": motion_fidelity(learner, args.seed)})
        )
    session = AutonomousTraining(
        learner, TrainingSetup(project_config.world_config(cfg), project_config.task(cfg), args.seed)
    )
    trace = {} if args.trace else None  # each evaluation's replaces the last's
    row = {
        "rung": args.rung,
        "seed": args.seed,
        "practice_steps": 0,
        **evaluation(learner, cfg, args.hand_commanded, trace, motor_map),
    }
    print(json.dumps(row), flush=True)
    bar = tqdm(total=args.practice, desc="practice", unit="step", mininterval=2.0)
    done = 0
    while done < args.practice:
        chunk = min(args.every, args.practice - done)
        session.advance(chunk)
        session.end_episodes()
        done += chunk
        bar.update(chunk)
        row = {
            "rung": args.rung,
            "seed": args.seed,
            "practice_steps": done,
            **evaluation(learner, cfg, args.hand_commanded, trace, motor_map),
        }
        print(json.dumps(row), flush=True)
    bar.close()
    session.close()
    if trace is not None:
        torch.save({"practice_steps": done, **trace}, args.trace)
    problems = learner.knowledge.problems.problems.values()
    if args.figures:
        from devlearn.pictures import draw_knowledge

        geometry = learner.context.geometry
        draw_knowledge(learner.abstraction, args.figures, problems, geometry, mapped=args.hand_commanded)
    print(
        json.dumps(
            {
                **row,
                "episodes": sum(p.episodes for p in problems),
                "reached": sum(p.reached for p in problems),
                "seconds": round(time.perf_counter() - start, 1),
            }
        ),
        flush=True,
    )


if __name__ == "__main__":
    main()
