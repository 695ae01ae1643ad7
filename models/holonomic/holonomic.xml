<!-- Holonomic robot: a planar base (world-frame slides x, y and a yaw hinge), as in menagerie's
     stanford_tidybot base. Velocity actuators on the slides command (vx, vy) in the world frame;
     a stiff position actuator holds the heading, so the robot translates without turning.
     The hull cylinder spans the lidar plane (z = 0.15 m) and floats 1.5 cm above the floor.
     The lidar is a ring of 8 rangefinders (sites lidar_0..7, cutoff 3 m) in that plane. -->
<mujoco model="holonomic">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="holonomic">
      <joint damping="0.1" armature="0.01"/>
      <default class="holonomic/visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="holonomic/lidar">
        <site type="sphere" size="0.005" group="4"/>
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
      <!-- the lidar ring in the lidar plane: site lidar_r's +z axis (its ray) points along body angle
           2*pi*r/8, ray 0 along the heading, counter-clockwise (quaternions to full precision) -->
      <site name="lidar_0" class="holonomic/lidar" pos="0 0 0.15" quat="0.7071067811865476 0.0 0.7071067811865475 0.0"/>
      <site name="lidar_1" class="holonomic/lidar" pos="0 0 0.15" quat="0.6532814824381883 -0.27059805007309845 0.6532814824381882 0.2705980500730985"/>
      <site name="lidar_2" class="holonomic/lidar" pos="0 0 0.15" quat="0.5000000000000001 -0.4999999999999999 0.5 0.5"/>
      <site name="lidar_3" class="holonomic/lidar" pos="0 0 0.15" quat="0.27059805007309856 -0.6532814824381882 0.2705980500730985 0.6532814824381883"/>
      <site name="lidar_4" class="holonomic/lidar" pos="0 0 0.15" quat="4.329780281177467e-17 -0.7071067811865475 4.329780281177466e-17 0.7071067811865476"/>
      <site name="lidar_5" class="holonomic/lidar" pos="0 0 0.15" quat="-0.2705980500730985 -0.6532814824381882 -0.27059805007309845 0.6532814824381883"/>
      <site name="lidar_6" class="holonomic/lidar" pos="0 0 0.15" quat="-0.5 -0.5 -0.4999999999999999 0.5000000000000001"/>
      <site name="lidar_7" class="holonomic/lidar" pos="0 0 0.15" quat="-0.6532814824381883 -0.27059805007309856 -0.6532814824381882 0.2705980500730986"/>
    </body>
  </worldbody>

  <actuator>
    <velocity name="drive_x" joint="slide_x" kv="100" ctrlrange="-3 3" forcerange="-300 300"/>
    <velocity name="drive_y" joint="slide_y" kv="100" ctrlrange="-3 3" forcerange="-300 300"/>
    <position name="yaw_hold" joint="yaw" kp="20" dampratio="1" ctrlrange="-3.1416 3.1416"/>
  </actuator>

  <sensor>
    <!-- one rangefinder per lidar site: distance to the first geom hit, -1 when nothing within cutoff -->
    <rangefinder name="lidar_0" site="lidar_0" cutoff="3"/>
    <rangefinder name="lidar_1" site="lidar_1" cutoff="3"/>
    <rangefinder name="lidar_2" site="lidar_2" cutoff="3"/>
    <rangefinder name="lidar_3" site="lidar_3" cutoff="3"/>
    <rangefinder name="lidar_4" site="lidar_4" cutoff="3"/>
    <rangefinder name="lidar_5" site="lidar_5" cutoff="3"/>
    <rangefinder name="lidar_6" site="lidar_6" cutoff="3"/>
    <rangefinder name="lidar_7" site="lidar_7" cutoff="3"/>
  </sensor>
</mujoco>
