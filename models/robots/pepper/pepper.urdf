<?xml version="1.0"?>
<!--
SoftBank Robotics Pepper (1.8a), HipRoll and left arm live, coupled multi-fingered left hand, for nsmbs_jax.
Kinematics, limits, masses and inertias of base, legs, torso and left arm: qibullet robot_data/pepper.urdf
(Softbank's published values). Legs (KneePitch, HipPitch), head and right arm are frozen at their
standing pose and written here as fixed joints; finger joints (LFinger11..LThumb2, 0 .. 0.872665 rad)
are driven together by one hand command as in qibullet's LHand mimic. Finger masses are raised to 5 g
(the published 2 g with 1e-9 inertia is not simulable at a 5 ms step). Collision shapes are primitives;
cylinders become capsules of the same overall length in the project's URDF->MJCF converter. The
palm's four boxes, the phalanges' and the forearm's capsules are fitted by volume overlap to the convex
hulls that Bullet makes of qibullet's meshes (benchmarks/collision_hulls.py gives the overlap).
-->
<robot name="pepper">
  <link name="base_link">
  </link>
  <link name="Tibia">
    <inertial><origin xyz="0.00220451 0 0.082271" rpy="0 0 0"/><mass value="11.6015"/><inertia ixx="0.129229" ixy="-0.000401943" ixz="0.00048556" iyy="0.122839" iyz="-1.01666e-08" izz="0.108168"/></inertial>
    <collision><origin xyz="-0.03 0 -0.2" rpy="0 0 0"/><geometry><box size="0.42 0.46 0.26"/></geometry></collision>
    <visual><origin xyz="-0.03 0 -0.2" rpy="0 0 0"/><geometry><box size="0.42 0.46 0.26"/></geometry></visual>
    <collision><origin xyz="0 0 0.075" rpy="0 -0 0"/><geometry><cylinder radius="0.11" length="0.47"/></geometry></collision>
    <visual><origin xyz="0 0 0.075" rpy="0 -0 0"/><geometry><cylinder radius="0.11" length="0.47"/></geometry></visual>
  </link>
  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_link"/><child link="Tibia"/>
    <origin xyz="0 0 0.334" rpy="0 0 0"/>
  </joint>
  <link name="Pelvis">
    <inertial><origin xyz="0.00237 0 -0.01754" rpy="0 0 0"/><mass value="2.45917"/><inertia ixx="0.034351" ixy="0" ixz="0.000223034" iyy="0.0303122" iyz="-8.37542e-05" izz="0.0143771"/></inertial>
  </link>
  <joint name="KneePitch" type="fixed">
    <parent link="Tibia"/><child link="Pelvis"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="Hip">
    <inertial><origin xyz="0.00032 0 -0.07068" rpy="0 0 0"/><mass value="1.02338"/><inertia ixx="0.00502422" ixy="0" ixz="-2.54911e-05" iyy="0.00640971" iyz="0.000159449" izz="0.00441082"/></inertial>
  </link>
  <joint name="HipPitch" type="fixed">
    <parent link="Pelvis"/><child link="Hip"/>
    <origin xyz="0 0 0.268" rpy="0 0 0"/>
  </joint>
  <link name="torso">
    <inertial><origin xyz="0.00322 0 0.12871" rpy="0 0 0"/><mass value="3.99533"/><inertia ixx="0.0452761" ixy="0" ixz="0.00499091" iyy="0.0432702" iyz="-0.000266886" izz="0.0258881"/></inertial>
    <collision><origin xyz="-0.02 0 0.12" rpy="0 0 0"/><geometry><box size="0.2 0.22 0.26"/></geometry></collision>
    <visual><origin xyz="-0.02 0 0.12" rpy="0 0 0"/><geometry><box size="0.2 0.22 0.26"/></geometry></visual>
  </link>
  <joint name="HipRoll" type="revolute">
    <parent link="Hip"/><child link="torso"/>
    <origin xyz="-2e-05 0 0.079" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.514872" upper="0.514872" effort="10.1884" velocity="2.27032"/>
  </joint>
  <link name="Head">
    <inertial><origin xyz="0.00312 0 0.085" rpy="0 0 0"/><mass value="1.79284"/><inertia ixx="0.006" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.0057"/></inertial>
    <collision><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><sphere radius="0.1"/></geometry></collision>
    <visual><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><sphere radius="0.1"/></geometry></visual>
  </link>
  <joint name="HeadYaw" type="fixed">
    <parent link="torso"/><child link="Head"/>
    <origin xyz="-0.038 0 0.3089" rpy="0 0 0"/>
  </joint>
  <link name="LShoulder">
    <inertial><origin xyz="0.00018 -0.01856 0.00099" rpy="0 0 0"/><mass value="0.3125"/><inertia ixx="0.000361198" ixy="-1.98347e-06" ixz="6.35907e-07" iyy="0.000137229" iyz="-5.68878e-06" izz="0.000399194"/></inertial>
  </link>
  <joint name="LShoulderPitch" type="revolute">
    <parent link="torso"/><child link="LShoulder"/>
    <origin xyz="-0.057 0.14974 0.22582" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.08567" upper="2.08567" effort="5.428" velocity="7.33998"/>
  </joint>
  <link name="LBicep">
    <inertial><origin xyz="0.08151 0.01284 -0.01017" rpy="0 0 0"/><mass value="0.50527"/><inertia ixx="0.000500872" ixy="-3.55918e-05" ixz="8.51263e-05" iyy="0.00126284" iyz="9.06813e-06" izz="0.00115718"/></inertial>
    <collision><origin xyz="0.085 0.0085 0" rpy="-1.5708 1.517 -1.517"/><geometry><cylinder radius="0.045" length="0.220188"/></geometry></collision>
    <visual><origin xyz="0.085 0.0085 0" rpy="-1.5708 1.517 -1.517"/><geometry><cylinder radius="0.045" length="0.220188"/></geometry></visual>
  </link>
  <joint name="LShoulderRoll" type="revolute">
    <parent link="LShoulder"/><child link="LBicep"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.00872665" upper="1.56207" effort="2.666" velocity="9.22756"/>
  </joint>
  <link name="LElbow">
    <inertial><origin xyz="-0.02297 -0.00019 0.00119" rpy="0 0 0"/><mass value="0.27495"/><inertia ixx="0.000122971" ixy="9.86024e-07" ixz="-2.55838e-05" iyy="0.000331766" iyz="-1.98925e-06" izz="0.000303047"/></inertial>
  </link>
  <joint name="LElbowYaw" type="revolute">
    <parent link="LBicep"/><child link="LElbow"/>
    <origin xyz="0.1812 0.015 0.00013" rpy="0 -0.157079 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.08567" upper="2.08567" effort="5.428" velocity="7.33998"/>
  </joint>
  <link name="LForeArm">
    <inertial><origin xyz="0.0593 0.00271 -0.01014" rpy="0 0 0"/><mass value="0.16579"/><inertia ixx="0.00156513" ixy="1.47517e-05" ixz="-6.05746e-05" iyy="0.00173219" iyz="-1.7619e-07" izz="0.000273081"/></inertial>
    <collision><origin xyz="0.0542 0.0005 0.0001" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0340" length="0.1521"/></geometry></collision>
    <visual><origin xyz="0.0542 0.0005 0.0001" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0340" length="0.1521"/></geometry></visual>
  </link>
  <joint name="LElbowRoll" type="revolute">
    <parent link="LElbow"/><child link="LForeArm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.56207" upper="-0.00872665" effort="2.666" velocity="9.22756"/>
  </joint>
  <link name="l_wrist">
    <inertial><origin xyz="0.03536 -0.00072 -0.00207" rpy="0 0 0"/><mass value="0.27555"/><inertia ixx="0.000151643" ixy="1.06629e-05" ixz="2.89509e-06" iyy="0.000431099" iyz="-3.13715e-06" izz="0.000456172"/></inertial>
    <collision><origin xyz="0.0168 -0.0025 -0.0177" rpy="0 0 0"/><geometry><box size="0.0807 0.0623 0.0236"/></geometry></collision>
    <collision><origin xyz="0.0232 -0.0012 0.0116" rpy="0 0 0"/><geometry><box size="0.0934 0.0697 0.0350"/></geometry></collision>
    <collision><origin xyz="0.0816 -0.0051 0.0167" rpy="0 0 0"/><geometry><box size="0.0234 0.0633 0.0186"/></geometry></collision>
    <collision><origin xyz="0.0753 0.0041 0.0042" rpy="0 0 0"/><geometry><box size="0.0106 0.0706 0.0064"/></geometry></collision>
    <visual><origin xyz="0.0168 -0.0025 -0.0177" rpy="0 0 0"/><geometry><box size="0.0807 0.0623 0.0236"/></geometry></visual>
    <visual><origin xyz="0.0232 -0.0012 0.0116" rpy="0 0 0"/><geometry><box size="0.0934 0.0697 0.0350"/></geometry></visual>
    <visual><origin xyz="0.0816 -0.0051 0.0167" rpy="0 0 0"/><geometry><box size="0.0234 0.0633 0.0186"/></geometry></visual>
    <visual><origin xyz="0.0753 0.0041 0.0042" rpy="0 0 0"/><geometry><box size="0.0106 0.0706 0.0064"/></geometry></visual>
  </link>
  <joint name="LWristYaw" type="revolute">
    <parent link="LForeArm"/><child link="l_wrist"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.82387" upper="1.82387" effort="0.2014" velocity="17.3835"/>
  </joint>
  <link name="l_grasp_point">
  </link>
  <joint name="l_grasp_point_fixed" type="fixed">
    <parent link="l_wrist"/><child link="l_grasp_point"/>
    <origin xyz="0.095 0 -0.025" rpy="0 0 0"/>
  </joint>
  <link name="LFinger11_link">
    <inertial><origin xyz="0.008 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="1e-07"/></inertial>
    <collision><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></collision>
    <visual><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></visual>
  </link>
  <joint name="LFinger11" type="revolute">
    <parent link="l_fingers"/><child link="LFinger11_link"/>
    <origin xyz="0.0821 -0.0268 0.004" rpy="1.74402 1.04064 -0.0334335"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.872665" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="LFinger12_link">
    <inertial><origin xyz="0.008 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="1e-07"/></inertial>
    <collision><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></collision>
    <visual><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></visual>
  </link>
  <joint name="LFinger12" type="revolute">
    <parent link="LFinger11_link"/><child link="LFinger12_link"/>
    <origin xyz="0.018 0 0" rpy="0 0 -1.0472"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.872665" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="LFinger13_link">
    <inertial><origin xyz="0.008 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="1e-07"/></inertial>
    <collision><origin xyz="0.0062 0.0009 -0.0001" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0068" length="0.0214"/></geometry></collision>
    <visual><origin xyz="0.0062 0.0009 -0.0001" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0068" length="0.0214"/></geometry></visual>
  </link>
  <joint name="LFinger13" type="revolute">
    <parent link="LFinger12_link"/><child link="LFinger13_link"/>
    <origin xyz="0.018 0 0" rpy="0 0 -1.0472"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.872665" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="LFinger21_link">
    <inertial><origin xyz="0.008 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="1e-07"/></inertial>
    <collision><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></collision>
    <visual><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></visual>
  </link>
  <joint name="LFinger21" type="revolute">
    <parent link="l_fingers"/><child link="LFinger21_link"/>
    <origin xyz="0.0873 -0.0073 0.006" rpy="1.5708 1.0472 -0.061086"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.872665" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="LFinger22_link">
    <inertial><origin xyz="0.008 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="1e-07"/></inertial>
    <collision><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></collision>
    <visual><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></visual>
  </link>
  <joint name="LFinger22" type="revolute">
    <parent link="LFinger21_link"/><child link="LFinger22_link"/>
    <origin xyz="0.018 0 0" rpy="0 0 -1.0472"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.872665" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="LFinger23_link">
    <inertial><origin xyz="0.008 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="1e-07"/></inertial>
    <collision><origin xyz="0.0062 0.0009 -0.0001" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0068" length="0.0214"/></geometry></collision>
    <visual><origin xyz="0.0062 0.0009 -0.0001" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0068" length="0.0214"/></geometry></visual>
  </link>
  <joint name="LFinger23" type="revolute">
    <parent link="LFinger22_link"/><child link="LFinger23_link"/>
    <origin xyz="0.018 0 0" rpy="0 0 -1.0472"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.872665" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="LFinger31_link">
    <inertial><origin xyz="0.008 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="1e-07"/></inertial>
    <collision><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></collision>
    <visual><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></visual>
  </link>
  <joint name="LFinger31" type="revolute">
    <parent link="l_fingers"/><child link="LFinger31_link"/>
    <origin xyz="0.0833 0.0123 0.004" rpy="1.46636 1.04483 -0.029314"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.872665" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="LFinger32_link">
    <inertial><origin xyz="0.008 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="1e-07"/></inertial>
    <collision><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></collision>
    <visual><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></visual>
  </link>
  <joint name="LFinger32" type="revolute">
    <parent link="LFinger31_link"/><child link="LFinger32_link"/>
    <origin xyz="0.018 0 0" rpy="0 0 -1.0472"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.872665" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="LFinger33_link">
    <inertial><origin xyz="0.008 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="1e-07"/></inertial>
    <collision><origin xyz="0.0062 0.0009 -0.0001" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0068" length="0.0214"/></geometry></collision>
    <visual><origin xyz="0.0062 0.0009 -0.0001" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0068" length="0.0214"/></geometry></visual>
  </link>
  <joint name="LFinger33" type="revolute">
    <parent link="LFinger32_link"/><child link="LFinger33_link"/>
    <origin xyz="0.018 0 0" rpy="0 0 -1.0472"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.872665" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="LFinger41_link">
    <inertial><origin xyz="0.008 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="1e-07"/></inertial>
    <collision><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></collision>
    <visual><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></visual>
  </link>
  <joint name="LFinger41" type="revolute">
    <parent link="l_fingers"/><child link="LFinger41_link"/>
    <origin xyz="0.074 0.0309 0" rpy="1.39757 1.04064 0.0683394"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.872665" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="LFinger42_link">
    <inertial><origin xyz="0.008 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="1e-07"/></inertial>
    <collision><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></collision>
    <visual><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></visual>
  </link>
  <joint name="LFinger42" type="revolute">
    <parent link="LFinger41_link"/><child link="LFinger42_link"/>
    <origin xyz="0.018 0 0" rpy="0 0 -1.0472"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.872665" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="LFinger43_link">
    <inertial><origin xyz="0.008 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="1e-07"/></inertial>
    <collision><origin xyz="0.0062 0.0009 -0.0001" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0068" length="0.0214"/></geometry></collision>
    <visual><origin xyz="0.0062 0.0009 -0.0001" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0068" length="0.0214"/></geometry></visual>
  </link>
  <joint name="LFinger43" type="revolute">
    <parent link="LFinger42_link"/><child link="LFinger43_link"/>
    <origin xyz="0.018 0 0" rpy="0 0 -1.0472"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.872665" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="LThumb1_link">
    <inertial><origin xyz="0.01 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="1e-07"/></inertial>
    <collision><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></collision>
    <visual><origin xyz="0.0077 0.0015 -0.0002" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0072" length="0.0235"/></geometry></visual>
  </link>
  <joint name="LThumb1" type="revolute">
    <parent link="l_fingers"/><child link="LThumb1_link"/>
    <origin xyz="0.0482 -0.0357 -0.0199" rpy="-2.55836 0.80626 0.533978"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.872665" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="LThumb2_link">
    <inertial><origin xyz="0.01 0 0" rpy="0 0 0"/><mass value="0.005"/><inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="1e-07"/></inertial>
    <collision><origin xyz="0.0062 0.0009 -0.0001" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0068" length="0.0214"/></geometry></collision>
    <visual><origin xyz="0.0062 0.0009 -0.0001" rpy="0 1.5708 0"/><geometry><cylinder radius="0.0068" length="0.0214"/></geometry></visual>
  </link>
  <joint name="LThumb2" type="revolute">
    <parent link="LThumb1_link"/><child link="LThumb2_link"/>
    <origin xyz="0.022 0 0" rpy="0 0 -1.0472"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.872665" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="right_arm_static">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.0001"/><inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/></inertial>
    <collision><origin xyz="-0.0435 -0.17 0.025" rpy="3.11303 0.0769591 2.43108"/><geometry><cylinder radius="0.045" length="0.441182"/></geometry></collision>
    <visual><origin xyz="-0.0435 -0.17 0.025" rpy="3.11303 0.0769591 2.43108"/><geometry><cylinder radius="0.045" length="0.441182"/></geometry></visual>
  </link>
  <joint name="right_arm_frozen" type="fixed">
    <parent link="torso"/><child link="right_arm_static"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- the fingers' common parent (no geometry): its subtree is what touches the object (the reference's contact links) -->
  <link name="l_fingers">
  </link>
  <joint name="l_fingers_fixed" type="fixed">
    <parent link="l_wrist"/><child link="l_fingers"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
