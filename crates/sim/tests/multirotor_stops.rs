//! The multirotor's joint end stops (`[plant] joint_stops = true`: the URDF's `lower`/`upper`
//! as unilateral Kelvin-Voigt stops, crates/core/src/stops.rs, located by the integrators as the
//! wall is): a stop conserves energy when it has no damping (its onset and release located
//! inside the step: a missed location would gain or lose energy at first order in the step),
//! dissipates with damping, and holds a joint driven into it within its compliance.

use aeroarm_core::multirotor::{idx, StateMr};
use aeroarm_sim::multirotor::{run_mr, MemoryRecorderMr, RowMr, ScenarioMr};
use std::path::{Path, PathBuf};

/// The hexacopter's URDF with its joint damping removed (a copy in a temporary directory).
fn undamped_urdf() -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/hexacopter370_flying_arm_3.urdf");
    let text = std::fs::read_to_string(&src).unwrap().replace("damping=\"0.1\"", "damping=\"0.0\"");
    let dir = std::env::temp_dir().join(format!("aeroarm-stops-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("hexacopter_undamped.urdf");
    std::fs::write(&out, text).unwrap();
    out
}

/// Free floating (g = 0, no thrust): joint 1 starts at 1.5 rad moving at `rate` rad/s towards
/// its upper limit 1.6708 rad; `input` the open-loop efforts of the three joints.
fn scenario(urdf: &Path, stop_damping: f64, rate: f64, efforts: [f64; 3], duration: f64, step: f64) -> ScenarioMr {
    let text = format!(
        r#"duration = {duration:?}
[plant]
model = "multirotor"
urdf = "{}"
gravity = 1e-12
joint_stops = true
stop_stiffness = 20.0
stop_damping = {stop_damping:?}
layout = "hex-x"
arm_length = 0.185
drag = 0.016
thrust = [0.0, 10.0]
[initial]
position = [0.0, 0.0, 1.0]
joints = [1.5, 0.3, -0.2]
joint_rates = [{rate:?}, 0.0, 0.0]
[controller]
kind = "open-loop"
input = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, {:?}, {:?}, {:?}]
[sim]
integrator = "rk4"
step = {step:?}
output_rate = 1000.0
"#,
        urdf.display(),
        efforts[0],
        efforts[1],
        efforts[2]
    );
    ScenarioMr::parse(&text, "stops.toml", "stops").unwrap_or_else(|e| panic!("{e}"))
}

fn rows(s: &ScenarioMr) -> Vec<RowMr> {
    let mut rec = MemoryRecorderMr::default();
    let rep = run_mr(s, &mut rec, &mut |_| {}).unwrap();
    assert!(rep.stop.is_none(), "{:?}", rep.stop);
    rec.rows
}

/// Kinetic energy plus the stops' elastic energy \[J\] (g ~ 0).
fn energy(s: &ScenarioMr, x: &StateMr) -> f64 {
    let q: [f64; 8] = std::array::from_fn(|j| x[idx::JOINTS + j]);
    s.plant().energy(x) + s.stops.unwrap().energy(&q)
}

#[test]
fn an_undamped_stop_conserves_energy_and_a_damped_one_dissipates() {
    let urdf = undamped_urdf();
    let mut drift = Vec::new();
    for step in [2e-4, 1e-4] {
        let s = scenario(&urdf, 0.0, 2.0, [0.0; 3], 1.0, step);
        let r = rows(&s);
        let e0 = energy(&s, &r[0].state);
        let worst = r.iter().map(|r| (energy(&s, &r.state) - e0).abs() / e0).fold(0.0, f64::max);
        let peak = r.iter().map(|r| r.state[idx::JOINTS]).fold(f64::MIN, f64::max);
        let bounced = r.last().unwrap().state[idx::JOINT_RATES] < 0.0;
        println!("undamped stop, step {step:e}: max |E - E0| / E0 = {worst:.2e}, peak q_1 = {peak:.4} rad (limit 1.6708), bounced {bounced}");
        assert!(peak > 1.6708 + 0.01, "the joint reached the stop: {peak}");
        assert!(bounced, "the joint came back off the stop");
        drift.push(worst);
    }
    // RK4's order survives the stop's onset and release (a located switch; a switch taken at
    // the step's end would leave a first-order error, a ratio of 2 per halving)
    let ratio = drift[0] / drift[1];
    println!("energy error ratio per halved step: {ratio:.1} (4th order: 16)");
    assert!(ratio > 10.0, "energy error ratio {ratio}: {drift:?}");
    assert!(drift[1] < 1e-5, "energy at the stop: {drift:?}");
    // with damping the energy only goes down
    let s = scenario(&urdf, 0.05, 2.0, [0.0; 3], 1.0, 1e-4);
    let r = rows(&s);
    let e: Vec<f64> = r.iter().map(|r| energy(&s, &r.state)).collect();
    let gained = e.windows(2).map(|w| w[1] - w[0]).fold(f64::MIN, f64::max);
    println!("damped stop: E {:.5} J -> {:.5} J, largest gain between rows {gained:.2e} J", e[0], e[e.len() - 1]);
    assert!(e[e.len() - 1] < 0.9 * e[0], "the damped stop dissipates");
    assert!(gained < 1e-9 * e[0], "energy gained at a damped stop: {gained}");
}

/// Joint 1 driven into its upper limit by a constant 0.4 N m from 0.17 rad away: it stays within
/// the work-energy bound `k delta^2 / 2 <= tau (Delta + delta)` (the effort's work over the
/// approach `Delta` and the penetration `delta` is at most what the stop stores; the base's
/// motion and the damping take the rest) and settles at `tau / k`.
#[test]
fn a_joint_driven_into_its_stop_stays_within() {
    let urdf = undamped_urdf();
    let s = scenario(&urdf, 0.2, 0.0, [0.4, 0.0, 0.0], 3.0, 1e-4);
    let upper = s.params.body.upper()[0];
    let r = rows(&s);
    let worst = r.iter().map(|r| r.state[idx::JOINTS] - upper).fold(f64::MIN, f64::max);
    let end = r.last().unwrap().state[idx::JOINTS] - upper;
    let (tau, k, approach) = (0.4, 20.0, upper - 1.5);
    let bound = (tau + (tau * tau + 2.0 * k * tau * approach).sqrt()) / k;
    println!("driven into the stop: max q_1 - upper = {worst:.4} rad (work-energy bound {bound:.4}), at the end {end:.4} rad (tau / k = 0.02)");
    assert!(worst > 0.0 && worst <= bound, "{worst} > {bound}");
    assert!((end - 0.02).abs() < 0.005, "{end}");
}
