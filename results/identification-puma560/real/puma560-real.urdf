<?xml version='1.0' encoding='utf-8'?>
<robot name="puma560">
  <link name="base" />
  <joint name="joint1" type="revolute">
    <parent link="base" />
    <child link="link1" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0" />
      <mass value="0.0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.385" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1" />
    <child link="link2" />
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.068 0.006 0.2275" rpy="0 0 0" />
      <mass value="20.01" />
      <inertia ixx="0.14950000000000002" ixy="0.0" ixz="0.0" iyy="0.6026000000000001" iyz="0.0" izz="0.6198500000000001" />
    </inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2" />
    <child link="link3" />
    <origin xyz="0.4318 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0.07 0.16415" rpy="-1.5707963267948966 0 0" />
      <mass value="5.760000000000001" />
      <inertia ixx="0.07920000000000002" ixy="0.0" ixz="0.0" iyy="0.10320000000000001" iyz="0.0" izz="0.015000000000000003" />
    </inertial>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3" />
    <child link="link4" />
    <origin xyz="0.0203 0 0.15005" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 1.163414459e-18 0.4508" rpy="1.5707963267948966 0 0" />
      <mass value="1.025" />
      <inertia ixx="0.00225" ixy="0.0" ixz="0.0" iyy="0.001625" iyz="0.0" izz="0.00225" />
    </inertial>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4" />
    <child link="link5" />
    <origin xyz="0 0 0.4318" rpy="1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0" />
      <mass value="0.44200000000000006" />
      <inertia ixx="0.00039" ixy="0.0" ixz="0.0" iyy="0.0005200000000000001" iyz="0.0" izz="0.00039" />
    </inertial>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5" />
    <child link="link6" />
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.032" rpy="0 0 0" />
      <mass value="0.1215" />
      <inertia ixx="0.0002025" ixy="0.0" ixz="0.0" iyy="0.0002025" iyz="0.0" izz="5.4000000000000005e-05" />
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link6" />
    <child link="tool" />
    <origin xyz="0 0 0" rpy="0 0 0" />
  </joint>
  <link name="tool" />
</robot>