<!-- One bicycle robot on a floor, for `python -m mujoco.viewer --mjcf=models/bicycle/scene.xml`. -->
<mujoco model="bicycle scene">
  <include file="bicycle.xml"/>
  <option timestep="0.005" integrator="implicitfast" cone="elliptic"/>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.82" rgb2="0.75 0.75 0.75"
             width="300" height="300"/>
    <material name="grid" texture="grid" texrepeat="4 4" reflectance="0"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.05" material="grid" conaffinity="5"/>
  </worldbody>
</mujoco>
