# @package _global_
# Figure 6 of the paper: success rate under the uniform goal-selection regime vs timesteps.
experiment_name: uniform
train:
  steps: 340000
  checkpoint_every: 20000
  regimes: [uniform, hard]
