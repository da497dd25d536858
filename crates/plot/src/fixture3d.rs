//! The analytic 3-D run the 3-D pictures are tested on (test builds only): a vehicle flying one
//! turn of a helix while yawing (through ±π, so yaw wraps), rolling and pitching, the three arm
//! joints moving as sines, against a tilted wall that recedes slowly (a moving plane) and that
//! the end effector presses into for about a second and a half.
//!
//! `crates/plot/tests/fixtures/helix3d/` holds its files (`trajectory.csv`, `summary.json`), which
//! the CLI's tests and the browser test (web/tests/e2e3d.test.mjs) read;
//! [`tests::the_committed_fixture_is_the_analytic_run`] checks they are this run
//! (`AEROARM_BLESS=1` rewrites them).
//!
//! The end effector O_e = p + R [r + d_e, d_l, d_m − h] is computed here with nalgebra's
//! quaternion of the ZYX Euler angles (`aeroarm_core::spatial::rotation::quat_from_euler`), not
//! with the rotation-matrix formula the scene and the viewer use, so the viewer's test compares
//! two independent computations. The pose, joints and every other column are written rounded to
//! 1e-6 (short lines) and O_e is computed from the rounded values at full precision, so the
//! columns are consistent to the last bit.

use aeroarm_core::nalgebra::Vector3;
use aeroarm_core::spatial::rotation::{quat_from_euler, wrap_pi};
use std::f64::consts::PI;

/// Duration \[s\] and row step \[s\].
pub const T_END: f64 = 8.0;
/// Row step \[s\] (20 Hz).
pub const DT: f64 = 0.05;
/// Arm base offsets and flap lever arm \[m\] (h ≠ 0 on purpose).
pub const R_ARM: f64 = 0.15;
/// Arm base offset below the c.g. \[m\].
pub const H_ARM: f64 = 0.03;
/// Flap lever arm \[m\].
pub const C_FLAP: f64 = 0.2;
/// Wall stiffness of the fixture's contact force f_c = K δ \[N/m\].
pub const K_WALL: f64 = 60.0;
/// The actuator ranges `[T, F_x, F_y, tau_z, f_m, f_l, f_e]` of the fixture's summary.
pub const LIMITS: [[f64; 2]; 7] =
    [[0.0, 30.0], [-3.0, 3.0], [-3.0, 3.0], [-0.4, 0.4], [-7.0, 7.0], [-2.0, 2.0], [-6.0, 5.0]];

const OMEGA: f64 = 2.0 * PI / T_END;
const CENTRE: [f64; 3] = [0.2, 0.1, 0.0];
const RADIUS: f64 = 0.4;
/// The instant the wall is placed for: O_e is then 7 cm inside it.
const T_CONTACT: f64 = 5.0;
const DEPTH: f64 = 0.07;
/// The wall recedes along −n at this speed \[m/s\].
const WALL_SPEED: f64 = 0.004;

fn r6(v: f64) -> f64 {
    let r = (v * 1e6).round() / 1e6;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// Pose `[x, y, z, roll, pitch, yaw]` and joints `[d_m, d_l, d_e]` at `t`, unrounded.
fn pose(t: f64) -> ([f64; 6], [f64; 3]) {
    let p = [CENTRE[0] + RADIUS * (OMEGA * t).cos(), CENTRE[1] + RADIUS * (OMEGA * t).sin(), 1.0 + 0.05 * t];
    let rpy = [0.12 * (1.1 * t + 0.3).sin(), 0.15 * (0.8 * t).sin(), wrap_pi(OMEGA * t + 0.2 * (1.5 * t).sin())];
    let d = [-0.02 + 0.015 * (1.3 * t).sin(), 0.04 * (0.9 * t + 0.5).sin(), 0.12 + 0.05 * (0.7 * t).sin()];
    ([p[0], p[1], p[2], rpy[0], rpy[1], rpy[2]], d)
}

/// Time derivatives of [`pose`]: `[x, y, z, roll, pitch, yaw]_dot`, `[d_m, d_l, d_e]_dot`.
fn rates(t: f64) -> ([f64; 6], [f64; 3]) {
    (
        [
            -RADIUS * OMEGA * (OMEGA * t).sin(),
            RADIUS * OMEGA * (OMEGA * t).cos(),
            0.05,
            0.12 * 1.1 * (1.1 * t + 0.3).cos(),
            0.15 * 0.8 * (0.8 * t).cos(),
            OMEGA + 0.3 * (1.5 * t).cos(),
        ],
        [0.015 * 1.3 * (1.3 * t).cos(), 0.04 * 0.9 * (0.9 * t + 0.5).cos(), 0.05 * 0.7 * (0.7 * t).cos()],
    )
}

/// O_e = p + R(rpy) [r + d_e, d_l, d_m − h] through nalgebra's quaternion.
pub fn effector(q: &[f64; 6], d: &[f64; 3]) -> [f64; 3] {
    let rot = quat_from_euler(Vector3::new(q[3], q[4], q[5]));
    let v = rot * Vector3::new(R_ARM + d[2], d[1], d[0] - H_ARM);
    [q[0] + v[0], q[1] + v[1], q[2] + v[2]]
}

/// The wall at `t`: point and (unit, then rounded) normal.
pub fn wall(t: f64) -> ([f64; 3], [f64; 3]) {
    let (q, d) = pose(T_CONTACT);
    let oe = effector(&q, &d);
    let a = OMEGA * T_CONTACT;
    let n = [-a.cos(), -a.sin(), 0.35];
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let n = n.map(|v| v / len);
    let s = DEPTH - WALL_SPEED * (t - T_CONTACT);
    ([r6(oe[0] + s * n[0]), r6(oe[1] + s * n[1]), r6(oe[2] + s * n[2])], n.map(r6))
}

/// Penetration δ = −n̂·(O_e − point) with the written (rounded) point and normal, n̂ normalized.
pub fn penetration(oe: [f64; 3], point: [f64; 3], normal: [f64; 3]) -> f64 {
    let len = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]).sqrt();
    -(0..3).map(|k| normal[k] / len * (oe[k] - point[k])).sum::<f64>()
}

