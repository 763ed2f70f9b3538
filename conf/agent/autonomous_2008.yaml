# The autonomous learner as the paper reads (paper §§2-4): the learned abstraction (devlearn/model)
# and the agent that acts on it (devlearn/control). Every knob is here, at the paper's value or ours
# where it is silent (docs/interpretation.md); agent=autonomous turns on the switches marked "off".
defaults:
  - autonomous_2008_schema   # the knobs' types (devlearn/schema.py): a wrong key or type fails at once
  - _self_

name: autonomous_2008
abstraction:                   # the learned abstraction (devlearn/model), one section per concern
  stream:                      # how the stream is read: qualitative values, events, the contingency window
    window: 5                    # E2 within 5 steps of 0.05 s of E1; paper §2 ("currently 0.25 seconds")
    chunk: 500                   # statistics updated and a learning pass run every 500 timesteps; our choice (docs/interpretation.md)
    tolerance_fraction: 0.001    # "at a landmark" within this fraction of the variable's range; design §5
    direction_dead_band: 0.01    # |change| per step up to this reads as 0; our choice (above the 0.006 joint-limit rebound)
    break_at_resets: false       # off: a block reset's jump is perceived as motion; measured: docs/ablations.md#break-at-resets
  contingencies:               # when E1 => E2 is a contingency
    min_occurrences: 25          # occurrences of E1 needed; design §5
    min_cooccurrences: 5         # times E2 followed E1 needed; our choice
    margin: 0.05                 # Pr(E2 soon | E1) must exceed Pr(E2 soon) by this; design §5
    min_z: 3.0                   # ... and by this many binomial standard errors; our choice ("clearly above base rate")
    identity_threshold: 0.9      # events co-occurring in the same step this often both ways are one change, no rule; our choice
  landmarks:                   # new landmarks from the rules' activations (Fayyad-Irani)
    min_activations: 100         # a rule's activations before its landmark search; our choice (from 30 the cut on ux landed at 370)
    min_gain: 0.05               # a landmark must raise the best reliability of the rule's CPT over its variable by this; our choice
    separation_fraction: 0.02    # no new landmark within this fraction of the range of another; our choice
    max_per_variable: 16         # landmarks per variable (bounds every table); our choice
    move_nearby: false           # off: a cut too near another rule's landmark is refused; measured: docs/ablations.md#move-nearby
    move_cost: strength          # a move must beat the gain the landmark gave its drawing rule (move_nearby only); measured: docs/ablations.md#move-cost
    beside_good_fraction: 0.0    # off: a cut near another rule's Good bound moves it; > 0: inserted beside it, this fraction of the range off; measured: docs/ablations.md#beside-good
  contexts:                    # contexts, CPTs and Good (devlearn/model/context.py)
    theta_sr: 0.6                # Good(CPT(r)) = {q : Pr(succeeds(r) | q) > theta_sr}; paper §3, eq. 1
    min_activations: 30          # a rule's activations before its context search; design §5
    min_gain: 0.05               # a context variable must raise the best reliability by this; design §5
    min_count: 20                # activations for a CPT cell to count; our choice (design §5 starts at 5: docs/interpretation.md)
    max_variables: 3             # context variables at most; design §5
    positions_only: false        # off: any sensor may be a context variable (paper §2); measured: docs/ablations.md#positions-only
    within_plan: false           # off: a rule whose plan works may take a context outside its plan's variables; measured: docs/ablations.md#keep-plans
  rules:                       # which contingencies become rules, their memory, which rules go
    memory: 200                  # real values of all variables kept for the last 200 activations; paper §2
    search_every: 20             # landmark and context search every 20 activations; design §5
    tau: 20                      # I_r = brel_t - brel_(t - tau) over tau activations; design §5, paper eq. 2
    predicted_reliability: 0.6   # "reliably predicted" = a rule for the event with this best reliability; design §5
    state_before_e1: false       # off: an activation records the row at which E1 is seen; measured: docs/ablations.md#state-before-e1
    drop_reliability: 0.3        # drop a rule whose best reliability is below this ...; design §5
    drop_after: 200              # ... after this many activations; design §5
    max_rules: 300               # rules at most, the top of the paper's 250-300; our choice (paper §6)
    max_new_rules: 10            # rules made per learning pass, strongest contingencies first; our choice
    replace_outpredicted: false  # off: at the cap any rule whose consequent another predicts may be replaced; measured: docs/ablations.md#replace-outpredicted
    reject_for: 0                # off (0): a dropped contingency never becomes a rule again; measured: docs/ablations.md#reject-for
    judge_since_reliable: false  # off: a rule is judged on all its activations (design §5); measured: docs/ablations.md#judge-and-shelve
