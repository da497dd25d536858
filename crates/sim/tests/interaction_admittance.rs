//! `admittance` (crates/core/src/interaction/admittance.rs) on the full model: it docks on the
//! nominal wall, and its defining property: with a pure mass-damper admittance the measured force
//! settles at its set point f_c*, whatever the wall.

mod common;

use common::{shipped, simulate};

#[test]
fn admittance_docks_on_the_nominal_wall() {
    let (rows, rep) = simulate(&shipped("admittance.toml"));
    assert!(rep.stop.is_none(), "status: {:?}", rep.stop);
    assert!(rep.final_in_contact, "not in contact at the end");
    let last = rows.last().unwrap();
    let (f, f_ref) = (last.measured.contact_force, last.reference.f_c.value);
    eprintln!("nominal wall: f_meas = {f:.4} N, f_c* = {f_ref} N");
    assert!((f - f_ref).abs() < 0.02 * f_ref, "f_meas = {f}, f_c* = {f_ref}");
}

#[test]
fn the_force_settles_at_its_set_point_on_any_wall() {
    // A wall five times stiffer and a set point of 3 N: the same gains bring the measured force to
    // f_c* (the outer loop integrates the force error), while the arm's set point d_e* alone
    // (0.20 m, the surface when x = x*) would give a force set by the UAV's offset.
    let text = shipped("admittance.toml")
        .replace("stiffness = 1000.0", "stiffness = 5000.0")
        .replace("[45.0, 2.0]", "[45.0, 3.0]")
        .replace("duration = 60.0", "duration = 80.0");
    let (rows, rep) = simulate(&text);
    assert!(rep.stop.is_none() && rep.final_in_contact, "{:?}", rep.stop);
    let last = rows.last().unwrap();
    let f = last.measured.contact_force;
    eprintln!("5000 N/m wall: f_meas = {f:.4} N, f_c* = 3 N");
    assert!((f - 3.0).abs() < 0.06, "f_meas = {f}");
    // and before the set point was raised (f_c* = 0 up to t = 40 s) the arm had backed off the
    // contact the UAV's offset made
    let at_40 = rows.iter().find(|r| r.t >= 40.0).unwrap();
    assert!(at_40.contact.force < 0.1, "f_c(40 s) = {}", at_40.contact.force);
    let max_before = rows.iter().filter(|r| r.t < 40.0).map(|r| r.contact.force).fold(0.0, f64::max);
    assert!(max_before > 0.1, "no contact before f_c* rose: the test would show nothing ({max_before})");
    // the paper's law on the same task: the force is whatever the offset makes
    let (rows_p, _) = simulate(&text.replace("kind = \"admittance\"", "kind = \"paper\""));
    let f_p = rows_p.last().unwrap().contact.force;
    eprintln!("paper law on the same task: f_c = {f_p:.4} N");
    assert!((f_p - 3.0).abs() > 0.3, "paper f_c = {f_p}");
}
