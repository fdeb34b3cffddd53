<!--
  The REMUS-100-class vehicle with the sea_trial damping (remus100_sea_trial.xml) in a body of water: a seabed 3 m below it, light
  from above, a dim blue-green background and fog for the water column.
  `import auv_mj` first (it registers the hydrodynamics plugin), then load this file.
-->
<mujoco model="remus100 scene">
  <include file="remus100_sea_trial.xml"/>

  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.6 0.6 0.6"/>
    <rgba haze="0.05 0.25 0.35 1"/>
    <map fogstart="3" fogend="15"/>
  </visual>

  <asset>
    <texture name="water" type="skybox" builtin="gradient" rgb1="0.1 0.35 0.5" rgb2="0.0 0.05 0.12" width="64" height="64"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.35 0.3 0.2" rgb2="0.3 0.25 0.18" width="64" height="64"/>
    <material name="seabed" texture="grid" texrepeat="40 40"/>
  </asset>

  <worldbody>
    <light pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="seabed" type="plane" size="100 100 0.1" pos="0 0 -13" material="seabed"/>
  </worldbody>
</mujoco>
