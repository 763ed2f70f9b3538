name: optuna
best_params:
  agent.tile_widths.cx: 4.0
  agent.tile_widths.cy: 4.0
best_value: 0.7400000000000001
