<!-- A rigid horizontal plate for drop tests: the simplest feedsim device.
     Parameters and their sources: README.md beside this file. -->
<mujoco model="testbed">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.001" integrator="implicitfast" cone="elliptic" impratio="1"/>

  <default>
    <default class="testbed">
      <geom friction="0.5 0.005 0.0001" solref="0.004 1" solimp="0.95 0.99 0.001"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2"/>
      </default>
      <default class="collision">
        <geom group="3"/>
      </default>
    </default>
    <!-- Parts added by feedsim.sim.scene use these classes. -->
    <default class="part">
      <geom friction="0.5 0.005 0.0001" solref="0.004 1" solimp="0.95 0.99 0.001" condim="4"/>
      <default class="part_collision">
        <geom group="3" rgba="0.85 0.45 0.15 1"/>
      </default>
      <default class="part_visual">
        <geom contype="0" conaffinity="0" group="2" rgba="0.85 0.45 0.15 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="plate" childclass="testbed">
      <geom name="plate_collision" class="collision" type="box" size="0.25 0.25 0.01" pos="0 0 -0.01"/>
      <geom name="plate_visual" class="visual" type="box" size="0.25 0.25 0.01" pos="0 0 -0.01" rgba="0.55 0.6 0.65 1"/>
      <site name="plate_top" pos="0 0 0" size="0.002"/>
    </body>
  </worldbody>
</mujoco>
