# The serial arm world (devlearn/world/serial_arm.xml, docs/extending.md): a two-link arm beside
# the tray pushes the same block; every other knob as the arm/block world's (conf/env/arm_block.yaml).
defaults:
  - arm_block
  - _self_

world: serial_arm  # the declared world: two hinges with torque motors, the paper's next step (section 6)
