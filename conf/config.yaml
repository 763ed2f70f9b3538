# devlearn's primary config. Groups mirror the code: env/ (the world), eval/ (the shared
# evaluator), agent/ (one learner). `python -m devlearn.evaluate` and `python -m
# devlearn.train` both read it.
defaults:
  - env: arm_block
  - eval: default
  - agent: scripted
  - _self_

seed: 0            # one seed drives everything: trials, world resets, the learner
checkpoint: null   # a saved learner to evaluate (devlearn.evaluate)
