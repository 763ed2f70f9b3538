# The autonomous learner as the 2008 paper runs it (paper sections 2-4): the learned abstraction
# (devlearn/model) and the agent that acts on it (devlearn/control: backchaining, its own RL
# problems, exploration). Every knob is documented here, at the paper's value (or ours where
# the paper is silent); `agent=autonomous`, the default, is this file with the switches that
# issue 15 measured better turned on (conf/agent/autonomous.yaml names them).
defaults:
  - autonomous_2008_schema   # the knobs' types (devlearn/schema.py): a wrong key or type fails at once
  - _self_

name: autonomous_2008
abstraction:                   # the learned abstraction (devlearn/model), one section per concern
  stream:                      # how the stream is read: qualitative values, events, the contingency window
    window: 5                    # paper 2: E2 "within a short time period (currently 0.25 seconds)": 5 steps of 0.05 s
    chunk: 500                   # our choice: statistics are updated, and a learning pass run, every 500 timesteps (25 s of experience; 2x faster than 100, same knowledge kinds)
    tolerance_fraction: 0.001    # design §5: "at a landmark" within 1e-3 of the variable's range
    direction_dead_band: 0.01    # our choice: |change| <= 0.01 per step reads as 0 (above the 0.006 joint-limit rebound)
    break_at_resets: false       # our choice: true = a block reset in training (paper 5) breaks the stream, so no event, activation or RL transition spans the jump; false = the jump is perceived as motion
    replay: 0                    # our choice (rl.learner model): rows of the stream kept (real values); a newly posed RL problem's transition model is counted from them at once, read with the landmarks of the day (0: a new problem starts from no experience)
  contingencies:               # when E1 => E2 is a contingency
    min_occurrences: 25          # design §5: a contingency needs >= 25 occurrences of E1
    min_cooccurrences: 5         # our choice: and >= 5 times E2 followed E1
    margin: 0.05                 # design §5: Pr(E2 soon | E1) must exceed Pr(E2 soon) by 0.05
    min_z: 3.0                   # our choice: ... and by 3 binomial standard errors ("clearly above base rate")
    identity_threshold: 0.9      # our choice: pairs that co-occur in the same step >= 90% of the time both ways are one change read twice, no rule
  landmarks:                   # new landmarks from the rules' activations (Fayyad-Irani)
    min_activations: 100         # our choice: from 30 samples the cut on ux landed at 370
    min_gain: 0.05               # our choice: a landmark must raise the best reliability of the rule's CPT over its variable by 0.05
    separation_fraction: 0.02    # our choice: no new landmark within 2% of the range of an existing one
    max_per_variable: 16         # our choice: landmarks per variable (bounds every table)
    direction_landmarks: false   # our choice: direction-of-change variables keep their one landmark, 0 (true: speed thresholds, which multiplied the motor landmarks to 15-16 and the RL action spaces to 300+)
    relation_zero: false         # our choice: true = cx, cy start with the landmark 0 (the block's centre: which side the hand is on), as motors and directions start with theirs
    gain_in_context: false       # our choice (issue 15): true = a proposed landmark that does not raise the best reliability of a CPT over its variable alone by min_gain may pass by raising it within the rule's context (the CPT over the context's other variables and this one); false = the variable alone (our reading of paper 2's "more predictable")
    move_nearby: false           # our choice (issue 15): true = a sensor cut that passes the MDL and gain tests but lies within separation_fraction of a landmark another rule drew moves that landmark to it (within its interval: every code keeps its place, no table is remapped), when the cut raises this rule's best cell by min_gain and by more than the landmark gained the rule that drew or last moved it; false = such a cut is refused (a boundary already drawn)
    move_margin: 0.0             # our choice (issue 15; move_nearby only): a move's gain must beat its cost (move_cost) by this much (0: by anything), so two rules' cuts do not trade one landmark back and forth
    move_cost: strength          # our choice (issue 15, session 14; move_nearby only): strength = a move must gain this rule more than the landmark gained the rule that drew or last moved it, back then (that rule may be gone, or no longer use it); rules = more than it costs the other rules whose contexts hold the variable now (the sum of the falls of their best reliabilities over their contexts' cells)
  contexts:                    # contexts, CPTs and Good (devlearn/model/context.py)
    theta_sr: 0.6                # paper 3, eq. 1: Good(CPT(r)) = {q : Pr(succeeds(r) | q) > theta_sr}
    min_activations: 30          # design §5: context search after >= 30 activations
    min_gain: 0.05               # design §5: add a context variable if it raises best reliability by >= 0.05
    min_count: 20                # our choice (design §5 starts at 5): a CPT cell counts with >= 20 activations, a tenth of the 200 kept; with 5, lucky pockets made contexts of absolute positions (docs/interpretation.md)
    max_variables: 3             # design §5: at most 3 context variables
    score: best_cell             # paper 2: a variable joins the context if it raises the best cell's reliability; entropy = if it removes >= min_information bits of H(succeeds | C) over all cells (cells under min_count pooled): a context good in every cell, not in one
    min_information: 0.05        # our choice: bits a variable must remove from H(succeeds | C) (score: entropy), as min_gain is for best_cell
    positions_only: false        # our choice: true = context variables are magnitudes and booleans only, never a direction of change (the plan's held command sets the motion; a context "while the hand moves left" says when E2 follows, not where to go); false = any sensor (paper 2)
  rules:                       # which contingencies become rules, their memory, which rules go
    memory: 200                  # paper 2: real values of all variables for the last 200 activations
    search_every: 20             # design §5: landmark (and context) search every 20 activations, over the last 200
    tau: 20                      # design §5: I_r = brel_t - brel_{t - tau} over tau = 20 activations (paper eq. 2)
    antecedent_gate: true        # paper 4 / design §5: E1 must be a motor event or reliably predicted (false: any E1, a diagnostic)
    chain_gate: false            # our choice (issue 15, mechanism 4): true = a rule's reliable prediction makes its E2 reachable only if its own E1 is reachable, grown from the motors to a fixed point (a chain of rules brings E1 about); false = any rule's (paper 4)
    predicted_reliability: 0.6   # design §5: E1 "reliably predicted" = a rule for it with best reliability >= theta_sr
    move_by_direction: true      # our choice: an event on a magnitude variable (d -> 0) counts as reachable, and is backchained, by moving the variable: through its direction variable (d'), when both signs of that are reliably predicted
    interval_consequents: true   # our choice: E2 may be a magnitude variable entering an interval (false: only reaching a landmark, e.g. d -> 0); false bounds rules (152 at 100k) but starves the chain to contact
    state_before_e1: false         # our choice (paper silent): true = an activation (and so the CPT, Good and landmarks) records the state E1 was brought about from: the row before a sensor event (d -> 0: the hand not yet touching), a motor event's own row; false = the row at which E1 is seen
    state_from_command: false      # our choice (paper silent): true = an activation records the state the command that brought E1 about was issued on (the last row, at or before the one E1 followed, where a motor changed; a motor event's own row): where the approach began, so Good says where to start it from, not where the hand touched; overrides state_before_e1
    drop_reliability: 0.3        # design §5: drop a rule whose best reliability is < 0.3 ...
    drop_after: 200              # design §5: ... after >= 200 activations
    max_rules: 300               # our choice: a hard cap at the top of the paper's range (paper 6: 250-300 rules per run)
    max_new_rules: 10            # our choice: rules made per learning pass, strongest contingencies first
    replace_redundant: true      # our choice: with max_rules reached, a contingency for an event no rule predicts reliably replaces the least reliable judged rule of an event others predict too
    replace_outpredicted: false  # our choice: true = ... only a rule whose consequent another rule predicts at least as reliably (outpredicted) may be replaced; false = any rule whose consequent another rule predicts (the contact rules, less reliable than the motor rules, were replaced at their best: rung 2 seed 101, 144,000 steps)
    reject_for: 0                # our choice: timesteps after which a dropped contingency may be made a rule again, judged with the landmarks of the day (0: never; rung 2 seed 100's push right, dropped at 0.12 before cx had a landmark near -2, never came back)
    judge_since_reliable: false  # our choice (issue 15, session 13): true = a rule is judged (dropped below drop_reliability, or replaced) on drop_after activations since it last stood reliable (best >= predicted_reliability), not on all it ever had; false = design §5 (seed 105: the push forward's one good cell, 17 of 22, thinned below min_count 20 as its memory rolled on, its best fell to the known cells' 0.02 and by 300k it was dropped, forward 30 of 32 -> 0)
