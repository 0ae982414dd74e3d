<?xml version="1.0"?>
<!--
KUKA LBR iiwa 14 R820 with a two-finger gripper, for nsmbs_jax.
Arm kinematics (joint origins, axes, limits), link masses and inertias: pybullet_data/kuka_iiwa/model.urdf
(the arm the paper used). Gripper: the reference's kuka_gripper_end_effector.sdf (grab-babling, yakumo),
joint by joint: finger pivots 0.089 m above link 7 and 0.024 m to the side of the flange axis, fingers
and tips rotating about y with the SDF's ranges and efforts (10 N m), its masses (base 1.2 kg, fingers
0.1, finger bases and tips 0.2), the tool point (end_effector_link) 0.195 m above the gripper base.
The finger bases and tips are convex meshes there (finger_base_*.stl, finger_tip_*.stl): here one box
each, whose inner face (towards the object) is the mesh hull's plus Bullet's collision margin on a
mesh (0.9 mm: the reference's mug rests that far above its mesh's bottom), and whose outer face is the
mesh's median outer extent. The SDF's gripper base has no collision shape; here it keeps its 5 x 5 x 10 cm box.
Collision shapes are primitives: cylinders here become capsules of the same overall length in the
project's URDF->MJCF converter; boxes stay boxes. Arm joint efforts are the reference's (grab-babling
kuka_grasping.py: 50 N m, J1 100, J6 1), not model.urdf's 300.
-->
<robot name="kuka_iiwa14">
  <link name="world_mount">
  </link>
  <joint name="mount_fixed" type="fixed">
    <parent link="world_mount"/><child link="lbr_iiwa_link_0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="lbr_iiwa_link_0">
    <inertial><origin xyz="-0.1 0 0.07" rpy="0 0 0"/><mass value="5"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/></inertial>
    <collision><origin xyz="0 0 0.07" rpy="0 -0 0"/><geometry><cylinder radius="0.1" length="0.3"/></geometry></collision>
    <visual><origin xyz="0 0 0.07" rpy="0 -0 0"/><geometry><cylinder radius="0.1" length="0.3"/></geometry></visual>
  </link>
  <joint name="J0" type="revolute">
    <parent link="lbr_iiwa_link_0"/><child link="lbr_iiwa_link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705973" upper="2.96705973" effort="50" velocity="10"/>
  </joint>
  <link name="lbr_iiwa_link_1">
    <inertial><origin xyz="0 -0.03 0.12" rpy="0 0 0"/><mass value="4"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.09" iyz="0" izz="0.02"/></inertial>
    <collision><origin xyz="0 0 0.07" rpy="0 -0 0"/><geometry><cylinder radius="0.075" length="0.29"/></geometry></collision>
    <visual><origin xyz="0 0 0.07" rpy="0 -0 0"/><geometry><cylinder radius="0.075" length="0.29"/></geometry></visual>
  </link>
  <joint name="J1" type="revolute">
    <parent link="lbr_iiwa_link_1"/><child link="lbr_iiwa_link_2"/>
    <origin xyz="0 0 0.2025" rpy="1.5708 0 3.14159"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951" upper="2.0943951" effort="100" velocity="10"/>
  </joint>
  <link name="lbr_iiwa_link_2">
    <inertial><origin xyz="0.0003 0.059 0.042" rpy="0 0 0"/><mass value="4"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.044"/></inertial>
    <collision><origin xyz="0 0.08 0" rpy="-1.5708 -0 0"/><geometry><cylinder radius="0.075" length="0.31"/></geometry></collision>
    <visual><origin xyz="0 0.08 0" rpy="-1.5708 -0 0"/><geometry><cylinder radius="0.075" length="0.31"/></geometry></visual>
  </link>
  <joint name="J2" type="revolute">
    <parent link="lbr_iiwa_link_2"/><child link="lbr_iiwa_link_3"/>
    <origin xyz="0 0.2045 0" rpy="1.5708 0 3.14159"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705973" upper="2.96705973" effort="50" velocity="10"/>
  </joint>
  <link name="lbr_iiwa_link_3">
    <inertial><origin xyz="0 0.03 0.13" rpy="0 0 0"/><mass value="3"/><inertia ixx="0.08" ixy="0" ixz="0" iyy="0.075" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 0.08" rpy="0 -0 0"/><geometry><cylinder radius="0.07" length="0.3"/></geometry></collision>
    <visual><origin xyz="0 0 0.08" rpy="0 -0 0"/><geometry><cylinder radius="0.07" length="0.3"/></geometry></visual>
  </link>
  <joint name="J3" type="revolute">
    <parent link="lbr_iiwa_link_3"/><child link="lbr_iiwa_link_4"/>
    <origin xyz="0 0 0.2155" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951" upper="2.0943951" effort="50" velocity="10"/>
  </joint>
  <link name="lbr_iiwa_link_4">
    <inertial><origin xyz="0 0.067 0.034" rpy="0 0 0"/><mass value="2.7"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.029"/></inertial>
    <collision><origin xyz="0 0.07 0" rpy="-1.5708 -0 0"/><geometry><cylinder radius="0.07" length="0.28"/></geometry></collision>
    <visual><origin xyz="0 0.07 0" rpy="-1.5708 -0 0"/><geometry><cylinder radius="0.07" length="0.28"/></geometry></visual>
  </link>
  <joint name="J4" type="revolute">
    <parent link="lbr_iiwa_link_4"/><child link="lbr_iiwa_link_5"/>
    <origin xyz="0 0.1845 0" rpy="-1.5708 3.14159 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705973" upper="2.96705973" effort="50" velocity="10"/>
  </joint>
  <link name="lbr_iiwa_link_5">
    <inertial><origin xyz="0.0001 0.021 0.076" rpy="0 0 0"/><mass value="1.7"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.005"/></inertial>
    <collision><origin xyz="0 0 0.075" rpy="0 -0 0"/><geometry><cylinder radius="0.065" length="0.28"/></geometry></collision>
    <visual><origin xyz="0 0 0.075" rpy="0 -0 0"/><geometry><cylinder radius="0.065" length="0.28"/></geometry></visual>
  </link>
  <joint name="J5" type="revolute">
    <parent link="lbr_iiwa_link_5"/><child link="lbr_iiwa_link_6"/>
    <origin xyz="0 0 0.2155" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951" upper="2.0943951" effort="50" velocity="10"/>
  </joint>
  <link name="lbr_iiwa_link_6">
    <inertial><origin xyz="0 0.0006 0.0004" rpy="0 0 0"/><mass value="1.8"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.0047"/></inertial>
    <collision><origin xyz="0 0.015 0" rpy="-1.5708 -0 0"/><geometry><cylinder radius="0.065" length="0.16"/></geometry></collision>
    <visual><origin xyz="0 0.015 0" rpy="-1.5708 -0 0"/><geometry><cylinder radius="0.065" length="0.16"/></geometry></visual>
  </link>
  <joint name="J6" type="revolute">
    <parent link="lbr_iiwa_link_6"/><child link="lbr_iiwa_link_7"/>
    <origin xyz="0 0.081 0" rpy="-1.5708 3.14159 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05432619" upper="3.05432619" effort="1" velocity="10"/>
  </joint>
  <link name="lbr_iiwa_link_7">
    <inertial><origin xyz="0 0 0.02" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision><origin xyz="0 0 0.015" rpy="0 -0 0"/><geometry><cylinder radius="0.045" length="0.12"/></geometry></collision>
    <visual><origin xyz="0 0 0.015" rpy="0 -0 0"/><geometry><cylinder radius="0.045" length="0.12"/></geometry></visual>
  </link>
  <link name="gripper_base">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.2"/><inertia ixx="0.00125" ixy="0" ixz="0" iyy="0.00125" iyz="0" izz="0.0005"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.1"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.1"/></geometry></visual>
  </link>
  <joint name="gripper_to_arm" type="fixed">
    <parent link="lbr_iiwa_link_7"/><child link="gripper_base"/>
    <origin xyz="0 0 0.044" rpy="0 -0 0"/>
  </joint>
  <link name="grasp_point">
  </link>
  <joint name="grasp_point_fixed" type="fixed">
    <parent link="gripper_base"/><child link="grasp_point"/>
    <origin xyz="0 0 0.195" rpy="0 0 0"/>
  </joint>
  <link name="left_finger">
    <inertial><origin xyz="0 0 0.04" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="5.41667e-05" ixy="0" ixz="0" iyy="5.41667e-05" iyz="0" izz="1.66667e-06"/></inertial>
    <collision><origin xyz="0 0 0.04" rpy="0 0 0"/><geometry><box size="0.01 0.01 0.08"/></geometry></collision>
    <visual><origin xyz="0 0 0.04" rpy="0 0 0"/><geometry><box size="0.01 0.01 0.08"/></geometry></visual>
  </link>
  <joint name="base_left_finger_joint" type="revolute">
    <parent link="gripper_fingers"/><child link="left_finger"/>
    <origin xyz="0 0.024 0.045" rpy="0 -0.05 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="-0.05" effort="10" velocity="1"/>
  </joint>
  <link name="left_finger_base">
    <inertial><origin xyz="0 0 0.03" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="8.83333e-05" ixy="0" ixz="0" iyy="8.40667e-05" iyz="0" izz="9.06667e-06"/></inertial>
    <collision><origin xyz="-0.0027 -0.0021 0.030" rpy="0 0 0"/><geometry><box size="0.0306 0.0212 0.068"/></geometry></collision>
    <visual><origin xyz="-0.0027 -0.0021 0.030" rpy="0 0 0"/><geometry><box size="0.0306 0.0212 0.068"/></geometry></visual>
  </link>
  <joint name="left_finger_base_joint" type="fixed">
    <parent link="left_finger"/><child link="left_finger_base"/>
    <origin xyz="-0.000995418 0 0.0801499" rpy="0 -0.25 0"/>
  </joint>
  <link name="left_finger_tip">
    <inertial><origin xyz="0 0 0.026" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="5.70833e-05" ixy="0" ixz="0" iyy="5.20833e-05" iyz="0" izz="8.33333e-06"/></inertial>
    <collision><origin xyz="-0.00095 -0.00225 0.02575" rpy="0 0 0"/><geometry><box size="0.0171 0.0189 0.0515"/></geometry></collision>
    <visual><origin xyz="-0.00095 -0.00225 0.02575" rpy="0 0 0"/><geometry><box size="0.0171 0.0189 0.0515"/></geometry></visual>
  </link>
  <joint name="left_base_tip_joint" type="revolute">
    <parent link="left_finger_base"/><child link="left_finger_tip"/>
    <origin xyz="0.00340117 0 0.061753" rpy="0 0.5 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="0.1" effort="10" velocity="1"/>
  </joint>
  <link name="right_finger">
    <inertial><origin xyz="0 0 0.04" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="5.41667e-05" ixy="0" ixz="0" iyy="5.41667e-05" iyz="0" izz="1.66667e-06"/></inertial>
    <collision><origin xyz="0 0 0.04" rpy="0 0 0"/><geometry><box size="0.01 0.01 0.08"/></geometry></collision>
    <visual><origin xyz="0 0 0.04" rpy="0 0 0"/><geometry><box size="0.01 0.01 0.08"/></geometry></visual>
  </link>
  <joint name="base_right_finger_joint" type="revolute">
    <parent link="gripper_fingers"/><child link="right_finger"/>
    <origin xyz="0 0.024 0.045" rpy="0 0.05 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.05" upper="0.5" effort="10" velocity="1"/>
  </joint>
  <link name="right_finger_base">
    <inertial><origin xyz="0 0 0.03" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="8.83333e-05" ixy="0" ixz="0" iyy="8.40667e-05" iyz="0" izz="9.06667e-06"/></inertial>
    <collision><origin xyz="0.0012 -0.0040 0.030" rpy="0 0 0"/><geometry><box size="0.0306 0.0217 0.068"/></geometry></collision>
    <visual><origin xyz="0.0012 -0.0040 0.030" rpy="0 0 0"/><geometry><box size="0.0306 0.0217 0.068"/></geometry></visual>
  </link>
  <joint name="right_finger_base_joint" type="fixed">
    <parent link="right_finger"/><child link="right_finger_base"/>
    <origin xyz="0.000995418 0 0.0801499" rpy="0 0.25 0"/>
  </joint>
  <link name="right_finger_tip">
    <inertial><origin xyz="0 0 0.026" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="5.70833e-05" ixy="0" ixz="0" iyy="5.20833e-05" iyz="0" izz="8.33333e-06"/></inertial>
    <collision><origin xyz="0.00085 -0.0022 0.02575" rpy="0 0 0"/><geometry><box size="0.0173 0.0189 0.0515"/></geometry></collision>
    <visual><origin xyz="0.00085 -0.0022 0.02575" rpy="0 0 0"/><geometry><box size="0.0173 0.0189 0.0515"/></geometry></visual>
  </link>
  <joint name="right_base_tip_joint" type="revolute">
    <parent link="right_finger_base"/><child link="right_finger_tip"/>
    <origin xyz="-0.00340117 0 0.061753" rpy="0 -0.5 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="0.3" effort="10" velocity="1"/>
  </joint>
  <!-- the fingers' common parent (no geometry): its subtree is what touches the object (the reference's contact links) -->
  <link name="gripper_fingers">
  </link>
  <joint name="gripper_fingers_fixed" type="fixed">
    <parent link="gripper_base"/><child link="gripper_fingers"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
