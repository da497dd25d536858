//! The end effector's force sensor (`[sensors.force]`): a first-order low-pass of the true
//! contact force, plus bias and Gaussian noise, sampled at the control rate; its reading is the
//! `f_c_meas` column and `Measurement::contact_force`.

use aeroarm_sim::realism::ForceSensor;
use aeroarm_sim::runner::{run, MemoryRecorder};
use aeroarm_sim::scenario::Scenario;

#[test]
fn the_filter_is_the_exact_first_order_step_response() {
    let (fb, dt) = (10.0, 1e-3);
    let tau = 1.0 / (std::f64::consts::TAU * fb);
    let mut s = ForceSensor::new(0.0, 0.0, fb, 1);
    assert_eq!(s.measure(0.0, dt), 0.0, "the filter starts at the first true force");
    for n in 1..=100 {
        let y = s.measure(1.0, dt);
        let exact = 1.0 - (-(n as f64) * dt / tau).exp();
        assert!((y - exact).abs() < 1e-12, "n = {n}: {y} vs {exact}");
    }
}

#[test]
fn noise_and_bias_have_the_configured_statistics() {
    let (sigma, bias) = (0.2, 0.5);
    let mut s = ForceSensor::new(sigma, bias, f64::INFINITY, 7);
    let n = 40_000;
    let xs: Vec<f64> = (0..n).map(|_| s.measure(2.0, 1e-3) - 2.0).collect();
    let mean = xs.iter().sum::<f64>() / n as f64;
    let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    // 4 standard errors
    assert!((mean - bias).abs() < 4.0 * sigma / (n as f64).sqrt(), "mean {mean}");
    assert!((sd / sigma - 1.0).abs() < 0.02, "sd {sd}");
    // same seed, same noise
    let mut a = ForceSensor::new(sigma, bias, f64::INFINITY, 7);
    assert_eq!(a.measure(2.0, 1e-3) - 2.0, xs[0]);
}

fn docking_with(extra: &str) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/docking.toml");
    let text = std::fs::read_to_string(path).unwrap() + extra;
    Scenario::parse(&text, "docking+sensor", "docking").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_biased_sensor_reads_the_true_force_plus_its_bias_and_changes_nothing_else() {
    let mut rec = MemoryRecorder::default();
    run(&docking_with("\n[sensors.force]\nbias = 0.5\n"), &mut rec, &mut |_| {}).unwrap();
    let mut ideal = MemoryRecorder::default();
    run(&docking_with(""), &mut ideal, &mut |_| {}).unwrap();
    let mut in_contact = 0;
    for (r, i) in rec.rows.iter().zip(&ideal.rows) {
        // rows at 100 Hz fall on control samples, where the reading was taken
        assert!((r.measured.contact_force - r.contact.force - 0.5).abs() < 1e-12, "t = {}", r.t);
        assert!((i.measured.contact_force - i.contact.force).abs() < 1e-12, "ideal sensor, t = {}", i.t);
        // the paper's law reads no force sensor: the trajectory is the same
        assert_eq!(r.state, i.state);
        in_contact += r.contact.active as usize;
    }
    assert!(in_contact > 1000, "the check must cover the contact phase");
}

#[test]
fn bad_sensor_values_name_their_key() {
    for (text, key) in [
        ("\n[sensors.force]\nbandwidth = 0.0\n", "sensors.force.bandwidth"),
        ("\n[sensors.force]\nnoise = -1.0\n", "sensors.force.noise"),
        ("\n[sensors.force]\nbias = nan\n", "sensors.force.bias"),
        ("\n[sensors.force]\nbandwith = 5.0\n", "bandwith"),
    ] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/docking.toml");
        let full = std::fs::read_to_string(path).unwrap() + text;
        let e = Scenario::parse(&full, "s.toml", "s").expect_err(text).to_string();
        assert!(e.contains(key), "{text}: {e}");
    }
}
