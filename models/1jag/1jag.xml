<!-- 1JAG: a one-joint planar arm that throws and catches a planar part (Lynch, Northrop, Pan).
     The plane of motion is world x-z: x along the horizontal arm from the pivot, z opposite the
     (tilted-table) gravity of -2.2 m/s^2.  Angles CCW in that plane are rotations about -y.
     Parameters and their sources: README.md beside this file.  The part (a prism) is added by
     feedsim/throw/plant.py; its contacts with the arm are set by feedsim/contact/throw.py. -->
<mujoco model="1jag">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.0005" gravity="0 0 -2.2" integrator="implicitfast" cone="elliptic"/>

  <default>
    <default class="1jag">
      <joint damping="0" armature="0"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2"/>
      </default>
      <default class="collision">
        <geom group="3"/>
      </default>
      <!-- the catch surface: a thin high-friction, highly damping foam on the arm's top (the values of
           feedsim/contact/throw.py STICKING_CATCH, which the plant applies) -->
      <default class="catch">
        <geom group="3" friction="1.0 0.005 0.0001" condim="3" solref="0.001 3" solimp="0.95 0.99 0.0005 0.5 2"
          priority="1"/>
      </default>
    </default>
    <!-- Parts added by feedsim.throw.plant use these classes. -->
    <default class="part">
      <joint damping="0" armature="0"/>
      <default class="part_collision">
        <geom group="3" friction="1.0 0.005 0.0001" condim="3" rgba="0.85 0.45 0.15 1"/>
      </default>
      <default class="part_visual">
        <geom contype="0" conaffinity="0" group="2" rgba="0.85 0.45 0.15 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="pivot_mount" childclass="1jag">
      <geom name="pivot_visual" class="visual" type="cylinder" size="0.012 0.03" quat="0.7071068 0.7071068 0 0"
        rgba="0.3 0.3 0.35 1"/>
      <body name="arm">
        <joint name="arm_hinge" type="hinge" axis="0 -1 0" range="-0.6 0.6"/>
        <inertial pos="0.45 0 -0.0125" mass="0.3" diaginertia="0.0002 0.02 0.02"/>
        <!-- top surface of the catch foam at z = h = -0.0025 m when the arm is horizontal -->
        <geom name="arm_beam_visual" class="visual" type="box" size="0.45 0.03 0.01" pos="0.45 0 -0.035"
          rgba="0.55 0.6 0.65 1"/>
        <geom name="catch_surface" class="catch" type="box" size="0.45 0.03 0.0125" pos="0.45 0 -0.015"
          rgba="0.25 0.25 0.3 1"/>
        <site name="arm_surface" pos="0 0 -0.0025" size="0.002" group="4"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- a stiff position servo on the arm (feedforward in feedsim/throw/plant.py) -->
    <position name="arm_servo" class="1jag" joint="arm_hinge" kp="4000" kv="36" ctrlrange="-0.6 0.6"
      forcerange="-400 400"/>
  </actuator>

  <sensor>
    <jointpos name="arm_angle" joint="arm_hinge"/>
    <jointvel name="arm_rate" joint="arm_hinge"/>
  </sensor>

  <keyframe>
    <key name="home" qpos="0" ctrl="0"/>
  </keyframe>
</mujoco>
