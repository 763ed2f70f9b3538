# Hand-written controller from the geometry (baselines/scripted.py): proves the tasks solvable.
defaults:
  - scripted_schema   # the knobs' types (devlearn/schema.py): a wrong key or type fails at once
  - _self_

name: scripted
stand_off: 0.5    # our choice: how far behind the block's face the hand lines up
line_up: 0.3      # our choice: |offset across| below this counts as level with the block
clearance: 0.7    # our choice: sideways gap kept while going round the block
gain: 700.0       # our choice: force per unit of position error, beyond the dead zone
tolerance: 0.05   # our choice: position error treated as reached
joint_gain: 10000.0 # our choice: on a serial arm, torque per radian of joint error beyond the dead zone (its joints are damped 1000, the arm/block hand 70)
