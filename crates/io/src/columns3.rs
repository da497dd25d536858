//! The one table of a 3-D run's `trajectory.csv` columns: name, unit, description and how to read
//! the value from a 3-D runner [`Row3`]. First exactly the 3-D contract's columns, in its order
//! (docs/scenario-contract-3d.md, "trajectory.csv (3-D)"), then extensions, appended (never
//! reordered). Numbers and the last row as in the planar file ([`crate::RowWriter`] writes both).
//!
//! Angles are ZYX Euler angles (roll, yaw in (-pi, pi], pitch in [-pi/2, pi/2]); `*_dot` are
//! time derivatives of the file coordinates (Euler rates), `omega_*` the body rates. `roll_c`,
//! `pitch_c`, `yaw_c` are NaN for open loop; the inputs are the applied ones (clamped, through
//! the actuator dynamics), `*_cmd` the commanded ones before clamping.

use aeroarm_sim::spatial::Row3;

use crate::columns::columns;
pub use crate::columns::Column;
use aeroarm_core::family::{Family, Spatial};

/// The 3-D file coordinates' names (`[q, q_dot]`, the sensors' coordinates) and the inputs'
/// ([`Family::INPUT_NAMES`]).
const Q: &[&str] = <aeroarm_core::spatial::State3 as aeroarm_sim::realism::Sensed<18>>::NAMES;
const I: &[&str] = Spatial::INPUT_NAMES;

/// The normalized attitude quaternion component `i` of `[w, x, y, z]`.
fn quat(r: &Row3, i: usize) -> f64 {
    let q = r.state.fixed_rows::<4>(aeroarm_core::spatial::idx3::QUAT);
    q[i] / q.norm()
}

