"""The autonomous learner (paper sections 2-4): `python -m devlearn.train agent=autonomous`.

Training is undirected: one world with the block reset rules on, the activation loop of
devlearn/control/explore.py choosing what to do, and the learned abstraction
(devlearn/model) learning from the stream, `chunk` timesteps at a time. One timestep, as
`AutonomousTraining.step` reads: the controller acts, the abstraction observes what it did,
the world moves; when a learning pass ran, what it changed (the stream it resolved, the
landmarks it inserted, the rules it dropped and made) goes to the plans (`Knowledge.absorb`)
and to the controller (`Controller.after_learning`), in that order.

At evaluation each world's goal (e.g. "bx' < 0") becomes the qualitative event on its
variable (bx' -> (-inf, 0)) and goes to the same machinery, greedily and without learning:
the most reliable rule whose consequent is that event, into Good(CPT(r)), then E1.
"""

from __future__ import annotations

from dataclasses import asdict
from typing import Any

import torch

from devlearn.control.explore import Controller, ExploreSettings, Knowledge
from devlearn.control.rl_problem import RLSettings
from devlearn.learner import Learner, LearnerContext, TrainingSession, TrainingSetup
from devlearn.model.abstraction import Abstraction, AbstractionConfig, LearningPass
from devlearn.model.motor_map import ROW_WIDTH, EffectorCommands, MotorMapSettings, TorqueBabble, babbled_row


def _settings(cls, values: dict | None, section: str):
    try:
        return cls(**(values or {}))
    except TypeError as error:
        raise ValueError(f"agent.{section}: {error}") from None


