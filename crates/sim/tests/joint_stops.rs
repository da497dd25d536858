//! The joints' end stops (`[plant] joint_stops = true`) against mathematics: the undamped stop
//! conserves T + U + k delta^2 / 2 (planar and 3-D, through onset and release); a joint that hits
//! its stop in free fall is a one-degree-of-freedom Kelvin-Voigt impact with the closed-form
//! onset, release, peak penetration and rebound; the integrators locate onset and release on the
//! step's dense output; a law that drives a joint past its stroke meets the stop; without
//! `joint_stops` a run is the run it was, bit for bit.

use aeroarm_core::contact::Wall;
use aeroarm_core::params::PlantParams;
use aeroarm_core::planar::plant::{ModelKind, Plant};
use aeroarm_core::planar::{Input, State};
use aeroarm_core::stops::{End, JointStops, StopMode};
use aeroarm_sim::integrate::{DormandPrince, Integrator, Rk4, Switch};
use aeroarm_sim::runner::{run, HeldInput, MemoryRecorder};
use aeroarm_sim::scenario::Scenario;
use aeroarm_sim::spatial::{run3, MemoryRecorder3, Scenario3};
use aeroarm_sim::stops::WithStops;

/// A free fall (u = 0) with d_e moving out at `v0` towards the stop at `hi` (d_m = 0, h = 0,
/// theta_dot = 0: all motion along x_b through the c.g., so theta and d_m stay put and d_e is
/// the relative coordinate of the effector against the rest of the vehicle).
fn fall_towards_the_stop(v0: f64, k: f64, b: f64, t_end: f64, h: f64) -> Fall {
    fall_with(Rk4 { step: h }, v0, k, b, t_end)
}

/// What a fall gives: the switches, the states every 1 ms, the final T + U + k delta^2 / 2 \[J\].
type Fall = (Vec<Switch<(bool, StopMode)>>, Vec<(f64, State)>, f64);

/// [`fall_towards_the_stop`] with any integrator.
fn fall_with(mut integrator: impl Integrator, v0: f64, k: f64, b: f64, t_end: f64) -> Fall {
    let p = PlantParams::TABLE_I;
    let plant = Plant { model: ModelKind::Full, params: p, wall: Wall::NONE };
    let stops = JointStops::kelvin_voigt([None, Some([0.0, 0.2])], k, b);
    let sys = WithStops { inner: HeldInput::new(&plant, Input::default()), stops: &stops };
    let mut x = State::from_column_slice(&[0.0, 1.0, 0.0, 0.0, D0, 0.0, 0.0, 0.0, 0.0, v0]);
    let mut mode = (false, StopMode::default());
    let mut switches = Vec::new();
    let mut rows = vec![(0.0, x)];
    let dt = 1e-3;
    let n = (t_end / dt).round() as usize;
    for i in 0..n {
        let (t0, t1) = (i as f64 * dt, (i + 1) as f64 * dt);
        integrator.advance(&sys, t0, t1, &mut x, &mut mode, &mut |s| switches.push(s)).unwrap();
        rows.push((t1, x));
    }
    let energy = plant.energy(&x) + stops.energy(&[x[3], x[4]]);
    (switches, rows, energy)
}

/// The initial d_e [m]: the onset (0.2 - D0) / v0 falls between grid points.
const D0: f64 = 0.10013;

/// The stop's generalized force on d_e at a state (the contract's law) [N].
fn stops_force(x: &State) -> f64 {
    JointStops::kelvin_voigt([None, Some([0.0, 0.2])], 1e4, 0.0).forces_at(&[x[3], x[4]], &[x[8], x[9]])[1]
}

/// The reduced mass of the effector against the UAV and the link along x_b [kg].
fn mu() -> f64 {
    let p = PlantParams::TABLE_I;
    let rest = p.uav_mass + p.link_mass;
    p.effector_mass * rest / (rest + p.effector_mass)
}

