<!--
  Programmable vibrating plate (Boehringer, Bhatt, Donald & Goldberg, "Algorithms for sensorless
  manipulation using a vibrating surface", section 3.1): the 50 cm x 40 cm aluminium plate as the
  support surface of planar parts that move in the plate's vibration-averaged force field.
  Every parameter and its source: README.md.

  Frames: world z up; the world origin is the centre of the plate's top surface (z = 0), x along
  the plate's length, y along its width.  This is the frame of the manipulation-grammar planner
  (feedsim/chladni/grammar.py).  The plate frame of the modal analysis (feedsim/chladni/plate.py,
  origin at a corner) is the site "plate_corner": plate frame = world + (0.25, 0.20, 0).

  The plate does not vibrate here: the averaged field is applied to every part by
  feedsim/sim/force_fields.py (xfrc_applied), and the averaged support is frictionless contact plus
  a viscous drag on the part's planar joints (README, "Averaged support").  Parts are added by
  feedsim/chladni/plant.py (class "part" below).
-->
<mujoco model="chladni">
  <compiler angle="radian" autolimits="true"/>

  <!-- Solver: feedsim/contact/chladni.py (CHLADNI_AVERAGED) writes the same values. -->
  <option timestep="1e-3" integrator="implicitfast" cone="elliptic" solver="Newton" iterations="50"
          tolerance="1e-10"/>

  <default>
    <default class="chladni">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" condim="1" friction="0 0 0" solref="0.004 1" solimp="0.95 0.99 0.0005"/>
      </default>
    </default>
    <default class="part">
      <!-- Planar joints of a part's carrier: damping = drag density x area (set per part by the plant). -->
      <default class="part_slide">
        <joint type="slide" damping="0" armature="0" limited="false"/>
      </default>
      <!-- Rotation about the centre of mass: damping = drag density x polar moment (per part). -->
      <default class="part_spin">
        <joint type="ball" damping="0" armature="0"/>
      </default>
      <default class="part_collision">
        <geom type="mesh" group="3" condim="1" friction="0 0 0" solref="0.004 1" solimp="0.95 0.99 0.0005"
              rgba="0.85 0.45 0.15 1"/>
      </default>
      <default class="part_visual">
        <geom type="mesh" contype="0" conaffinity="0" group="2" density="0" rgba="0.85 0.45 0.15 1"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="aluminium" rgba="0.55 0.57 0.6 1" specular="0.1" shininess="0.2"/>
  </asset>

  <worldbody>
    <body name="plate" childclass="chladni">
      <!-- 0.5 x 0.4 m, 3 mm thick (thickness assumed, feedsim/chladni/plate.py); top surface at z = 0. -->
      <geom name="plate_visual" class="visual" type="box" size="0.25 0.2 0.0015" pos="0 0 -0.0015"
            material="aluminium"/>
      <!-- Support: the top face as a plane (exact flat face-on-face contact for the parts' prisms). -->
      <geom name="plate_top" class="collision" type="plane" size="0.25 0.2 0.01"/>
      <site name="plate_centre" pos="0 0 0" size="0.003" group="4"/>
      <site name="plate_corner" pos="-0.25 -0.2 0" size="0.003" group="4"/>
    </body>
  </worldbody>

  <!-- Parts add their own dofs; their initial poses come from the plant (qpos0 = the poses they were
       added at), so "home" is the as-built state. -->
  <keyframe>
    <key name="home"/>
  </keyframe>
</mujoco>
