<!-- The arm/block world of Mugan & Kuipers (paper Fig. 4, DESIGN.md section 3).

A hand on a 2-DOF orthogonal arm (two slide joints) pushes a block on a tray.
Hand and block are squares of side 2.0 in the plane. The hand's joints carry dry
friction (frictionloss) of 300, so a motor force below 300 does not move it; joint
damping sets its terminal speed, (|u| - 300) / damping, so more force moves it
faster. The block slides on the tray (frictionless contact, damped joints) and falls
off past an edge. The tray (half-width 12) is larger than the hand's reach (+-10).
All contacts are normal-only (condim 1): pushes act along the touching face's normal.
-->
<mujoco model="arm_block">
  <compiler angle="radian"/>
  <!-- 10 substeps of 5 ms make the 0.05 s control timestep (DESIGN section 3). The noslip
       solver makes the joints' dry friction exact: without it a force of 299 creeps.  -->
  <option timestep="0.005" gravity="0 0 -9.81" integrator="implicitfast" noslip_iterations="10"/>

  <default>
    <geom condim="1" solref="0.005 1"/>
  </default>

  <worldbody>
    <light pos="0 0 40" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="40 40 0.1" pos="0 0 -10" contype="1" conaffinity="1" rgba=".2 .2 .2 1"/>
    <!-- Tray: top surface at z = 0, half-width 12 in x and y. -->
    <geom name="tray" type="box" size="12 12 0.5" pos="0 0 -0.5" contype="1" conaffinity="1" rgba=".6 .5 .4 1"/>
    <!-- The torso sits at -y (toward the agent); drawn only, it touches nothing. -->
    <geom name="torso" type="box" size="4 1.5 3" pos="0 -16 1" contype="0" conaffinity="0" rgba=".3 .3 .6 1"/>

    <!-- Hand: floats at the block's height; collides with the block only (bit 2). -->
    <body name="hand" pos="0 0 0.5">
      <joint name="hand_x" type="slide" axis="1 0 0" limited="true" range="-10 10"
             damping="70" frictionloss="300" armature="0" solreflimit="0.01 1"/>
      <joint name="hand_y" type="slide" axis="0 1 0" limited="true" range="-10 10"
             damping="70" frictionloss="300" armature="0" solreflimit="0.01 1"/>
      <geom name="hand" type="box" size="1 1 0.5" mass="1" contype="2" conaffinity="2" rgba=".9 .7 .6 1"/>
    </body>

    <!-- Block: slides in x and y (damping stands in for sliding friction), falls in z. -->
    <body name="block" pos="0 0 0.5">
      <joint name="block_x" type="slide" axis="1 0 0" damping="3" frictionloss="1"/>
      <joint name="block_y" type="slide" axis="0 1 0" damping="3" frictionloss="1"/>
      <joint name="block_z" type="slide" axis="0 0 1"/>
      <geom name="block" type="box" size="1 1 0.5" mass="1" contype="3" conaffinity="3" rgba=".2 .6 .9 1"/>
    </body>
  </worldbody>

  <actuator>
    <!-- Force motors ux, uy in [-1000, 1000] (DESIGN section 3). -->
    <motor name="ux" joint="hand_x" ctrllimited="true" ctrlrange="-1000 1000"/>
    <motor name="uy" joint="hand_y" ctrllimited="true" ctrlrange="-1000 1000"/>
  </actuator>
</mujoco>
