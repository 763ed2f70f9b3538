# @package _global_
# The tile coder's tuning study: the same budget as tune_dqn and tune_ppo (Hydra's
# Optuna sweeper, 6 trials, each trained on tune.seeds 100-102 for 340,000 timesteps, scored by
# the mean final success), over the tile widths the paper leaves open:
#   python -m devlearn.tune -m +experiment=tune_tile_sarsa
defaults:
  - override /agent: tile_sarsa
  - override /hydra/sweeper: optuna
  - override /hydra/sweeper/sampler: tpe
  - override /hydra/launcher: local
experiment_name: tune_tile_sarsa
train:
  steps: 340000
  checkpoint_every: 20000
  regimes: [hard, uniform]
  progress: false
  threads: 1
wandb:
  mode: disabled      # a study is many runs; its record is trial.json and the sweeper's results
hydra:
  sweep:
    subdir: ${hydra.job.num}
  launcher:
    n_jobs: 2         # this machine's two cores: two trials at a time
  sweeper:
    direction: maximize
    study_name: tune_tile_sarsa
    n_trials: 6       # our choice: the budget, the same for every learner
    n_jobs: 2         # trials per batch (the launcher runs them side by side)
    sampler:
      seed: 100
      n_startup_trials: 2   # our choice: the first batch random, then TPE
    params:
      agent.tile_widths.cx: choice(1.0, 2.0, 4.0)
      agent.tile_widths.cy: choice(1.0, 2.0, 4.0)
