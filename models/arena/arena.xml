<!-- The arena: floor, light and an orthographic camera looking straight down. Its walls stand at
     ±arena_size/2 and come from WorldConfig, so nlswarm_mj/swarm_model.py adds them (and any
     obstacle boxes) in code and sets the camera's extent. Physics options shared by every scene:
     5 ms steps, implicitfast integration (stable stiff velocity actuators). -->
<mujoco model="arena">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="implicitfast" cone="elliptic"/>

  <visual>
    <global offwidth="1920" offheight="1080"/>
    <quality shadowsize="0"/>
    <map znear="0.01"/>
    <headlight ambient="0.25 0.25 0.25" diffuse="0.2 0.2 0.2" specular="0 0 0"/>
  </visual>

  <default>
    <default class="arena/wall">
      <geom type="box" friction="0.5" rgba="0.45 0.45 0.5 1"/>
    </default>
  </default>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.82" rgb2="0.75 0.75 0.75"
             width="300" height="300"/>
    <material name="grid" texture="grid" texrepeat="10 10" reflectance="0"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 10" dir="0 0 -1" directional="true" castshadow="false"
           diffuse="0.5 0.5 0.5" ambient="0.2 0.2 0.2" specular="0 0 0"/>
    <!-- contact bit 1: the tank's wheels and casters; bit 4 (conaffinity only): the
         bicycle's wheels and outriggers, which touch the floor and nothing else -->
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="5"/>
    <camera name="top" pos="0 0 20" projection="orthographic" fovy="10.6"/>
  </worldbody>
</mujoco>
