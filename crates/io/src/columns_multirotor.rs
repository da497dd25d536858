//! The one table of a multirotor run's `trajectory.csv` columns, declared through the one
//! [`columns!`](crate::columns) macro over the runner's [`RowMr`]: first exactly the contract's
//! columns in its order (docs/scenario-contract-multirotor.md, "trajectory.csv (multirotor)"),
//! then extensions, appended. Written by the same [`crate::RowWriter`] / [`crate::CsvRecorder`]
//! as the other families' files.
//!
//! The table holds the family's capacity ([`MAX_JOINTS`] joints, [`MAX_ROTORS`] rotors): the
//! per-joint columns are declared once per joint (`q_1` .. `q_8`, as the family's
//! [`Family::STATE_NAMES`]) and the per-rotor ones once per rotor (`thrust_1` ..). A run writes
//! [`table`]: the columns of the scenario's joints, renamed `q_<joint>` with the URDF's joint
//! names, and of its rotors only.
//!
//! The extensions keep the 3-D file's names and meanings where they mean the same
//! (`aeroarm_io::columns3`: `f_t*`, `f_uav_*` (here the base's disturbance force), `f_eff_*`,
//! `*_meas`, `f_c_ref`, `f_c_meas`, `wall_point_*`, `wall_normal_*`) and the planar file's for the
//! laws' diagnostics (`f_c_est`, `k_est`, `tank_energy`, `d_e_cmd`); the measured joints are
//! `q_meas_<joint>` beside `q_ref_<joint>`.

use crate::columns::{columns, Column, Table};
use aeroarm_core::family::{Family, Multirotor};
use aeroarm_core::multirotor::{idx, MAX_JOINTS, MAX_ROTORS};
use aeroarm_sim::multirotor::RowMr;
use std::borrow::Cow;

/// The state's names (`q_<j>` at `idx::JOINTS + j`, `qd_<j>`, ...) and the inputs' (`tau_<j>`).
const S: &[&str] = Multirotor::STATE_NAMES;
const I: &[&str] = Multirotor::INPUT_NAMES;
/// The references' and commands' names of the capacity's joints and rotors.
const Q_REF: [&str; MAX_JOINTS] =
    ["q_ref_1", "q_ref_2", "q_ref_3", "q_ref_4", "q_ref_5", "q_ref_6", "q_ref_7", "q_ref_8"];
const Q_MEAS: [&str; MAX_JOINTS] =
    ["q_meas_1", "q_meas_2", "q_meas_3", "q_meas_4", "q_meas_5", "q_meas_6", "q_meas_7", "q_meas_8"];
const T_CMD: [&str; MAX_ROTORS] = [
    "thrust_cmd_1",
    "thrust_cmd_2",
    "thrust_cmd_3",
    "thrust_cmd_4",
    "thrust_cmd_5",
    "thrust_cmd_6",
    "thrust_cmd_7",
    "thrust_cmd_8",
];

