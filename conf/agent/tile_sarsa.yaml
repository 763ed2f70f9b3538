# The paper's hand-built learner (paper §5.1; baselines/tile_coding.py): linear gradient-descent
# Sarsa(lambda) over binary tile-coding features, trained on the evaluation task itself.
defaults:
  - tile_sarsa_schema   # the knobs' types (devlearn/schema.py): a wrong key or type fails at once
  - _self_

name: tile_sarsa
n_tilings: 16             # paper §5.1
memory_size: 65536        # paper §5.1: hashed into a memory of 65,536
alpha: 0.1                # paper §5.1; the fraction of the TD error removed per update (alpha/16 per weight; docs/interpretation.md)
alpha_per_feature: false  # true = alpha for each of the 16 weights (diverges at 0.1: 1.6 x delta); our choice
gamma: 0.9                # paper §5.1, per decision (every 10 timesteps)
lam: 0.9                  # paper §5.1 (lambda)
traces: replacing         # our choice (paper silent): Sutton & Barto's traces for tile coding; or accumulating
epsilon: 0.05             # paper §5.1: epsilon-greedy
action_hold: 10           # paper §5.1: a new action every 10 timesteps (0.5 s), in training and testing
motor_bins: 10            # paper §5.1: ux, uy each 10 equal-width bins; actions are the 10 x 10 bin centres
direction_threshold: 0.05 # paper §5.1: direction-of-change bins (-inf,-0.05), [-0.05,0.05], (0.05,inf)
training_worlds: 16       # our choice: episodes run side by side during training (speed; same total timesteps)
state_variables:            # inputs tiled jointly with the goal and action, per world (a list, or all); our choice, a deviation from paper §5.1 (docs/baselines.md)
  arm_block: [cx, cy]       # the hand-block relation
  serial_arm: [cx, cy, q1, q2]   # the relation and the arm's pose, on which what a torque does depends; our choice (docs/baselines.md)
tile_groups: null           # groups tiled each by its own 16 tilings, values added (null: one group); our choice
tile_widths:                # tile widths of the continuous variables (the paper gives none); our choice (docs/interpretation.md)
  hx: 4.0
  hy: 4.0
  bx: 4.0
  by: 4.0
  cx: 4.0   # tuned: results/tuning/tile_sarsa.md (0.740 against 0.647 at 2.0)
  cy: 4.0   # tuned: results/tuning/tile_sarsa.md
  d: 2.0
  q1: 1.0   # radians: a coarse pose, about three cells per joint's range; our choice (docs/baselines.md)
  q2: 1.0   # as q1
