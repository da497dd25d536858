/* The 3-D open-loop case of benches/peers/run3d.sh, shared by name with its aeroarm driver
 * (crates/sim/benches/peer3d.rs, which reads the numbers from this file): the contract's example vehicle
 * (aeroarm_3d.xml) in free flight, tumbling slowly with all three joints moving, under seven
 * constant inputs. State in aeroarm's State3 order = MuJoCo's [qpos (10), qvel (9)]. */
#ifndef OPEN_LOOP_3D_H
#define OPEN_LOOP_3D_H

/* p [m], quaternion [w x y z] of ZYX Euler (roll, pitch, yaw) = (0.1, -0.05, 0.2) rad, joints
 * [d_m, d_l, d_e] [m]; p_dot (world) [m/s], omega (body) [rad/s], joint rates [m/s]. */
static const double X0_3D[19] = {
    0.0, 0.0, 1.0,
    0.9933254083431278, 0.052206398569814925, -0.019853396828187694, 0.1009206010817947,
    0.0, 0.02, 0.05,
    0.1, -0.05, 0.0,
    0.2, -0.1, 0.3,
    0.0, 0.01, 0.0,
};

/* u = [T, F_x, F_y, tau_z, f_m, f_l, f_e] [N, N, N, N m, N, N, N] */
static const double U_3D[7] = {19.0, 0.01, -0.01, 0.005, 1.08, 0.0, 0.0};

#endif