columns! {
    ColMr, COLUMNS_MR, RowMr;
    Time ("t") "s" "time" |r| r.t;
    X (S[idx::P]) "m" "base position x (inertial, forward)" |r| r.state[idx::P];
    Y (S[idx::P + 1]) "m" "base position y (inertial, left)" |r| r.state[idx::P + 1];
    Z (S[idx::P + 2]) "m" "base position z (inertial, up)" |r| r.state[idx::P + 2];
    Roll ("roll") "rad" "ZYX Euler roll of the base" |r| r.euler[0];
    Pitch ("pitch") "rad" "ZYX Euler pitch of the base" |r| r.euler[1];
    Yaw ("yaw") "rad" "ZYX Euler yaw of the base" |r| r.euler[2];
    Q1 [j in Q2 Q3 Q4 Q5 Q6 Q7 Q8] (S[idx::JOINTS + j]) "rad|m" "joint position" |r| r.state[idx::JOINTS + j];
    XDot (S[idx::V]) "m/s" "base velocity x (inertial)" |r| r.state[idx::V];
    YDot (S[idx::V + 1]) "m/s" "base velocity y (inertial)" |r| r.state[idx::V + 1];
    ZDot (S[idx::V + 2]) "m/s" "base velocity z (inertial)" |r| r.state[idx::V + 2];
    OmegaX (S[idx::OMEGA]) "rad/s" "body rate about x_b" |r| r.state[idx::OMEGA];
    OmegaY (S[idx::OMEGA + 1]) "rad/s" "body rate about y_b" |r| r.state[idx::OMEGA + 1];
    OmegaZ (S[idx::OMEGA + 2]) "rad/s" "body rate about z_b" |r| r.state[idx::OMEGA + 2];
    Qd1 [j in Qd2 Qd3 Qd4 Qd5 Qd6 Qd7 Qd8] (S[idx::JOINT_RATES + j]) "rad/s|m/s" "joint rate" |r| r.state[idx::JOINT_RATES + j];
    Thrust1 [j in Thrust2 Thrust3 Thrust4 Thrust5 Thrust6 Thrust7 Thrust8] (S[idx::THRUST + j]) "N" "thrust acting (applied command, through the motor lag)" |r| r.thrust[j];
    Tau1 [j in Tau2 Tau3 Tau4 Tau5 Tau6 Tau7 Tau8] (I[MAX_ROTORS + j]) "N m|N" "joint effort applied (clamped to the URDF effort)" |r| r.applied[MAX_ROTORS + j];
    Fc ("f_c") "N" "normal contact force f_c (along the wall normal)" |r| r.contact.force;
    Xe ("x_e") "m" "end-effector point x" |r| r.effector[0];
    Ye ("y_e") "m" "end-effector point y" |r| r.effector[1];
    Ze ("z_e") "m" "end-effector point z" |r| r.effector[2];
    Contact ("contact") "" "1 in contact, 0 not" |r| if r.contact.active { 1.0 } else { 0.0 };
    XRef ("x_ref") "m" "reference x*" |r| r.reference.x.value;
    YRef ("y_ref") "m" "reference y*" |r| r.reference.y.value;
    ZRef ("z_ref") "m" "reference z*" |r| r.reference.z.value;
    YawRef ("yaw_ref") "rad" "reference yaw*" |r| r.reference.yaw.value;
    QRef1 [j in QRef2 QRef3 QRef4 QRef5 QRef6 QRef7 QRef8] (Q_REF[j]) "rad|m" "joint reference q*" |r| r.reference.joints[j].value;
    ThrustCmd1 [j in ThrustCmd2 ThrustCmd3 ThrustCmd4 ThrustCmd5 ThrustCmd6 ThrustCmd7 ThrustCmd8] (T_CMD[j]) "N" "thrust commanded before clamping" |r| r.control.commanded[j];
    Penetration ("penetration") "m" "penetration delta = -n . (p_e - wall_point)" |r| r.contact.penetration;
    PenetrationRate ("penetration_rate") "m/s" "rate of the penetration (relative to the wall)" |r| r.contact.penetration_rate;
    DeRef ("d_e_ref") "m" "reference d_e*: the effector's reach along the wall's inward normal from the base, nu . (p_e* - p*) (NaN unset: the joints' set points place the effector)" |r| r.reference.reach.value;
    Friction ("f_t") "N" "magnitude of the wall friction on the end effector" |r| r.friction.norm();
    FrictionX ("f_t_x") "N" "wall friction on the end effector, x (inertial)" |r| r.friction[0];
    FrictionY ("f_t_y") "N" "wall friction on the end effector, y" |r| r.friction[1];
    FrictionZ ("f_t_z") "N" "wall friction on the end effector, z" |r| r.friction[2];
    FUavX ("f_uav_x") "N" "disturbance force on the base (wind, gust), x (inertial)" |r| r.external.base[0];
    FUavY ("f_uav_y") "N" "disturbance force on the base, y" |r| r.external.base[1];
    FUavZ ("f_uav_z") "N" "disturbance force on the base, z" |r| r.external.base[2];
    FEffX ("f_eff_x") "N" "disturbance force on the end effector (push), x" |r| r.external.effector[0];
    FEffY ("f_eff_y") "N" "disturbance force on the end effector, y" |r| r.external.effector[1];
    FEffZ ("f_eff_z") "N" "disturbance force on the end effector, z" |r| r.external.effector[2];
    XMeas ("x_meas") "m" "x as measured at the latest control sample" |r| r.measured.state[idx::P];
    YMeas ("y_meas") "m" "y as measured" |r| r.measured.state[idx::P + 1];
    ZMeas ("z_meas") "m" "z as measured" |r| r.measured.state[idx::P + 2];
    RollMeas ("roll_meas") "rad" "roll as measured" |r| r.measured_euler[0];
    PitchMeas ("pitch_meas") "rad" "pitch as measured" |r| r.measured_euler[1];
    YawMeas ("yaw_meas") "rad" "yaw as measured" |r| r.measured_euler[2];
    QMeas1 [j in QMeas2 QMeas3 QMeas4 QMeas5 QMeas6 QMeas7 QMeas8] (Q_MEAS[j]) "rad|m" "joint position as measured" |r| r.measured.state[idx::JOINTS + j];
    FcRef ("f_c_ref") "N" "contact-force set point f_c* ([reference] f_c)" |r| r.reference.f_c.value;
    FcMeas ("f_c_meas") "N" "force sensor's f_c reading at the latest control sample" |r| r.measured.contact_force;
    FcEst ("f_c_est") "N" "the law's contact-force estimate (NaN unless it estimates one)" |r| r.control.diagnostics.f_c_estimate;
    KEst ("k_est") "N/m" "the law's wall-stiffness estimate (NaN unless it estimates one)" |r| r.control.diagnostics.stiffness_estimate;
    TankEnergy ("tank_energy") "J" "energy in the law's tank (NaN unless it has one)" |r| r.control.diagnostics.tank_energy;
    DeCmd ("d_e_cmd") "m" "the reach set point the law commanded where it is not d_e* (admittance: d_e* - x_a; guarded approach: its stroke end; NaN otherwise)" |r| r.control.diagnostics.d_e_command;
    WallPointX ("wall_point_x") "m" "the wall plane's point at t, x (NaN without a wall)" |r| r.wall_point[0];
    WallPointY ("wall_point_y") "m" "the wall plane's point at t, y" |r| r.wall_point[1];
    WallPointZ ("wall_point_z") "m" "the wall plane's point at t, z" |r| r.wall_point[2];
    WallNormalX ("wall_normal_x") "" "the wall's unit normal (into the free side), x (NaN without a wall)" |r| r.wall_normal[0];
    WallNormalY ("wall_normal_y") "" "the wall's unit normal, y" |r| r.wall_normal[1];
    WallNormalZ ("wall_normal_z") "" "the wall's unit normal, z" |r| r.wall_normal[2];
}

