<?xml version="1.0"?>
<!-- A satellite with two hinged solar panels, written for overturn: the body of
     bodies/panels.toml as a URDF (bodies/satellite_urdf.toml schedules its hinges).
     The right panel's joint frame is turned by 90° about z, so its inertial is written in
     that turned frame (x and y exchanged); the sun sensor is a massless leaf (skipped). -->
<robot name="satellite">
  <material name="gold"><color rgba="0.9 0.7 0.2 1"/></material>
  <link name="bus">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="5.76"/>
      <inertia ixx="2.0928" iyy="2.6111999999999997" izz="0.8639999999999999" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><geometry><box size="1.2 0.6 2.0"/></geometry><material name="gold"/></visual>
    <collision><geometry><box size="1.2 0.6 2.0"/></geometry></collision>
  </link>
  <link name="right_panel">
    <inertial>
      <origin xyz="-0.015 -0.29 0"/>
      <mass value="0.3712"/>
      <inertia ixx="0.08959530666666667" iyy="0.07920170666666668" izz="0.010418346666666665" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><geometry><box size="0.02 0.58 1.6"/></geometry></visual>
  </link>
  <link name="left_panel">
    <inertial>
      <origin xyz="-0.29 -0.015 0"/>
      <mass value="0.3712"/>
      <inertia ixx="0.07920170666666668" iyy="0.08959530666666667" izz="0.010418346666666665" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="sun_sensor"/>
  <joint name="right_hinge" type="revolute">
    <parent link="bus"/>
    <child link="right_panel"/>
    <origin xyz="0.6 0.3 0" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="1" velocity="1"/>
  </joint>
  <joint name="left_hinge" type="continuous">
    <parent link="bus"/>
    <child link="left_panel"/>
    <origin xyz="-0.6 0.3 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="sensor_mount" type="fixed">
    <parent link="bus"/>
    <child link="sun_sensor"/>
    <origin xyz="0 0 1.0"/>
  </joint>
  <transmission name="right_drive"><type>transmission_interface/SimpleTransmission</type></transmission>
</robot>
