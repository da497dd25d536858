<!-- aeroarm's 3-D aerial manipulator (scenario-contract-3d.md, "Full model") as an MJCF model, for
     the 3-D peer comparison (benches/peers/run3d.sh). Frames as in the contract: x forward, y
     left, z up, gravity -z; the body frame FLU at the UAV c.g.
     Joints, in aeroarm's state order: a free joint for the UAV (qpos = [p, quaternion w x y z],
     qvel = [p_dot in the world frame, omega in the body frame]: exactly aeroarm's State3 layout),
     then the arm: d_m slides the link along z_b from the arm base [r, 0, -h] = [0.15, 0, 0]; d_l
     and d_e slide the effector along y_b and x_b (the lateral stage adds no mass). So qpos[7..10]
     = [d_m, d_l, d_e] and qvel[6..9] their rates, aeroarm's order.
     Masses and inertias: the contract's example (Table I extended): M = 1.8 kg at the c.g. with
     J_uav = diag(0.019, 0.019, 0.03), m_m = 0.01 kg at O_m with J_m = 1e-4 I, m_e = 0.1 kg at O_e
     with J_e = 1e-4 I (the link and effector never rotate relative to the body: their inertias
     rotate with it, as in the contract).
     Inputs u = [T, F_x, F_y, tau_z, f_m, f_l, f_e]: thrust along z_b through the c.g., flap forces
     along x_b, y_b at [0, 0, -c] = [0, 0, -0.2], the yaw torque about z_b, the three joint forces.
     No wall, no contact: the free-flight open loop of run3d.sh. -->
<mujoco model="aeroarm_3d">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="1e-4" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable" constraint="disable"/>
  </option>
  <worldbody>
    <body name="uav" pos="0 0 0">
      <freejoint name="uav"/>
      <inertial pos="0 0 0" mass="1.8" diaginertia="0.019 0.019 0.03"/>
      <site name="cg" pos="0 0 0"/>
      <site name="flap" pos="0 0 -0.2"/>
      <body name="link" pos="0.15 0 0">
        <joint name="d_m" type="slide" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="1e-4 1e-4 1e-4"/>
        <body name="effector" pos="0 0 0">
          <joint name="d_l" type="slide" axis="0 1 0"/>
          <joint name="d_e" type="slide" axis="1 0 0"/>
          <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <general name="T" site="cg" gear="0 0 1 0 0 0"/>
    <general name="F_x" site="flap" gear="1 0 0 0 0 0"/>
    <general name="F_y" site="flap" gear="0 1 0 0 0 0"/>
    <general name="tau_z" site="cg" gear="0 0 0 0 0 1"/>
    <general name="f_m" joint="d_m" gear="1"/>
    <general name="f_l" joint="d_l" gear="1"/>
    <general name="f_e" joint="d_e" gear="1"/>
  </actuator>
</mujoco>
