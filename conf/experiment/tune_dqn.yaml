# @package _global_
# The DQN's tuning study: Hydra's Optuna sweeper over four knobs, a fixed budget of
# 6 trials, each trained on tune.seeds (100-102) for the full 340,000 timesteps and scored by the
# mean final success rate over those seeds and both regimes (devlearn/tune.py):
#   python -m devlearn.tune -m +experiment=tune_dqn
#   python -m devlearn.tune report runs/tune_dqn/multirun
# The same budget (6 trials x 3 seeds x 340,000) for every learner compared: tune_ppo, tune_tile_sarsa.
defaults:
  - override /agent: dqn
  - override /hydra/sweeper: optuna
  - override /hydra/sweeper/sampler: tpe
  - override /hydra/launcher: local
experiment_name: tune_dqn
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
    study_name: tune_dqn
    n_trials: 6       # our choice: the budget, the same for every learner
    n_jobs: 2         # trials per batch (the launcher runs them side by side)
    sampler:
      seed: 100
      n_startup_trials: 2   # our choice: the first batch random, then TPE
    params:
      agent.lr: tag(log, interval(0.0001, 0.002))
      agent.eps_timesteps: choice(50000, 100000, 200000)
      agent.batch_size: choice(64, 128, 256)
      agent.action_hold: choice(5, 10)
