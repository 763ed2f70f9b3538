"""The arm/block world as a batched torchrl environment.

`ArmBlockEnv(n_worlds=N)` has batch size [N]: one `step` advances N independent worlds in
a single call. Observations carry every variable by name (key = perception name, shape
[N, 1]); the action is the [N, 2] motor force. The world sets no task, so the reward is 0
and it never terminates; wrap it (e.g. `TransformedEnv(env, StepCounter(max_steps))`) for
episodes. A `_reset` mask in the input tensordict re-places only those worlds.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Composite, Unbounded
from torchrl.envs import EnvBase

from devlearn.world import perception
from devlearn.world.world import ArmBlockWorld, WorldConfig

OBSERVATION_DTYPE = torch.float32


class ArmBlockEnv(EnvBase):
    def __init__(self, n_worlds: int = 1, config: WorldConfig | None = None, seed: int = 0, device: str = "cpu"):
        super().__init__(device=device, batch_size=torch.Size([n_worlds]))
        self.world = ArmBlockWorld(n_worlds, config, seed=seed)
        self.n_worlds = n_worlds
        geometry = self.world.geometry
        shape = (n_worlds, 1)
        specs = {}
        for variable in perception.VARIABLES:
            low, high = perception.bounds(variable, geometry)
            specs[variable.name] = (
                Bounded(low, high, shape, dtype=OBSERVATION_DTYPE, device=device)
                if high < float("inf")
                else Unbounded(shape, dtype=OBSERVATION_DTYPE, device=device)
            )
        self.observation_spec = Composite(specs, shape=(n_worlds,), device=device)
        self.action_spec = Bounded(
            geometry.motor_low, geometry.motor_high, (n_worlds, 2), dtype=OBSERVATION_DTYPE, device=device
        )
        self.reward_spec = Unbounded((n_worlds, 1), dtype=torch.float32, device=device)

    def _observation(self, variables: torch.Tensor) -> dict[str, torch.Tensor]:
        values = variables.to(OBSERVATION_DTYPE, copy=True).to(self.device)
        return {name: values[:, i : i + 1] for i, name in enumerate(perception.NAMES)}

    def _done(self) -> dict[str, torch.Tensor]:
        false = torch.zeros(self.n_worlds, 1, dtype=torch.bool, device=self.device)
        return {"done": false, "terminated": false.clone()}

    def _reset(self, tensordict: TensorDictBase | None, **kwargs) -> TensorDictBase:
        worlds = None
        if tensordict is not None and "_reset" in tensordict.keys():
            worlds = tensordict.get("_reset").reshape(-1).cpu()
        variables = self.world.reset(worlds)
        return TensorDict(
            {**self._observation(variables), **self._done()}, batch_size=self.batch_size, device=self.device
        )

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        variables = self.world.step(tensordict.get("action").detach().cpu())
        reward = torch.zeros(self.n_worlds, 1, dtype=torch.float32, device=self.device)
        return TensorDict(
            {**self._observation(variables), "reward": reward, **self._done()},
            batch_size=self.batch_size,
            device=self.device,
        )

    def _set_seed(self, seed: int | None) -> None:
        self.world.generator.manual_seed(0 if seed is None else int(seed))
