//! The runner steps the paper's case (full model, no disturbance model, frictionless fixed wall)
//! with `runner::PaperCase`, its other runs with the general `runner::HeldInput`: the two systems
//! give the same numbers, bit for bit, through contact onset and release, with RK4 and DP5.

use aeroarm_core::planar::State;
use aeroarm_sim::integrate::{DormandPrince, Integrator, Rk4, Stats, Switch};
use aeroarm_sim::runner::{HeldInput, PaperCase};
use aeroarm_sim::scenario::Scenario;

/// Integrate `[t0, t1]` in ten pieces (a piece per control period) from `(x, mode)` with `integ`
/// and `sys`; the end state, mode, switch times and work.
fn pieces<S: aeroarm_sim::integrate::HybridSystem<10, Mode = bool>, I: Integrator + Clone>(
    integ: &I,
    sys: &S,
    (t0, t1): (f64, f64),
    mut x: State,
    mut mode: bool,
) -> (State, bool, Vec<f64>, Stats) {
    let mut integ = integ.clone();
    let mut switches = Vec::new();
    let mut stats = Stats::default();
    for i in 0..10 {
        let (a, b) = (t0 + (t1 - t0) * i as f64 / 10.0, t0 + (t1 - t0) * (i + 1) as f64 / 10.0);
        let st = integ.advance(sys, a, b, &mut x, &mut mode, &mut |s: Switch<bool>| switches.push(s.t)).unwrap();
        stats += st;
    }
    (x, mode, switches, stats)
}

#[test]
fn the_paper_case_system_is_the_general_one_bit_for_bit() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/docking.toml");
    let scn = Scenario::load(&path).unwrap();
    let plant = scn.plant;
    let solver = plant.solver().expect("the full model's solver");
    assert!(plant.is_paper_case(None, Some(&solver)));
    // the effector 2 mm short of the wall, moving into it; an input that pulls the arm back so
    // that it bounces off again (onset and release inside the interval)
    let x0 = State::from_row_slice(&[0.758, 1.0, 0.01, 0.0, 0.19, 0.05, 0.0, 0.0, 0.0, 0.4]);
    let u = aeroarm_core::planar::Input { thrust: 18.6, flap: 0.02, f_m: 1.0, f_e: -3.0 };
    let general = HeldInput::new(&plant, u);
    let fast = PaperCase { plant: &plant, input: u, solver };
    let mode0 = plant.contact_mode(&x0);
    assert!(!mode0);
    for (name, a, b) in [
        (
            "rk4",
            pieces(&Rk4::new(1e-4), &general, (0.0, 0.2), x0, mode0),
            pieces(&Rk4::new(1e-4), &fast, (0.0, 0.2), x0, mode0),
        ),
        (
            "dp5",
            pieces(&DormandPrince::new(1e-9, 1e-12, 1e-3), &general, (0.0, 0.2), x0, mode0),
            pieces(&DormandPrince::new(1e-9, 1e-12, 1e-3), &fast, (0.0, 0.2), x0, mode0),
        ),
    ] {
        assert!(a.2.len() >= 2, "{name}: onset and release expected, switches at {:?}", a.2);
        println!("{name}: switches at {:?}, {:?}", a.2, a.3);
        assert_eq!(a.0.map(f64::to_bits), b.0.map(f64::to_bits), "{name}: end state");
        assert_eq!((a.1, &a.2, a.3), (b.1, &b.2, b.3), "{name}: mode, switch times, work");
    }
}
