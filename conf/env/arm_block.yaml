# The arm/block world (design §3). Sizes, reach, motor range and the dead zone live
# in devlearn/world/arm_block.xml, the one source of truth for physics.
world: arm_block           # the declared world (devlearn/world/declaration.py): the hand on its 2-DOF arm, paper §5
control_timestep: 0.05     # paper §5 / design §3: 340,000 steps ~ 4.7 h; 10 physics substeps of 5 ms
placement_margin: 1.0      # our choice: "within reach" = block centre in the hand's reach box shrunk by this
start_gap: 1.0             # our choice: hand and block start at least this far apart (edge to edge)
block_resets: false        # paper §5: reset the block when it falls, leaves reach or idles (training only)
out_of_reach_margin: 2.0   # our choice: block centre this far past the hand's reach box = the hand cannot touch it
out_of_reach_at_rest: true # our choice: ... and at rest on the tray, so a push can carry a block off it (paper §5)
fallen_steps: 10           # our choice: a fallen block is put back after 10 steps out of view, more than the abstraction's 5-step window
idle_steps: 1200           # our choice: "not moved for an extended time" = 60 s of experience
idle_motion: 0.001         # our choice: block displacement per step that counts as moving
