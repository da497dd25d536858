<?xml version="1.0" encoding="utf-8"?>
<!--
  hexacopter370 with the 3-DOF flying_arm_3: eagle-mpc's aerial manipulator
  (P. Marti-Saumell, J. Sola, A. Santamaria-Navarro, J. Andrade-Cetto, "Full-body torque-level
  non-linear model predictive control for aerial manipulation", arXiv:2107.03722, 2021).

  Source: https://github.com/PepMS/example-robot-data, robots/hexacopter370_description/urdf/hexacopter370_flying_arm_3.urdf (commit 07fa32776b4776154cfcf5e212d663257cc49413), BSD-3-Clause.
  Kept as published: every <inertial> (base 1.9828 kg, inertia ~diag(0.0135, 0.0142, 0.0237)
  kg m^2; arm base 0.280 kg; links 0.123 / 0.115 / 0.031 kg), every joint <origin>, <axis>,
  <limit> (efforts 1 / 1 / 0.3 N m, range +-1.6708 rad) and <dynamics damping="0.1"> (the
  friction="0.1" attribute is ignored by aeroarm, as the contract says), the link lengths
  0.132 / 0.075 / 0.05 m and the gripper frame.
  Changed: the <visual> meshes (package:// .dae files, not shipped) are replaced by boxes,
  cylinders and spheres of the links' extent (the base by the source's collision box, the
  rotors by their collision cylinders, r = 0.0889 m), the <collision> and <material> elements
  are dropped. The rotor layout (fixed rotor_i links, 0.185 m from the centre, 0.05 m above
  the base frame, rotor 0 at +30 deg) is the source's; the thrust, spin and drag of each rotor are
  the scenario's [[rotors]] table, not part of the URDF.
  The end effector is the link "flying_arm_3__gripper" (0.05 m past joint 3, 0.01 m below).
-->
<robot name="hexacopter370_flying_arm_3">

  <link name="hexacopter370__base_link">
    <inertial>
      <mass value="1.9828" />
      <origin xyz="0 0 0" />
      <inertia ixx="0.0134943" ixy="-9.6E-06" ixz="2.82E-05" iyy="0.0141622" iyz="-7.9E-06" izz="0.0237319" />
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0" />
      <geometry>
        <box size="0.4 0.4 0.2" />
      </geometry>
    </visual>
  </link>

  <joint name="hexacopter370__rotor_0_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0.16021469970004 0.0925 0.05" />
    <parent link="hexacopter370__base_link" />
    <child link="hexacopter370__rotor_0" />
  </joint>
  <link name="hexacopter370__rotor_0">
    <inertial>
      <mass value="0.005" />
      <inertia ixx="9.7499961e-07" ixy="0.0" ixz="0.0" iyy="3.296752847965001e-05" iyz="0.0" izz="3.386752811965e-05" />
    </inertial>
    <visual>
      <geometry>
        <cylinder length="0.005" radius="0.0889" />
      </geometry>
    </visual>
  </link>

  <joint name="hexacopter370__rotor_1_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0.0 0.185 0.05" />
    <parent link="hexacopter370__base_link" />
    <child link="hexacopter370__rotor_1" />
  </joint>
  <link name="hexacopter370__rotor_1">
    <inertial>
      <mass value="0.005" />
      <inertia ixx="9.7499961e-07" ixy="0.0" ixz="0.0" iyy="3.296752847965001e-05" iyz="0.0" izz="3.386752811965e-05" />
    </inertial>
    <visual>
      <geometry>
        <cylinder length="0.005" radius="0.0889" />
      </geometry>
    </visual>
  </link>

  <joint name="hexacopter370__rotor_2_joint" type="fixed">
    <origin rpy="0 0 0" xyz="-0.16021469970004 0.0925 0.05" />
    <parent link="hexacopter370__base_link" />
    <child link="hexacopter370__rotor_2" />
  </joint>
  <link name="hexacopter370__rotor_2">
    <inertial>
      <mass value="0.005" />
      <inertia ixx="9.7499961e-07" ixy="0.0" ixz="0.0" iyy="3.296752847965001e-05" iyz="0.0" izz="3.386752811965e-05" />
    </inertial>
    <visual>
      <geometry>
        <cylinder length="0.005" radius="0.0889" />
      </geometry>
    </visual>
  </link>

  <joint name="hexacopter370__rotor_3_joint" type="fixed">
    <origin rpy="0 0 0" xyz="-0.16021469970004 -0.0925 0.05" />
    <parent link="hexacopter370__base_link" />
    <child link="hexacopter370__rotor_3" />
  </joint>
  <link name="hexacopter370__rotor_3">
    <inertial>
      <mass value="0.005" />
      <inertia ixx="9.7499961e-07" ixy="0.0" ixz="0.0" iyy="3.296752847965001e-05" iyz="0.0" izz="3.386752811965e-05" />
    </inertial>
    <visual>
      <geometry>
        <cylinder length="0.005" radius="0.0889" />
      </geometry>
    </visual>
  </link>

  <joint name="hexacopter370__rotor_4_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0.0 -0.185 0.05" />
    <parent link="hexacopter370__base_link" />
    <child link="hexacopter370__rotor_4" />
  </joint>
  <link name="hexacopter370__rotor_4">
    <inertial>
      <mass value="0.005" />
      <inertia ixx="9.7499961e-07" ixy="0.0" ixz="0.0" iyy="3.296752847965001e-05" iyz="0.0" izz="3.386752811965e-05" />
    </inertial>
    <visual>
      <geometry>
        <cylinder length="0.005" radius="0.0889" />
      </geometry>
    </visual>
  </link>

  <joint name="hexacopter370__rotor_5_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0.16021469970004 -0.0925 0.05" />
    <parent link="hexacopter370__base_link" />
    <child link="hexacopter370__rotor_5" />
  </joint>
  <link name="hexacopter370__rotor_5">
    <inertial>
      <mass value="0.005" />
      <inertia ixx="9.7499961e-07" ixy="0.0" ixz="0.0" iyy="3.296752847965001e-05" iyz="0.0" izz="3.386752811965e-05" />
    </inertial>
    <visual>
      <geometry>
        <cylinder length="0.005" radius="0.0889" />
      </geometry>
    </visual>
  </link>

  <joint name="flying_arm_3__j_base_link" type="fixed">
    <origin rpy="0 0 0" xyz="0.0 0.0 -0.10" />
    <parent link="hexacopter370__base_link" />
    <child link="flying_arm_3__base_link" />
  </joint>
  <link name="flying_arm_3__base_link">
    <inertial>
      <origin rpy="0 0 0" xyz="5.4471E-05 0.00055544 0.0045971" />
      <mass value="0.27973" />
      <inertia ixx="0.00010284" ixy="5.704E-10" ixz="7.6592E-09" iyy="7.9509E-05" iyz="5.7105E-10" izz="9.2151E-05" />
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.01" />
      <geometry>
        <box size="0.05 0.05 0.02" />
      </geometry>
    </visual>
  </link>

  <joint name="flying_arm_3__j_base_link_link_1" type="revolute">
    <origin rpy="1.5708 1.5708 0" xyz="0 0 0" />
    <parent link="flying_arm_3__base_link" />
    <child link="flying_arm_3__link_1" />
    <axis xyz="0 0 1" />
    <limit effort="1" lower="-1.6707963267948966" upper="1.6707963267948966" velocity="10000" />
    <dynamics damping="0.1" friction="0.1" />
  </joint>
  <link name="flying_arm_3__link_1">
    <inertial>
      <origin rpy="0 0 0" xyz="0.097289 5.2467E-05 -0.012147" />
      <mass value="0.12284" />
      <inertia ixx="2.3846E-05" ixy="-5.0883E-13" ixz="3.5276E-06" iyy="0.00021635" iyz="-1.2916E-12" izz="0.00023624" />
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0.066 0 -0.01" />
      <geometry>
        <box size="0.132 0.02 0.02" />
      </geometry>
    </visual>
  </link>

  <joint name="flying_arm_3__j_link_1_link_2" type="revolute">
    <origin rpy="0 0 0" xyz="0.132 0 0" />
    <parent link="flying_arm_3__link_1" />
    <child link="flying_arm_3__link_2" />
    <axis xyz="0 0 1" />
    <limit effort="1" lower="-1.6707963267948966" upper="1.6707963267948966" velocity="10000" />
    <dynamics damping="0.1" friction="0.1" />
  </joint>
  <link name="flying_arm_3__link_2">
    <inertial>
      <origin rpy="0 0 0" xyz="0.043238 2.4308E-05 -0.0087926" />
      <mass value="0.11474" />
      <inertia ixx="1.174E-05" ixy="1.3294E-09" ixz="-2.0499E-06" iyy="4.7747E-05" iyz="-1.6102E-08" izz="5.2344E-05" />
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0.0375 0 -0.01" />
      <geometry>
        <box size="0.075 0.02 0.02" />
      </geometry>
    </visual>
  </link>

  <joint name="flying_arm_3__j_link_2_link_3" type="revolute">
    <origin rpy="0 0 0" xyz="0.075 0 0" />
    <parent link="flying_arm_3__link_2" />
    <child link="flying_arm_3__link_3" />
    <axis xyz="0 0 1" />
    <limit effort="0.3" lower="-1.6707963267948966" upper="1.6707963267948966" velocity="10000" />
    <dynamics damping="0.1" friction="0.1" />
  </joint>
  <link name="flying_arm_3__link_3">
    <inertial>
      <origin rpy="0 0 0" xyz="0.017465 3.6051E-08 -0.011925" />
      <mass value="0.030904" />
      <inertia ixx="1.1642E-05" ixy="1.2728E-11" ixz="-2.021E-11" iyy="2.3435E-05" iyz="-2.6426E-12" izz="1.6394E-05" />
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0.025 0 -0.01" />
      <geometry>
        <box size="0.05 0.015 0.015" />
      </geometry>
    </visual>
  </link>

  <joint name="flying_arm_3__j_link_3_gripper" type="fixed">
    <origin rpy="0 0 0" xyz="0.05 0 -0.01" />
    <parent link="flying_arm_3__link_3" />
    <child link="flying_arm_3__gripper" />
  </joint>
  <link name="flying_arm_3__gripper">
    <inertial>
      <origin rpy="0 0 0" xyz="0.0 0.0 0.0" />
      <mass value="0.0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
    <visual>
      <geometry>
        <sphere radius="0.008" />
      </geometry>
    </visual>
  </link>

</robot>
