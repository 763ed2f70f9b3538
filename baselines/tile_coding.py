"""The paper's hand-built learner (section 5.1): linear, gradient-descent Sarsa(lambda)
over binary tile-coding features, trained only on the evaluation task.

Reads top to bottom:
  1. TileCoder        -- Sutton's tiles3 algorithm, batched: 16 tilings with asymmetric
                         offsets (tiling k shifts dimension i by k(2i+1)/16 of a tile),
                         hashed into a memory of 65,536 weights.
  2. SarsaLambda      -- Q(s, a) = sum of the weights of the 16 active tiles of (s, a);
                         replacing eligibility traces (or accumulating), kept per world as
                         a short history of feature sets (older than `trace_length`
                         decisions, a trace weighs (gamma lambda)^age < 1e-3 and is dropped).
  3. TileSarsa        -- the arm/block learner: features from the 17 variables and the goal
                         (motors 10 equal-width bins, direction-of-change 3 bins at +-0.05,
                         the goal a 3-valued variable, the rest continuous), 100 actions =
                         10 x 10 motor bins, a new action every 10 timesteps, epsilon-greedy.
  4. TileSarsaTraining -- the training session: N worlds of the task stepped together.

Parameters (paper 5.1): 16 tilings, memory 65,536, lambda = 0.9, gamma = 0.9, alpha = 0.1,
epsilon = 0.05, a new action every 10 timesteps. alpha is the fraction of the TD error one
update removes from Q(s, a); each of the 16 active weights moves by alpha / 16
(docs/interpretation.md: 0.1 per weight would move Q by 1.6 delta and diverge).
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence, Union

import torch

from devlearn.learner import HeldActions, Learner, LearnerContext, TrainingSession, TrainingSetup
from devlearn.task.envs import motor_choices
from devlearn.world.declaration import for_world

_HASH_PRIME = 2_147_483_647  # 2^31 - 1: every product below stays inside int64


# ---------------------------------------------------------------------------- 1. tile coder
class TileCoder:
    """Batched tiles3: floats (already divided by their tile widths) and ints -> tile indices."""

    def __init__(self, n_tilings: int = 16, memory_size: int = 65_536):
        if n_tilings < 1 or memory_size < n_tilings:
            raise ValueError(f"need n_tilings >= 1 and memory_size >= n_tilings, got {n_tilings}, {memory_size}")
        self.n_tilings, self.memory_size = n_tilings, memory_size

    def tiles(
        self, floats: torch.Tensor, ints: torch.Tensor | None = None, variants: torch.Tensor | None = None
    ) -> torch.Tensor:
        """floats [B, F] in tile units, ints [B, I] -> [B, n_tilings] indices in [0, memory_size).

        With `variants` [V] (e.g. every action), each is appended as a last int:
        the result is [B, V, n_tilings], hashing the shared part only once.
        """
        T = self.n_tilings
        quantized = torch.floor(floats * T).long()  # [B, F]
        tiling = torch.arange(T)
        offsets = tiling[:, None] * (1 + 2 * torch.arange(floats.shape[1]))[None, :]  # [T, F]: k(2i+1)
        coords = torch.div(quantized[:, None, :] + offsets[None], T, rounding_mode="floor")  # [B, T, F]
        columns = [tiling.expand(len(floats), T)] + list(coords.unbind(dim=2))
        if ints is not None:
            columns += [column[:, None].expand(-1, T) for column in ints.long().unbind(dim=1)]
        h = self._roll(torch.zeros_like(columns[0]), columns)
        if variants is not None:
            h = self._roll(h[:, None, :].expand(-1, len(variants), -1), [variants.long()[None, :, None]])
        return self._finish(h)

    @staticmethod
    def _roll(h: torch.Tensor, columns: Sequence[torch.Tensor]) -> torch.Tensor:
        # Polynomial rolling hash modulo a prime (all products stay inside int64).
        for column in columns:
            h = torch.remainder(h * 1_000_003 + torch.remainder(column, _HASH_PRIME), _HASH_PRIME)
        return h

    def _finish(self, h: torch.Tensor) -> torch.Tensor:
        # Two multiply-xorshift rounds break the rolling hash's linear structure, then fold.
        for multiplier in (2_654_435_761, 2_246_822_519):
            h = torch.remainder(h * multiplier, _HASH_PRIME)
            h = h ^ (h >> 13)
        return torch.remainder(h, self.memory_size)


# ---------------------------------------------------------------------------- 2. Sarsa(lambda)
class SarsaLambda:
    """Linear Sarsa(lambda) traces for N parallel worlds that share one weight vector.

    Q(s, a) = sum of weights[features(s, a)]. A world's trace is kept as its last
    `trace_length` feature sets with their ages: e(f) = (gamma lambda)^age of f's entry
    (older entries weigh below `trace_cutoff` and are dropped). Replacing traces (Sutton &
    Barto's choice for tile coding, the default) keep only a feature's newest entry, so
    e(f) <= 1; accumulating traces sum every entry.
    """

    def __init__(
        self,
        weights: torch.Tensor,
        n_worlds: int,
        n_active: int,
        alpha: float,
        gamma: float,
        lam: float,
        trace_cutoff: float = 1e-3,
        alpha_per_feature: bool = False,
        traces: str = "replacing",
    ):
        if traces not in ("replacing", "accumulating"):
            raise ValueError(f"traces must be 'replacing' or 'accumulating', got {traces!r}")
        self.weights = weights
        self.alpha = alpha if alpha_per_feature else alpha / n_active
        self.gamma, self.lam, self.replacing = gamma, lam, traces == "replacing"
        decay = gamma * lam
        self.trace_length = max(1, math.ceil(math.log(trace_cutoff) / math.log(decay))) if 0 < decay < 1 else 1
        # trace_features[w, j] = features of the pair taken j decisions ago (j = 0 newest);
        # trace_valid[w, j, i] says whether feature i of that entry still carries a trace.
        self.trace_features = torch.zeros(n_worlds, self.trace_length, n_active, dtype=torch.long)
        self.trace_valid = torch.zeros(n_worlds, self.trace_length, n_active, dtype=torch.bool)
        self.trace_decay = decay ** torch.arange(self.trace_length, dtype=torch.float64)

    def q(self, features: torch.Tensor) -> torch.Tensor:
        """features [..., n_active] -> Q values [...]."""
        return self.weights[features].sum(dim=-1)

    def newest_q(self, worlds: torch.Tensor) -> torch.Tensor:
        """Q(s, a) of each listed world's last pair, under the current weights."""
        return self.q(self.trace_features[worlds, 0])

    def update(self, worlds: torch.Tensor, delta: torch.Tensor) -> None:
        """w += alpha * delta * e(w) for each listed world (its trace already holds (s, a))."""
        scale = self.alpha * delta[:, None, None] * self.trace_decay[None, :, None] * self.trace_valid[worlds]
        self.weights.index_add_(0, self.trace_features[worlds].reshape(-1), scale.reshape(-1))

    def visit(self, worlds: torch.Tensor, features: torch.Tensor) -> None:
        """Age the listed worlds' traces by one decision and add (s, a) with trace 1."""
        old_features = torch.roll(self.trace_features[worlds], 1, dims=1)
        old_valid = torch.roll(self.trace_valid[worlds], 1, dims=1)
        old_valid[:, 0] = True
        old_features[:, 0] = features
        if self.replacing:  # a revisited feature's trace restarts at 1: drop its older entries
            seen = (old_features[:, 1:, :, None] == features[:, None, None, :]).any(dim=3)
            old_valid[:, 1:] &= ~seen
        self.trace_features[worlds], self.trace_valid[worlds] = old_features, old_valid

    def clear(self, worlds: torch.Tensor) -> None:
        self.trace_valid[worlds] = False


# ---------------------------------------------------------------------------- 3. the learner
# tile widths of the continuous variables (paper silent): positions 4.0, the hand-block relation
# 2.0, the squares' width (docs/interpretation.md)
TILE_WIDTHS = {"hx": 4.0, "hy": 4.0, "bx": 4.0, "by": 4.0, "cx": 4.0, "cy": 4.0, "d": 2.0, "q1": 1.0, "q2": 1.0}
DESIGNER_INPUTS = {
    "arm_block": ("cx", "cy"),
    "serial_arm": ("cx", "cy", "q1", "q2"),
}  # conf/agent/tile_sarsa.yaml says why


class TileSarsa(Learner):
    name = "tile_sarsa"

    def __init__(
        self,
        context: LearnerContext,
        n_tilings: int = 16,
        memory_size: int = 65_536,
        alpha: float = 0.1,
        gamma: float = 0.9,
        lam: float = 0.9,
        epsilon: float = 0.05,
        action_hold: int = 10,
        motor_bins: int = 10,
        direction_threshold: float = 0.05,
        state_variables: Union[Mapping[str, Union[Sequence[str], str]], Sequence[str], str] = DESIGNER_INPUTS,
        tile_groups: Union[Sequence[Sequence[str]], Mapping[str, Sequence[Sequence[str]]], None] = None,
        tile_widths: dict = TILE_WIDTHS,
        alpha_per_feature: bool = False,
        traces: str = "replacing",
        training_worlds: int = 16,
    ):
        super().__init__(context)
        geometry = context.geometry
        if action_hold < 1 or training_worlds < 1:
            raise ValueError("tile_sarsa: action_hold and training_worlds must be >= 1")
        self.coder = TileCoder(n_tilings, memory_size)
        self.weights = torch.zeros(memory_size, dtype=torch.float64)
        self.alpha, self.gamma, self.lam, self.epsilon = alpha, gamma, lam, epsilon
        self.alpha_per_feature, self.action_hold, self.training_worlds = alpha_per_feature, action_hold, training_worlds
        self.traces = traces
        # The inputs may be given per world (a mapping from the world's name: what a designer
        # tells the tile coder of that world) or as "all", every variable of the world.
        world = context.world.name
        state_variables = for_world(state_variables, world, "tile_sarsa: inputs")
        tile_groups = for_world(tile_groups, world, "tile_sarsa: tile groups")
        self.state_variables = list(context.world.names) if state_variables == "all" else list(state_variables)
        # Each group of variables is tiled jointly by its own 16 tilings; one group of all the
        # state variables is the paper's learner, several groups sum their values (linear).
        groups = [list(g) for g in tile_groups] if tile_groups else [self.state_variables]
        tile_widths = dict(tile_widths or {})
        self.groups = [self._group_columns(group, tile_widths) for group in groups]
        self.n_active = n_tilings * len(self.groups)
        # Motors: 10 equal-width bins over [low, high]; an action is one bin's centre per motor.
        self.motor_low, self.motor_high, self.motor_bins = geometry.motor_low, geometry.motor_high, motor_bins
        self.actions = motor_choices(geometry, "bins", motor_bins)  # [100, 2]: (ux, uy)
        self.direction_threshold = direction_threshold
        self.generator = torch.Generator().manual_seed(context.seed)
        self.held = HeldActions(1, action_hold)

    def _group_columns(self, names: Sequence[str], tile_widths: dict) -> dict:
        world = self.context.world
        kinds = {v.name: v.kind for v in world.variables}
        group = {"float": [], "widths": [], "motor": [], "direction": [], "boolean": []}
        for name in names:
            column, kind = world.index(name), kinds[name]
            if kind == "magnitude":
                if name not in tile_widths:
                    raise ValueError(f"tile_sarsa: no tile width for magnitude variable {name!r}")
                group["float"].append(column)
                group["widths"].append(float(tile_widths[name]))
            else:
                group[kind].append(column)
        group["widths"] = torch.tensor(group["widths"], dtype=torch.float64)
        return group

    # -- features and values
    def motor_bin(self, values: torch.Tensor) -> torch.Tensor:
        scaled = (values - self.motor_low) / (self.motor_high - self.motor_low) * self.motor_bins
        return scaled.floor().long().clamp(0, self.motor_bins - 1)

    def direction_bin(self, values: torch.Tensor) -> torch.Tensor:
        """(-inf, -0.05) -> 0, [-0.05, 0.05] -> 1, (0.05, inf) -> 2."""
        return 1 + (values > self.direction_threshold).long() - (values < -self.direction_threshold).long()

    def features(self, variables: torch.Tensor, goals: torch.Tensor) -> torch.Tensor:
        """[B, n_actions, n_active] tiles of (state, goal, action) for every action."""
        tiles = []
        for number, group in enumerate(self.groups):
            floats = variables[:, group["float"]] / group["widths"]
            ints = torch.cat(
                [
                    self.motor_bin(variables[:, group["motor"]]),
                    self.direction_bin(variables[:, group["direction"]]),
                    (variables[:, group["boolean"]] > 0.5).long(),
                    goals[:, None].long(),
                    torch.full_like(goals[:, None], number).long(),
                ],
                dim=1,
            )
            tiles.append(self.coder.tiles(floats, ints, variants=torch.arange(len(self.actions))))
        return torch.cat(tiles, dim=2)

    def q(self, features: torch.Tensor) -> torch.Tensor:
        return self.weights[features].sum(dim=-1)

    def choose(self, q_values: torch.Tensor, explore: bool) -> torch.Tensor:
        """Greedy (ties broken at random) or epsilon-greedy over [B, n_actions] values; an
        evaluation (explore False) breaks its ties with the evaluation generator, so it leaves
        the training stream untouched."""
        generator = self.generator if explore else self.evaluation_generator
        noise = torch.rand(q_values.shape, generator=generator, dtype=torch.float64) * 1e-9
        greedy = (q_values + noise).argmax(dim=1)
        if not explore:
            return greedy
        random = torch.randint(len(self.actions), (len(q_values),), generator=self.generator)
        take_random = torch.rand(len(q_values), generator=self.generator, dtype=torch.float64) < self.epsilon
        return torch.where(take_random, random, greedy)

    # -- the protocol (evaluation: greedy, a new action every `action_hold` timesteps)
    def reset(self, worlds: torch.Tensor) -> None:
        if len(worlds) != len(self.held.action):
            self.held = HeldActions(len(worlds), self.action_hold)
        self.held.restart(worlds)

    def act(self, variables: torch.Tensor, goals: torch.Tensor, explore: bool = False) -> torch.Tensor:
        due = self.held.due()
        if due.any():
            rows = due.nonzero().reshape(-1)
            self.held.set(rows, self.choose(self.q(self.features(variables[rows], goals[rows])), explore))
        self.held.tick()
        return self.actions[self.held.action].clone()

    def state_dict(self) -> dict:
        return {"weights": self.weights.clone(), "generator": self.generator.get_state(), "groups": self._group_names()}

    def _group_names(self) -> list[list[str]]:
        return [
            [self.context.world.names[c] for c in g["motor"] + g["float"] + g["boolean"] + g["direction"]]
            for g in self.groups
        ]

    def load_state_dict(self, state: dict) -> None:
        if state["weights"].shape != self.weights.shape or state["groups"] != self._group_names():
            raise ValueError("tile_sarsa checkpoint does not match this configuration (memory size or variables)")
        self.weights.copy_(state["weights"])
        self.generator.set_state(state["generator"])

    def training_session(self, setup: TrainingSetup) -> TrainingSession:
        return TileSarsaTraining(self, setup)


# ---------------------------------------------------------------------------- 4. training
class TileSarsaTraining(TrainingSession):
    """Sarsa(lambda) on the task: `training_worlds` episodes run side by side.

    Each decision (every `action_hold` timesteps) is one Sarsa step of the semi-MDP:
    delta = R + gamma Q(s', a') - Q(s, a), with R the reward gathered while the action was
    held. Success and wrong-direction end an episode as terminal (delta = R - Q(s, a));
    the time limit truncates it (bootstrapped, then traces cleared).
    """

    def __init__(self, learner: TileSarsa, setup: TrainingSetup):
        from devlearn.task.hit_block import HitBlockTask

        self.learner = learner
        n = learner.training_worlds
        self.task = HitBlockTask(n, setup.world_config, setup.task_config, seed=setup.seed)
        self.sarsa = SarsaLambda(
            learner.weights,
            n,
            learner.n_active,
            learner.alpha,
            learner.gamma,
            learner.lam,
            alpha_per_feature=learner.alpha_per_feature,
            traces=learner.traces,
        )
        self.held = HeldActions(n, learner.action_hold)
        self.pending = torch.zeros(n, dtype=torch.bool)  # a (s, a) awaits its TD update
        self.reward = torch.zeros(n, dtype=torch.float64)  # gathered while the action is held
        self.episodes = self.successes = 0
        self.needs_reset = torch.ones(n, dtype=torch.bool)

    def _values(self, rows: torch.Tensor):
        features = self.learner.features(self.task.variables[rows], self.task.goal[rows])
        return features, self.learner.q(features)

    def _decide(self, rows: torch.Tensor) -> None:
        features, q_values = self._values(rows)
        action = self.learner.choose(q_values, explore=True)
        waiting = self.pending[rows]
        if waiting.any():
            prior = rows[waiting]
            next_q = q_values[waiting].gather(1, action[waiting, None]).squeeze(1)
            delta = self.reward[prior] + self.learner.gamma * next_q - self.sarsa.newest_q(prior)
            self.sarsa.update(prior, delta)
        self.sarsa.visit(rows, features[torch.arange(len(rows)), action])
        self.pending[rows] = True
        self.reward[rows] = 0.0
        self.held.set(rows, action)

    def _finish(self, rows: torch.Tensor, terminal: torch.Tensor) -> None:
        """Last update of episodes that ended; bootstrapped where only the clock stopped."""
        target = self.reward[rows].clone()
        if (~terminal).any():
            _, q_values = self._values(rows[~terminal])
            target[~terminal] += self.learner.gamma * q_values.gather(
                1, self.learner.choose(q_values, explore=True)[:, None]
            ).squeeze(1)
        waiting = self.pending[rows]
        delta = target - self.sarsa.newest_q(rows)
        self.sarsa.update(rows[waiting], delta[waiting])
        self.sarsa.clear(rows)
        self.pending[rows] = False
        self.reward[rows] = 0.0

    def advance(self, steps: int) -> dict:
        """`steps` timesteps summed over the worlds: steps / training_worlds batched steps."""
        if steps % self.task.n_worlds:
            raise ValueError(
                f"tile_sarsa steps its {self.task.n_worlds} worlds together: train.checkpoint_every "
                f"and train.steps must be multiples of agent.training_worlds"
            )
        for _ in range(steps // self.task.n_worlds):
            if self.needs_reset.any():
                self.task.reset(self.needs_reset)
                self.held.restart(self.needs_reset)
                self.needs_reset[:] = False
            due = self.held.due()
            if due.any():
                self._decide(due.nonzero().reshape(-1))
            result = self.task.step(self.learner.actions[self.held.action])
            self.held.tick()
            self.reward += result.reward
            ended = result.terminated | result.truncated
            if ended.any():
                rows = ended.nonzero().reshape(-1)
                self._finish(rows, result.terminated[rows])
                self.episodes += len(rows)
                self.successes += int((result.outcome[rows] == 1).sum())
                self.needs_reset |= ended
        return {"episodes": self.episodes, "training_successes": self.successes}

    def end_episodes(self) -> None:
        """Truncate every running episode (at a checkpoint, so a resumed run continues alike)."""
        running = (~self.needs_reset).nonzero().reshape(-1)
        self._finish(running, torch.zeros(len(running), dtype=torch.bool))
        self.needs_reset[:] = True

    def state_dict(self) -> dict:
        return {"task": self.task.state_dict(), "episodes": self.episodes, "successes": self.successes}

    def load_state_dict(self, state: dict) -> None:
        self.task.load_state_dict(state["task"])
        self.episodes, self.successes = state["episodes"], state["successes"]
        self.needs_reset[:] = True
