# The training loop shared by every learner (devlearn/train.py).
steps: 340000             # paper §5: 340,000 timesteps (~4.7 h of experience)
checkpoint_every: 20000   # paper §5: knowledge stored every 20,000 timesteps
keep_checkpoints: null    # our choice: keep every checkpoint (null), or only the last K (docs/interpretation.md#the-training-loop)
regimes: [hard, uniform]  # paper §5: each checkpoint evaluated under both goal-selection regimes
evaluate_at_start: true   # our choice: also evaluate the untrained learner (timestep 0)
resume: true              # restart from the run directory's last checkpoint when one exists
progress: true            # tqdm progress bar
threads: 1                # our choice: one torch thread per run (null = torch's default): every tensor is small, and a sweep runs several runs side by side (docs/interpretation.md)
run_dir: runs/${experiment_name}/${agent.name}/seed_${seed}
