"""`python -m benchmarks.abstraction [--steps N] [KEY=VALUE ...]`: the learned abstraction under
random motor babbling in the real world: timesteps/s with the model learning, where the time
goes, and how the knowledge grows (events, contingency pairs, rules, landmarks) over time.
SECTION.KEY=VALUE pairs override the abstraction section of the paper's configuration,
conf/agent/autonomous_2008.yaml (e.g. landmarks.min_gain=0.1, contexts.min_count=10; the
default agent's switches: rules.state_before_e1=true contexts.positions_only=true ...).

Writes the final knowledge to --out (a checkpoint `python -m devlearn.inspect` reads)."""

from __future__ import annotations

import argparse
import resource
import time

import torch
import yaml
from omegaconf import OmegaConf

from devlearn.config import CONF_DIR
from devlearn.model import Abstraction, AbstractionConfig, save_abstraction
from devlearn.model.babble import babble
from devlearn.world.arm_block import ARM_BLOCK
from devlearn.world.world import WorldConfig


def make_abstraction(overrides: list[str] = ()) -> tuple[Abstraction, dict]:
    conf = OmegaConf.load(CONF_DIR / "agent" / "autonomous_2008.yaml")  # every knob, at the paper's values
    settings = OmegaConf.to_container(conf.abstraction)
    for override in overrides:
        key, _, value = override.partition("=")
        section, _, name = key.partition(".")
        if name not in settings.get(section, {}):
            known = ", ".join(f"{s}.{k}" for s in settings for k in settings[s])
            raise SystemExit(f"unknown abstraction setting {key!r}; known: {known}")
        settings[section][name] = yaml.safe_load(value)  # 0.1 -> float, true -> bool, as Hydra reads them
    config = AbstractionConfig.from_dict({**settings, "variable_ranges": ARM_BLOCK.ranges(ARM_BLOCK.geometry())})
    return Abstraction(config, ARM_BLOCK.variables), {
        "hold_min": conf.explore.babble_hold_min,
        "hold_max": conf.explore.babble_hold_max,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--report-every", type=int, default=5_000)
    parser.add_argument("--out", default="abstraction.pt")
    parser.add_argument("overrides", nargs="*", metavar="SECTION.KEY=VALUE")
    args = parser.parse_args()
    abstraction, babbling = make_abstraction(args.overrides)
    start = time.perf_counter()
    print(f"{'timestep':>9s} {'events':>7s} {'pairs':>7s} {'rules':>6s} {'landmarks':>10s} {'steps/s':>8s}")

    def report(_changes):
        t = abstraction.timestep
        if t % args.report_every == 0:
            pairs = int((abstraction.table.pair_counts > 0).sum())
            landmarks = int(abstraction.spaces.counts.sum())
            rate = t / (time.perf_counter() - start)
            print(
                f"{t:9d} {abstraction.table.index.n_events:7d} {pairs:7d} {len(abstraction.rules):6d} "
                f"{landmarks:10d} {rate:8.0f}",
                flush=True,
            )

    world = ARM_BLOCK.training_world(WorldConfig(), args.seed)
    babble(abstraction, world, args.steps, seed=args.seed, learned=report, **babbling)
    seconds = time.perf_counter() - start
    memory = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"{args.steps / seconds:.0f} timesteps/s with the model learning; peak memory {memory:.0f} MiB")
    print("landmarks:")
    for i, name in enumerate(abstraction.names):
        marks = abstraction.spaces.values(i)
        if len(marks) > 1 or abstraction.kinds[i] not in ("motor", "direction"):
            print(f"  {name:6s} {len(marks):2d}  " + ", ".join(f"{m:.4g}" for m in marks))
    save_abstraction(args.out, abstraction)
    print(f"knowledge written to {args.out}")


if __name__ == "__main__":
    torch.set_num_threads(1)
    main()