columns! {
    Col3, COLUMNS3, Row3;
    Time ("t") "s" "time" |r| r.t;
    X (Q[0]) "m" "UAV position x (inertial, forward)" |r| r.q[0];
    Y (Q[1]) "m" "UAV position y (inertial, left)" |r| r.q[1];
    Z (Q[2]) "m" "UAV position z (inertial, up: altitude)" |r| r.q[2];
    Roll (Q[3]) "rad" "ZYX Euler roll" |r| r.q[3];
    Pitch (Q[4]) "rad" "ZYX Euler pitch (the planar theta is -pitch)" |r| r.q[4];
    Yaw (Q[5]) "rad" "ZYX Euler yaw" |r| r.q[5];
    Dm (Q[6]) "m" "arm joint d_m (along z_b)" |r| r.q[6];
    Dl (Q[7]) "m" "arm joint d_l (along y_b, lateral)" |r| r.q[7];
    De (Q[8]) "m" "arm joint d_e (along x_b)" |r| r.q[8];
    XDot (Q[9]) "m/s" "rate of x" |r| r.q_dot[0];
    YDot (Q[10]) "m/s" "rate of y" |r| r.q_dot[1];
    ZDot (Q[11]) "m/s" "rate of z" |r| r.q_dot[2];
    RollDot (Q[12]) "rad/s" "Euler rate of roll" |r| r.q_dot[3];
    PitchDot (Q[13]) "rad/s" "Euler rate of pitch" |r| r.q_dot[4];
    YawDot (Q[14]) "rad/s" "Euler rate of yaw" |r| r.q_dot[5];
    DmDot (Q[15]) "m/s" "rate of d_m" |r| r.q_dot[6];
    DlDot (Q[16]) "m/s" "rate of d_l" |r| r.q_dot[7];
    DeDot (Q[17]) "m/s" "rate of d_e" |r| r.q_dot[8];
    OmegaX ("omega_x") "rad/s" "body rate about x_b" |r| r.omega[0];
    OmegaY ("omega_y") "rad/s" "body rate about y_b" |r| r.omega[1];
    OmegaZ ("omega_z") "rad/s" "body rate about z_b" |r| r.omega[2];
    XRef ("x_ref") "m" "reference x*" |r| r.reference.x.value;
    YRef ("y_ref") "m" "reference y*" |r| r.reference.y.value;
    ZRef ("z_ref") "m" "reference z*" |r| r.reference.z.value;
    YawRef ("yaw_ref") "rad" "reference heading yaw*" |r| r.reference.yaw.value;
    DmRef ("d_m_ref") "m" "reference d_m*" |r| r.reference.d_m.value;
    DlRef ("d_l_ref") "m" "reference d_l*" |r| r.reference.d_l.value;
    DeRef ("d_e_ref") "m" "reference d_e*" |r| r.reference.d_e.value;
    RollC ("roll_c") "rad" "commanded roll_c (NaN for open loop)" |r| r.control.attitude_c[0];
    PitchC ("pitch_c") "rad" "commanded pitch_c (NaN for open loop)" |r| r.control.attitude_c[1];
    YawC ("yaw_c") "rad" "commanded yaw_c (= yaw* for the paper's law; NaN for open loop)" |r| r.control.attitude_c[2];
    Thrust (I[0]) "N" "applied thrust T" |r| r.applied.thrust;
    FlapX (I[1]) "N" "applied flap force F_x" |r| r.applied.flap_x;
    FlapY (I[2]) "N" "applied flap force F_y" |r| r.applied.flap_y;
    TauZ (I[3]) "N m" "applied yaw torque tau_z" |r| r.applied.yaw_torque;
    Fm (I[4]) "N" "applied arm joint force f_m" |r| r.applied.f_m;
    Fl (I[5]) "N" "applied arm joint force f_l" |r| r.applied.f_l;
    Fe (I[6]) "N" "applied arm joint force f_e" |r| r.applied.f_e;
    Fc ("f_c") "N" "normal contact force f_c (along the wall normal)" |r| r.contact.force;
    Xe ("x_e") "m" "end-effector position x (p_e)" |r| r.effector[0];
    Ye ("y_e") "m" "end-effector position y (p_e)" |r| r.effector[1];
    Ze ("z_e") "m" "end-effector position z (p_e)" |r| r.effector[2];
    Contact ("contact") "" "1 in contact, 0 not" |r| if r.contact.active { 1.0 } else { 0.0 };
    Penetration ("penetration") "m" "penetration delta = -n . (O_e - wall_point)" |r| r.contact.penetration;
    PenetrationRate ("penetration_rate") "m/s" "rate of the penetration (relative to the wall)" |r| r.contact.penetration_rate;
    ThrustCmd ("T_cmd") "N" "commanded T before clamping" |r| r.control.commanded.thrust;
    FlapXCmd ("F_x_cmd") "N" "commanded F_x before clamping" |r| r.control.commanded.flap_x;
    FlapYCmd ("F_y_cmd") "N" "commanded F_y before clamping" |r| r.control.commanded.flap_y;
    TauZCmd ("tau_z_cmd") "N m" "commanded tau_z before clamping" |r| r.control.commanded.yaw_torque;
    FmCmd ("f_m_cmd") "N" "commanded f_m before clamping" |r| r.control.commanded.f_m;
    FlCmd ("f_l_cmd") "N" "commanded f_l before clamping" |r| r.control.commanded.f_l;
    FeCmd ("f_e_cmd") "N" "commanded f_e before clamping" |r| r.control.commanded.f_e;
    VcX ("v_c_x") "N" "control vector v_c, x (inertial)" |r| r.control.v_c[0];
    VcY ("v_c_y") "N" "control vector v_c, y" |r| r.control.v_c[1];
    VcZ ("v_c_z") "N" "control vector v_c, z" |r| r.control.v_c[2];
    Friction ("f_t") "N" "magnitude of the wall friction on the end effector" |r| r.friction.norm();
    FrictionX ("f_t_x") "N" "wall friction on the end effector, x (inertial)" |r| r.friction[0];
    FrictionY ("f_t_y") "N" "wall friction on the end effector, y" |r| r.friction[1];
    FrictionZ ("f_t_z") "N" "wall friction on the end effector, z" |r| r.friction[2];
    FUavX ("f_uav_x") "N" "disturbance force on the UAV, x" |r| r.external.uav[0];
    FUavY ("f_uav_y") "N" "disturbance force on the UAV, y" |r| r.external.uav[1];
    FUavZ ("f_uav_z") "N" "disturbance force on the UAV, z" |r| r.external.uav[2];
    FEffX ("f_eff_x") "N" "disturbance force on the end effector, x" |r| r.external.effector[0];
    FEffY ("f_eff_y") "N" "disturbance force on the end effector, y" |r| r.external.effector[1];
    FEffZ ("f_eff_z") "N" "disturbance force on the end effector, z" |r| r.external.effector[2];
    XMeas ("x_meas") "m" "x as measured at the latest control sample" |r| r.measured_q.0[0];
    YMeas ("y_meas") "m" "y as measured" |r| r.measured_q.0[1];
    ZMeas ("z_meas") "m" "z as measured" |r| r.measured_q.0[2];
    RollMeas ("roll_meas") "rad" "roll as measured" |r| r.measured_q.0[3];
    PitchMeas ("pitch_meas") "rad" "pitch as measured" |r| r.measured_q.0[4];
    YawMeas ("yaw_meas") "rad" "yaw as measured" |r| r.measured_q.0[5];
    DmMeas ("d_m_meas") "m" "d_m as measured" |r| r.measured_q.0[6];
    DlMeas ("d_l_meas") "m" "d_l as measured" |r| r.measured_q.0[7];
    DeMeas ("d_e_meas") "m" "d_e as measured" |r| r.measured_q.0[8];
    FcRef ("f_c_ref") "N" "contact-force set point f_c* ([reference] f_c)" |r| r.reference.f_c.value;
    FcMeas ("f_c_meas") "N" "force sensor's f_c reading at the latest control sample" |r| r.measured.contact_force;
    WallPointX ("wall_point_x") "m" "the wall plane's point at t, x (NaN without a wall)" |r| r.wall_point[0];
    WallPointY ("wall_point_y") "m" "the wall plane's point at t, y" |r| r.wall_point[1];
    WallPointZ ("wall_point_z") "m" "the wall plane's point at t, z" |r| r.wall_point[2];
    WallNormalX ("wall_normal_x") "" "the wall's unit normal (into the free side), x (NaN without a wall)" |r| r.wall_normal[0];
    WallNormalY ("wall_normal_y") "" "the wall's unit normal, y" |r| r.wall_normal[1];
    WallNormalZ ("wall_normal_z") "" "the wall's unit normal, z" |r| r.wall_normal[2];
    Qw ("qw") "" "attitude quaternion w (normalized; R = Rz(yaw) Ry(pitch) Rx(roll))" |r| quat(r, 0);
    Qx ("qx") "" "attitude quaternion x" |r| quat(r, 1);
    Qy ("qy") "" "attitude quaternion y" |r| quat(r, 2);
    Qz ("qz") "" "attitude quaternion z" |r| quat(r, 3);
}

