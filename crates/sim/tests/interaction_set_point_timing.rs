//! Issue 23 item 3: the force laws are safe for any set-point timing. A user writes a constant
//! force set point first: `f_c*` from t = 0, while the UAV is still on its 15 s approach flight
//! of the docking task (scenarios/admittance.toml, hybrid_force.toml, observer_force.toml with
//! `[reference] f_c` a constant). The arm must follow d_e* or the bounded guarded approach
//! (crates/core/src/interaction/approach.rs: inside the stroke `[0, 0.25] m`, at most v_a) until
//! contact, then regulate the force; on the shipped wall and 5 cm nearer, with and without
//! `[limits]`. Before the guard, admittance extended its set point to 0.55 m during the flight
//! and the flap could not hold the arm's weight: stopped at the tilt limit at 2.2-3.3 s, or
//! flipped and fell 16 km with status ok; hybrid-force and observer-force extended the arm
//! without limit toward a wall out of reach (5 km, flipped at 22 s).

mod common;

use aeroarm_sim::runner::{Row, RunReport};
use common::{shipped, simulate};

/// The shipped scenario `file` with `f_c = f_c*` from t = 0, the wall at `wall_x`, with or
/// without its `[limits]`.
fn constant_set_point(file: &str, f_c: f64, wall_x: f64, limits: bool) -> String {
    let text = shipped(file);
    let mut out: String = text
        .lines()
        .map(|l| {
            if l.starts_with("f_c = ") {
                format!("f_c = {f_c:?}")
            } else if l.starts_with("wall_x = ") {
                format!("wall_x = {wall_x:?}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(out.contains(&format!("f_c = {f_c:?}")) && out.contains(&format!("wall_x = {wall_x:?}")), "{file}");
    if !limits {
        out.truncate(out.find("[limits]").expect("the shipped docking scenarios have [limits]"));
    }
    out
}

/// Rows before the first contact: the free flight, where the guard is what bounds the arm.
fn free_flight(rows: &[Row]) -> impl Iterator<Item = &Row> {
    let onset = rows.iter().find(|r| r.contact.active).map_or(f64::INFINITY, |r| r.t);
    rows.iter().filter(move |r| r.t < onset)
}

fn check_docked(label: &str, rows: &[Row], rep: &RunReport, f_star: f64, tol: f64) {
    assert!(rep.stop.is_none(), "{label}: {:?}", rep.stop);
    assert!(rep.metrics.flipped_t.is_none(), "{label}: flipped at {:?}", rep.metrics.flipped_t);
    assert!(rep.final_in_contact, "{label}: not in contact at the end");
    let t_end = rows.last().unwrap().t;
    let tail = rows.iter().filter(|r| r.t >= t_end - 5.0);
    let err = tail.map(|r| (r.contact.force - f_star).abs()).fold(0.0, f64::max);
    // the stroke: the arm never leaves [0, 0.25] m (5 mm for the soft arm loop's overshoot)
    let (lo, hi) = free_flight(rows)
        .map(|r| r.state[4])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), d| (a.min(d), b.max(d)));
    println!("{label}: last 5 s max |f_c - f_c*| = {err:.2e} N, free-flight d_e in [{lo:.4}, {hi:.4}] m");
    assert!(err <= tol * f_star, "{label}: |f_c - f_c*| up to {err} N over the last 5 s");
    assert!(lo >= -0.005 && hi <= 0.255, "{label}: d_e in [{lo}, {hi}] m before contact");
}

#[test]
fn a_constant_force_set_point_from_t_0_docks_on_the_shipped_wall_and_5_cm_nearer() {
    for (file, tol) in [("admittance.toml", 0.05), ("hybrid_force.toml", 0.02), ("observer_force.toml", 0.05)] {
        for wall_x in [1.1, 1.05] {
            for limits in [true, false] {
                let label = format!("{file}, wall {wall_x} m, limits {limits}");
                let (rows, rep) = simulate(&constant_set_point(file, 2.0, wall_x, limits));
                check_docked(&label, &rows, &rep, 2.0, tol);
                // the arm figure shows what the law commanded before contact: the admittance's
                // set point d_e* - x_a, the approach's stroke end
                let first = free_flight(&rows).nth(100).unwrap();
                assert!(first.control.diagnostics.d_e_command.is_finite(), "{label}: no d_e_cmd in free flight");
                assert!(first.control.diagnostics.d_e_command <= 0.25 + 1e-12, "{label}");
            }
        }
    }
}

/// A wall out of reach (1.3 m: the UAV hovers near 0.84 m, the effector reaches 1.24 m at the
/// stroke's end): the guarded approach parks the arm at its stroke end and the vehicle hovers,
/// where the unguarded approach extended the arm until the vehicle flipped.
#[test]
fn a_wall_out_of_reach_leaves_the_arm_parked_at_its_stroke_end() {
    for file in ["hybrid_force.toml", "observer_force.toml"] {
        let (rows, rep) = simulate(&constant_set_point(file, 1.0, 1.3, false));
        assert!(rep.stop.is_none() && rep.metrics.flipped_t.is_none(), "{file}: {:?}", rep.metrics.flipped_t);
        let d_max = rows.iter().map(|r| r.state[4]).fold(f64::NEG_INFINITY, f64::max);
        let d_end = rows.last().unwrap().state[4];
        let theta = rows.iter().map(|r| r.state[2].abs()).fold(0.0, f64::max);
        println!("{file}, wall 1.3 m: max d_e {d_max:.4} m, at the end {d_end:.4} m, max |theta| {theta:.3} rad");
        assert!(d_max <= 0.255 && (d_end - 0.25).abs() < 2e-3, "{file}: d_e up to {d_max}, {d_end} at the end");
        assert!(theta < 0.3, "{file}: |theta| up to {theta}");
    }
}

/// The laws that do not regulate a force ignore `f_c*`: the same run with or without it.
#[test]
fn the_position_based_laws_ignore_the_force_set_point() {
    for file in ["impedance.toml", "energy_tank.toml", "docking_integral.toml"] {
        let base = shipped(file);
        let with = base.replacen("\n[reference]\n", "\n[reference]\nf_c = 2.0\n", 1);
        assert_ne!(base, with, "{file}: no [reference] table");
        let (a, _) = simulate(&base);
        let (b, _) = simulate(&with);
        assert_eq!(a.len(), b.len());
        for (a, b) in a.iter().zip(&b) {
            assert_eq!(a.state, b.state, "{file} at t = {}", a.t);
        }
    }
}