/// Whether a repeated entry is one per joint (else one per rotor).
const fn per_joint(first: ColMr) -> bool {
    matches!(first, ColMr::Q1 | ColMr::Qd1 | ColMr::Tau1 | ColMr::QRef1 | ColMr::QMeas1)
}

/// The columns of a run of a plant with these actuated `joints` (URDF names, in the file's order)
/// and `rotors` rotors: every column written once, the per-joint ones for its joints named
/// `<prefix><joint>` (`q_flying_arm_3__j_base_link_link_1`), the per-rotor ones for its rotors
/// (`thrust_1` .. `thrust_<rotors>`).
pub fn table(joints: &[String], rotors: usize) -> Table<RowMr> {
    ColMr::ALL
        .iter()
        .filter_map(|c| {
            let col: Column<RowMr> = *c.info();
            match c.repeat() {
                None => Some((Cow::Borrowed(col.name), col)),
                Some((first, j)) if per_joint(first) => joints.get(j).map(|n| {
                    let prefix = col.name.trim_end_matches(|ch: char| ch.is_ascii_digit());
                    (Cow::Owned(format!("{prefix}{n}")), col)
                }),
                Some((_, i)) => (i < rotors).then_some((Cow::Borrowed(col.name), col)),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The contract's columns come first in its order, per joint and per rotor as the scenario
    /// has them; the extensions follow (the header every shipped multirotor trajectory.csv has).
    #[test]
    fn the_table_expands_per_joint_and_rotor_in_the_contract_order() {
        let joints: Vec<String> = ["a", "b"].map(String::from).to_vec();
        let t = table(&joints, 3);
        let names: Vec<&str> = t.names().collect();
        let expected = "t,x,y,z,roll,pitch,yaw,q_a,q_b,x_dot,y_dot,z_dot,omega_x,omega_y,omega_z,qd_a,qd_b,\
thrust_1,thrust_2,thrust_3,tau_a,tau_b,f_c,x_e,y_e,z_e,contact,x_ref,y_ref,z_ref,yaw_ref,q_ref_a,q_ref_b,\
thrust_cmd_1,thrust_cmd_2,thrust_cmd_3,penetration,penetration_rate,d_e_ref,f_t,f_t_x,f_t_y,f_t_z,\
f_uav_x,f_uav_y,f_uav_z,f_eff_x,f_eff_y,f_eff_z,x_meas,y_meas,z_meas,roll_meas,pitch_meas,yaw_meas,q_meas_a,q_meas_b,\
f_c_ref,f_c_meas,f_c_est,k_est,tank_energy,d_e_cmd,wall_point_x,wall_point_y,wall_point_z,wall_normal_x,wall_normal_y,\
wall_normal_z";
        assert_eq!(names.join(","), expected);
        for (i, c) in ColMr::ALL.iter().enumerate() {
            assert_eq!(*c as usize, i);
            assert_eq!(ColMr::from_name(c.name()), Some(*c));
        }
        assert_eq!(ColMr::Q3.repeat(), Some((ColMr::Q1, 2)));
        assert_eq!(ColMr::Q1.repeat(), Some((ColMr::Q1, 0)));
        assert_eq!(ColMr::Yaw.repeat(), None);
        assert_eq!((ColMr::Q8.name(), ColMr::Tau8.name(), ColMr::Thrust8.name()), ("q_8", "tau_8", "thrust_8"));
        assert_eq!(ColMr::COUNT, 24 + 6 * 8 + 29 + 8);
    }
}
