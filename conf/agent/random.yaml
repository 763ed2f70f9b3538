# The floor: uniform random motor forces (baselines/scripted.py: RandomMotors).
name: random
hold: 10          # our choice: hold each draw 10 steps (0.5 s), the tile coder's action period (paper 5.1)
