<mujoco model="chladni scene">
  <include file="chladni.xml"/>

  <statistic center="0 0 0" extent="0.5"/>

  <visual>
    <headlight diffuse="0.4 0.4 0.4" ambient="0.25 0.25 0.25" specular="0 0 0"/>
    <global azimuth="90" elevation="-60" offwidth="1280" offheight="960"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>
  </asset>

  <worldbody>
    <light name="key" pos="0 0 1.5" dir="0 0 -1" directional="true" diffuse="0.5 0.5 0.5"/>
    <!-- Looking straight down on the plate (the paper's figures are plan views). -->
    <camera name="overhead" pos="0 0 0.9" xyaxes="1 0 0 0 1 0" fovy="35"/>
  </worldbody>
</mujoco>