/// The header: an unknown column first and `contact` second (readers go by name), then the
/// contract's columns, then the extensions.
pub const HEADER: [&str; 56] = crate::data3d::join_names(
    &[
        &["zz_unknown", "contact"],
        &crate::data3d::CONTRACT_COLUMNS_3D,
        &["penetration", "wall_point_x", "wall_point_y", "wall_point_z", "wall_normal_x", "wall_normal_y"],
        &["wall_normal_z", "T_cmd", "tau_z_cmd", "x_meas", "y_meas"],
    ],
    false,
);

/// One row's values in [`HEADER`] order.
pub fn row(i: usize) -> Vec<f64> {
    let t = r6(i as f64 * DT);
    let (q, d) = pose(t);
    let (q, d) = (q.map(r6), d.map(r6));
    let (qd, dd) = rates(t);
    let (qd, dd) = (qd.map(r6), dd.map(r6));
    let (roll, pitch) = (q[3], q[4]);
    // body rates of the Euler rates (omega^ = R^T R_dot, ZYX)
    let omega = [
        qd[3] - pitch.sin() * qd[5],
        roll.cos() * qd[4] + roll.sin() * pitch.cos() * qd[5],
        -roll.sin() * qd[4] + roll.cos() * pitch.cos() * qd[5],
    ]
    .map(r6);
    let oe = effector(&q, &d);
    let (wp, wn) = wall(t);
    let delta = penetration(oe, wp, wn);
    let contact = delta > 0.0;
    let f_c = if contact { r6(K_WALL * delta) } else { 0.0 };
    let (qr, dr) = pose(t + 0.25);
    let (qc, _) = pose(t + 0.05);
    let tau_cmd = r6(0.5 * (0.5 * t).sin());
    let thrust = r6(17.66 + 1.5 * (0.9 * t).sin());
    let inputs = [
        thrust,
        r6(2.4 * (0.8 * t).sin()),
        r6(-1.8 * (0.6 * t).cos()),
        tau_cmd.clamp(LIMITS[3][0], LIMITS[3][1]),
        r6(0.98 + 0.6 * (1.2 * t).sin()),
        r6(1.5 * (1.1 * t).sin()),
        r6(-0.5 + 0.8 * (0.7 * t).sin() - f_c),
    ];
    let mut v = vec![42.0, f64::from(u8::from(contact)), t];
    v.extend(q);
    v.extend(d);
    v.extend(qd);
    v.extend(dd);
    v.extend(omega);
    v.extend([r6(qr[0]), r6(qr[1]), r6(qr[2]), r6(qr[5])]);
    v.extend(dr.map(r6));
    v.extend([r6(1.15 * qc[3]), r6(1.15 * qc[4]), r6(qr[5])]);
    v.extend(inputs);
    v.push(f_c);
    v.extend(oe);
    v.push(delta);
    v.extend(wp);
    v.extend(wn);
    v.extend([thrust, tau_cmd, q[0], q[1]]);
    debug_assert_eq!(v.len(), HEADER.len());
    v
}

/// Number of rows (0 to [`T_END`] s every [`DT`]).
pub const ROWS: usize = 161;

