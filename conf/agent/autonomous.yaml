# The autonomous learner, the best configuration measured (issue 15): the paper's mechanisms
# (agent=autonomous_2008, which documents every knob) with the switches below, each measured on
# the tuning seeds (100-104) and written up in docs/interpretation.md. On those seeds the 2008
# configuration ends at 0.01 / 0.01 (hard / uniform, seeds 100-101), the ladder's best row at
# 0.21 / 0.39, that row + competence progress at 0.46 / 0.52, + the goal's prior at 0.61 / 0.64,
# + plans kept when reordered at 0.68 / 0.71 (seeds 100-104; 0.57 / 0.64 over seeds 100-109,
# session 11), + landmarks moved to a nearby cut (session 12) at 0.61 / 0.73 over seeds
# 100-109, + split cells inherited (session 13) at 0.66 / 0.74, + rules judged
# since they were reliable + plans shelved (session 13) at 0.74 / 0.81, and this one (+ moves
# judged by the rules using the landmark now, session 14) at the figures in benchmarks/README.md,
# which has the ladder; the README has the ablation.
defaults:
  - autonomous_2008
  - _self_

name: autonomous
abstraction:
  stream:
    break_at_resets: true        # measured (issue 15, K): a block reset breaks the stream, so no model transition spans the jump
  landmarks:
    move_nearby: true            # measured (issue 15, session 12): a cut within the separation of another rule's landmark moves it (a contact rule's face cut at cx = -2.0 next to another rule's -2.17)
    move_cost: rules             # measured (issue 15, session 14): a move is judged by what it costs the rules whose contexts hold the variable now, not by what the landmark gained its rule back then (a contact rule's face cut at cx = -2.07 could not move a landmark at -2.55 that no rule used)
  contexts:
    positions_only: true         # measured (issue 15, O): contexts of positions, never a direction of change
  rules:
    state_before_e1: true        # measured (issue 15, B): an activation records the state E1 was brought about from
    replace_outpredicted: true   # measured (issue 15): a full rule set gives up only an outpredicted rule
    reject_for: 50000            # measured (issue 15): a dropped contingency may be made a rule again after 50,000 timesteps
    judge_since_reliable: true   # measured (issue 15, session 13, with the two below): a rule is judged on 200 activations since it last stood reliable (a contact rule's one good cell of ~20 kept activations thinned to 19 and the rule was dropped at once)
explore:
  competence_progress: true      # measured (issue 15, mechanism 5): w_r = max(epsilon, I_r P_r + CP_r), practice while a rule's own success changes
rl:
  learner: model                 # measured (issue 15, M): options learned from all experience (a transition model, planned)
  reward: e2                     # measured (issue 15, M): the plan is aimed at the rule's outcome, E2
  reach_unplanned: true          # measured (issue 15, R): where the plan knows no way on, backchain toward Good
  plan_variables: 2              # measured (issue 15, V): a one-variable context gets a two-variable plan
  settle_steps: 1                # measured (issue 15): the step after a command switch is not counted in the model
  keep_reordered: true           # measured (issue 15): a plan over the same variables in another order keeps its model
  inherit_splits: true           # measured (issue 15, session 13): a landmark's new cells take the transitions of the plan cell it split (a motor landmark at uy = 396 cut the push forward's action: forward 30 of 30 -> 0)
  shelve_plans: true             # measured (issue 15, session 13, with inherit_splits and judge_since_reliable): a plan given up for a new context is taken back when the context returns
  goal_prior_failures: 1.0       # measured (issue 15, mechanism 7): acting for a goal, each (state, action) counts one phantom failure, so the plan takes a tried way over one lucky transition