/// The contract's columns, in its order: the first [`CONTRACT3.len()`](CONTRACT3) of the file.
pub const CONTRACT3: [&str; 43] = [
    "t",
    "x",
    "y",
    "z",
    "roll",
    "pitch",
    "yaw",
    "d_m",
    "d_l",
    "d_e",
    "x_dot",
    "y_dot",
    "z_dot",
    "roll_dot",
    "pitch_dot",
    "yaw_dot",
    "d_m_dot",
    "d_l_dot",
    "d_e_dot",
    "omega_x",
    "omega_y",
    "omega_z",
    "x_ref",
    "y_ref",
    "z_ref",
    "yaw_ref",
    "d_m_ref",
    "d_l_ref",
    "d_e_ref",
    "roll_c",
    "pitch_c",
    "yaw_c",
    "T",
    "F_x",
    "F_y",
    "tau_z",
    "f_m",
    "f_l",
    "f_e",
    "f_c",
    "x_e",
    "y_e",
    "z_e",
];

/// The names of the 25 numbers a front end reads as a 3-D state (the Python package's
/// `STATE3_NAMES`), in order: the file coordinates, their rates and the body rates (the
/// contract's columns `x` .. `omega_z`, [`CONTRACT3`]) and the attitude quaternion (the columns
/// `qw` .. `qz`), taken from this one table.
pub const STATE3_NAMES: [&str; 25] = {
    let mut names = [""; 25];
    let mut i = 0;
    while i < 21 {
        names[i] = CONTRACT3[1 + i];
        i += 1;
    }
    let quaternion = [Col3::Qw, Col3::Qx, Col3::Qy, Col3::Qz];
    while i < 25 {
        names[i] = quaternion[i - 21].name();
        i += 1;
    }
    names
};

/// A 3-D row's numbers in [`COLUMNS3`] order.
pub fn values3(row: &Row3) -> [f64; Col3::COUNT] {
    Col3::ALL.map(|c| c.get(row))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header starts with exactly the contract's list; every handle indexes the table.
    #[test]
    fn the_contract_columns_come_first_in_order() {
        let names: Vec<&str> = COLUMNS3.iter().map(|c| c.name).collect();
        assert_eq!(&names[..CONTRACT3.len()], &CONTRACT3[..]);
        for (i, c) in Col3::ALL.iter().enumerate() {
            assert_eq!(*c as usize, i);
            assert_eq!(Col3::from_name(c.name()), Some(*c));
        }
        let mut sorted = names.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len(), "no column name twice");
        assert_eq!(names.len(), 87, "docs/scenario.md, \"3-D trajectory.csv\", gives the count");
    }
}
