# How an evaluation is run (the shared evaluator, devlearn/task/evaluator.py; paper §5). What
# the task is (goals, trial length, success rule) is conf/task.
regime: uniform           # uniform | hard (paper §5: the two goal-selection regimes); devlearn.evaluate's
trials: 100               # paper §5: 100 trials per evaluation
replay_dir: null          # devlearn.evaluate: a folder to draw the trials in (devlearn/replays.py; `--replay DIR` sets it)
replay_trials: 4          # our choice: an animated GIF of each of the first 4 trials
replay_grid: 12           # our choice: the first 12 trials' whole paths in one PNG
