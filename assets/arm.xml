<!--
  The planar arm: two links on hinge joints whose hand moves over the task box [0, 1]^2 on which
  the RBF features live (issue 14, the paper's "non-trivial action to state mapping").

  Units: metres, radians, seconds, kilograms. The action is a commanded joint velocity (rad/s).

  Geometry: the shoulder sits at (0.5, -0.25), below the box's middle; both links are 0.7 m, so
  the hand reaches 1.4 m and the box's far corners (1.346 m away) lie inside the reach. The
  shoulder angle is measured from +x, the elbow angle from the upper arm's line. The elbow
  stays in [0.1, 3.0] rad (bent to one side, never straight), so each reachable hand position
  has exactly one pose. The poses whose hand is in the box have shoulder angles in
  [-0.70, 1.67] and elbow angles in [0.56, 2.78], inside the ranges with room to spare: every
  point of the box is reachable (tests/test_arm_kinematics.py checks it on a grid).

  Dynamics: each joint carries an armature of 0.1 kg m^2 (a geared motor's rotor) and the links
  are light (10 g each), so the joint-space inertia is nearly diagonal and constant: with
  kv = 20 N m s the velocity follows the command with a ~5 ms lag, as the slider's does. The
  links' own inertia (the mass matrix's diagonal varies by up to 10%, its off-diagonal is at
  most 4% of it) couples the joints a little; the
  servo-model of eq. 2 measures the result, it is not assumed.

  Limits and sensors as in slider.xml: the limits engage `margin` = 0.01 rad before each end of
  the range with a stiff reference; pos_shoulder and pos_elbow keep the joint angle at every
  substep of a control step (nsample = frame_skip, set by the env), from which the env reads
  `limit_active`.
-->
<mujoco model="arm">
  <compiler angle="radian" autolimits="true"/>

  <!-- tolerance 0: PGS always makes its 10 sweeps. An arm's two limit rows are coupled through
       its mass matrix, so PGS needs more than one sweep; with a fixed count each arm's
       solution is the same whatever other arms share the model (batched = single env). -->
  <option timestep="0.002" integrator="implicitfast" solver="PGS" iterations="10"
          tolerance="0">
    <!-- the arm lies on the floor's plane: no gravity, no contacts -->
    <flag contact="disable" gravity="disable" island="disable"/>
  </option>

  <visual>
    <global offwidth="480" offheight="480"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.35 0.35 0.35" specular="0 0 0"/>
  </visual>

  <default>
    <joint type="hinge" axis="0 0 1" margin="0.01" solreflimit="0.004 1" damping="0"
           armature="0.1"/>
    <velocity kv="20" ctrlrange="-2 2"/>
    <geom type="capsule" size="0.015" mass="0.01" material="link"/>
  </default>

  <asset>
    <!-- the floor texture spans the task box [0, 1]^2 once; the renderer draws the cost on it -->
    <texture name="floor" type="2d" builtin="checker" width="256" height="256"
             rgb1="0.82 0.82 0.82" rgb2="0.74 0.74 0.74" mark="edge" markrgb="0.6 0.6 0.6"/>
    <material name="floor" texture="floor" texrepeat="1 1" texuniform="false"
              specular="0" shininess="0" reflectance="0"/>
    <material name="link" rgba="0.3 0.35 0.55 1" specular="0.3" shininess="0.5"/>
    <material name="hand" rgba="0.85 0.2 0.15 1" specular="0.3" shininess="0.5"/>
    <material name="base" rgba="0.25 0.25 0.3 1"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0.5 0.5 2" dir="0 0 -1" directional="true" diffuse="0.3 0.3 0.3"
           castshadow="true"/>
    <!-- orthographic, looking down -z: shows exactly the task box [0, 1]^2, as the slider's -->
    <camera name="top_down" pos="0.5 0.5 1" xyaxes="1 0 0 0 1 0" projection="orthographic"
            fovy="1"/>
    <!-- orthographic over the whole arm, shoulder included -->
    <camera name="overview" pos="0.5 0.45 1.5" xyaxes="1 0 0 0 1 0" projection="orthographic"
            fovy="1.6"/>
    <camera name="oblique" pos="0.5 -1.2 1.3" xyaxes="1 0 0 0 0.7 0.7" fovy="45"/>

    <geom name="floor" type="plane" pos="0.5 0.5 0" size="0.5 0.5 0.05" material="floor"/>
    <geom name="base" type="cylinder" pos="0.5 -0.25 0.01" size="0.04 0.01" material="base"/>

    <body name="upper_arm" pos="0.5 -0.25 0.03">
      <joint name="shoulder" range="-1.2 2.7"/>
      <geom name="upper_arm" fromto="0 0 0 0.7 0 0"/>
      <body name="forearm" pos="0.7 0 0">
        <joint name="elbow" range="0.1 3.0"/>
        <geom name="forearm" fromto="0 0 0 0.7 0 0"/>
        <geom name="hand" type="sphere" pos="0.7 0 0" size="0.02" mass="0" material="hand"/>
        <site name="hand" pos="0.7 0 0" size="0.005"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <velocity name="vel_shoulder" joint="shoulder"/>
    <velocity name="vel_elbow" joint="elbow"/>
  </actuator>

  <sensor>
    <jointpos name="pos_shoulder" joint="shoulder" nsample="10"/>
    <jointpos name="pos_elbow" joint="elbow" nsample="10"/>
  </sensor>
</mujoco>
