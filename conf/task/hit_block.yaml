# The evaluation task in one config (devlearn/task, design §4, paper §5): what every learner is
# scored on, and the rewards of the learners trained on it (tile-coding Sarsa(lambda), PPO).
defaults:
  - task_schema   # the knobs' types (devlearn/schema.py, from devlearn.task.TaskConfig)
  - _self_

steps: 300                # paper §5: 300 timesteps per trial
motion_threshold: 0.02    # our choice: block moves (in a direction) when its per-step change exceeds this
approach_margin: 0.5      # our choice: a goal is possible if the hand fits 2.0 + this behind the block
goal_names: null          # restrict to these goals (null = all below)
# Goals are data: the target event and the block motions that count as wrong (paper §5).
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
# Rewards: paper §5.1 gives none; our choice.
success_reward: 1.0   # our choice: the block first moved in the goal direction (episode ends)
wrong_reward: -1.0    # our choice: the block first moved in a wrong direction (episode ends)
step_reward: 0.0      # our choice: no shaping; gamma < 1 already favours quick hits
regimes: [uniform, hard]   # paper §5: a regime drawn at random per training episode
