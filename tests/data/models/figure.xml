<!-- A human-like figure written for overturn's tests (not a copy of any public model): a free
     chest with a head, two arms, a waist, a pelvis and two legs, 30 joints in all. Bodies hold
     one, two or three hinges (applied in the order listed, each at its own pos and axis), and
     one a slide; the defaults come from an included file; a frame places the left arm; geoms
     are capsules and cylinders by fromto, spheres, ellipsoids and boxes (one by fromto); one
     geom sits outside the inertia group range and carries no mass; tendons, actuators,
     sensors, contact excludes and a keyframe change no mass. -->
<mujoco model="figure">
  <include file="parts/figure_defaults.xml"/>
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002"/>
  <statistic meansize="0.1"/>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <light name="top" pos="0 0 4"/>
    <body name="chest" pos="0 0 1.4" childclass="body">
      <freejoint name="root"/>
      <geom name="chest" fromto="0 -0.08 0 0 0.08 0" size="0.09"/>
      <geom name="belly" type="ellipsoid" pos="0.01 0 -0.12" size="0.08 0.11 0.07"/>
      <geom name="halo" type="sphere" pos="0 0 0.5" size="0.2" group="6"/>
      <site name="imu" pos="0 0 0"/>
      <camera name="front" pos="2 0 0" xyaxes="0 1 0 0 0 1"/>
      <body name="head" pos="0 0 0.19">
        <joint name="neck_x" axis="1 0 0" pos="0 0 -0.05"/>
        <joint name="neck_y" axis="0 1 0" pos="0 0 -0.04"/>
        <geom name="head" type="sphere" size="0.09"/>
        <body name="jaw" pos="0.05 0 -0.06">
          <joint name="jaw" axis="0 1 0" pos="-0.04 0 0.02"/>
          <geom type="box" size="0.03 0.05 0.015"/>
        </body>
      </body>
      <frame name="left_side" pos="0 0.17 0.06" euler="8 0 0">
        <body name="upper_arm_l" childclass="limb">
          <joint name="shoulder_l1" axis="2 1 1"/>
          <joint name="shoulder_l2" axis="0 -1 1" pos="0 0.01 0"/>
          <geom fromto="0 0 0 0.16 0.16 -0.16" size="0.04"/>
          <body name="lower_arm_l" pos="0.18 0.18 -0.18">
            <joint name="elbow_l" axis="0 -1 1" ref="10"/>
            <geom fromto="0.01 0.01 0.01 0.17 0.17 0.17" size="0.031"/>
            <body name="hand_l" pos="0.18 0.18 0.18">
              <joint name="wrist_l1" axis="1 0 0"/>
              <joint name="wrist_l2" class="twist"/>
              <geom type="sphere" size="0.04"/>
            </body>
          </body>
        </body>
      </frame>
      <body name="upper_arm_r" pos="0 -0.17 0.06" childclass="limb">
        <joint name="shoulder_r1" axis="2 -1 1"/>
        <joint name="shoulder_r2" axis="0 1 1" pos="0 -0.01 0"/>
        <geom fromto="0 0 0 0.16 -0.16 -0.16" size="0.04"/>
        <body name="lower_arm_r" pos="0.18 -0.18 -0.18">
          <joint name="elbow_r" axis="0 -1 -1"/>
          <geom type="cylinder" fromto="0.01 -0.01 0.01 0.17 -0.17 0.17" size="0.031"/>
          <body name="hand_r" pos="0.18 -0.18 0.18" euler="0 0 30">
            <joint name="wrist_r1" axis="1 0 0"/>
            <joint name="wrist_r2" class="twist"/>
            <geom type="sphere" size="0.04"/>
          </body>
        </body>
      </body>
      <body name="waist" pos="-0.01 0 -0.26">
        <joint name="waist_z" class="twist" pos="0 0 0.065"/>
        <joint name="waist_y" axis="0 1 0" pos="0 0 0.065"/>
        <joint name="spine" type="slide" axis="0 0 1" range="-0.02 0.02"/>
        <geom fromto="0 -0.06 0 0 0.06 0" size="0.06"/>
        <body name="pelvis" pos="0 0 -0.165" quat="1 0 -0.002 0">
          <joint name="pelvis_x" axis="1 0 0" pos="0 0 0.1"/>
          <geom type="ellipsoid" size="0.09 0.14 0.07"/>
          <body name="thigh_r" pos="0 -0.1 -0.04" childclass="limb">
            <joint name="hip_r_x" axis="1 0 0"/>
            <joint name="hip_r_z" class="twist"/>
            <joint name="hip_r_y" axis="0 1 0" pos="0 0 0.01"/>
            <geom fromto="0 0 0 0 0.01 -0.34" size="0.06"/>
            <body name="shin_r" pos="0 0.01 -0.403">
              <joint name="knee_r" pos="0 0 0.02" axis="0 -1 0"/>
              <geom type="cylinder" fromto="0 0 0 0 0 -0.3" size="0.049"/>
              <body name="foot_r" pos="0 0 -0.39">
                <joint name="ankle_r_y" axis="0 1 0" pos="0 0 0.08"/>
                <joint name="ankle_r_x" axis="1 0 0.5" pos="0 0 0.04"/>
                <geom type="box" fromto="-0.07 -0.01 0 0.14 -0.03 0" size="0.027 0.05"/>
                <body name="toes_r" pos="0.15 -0.02 0">
                  <joint name="toes_r" axis="0 1 0"/>
                  <geom type="sphere" size="0.025"/>
                </body>
              </body>
            </body>
          </body>
          <body name="thigh_l" pos="0 0.1 -0.04" childclass="limb">
            <joint name="hip_l_x" axis="-1 0 0"/>
            <joint name="hip_l_z" class="twist" axis="0 0 -1"/>
            <joint name="hip_l_y" axis="0 1 0" pos="0 0 0.01"/>
            <geom fromto="0 0 0 0 -0.01 -0.34" size="0.06"/>
            <body name="shin_l" pos="0 -0.01 -0.403">
              <joint name="knee_l" pos="0 0 0.02" axis="0 -1 0"/>
              <geom fromto="0 0 0 0 0 -0.3" size="0.049"/>
              <body name="foot_l" pos="0 0 -0.39">
                <joint name="ankle_l_y" axis="0 1 0" pos="0 0 0.08"/>
                <joint name="ankle_l_x" axis="1 0 -0.5" pos="0 0 0.04"/>
                <geom type="box" size="0.09 0.03 0.027" pos="0.03 0.02 0"/>
                <body name="toes_l" pos="0.15 0.02 0">
                  <joint name="toes_l" axis="0 1 0"/>
                  <geom type="sphere" size="0.025" group="3" contype="0" conaffinity="0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <contact>
    <exclude body1="waist" body2="thigh_r"/>
  </contact>
  <tendon>
    <fixed name="knees">
      <joint joint="knee_r" coef="1"/>
      <joint joint="knee_l" coef="-1"/>
    </fixed>
  </tendon>
  <actuator>
    <motor name="hip_r" joint="hip_r_y" gear="100"/>
    <position name="knee_l" joint="knee_l" kp="10"/>
  </actuator>
  <sensor>
    <jointpos joint="neck_x"/>
    <framequat objtype="site" objname="imu"/>
  </sensor>
  <keyframe>
    <key name="stand" qpos="0 0 1.4 1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
