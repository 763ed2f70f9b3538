# @package _global_
# The paper's experiment, both figures (Figure 5: hard, Figure 6: uniform; every checkpoint is
# evaluated under both regimes): every learner x 5 seeds x 340,000 timesteps, checkpoints
# every 20,000, 100 trials per regime (paper §5). Run it as a sweep:
#   python -m devlearn.train -m +experiment=paper            (this machine, joblib)
#   python -m devlearn.train -m +experiment=paper hydra/launcher=slurm hydra.launcher.partition=P
# then `python -m devlearn.plot runs/paper`.
defaults:
  - override /hydra/launcher: local
experiment_name: paper
train:
  steps: 340000
  checkpoint_every: 20000
  regimes: [hard, uniform]
  threads: 1          # our choice: one torch thread per run, runs in parallel instead
hydra:
  sweeper:
    params:
      agent: autonomous,autonomous_2008,dqn,ppo,tile_sarsa,tile_sarsa_paper   # every learner compared, the longest first
      seed: 0,1,2,3,4                    # paper §5: five agents of each kind
