<mujoco model="1jag scene">
  <include file="1jag.xml"/>

  <statistic center="0.3 0 0.05" extent="0.8"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="90" elevation="0"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>
    <texture type="2d" name="table" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3"
      markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="table" texture="table" texuniform="true" texrepeat="5 5" reflectance="0.1"/>
  </asset>

  <worldbody>
    <light name="key" pos="0.3 -1.5 0.5" dir="0 1 0" directional="true"/>
    <!-- the tilted table the arm and part slide on, drawn behind the plane of motion (no collision) -->
    <geom name="table" type="plane" size="0.6 0.4 0.05" pos="0.3 0.05 0.1" quat="0.7071068 0.7071068 0 0"
      material="table" contype="0" conaffinity="0"/>
    <camera name="front" pos="0.35 -1.2 0.12" xyaxes="1 0 0 0 0 1"/>
  </worldbody>
</mujoco>
