<?xml version="1.0"?>
<!-- PUMA 560, six revolute joints, for armtune (SPEC section 20).
     Source of the numbers: th<?xml version="1.0"?>
<!-- PUMA 560, six revolute joints, for armtune (SPEC section 20).
     Source of the numbers: the PUMA 560 model of P. e-3 0.15e-3 0.04e-3
     Rigid-body terms only: motor roandard DH: joint i rotates about z of DH frame i-1; the
     link after joint i is that frame rotated by q_i, si n okli's centre of
     mass and inertia are given through Tz(d_i) Tx(a_i) Rx(alpha_i) (the
     <inertial> origin), and joint i+1 sits at the same transform. "tool" is
   e PUMA 560 model of P.  DH frame 6. -->
<robot name="puma560">
  <link name="base"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3. e-3 0.15e-3 0.04e-3
     Rigid-body terms only: motor rotor inertia, gearing and friction a1416" upper="3.1416" effort="100" velocity="5"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.35" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="joinииииииииииииииrи