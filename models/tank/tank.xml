<!-- Tank (differential drive), after MuJoCo's model/car/car.xml: two driven wheel hinges and two
     frictionless casters (front and back). It moves by wheel-ground contact and friction only.
     The wheels carry the weight: the casters hang 3 mm above the floor with soft, damped contacts
     and only catch pitching, and a battery below the axle keeps the chassis from rocking.
     Wheel radius 0.06 m, track 0.32 m. The hull cylinder (z 0.015..0.19 m above the floor) spans
     the lidar plane (0.15 m); the wheels stay below it (top at 0.12 m), so the lidar never sees
     the robot's own wheels. -->
<mujoco model="tank">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="tank">
      <joint damping="0.001" armature="0.01"/>
      <default class="tank/visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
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
</mujoco>