class AutonomousLearner(Learner):
    name = "autonomous"
    also_loads = ("abstraction",)  # the abstraction alone (benchmarks.abstraction --out): problems posed afresh
    config_sections = {
        "abstraction": AbstractionConfig,
        "rl": RLSettings,
        "explore": ExploreSettings,
        "motor_map": MotorMapSettings,
    }

    def __init__(
        self,
        context: LearnerContext,
        abstraction: dict | None = None,
        rl: dict | None = None,
        explore: dict | None = None,
        motor_map: dict | None = None,
    ):
        super().__init__(context)
        try:
            config = AbstractionConfig.from_dict(
                {**(abstraction or {}), "variable_ranges": context.world.ranges(context.geometry)}
            )
        except (TypeError, ValueError) as error:
            raise ValueError(f"agent.abstraction: {error}") from None
        self.abstraction = Abstraction(config, context.world.variables)
        geometry = context.geometry
        self.knowledge = Knowledge(
            self.abstraction,
            context.world.indices(context.world.motors),
            (geometry.motor_low, geometry.motor_high),
            _settings(RLSettings, rl, "rl"),
            _settings(ExploreSettings, explore, "explore"),
        )
        self.controller: Controller | None = None  # the evaluation worlds', drawing from evaluation_generator
        # agent.motor_map: the motors command the effector's motion through a map babbled first
        map_settings = _settings(MotorMapSettings, motor_map, "motor_map")
        try:
            map_settings = map_settings.for_world(context.world.name)
        except ValueError as error:
            raise ValueError(f"agent.motor_map: {error}") from None
        self.effector_commands = (
            EffectorCommands(context.world, geometry, map_settings) if map_settings.babble_steps else None
        )
        self.commands = torch.zeros(0, len(context.world.motors), dtype=torch.float64)  # each world's last

    # ------------------------------------------------------------------ acting on a goal
    def goal_event(self, goal: int) -> tuple[int, int, int]:
        """The evaluator's goal as a qualitative event: (variable, sign) -> the codes of that sign."""
        name, sign = self.context.goals[goal].target
        variable = self.context.world.index(name)
        return (variable, *self.abstraction.spaces.codes_with_sign(variable, sign))

    def reset(self, worlds: torch.Tensor) -> None:
        if self.controller is None or self.controller.n_worlds != len(worlds):
            self.controller = Controller(self.knowledge, self.evaluation_generator, len(worlds))
        self.controller.idle(worlds.nonzero().reshape(-1).numpy())
        if len(self.commands) != len(worlds):
            self.commands = torch.zeros(len(worlds), self.commands.shape[1], dtype=torch.float64)
        self.commands[worlds] = 0.0

    def end_trials(self, worlds: torch.Tensor) -> None:
        if self.controller is not None:
            self.controller.stop(worlds.nonzero().reshape(-1).numpy())

    def act(self, variables: torch.Tensor, goals: torch.Tensor, explore: bool = False) -> torch.Tensor:
        if self.controller is None or self.controller.n_worlds != len(variables):
            self.reset(torch.ones(len(variables), dtype=torch.bool))
        events = {g: self.goal_event(g) for g in goals.unique().tolist()}
        mapped = self.effector_commands  # as in training (AutonomousTraining.step)
        seen = variables if mapped is None else mapped.seen(variables, self.commands)
        codes = self.abstraction.spaces.code(seen)
        commands = self.controller.act(codes, seen, [events[g] for g in goals.tolist()], explore)
        if mapped is None:
            return commands
        self.commands = commands
        return mapped.torques(commands, variables)

    # ------------------------------------------------------------------ knowledge
    def statistics(self) -> dict[str, Any]:
        model = self.abstraction
        return {
            "rules": len(model.rules),
            "landmarks": int(model.spaces.counts.sum()),
            "events": model.table.index.n_events,
            "rl_problems": len(self.knowledge.problems),
            "rl_problems_generated": self.knowledge.problems.generated,
            **{f"landmarks/{name}": int(model.spaces.counts[i]) for i, name in enumerate(model.names)},
        }

    def knowledge_summary(self) -> dict[str, Any]:
        rules = self.abstraction.rules
        return {
            **self.statistics(),
            "activations_per_rule": {
                self.abstraction.describe_rule(r): int(rules.activations[r]) for r in range(len(rules))
            },
        }

    def goal_rules(self) -> list[int]:
        """For each goal, the rule the controller starts from: the most reliable predictor of its
        event (devlearn/control/explore.py), where there is one."""
        rules, found = self.abstraction.rules, []
        for goal in range(len(self.context.goals)):
            candidates = self.knowledge.backchainer.predictors(rules, self.goal_event(goal))
            if len(candidates):
                found.append(int(candidates[rules.best_reliability[candidates].argmax()]))
        return found

    def pictures(self, directory, limit: int | None = None) -> list:
        """Figure 2(c) and Figure 3 (devlearn/pictures.py), the goals' rules first."""
        from devlearn.pictures import draw_knowledge

        problems = list(self.knowledge.problems.problems.values())
        mapped = self.effector_commands is not None and self.effector_commands.fitted
        return draw_knowledge(
            self.abstraction,
            directory,
            problems,
            self.context.geometry,
            first=self.goal_rules(),
            limit=limit,
            mapped=mapped,
        )

    def state_dict(self) -> dict[str, Any]:
        self.knowledge.absorb(self.abstraction.flush())  # rows still buffered are learned from first
        state = {
            "abstraction": self.abstraction.state_dict(),
            "problems": self.knowledge.problems.state_dict(),
            "attempts": {uid: list(outcomes) for uid, outcomes in self.knowledge.attempts.items()},
        }
        if self.effector_commands is not None:
            state["motor_map"] = self.effector_commands.state_dict()
        return state

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self._check_learned_alike(state["abstraction"].get("config", {}))
        self.abstraction.load_state_dict(state["abstraction"])
        self.knowledge.problems.load_state_dict(state.get("problems", {"generated": 0, "problems": []}))
        self.knowledge.attempts, self.knowledge.progress = {}, {}
        for uid, outcomes in state.get("attempts", {}).items():  # checkpoints before competence progress: none
            for succeeded in outcomes:
                self.knowledge.record_attempt(int(uid), bool(succeeded))
        self.knowledge.refresh()
        if self.effector_commands is not None:
            if "motor_map" not in state:
                raise ValueError("the checkpoint has no motor map: it was trained with agent.motor_map.babble_steps=0")
            self.effector_commands.load_state_dict(state["motor_map"])
        elif state.get("motor_map"):
            raise ValueError("the checkpoint acts through a motor map: load it with its agent.motor_map settings")

    def _check_learned_alike(self, saved: dict) -> None:
        """Refuse knowledge learned under other abstraction settings: loaded into this config it
        would be read by rules it was not learned with (the default agent and the paper's,
        autonomous_2008, differ in five). A setting the checkpoint predates is not compared."""
        current = asdict(self.abstraction.config)
        differing = [
            f"abstraction.{section}.{key} (checkpoint {value!r}, here {current[section][key]!r})"
            for section, values in saved.items()
            if section != "variable_ranges" and isinstance(values, dict) and section in current
            for key, value in values.items()
            if key in current[section] and current[section][key] != value
        ]
        if differing:
            raise ValueError(
                f"the checkpoint's knowledge was learned with other settings than agent {self.name!r}: "
                f"{', '.join(differing)}; load it with the agent config it was trained with"
                " (e.g. agent=autonomous_2008)"
            )

    def training_session(self, setup: TrainingSetup) -> TrainingSession:
        return AutonomousTraining(self, setup)


