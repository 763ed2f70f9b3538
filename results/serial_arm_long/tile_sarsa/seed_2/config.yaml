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
  run_dir: runs/serial_arm_long/tile_sarsa/seed_2
wandb:
  mode: offline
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
  name: tile_sarsa
  n_tilings: 16
  memory_size: 65536
  alpha: 0.1
  gamma: 0.9
  lam: 0.9
  epsilon: 0.05
  action_hold: 10
  motor_bins: 10
  direction_threshold: 0.05
  state_variables:
    arm_block:
    - cx
    - cy
    serial_arm:
    - cx
    - cy
    - q1
    - q2
  tile_groups: null
  tile_widths:
    hx: 4.0
    hy: 4.0
    bx: 4.0
    by: 4.0
    cx: 4.0
    cy: 4.0
    d: 2.0
    q1: 1.0
    q2: 1.0
  alpha_per_feature: false
  traces: replacing
  training_worlds: 16
seed: 2
checkpoint: null
experiment_name: serial_arm_long
