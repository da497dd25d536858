<?xml version="1.0" encoding="utf-8"?>
<!--
  A quadrotor with a 2-DOF revolute arm: the 3DR Iris quadrotor (PX4's simulation model) carrying
  the first two joints of eagle-mpc's flying_arm_3.

  Base and rotors: https://github.com/PepMS/example-robot-data, robots/iris_description/robots/iris_simple.urdf
  (commit 337af330d06185fe4c2804bb995989308fa215f7, BSD-3-Clause): base 1.5 kg, four 0.005 kg rotor
  links at (+-0.13, -+0.22 / +-0.2, 0.023) m (the Iris's asymmetric frame), as published. The base
  inertia is PX4's Iris, diag(0.029125, 0.029125, 0.055225) kg m^2
  (https://github.com/PX4/PX4-SITL_gazebo-classic, models/iris/iris.sdf.jinja, commit
  032df71ebd8a0be93c4c74bd680853332d66f758, BSD-3-Clause), not iris_simple's diag(0.0347563,
  0.0458929, 0.0977): that one breaks the triangle inequality (0.0348 + 0.0459 < 0.0977, no body
  has these principal moments), which aeroarm and MuJoCo reject.
  Arm: https://github.com/PepMS/example-robot-data, robots/hexacopter370_description/urdf/hexacopter370_flying_arm_3.urdf (commit 07fa32776b4776154cfcf5e212d663257cc49413): the flying_arm_3 base link (0.280 kg, 0.10 m below the base frame), link_1
  (0.123 kg, 0.132 m) and link_2 (0.115 kg, 0.075 m) with their joints (effort 1 N m, damping 0.1,
  range +-1.6708 rad), as published; link_3 and its joint are left out, and the end effector
  "flying_arm_2__gripper" is a massless frame at the tip of link_2 (0.075 m along it, 0.01 m
  below, as the source's gripper sits on link_3).
  This combination is aeroarm's (no published vehicle flies exactly this); the meshes are replaced by
  boxes, cylinders and spheres, <collision> and <material> dropped. Thrust, spin and drag of the
  rotors are the scenario's [[rotors]] table.
-->
<robot name="iris_flying_arm_2">
  <link name="base_link">
    <inertial>
      <mass value="1.5" />
      <origin rpy="0  0  0" xyz="0  0  0" />
      <inertia ixx="0.029125" ixy="0.0" ixz="0.0" iyy="0.029125" iyz="0.0" izz="0.055225" />
    </inertial>
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0" />
      <geometry>
        <box size="0.47 0.47 0.11" />
      </geometry>
    </visual>
  </link>

  <joint name="rotor_0_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0.13 -0.22 0.023" />
    <parent link="base_link" />
    <child link="rotor_0" />
  </joint>
  <link name="rotor_0">
    <inertial>
      <mass value="0.005" />
      <inertia ixx="9.75e-07" ixy="0.0" ixz="0.0" iyy="0.000273104" iyz="0.0" izz="0.000274004" />
    </inertial>
    <visual>
      <geometry>
        <cylinder length="0.005" radius="0.128" />
      </geometry>
    </visual>
  </link>

  <joint name="rotor_1_joint" type="fixed">
    <origin rpy="0 0 0" xyz="-0.13 0.2 0.023" />
    <parent link="base_link" />
    <child link="rotor_1" />
  </joint>
  <link name="rotor_1">
    <inertial>
      <mass value="0.005" />
      <inertia ixx="9.75e-07" ixy="0.0" ixz="0.0" iyy="0.000273104" iyz="0.0" izz="0.000274004" />
    </inertial>
    <visual>
      <geometry>
        <cylinder length="0.005" radius="0.128" />
      </geometry>
    </visual>
  </link>

  <joint name="rotor_2_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0.13 0.22 0.023" />
    <parent link="base_link" />
    <child link="rotor_2" />
  </joint>
  <link name="rotor_2">
    <inertial>
      <mass value="0.005" />
      <inertia ixx="9.75e-07" ixy="0.0" ixz="0.0" iyy="0.000273104" iyz="0.0" izz="0.000274004" />
    </inertial>
    <visual>
      <geometry>
        <cylinder length="0.005" radius="0.128" />
      </geometry>
    </visual>
  </link>

  <joint name="rotor_3_joint" type="fixed">
    <origin rpy="0 0 0" xyz="-0.13 -0.2 0.023" />
    <parent link="base_link" />
    <child link="rotor_3" />
  </joint>
  <link name="rotor_3">
    <inertial>
      <mass value="0.005" />
      <inertia ixx="9.75e-07" ixy="0.0" ixz="0.0" iyy="0.000273104" iyz="0.0" izz="0.000274004" />
    </inertial>
    <visual>
      <geometry>
        <cylinder length="0.005" radius="0.128" />
      </geometry>
    </visual>
  </link>

  <joint name="flying_arm_3__j_base_link" type="fixed">
    <origin rpy="0 0 0" xyz="0.0 0.0 -0.10" />
    <parent link="base_link" />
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

  <joint name="flying_arm_2__j_link_2_gripper" type="fixed">
    <origin rpy="0 0 0" xyz="0.075 0 -0.01" />
    <parent link="flying_arm_3__link_2" />
    <child link="flying_arm_2__gripper" />
  </joint>
  <link name="flying_arm_2__gripper">
    <visual>
      <geometry>
        <sphere radius="0.008" />
      </geometry>
    </visual>
  </link>

</robot>
