# The evaluation task as an RL problem, for the learners trained on it (tile-coding
# Sarsa(lambda), PPO). Trials, goals and the success/failure rules are the evaluator's
# (conf/eval); only the rewards are set here. Paper section 5.1 gives none: our choice.
success_reward: 1.0   # our choice: the block first moved in the goal direction (episode ends)
wrong_reward: -1.0    # our choice: the block first moved in a wrong direction (episode ends)
step_reward: 0.0      # our choice: no shaping; gamma < 1 already favours quick hits
regimes: [uniform, hard]   # paper 5: a regime drawn at random per training episode
