# The shared evaluator (DESIGN section 4, paper section 5).
regime: uniform           # uniform | hard (paper 5: the two goal-selection regimes)
trials: 100               # paper 5: 100 trials per evaluation
steps: 300                # paper 5: 300 timesteps per trial
motion_threshold: 0.02    # our choice: block moves (in a direction) when its per-step change exceeds this
approach_margin: 0.5      # our choice: a goal is possible if the hand fits 2.0 + this behind the block
goal_names: null          # restrict to these goals (null = all below)
# Goals are data: the target event and the block motions that count as wrong (paper 5).
goals:
  left:
    target: [bx_dot, -1]
    wrong: [[bx_dot, 1], [by_dot, 1], [by_dot, -1]]
  right:
    target: [bx_dot, 1]
    wrong: [[bx_dot, -1], [by_dot, 1], [by_dot, -1]]
  forward:
    target: [by_dot, 1]
    wrong: [[by_dot, -1], [bx_dot, 1], [bx_dot, -1]]
