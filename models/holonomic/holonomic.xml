<!-- Holonomic robot: a planar base (world-frame slides x, y and a yaw hinge), as in menagerie's
     stanford_tidybot base. Velocity actuators on the slides command (vx, vy) in the world frame;
     a stiff position actuator holds the heading, so the robot translates without turning.
     The hull cylinder spans the lidar plane (z = 0.15 m) and floats 1.5 cm above the floor. -->
<mujoco model="holonomic">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="holonomic">
      <joint damping="0.1" armature="0.01"/>
      <default class="holonomic/visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="holonomic/collision">
        <geom group="0" friction="0.5" contype="2" conaffinity="2"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="holonomic_body" rgba="0.15 0.35 0.9 1" specular="0.1"/>
    <material name="holonomic_mark" rgba="0.95 0.95 0.95 1" specular="0.1"/>
  </asset>

  <worldbody>
    <body name="chassis" childclass="holonomic">
      <joint name="slide_x" type="slide" axis="1 0 0"/>
      <joint name="slide_y" type="slide" axis="0 1 0"/>
      <joint name="yaw" type="hinge" axis="0 0 1"/>
      <geom name="hull" class="holonomic/collision" type="cylinder" size="0.2 0.0875" pos="0 0 0.1025"
            mass="2" material="holonomic_body"/>
      <geom name="heading_mark" class="holonomic/visual" type="box" size="0.06 0.02 0.005"
            pos="0.12 0 0.185" material="holonomic_mark"/>
    </body>
  </worldbody>

  <actuator>
    <velocity name="drive_x" joint="slide_x" kv="100" ctrlrange="-3 3" forcerange="-300 300"/>
    <velocity name="drive_y" joint="slide_y" kv="100" ctrlrange="-3 3" forcerange="-300 300"/>
    <position name="yaw_hold" joint="yaw" kp="20" dampratio="1" ctrlrange="-3.1416 3.1416"/>
  </actuator>
</mujoco>
