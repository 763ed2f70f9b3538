# @package _global_
# The serial arm's experiment (conf/experiment/serial_arm.yaml) with a longer budget for every
# learner alike: at 340,000 timesteps the DQN and the tile coder are still rising there
# (docs/serial_arm.md). Run it as a sweep: python -m devlearn.train -m +experiment=serial_arm_long
defaults:
  - serial_arm
  - _self_
experiment_name: serial_arm_long
train:
  steps: 1000000      # our choice: three times the paper's budget, for every learner alike (docs/interpretation.md)
  keep_checkpoints: 1 # our choice: the last checkpoint only, 0.95 GB for an autonomous run at 1,000,000 (docs/interpretation.md#the-training-loop)
