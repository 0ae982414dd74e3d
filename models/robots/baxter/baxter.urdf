<?xml version="1.0"?>
<!--
Rethink Robotics Baxter, left arm live, with the electric parallel gripper, for nsmbs_jax.
Kinematics, limits, masses and inertias of torso, pedestal, head and left arm: Rethink's
baxter_description (baxter_base.urdf.xacro, as shipped converted in robosuite 1.5.2
bullet_data/baxter_description/urdf/baxter_arm.urdf). Collision cylinders and head spheres are the
published ones; torso and pedestal are boxes laid over the convex hulls of the reference's collision
meshes (base_link_collision.DAE, pedestal_link_collision.DAE: Bullet collides a moving link's mesh by
its hull), and the frozen right arm (untucked pose, mirrored) is four capsules.
Electric gripper: the reference's rethink_electric_gripper.xacro with extended_narrow fingers and
basic_soft tips (the authors' grab-babling baxter_description): gripper base 0.025 m above the hand,
prismatic fingers 0 .. 0.020833 m each (100 N), finger mounts in slot 3 (each finger 0.008 m off the
axis; nsmbs_jax.scenes.robots.FingerSlots moves them to the other slots, 0.0095 m apart).
Cylinders become capsules of the same overall length in the project's URDF->MJCF converter.
-->
<robot name="baxter">
  <link name="base">
  </link>
  <link name="torso">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="35.3365"/><inertia ixx="1.84916" ixy="-0.000354" ixz="-0.154188" iyy="1.66267" iyz="0.003292" izz="0.802239"/></inertial>
    <collision><origin xyz="-0.009 0 0.069" rpy="0 0 0"/><geometry><box size="0.418 0.672 0.262"/></geometry></collision>
    <visual><origin xyz="-0.009 0 0.069" rpy="0 0 0"/><geometry><box size="0.418 0.672 0.262"/></geometry></visual>
    <collision><origin xyz="0.005 0 0.4" rpy="0 0 0"/><geometry><box size="0.37 0.452 0.4"/></geometry></collision>
    <visual><origin xyz="0.005 0 0.4" rpy="0 0 0"/><geometry><box size="0.37 0.452 0.4"/></geometry></visual>
    <collision><origin xyz="-0.004 0 0.7375" rpy="0 0 0"/><geometry><box size="0.292 0.164 0.275"/></geometry></collision>
    <visual><origin xyz="-0.004 0 0.7375" rpy="0 0 0"/><geometry><box size="0.292 0.164 0.275"/></geometry></visual>
  </link>
  <joint name="torso_t0" type="fixed">
    <parent link="base"/><child link="torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="pedestal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="60.864"/><inertia ixx="5.06359" ixy="0.00103417" ixz="0.801996" iyy="6.08689" iyz="0.00105311" izz="4.96192"/></inertial>
    <collision><origin xyz="-0.0425 0 -0.712" rpy="0 0 0"/><geometry><box size="0.919 0.832 0.424"/></geometry></collision>
    <visual><origin xyz="-0.0425 0 -0.712" rpy="0 0 0"/><geometry><box size="0.919 0.832 0.424"/></geometry></visual>
    <collision><origin xyz="-0.035 0 -0.39" rpy="0 0 0"/><geometry><box size="0.73 0.66 0.22"/></geometry></collision>
    <visual><origin xyz="-0.035 0 -0.39" rpy="0 0 0"/><geometry><box size="0.73 0.66 0.22"/></geometry></visual>
    <collision><origin xyz="0 0 -0.171" rpy="0 0 0"/><geometry><box size="0.5 0.5 0.218"/></geometry></collision>
    <visual><origin xyz="0 0 -0.171" rpy="0 0 0"/><geometry><box size="0.5 0.5 0.218"/></geometry></visual>
  </link>
  <joint name="pedestal_fixed" type="fixed">
    <parent link="torso"/><child link="pedestal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="head">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.547767"/><inertia ixx="0.004641" ixy="0.000159" ixz="0.000242" iyy="0.003295" iyz="-0.001324" izz="0.003415"/></inertial>
  </link>
  <joint name="head_pan" type="fixed">
    <parent link="torso"/><child link="head"/>
    <origin xyz="0.06 0 0.686" rpy="0 0 0"/>
  </joint>
  <link name="collision_head_link_1">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.0001"/><inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/></inertial>
    <collision><origin xyz="-0.07 -0.04 0" rpy="0 0 0"/><geometry><sphere radius="0.22"/></geometry></collision>
    <visual><origin xyz="-0.07 -0.04 0" rpy="0 0 0"/><geometry><sphere radius="0.22"/></geometry></visual>
  </link>
  <joint name="collision_head_1" type="fixed">
    <parent link="base"/><child link="collision_head_link_1"/>
    <origin xyz="0.11 0 0.75" rpy="0 0 0"/>
  </joint>
  <link name="collision_head_link_2">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.0001"/><inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/></inertial>
    <collision><origin xyz="-0.07 0.04 0" rpy="0 0 0"/><geometry><sphere radius="0.22"/></geometry></collision>
    <visual><origin xyz="-0.07 0.04 0" rpy="0 0 0"/><geometry><sphere radius="0.22"/></geometry></visual>
  </link>
  <joint name="collision_head_2" type="fixed">
    <parent link="base"/><child link="collision_head_link_2"/>
    <origin xyz="0.11 0 0.75" rpy="0 0 0"/>
  </joint>
  <link name="left_arm_mount">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.0001"/><inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/></inertial>
  </link>
  <joint name="left_torso_arm_mount" type="fixed">
    <parent link="torso"/><child link="left_arm_mount"/>
    <origin xyz="0.024645 0.219645 0.118588" rpy="0 0 0.7854"/>
  </joint>
  <link name="left_upper_shoulder">
    <inertial><origin xyz="0.01783 0.00086 0.19127" rpy="0 0 0"/><mass value="5.70044"/><inertia ixx="0.047091" ixy="0.000127876" ixz="0.0061487" iyy="0.0376698" iyz="0.000780869" izz="0.0359599"/></inertial>
    <collision><origin xyz="0 0 0.1361" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.2722"/></geometry></collision>
    <visual><origin xyz="0 0 0.1361" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.2722"/></geometry></visual>
  </link>
  <joint name="left_s0" type="revolute">
    <parent link="left_arm_mount"/><child link="left_upper_shoulder"/>
    <origin xyz="0.055695 0 0.011038" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.70167994" upper="1.70167994" effort="50" velocity="1.5"/>
  </joint>
  <link name="left_lower_shoulder">
    <inertial><origin xyz="0.06845 0.00269 -0.00529" rpy="0 0 0"/><mass value="3.22698"/><inertia ixx="0.0117521" ixy="-0.000300964" ixz="0.00207676" iyy="0.027886" iyz="-0.00018822" izz="0.0207875"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.12"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.12"/></geometry></visual>
  </link>
  <joint name="left_s1" type="revolute">
    <parent link="left_upper_shoulder"/><child link="left_lower_shoulder"/>
    <origin xyz="0.069 0 0.27035" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.147" upper="1.047" effort="100" velocity="1.5"/>
  </joint>
  <link name="left_upper_elbow_visual">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.0001"/><inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/></inertial>
    <collision><origin xyz="0 0 0.1365" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.273"/></geometry></collision>
    <visual><origin xyz="0 0 0.1365" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.273"/></geometry></visual>
  </link>
  <joint name="left_e0_fixed" type="fixed">
    <parent link="left_lower_shoulder"/><child link="left_upper_elbow_visual"/>
    <origin xyz="0.107 0 0" rpy="1.5708 0 1.5708"/>
  </joint>
  <link name="left_upper_elbow">
    <inertial><origin xyz="-0.00276 0.00132 0.18086" rpy="0 0 0"/><mass value="4.31272"/><inertia ixx="0.0266173" ixy="0.000292706" ixz="0.0039219" iyy="0.0284436" iyz="0.00108389" izz="0.0124801"/></inertial>
    <collision><origin xyz="0 0 -0.0535" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.107"/></geometry></collision>
    <visual><origin xyz="0 0 -0.0535" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.107"/></geometry></visual>
  </link>
  <joint name="left_e0" type="revolute">
    <parent link="left_lower_shoulder"/><child link="left_upper_elbow"/>
    <origin xyz="0.102 0 0" rpy="1.5708 0 1.5708"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05417994" upper="3.05417994" effort="50" velocity="1.5"/>
  </joint>
  <link name="left_lower_elbow">
    <inertial><origin xyz="0.02611 0.00159 -0.01117" rpy="0 0 0"/><mass value="2.07206"/><inertia ixx="0.00711583" ixy="0.000360362" ixz="0.00074595" iyy="0.0131823" iyz="-0.000196634" izz="0.00926852"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.1"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.1"/></geometry></visual>
  </link>
  <joint name="left_e1" type="revolute">
    <parent link="left_upper_elbow"/><child link="left_lower_elbow"/>
    <origin xyz="0.069 0 0.26242" rpy="-1.5708 -1.5708 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="2.618" effort="50" velocity="1.5"/>
  </joint>
  <link name="left_upper_forearm_visual">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.0001"/><inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/></inertial>
    <collision><origin xyz="0 0 0.136" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.272"/></geometry></collision>
    <visual><origin xyz="0 0 0.136" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.272"/></geometry></visual>
  </link>
  <joint name="left_w0_fixed" type="fixed">
    <parent link="left_lower_elbow"/><child link="left_upper_forearm_visual"/>
    <origin xyz="0.088 0 0" rpy="1.5708 0 1.5708"/>
  </joint>
  <link name="left_upper_forearm">
    <inertial><origin xyz="-0.00168 0.0046 0.13952" rpy="0 0 0"/><mass value="2.24665"/><inertia ixx="0.0166774" ixy="0.000184037" ixz="0.000186576" iyy="0.0167546" iyz="-0.000647324" izz="0.00374631"/></inertial>
    <collision><origin xyz="0 0 -0.044" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.088"/></geometry></collision>
    <visual><origin xyz="0 0 -0.044" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.088"/></geometry></visual>
  </link>
  <joint name="left_w0" type="revolute">
    <parent link="left_lower_elbow"/><child link="left_upper_forearm"/>
    <origin xyz="0.10359 0 0" rpy="1.5708 0 1.5708"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.059" upper="3.059" effort="15" velocity="4"/>
  </joint>
  <link name="left_lower_forearm">
    <inertial><origin xyz="0.06041 0.00697 0.006" rpy="0 0 0"/><mass value="1.60979"/><inertia ixx="0.00387607" ixy="-0.000443848" ixz="-0.00021115" iyy="0.00700538" iyz="0.000153481" izz="0.00552755"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.1"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.1"/></geometry></visual>
  </link>
  <joint name="left_w1" type="revolute">
    <parent link="left_upper_forearm"/><child link="left_lower_forearm"/>
    <origin xyz="0.01 0 0.2707" rpy="-1.5708 -1.5708 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57079633" upper="2.094" effort="15" velocity="4"/>
  </joint>
  <link name="left_wrist">
    <inertial><origin xyz="0.00198 0.00125 0.01855" rpy="0 0 0"/><mass value="0.35093"/><inertia ixx="0.000252892" ixy="5.75311e-06" ixz="-1.59345e-06" iyy="0.00026886" iyz="-5.19818e-06" izz="0.000307412"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.165"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.165"/></geometry></visual>
  </link>
  <joint name="left_w2" type="revolute">
    <parent link="left_lower_forearm"/><child link="left_wrist"/>
    <origin xyz="0.115975 0 0" rpy="1.5708 0 1.5708"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.059" upper="3.059" effort="15" velocity="4"/>
  </joint>
  <link name="left_hand">
    <inertial><origin xyz="0.01093 0.00042 -0.01532" rpy="0 0 0"/><mass value="0.19125"/><inertia ixx="0.00017588" ixy="1.47073e-06" ixz="2.43633e-05" iyy="0.000211664" iyz="1.72689e-06" izz="0.000237454"/></inertial>
    <collision><origin xyz="0 0 -0.0232" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.0464"/></geometry></collision>
    <visual><origin xyz="0 0 -0.0232" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.0464"/></geometry></visual>
  </link>
  <joint name="left_hand" type="fixed">
    <parent link="left_wrist"/><child link="left_hand"/>
    <origin xyz="0 0 0.11355" rpy="0 0 0"/>
  </joint>
  <link name="left_gripper_base">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.000313" ixy="0" ixz="0" iyy="0.000126" iyz="0" izz="0.000313"/></inertial>
    <collision><origin xyz="0 0 0" rpy="-1.5708 3.14159 0"/><geometry><cylinder radius="0.029" length="0.1"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="-1.5708 3.14159 0"/><geometry><cylinder radius="0.029" length="0.1"/></geometry></visual>
  </link>
  <joint name="left_gripper_base" type="fixed">
    <parent link="left_hand"/><child link="left_gripper_base"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
  <link name="left_gripper">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.0001"/><inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/></inertial>
  </link>
  <joint name="left_endpoint" type="fixed">
    <parent link="left_gripper_base"/><child link="left_gripper"/>
    <origin xyz="0 0 0.1327" rpy="0 0 0"/>
  </joint>
  <link name="left_grasp_point">
  </link>
  <joint name="left_grasp_point_fixed" type="fixed">
    <parent link="left_gripper_base"/><child link="left_grasp_point"/>
    <origin xyz="0 0 0.1177" rpy="0 0 0"/>
  </joint>
  <link name="l_gripper_l_finger">
    <inertial><origin xyz="0 0.01725 0.0615" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2.15e-05" ixy="0" ixz="0" iyy="2.13e-05" iyz="0" izz="4.7e-07"/></inertial>
    <collision><origin xyz="0 0.01725 0.0615" rpy="0 0 0"/><geometry><box size="0.01 0.0135 0.1127"/></geometry></collision>
    <visual><origin xyz="0 0.01725 0.0615" rpy="0 0 0"/><geometry><box size="0.01 0.0135 0.1127"/></geometry></visual>
    <collision><origin xyz="-0.005 -0.003 0.0083" rpy="0 0 0"/><geometry><box size="0.01 0.04999 0.017"/></geometry></collision>
    <visual><origin xyz="-0.005 -0.003 0.0083" rpy="0 0 0"/><geometry><box size="0.01 0.04999 0.017"/></geometry></visual>
  </link>
  <joint name="l_gripper_l_finger_joint" type="prismatic">
    <parent link="left_gripper_base"/><child link="l_gripper_l_finger"/>
    <origin xyz="0 0.008 0.02" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.020833" effort="100" velocity="0.65"/>
  </joint>
  <link name="l_gripper_l_finger_tip">
    <inertial><origin xyz="0 -0.0045 -0.015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="1.18e-06" ixy="0" ixz="0" iyy="1.35e-06" iyz="0" izz="2.5e-07"/></inertial>
    <collision><origin xyz="0 -0.0045 -0.015" rpy="0 0 0"/><geometry><box size="0.016 0.007 0.037"/></geometry></collision>
    <visual><origin xyz="0 -0.0045 -0.015" rpy="0 0 0"/><geometry><box size="0.016 0.007 0.037"/></geometry></visual>
  </link>
  <joint name="l_gripper_l_finger_tip_joint" type="fixed">
    <parent link="l_gripper_l_finger"/><child link="l_gripper_l_finger_tip"/>
    <origin xyz="0 0.01725 0.1127" rpy="0 0 0"/>
  </joint>
  <link name="l_gripper_r_finger">
    <inertial><origin xyz="0 -0.01725 0.0615" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="2.15e-05" ixy="0" ixz="0" iyy="2.13e-05" iyz="0" izz="4.7e-07"/></inertial>
    <collision><origin xyz="0 -0.01725 0.0615" rpy="0 0 0"/><geometry><box size="0.01 0.0135 0.1127"/></geometry></collision>
    <visual><origin xyz="0 -0.01725 0.0615" rpy="0 0 0"/><geometry><box size="0.01 0.0135 0.1127"/></geometry></visual>
    <collision><origin xyz="0.005 0.003 0.0083" rpy="0 0 0"/><geometry><box size="0.01 0.04999 0.017"/></geometry></collision>
    <visual><origin xyz="0.005 0.003 0.0083" rpy="0 0 0"/><geometry><box size="0.01 0.04999 0.017"/></geometry></visual>
  </link>
  <joint name="l_gripper_r_finger_joint" type="prismatic">
    <parent link="left_gripper_base"/><child link="l_gripper_r_finger"/>
    <origin xyz="0 -0.008 0.02" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.020833" effort="100" velocity="0.65"/>
  </joint>
  <link name="l_gripper_r_finger_tip">
    <inertial><origin xyz="0 0.0045 -0.015" rpy="0 0 0"/><mass value="0.01"/><inertia ixx="1.18e-06" ixy="0" ixz="0" iyy="1.35e-06" iyz="0" izz="2.5e-07"/></inertial>
    <collision><origin xyz="0 0.0045 -0.015" rpy="0 0 0"/><geometry><box size="0.016 0.007 0.037"/></geometry></collision>
    <visual><origin xyz="0 0.0045 -0.015" rpy="0 0 0"/><geometry><box size="0.016 0.007 0.037"/></geometry></visual>
  </link>
  <joint name="l_gripper_r_finger_tip_joint" type="fixed">
    <parent link="l_gripper_r_finger"/><child link="l_gripper_r_finger_tip"/>
    <origin xyz="0 -0.01725 0.1127" rpy="0 0 0"/>
  </joint>
  <link name="right_arm_static">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.0001"/><inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/></inertial>
    <collision><origin xyz="0.0902939 -0.281395 0.264801" rpy="0.163986 0.189411 0.0156117"/><geometry><cylinder radius="0.07" length="0.419016"/></geometry></collision>
    <visual><origin xyz="0.0902939 -0.281395 0.264801" rpy="0.163986 0.189411 0.0156117"/><geometry><cylinder radius="0.07" length="0.419016"/></geometry></visual>
    <collision><origin xyz="0.220495 -0.350201 0.546373" rpy="0.307168 0.59493 0.0948419"/><geometry><cylinder radius="0.065" length="0.500895"/></geometry></collision>
    <visual><origin xyz="0.220495 -0.350201 0.546373" rpy="0.307168 0.59493 0.0948419"/><geometry><cylinder radius="0.065" length="0.500895"/></geometry></visual>
    <collision><origin xyz="0.441664 -0.28689 0.596543" rpy="-2.29064 0.676689 -1.32049"/><geometry><cylinder radius="0.06" length="0.494424"/></geometry></collision>
    <visual><origin xyz="0.441664 -0.28689 0.596543" rpy="-2.29064 0.676689 -1.32049"/><geometry><cylinder radius="0.06" length="0.494424"/></geometry></visual>
    <collision><origin xyz="0.567485 -0.17968 0.340805" rpy="3.12568 0.0537732 2.5663"/><geometry><cylinder radius="0.06" length="0.419525"/></geometry></collision>
    <visual><origin xyz="0.567485 -0.17968 0.340805" rpy="3.12568 0.0537732 2.5663"/><geometry><cylinder radius="0.06" length="0.419525"/></geometry></visual>
  </link>
  <joint name="right_arm_frozen" type="fixed">
    <parent link="torso"/><child link="right_arm_static"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
