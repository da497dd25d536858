//! `observer-force` (crates/core/src/interaction/observer_force.rs) on the full model: it docks on
//! the nominal wall; its momentum observer's estimate of the contact force is within 5 % of the
//! true f_c from 1 s after contact onset; the RLS stiffness converges to the wall's k; and it never
//! reads the force sensor.

mod common;

use aeroarm_sim::runner::Row;
use common::{shipped, simulate};

/// Hovering at x* = 0.75 m, the set point steps to 2 N at t = 1 s (0.2 s blend); rows at 1 kHz.
fn push(kind: &str, stiffness: f64, damping: f64) -> String {
    format!(
        r#"duration = 6.0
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
kind = "{kind}"
[reference]
x = 0.75
y = 1.0
d_m = 0.0
d_e = 0.05
f_c = [[0.0, 0.0], [1.0, 0.0], [1.2, 2.0]]
[sim]
output_rate = 1000.0
[limits]
ground_y = 0.0
max_tilt = 1.0
"#
    )
}

fn onset(rows: &[Row]) -> f64 {
    rows.iter().find(|r| r.contact.force > 0.0).expect("no contact").t
}

#[test]
fn docks_on_the_nominal_wall() {
    let (rows, rep) = simulate(&shipped("observer_force.toml"));
    assert!(rep.stop.is_none(), "{:?}", rep.stop);
    assert!(rep.final_in_contact);
    let last = rows.last().unwrap();
    assert!((last.contact.force - 2.0).abs() < 0.02, "f_c = {}", last.contact.force);
}

/// The estimate against the true contact force (the recorded `f_c` against `f_c_est`) from 1 s
/// after contact onset, and the RLS stiffness against the wall's, on walls from 1e2 to 1e5 N/m.
#[test]
fn the_estimates_converge_after_one_second_of_contact() {
    for (k, b) in [(1e2, 10.0), (1e3, 10.0), (1e4, 10.0), (1e5, 10.0), (1e5, 0.0)] {
        let (rows, rep) = simulate(&push("observer-force", k, b));
        assert!(rep.stop.is_none() && rep.final_in_contact, "k = {k}: {:?}", rep.stop);
        let t1 = onset(&rows) + 1.0;
        let late = || rows.iter().filter(|r| r.t >= t1);
        let f_err = late()
            .map(|r| (r.control.diagnostics.f_c_estimate - r.contact.force).abs() / r.contact.force)
            .fold(0.0, f64::max);
        let k_err = late().map(|r| (r.control.diagnostics.stiffness_estimate - k).abs() / k).fold(0.0, f64::max);
        // the regulation runs on the estimate: the true force ends at the set point too
        let f_end = rows.last().unwrap().contact.force;
        println!("k = {k:e}, b = {b}: max |f_hat - f_c| / f_c {f_err:.2e}, max |k_hat - k| / k {k_err:.2e}, f_c end {f_end:.4} N");
        assert!(f_err < 0.05, "k = {k}: {f_err}");
        assert!(k_err < 0.02, "k = {k}: {k_err}");
        assert!((f_end - 2.0).abs() < 0.02, "k = {k}: {f_end}");
    }
}

/// No sensor: a force sensor that reads 100 N too much, noisily, leaves the run bit for bit
/// unchanged, where the same sensor on `hybrid-force` (which reads it) changes everything.
#[test]
fn it_never_reads_the_force_sensor() {
    let sensor = "\n[sensors.force]\nbias = 100.0\nnoise = 5.0\n";
    for (kind, reads) in [("observer-force", false), ("hybrid-force", true)] {
        let clean = push(kind, 1e3, 10.0);
        let (a, _) = simulate(&clean);
        let (b, _) = simulate(&(clean.clone() + sensor));
        assert!(
            b.iter().any(|r| (r.measured.contact_force - r.contact.force).abs() > 50.0),
            "the sensor is configured"
        );
        let same = a.iter().zip(&b).all(|(a, b)| a.state == b.state && a.control.input == b.control.input);
        assert_eq!(same, !reads, "{kind}");
    }
}
