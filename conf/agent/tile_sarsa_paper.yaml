# The paper's hand-built learner read literally (paper §5.1): every one of the 17 variables is an
# input, tiled jointly with the goal and the action (motors 10 bins, direction-of-change 3
# bins, the rest continuous). Measured: it does not rise above the random floor in 340,000
# timesteps on our world (docs/baselines.md); kept for the record and for comparison.
defaults:
  - tile_sarsa
  - _self_

name: tile_sarsa_paper
state_variables:          # every variable of the world (the arm/block world's 17); paper §5.1
  arm_block: all
  serial_arm: all
tile_widths:
  cx: 2.0   # the width before tile_sarsa's tuning study, which tuned tile_sarsa only; our choice
  cy: 2.0   # as cx