rl:                            # the RL problem of each rule with |C| > 1 and Good non-empty (paper §3)
  lam: 0.9                     # lambda; paper §3
  gamma: 0.9                   # gamma (alpha = 1 / n(s, a) is not a knob); paper §3
  epsilon: 0.25                # epsilon-greedy; paper §3
  max_actions: 20              # an episode ends in Good or after this many primitive actions; paper §3
  learner: sarsa               # on-line Sarsa(lambda) (paper §3); model: docs/ablations.md#model-plans
  reward: good                 # 1 on entering Good (paper §3); e2 = the rule's outcome: docs/ablations.md#model-plans
  iterations: 30               # value-iteration sweeps after each learning pass (learner model); our choice (0.9^30 = 0.04)
  step_gamma: 0.98             # the model's discount per timestep (0.9 per 5-step window); our choice
  goal_prior_failures: 0.0     # phantom failures per (state, action) when acting for a goal (0: none); measured: docs/ablations.md#goal-prior-failures
  keep_reordered: false        # off: a context in another order poses a new problem; measured: docs/ablations.md#keep-reordered
  reach_unplanned: false       # off: where no action has value, the plan's choice (ties at random); measured: docs/ablations.md#reach-unplanned
  plan_variables: 0            # off (0): a plan's state is its context alone; measured: docs/ablations.md#plan-variables
  settle_steps: 0              # off (0): every timestep counts in the model; measured: docs/ablations.md#settle-steps
  inherit_splits: false        # off: a split cell's transitions are dropped; measured: docs/ablations.md#inherit-splits
  shelve_plans: false          # off: a plan given up for a new context is gone; measured: docs/ablations.md#judge-and-shelve
  keep_plan_variables: false   # off: a plan is posed again when its variables change; measured: docs/ablations.md#keep-plans
  actions: motors              # a plan's actions: the motors' values (paper 3); motions: its variables' directions, our choice; measured: docs/ladder.md
explore:                       # the activation loop (paper §4)
  babble_probability: 0.2      # a random motor babbling action with this probability; paper §4
  min_weight: 0.001            # w_r = max(epsilon, I_r P_r), epsilon = 0.001; paper §4
  babble_hold_min: 6           # a babbled command holds at least this many steps (longer than the window); our choice
  babble_hold_max: 12          # ... and at most this many; our choice
  backchain_depth: 3           # rules chained at most this deep back to a motor; our choice
  backchain_limit: 40          # steps a backchained command is held waiting for E1 (2 s); our choice
  follow_through: 5            # steps held after E1 so E2 can follow (the window); our choice
  reach_limit: 40              # steps to backchain into a one-variable Good set (2 s); our choice
  still_steps: 2               # an RL action ends once the context's real values stay still this many steps; our choice
  max_action_steps: 50         # ... or after this many steps (2.5 s); our choice
  competence_progress: false   # off: w_r = max(epsilon, I_r P_r) (paper §4); measured: docs/ablations.md#competence-progress
  competence_window: 10        # training attempts per window of the competence progress CP_r; our choice
  avoid_stuck: false           # off: a plan may retake, from the same state, an action that ended there (moved nothing or ran out its time); our choice; measured: docs/ladder.md, docs/ablations.md#avoid-stuck-tray
motor_map:                     # a motor map babbled before any rule, on a world whose motors turn joints (devlearn/model/motor_map.py)
  babble_steps: 0              # off (0): the motors are the world's own; N (or per world): the first N timesteps babble torques to learn the map, then the motors command the effector's motion; our choice; measured: docs/ladder.md#the-serial-arm-envserial_arm-rungs-0-and-2-on-tuning-seeds
  neighbours: 24               # babbled steps nearest a pose that its Jacobian is fitted to; our choice
  hand_damping: 70.0           # an effector command past the dead zone per unit of speed: the arm/block hand's; our choice
  workspace: true              # the effector moves no further out than where the block was seen in the stage; our choice; measured: docs/ladder.md
