<?xml version="1.0" ?>
<!-- PUMA 560, six revolute joints, for armtune (SPEC section 10).
     Source of the numbers: the PUMA 560 model of P. Corke's Robotics Toolbox
     (mdl_puma560), which takes the kinematics (standard Denavit-Hartenberg)
     and the link masses, centres of mass and inertias from B. Armstrong,
     O. Khatib, J. Burdick, "The explicit dynamic model and inertial
     parameters of the PUMA 560 arm", IEEE ICRA 1986, pp. 510-518; see also
     P. Corke, B. Armstrong-Helouvry, "A search for consensus among model
     parameters reported for the PUMA 560 robot", IEEE ICRA 1994.
       i   a [m]   d [m]    alpha   m [kg]  r_c (in DH frame i) [m]     Ixx Iyy Izz [kg m^2]
       1   0       0        +pi/2   0       0 0 0                       0 0.35 0
       2   0.4318  0        0       17.4    -0.3638 0.006 0.2275        0.13 0.524 0.539
       3   0.0203  0.15005  -pi/2   4.8     -0.0203 -0.0141 0.070       0.066 0.086 0.0125
       4   0       0.4318   +pi/2   0.82    0 0.019 0                   1.8e-3 1.3e-3 1.8e-3
       5   0       0        -pi/2   0.34    0 0 0                       0.3e-3 0.4e-3 0.3e-3
       6   0       0        0       0.09    0 0 0.032                   0.15e-3 0.15e-3 0.04e-3
     Rigid-body terms only: motor rotor inertia, gearing and friction are not
     modelled. Link 1's mass is not reported (only its inertia about joint 1).
     URDF form of standard DH: joint i rotates about z of DH frame i-1; the
     link after joint i is that frame rotated by q_i, so link i's centre of
     mass and inertia are given through Tz(d_i) Tx(a_i) Rx(alpha_i) (the
     <inertial> origin), and joint i+1 sits at the same transform. "tool" is
     DH frame 6.
     No drive data here: the source gives no torque limits, so every
     <limit effort> is 0 (armtune reads effort > 0 as the drive's torque
     limit, SPEC section 11), and the drives' armature and friction are
     [robot] keys of problems/puma560-drives.toml.
-->
<robot name="puma560">
  <link name="base" />
  <joint name="joint1" type="revolute">
    <parent link="base" />
    <child link="link1" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
    <dynamics damping="4.582353177300508" friction="33.809854469874367" />
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="1.1663509800093072e-06" />
      <inertia ixx="0.22215166115257035" ixy="-0" ixz="-0" iyy="0.22215166115257035" iyz="4.5321794742368967e-17" izz="0.44430291408229772" />
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1" />
    <child link="link2" />
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
    <dynamics damping="7.552846009928488" friction="13.826805941600146" />
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.078017290831179656 0.0061336467602017128 0.22928802182782879" rpy="0 0 0" />
      <mass value="20.098932308654909" />
      <inertia ixx="0.16416438674813394" ixy="-0.0021508141020210193" ixz="0.016853849889997219" iyy="0.6716151752016406" iyz="0.00098979064402980599" izz="0.69485952679632534" />
    </inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2" />
    <child link="link3" />
    <origin xyz="0.4318 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
    <dynamics damping="3.210347718618785" friction="8.2384004290191832" />
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="-0.00075253074829481051 0.071865255504111006 0.17056036748019712" rpy="0 0 0" />
      <mass value="5.2186235269146772" />
      <inertia ixx="0.073124744701587224" ixy="-0.012259753468486298" ixz="-2.2438910651844139e-05" iyy="0.01448976125242879" iyz="-4.9647505083183496e-05" izz="0.087603344215046244" />
    </inertial>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3" />
    <child link="link4" />
    <origin xyz="0.0203 0 0.15005" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
    <dynamics damping="0.30731939370879924" friction="1.4005459318997269" />
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="3.5062603283893155e-05 0.0070183410237843078 0.4544430494163319" rpy="0 0 0" />
      <mass value="0.99991223735420443" />
      <inertia ixx="0.0043589201117423537" ixy="-0.00087253461759305483" ixz="-0.00053183082805612059" iyy="0.0019866540558823587" iyz="-0.0016668508001450588" izz="0.0035372632834182165" />
    </inertial>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4" />
    <child link="link5" />
    <origin xyz="0 0 0.4318" rpy="1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
    <dynamics damping="0.33388219947073239" friction="1.1173289762262173" />
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0.0015074202860359013 0.0028864832171230925 0.014139172649202244" rpy="0 0 0" />
      <mass value="0.50692260245796916" />
      <inertia ixx="0.00033898513870604565" ixy="-6.1517309215573123e-05" ixz="-7.2410988937659959e-05" iyy="0.00039957108310549415" iyz="-5.2462100717938899e-05" izz="0.00039497557315314126" />
    </inertial>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5" />
    <child link="link6" />
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
    <dynamics damping="0.17729019520855085" friction="0.72401195961695441" />
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="-0.010890979482802366 -0.0020194292127554431 0.0065504345706096654" rpy="0 0 0" />
      <mass value="0.13956659107120173" />
      <inertia ixx="0.000199141313812932" ixy="7.3835549701871397e-05" ixz="-7.1460034726515863e-05" iyy="0.00022444106749068372" iyz="7.4807446852367355e-05" izz="0.00017763089682625111" />
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link6" />
    <child link="tool" />
    <origin xyz="0 0 0" rpy="0 0 0" />
  </joint>
  <link name="tool" />
</robot>
