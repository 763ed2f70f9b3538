# Tuning studies (devlearn/tune.py): each Optuna trial trains the learner on these
# seeds and scores the mean final success rate over them and over train.regimes.
seeds: [100, 101, 102]   # the tuning seeds: never the results' seeds 0-4; our choice (docs/glossary.md#tuning-and-results-seeds)
