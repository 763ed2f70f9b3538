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
  run_dir: runs/serial_arm_long/autonomous_2008/seed_3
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
  name: autonomous_2008
  abstraction:
    stream:
      window: 5
      chunk: 500
      tolerance_fraction: 0.001
      direction_dead_band: 0.01
      break_at_resets: false
    contingencies:
      min_occurrences: 25
      min_cooccurrences: 5
      margin: 0.05
      min_z: 3.0
      identity_threshold: 0.9
    landmarks:
      min_activations: 100
      min_gain: 0.05
      separation_fraction: 0.02
      max_per_variable: 16
      move_nearby: false
      move_cost: strength
      beside_good_fraction: 0.0
    contexts:
      theta_sr: 0.6
      min_activations: 30
      min_gain: 0.05
      min_count: 20
      max_variables: 3
      positions_only: false
      within_plan: false
    rules:
      memory: 200
      search_every: 20
      tau: 20
      predicted_reliability: 0.6
      state_before_e1: false
      drop_reliability: 0.3
      drop_after: 200
      max_rules: 300
      max_new_rules: 10
      replace_outpredicted: false
      reject_for: 0
      judge_since_reliable: false
  rl:
    lam: 0.9
    gamma: 0.9
    epsilon: 0.25
    max_actions: 20
    learner: sarsa
    reward: good
    iterations: 30
    step_gamma: 0.98
    goal_prior_failures: 0.0
    keep_reordered: false
    reach_unplanned: false
    plan_variables: 0
    settle_steps: 0
    inherit_splits: false
    shelve_plans: false
    keep_plan_variables: false
    keep_widening: false
    actions: motors
  explore:
    babble_probability: 0.2
    min_weight: 0.001
    babble_hold_min: 6
    babble_hold_max: 12
    backchain_depth: 3
    backchain_limit: 40
    follow_through: 5
    reach_limit: 40
    still_steps: 2
    max_action_steps: 50
    competence_progress: false
    competence_window: 10
    avoid_stuck: false
  motor_map:
    babble_steps: 0
    neighbours: 24
    hand_damping: 70.0
    workspace: true
seed: 3
checkpoint: null
experiment_name: serial_arm_long
