# @package _global_
# A goal added only here, in conf (paper §6: "the agent can use the knowledge learned during
# one task to learn another"): the block pushed toward the agent. The autonomous agent's
# checkpoints are evaluated on it as they are (training never sees a goal); a learner trained
# on the task must be trained again on it:
#   python -m devlearn.evaluate +experiment=toward agent=autonomous checkpoint=runs/paper/autonomous/seed_0/checkpoints/step_0340000.pt
#   python -m devlearn.train -m +experiment=toward agent=tile_sarsa seed=0,1,2,3,4
experiment_name: toward
task:
  goals:
    toward:
      target: [by_dot, -1]
      wrong: [[by_dot, 1], [bx_dot, 1], [bx_dot, -1]]
  goal_names: [toward]
