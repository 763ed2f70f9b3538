# Many machines: Hydra's submitit launcher on SLURM (`hydra/launcher=slurm`). Each run of a
# sweep is one SLURM job of one task; a requeued or restarted job resumes from the run
# directory's last checkpoint (train.resume), so timeouts lose at most 20,000 steps.
defaults:
  - submitit_slurm
partition: null       # your cluster's partition (hydra.launcher.partition=NAME)
account: null         # the account to charge, where your cluster needs one
qos: null
timeout_min: 60       # our choice: one 340,000-step run takes < 15 min on one core here; 4x margin
cpus_per_task: 2      # our choice: the learners are single-threaded Python loops; 2 leaves room for MuJoCo
mem_gb: 4             # our choice: measured peak < 2 GiB per run
array_parallelism: 64 # at most this many runs at once
max_num_timeout: 3    # requeue a run that hit the time limit up to 3 times (it resumes)
