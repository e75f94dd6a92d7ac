<!-- A five-joint arm written by hand to exercise the MJCF reader: a
     pedestal off the world origin, hinge anchors away from the body
     origin, a joint reference (ref), a body with two joints, a slide
     joint, inertias given in full, diagonal with a rotated frame and
     computed from geoms, a welded sensor, a gripper finger held still,
     joint defaults from a class, actuators with gears and force ranges,
     a mesh, a floor and a loose box in the scene. Angles in degrees (the
     MJCF default). -->
<mujoco model="mjcf_arm">
  <compiler angle="degree" meshdir="meshes" autolimits="true"/>
  <option gravity="0 0 -9.81" timestep="0.001"/>
  <default>
    <joint damping="0.3" armature="0.02"/>
    <default class="wrist">
      <joint damping="0.05" armature="0.004" frictionloss="0.1"/>
    </default>
  </default>
  <asset>
    <mesh name="wrist" file="wrist.obj"/>
  </asset>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="loose_box" pos="0.8 0 0.05">
      <freejoint/>
      <geom type="box" size="0.05 0.05 0.05" mass="0.3"/>
    </body>
    <body name="pedestal" pos="0.1 -0.05 0.2" euler="0 0 30">
      <geom type="cylinder" size="0.08 0.1"/>
      <body name="shoulder" pos="0 0 0.15">
        <joint name="j1" type="hinge" axis="0 0 1" pos="0.01 0 0" range="-170 170"/>
        <inertial pos="0.02 0.01 0.1" mass="3.2" fullinertia="0.031 0.028 0.012 0.001 -0.002 0.0015"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.2" size="0.06"/>
        <body name="upper_arm" pos="0 0.05 0.25" euler="90 0 0">
          <joint name="j2" type="hinge" axis="0 0 1" ref="20" range="-100 120"/>
          <inertial pos="0.15 0 0.01" quat="0.9659258 0 0.2588190 0" mass="2.1" diaginertia="0.004 0.035 0.034"/>
          <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.045"/>
          <body name="forearm" pos="0.3 0 0">
            <joint name="j3" type="hinge" axis="0 0 1" pos="0 0 0.02" range="-150 150"/>
            <joint name="j4" type="hinge" axis="1 0 0" pos="0.05 0 0" range="-120 120"/>
            <geom type="capsule" fromto="0 0 0 0.25 0 0" size="0.035" density="1200"/>
            <body name="sensor" pos="0.12 0 0.03">
              <inertial pos="0 0 0.01" mass="0.15" diaginertia="0.0001 0.0001 0.00008"/>
              <geom type="box" size="0.02 0.02 0.01"/>
            </body>
            <body name="wrist" pos="0.25 0 0" euler="0 90 0">
              <joint name="j5" type="slide" axis="0 0 1" class="wrist" range="-0.05 0.05"/>
              <inertial pos="0 0 0.03" mass="0.6" diaginertia="0.0008 0.0009 0.0005"/>
              <geom type="mesh" mesh="wrist"/>
              <geom type="ellipsoid" size="0.03 0.02 0.015" pos="0 0 0.07"/>
              <body name="finger" pos="0 0.02 0.08">
                <joint name="finger_joint" type="slide" axis="0 1 0" range="0 0.04"/>
                <inertial pos="0 0 0.02" mass="0.05" diaginertia="0.00002 0.00002 0.00001"/>
                <geom type="sphere" size="0.01" pos="0 0 0.03"/>
              </body>
              <body name="flange" pos="0 0 0.1"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="m1" joint="j1" gear="100" forcerange="-1.5 1.5" forcelimited="true"/>
    <motor name="m2" joint="j2" gear="100" forcerange="-1.2 1.2" forcelimited="true"/>
    <motor name="m3" joint="j3" gear="50" ctrlrange="-1 1" ctrllimited="true"/>
    <motor name="m4" joint="j4" gear="20" forcerange="-1 1" forcelimited="true"/>
    <position name="grip" joint="finger_joint" kp="50"/>
  </actuator>
</mujoco>
