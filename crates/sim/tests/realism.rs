//! The realism models in closed loop: each does what its definition says, seen through a run.

use aeroarm_sim::runner::{run, MemoryRecorder, Row};
use aeroarm_sim::scenario::Scenario;

fn simulate(text: &str) -> Vec<Row> {
    let s = Scenario::parse(text, "test", "test").unwrap();
    let mut rec = MemoryRecorder::default();
    let rep = run(&s, &mut rec, &mut |_| {}).unwrap();
    assert!(rep.stop.is_none(), "{:?}", rep.stop);
    rec.rows
}

#[test]
fn wall_friction_opposes_sliding_in_closed_loop() {
    // The arm presses on the wall while the UAV climbs: the end effector slides up the wall.
    let rows = simulate(
        "duration = 6.0\n[contact]\nmodel = \"kelvin-voigt\"\nwall_x = 0.19\nfriction_viscous = 2.0\nfriction_coulomb = 0.4\n\
         [reference]\ny = [[1.0, 1.0], [5.0, 1.3]]\n",
    );
    let mut sliding = 0;
    for (a, b) in rows.iter().zip(rows.iter().skip(1)) {
        let v = (b.effector[1] - a.effector[1]) / (b.t - a.t);
        if a.contact.active && b.contact.active && v.abs() > 1e-3 {
            sliding += 1;
            let f = 0.5 * (a.friction + b.friction);
            assert!(f * v < 0.0, "friction {f} N does not oppose sliding at {v} m/s (t = {})", a.t);
        }
    }
    assert!(sliding > 50, "the effector must slide along the wall ({sliding} sliding samples)");
}

#[test]
fn constant_wind_pushes_the_uav_downwind_by_the_loop_stiffness() {
    // No integral action: a wind force F_w leaves an offset F_w / (k1 k2) in the linear region.
    let rows = simulate("duration = 40.0\n[plant]\nmodel = \"reduced\"\n[disturbances]\nwind = [0.5, 0.0]\n");
    let last = rows.last().unwrap();
    let (eps, k1s, k2s) = (0.3, 1.0, 150.0);
    let stiffness = (eps * k1s) * (eps * k2s);
    assert!((last.state[0] - 0.5 / stiffness).abs() < 1e-3, "x = {} vs {}", last.state[0], 0.5 / stiffness);
    assert_eq!(last.external.uav, [0.5, 0.0]);
}

#[test]
fn sensor_bias_shifts_the_hover_point() {
    // A +2 cm bias on the measured x makes the loop hold the true x 2 cm short.
    let rows = simulate("duration = 40.0\n[plant]\nmodel = \"reduced\"\n[sensors]\n[sensors.bias]\nx = 0.02\n");
    let last = rows.last().unwrap();
    assert!((last.state[0] + 0.02).abs() < 1e-4, "x = {}", last.state[0]);
    assert!((last.measured.state[0] - last.state[0] - 0.02).abs() < 1e-12);
}

#[test]
fn actuator_lag_delays_the_applied_input() {
    let rows = simulate(
        "duration = 3.0\n[actuators]\ntime_constant = { thrust = 0.1 }\n[reference]\ny = [[0.5, 1.0], [1.0, 1.2]]\n\
         [sim]\noutput_rate = 1000.0\n",
    );
    // the applied thrust lags the (clamped) command while the UAV climbs
    let lagging = rows.iter().filter(|r| (r.applied.thrust - r.control.input.thrust).abs() > 0.05).count();
    assert!(lagging > 100, "{lagging}");
    // and relaxes towards it with tau = 0.1 s: the gap never grows while the command is steady
    let last = rows.last().unwrap();
    assert!((last.applied.thrust - last.control.input.thrust).abs() < 1e-3);
}

#[test]
fn effector_pulse_is_felt_by_the_arm() {
    let base = "duration = 3.0\n[plant]\nmodel = \"reduced\"\n";
    let quiet = simulate(base);
    let pushed = simulate(&format!(
        "{base}[disturbances]\neffector_pulse = {{ force = [-2.0, 0.0], start = 1.0, length = 0.2 }}\n"
    ));
    let at = |rows: &[Row], t: f64| rows.iter().find(|r| (r.t - t).abs() < 1e-9).unwrap().state;
    assert_eq!(at(&quiet, 0.99), at(&pushed, 0.99), "nothing before the pulse");
    // pushed in -x at theta ~ 0: the d_e joint is driven back
    assert!(at(&pushed, 1.2)[4] < at(&quiet, 1.2)[4] - 1e-3);
    assert!(pushed.iter().any(|r| r.external.effector == [-2.0, 0.0]));
}

#[test]
fn same_seed_same_noisy_run_different_seed_different_run() {
    let text = |seed: u64| {
        format!(
            "duration = 1.0\n[sensors]\nseed = {seed}\n[sensors.noise]\ntheta = 0.002\nx_dot = 0.01\n\
             [disturbances]\nseed = {seed}\n[disturbances.gust]\nmodel = \"dryden\"\nintensity = [0.3, 0.1]\ncorrelation_time = 0.5\n"
        )
    };
    let a = simulate(&text(1));
    let b = simulate(&text(1));
    let c = simulate(&text(2));
    let last = |r: &[Row]| r.last().unwrap().state;
    assert_eq!(last(&a), last(&b));
    assert_ne!(last(&a), last(&c));
}