rl:                            # the RL problem of each rule with |C| > 1 and Good non-empty (paper 3)
  lam: 0.9                     # paper 3: lambda = 0.9
  gamma: 0.9                   # paper 3: gamma = 0.9 (alpha = 1 / n(s, a), paper 3, is not a knob)
  epsilon: 0.25                # paper 3: epsilon-greedy with epsilon = 0.25
  max_actions: 20              # paper 3: an episode ends in Good or after 20 primitive actions
  learner: sarsa               # paper 3: on-line Sarsa(lambda); model = options learned from all experience: a transition model from every timestep, planned by value iteration (QLAP's direction, docs/interpretation.md)
  reward: good                 # model: good = 1 on entering Good(CPT(r)) (paper 3); e2 = the rule's outcome (an E1 ends the plan, 1 if E2 followed)
  iterations: 30               # our choice: value-iteration sweeps after each learning pass (gamma 0.9: 0.9^30 = 0.04)
  step_gamma: 0.98             # our choice: model's discount per timestep (0.9 per 5 steps, the contingency window): a plan prefers the quicker way, long ones keep their value
  prior_stays: 0.0             # our choice: model's phantom timesteps each (state, action) stayed put before any data (0: the counts alone)
  prior_failures: 0.0          # our choice (issue 15): model's phantom transitions of each (state, action) that ended the plan with nothing, before any data: Q shrinks toward 0 by n / (n + prior_failures), so the plan does not take the one lucky transition seen once (0: the counts alone)
  goal_prior_failures: 0.0     # our choice (issue 15): the same prior in the plans the agent acts on greedily for a goal (evaluation) only; exploration keeps prior_failures, so it still tries the way a lucky transition suggests
  keep_reordered: false        # our choice (issue 15): true = a rule whose plan's variables come back as the same set in another order ({cy} widened to (cy, cx), then {cx} widened to (cx, cy)) keeps its problem, model and Q, its axes reordered; false = a new context poses a new problem from nothing (the paper is silent)
  pose_without_good: false     # our choice (issue 15; learner model, reward e2 only): true = a rule with a context gets its RL problem as soon as its plan has two variables, its Good set empty or not (a plan aimed at E2 needs no Good cell: its target is the outcome, and its model counts from then on); false = paper 3: a problem only for a rule whose Good set has a cell
  reach_unplanned: false       # our choice: true = in a state where no action has value (the plan knows no way on from there), backchain the context variable farthest from the nearest Good cell toward it, as a one-variable context is reached (paper 3); false = the plan's choice (all ties: at random)
  plan_variables: 0            # our choice (learner model, reward e2): a plan's state has at least this many variables: a context of fewer is widened by the variables most used in the contexts of the rules with the same E1 (0: the context alone; paper 3 poses no RL problem for |C| = 1)
  settle_steps: 0              # our choice (learner model): a timestep counts in the transition model only once its command's qualitative action has been held this many steps (1: not the step after a switch, when the hand still carries the last command's motion and a rest seems to lead between cells); 0 = every timestep
  restore_splits: false        # our choice (learner model, stream.replay > 0): true = when a landmark splits a plan's cells, the transitions the split dropped are counted again from the kept stream at the new landmarks; false = they are lost (the plan forgets each cell a landmark cuts: late landmarks fragment it)
  inherit_splits: false        # our choice (issue 15, session 13; learner model): true = when a landmark splits a plan's cell, its three new cells take the split cell's transitions (a split action's to each new action; a split state's to each new state, a way into it to the new cell on the side it came from), as Sarsa copies Q's split row; false = they are dropped (a motor landmark at uy = 396 cut the push forward's action at 198k and seed 102's forward goal fell from 30 of 30 to 0)
  shelve_plans: false          # our choice (issue 15, session 13): true = the RL problem a rule gives up for a new context is kept on a shelf, the last one per rule, remapped with every landmark and counting nothing meanwhile, and taken back when the rule's plan returns to the same variables; false = given up for good (contexts chosen on 200 activations flip and come back: seed 101's push left {cx, cy} -> {by, cy} at 260k -> {cx, cy} at 320k, its plan started from nothing on each return)
  command: uniform             # a plan action's motor value: uniform = a random real value inside its qualitative value (paper 3: "the motor takes a random real value inside it"); centre = our choice (issue 15, mechanism 6): that value's centre, always (so an action that straddles the dead zone, uy in (-313.8, 0), does one thing, and the plan's own steps count what it does, not a rare draw beyond 300)
  actions: all                 # the plan's actions: all = Q(ux) x Q(uy) (paper 3); intervals = our choice (issue 15, mechanism 6): only those whose motor values are open intervals, never a landmark's own value (a command within 1e-3 of the range of one point, which babbling hardly ever issues: 169 actions at 6 landmarks a motor, 49 without them)
