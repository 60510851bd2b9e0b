<?xml version="1.0"?>
<!-- The paper's parameter set 2 (Table I) written as URDF, in SPEC section 10's
     convention: at q = 0 both links point along +z (straight up), the joint
     axes are +y, and each link's mass is a point at its end (no rotational
     inertia). m = 5 kg, l = 0.34 m for both links. Gravity acts along -z of
     "base". The "tool" link marks the end of link 2 (where compare's payload
     goes). problems/set2-urdf.toml simulates it; it must give the results of
     the built-in model, problems/set2.toml. -->
<robot name="paper_set2">
  <link name="base"/>
  <joint name="joint1" type="continuous">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.34" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="joint2" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.34" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.34" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link2"/>
    <child link="tool"/>
    <origin xyz="0 0 0.34" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