#[test]
fn an_undamped_stop_is_a_half_period_of_the_spring_with_the_reduced_mass() {
    let (v0, k) = (0.5, 1e4);
    let (switches, rows, _) = fall_towards_the_stop(v0, k, 0.0, 0.3, 1e-4);
    // the relative speed of the effector is v0 until the stop: onset at (hi - d0) / v0
    let w = (k / mu()).sqrt();
    let t_on = (0.2 - D0) / v0;
    let t_off = t_on + std::f64::consts::PI / w;
    assert_eq!(switches.len(), 2, "{switches:?}");
    let (on, off) = (switches[0], switches[1]);
    assert_eq!(on.to.1.end(1), Some(End::Upper));
    assert!(off.to.1.is_free() && !on.to.0 && !off.to.0, "the wall never switched");
    eprintln!("onset {} (closed form {t_on}), release {} (closed form {t_off})", on.t, off.t);
    assert!((on.t - t_on).abs() < 1e-9, "onset at {} s, closed form {t_on} s", on.t);
    assert!((off.t - t_off).abs() < 1e-7, "release at {} s, closed form {t_off} s", off.t);
    // in between, the penetration is (v0 / w) sin(w (t - t_on)): peak v0 / w, and the stop's
    // peak force k v0 / w = v0 sqrt(k mu)
    let mut inside = 0;
    for (t, x) in rows.iter().filter(|(t, _)| *t > t_on && *t < t_off) {
        let delta = v0 / w * (w * (t - t_on)).sin();
        assert!((x[4] - 0.2 - delta).abs() < 1e-8, "t = {t}: delta {} closed form {delta}", x[4] - 0.2);
        let f = stops_force(x);
        assert!((f + k * delta).abs() < 1e-4, "t = {t}: stop force {f}, closed form {}", -k * delta);
        inside += 1;
    }
    assert!(inside >= 8, "{inside} rows in contact");
    // the rebound: d_e's rate -v0 after the release (a perfectly elastic stop), theta and d_m
    // untouched
    let (_, last) = rows.last().unwrap();
    assert!((last[9] + v0).abs() < 1e-6, "rebound rate {}", last[9]);
    assert!(last[2].abs() < 1e-12 && last[3].abs() < 1e-12, "theta {}, d_m {}", last[2], last[3]);
}

#[test]
fn dp5_locates_the_onset_and_the_release_too() {
    let (v0, k) = (0.5, 1e4);
    let dp5 = DormandPrince { rtol: 1e-10, atol: 1e-13, max_step: 1e-3, min_step: 1e-14, h: 0.0 };
    let (switches, _, _) = fall_with(dp5, v0, k, 0.0, 0.3);
    let t_on = (0.2 - D0) / v0;
    let t_off = t_on + std::f64::consts::PI / (k / mu()).sqrt();
    assert_eq!(switches.len(), 2, "{switches:?}");
    eprintln!("DP5: onset {} (closed form {t_on}), release {} (closed form {t_off})", switches[0].t, switches[1].t);
    assert!((switches[0].t - t_on).abs() < 1e-9 && (switches[1].t - t_off).abs() < 1e-7, "{switches:?}");
}

#[test]
fn a_damped_stop_releases_where_its_force_reaches_zero() {
    // delta = A e^{-s t} sin(w_d t) from the onset; the Kelvin-Voigt force k delta + b delta_dot
    // reaches zero (the release: the stop would pull) before delta does, at
    // w_d t = pi - atan(b w_d / (k - b s))
    let (v0, k, b) = (0.5, 1e4, 20.0);
    let (switches, _, _) = fall_towards_the_stop(v0, k, b, 0.3, 1e-4);
    let m = mu();
    let s = b / (2.0 * m);
    let wd = (k / m - s * s).sqrt();
    let t_on = (0.2 - D0) / v0;
    let t_off = t_on + (std::f64::consts::PI - (b * wd / (k - b * s)).atan()) / wd;
    assert_eq!(switches.len(), 2, "{switches:?}");
    eprintln!("damped: release {} s, closed form {t_off} s", switches[1].t);
    assert!((switches[1].t - t_off).abs() < 1e-7, "release at {} s, closed form {t_off} s", switches[1].t);
}

