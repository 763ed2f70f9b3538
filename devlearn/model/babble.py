"""Random motor babbling: the stream the abstraction first learns from (paper 4: the agent
"may take a random motor babbling action"). Each motor is redrawn uniformly in its range
with probability `switch` per timestep, else held."""

from __future__ import annotations

import torch

from devlearn.model.abstraction import Abstraction
from devlearn.world import perception
from devlearn.world.world import ArmBlockWorld, WorldConfig

_MOTORS = perception.indices(perception.MOTORS)


def babble(abstraction: Abstraction, steps: int, seed: int = 0, switch: float = 0.2,
           world_config: WorldConfig | None = None, on_chunk=None) -> ArmBlockWorld:
    """Feed `steps` timesteps of babbling in one world (block resets on) to the abstraction."""
    config = world_config or WorldConfig(block_resets=True)
    world = ArmBlockWorld(1, config, seed=seed)
    generator = torch.Generator().manual_seed(seed + 1)
    low, high = world.geometry.motor_low, world.geometry.motor_high
    variables = world.reset()
    motors = low + (high - low) * torch.rand(1, 2, generator=generator, dtype=torch.float64)
    for t in range(steps):
        redraw = torch.rand(1, 2, generator=generator, dtype=torch.float64) < switch
        drawn = low + (high - low) * torch.rand(1, 2, generator=generator, dtype=torch.float64)
        motors = torch.where(redraw, drawn, motors)
        row = variables[0].clone()
        row[_MOTORS] = motors[0]  # the command issued now; its effect shows next step
        abstraction.observe(row)
        variables = world.step(motors)
        if on_chunk is not None and (t + 1) % abstraction.config.chunk == 0:
            on_chunk(t + 1)
    abstraction.flush()
    return world
