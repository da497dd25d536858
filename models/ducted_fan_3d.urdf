<?xml version="1.0" encoding="utf-8"?>
<!--
  The paper's ducted fan with its 3-joint prismatic arm, in 3-D (docs/scenario-contract-3d.md,
  crates/core/src/spatial/model.rs: the `full-3d` model), as a URDF: the contract's example
  parameters (Params3::TABLE_I: Table I of Forte, Naldi, Macchelli, Marconi, ICRA 2014, with
  isotropic roll/pitch and J_zz = 0.03 kg m^2; h = 0 m, r = 0.15 m).

  - uav: the base, its frame at the c.g. (the contract's p), M = 1.8 kg, J = diag(0.019, 0.019, 0.03).
  - d_m: prismatic along z_b from the arm base [r, 0, -h]; link: m_m = 0.01 kg at O_m.
  - d_l: prismatic along y_b; lateral: a massless stage (the full-3d model has no mass between
    O_m and O_e).
  - d_e: prismatic along x_b; effector: m_e = 0.1 kg at O_e = O_m + [d_e, d_l, 0].
  The thrust, flaps and yaw torque are not part of a URDF (forces on the base).
  crates/sim/tests/multibody.rs checks that this tree gives the full-3d model's accelerations.
-->
<robot name="ducted_fan_3d">
  <link name="uav">
    <inertial>
      <mass value="1.8"/>
      <inertia ixx="0.019" ixy="0" ixz="0" iyy="0.019" iyz="0" izz="0.03"/>
    </inertial>
    <visual><geometry><cylinder radius="0.15" length="0.3"/></geometry></visual>
  </link>
  <link name="link">
    <inertial>
      <mass value="0.01"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
    <visual><geometry><box size="0.02 0.02 0.02"/></geometry></visual>
  </link>
  <link name="lateral">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="effector">
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
    <visual><geometry><sphere radius="0.02"/></geometry></visual>
  </link>
  <joint name="d_m" type="prismatic">
    <origin xyz="0.15 0 0"/>
    <parent link="uav"/>
    <child link="link"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="d_l" type="prismatic">
    <parent link="link"/>
    <child link="lateral"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="d_e" type="prismatic">
    <parent link="lateral"/>
    <child link="effector"/>
    <axis xyz="1 0 0"/>
  </joint>
</robot>