#[test]
fn an_undamped_stop_conserves_t_plus_u_plus_its_spring_energy() {
    // a tumbling fall with every joint moving, both joints hitting their stops repeatedly
    let p = PlantParams::TABLE_I;
    let plant = Plant { model: ModelKind::Full, params: p, wall: Wall::NONE };
    let stops = JointStops::kelvin_voigt([Some([-0.05, 0.05]), Some([0.0, 0.2])], 5e3, 0.0);
    let sys = WithStops { inner: HeldInput::new(&plant, Input::default()), stops: &stops };
    let mut x = State::from_column_slice(&[0.1, 1.0, 0.2, 0.01, 0.1, 0.3, -0.2, 0.8, 0.15, -0.25]);
    let e = |x: &State| plant.energy(x) + stops.energy(&[x[3], x[4]]);
    let e0 = e(&x);
    let mut mode = (false, StopMode::default());
    let mut hits = 0;
    let mut worst: f64 = 0.0;
    let mut rk = Rk4 { step: 1e-4 };
    for i in 0..2000 {
        rk.advance(&sys, i as f64 * 1e-3, (i + 1) as f64 * 1e-3, &mut x, &mut mode, &mut |_| hits += 1).unwrap();
        worst = worst.max(((e(&x) - e0) / e0).abs());
        assert!(x[3] > -0.06 && x[3] < 0.06 && x[4] > -0.01 && x[4] < 0.21, "inside the strokes: {x:?}");
    }
    eprintln!("undamped stops: {hits} switches in 2 s, max relative drift of T + U + k delta^2 / 2 = {worst:e}");
    assert!(hits >= 8, "the joints met their stops {hits} times");
    assert!(worst < 1e-8, "relative energy drift {worst:e}");
    // the energy without the stops' term is not conserved: the spring's term is exercised
    let mut y = State::from_column_slice(&[0.1, 1.0, 0.2, 0.01, 0.1, 0.3, -0.2, 0.8, 0.15, -0.25]);
    let mut m = (false, StopMode::default());
    let mut spring_max: f64 = 0.0;
    for i in 0..2000 {
        rk.advance(&sys, i as f64 * 1e-3, (i + 1) as f64 * 1e-3, &mut y, &mut m, &mut |_| {}).unwrap();
        spring_max = spring_max.max(stops.energy(&[y[3], y[4]]));
    }
    assert!(spring_max > 1e3 * worst * e0.abs(), "the stops stored {spring_max} J");
}

#[test]
fn energy_drift_falls_at_fourth_order_across_the_stops() {
    // the located switches keep RK4's order: halving h divides the drift by about 16
    let drift = |h: f64| {
        let (switches, rows, e1) = fall_towards_the_stop(0.5, 1e4, 0.0, 0.3, h);
        assert_eq!(switches.len(), 2);
        let plant = Plant { model: ModelKind::Full, params: PlantParams::TABLE_I, wall: Wall::NONE };
        (e1 - plant.energy(&rows[0].1)).abs()
    };
    let (a, b) = (drift(5e-4), drift(2.5e-4));
    eprintln!("energy error at h = 5e-4: {a:e}, at 2.5e-4: {b:e}, ratio {}", a / b);
    assert!(a / b > 10.0, "ratio {}", a / b);
}

const DOCK_PAST_THE_STROKE: &str = r#"
name = "stroke"
duration = 6.0
[plant]
model = "MODEL"
joint_stops = true
stroke_d_e = [0.0, 0.15]
stop_stiffness = 1e4
stop_damping = 50.0
[initial]
q = [0.75, 1.0, 0.0, 0.0, 0.05]
[reference]
x = 0.75
y = 1.0
d_m = 0.0
d_e = [[0.5, 0.05], [2.5, 0.18]]
[limits]
ground_y = 0.0
max_tilt = 1.0
"#;

