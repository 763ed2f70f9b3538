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
  steps: 300
  motion_threshold: 0.02
  approach_margin: 0.5
  goal_names: null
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
task:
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
  run_dir: runs/paper/autonomous/seed_2
wandb:
  mode: disabled
  project: devlearn
  entity: null
agent:
  name: autonomous
  abstraction:
    window: 5
    memory: 200
    theta_sr: 0.6
    min_occurrences: 25
    min_cooccurrences: 5
    margin: 0.05
    min_z: 3.0
    identity_threshold: 0.9
    antecedent_gate: true
    interval_consequents: true
    move_by_direction: true
    landmark_min_gain: 0.05
    predicted_reliability: 0.6
    context_min_activations: 30
    context_min_gain: 0.05
    context_min_count: 20
    max_context: 3
    search_every: 20
    landmark_min_activations: 100
    drop_reliability: 0.3
    drop_after: 200
    max_rules: 300
    max_new_rules: 10
    replace_redundant: true
    max_landmarks: 16
    direction_landmarks: false
    tolerance_fraction: 0.001
    direction_dead_band: 0.01
    landmark_separation_fraction: 0.02
    chunk: 500
    tau: 20
  rl:
    lam: 0.9
    gamma: 0.9
    epsilon: 0.25
    max_actions: 20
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
seed: 2
checkpoint: null
experiment_name: paper
