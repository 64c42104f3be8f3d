<!--
  The 2-DoF slider: a point mass on two slide joints over the state space Q = [0, 1]^2
  (Mangin & Oudeyer 2012, section 4), driven by velocity servos.

  Units: metres, seconds, kilograms, newtons. The action is a commanded velocity (m/s).

  Dynamics per axis: m dv/dt = kv (u - v), a first-order lag with time constant m / kv = 5 ms,
  a quarter of the control period (timestep 0.002 s x frame_skip 10 = 0.02 s). implicitfast
  integrates the velocity servo implicitly, so it is stable for every command in ctrlrange.

  Walls: each joint is limited to [0, 1]. The limit engages `margin` = 1 cm before the end of
  the range, with a stiff reference (timeconst 0.004 s = 2 timesteps), so that a mass arriving
  at full speed (2 m/s, 4 mm per timestep) stops inside [0, 1]: the observation never leaves
  the state space. The masses' limits are independent one-row constraints, which PGS solves
  exactly in one sweep (faster than Newton here, and no islands are needed).

  Sensors: pos_x and pos_y read the joint positions; their history buffer (nsample =
  frame_skip, set by the env) keeps the position at every physics substep of the last
  control step. MuJoCo instantiates a joint's limit in a substep iff the position is within
  `margin` of an end of the range, so the env reads `limit_active` from these samples.
-->
<mujoco model="slider">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.002" integrator="implicitfast" solver="PGS">
    <!-- nothing touches anything: no gravity along the joints, no contacts -->
    <flag contact="disable" gravity="disable" island="disable"/>
  </option>

  <visual>
    <global offwidth="480" offheight="480"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.35 0.35 0.35" specular="0 0 0"/>
  </visual>

  <default>
    <joint type="slide" range="0 1" margin="0.01" solreflimit="0.004 1" damping="0"/>
    <velocity kv="20" ctrlrange="-2 2"/>
  </default>

  <asset>
    <!-- the floor texture spans [0, 1]^2 once; the renderer overwrites it with a cost heat map -->
    <texture name="floor" type="2d" builtin="checker" width="256" height="256"
             rgb1="0.82 0.82 0.82" rgb2="0.74 0.74 0.74" mark="edge" markrgb="0.6 0.6 0.6"/>
    <material name="floor" texture="floor" texrepeat="1 1" texuniform="false"
              specular="0" shininess="0" reflectance="0"/>
    <material name="mass" rgba="0.85 0.2 0.15 1" specular="0.3" shininess="0.5"/>
    <material name="wall" rgba="0.25 0.25 0.3 1"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0.5 0.5 2" dir="0 0 -1" directional="true" diffuse="0.3 0.3 0.3"
           castshadow="true"/>
    <!-- orthographic, looking down -z with +x to the right and +y up: shows exactly [0, 1]^2
         in a square image -->
    <camera name="top_down" pos="0.5 0.5 1" xyaxes="1 0 0 0 1 0" projection="orthographic"
            fovy="1"/>
    <camera name="oblique" pos="0.5 -0.75 1.1" xyaxes="1 0 0 0 0.7 0.7" fovy="45"/>

    <geom name="floor" type="plane" pos="0.5 0.5 0" size="0.5 0.5 0.05" material="floor"/>
    <geom name="wall_south" type="box" pos="0.5 -0.03 0.01" size="0.56 0.03 0.01" material="wall"/>
    <geom name="wall_north" type="box" pos="0.5 1.03 0.01" size="0.56 0.03 0.01" material="wall"/>
    <geom name="wall_west" type="box" pos="-0.03 0.5 0.01" size="0.03 0.5 0.01" material="wall"/>
    <geom name="wall_east" type="box" pos="1.03 0.5 0.01" size="0.03 0.5 0.01" material="wall"/>

    <body name="mass" pos="0 0 0.02">
      <joint name="slide_x" axis="1 0 0"/>
      <joint name="slide_y" axis="0 1 0"/>
      <geom name="mass" type="sphere" size="0.02" mass="0.1" material="mass"/>
    </body>
  </worldbody>

  <actuator>
    <velocity name="vel_x" joint="slide_x"/>
    <velocity name="vel_y" joint="slide_y"/>
  </actuator>

  <sensor>
    <jointpos name="pos_x" joint="slide_x" nsample="10"/>
    <jointpos name="pos_y" joint="slide_y" nsample="10"/>
  </sensor>
</mujoco>
