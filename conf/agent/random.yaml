# The floor: uniform random motor forces (baselines/scripted.py: RandomMotors).
defaults:
  - random_schema   # the knobs' types (devlearn/schema.py): a wrong key or type fails at once
  - _self_

name: random
hold: 10          # our choice: hold each draw 10 steps (0.5 s), the tile coder's action period (paper §5.1)
