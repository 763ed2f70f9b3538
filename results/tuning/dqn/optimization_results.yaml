name: optuna
best_params:
  agent.lr: 0.0005600330687129833
  agent.eps_timesteps: 50000
  agent.batch_size: 256
  agent.action_hold: 5
best_value: 0.9316666666666666
