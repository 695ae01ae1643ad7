<!-- Bicycle (kinematic-bicycle robot): a driven rear wheel and a steered front wheel on a vertical
     steering hinge (position actuator, range ±30°), both on the chassis centre line, moving by
     wheel-ground contact and friction. Wheelbase 0.35 m here; the swarm composer moves the two
     axles to WorldConfig.bicycle_wheelbase. Two frictionless outrigger balls 5 mm above the floor
     at the sides (training wheels, soft damped contacts) keep it from tipping over without carrying
     its weight or resisting its motion. The hull (z 0.015..0.19 m) spans the lidar plane (0.15 m); wheels stay
     below 0.12 m. The wheels reach 0.235 m fore and aft, past the 0.2 m hull, so wheels and outriggers
     use contact bit 4 (contype 4, conaffinity 0), which only the floor accepts: they touch the floor and
     nothing else; a driven tyre (friction 2) that met a neighbour's wheel climbed it and overturned the
     bicycle. The lidar is a ring of 8 rangefinders (sites lidar_0..7, cutoff 3 m) in that plane. -->
<mujoco model="bicycle">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="bicycle">
      <joint damping="0.001" armature="0.01"/>
      <default class="bicycle/visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="bicycle/lidar">
        <site type="sphere" size="0.005" group="4"/>
      </default>
      <default class="bicycle/collision">
        <geom group="0" friction="0.5" contype="2" conaffinity="2"/>
        <default class="bicycle/wheel">
          <geom type="cylinder" size="0.06 0.025" zaxis="0 1 0" friction="2.0" mass="0.3"
                contype="4" conaffinity="0"/>
        </default>
        <default class="bicycle/outrigger">
          <geom type="sphere" size="0.025" condim="1" friction="0" mass="0.05" solref="0.05 1.5"
                contype="4" conaffinity="0"/>
        </default>
      </default>
    </default>
  </default>

  <asset>
    <material name="bicycle_body" rgba="0.15 0.75 0.25 1" specular="0.1"/>
    <material name="bicycle_mark" rgba="0.95 0.95 0.95 1" specular="0.1"/>
    <material name="bicycle_tyre" rgba="0.1 0.1 0.1 1" specular="0.1"/>
  </asset>

  <worldbody>
    <body name="chassis" pos="0 0 0.06" childclass="bicycle">
      <freejoint name="root"/>
      <geom name="hull" class="bicycle/collision" type="cylinder" size="0.2 0.0875" pos="0 0 0.0425"
            mass="3" material="bicycle_body"/>
      <geom name="heading_mark" class="bicycle/visual" type="box" size="0.06 0.02 0.005"
            pos="0.12 0 0.135" material="bicycle_mark"/>
      <!-- the lidar ring in the lidar plane: site lidar_r's +z axis (its ray) points along body angle
           2*pi*r/8, ray 0 along the heading, counter-clockwise (quaternions to full precision) -->
      <site name="lidar_0" class="bicycle/lidar" pos="0 0 0.09" quat="0.7071067811865476 0.0 0.7071067811865475 0.0"/>
      <site name="lidar_1" class="bicycle/lidar" pos="0 0 0.09" quat="0.6532814824381883 -0.27059805007309845 0.6532814824381882 0.2705980500730985"/>
      <site name="lidar_2" class="bicycle/lidar" pos="0 0 0.09" quat="0.5000000000000001 -0.4999999999999999 0.5 0.5"/>
      <site name="lidar_3" class="bicycle/lidar" pos="0 0 0.09" quat="0.27059805007309856 -0.6532814824381882 0.2705980500730985 0.6532814824381883"/>
      <site name="lidar_4" class="bicycle/lidar" pos="0 0 0.09" quat="4.329780281177467e-17 -0.7071067811865475 4.329780281177466e-17 0.7071067811865476"/>
      <site name="lidar_5" class="bicycle/lidar" pos="0 0 0.09" quat="-0.2705980500730985 -0.6532814824381882 -0.27059805007309845 0.6532814824381883"/>
      <site name="lidar_6" class="bicycle/lidar" pos="0 0 0.09" quat="-0.5 -0.5 -0.4999999999999999 0.5000000000000001"/>
      <site name="lidar_7" class="bicycle/lidar" pos="0 0 0.09" quat="-0.6532814824381883 -0.27059805007309856 -0.6532814824381882 0.2705980500730986"/>
      <geom name="outrigger_left" class="bicycle/outrigger" pos="0 0.16 -0.03" material="bicycle_tyre"/>
      <geom name="outrigger_right" class="bicycle/outrigger" pos="0 -0.16 -0.03" material="bicycle_tyre"/>
      <body name="rear_wheel" pos="-0.175 0 0">
        <joint name="rear_axle" type="hinge" axis="0 1 0"/>
        <geom name="rear_wheel" class="bicycle/wheel" material="bicycle_tyre"/>
      </body>
      <body name="front_fork" pos="0.175 0 0">
        <joint name="steer" type="hinge" axis="0 0 1" range="-0.5236 0.5236" damping="0.05"/>
        <inertial pos="0 0 0" mass="0.05" diaginertia="2e-4 2e-4 2e-4"/>
        <body name="front_wheel">
          <joint name="front_axle" type="hinge" axis="0 1 0"/>
          <geom name="front_wheel" class="bicycle/wheel" material="bicycle_tyre"/>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- the front wheel is a grandchild of the chassis, so MuJoCo's parent filter misses it -->
    <exclude name="hull_front_wheel" body1="chassis" body2="front_wheel"/>
  </contact>

  <actuator>
    <position name="steer" joint="steer" kp="30" dampratio="1" ctrlrange="-0.5236 0.5236"
              forcerange="-5 5"/>
    <velocity name="rear_wheel" joint="rear_axle" kv="2" ctrlrange="-60 60"/>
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
