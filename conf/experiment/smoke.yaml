# @package _global_
# A short end-to-end run of the whole pipeline (train, checkpoints, evaluation, curve, figure):
# our choice of 40,000 timesteps and 20 trials per checkpoint, about two minutes on 2 cores.
experiment_name: smoke
train:
  steps: 40000
  checkpoint_every: 20000
  regimes: [hard, uniform]
eval:
  trials: 20
