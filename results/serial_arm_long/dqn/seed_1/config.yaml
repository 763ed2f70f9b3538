env:
  world: serial_arm
  control_timestep: 0.05
  placement_margin: 1.0
  start_gap: 1.0
  block_resets: false
  out_of_reach_margin: 2.0
  out_of_reach_at_rest: true
  fallen_steps: 10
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
  steps: 1000000
  checkpoint_every: 20000
  keep_checkpoints: 1
  regimes:
  - hard
  - uniform
  evaluate_at_start: true
  resume: true
  progress: false
  threads: 1
  run_dir: runs/serial_arm_long/dqn/seed_1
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
  name: dqn
  hidden: 128
  layers: 2
  gamma: 0.95
  lr: 0.00056
  tau: 0.01
  max_grad_norm: 10.0
  batch_size: 256
  buffer_size: 100000
  learning_starts: 1000
  updates_per_decision: 1.0
  eps_init: 1.0
  eps_end: 0.05
  eps_timesteps: 50000
  action_hold: 5
  motors: signs
  motor_bins: 10
  training_worlds: 16
  timesteps_per_batch: 800
  normalisation_frames: 2000
seed: 1
checkpoint: null
experiment_name: serial_arm_long
