<?xml version="1.0"?>
<!-- A rover with a mast and a two-wheel steering linkage (written for overturn's tests), full
     of what other URDF readers add: gazebo and transmission blocks, pybullet's contact, Drake's
     namespaced elements and frame, joint_properties, self_collision_checking, MuJoCo's own
     block; mass-0 placeholders (one with a tensor, fixed to the chassis); the right steering
     joint mimics the left one. -->
<robot name="rover" xmlns:drake="http://drake.mit.edu">
  <mujoco><compiler discardvisual="true"/></mujoco>
  <material name="blue"><color rgba="0 0 1 1"/></material>
  <link name="chassis">
    <inertial>
      <origin xyz="0.02 0 0.01" rpy="0 0 0.1"/>
      <mass value="12"/>
      <inertia ixx="0.5" iyy="1.1" izz="1.3" ixy="0.01" ixz="0" iyz="0.02"/>
    </inertial>
    <visual><geometry><box size="1 0.6 0.3"/></geometry><material name="blue"/></visual>
    <collision><geometry><box size="1 0.6 0.3"/></geometry></collision>
    <contact><lateral_friction value="1.0"/></contact>
  </link>
  <link name="imu_mount">
    <inertial>
      <origin xyz="0.1 0.05 0.2"/>
      <mass value="0"/>
      <inertia ixx="0.001" iyy="0.002" izz="0.0025" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="camera_frame">
    <inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="mast">
    <inertial>
      <origin xyz="0 0 0.3"/>
      <mass value="1.5"/>
      <inertia ixx="0.05" iyy="0.05" izz="0.004" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <self_collision_checking><origin xyz="0 0 0"/></self_collision_checking>
  </link>
  <link name="steer_left">
    <inertial>
      <origin xyz="0 0.05 -0.02"/>
      <mass value="0.8"/>
      <inertia ixx="0.004" iyy="0.003" izz="0.005" ixy="0" ixz="0.0005" iyz="0"/>
    </inertial>
  </link>
  <link name="steer_right">
    <inertial>
      <origin xyz="0 -0.05 -0.02"/>
      <mass value="0.8"/>
      <inertia ixx="0.004" iyy="0.003" izz="0.005" ixy="0" ixz="-0.0005" iyz="0"/>
    </inertial>
  </link>
  <joint name="imu_fix" type="fixed">
    <parent link="chassis"/><child link="imu_mount"/>
    <origin xyz="0.3 0 0.15" rpy="0.2 0 0"/>
  </joint>
  <joint name="camera_fix" type="fixed">
    <parent link="mast"/><child link="camera_frame"/>
    <origin xyz="0 0 0.6"/>
  </joint>
  <joint name="mast_tilt" type="revolute">
    <parent link="chassis"/><child link="mast"/>
    <origin xyz="-0.3 0 0.15" rpy="0 0.1 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="5" velocity="1"/>
    <dynamics damping="0.2"/>
    <joint_properties damping="0.2" friction="0"/>
  </joint>
  <joint name="steer_l" type="revolute">
    <parent link="chassis"/><child link="steer_left"/>
    <origin xyz="0.45 0.32 -0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="2" velocity="2"/>
    <safety_controller soft_lower_limit="-0.5" soft_upper_limit="0.5" k_velocity="1"/>
  </joint>
  <joint name="steer_r" type="revolute">
    <parent link="chassis"/><child link="steer_right"/>
    <origin xyz="0.45 -0.32 -0.1" rpy="0 0 0.05"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="2" velocity="2"/>
    <mimic joint="steer_l" multiplier="-0.9" offset="0.02"/>
  </joint>
  <transmission name="tilt_drive">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="mast_tilt"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
  </transmission>
  <gazebo reference="chassis"><material>Gazebo/Blue</material></gazebo>
  <frame name="antenna" link="mast" xyz="0 0 0.7" rpy="0 0 0"/>
  <drake:collision_filter_group name="wheels"><drake:member link="steer_left"/></drake:collision_filter_group>
</robot>
