<!--
  Universal Planar Manipulator (Reznik & Canny, "C'mon Part, do the Local Motion!", ICRA 2001).
  A 16" x 16" honeycomb plate held in its own plane by four vertical nylon flexure rods and driven
  by four voice coils in two differential pairs.  Every parameter and its source: README.md.
  Frames: world z up; the plate body's origin is the centre of the plate's top surface at home,
  its x/y axes along the plate's edges.
-->
<mujoco model="upm">
  <compiler angle="radian" autolimits="true"/>

  <!-- Solver options: feedsim/contact/upm.py (UPM_SOLVER) applies the same values; 1e-4 s: the stiff,
       over-damped part contact needs it. -->
  <option timestep="1e-4" integrator="implicitfast" cone="elliptic" impratio="1" noslip_iterations="0"
          solver="Newton" iterations="50" tolerance="1e-10">
    <flag multiccd="enable"/>
  </option>

  <default>
    <default class="upm">
      <!-- Flexure joints: stiffness and damping of the four nylon rods together (README). -->
      <default class="flexure_slide">
        <joint type="slide" stiffness="423" damping="0.55" armature="0" limited="false"/>
      </default>
      <default class="flexure_yaw">
        <joint type="hinge" axis="0 0 1" stiffness="31.6" damping="0.029" armature="0" limited="false"/>
      </default>
      <!-- Voice coil: force along the site's x axis, 222 N = 50 lbf peak; first-order current lag
           (L/R of the coil) through the filter dynamics. -->
      <default class="voice_coil">
        <general dyntype="filterexact" dynprm="7.5e-4" gaintype="fixed" gainprm="1" biastype="none"
                 ctrlrange="-222 222" forcerange="-222 222" gear="1 0 0 0 0 0"/>
      </default>
      <default class="visual">
        <geom type="box" contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom type="box" group="3" friction="0.3 0.005 0.0001" condim="3"/>
      </default>
    </default>
    <!-- Parts (feedsim/upm/parts.py, feedsim/sim/scene.py).  True Coulomb mu = 0.3 (assumed for
         copper and plastic on the plate's aluminium skin, README).  Contact regime: feedsim/contact/upm.py
         (UPM_FREE_PARTS, the same values as here); its normal-load scaling numerical device divides the
         friction of a flat disc's plate-contact geom by the load factor when it adds the load.
         Priority 1 makes the part's solref govern part-plate contacts (5e-4 s: friction damping
         b = 4e3 /s, penetration 0.1 mm under the scaled load). -->
    <default class="part_collision">
      <geom group="3" condim="3" friction="0.3 0.005 0.0001" priority="1" solref="5e-4 1.5"/>
    </default>
    <default class="part_visual">
      <geom contype="0" conaffinity="0" group="2" density="0"/>
    </default>
    <default class="upm_sites">
      <default class="accelerometer_site">
        <site type="box" size="0.008 0.008 0.004" rgba="0.1 0.6 0.1 1" group="4"/>
      </default>
      <default class="coil_site">
        <site type="cylinder" size="0.012 0.02" rgba="0.8 0.5 0.1 1" group="4"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="honeycomb" rgba="0.78 0.78 0.74 1" specular="0.3" shininess="0.2"/>
    <material name="rod" rgba="0.92 0.92 0.88 1"/>
    <material name="coil" rgba="0.25 0.25 0.28 1"/>
    <material name="frame" rgba="0.35 0.35 0.38 1"/>
  </asset>

  <worldbody>
    <body name="upm" childclass="upm" pos="0 0 0.25">
      <!-- Static stand: base frame and the four flexure rods (visual only; their stiffness is in
           the plate's joints). -->
      <geom name="base" class="visual" size="0.23 0.23 0.01" pos="0 0 -0.2227" material="frame"/>
      <geom name="rod_pp" class="visual" type="cylinder" size="0.0024 0.1" pos="0.19 0.19 -0.1127"
            material="rod"/>
      <geom name="rod_mp" class="visual" type="cylinder" size="0.0024 0.1" pos="-0.19 0.19 -0.1127"
            material="rod"/>
      <geom name="rod_mm" class="visual" type="cylinder" size="0.0024 0.1" pos="-0.19 -0.19 -0.1127"
            material="rod"/>
      <geom name="rod_pm" class="visual" type="cylinder" size="0.0024 0.1" pos="0.19 -0.19 -0.1127"
            material="rod"/>
      <geom name="magnet_x1" class="visual" type="cylinder" size="0.025 0.03" pos="-0.245 0.15 -0.00635"
            zaxis="1 0 0" material="coil"/>
      <geom name="magnet_x2" class="visual" type="cylinder" size="0.025 0.03" pos="0.245 -0.15 -0.00635"
            zaxis="1 0 0" material="coil"/>
      <geom name="magnet_y1" class="visual" type="cylinder" size="0.025 0.03" pos="0.15 -0.245 -0.00635"
            zaxis="0 1 0" material="coil"/>
      <geom name="magnet_y2" class="visual" type="cylinder" size="0.025 0.03" pos="-0.15 0.245 -0.00635"
            zaxis="0 1 0" material="coil"/>

      <body name="plate">
        <!-- Honeycomb panel plus the four moving coil armatures, lumped (README: mass budget). -->
        <inertial pos="0 0 -0.00635" mass="0.8" diaginertia="0.01462 0.01462 0.02922"/>
        <joint name="plate_x" class="flexure_slide" axis="1 0 0"/>
        <joint name="plate_y" class="flexure_slide" axis="0 1 0"/>
        <joint name="plate_yaw" class="flexure_yaw"/>
        <geom name="plate_top" class="collision" size="0.203 0.203 0.00635" pos="0 0 -0.00635"/>
        <geom name="plate_visual" class="visual" size="0.203 0.203 0.00635" pos="0 0 -0.00635"
              material="honeycomb"/>
        <geom name="armature_x1" class="visual" type="cylinder" size="0.018 0.012" pos="-0.215 0.15 -0.00635"
              zaxis="1 0 0" material="coil"/>
        <geom name="armature_x2" class="visual" type="cylinder" size="0.018 0.012" pos="0.215 -0.15 -0.00635"
              zaxis="1 0 0" material="coil"/>
        <geom name="armature_y1" class="visual" type="cylinder" size="0.018 0.012" pos="0.15 -0.215 -0.00635"
              zaxis="0 1 0" material="coil"/>
        <geom name="armature_y2" class="visual" type="cylinder" size="0.018 0.012" pos="-0.15 0.215 -0.00635"
              zaxis="0 1 0" material="coil"/>
        <!-- Coil attachment points; each site's x axis is the coil's push direction.  X1, X2 push
             along +x at y = +0.15 / -0.15; Y1, Y2 push along +y at x = +0.15 / -0.15. -->
        <site name="coil_x1" class="coil_site" pos="-0.203 0.15 -0.00635" quat="1 0 0 0"/>
        <site name="coil_x2" class="coil_site" pos="0.203 -0.15 -0.00635" quat="1 0 0 0"/>
        <site name="coil_y1" class="coil_site" pos="0.15 -0.203 -0.00635" quat="0.7071068 0 0 0.7071068"/>
        <site name="coil_y2" class="coil_site" pos="-0.15 0.203 -0.00635" quat="0.7071068 0 0 0.7071068"/>
        <!-- Two 2-axis accelerometers at opposite corners, under the plate. -->
        <site name="acc1" class="accelerometer_site" pos="0.19 0.19 -0.0167"/>
        <site name="acc2" class="accelerometer_site" pos="-0.19 -0.19 -0.0167"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="X1" class="voice_coil" site="coil_x1"/>
    <general name="X2" class="voice_coil" site="coil_x2"/>
    <general name="Y1" class="voice_coil" site="coil_y1"/>
    <general name="Y2" class="voice_coil" site="coil_y2"/>
  </actuator>

  <sensor>
    <!-- MuJoCo accelerometers are 3-axis; the 2-axis devices are their x, y components (the z
         component, which carries gravity, is not used by the controller). -->
    <accelerometer name="acc1" site="acc1"/>
    <accelerometer name="acc2" site="acc2"/>
    <jointpos name="plate_x_pos" joint="plate_x"/>
    <jointpos name="plate_y_pos" joint="plate_y"/>
    <jointpos name="plate_yaw_pos" joint="plate_yaw"/>
    <jointvel name="plate_x_vel" joint="plate_x"/>
    <jointvel name="plate_y_vel" joint="plate_y"/>
    <jointvel name="plate_yaw_vel" joint="plate_yaw"/>
    <actuatorfrc name="X1_force" actuator="X1"/>
    <actuatorfrc name="X2_force" actuator="X2"/>
    <actuatorfrc name="Y1_force" actuator="Y1"/>
    <actuatorfrc name="Y2_force" actuator="Y2"/>
  </sensor>

  <keyframe>
    <key name="home" qpos="0 0 0" qvel="0 0 0" ctrl="0 0 0 0" act="0 0 0 0"/>
  </keyframe>
</mujoco>
