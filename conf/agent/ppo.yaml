# torchrl PPO reference (baselines/ppo.py), trained on the task itself (design §6).
defaults:
  - ppo_schema   # the knobs' types (devlearn/schema.py): a wrong key or type fails at once
  - _self_

name: ppo
hidden: 64                # our choice: two tanh layers of 64, the standard PPO MLP for low-dimensional control
layers: 2
gamma: 0.99               # our choice: per env step; a hit 100 steps away still counts 0.37
lmbda: 0.95               # our choice: the usual GAE lambda
clip_epsilon: 0.2         # our choice: PPO paper default
entropy_coeff: 0.001      # our choice: a little entropy keeps the squashed Gaussian exploring
critic_coeff: 0.5         # our choice: the usual value-loss weight
lr: 0.0003                # our choice: Adam's PPO default
epochs: 10                # our choice: passes over each batch
minibatch: 256            # our choice: 2000 / 256 ~ 8 gradient steps per epoch
max_grad_norm: 0.5        # our choice: gradient clipping, PPO default
action_hold: 10           # our choice after trying 1 and 10: both stay at the floor, 10 is 3x faster (docs/interpretation.md)
motors: continuous        # the force pair through a TanhNormal (bins or signs: a Categorical over discrete commands); our choice
motor_bins: 10            # paper §5.1: bins per motor, when motors = bins
training_worlds: 20       # our choice: worlds collected side by side (one batched torchrl env)
timesteps_per_batch: 2000 # our choice: timesteps per update (env steps x action_hold); divides the 20,000 checkpoint period
normalisation_frames: 2000  # our choice: random-motor env steps for ObservationNorm's statistics
