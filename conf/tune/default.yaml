# Tuning studies (devlearn/tune.py, issue 16): each Optuna trial trains the learner on these
# seeds and scores the mean final success rate over them and over train.regimes.
seeds: [100, 101, 102]   # brief: tune on seeds 100 and up only; the results' seeds 0-4 and their trials stay unseen
