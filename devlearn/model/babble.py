"""Random motor babbling: the stream the abstraction first learns from (paper 4: the agent
"may take a random motor babbling action"). Each motor is drawn uniformly in its range and
held for a random `hold` in [hold_min, hold_max] timesteps. hold_min longer than the
contingency window keeps a rule's activation values true to the whole window (a command
redrawn inside the window would blur every cut on the motors)."""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
import torch

from devlearn.model.abstraction import Abstraction, LearningPass


def babble(
    abstraction: Abstraction,
    world: Any,
    steps: int,
    seed: int = 0,
    hold_min: int = 6,
    hold_max: int = 12,
    learned: Callable[[LearningPass], None] | None = None,
) -> Any:
    """Feed `steps` timesteps of babbling in `world` (one world, its block resets on: its
    declaration's `training_world`) to the abstraction; `learned` (an agent's
    `Knowledge.absorb`, a benchmark's report) is given each learning pass's changes as it
    happens. The motors' draws come from `seed` + 1."""
    generator = torch.Generator().manual_seed(seed + 1)
    low, high = world.geometry.motor_low, world.geometry.motor_high
    variables = world.reset()
    if not 1 <= hold_min <= hold_max:
        raise ValueError(f"need 1 <= hold_min <= hold_max, got {hold_min}, {hold_max}")
    # numpy between the draws: a few tensor ops on two numbers cost more than the arithmetic,
    # and this loop runs once per timestep (the generator's draws are the same either way)
    n_motors = len(abstraction.motor_columns)
    motors = np.zeros((1, n_motors), dtype=np.float64)
    left = np.zeros((1, n_motors), dtype=np.int64)  # timesteps each motor still holds its command
    for _ in range(steps):
        drawn = torch.rand(1, n_motors, generator=generator, dtype=torch.float64).numpy()
        holds = torch.randint(hold_min, hold_max + 1, (1, n_motors), generator=generator).numpy()
        redraw = left <= 0
        motors = np.where(redraw, low + (high - low) * drawn, motors)
        left = np.where(redraw, holds, left) - 1
        passes = abstraction.observe(variables[0], motors[0])  # the command issued now; its effect shows next step
        if learned is not None:
            for changes in passes:
                learned(changes)
        variables = world.step(motors)
    changes = abstraction.flush()
    if learned is not None:
        learned(changes)
    return world