/// The fixture's `trajectory.csv` text (numbers in f64's Display, the shortest round trip).
pub fn csv() -> String {
    let mut s = HEADER.join(",");
    s.push('\n');
    for i in 0..ROWS {
        let line: Vec<String> = row(i).iter().map(|v| format!("{v}")).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}

/// The fixture's `summary.json` text.
pub fn summary() -> String {
    let (wp, wn) = wall(0.0);
    let l = LIMITS;
    let v = serde_json::json!({
        "status": "ok",
        "scenario": "helix_fixture_3d",
        "controller": "paper",
        "model": "full-3d",
        "contact_model": "kelvin-voigt",
        "integrator": "rk4",
        "duration": T_END,
        "actuators": {"T": l[0], "F_x": l[1], "F_y": l[2], "tau_z": l[3], "f_m": l[4], "f_l": l[5], "f_e": l[6]},
        "geometry": {"r": R_ARM, "h": H_ARM, "c": C_FLAP, "wall_point": wp, "wall_normal": wn},
    });
    let mut s = serde_json::to_string_pretty(&v).expect("serializes");
    s.push('\n');
    s
}

/// The committed fixture's directory.
pub fn dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/helix3d")
}

/// The fixture as a [`crate::data3d::Run3`] (every column).
pub fn run() -> crate::data3d::Run3 {
    let t = aeroarm_io::Trajectory::parse(&csv(), "fixture").expect("parses");
    let v: serde_json::Value = serde_json::from_str(&summary()).expect("json");
    crate::data3d::Run3::new(crate::data3d::RunInfo3::from_summary_json(&v), t, &["t"], "fixture").expect("run")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_committed_fixture_is_the_analytic_run() {
        let d = dir();
        if std::env::var_os("AEROARM_BLESS").is_some() {
            std::fs::create_dir_all(&d).unwrap();
            std::fs::write(d.join("trajectory.csv"), csv()).unwrap();
            std::fs::write(d.join("summary.json"), summary()).unwrap();
        }
        let on_disk = std::fs::read_to_string(d.join("trajectory.csv")).expect("fixture (AEROARM_BLESS=1 writes it)");
        // numbers, not bytes: another platform's sin/cos may differ in the last bit
        let (a, b) = (
            aeroarm_io::Trajectory::parse(&on_disk, "committed").unwrap(),
            aeroarm_io::Trajectory::parse(&csv(), "analytic").unwrap(),
        );
        assert_eq!(a.names(), b.names());
        assert_eq!(a.len(), ROWS);
        for name in b.names() {
            let (x, y) = (a.get_named(name).unwrap(), b.get_named(name).unwrap());
            for i in 0..ROWS {
                assert!(
                    (x[i] - y[i]).abs() <= 1e-12,
                    "{}: {name} row {i}: {} vs {}; AEROARM_BLESS=1 rewrites it",
                    d.display(),
                    x[i],
                    y[i]
                );
            }
        }
        let json = |s: &str| serde_json::from_str::<serde_json::Value>(s).unwrap();
        assert_eq!(json(&std::fs::read_to_string(d.join("summary.json")).unwrap()), json(&summary()));
    }

    #[test]
    fn the_fixture_exercises_what_it_claims() {
        let r = run();
        let col = |n: &str| r.get(n).unwrap().to_vec();
        let yaw = col("yaw");
        assert!(yaw.windows(2).any(|w| (w[1] - w[0]).abs() > PI), "yaw wraps through ±π");
        assert!(yaw.iter().all(|&y| y > -PI && y <= PI));
        for n in ["roll", "pitch", "d_m", "d_l", "d_e", "z"] {
            let c = col(n);
            let (lo, hi) = c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
            assert!(hi - lo > 0.02, "{n} moves: {lo}..{hi}");
        }
        let contact = r.in_contact();
        let rows_in = contact.iter().filter(|&&c| c).count();
        assert!((20..50).contains(&rows_in), "{rows_in} rows in contact (1 to 2.5 s)");
        assert!(!contact[0] && !contact[ROWS - 1], "one contact phase inside the run");
        let onsets = contact.windows(2).filter(|w| !w[0] && w[1]).count();
        assert_eq!(onsets, 1);
        let fc = col("f_c");
        assert!(fc.iter().zip(&contact).all(|(&f, &c)| (f > 0.0) == c));
        let n = [col("wall_normal_x")[0], col("wall_normal_y")[0], col("wall_normal_z")[0]];
        assert!(n[2].abs() > 0.2 && n[0].abs() > 0.2, "tilted wall: {n:?}");
        assert_ne!(col("wall_point_x")[0], col("wall_point_x")[ROWS - 1], "the wall moves");
        // O_e: the rotation of the effector offset keeps its length (the quaternion is a rotation)
        let i = 37;
        let (xe, ye, ze) = (col("x_e")[i] - col("x")[i], col("y_e")[i] - col("y")[i], col("z_e")[i] - col("z")[i]);
        let l = [R_ARM + col("d_e")[i], col("d_l")[i], col("d_m")[i] - H_ARM];
        let len = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        assert!((len([xe, ye, ze]) - len(l)).abs() < 1e-12);
        // tau_z saturates at its limit for a while
        assert!(col("tau_z").iter().filter(|&&v| v == LIMITS[3][1]).count() > 5);
    }
}
