env:
  control_timestep: 0.05
  placement_margin: 1.0
  start_gap: 1.0
  block_resets: false
  out_of_reach_margin: 1.0
  idle_steps: 1200
  idle_motion: 0.001
eval:
  regime: uniform
  trials: 100
  replay_dir: null
  replay_trials: 4
  replay_grid: 12
task:
  goals:
    left:
      target:
      - bx_dot
      - -1
      wrong:
      - - bx_dot
        - 1
      - - by_dot
        - 1
      - - by_dot
        - -1
    right:
      target:
      - bx_dot
      - 1
      wrong:
      - - bx_dot
        - -1
      - - by_dot
        - 1
      - - by_dot
        - -1
    forward:
      target:
      - by_dot
      - 1
      wrong:
      - - by_dot
        - -1
      - - bx_dot
        - 1
      - - bx_dot
        - -1
  goal_names: null
  steps: 300
  motion_threshold: 0.02
  approach_margin: 0.5
  success_reward: 1.0
  wrong_reward: -1.0
  step_reward: 0.0
  regimes:
  - uniform
  - hard
train:
  steps: 340000
  checkpoint_every: 20000
  regimes:
  - hard
  - uniform
  evaluate_at_start: true
  resume: true
  progress: false
  threads: 1
  run_dir: runs/paper/ppo/seed_3
wandb:
  mode: disabled
  project: devlearn
  entity: null
  media: true
  media_rules: 4
tune:
  seeds:
  - 100
  - 101
  - 102
agent:
  name: ppo
  hidden: 64
  layers: 2
  gamma: 0.99
  lmbda: 0.95
  clip_epsilon: 0.2
  entropy_coeff: 0.001
  critic_coeff: 0.5
  lr: 0.0003
  epochs: 10
  minibatch: 256
  max_grad_norm: 0.5
  action_hold: 10
  motors: continuous
  motor_bins: 10
  training_worlds: 20
  timesteps_per_batch: 2000
  normalisation_frames: 2000
seed: 3
checkpoint: null
experiment_name: paper