explore:                       # the activation loop (paper 4)
  babble_probability: 0.2      # paper 4: a random motor babbling action with probability 0.2
  min_weight: 0.001            # paper 4: w_r = max(epsilon, I_r P_r), epsilon = 0.001
  babble_hold_min: 6           # our choice: a babbled command holds 6-12 steps, longer than the
  babble_hold_max: 12          #   5-step window, so activations record the command that acted throughout
  backchain_depth: 3           # our choice: rules chained at most 3 deep back to a motor
  backchain_limit: 40          # our choice: steps a backchained command is held waiting for E1 (2 s)
  follow_through: 5            # our choice: steps held after E1 happens so E2 can follow (the 5-step window)
  reach_limit: 40              # our choice: steps to backchain into a one-variable Good set (2 s)
  still_steps: 2               # our choice: an RL action ends once the context's real values have not changed for 2 steps
  max_action_steps: 50         # our choice: ... or after 50 steps (2.5 s) however they change
  competence_progress: false   # our choice (issue 15, mechanism 5): true = w_r = max(epsilon, I_r P_r + CP_r), CP_r = |success of the rule's last competence_window training attempts - of the ones before| (did E2 follow the E1 the controller set out to bring about?): a rule is practised while its competence changes, as its reliability's change I_r drives the paper's; false = the paper's w_r
  competence_window: 10        # our choice: attempts per window of CP_r (the paper's tau is 20 activations; attempts are rarer)
  goal_best_cell: false        # our choice (issue 15): true = acting for a goal (evaluation), a rule whose Good set is empty (no cell above theta_sr) aims at its best known cell instead, reached by backchaining as a one-variable Good is; exploring, Good is paper 3's eq. 1 alone, so training is the same either way. false = such a rule fires E1 where the hand stands
