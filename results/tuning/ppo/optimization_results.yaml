name: optuna
best_params:
  agent.lr: 0.0005600330687129833
  agent.entropy_coeff: 0.02544785718952284
  agent.timesteps_per_batch: 2000
  agent.action_hold: 10
  agent.motors: continuous
best_value: 0.011666666666666667
