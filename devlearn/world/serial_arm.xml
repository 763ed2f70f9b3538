<!-- The serial arm: the paper's named next step (section 6), variables whose behaviour
depends on other variables.

A planar two-link arm on a base beside the tray (at the torso, 4 units in front of the tray's
near edge) pushes the arm/block world's block on the same tray with a square hand at its end,
held level in every pose as a parallelogram linkage holds a SCARA's or a drafting machine's
tool: a wrist hinge whose angle a tendon equality keeps at -(shoulder + elbow), so the hand
meets a face of the block flat, as the arm/block world's hand does.
Two hinge joints, shoulder and elbow, are driven by torque motors in [-1000, 1000]; each
joint carries dry friction (frictionloss) of 300, so a torque below 300 moves nothing (the
dead zone, as the arm/block world's motors have), and damping 1000, so a joint's terminal
speed is (|tau| - 300) / 1000 rad/s and the hand's speed grows with its distance from the
joint that turns. The links and hand are light (0.01, 0.01, 0.02), so the damping, not their
inertia, sets a joint's speed within a control step, as it sets the arm/block hand's. The same torque moves the hand in another direction, and at another speed,
in every pose: the hand's motion depends on both joint angles.

Links of 14 and 14 with the elbow bending one way (0.1 to 2.9 rad) push from behind, for each
of the three goals, every block centre in the arm/block world's placement box ([-9, 9]^2) and
93% of those on the tray ([-11, 11]^2) for all three (`python -m benchmarks.serial_arm_reach`). The links float above the
block and touch nothing; the hand (a square of side 2, the arm/block hand's) touches the block only.
-->
<mujoco model="serial_arm">
  <compiler angle="radian"/>
  <option timestep="0.005" gravity="0 0 -9.81" integrator="implicitfast" noslip_iterations="10"/>

  <default>
    <geom condim="1" solref="0.005 1"/>
  </default>

  <worldbody>
    <light pos="0 0 40" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="40 40 0.1" pos="0 0 -10" contype="1" conaffinity="1" rgba=".2 .2 .2 1"/>
    <!-- Tray: top surface at z = 0, half-width 12 in x and y (the arm/block world's). -->
    <geom name="tray" type="box" size="12 12 0.5" pos="0 0 -0.5" contype="1" conaffinity="1" rgba=".6 .5 .4 1"/>
    <geom name="torso" type="box" size="4 1.5 3" pos="0 -17.5 1" contype="0" conaffinity="0" rgba=".3 .3 .6 1"/>

    <!-- The shoulder at (0, -16): angle 0 points the upper arm along +x, pi/2 at the tray. -->
    <body name="upper_arm" pos="0 -16 0.5">
      <joint name="shoulder" type="hinge" axis="0 0 1" limited="true" range="-1.0 2.2"
             damping="1000" frictionloss="300" armature="0" solreflimit="0.01 1"/>
      <geom name="upper_arm" type="capsule" fromto="0 0 1 14 0 1" size="0.3" mass="0.01" contype="0" conaffinity="0" rgba=".5 .5 .7 1"/>
      <body name="forearm" pos="14 0 0">
        <joint name="elbow" type="hinge" axis="0 0 1" limited="true" range="0.1 2.9"
               damping="1000" frictionloss="300" armature="0" solreflimit="0.01 1"/>
        <geom name="forearm" type="capsule" fromto="0 0 1 14 0 1" size="0.3" mass="0.01" contype="0" conaffinity="0" rgba=".5 .5 .7 1"/>
        <!-- Hand: a square at the block's height, held level (the tendon "level" below);
             collides with the block only (bit 2). -->
        <body name="hand" pos="14 0 0">
          <joint name="wrist" type="hinge" axis="0 0 1" damping="1" armature="0.001"/>
          <geom name="hand" type="box" size="1 1 0.5" mass="0.02" contype="2" conaffinity="2" rgba=".9 .7 .6 1"/>
          <site name="hand" pos="0 0 0" size="0.1"/>
        </body>
      </body>
    </body>

    <!-- Block: the arm/block world's, sliding in x and y, falling in z. -->
    <body name="block" pos="0 0 0.5">
      <joint name="block_x" type="slide" axis="1 0 0" damping="3" frictionloss="1"/>
      <joint name="block_y" type="slide" axis="0 1 0" damping="3" frictionloss="1"/>
      <joint name="block_z" type="slide" axis="0 0 1"/>
      <geom name="block" type="box" size="1 1 0.5" mass="1" contype="3" conaffinity="3" rgba=".2 .6 .9 1"/>
    </body>
  </worldbody>

  <actuator>
    <motor name="tau1" joint="shoulder" ctrllimited="true" ctrlrange="-1000 1000"/>
    <motor name="tau2" joint="elbow" ctrllimited="true" ctrlrange="-1000 1000"/>
  </actuator>

  <!-- The wrist turns back what the shoulder and elbow turn: the hand's angle in the plane,
       shoulder + elbow + wrist, is held at 0. -->
  <tendon>
    <fixed name="level">
      <joint joint="shoulder" coef="1"/>
      <joint joint="elbow" coef="1"/>
      <joint joint="wrist" coef="1"/>
    </fixed>
  </tendon>
  <equality>
    <tendon name="level" tendon1="level" polycoef="0 0 0 0 0" solref="0.005 1"/>
  </equality>
</mujoco>