class AutonomousTraining(TrainingSession):
    """Undirected experience in one world; the abstraction learns a chunk at a time."""

    def __init__(self, learner: AutonomousLearner, setup: TrainingSetup):
        self.learner = learner
        self.world = learner.context.world.training_world(setup.world_config, setup.seed)
        self.generator = torch.Generator().manual_seed(setup.seed + 11)
        self.controller = Controller(learner.knowledge, self.generator, 1)
        self.needs_reset = True
        self.block_resets = 0
        self.block_resets_by_cause = dict.fromkeys(self.world.reset_cause_names, 0)
        self.control_timestep = setup.world_config.control_timestep
        self.command = torch.zeros(len(learner.context.world.motors), dtype=torch.float64)  # the last issued
        mapped = learner.effector_commands
        if mapped is not None:  # agent.motor_map: the stage's babbling, its rows, the block's widest place
            geometry = learner.context.geometry
            explore = learner.knowledge.explore
            hold = (explore.babble_hold_min, explore.babble_hold_max)
            self.map_babble = TorqueBabble(geometry.motor_low, geometry.motor_high, len(mapped.motors), *hold)
            self.map_generator = torch.Generator().manual_seed(setup.seed + 13)
            self.map_rows: list[torch.Tensor] = []
            self.map_steps = 0
            self.targets_seen = torch.zeros(len(mapped.targets), dtype=torch.float64)

    def advance(self, steps: int) -> dict[str, Any]:
        model = self.learner.abstraction
        if self.needs_reset:
            self.world.reset()
            self.needs_reset = False
        variables = self.world.variables[0]
        mapped = self.learner.effector_commands
        for _ in range(steps):
            if mapped is not None and not mapped.fitted:
                variables = self.babble_map(variables)
            else:
                variables = self.step(variables)
        names = model.names
        return {
            "activations": self.controller.activations,
            "babbles": self.controller.babbles,
            "block_resets": self.block_resets,
            "block_resets_by_cause": dict(self.block_resets_by_cause),
            "explored": {names[v]: int(n) for v, n in enumerate(self.controller.explored) if n},
            **self.learner.statistics(),
        }

    def step(self, variables: torch.Tensor) -> torch.Tensor:
        """One timestep: act, observe, move; route what a learning pass changed. Through a motor
        map the rules see the world as `EffectorCommands.seen` gives it, and the command is the
        effector's, turned into torques."""
        model, mapped = self.learner.abstraction, self.learner.effector_commands
        seen = variables if mapped is None else mapped.seen(variables[None], self.command[None])[0]
        command = self.controller.act(model.spaces.code(seen)[None], seen[None], None, explore=True)[0]
        for learned in model.observe(seen, command):  # the command issued now; its effect shows next step
            self.learned(learned)
        self.command = command
        torques = command[None] if mapped is None else mapped.torques(command[None], variables[None])
        variables = self.world.step(torques)[0]
        if bool(self.world.resets[0]):
            self.block_resets += 1
            self.block_resets_by_cause[self.world.reset_cause_names[int(self.world.reset_causes[0]) - 1]] += 1
            if model.config.stream.break_at_resets:  # the jump is nobody's doing: no event spans it
                self.learned(model.restart_stream())
        return variables

    def babble_map(self, variables: torch.Tensor) -> torch.Tensor:
        """One timestep of the motor map's stage: babbled torques, unseen by the rules; the last
        fits the map (a step across a block reset is left out, as the stream breaks there)."""
        mapped = self.learner.effector_commands
        torques, held = self.map_babble.next(self.map_generator)
        after = self.world.step(torques[None])[0]
        if not bool(self.world.resets[0]):
            self.map_rows.append(babbled_row(variables, after, torques, held, mapped.joints, mapped.effector))
            self.targets_seen = torch.maximum(self.targets_seen, after[mapped.targets].abs())
        self.map_steps += 1
        if self.map_steps == mapped.settings.babble_steps:
            mapped.fit(torch.stack(self.map_rows), self.targets_seen, self.control_timestep)
            self.map_rows = []
        return after

    def learned(self, changes: LearningPass) -> None:
        """A learning pass's changes: to the plans first, then to the controller that reads them."""
        self.learner.knowledge.absorb(changes)
        self.controller.after_learning(changes)

    def end_episodes(self) -> None:
        """At a checkpoint: the model learns from the stream so far and the world starts afresh,
        so a run resumed from this checkpoint goes on exactly as an uninterrupted one."""
        self.learned(self.learner.abstraction.restart_stream())
        self.needs_reset = True  # at the next advance: the generators' state is saved before it
        self.controller.idle()
        self.command = torch.zeros_like(self.command)

    def state_dict(self) -> dict:
        return {
            "world_generator": self.world.generator.get_state(),
            "generator": self.generator.get_state(),
            "activations": self.controller.activations,
            "babbles": self.controller.babbles,
            "block_resets": self.block_resets,
            "block_resets_by_cause": dict(self.block_resets_by_cause),
            "explored": self.controller.explored.clone(),
            **self._map_stage_state(),
        }

    def _map_stage_state(self) -> dict:
        if self.learner.effector_commands is None:
            return {}
        return {
            "map_stage": {
                "babble": self.map_babble.state_dict(),
                "generator": self.map_generator.get_state(),
                "rows": torch.stack(self.map_rows) if self.map_rows else torch.zeros(0, ROW_WIDTH, dtype=torch.float64),
                "steps": self.map_steps,
                "targets_seen": self.targets_seen.clone(),
            }
        }

    def load_state_dict(self, state: dict) -> None:
        self.world.generator.set_state(state["world_generator"])
        self.generator.set_state(state["generator"])
        self.controller.activations, self.controller.babbles = state["activations"], state["babbles"]
        self.block_resets = state["block_resets"]
        if "block_resets_by_cause" not in state:
            raise ValueError(
                "this training checkpoint was made before block resets were counted by cause, in the world "
                "where a block could not fall off the tray: resume it with the version that made it, or start a new run"
            )
        self.block_resets_by_cause = dict(state["block_resets_by_cause"])
        if "explored" in state:  # checkpoints before the developmental timeline have none
            self.controller.explored = state["explored"].clone()
        if self.learner.effector_commands is not None:
            stage = state["map_stage"]
            self.map_babble.load_state_dict(stage["babble"])
            self.map_generator.set_state(stage["generator"])
            self.map_rows, self.map_steps = list(stage["rows"]), stage["steps"]
            self.targets_seen = stage["targets_seen"].clone()
        self.needs_reset = True
        self.controller.idle()
        self.command = torch.zeros_like(self.command)

    def close(self) -> None:
        self.world.close()
