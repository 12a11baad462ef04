<!--
  Straight segment of the vibratory bowl's track, with the bowl track's cross-section (floor width,
  wall height, tilt towards the wall), for conveying and V-trap tests.  Every parameter and its
  source: README.md.  feedsim/bowl/plant.py sets the slope, tilt, vibration axis and drive from
  feedsim/bowl/track.py and adds the floor (one box, or the two convex pieces either side of a V-trap).

  Frames: world z up.  Body "track_frame" is the track frame of the design tools: x along the
  track (parts travel +x), y across (the wall face at y = 0, the floor 0 <= y <= width), z the floor
  normal (floor surface z = 0).  Body "track" vibrates along the slide joint "vibration" (axis in the
  x-z plane at the vibration angle above the floor).
-->
<mujoco model="bowl straight track">
  <compiler angle="radian" autolimits="true"/>

  <!-- Solver: feedsim/contact/bowl.py (BOWL_TRACK) writes its values over these. -->
  <option timestep="1e-4" integrator="implicitfast" cone="elliptic" impratio="1" solver="Newton"
          iterations="50" tolerance="1e-10"/>

  <default>
    <default class="bowl">
      <geom friction="0.4 0.005 0.0001" solref="0.001 1" solimp="0.95 0.99 0.001" condim="3"/>
      <!-- The drive: a stiff spring along the vibration line; the plant's motor force
           M a(t) + k s(t) makes the track follow the prescribed sinusoid exactly (README). -->
      <default class="drive">
        <joint type="slide" stiffness="2000" damping="0" armature="0" limited="false"/>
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
    <body name="track_frame">
      <body name="track" childclass="bowl">
        <joint name="vibration" class="drive" axis="0.9396926 0 0.3420201"/>
        <!-- 20 kg: the track's inertia dwarfs a part's (grams), so its prescribed motion holds. -->
        <inertial pos="0 0 -0.05" mass="20" diaginertia="0.5 0.5 0.5"/>
        <geom name="wall_collision" class="collision" type="box" size="0.3 0.005 0.0125" pos="0 -0.005 0.0085"/>
        <geom name="wall_visual" class="visual" type="box" size="0.3 0.005 0.0125" pos="0 -0.005 0.0085"/>
        <site name="track_origin" pos="0 0 0" size="0.002"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="vibration_drive" joint="vibration" gear="1"/>
  </actuator>

  <sensor>
    <jointpos name="track_s" joint="vibration"/>
    <jointvel name="track_sdot" joint="vibration"/>
  </sensor>

  <!-- No keyframe here: the plant adds parts (free joints) and starts the drive from its own state
       (s = 0, s' = -A / omega, the sinusoid's phase 0); the scene's "home" keyframe is added by the plant
       once the parts are in. -->
</mujoco>
