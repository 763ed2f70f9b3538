# The autonomous learner (paper sections 2-4; devlearn/model, devlearn/control). Part 1, the
# learned abstraction, is in; the agent that acts on it (backchaining, generated RL problems,
# exploration) is issue 5, so `agent=autonomous` cannot train yet.
name: autonomous
abstraction:
  window: 5                    # paper 2: E2 "within a short time period (currently 0.25 seconds)": 5 steps of 0.05 s
  memory: 200                  # paper 2: real values of all variables for the last 200 activations
  theta_sr: 0.6                # paper 3, eq. 1: Good(CPT(r)) = {q : Pr(succeeds(r) | q) > theta_sr}
  min_occurrences: 25          # DESIGN 5: a contingency needs >= 25 occurrences of E1
  min_cooccurrences: 5         # our choice: and >= 5 times E2 followed E1
  margin: 0.05                 # DESIGN 5: Pr(E2 soon | E1) must exceed Pr(E2 soon) by 0.05
  min_z: 3.0                   # our choice: ... and by 3 binomial standard errors ("clearly above base rate")
  interval_consequents: true   # our choice: E2 may be a magnitude variable entering an interval (false: only reaching a landmark, e.g. d -> 0); false bounds rules (152 at 100k) but starves the chain to contact
  identity_threshold: 0.9      # our choice: pairs that co-occur in the same step >= 90% of the time both ways are one change read twice, no rule
  predicted_reliability: 0.6   # DESIGN 5: E1 "reliably predicted" = a rule for it with best reliability >= theta_sr
  context_min_activations: 30  # DESIGN 5: context search after >= 30 activations
  context_min_gain: 0.05       # DESIGN 5: add a context variable if it raises best reliability by >= 0.05
  context_min_count: 5         # DESIGN 5: a context cell counts with >= 5 activations
  max_context: 3               # DESIGN 5: at most 3 context variables
  search_every: 20             # DESIGN 5: landmark (and context) search every 20 activations, over the last 200
  landmark_min_gain: 0.05      # our choice: a landmark must raise the best reliability of the rule's CPT over its variable by 0.05
  landmark_min_activations: 100  # our choice: from 30 samples the cut on ux landed at 370
  drop_reliability: 0.3        # DESIGN 5: drop a rule whose best reliability is < 0.3 ...
  drop_after: 200              # DESIGN 5: ... after >= 200 activations
  max_rules: 400               # our choice: a hard cap (paper 6 reports 250-300 rules per run)
  max_new_rules: 10            # our choice: rules made per learning pass, strongest contingencies first
  max_landmarks: 16            # our choice: landmarks per variable (bounds every table)
  tolerance_fraction: 0.001    # DESIGN 5: "at a landmark" within 1e-3 of the variable's range
  direction_dead_band: 0.01    # our choice: |change| <= 0.01 per step reads as 0 (above the 0.006 joint-limit rebound)
  landmark_separation_fraction: 0.02  # our choice: no new landmark within 2% of the range of an existing one
  chunk: 100                   # our choice: statistics are updated 100 timesteps at a time (tensor ops per chunk)
babbling:                      # our choice: each motor holds a uniform random command for 6-12 steps,
  hold_min: 6                  # longer than the 5-step window, so activations record the command
  hold_max: 12                 # that acted through the whole window
