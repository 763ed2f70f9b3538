"""`python -m benchmarks.ppo_sanity [--frames N]`: the project's PPO code on gymnasium's
InvertedPendulum-v5 (a correct PPO balances it, return near 1000, within a few hundred
thousand steps). Prints the mean episode return against environment steps."""

from __future__ import annotations

import argparse
import time

import torch
from torchrl.envs import DoubleToFloat, GymEnv, RewardSum, TransformedEnv

from baselines.ppo import train_on


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--frames", type=int, default=300_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    env = TransformedEnv(GymEnv("InvertedPendulum-v5"), DoubleToFloat())
    env.append_transform(RewardSum())
    env.set_seed(args.seed)
    start = time.perf_counter()
    print(f"{'env steps':>10s} {'mean return':>12s} {'episodes':>9s} {'seconds':>8s}")

    def report(frames, batch, stats):
        done = batch["next", "done"].reshape(-1)
        returns = batch["next", "episode_reward"].reshape(-1)[done]
        mean = float(returns.mean()) if len(returns) else float("nan")
        print(f"{frames:10d} {mean:12.1f} {len(returns):9d} {time.perf_counter() - start:8.1f}", flush=True)

    train_on(
        env,
        total_frames=args.frames,
        frames_per_batch=2048,
        seed=args.seed,
        minibatch=64,
        epochs=10,
        gamma=0.99,
        lmbda=0.95,
        lr=3e-4,
        on_batch=report,
    )


if __name__ == "__main__":
    torch.set_num_threads(1)
    main()
