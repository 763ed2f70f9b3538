# One machine: Hydra's joblib launcher, one process per run (`hydra/launcher=local`).
defaults:
  - joblib
n_jobs: -1          # our choice: as many parallel runs as cores (joblib's -1); set hydra.launcher.n_jobs=K
prefer: processes   # each run in its own process (MuJoCo and torch are not shared)
