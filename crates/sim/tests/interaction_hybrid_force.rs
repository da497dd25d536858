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
    push_varied(stiffness, damping, f, step, 0.019, 0)
}

/// [`push`] with the UAV's pitch inertia `inertia` [kg m^2] (Table I: 0.019) and a measurement
/// delay of `delay` control periods.
fn push_varied(stiffness: f64, damping: f64, f: f64, step: f64, inertia: f64, delay: u32) -> String {
    format!(
        r#"duration = 8.0
[plant]
model = "full"
uav_inertia = {inertia:?}
[sensors]
delay = {delay}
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

/// Whether the 1e5 N/m push stays stable: no stop, in contact at the end, |theta| < 1 rad.
fn stable(b: f64, inertia: f64, delay: u32) -> bool {
    let (rows, rep) = simulate(&push_varied(1e5, b, 2.0, 1e-4, inertia, delay));
    let theta = rows.iter().map(|r| r.state[2].abs()).fold(0.0, f64::max);
    rep.stop.is_none() && rep.final_in_contact && theta < 1.0
}

/// Issue 23 item 12: the 1e5 N/m push of the test above, with the UAV's pitch inertia 10 %
/// off and one control period of measurement delay, still settles within 2 % in under 2 s. On
/// main it sat at the edge: the first force reading of the impact (3.5 N) started the set
/// point's ramp, F_x stepped to 3.5 N, eq. (16) turned theta_c by 0.2 rad at once and the flap
/// saturated; a 0.1-0.3 % inertia change (or 2 periods of delay) tipped it past the 1 rad
/// limit. The ramp now starts from the normal force the arm applied before contact (bumpless).
/// Not on the undamped wall (b = 0) with a period of delay (docs/interaction.md says why): there
/// the effector bounces (f_c from 0 to 4 N) and with the inertia 10 % low the vehicle tips at
/// 7.4 s; b = 0 is checked against the inertia change only.
#[test]
fn the_1e5_push_is_robust_to_10_percent_pitch_inertia_and_a_period_of_delay() {
    let f = 2.0;
    for b in [10.0, 0.0] {
        let delayed: &[(f64, u32)] = if b > 0.0 { &[(1.0, 1), (0.9, 1), (1.1, 1)] } else { &[] };
        let cases = [(0.9, 0), (0.95, 0), (0.997, 0), (1.003, 0), (1.05, 0), (1.1, 0)];
        for &(factor, delay) in cases.iter().chain(delayed) {
            let (rows, rep) = simulate(&push_varied(1e5, b, f, 1e-4, 0.019 * factor, delay));
            let label = format!("b = {b}, inertia x{factor}, delay {delay}");
            assert!(rep.stop.is_none() && rep.final_in_contact, "{label}: {:?}", rep.stop);
            let (_, settle, peak) = settling(&rows, f);
            let theta = rows.iter().map(|r| r.state[2].abs()).fold(0.0, f64::max);
            println!("{label}: within 2 % after {settle:.3} s, peak {peak:.3} N, max |theta| {theta:.3} rad");
            assert!(settle < 2.0 && theta < 0.3, "{label}: {settle} s, |theta| {theta}");
        }
    }
}

/// The stability margin of the 1e5 N/m push (docs/interaction.md quotes it): the smallest
/// pitch-inertia change, down and up in 0.5 % steps to 50 %, and the smallest measurement delay
/// in whole control periods, up to 20, that destabilise it. The outcome is not monotonic in the
/// inertia near the edge (main passed at -0.2 % and failed at -0.3 %, passed again at -6 %), so
/// a scan from the nominal outward gives the margin where bisection would assume a single edge.
/// `cargo test --release -p aeroarm-sim --test interaction_hybrid_force stability_margin -- --ignored --nocapture`
#[test]
#[ignore = "a measurement (minutes): run it to re-measure the margin docs/interaction.md quotes"]
fn stability_margin_of_the_1e5_push() {
    for b in [10.0, 0.0] {
        let first = |sign: f64| (1..=100).map(|k| sign * 0.005 * k as f64).find(|d| !stable(b, 0.019 * (1.0 + d), 0));
        let delay = (1..=20).find(|&d| !stable(b, 0.019, d));
        let pct = |d: Option<f64>| d.map_or("none within 50 %".to_string(), |d| format!("{:+.1} %", 100.0 * d));
        println!(
            "b = {b} N s/m: inertia down {}, up {}; delay {}",
            pct(first(-1.0)),
            pct(first(1.0)),
            delay.map_or("none within 20 periods".to_string(), |d| format!("{d} periods"))
        );
    }
}
