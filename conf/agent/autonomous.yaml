# The default autonomous learner: the paper's learner (agent=autonomous_2008, which documents
# every knob) with the switches below, each measured on tuning seeds (docs/ablations.md).
defaults:
  - autonomous_2008
  - _self_

name: autonomous
abstraction:
  stream:
    break_at_resets: true        # a block reset breaks the stream, so no transition spans the jump; measured: docs/ablations.md#break-at-resets
  landmarks:
    move_nearby: true            # a cut too near another rule's landmark moves that landmark; measured: docs/ablations.md#move-nearby
    move_cost: rules             # a move is judged by what it costs the rules using the landmark now; measured: docs/ablations.md#move-cost
  contexts:
    positions_only: true         # contexts of positions, never a direction of change; measured: docs/ablations.md#positions-only
  rules:
    state_before_e1: true        # an activation records the state E1 was brought about from; measured: docs/ablations.md#state-before-e1
    replace_outpredicted: true   # a full rule set gives up only an outpredicted rule; measured: docs/ablations.md#replace-outpredicted
    reject_for: 50000            # a dropped contingency may become a rule again after 50,000 timesteps; measured: docs/ablations.md#reject-for
    judge_since_reliable: true   # a rule is judged on its activations since it last stood reliable; measured: docs/ablations.md#judge-and-shelve
explore:
  competence_progress: true      # w_r = max(epsilon, I_r P_r + CP_r): practise while a rule's own success changes; measured: docs/ablations.md#competence-progress
rl:
  learner: model                 # plans from a transition model of all experience, by value iteration; measured: docs/ablations.md#model-plans
  reward: e2                     # the plan aims at the rule's outcome, E2; measured: docs/ablations.md#model-plans
  reach_unplanned: true          # where the plan knows no way on, backchain toward Good; measured: docs/ablations.md#reach-unplanned
  plan_variables: 2              # a one-variable context gets a two-variable plan; measured: docs/ablations.md#plan-variables
  settle_steps: 1                # the step after a command switch is not counted in the model; measured: docs/ablations.md#settle-steps
  keep_reordered: true           # a plan over the same variables in another order keeps its model; measured: docs/ablations.md#keep-reordered
  inherit_splits: true           # a split cell's new cells take its transitions; measured: docs/ablations.md#inherit-splits
  shelve_plans: true             # a plan given up for a new context is taken back when the context returns; measured: docs/ablations.md#judge-and-shelve
  goal_prior_failures: 1.0       # acting for a goal, each (state, action) counts one phantom failure; measured: docs/ablations.md#goal-prior-failures
motor_map:
  babble_steps:                  # timesteps babbling torques for a motor map before any rule, per world; measured: docs/ablations.md#motor-map
    arm_block: 0                 # its motors move the hand along one axis each: nothing to map
    serial_arm: 20000            # its torques turn joints; measured: docs/ablations.md#motor-map
