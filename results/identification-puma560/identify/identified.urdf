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
    <dynamics damping="4.6134511140946337" friction="33.792682472104829" />
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="1.3095014579920317e-06" />
      <inertia ixx="0.26213818644705589" ixy="-0" ixz="-0" iyy="0.26213818644705589" iyz="5.0884302716639616e-17" izz="0.52427591456860156" />
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1" />
    <child link="link2" />
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
    <dynamics damping="7.5494489172488679" friction="13.830570991734044" />
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.075808217530421856 0.0060944442273583085 0.21917180484174942" rpy="0 0 0" />
      <mass value="19.768926917030608" />
      <inertia ixx="0.1622798091153147" ixy="0.0038037494002105343" ixz="0.018003438558029772" iyy="0.64162722106609293" iyz="0.0029200378130774009" izz="0.66182775485217182" />
    </inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2" />
    <child link="link3" />
    <origin xyz="0.4318 0 0" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
    <dynamics damping="3.1757213331738741" friction="8.2865867645654205" />
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="-0.0015095942854992019 0.057780109060962967 0.1774431753586323" rpy="0 0 0" />
      <mass value="5.1430726960794768" />
      <inertia ixx="0.053189157695540945" ixy="0.0030637918934346888" ixz="5.0243646454793504e-06" iyy="0.010575397554958732" iyz="-4.005409919756453e-05" izz="0.063753593329700778" />
    </inertial>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3" />
    <child link="link4" />
    <origin xyz="0.0203 0 0.15005" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
    <dynamics damping="0.29379077414862564" friction="1.4120261806694487" />
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0.00066824357592858282 6.560975985917294e-05 0.43077174238063887" rpy="0 0 0" />
      <mass value="1.067270516251035" />
      <inertia ixx="0.0094816508084458739" ixy="-0.0026051940762986869" ixz="-0.0017236872792090066" iyy="0.013966211373634546" iyz="-0.0035550990729223053" izz="0.0091567343730741425" />
    </inertial>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4" />
    <child link="link5" />
    <origin xyz="0 0 0.4318" rpy="1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
    <dynamics damping="0.35045840629790559" friction="1.0972914571336834" />
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="-0.0036407264275028846 -0.0016148363946746516 0.00028249382440924696" rpy="0 0 0" />
      <mass value="0.3317171058601735" />
      <inertia ixx="0.00025394796190386307" ixy="-0.00014723857607804866" ixz="3.9616001432107981e-05" iyy="0.00042606781751723893" iyz="1.2809242485267191e-05" izz="0.00049588485873018043" />
    </inertial>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5" />
    <child link="link6" />
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.1416" upper="3.1416" effort="0" velocity="5" />
    <dynamics damping="0.19656979269946129" friction="0.70708616664778834" />
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0.0027366209080973043 -0.0018154226580669531 0.0072133008477796839" rpy="0 0 0" />
      <mass value="0.48646141816871852" />
      <inertia ixx="0.0073598286781559018" ixy="0.00094111016412898221" ixz="-0.00033389119747329418" iyy="0.0010282481944839342" iyz="0.002255286709861666" izz="0.0068135553092926269" />
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link6" />
    <child link="tool" />
    <origin xyz="0 0 0" rpy="0 0 0" />
  </joint>
  <link name="tool" />
</robot>
