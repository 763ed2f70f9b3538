# torchrl DQN reference (baselines/dqn.py), trained on the task itself: the neural counterpart of
# the tile coder's Q-learning, from all 15 sensors + the goal (docs/baselines.md).
defaults:
  - dqn_schema   # the knobs' types (devlearn/schema.py): a wrong key or type fails at once
  - _self_

name: dqn
hidden: 128               # our choice: two ReLU layers of 128 over 18 inputs
layers: 2
gamma: 0.95               # our choice: per decision (every action_hold timesteps); the tile coder's 0.9 counts a hit 20 decisions away 0.12, this 0.36
lr: 0.00056               # Adam's learning rate; tuned: results/tuning/dqn.md
tau: 0.01                 # our choice: the target network follows the online one by 1% per gradient step (SoftUpdate)
max_grad_norm: 10.0       # our choice: gradient clipping
batch_size: 256           # decisions per gradient step; tuned: results/tuning/dqn.md
buffer_size: 100000       # our choice: holds every decision of a 340,000-timestep run (68,000 at action_hold 5)
learning_starts: 1000     # our choice: decisions stored before the first gradient step
updates_per_decision: 1.0 # our choice: one gradient step per decision collected (whatever action_hold is)
eps_init: 1.0             # our choice: epsilon-greedy, annealed linearly ...
eps_end: 0.05             # paper §5.1: the tile coder's epsilon, held after the annealing
eps_timesteps: 50000      # ... over the first 50,000 timesteps; tuned: results/tuning/dqn.md
action_hold: 5            # a new choice every 5 timesteps; tuned: results/tuning/dqn.md (the tile coder's 10 scored lower)
motors: signs             # our choice: each motor at -1000, 0 or +1000 (9 actions); bins = the tile coder's 10 x 10 centres
motor_bins: 10            # paper §5.1: bins per motor, when motors = bins
training_worlds: 16       # our choice: worlds collected side by side (one batched torchrl env)
timesteps_per_batch: 800  # our choice: 5 decisions of each of 16 worlds per collection; divides the 20,000 checkpoint period
normalisation_frames: 2000  # our choice: random-motor env steps for ObservationNorm's statistics