#[test]
fn a_law_that_drives_a_joint_past_its_stroke_meets_the_stop() {
    for model in ["full", "reduced"] {
        let text = DOCK_PAST_THE_STROKE.replace("MODEL", model);
        let scn = Scenario::parse(&text, "stroke.toml", "stroke").unwrap();
        let mut rec = MemoryRecorder::default();
        let report = run(&scn, &mut rec, &mut |_| {}).unwrap();
        assert!(report.stop.is_none(), "{model}: {:?}", report.stop);
        let last = rec.rows.last().unwrap();
        // d_e* = 0.18 m, the stop at 0.15 m: the arm's law pushes on (|f_e| <= 7 N) and the stop
        // holds d_e at its static deflection, k (d_e - 0.15) = f_e - m_e g sin(theta) (the
        // effector's weight along x_b)
        let max_de = rec.rows.iter().map(|r| r.state[4]).fold(f64::MIN, f64::max);
        assert!(max_de < 0.15 + 7.5 / 1e4, "{model}: d_e reached {max_de}");
        let f_e = last.applied.f_e;
        assert!(f_e > 0.05 && last.reference.d_e.value > 0.179, "{model}: the law pushes on ({f_e} N)");
        let weight = 0.1 * 9.81 * last.state[2].sin();
        let static_de = 0.15 + (f_e - weight) / 1e4;
        assert!((last.state[4] - static_de).abs() < 3e-7, "{model}: d_e {}, static {static_de}", last.state[4]);
        // without the stops the same law takes d_e out to its set point
        let free = Scenario::parse(&text.replace("joint_stops = true", "joint_stops = false"), "s.toml", "s").unwrap();
        let mut rec = MemoryRecorder::default();
        run(&free, &mut rec, &mut |_| {}).unwrap();
        assert!(rec.rows.last().unwrap().state[4] > 0.175, "{model}: free d_e {}", rec.rows.last().unwrap().state[4]);
        // a set point far past the stroke (0.30 m): the stop holds to the end of the run, also
        // where the full model's vehicle tips over (the paper's law compensates f_e as a
        // reaction on the vehicle; against a stop the arm's push is internal: docs/scenario.md)
        let far = Scenario::parse(&text.replace("[2.5, 0.18]", "[2.5, 0.30]"), "s.toml", "s").unwrap();
        let mut rec = MemoryRecorder::default();
        run(&far, &mut rec, &mut |_| {}).unwrap();
        let max_de = rec.rows.iter().map(|r| r.state[4]).fold(f64::MIN, f64::max);
        assert!(max_de < 0.15 + 7.5 / 1e4, "{model}: d_e reached {max_de}");
    }
}

#[test]
fn without_joint_stops_a_run_is_the_run_it_was() {
    // strokes written but joint_stops off (the default): every row equals the file without them
    let base = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/docking.toml")).unwrap();
    let with = base.replace("[plant]\n", "[plant]\nstroke_d_e = [0.0, 0.1]\nstroke_d_m = [-0.01, 0.01]\n");
    assert_ne!(with, base);
    let rows = |t: &str| {
        let scn = Scenario::parse(t, "d.toml", "d").unwrap();
        assert!(scn.stops.is_none());
        let mut rec = MemoryRecorder::default();
        run(&scn, &mut rec, &mut |_| {}).unwrap();
        rec.rows.iter().map(|r| r.state).collect::<Vec<_>>()
    };
    assert_eq!(rows(&base), rows(&with));
}

#[test]
fn bad_stop_keys_are_clear_errors() {
    let base = DOCK_PAST_THE_STROKE.replace("MODEL", "full");
    for (from, to, key) in [
        ("stroke_d_e = [0.0, 0.15]\n", "", "plant.joint_stops"),
        ("stroke_d_e = [0.0, 0.15]", "stroke_d_e = [0.15, 0.0]", "plant.stroke_d_e"),
        ("stroke_d_e = [0.0, 0.15]", "stroke_d_e = [0.1, 0.1]", "plant.stroke_d_e"),
        ("stop_stiffness = 1e4", "stop_stiffness = 0.0", "plant.stop_stiffness"),
        ("stop_damping = 50.0", "stop_damping = -1.0", "plant.stop_damping"),
    ] {
        let e = Scenario::parse(&base.replace(from, to), "s.toml", "s").unwrap_err().to_string();
        assert!(e.contains(key), "{key}: {e}");
    }
    let e = Scenario::parse(&base.replace("stroke_d_e", "stroke_d_l"), "s.toml", "s").unwrap_err().to_string();
    assert!(e.contains("stroke_d_l") && e.contains("stroke_d_e"), "{e}");
}

