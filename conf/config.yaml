# devlearn's primary config. Groups mirror the code: env/ (the world), eval/ (the shared
# evaluator), agent/ (one learner). `python -m devlearn.evaluate` and `python -m
# devlearn.train` both read it.
defaults:
  - config_schema   # types of every key (devlearn/schema.py)
  - env: arm_block
  - eval: default
  - task: hit_block
  - train: default
  - wandb: default
  - tune: default
  - agent: autonomous   # the default learner; or autonomous_2008 | tile_sarsa | tile_sarsa_paper | dqn | ppo | scripted | random (README: The learners)
  - _self_

seed: 0              # one seed drives everything: trials, world resets, the learner
checkpoint: null     # a saved learner to evaluate (devlearn.evaluate)
experiment_name: default  # names the run directory; set by +experiment=...

hydra:
  run:
    dir: ${train.run_dir}
  sweep:
    dir: runs/${experiment_name}/multirun
    subdir: ${agent.name}/seed_${seed}
  job:
    chdir: false
