# @package _global_
# Figure 5 of the paper: success rate under the hard goal-selection regime vs timesteps.
experiment_name: hard
train:
  steps: 340000
  checkpoint_every: 20000
  regimes: [hard, uniform]
