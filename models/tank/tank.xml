<!-- Tank (differential drive), after MuJoCo's model/car/car.xml: two driven wheel hinges and two
     frictionless casters (front and back). It moves by wheel-ground contact and friction only.
     The wheels carry the weight: the casters hang 3 mm above the floor with soft, damped contacts
     and only catch pitching, and a battery below the axle keeps the chassis from rocking.
     Wheel radius 0.06 m, track 0.32 m. The hull cylinder (z 0.015..0.19 m above the floor) spans
     the lidar plane (0.15 m); the wheels stay below it (top at 0.12 m), so the lidar never sees
     the robot's own wheels. The lidar is a ring of 8 rangefinders (sites lidar_0..7, cutoff 3 m)
     in that plane. -->
<mujoco model="tank">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="tank">
      <joint damping="0.001" armature="0.01"/>
      <default class="tank/visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="tank/lidar">
        <site type="sphere" size="0.005" group="4"/>
      </default>
      <default class="tank/collision">
        <geom group="0" friction="0.5" contype="2" conaffinity="2"/>
        <default class="tank/wheel">
          <geom type="cylinder" size="0.06 0.015" zaxis="0 1 0" friction="2.0" mass="0.3"
                contype="1" conaffinity="1"/>
        </default>
        <default class="tank/caster">
          <geom type="sphere" size="0.03" condim="1" friction="0" mass="0.05" solref="0.05 1.5"
                contype="1" conaffinity="1"/>
        </default>
      </default>
    </default>
  </default>

  <asset>
    <material name="tank_body" rgba="0.95 0.5 0.1 1" specular="0.1"/>
    <material name="tank_mark" rgba="0.95 0.95 0.95 1" specular="0.1"/>
    <material name="tank_tyre" rgba="0.1 0.1 0.1 1" specular="0.1"/>
  </asset>

  <worldbody>
    <body name="chassis" pos="0 0 0.06" childclass="tank">
      <freejoint name="root"/>
      <geom name="hull" class="tank/collision" type="cylinder" size="0.2 0.0875" pos="0 0 0.0425"
            mass="0.8" material="tank_body"/>
      <!-- a heavy battery below the axle puts the centre of mass under it: the chassis hangs like
           a pendulum instead of rocking onto its casters when the wheels push -->
      <geom name="battery" class="tank/visual" type="box" size="0.08 0.1 0.015" pos="0 0 -0.035"
            mass="2.2" material="tank_tyre"/>
      <geom name="heading_mark" class="tank/visual" type="box" size="0.06 0.02 0.005"
            pos="0.12 0 0.135" material="tank_mark"/>
      <!-- the lidar ring in the lidar plane: site lidar_r's +z axis (its ray) points along body angle
           2*pi*r/8, ray 0 along the heading, counter-clockwise (quaternions to full precision) -->
      <site name="lidar_0" class="tank/lidar" pos="0 0 0.09" quat="0.7071067811865476 0.0 0.7071067811865475 0.0"/>
      <site name="lidar_1" class="tank/lidar" pos="0 0 0.09" quat="0.6532814824381883 -0.27059805007309845 0.6532814824381882 0.2705980500730985"/>
      <site name="lidar_2" class="tank/lidar" pos="0 0 0.09" quat="0.5000000000000001 -0.4999999999999999 0.5 0.5"/>
      <site name="lidar_3" class="tank/lidar" pos="0 0 0.09" quat="0.27059805007309856 -0.6532814824381882 0.2705980500730985 0.6532814824381883"/>
      <site name="lidar_4" class="tank/lidar" pos="0 0 0.09" quat="4.329780281177467e-17 -0.7071067811865475 4.329780281177466e-17 0.7071067811865476"/>
      <site name="lidar_5" class="tank/lidar" pos="0 0 0.09" quat="-0.2705980500730985 -0.6532814824381882 -0.27059805007309845 0.6532814824381883"/>
      <site name="lidar_6" class="tank/lidar" pos="0 0 0.09" quat="-0.5 -0.5 -0.4999999999999999 0.5000000000000001"/>
      <site name="lidar_7" class="tank/lidar" pos="0 0 0.09" quat="-0.6532814824381883 -0.27059805007309856 -0.6532814824381882 0.2705980500730986"/>
      <geom name="caster_front" class="tank/caster" pos="0.14 0 -0.027" material="tank_tyre"/>
      <geom name="caster_back" class="tank/caster" pos="-0.14 0 -0.027" material="tank_tyre"/>
      <body name="left_wheel" pos="0 0.16 0">
        <joint name="left_wheel" type="hinge" axis="0 1 0"/>
        <geom name="left_wheel" class="tank/wheel" material="tank_tyre"/>
      </body>
      <body name="right_wheel" pos="0 -0.16 0">
        <joint name="right_wheel" type="hinge" axis="0 1 0"/>
        <geom name="right_wheel" class="tank/wheel" material="tank_tyre"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <velocity name="left_wheel" joint="left_wheel" kv="2" ctrlrange="-60 60"/>
    <velocity name="right_wheel" joint="right_wheel" kv="2" ctrlrange="-60 60"/>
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
