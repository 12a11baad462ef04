<!--
  Vibratory bowl: a bowl (bottom disc with a 6-degree cone and a 30-degree centre cone, cylindrical wall,
  one-turn helical track along the wall as a solid ramp, then a shelf, with a V-trap cut against a
  straight wall insert) on a torsional hinge and a vertical slide, driven by two motors in
  phase: an asymmetric helical vibration (Boothroyd, Automatic Assembly, ch. 3).  Every parameter and
  its source: README.md.  feedsim/bowl/plant.py adds the ramp's and wall's convex collision pieces and
  the visual ramp (feedsim/bowl/helix.py: trimesh, the trap cut by manifold3d) from feedsim/bowl/track.py.

  Frames: world z up; the bowl body's origin is the centre of the bottom surface, its z axis the bowl
  axis; track angles theta count counter-clockwise seen from above, parts climb in +theta.
-->
<mujoco model="bowl">
  <compiler angle="radian" autolimits="true"/>

  <!-- Solver: feedsim/contact/bowl.py (BOWL_TRACK) writes its values over these. -->
  <option timestep="1e-4" integrator="implicitfast" cone="elliptic" impratio="1" solver="Newton"
          iterations="50" tolerance="1e-10"/>

  <default>
    <default class="bowl">
      <geom friction="0.4 0.005 0.0001" solref="0.001 1" solimp="0.95 0.99 0.001" condim="3"/>
      <!-- Stiff springs keep the bowl centred; the motors' forces I a(t) + k q(t) cancel them (README). -->
      <default class="twist">
        <joint type="hinge" axis="0 0 1" stiffness="200" damping="0" armature="0" limited="false"/>
      </default>
      <default class="lift">
        <joint type="slide" axis="0 0 1" stiffness="2000" damping="0" armature="0" limited="false"/>
      </default>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0" rgba="0.62 0.64 0.68 1"/>
      </default>
      <default class="collision">
        <geom group="3" density="0"/>
      </default>
    </default>
    <default class="part">
      <geom friction="0.4 0.005 0.0001" solref="0.001 1" solimp="0.95 0.99 0.001" condim="3"/>
      <default class="part_collision">
        <geom group="3" rgba="0.85 0.45 0.15 1"/>
      </default>
      <default class="part_visual">
        <geom contype="0" conaffinity="0" group="2" rgba="0.85 0.45 0.15 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="bowl" childclass="bowl">
      <joint name="twist" class="twist"/>
      <joint name="lift" class="lift"/>
      <!-- 20 kg, I_zz 1 kg m^2: the bowl's inertia dwarfs the parts' (README). -->
      <inertial pos="0 0 0" mass="20" diaginertia="1 1 1"/>
      <geom name="bottom_collision" class="collision" type="cylinder" size="0.2 0.005" pos="0 0 -0.005"/>
      <geom name="bottom_visual" class="visual" type="cylinder" size="0.2 0.005" pos="0 0 -0.005"/>
    </body>
  </worldbody>

  <actuator>
    <motor name="twist_drive" joint="twist" gear="1"/>
    <motor name="lift_drive" joint="lift" gear="1"/>
  </actuator>

  <sensor>
    <jointpos name="bowl_twist" joint="twist"/>
    <jointpos name="bowl_lift" joint="lift"/>
  </sensor>
</mujoco>