const FALL_3D: &str = r#"
name = "fall3d"
duration = 2.0
[plant]
model = "full-3d"
joint_stops = true
stroke_d_m = [-0.05, 0.05]
stroke_d_l = [-0.04, 0.04]
stroke_d_e = [0.0, 0.2]
stop_stiffness = 5e3
stop_damping = 0.0
[initial]
q = [0.0, 0.0, 1.0, 0.1, -0.1, 0.2, 0.01, 0.0, 0.1]
q_dot = [0.3, -0.2, 0.8, 0.2, 0.1, -0.3, 0.15, 0.2, -0.25]
[controller]
kind = "open-loop"
input = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
[sim]
step = 1e-4
output_rate = 1000.0
"#;

#[test]
fn the_3d_stops_conserve_t_plus_u_plus_their_spring_energy_and_bound_the_strokes() {
    let scn = Scenario3::parse(FALL_3D, "fall3d.toml", "fall3d").unwrap();
    let stops = scn.stops.expect("stops on");
    let plant = scn.plant();
    let mut rec = MemoryRecorder3::default();
    let report = run3(&scn, &mut rec, &mut |_| {}).unwrap();
    assert!(report.stop.is_none(), "{:?}", report.stop);
    let e = |x: &aeroarm_core::spatial::State3| plant.energy(x) + stops.energy(&[x[7], x[8], x[9]]);
    let e0 = e(&rec.rows[0].state);
    let (mut worst, mut spring): (f64, f64) = (0.0, 0.0);
    for r in &rec.rows {
        worst = worst.max(((e(&r.state) - e0) / e0).abs());
        spring = spring.max(stops.energy(&[r.state[7], r.state[8], r.state[9]]));
        assert!(r.q[6].abs() < 0.06 && r.q[7].abs() < 0.05 && r.q[8] > -0.01 && r.q[8] < 0.21, "{:?}", r.q);
    }
    eprintln!("3-D undamped stops: max relative drift of T + U + k delta^2 / 2 = {worst:e}, spring up to {spring:e} J");
    assert!(worst < 1e-8, "relative energy drift {worst:e}");
    assert!(spring > 1e-4, "the stops were hit: {spring} J");
    // without them the joints leave those strokes
    let free = Scenario3::parse(&FALL_3D.replace("joint_stops = true", "joint_stops = false"), "f.toml", "f").unwrap();
    let mut rec = MemoryRecorder3::default();
    run3(&free, &mut rec, &mut |_| {}).unwrap();
    assert!(rec.rows.iter().any(|r| r.q[8] < -0.01 || r.q[7].abs() > 0.05), "the free joints stay inside");
}

#[test]
fn a_converted_scenario_keeps_its_stops_and_its_trajectory() {
    // `aeroarm convert --to-3d` writes the stops' keys; the 3-D run is the planar one (d_e against
    // its stop) under the plane map, as every converted scenario
    let text = DOCK_PAST_THE_STROKE.replace("MODEL", "full");
    let planar = Scenario::parse(&text, "stroke.toml", "stroke").unwrap();
    let t3 = aeroarm_sim::spatial::convert::planar_to_3d(&text, "stroke.toml", "stroke").unwrap();
    assert!(t3.contains("joint_stops = true") && t3.contains("stroke_d_e = [0.0, 0.15]"), "{t3}");
    let spatial = Scenario3::parse(&t3, "stroke-3d.toml", "stroke-3d").unwrap();
    assert_eq!(spatial.stops.unwrap().stroke, [None, None, Some([0.0, 0.15])]);
    let mut rec = MemoryRecorder::default();
    run(&planar, &mut rec, &mut |_| {}).unwrap();
    let mut rec3 = MemoryRecorder3::default();
    run3(&spatial, &mut rec3, &mut |_| {}).unwrap();
    assert_eq!(rec.rows.len(), rec3.rows.len());
    let worst = rec
        .rows
        .iter()
        .zip(&rec3.rows)
        .map(|(a, b)| (a.state[4] - b.q[8]).abs().max((a.state[0] - b.q[0]).abs()))
        .fold(0.0, f64::max);
    eprintln!("converted run with stops: max |d_e, x| difference {worst:e}");
    assert!(worst < 1e-9, "{worst:e}");
    assert!(rec3.rows.iter().map(|r| r.q[8]).fold(f64::MIN, f64::max) < 0.15 + 7.5 / 1e4);
}
