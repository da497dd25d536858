<!-- aeroarm's planar aerial manipulator as an MJCF model, for the peer comparison
     (benches/peers/run.sh). The paper's plane (x, y) is MuJoCo's (x, z); gravity is -z.
     Joints, in aeroarm's order q = [x, y, theta, d_m, d_e]: slide x, slide z, hinge theta about
     -y (so theta > 0 turns the body x axis up, as in aeroarm), then the arm: d_m slides the link
     along the body vertical from the arm base [r, -h] = [0.15, 0], d_e slides the effector along
     the body x axis. Point masses as in aeroarm's full model: M = 1.8 kg at the c.g. with
     J_uav = 0.019 kg m^2, m_m = 0.01 kg at O_m with J_m = 1e-4, m_e = 0.1 kg at O_e with J_e = 1e-4
     (only the inertia about the hinge axis matters: the bodies never rotate about another axis).
     Inputs u = [T, F, f_m, f_e]: thrust along the body vertical through the c.g., flap force along
     the body x axis at [0, -c] = [0, -0.2] (torque F c), and the two joint forces. The wall is not
     geometry: the drivers apply the Kelvin-Voigt force to the effector (xfrc_applied). -->
<mujoco model="aeroarm_planar">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="1e-4" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable" constraint="disable"/>
  </option>
  <worldbody>
    <body name="uav" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 0 1"/>
      <joint name="theta" type="hinge" axis="0 -1 0"/>
      <inertial pos="0 0 0" mass="1.8" diaginertia="0.019 0.019 0.019"/>
      <site name="cg" pos="0 0 0"/>
      <site name="flap" pos="0 0 -0.2"/>
      <body name="link" pos="0.15 0 0">
        <joint name="d_m" type="slide" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="0.01" diaginertia="1e-4 1e-4 1e-4"/>
        <body name="effector" pos="0 0 0">
          <joint name="d_e" type="slide" axis="1 0 0"/>
          <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
          <site name="effector" pos="0 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <general name="T" site="cg" gear="0 0 1 0 0 0"/>
    <general name="F" site="flap" gear="1 0 0 0 0 0"/>
    <general name="f_m" joint="d_m" gear="1"/>
    <general name="f_e" joint="d_e" gear="1"/>
  </actuator>
</mujoco>
