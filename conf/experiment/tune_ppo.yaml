# @package _global_
# PPO's tuning study: the same budget as tune_dqn (Hydra's Optuna sweeper, 6 trials,
# each trained on tune.seeds 100-102 for 340,000 timesteps, scored by the mean final success):
#   python -m devlearn.tune -m +experiment=tune_ppo
defaults:
  - override /agent: ppo
  - override /hydra/sweeper: optuna
  - override /hydra/sweeper/sampler: tpe
  - override /hydra/launcher: local
experiment_name: tune_ppo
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
    study_name: tune_ppo
    n_trials: 6       # our choice: the budget, the same for every learner
    n_jobs: 2         # trials per batch (the launcher runs them side by side)
    sampler:
      seed: 100
      n_startup_trials: 2   # our choice: the first batch random, then TPE
    params:
      agent.lr: tag(log, interval(0.0001, 0.002))
      agent.entropy_coeff: tag(log, interval(0.0001, 0.05))
      agent.timesteps_per_batch: choice(2000, 4000)
      agent.action_hold: choice(5, 10)
      agent.motors: choice(continuous, signs, bins)
