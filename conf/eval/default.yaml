# How an evaluation is run (the shared evaluator, devlearn/task/evaluator.py; paper 5). What
# the task is (goals, trial length, success rule) is conf/task.
regime: uniform           # uniform | hard (paper 5: the two goal-selection regimes); devlearn.evaluate's
trials: 100               # paper 5: 100 trials per evaluation
