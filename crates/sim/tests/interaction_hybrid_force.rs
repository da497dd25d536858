//! `hybrid-force` (crates/core/src/interaction/hybrid_force.rs) on the full model: it docks on
//! the nominal wall, and it regulates the contact force to its set point within 2 % in under 2 s
//! from contact onset on walls from 1e2 to 1e5 N/m, at the shipped step (RK4, 1e-4 s) and
//! control rate (1 kHz).

mod common;

use aeroarm_sim::runner::Row;
use common::{shipped, simulate};

/// The UAV hovering at x* = 0.75 m (the effector 0.15 m short of the wall at d_e = 0.05 m); the
/// set point steps to `f` at t = 1 s (a 0.2 s blend); rows at 1 kHz to see the stiff walls' mode.
fn push(stiffness: f64, damping: f64, f: f64, step: f64) -> String {
    format!(
        r#"duration = 8.0
[plant]
model = "full"
[initial]
q = [0.75, 1.0, 0.0, 0.0, 0.05]
[contact]
model = "kelvin-voigt"
wall_x = 1.1
stiffness = {stiffness}
damping = {damping}
[controller]
kind = "hybrid-force"
[reference]
x = 0.75
y = 1.0
d_m = 0.0
d_e = 0.05
f_c = [[0.0, 0.0], [1.0, 0.0], [1.2, {f}]]
[sim]
step = {step}
output_rate = 1000.0
[limits]
ground_y = 0.0
max_tilt = 1.0
"#
    )
}

/// (contact onset, time from onset after which |f_c - f_c*| <= 2 % f_c* for good, peak f_c).
fn settling(rows: &[Row], f: f64) -> (f64, f64, f64) {
    let onset = rows.iter().find(|r| r.contact.force > 0.0).expect("no contact").t;
    let last_out = rows
        .iter()
        .filter(|r| r.t >= onset && (r.contact.force - f).abs() > 0.02 * f)
        .map(|r| r.t)
        .fold(onset, f64::max);
    let peak = rows.iter().map(|r| r.contact.force).fold(0.0, f64::max);
    (onset, last_out - onset, peak)
}

#[test]
fn docks_on_the_nominal_wall() {
    let (rows, rep) = simulate(&shipped("hybrid_force.toml"));
    assert!(rep.stop.is_none(), "{:?}", rep.stop);
    assert!(rep.final_in_contact);
    let last = rows.last().unwrap();
    // the shipped set point is 2 N: the wall pushes back with it
    assert!((last.contact.force - 2.0).abs() < 0.01, "f_c = {}", last.contact.force);
}

#[test]
fn reaches_the_set_point_within_2_percent_in_under_2_s_from_1e2_to_1e5_n_per_m() {
    let f = 2.0;
    for (k, b) in [(1e2, 10.0), (1e3, 10.0), (1e4, 10.0), (1e5, 10.0), (1e5, 0.0), (1e2, 0.0)] {
        let (rows, rep) = simulate(&push(k, b, f, 1e-4));
        assert!(rep.stop.is_none() && rep.final_in_contact, "k = {k}: {:?}", rep.stop);
        let (onset, settle, peak) = settling(&rows, f);
        println!("k = {k:e} N/m, b = {b}: contact at {onset:.3} s, within 2 % after {settle:.3} s, peak {peak:.3} N");
        assert!(settle < 2.0, "k = {k}, b = {b}: {settle} s");
        // and it stays: the last second is at the set point to 0.1 %
        let tail = rows.iter().filter(|r| r.t > 7.0).map(|r| (r.contact.force - f).abs()).fold(0.0, f64::max);
        assert!(tail < 1e-3 * f, "k = {k}: {tail}");
    }
}

/// The 1e5 N/m wall's mode (about sqrt(k / m) / 2 pi = 160 Hz with m = 0.1 kg) is resolved by RK4
/// at 1e-4 s (omega h = 0.1): a 4x finer step gives the same force history.
#[test]
fn the_stiff_walls_mode_is_resolved_at_the_shipped_step() {
    let (a, _) = simulate(&push(1e5, 0.0, 2.0, 1e-4));
    let (b, _) = simulate(&push(1e5, 0.0, 2.0, 2.5e-5));
    let diff = a.iter().zip(&b).map(|(a, b)| (a.contact.force - b.contact.force).abs()).fold(0.0, f64::max);
    println!("max |f_c(1e-4) - f_c(2.5e-5)| = {diff:e} N");
    assert!(diff < 0.02, "{diff}");
}
