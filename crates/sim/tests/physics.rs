//! Physics checked against mathematics: energy conservation of the conservative full model,
//! monotone energy with damping, and agreement of the full and reduced models where the paper's
//! approximation holds (m_m, m_e << M).

use aeroarm_core::contact::Wall;
use aeroarm_core::params::PlantParams;
use aeroarm_core::planar::plant::{Loads, ModelKind, Plant};
use aeroarm_core::planar::{Input, State};
use aeroarm_sim::integrate::{Integrator, Rk4};
use aeroarm_sim::runner::{run, HeldInput, MemoryRecorder};
use aeroarm_sim::scenario::Scenario;

fn moving_state() -> State {
    // every velocity nonzero
    State::from_column_slice(&[0.1, 1.0, 0.2, 0.05, 0.1, 0.3, -0.2, 0.8, 0.15, -0.25])
}

fn plant(params: PlantParams) -> Plant {
    Plant { model: ModelKind::Full, params, wall: Wall::NONE }
}

#[test]
fn full_model_conserves_energy_without_input_or_damping() {
    let p = plant(PlantParams::TABLE_I);
    let sys = HeldInput::new(&p, Input::default());
    let mut x = moving_state();
    let e0 = p.energy(&x);
    let mut rk = Rk4 { step: 1e-4 };
    let mut mode = false;
    let mut worst: f64 = 0.0;
    for k in 0..100 {
        rk.advance(&sys, k as f64 * 0.1, (k + 1) as f64 * 0.1, &mut x, &mut mode, &mut |_| {}).unwrap();
        worst = worst.max(((p.energy(&x) - e0) / e0).abs());
    }
    eprintln!("full model, u = 0, D = 0: max relative energy drift over 10 s = {worst:e}");
    assert!(worst < 5e-11, "relative energy drift {worst:e} over 10 s");
    // the arm really moved relative to the body: not a trivial rigid fall
    assert!((x[4] - 0.1).abs() > 0.1, "d_e = {}", x[4]);
}

#[test]
fn damping_never_increases_energy() {
    let p = plant(PlantParams { damping: [0.2, 0.2, 0.01, 0.5, 0.5], ..PlantParams::TABLE_I });
    let sys = HeldInput::new(&p, Input::default());
    let mut x = moving_state();
    let mut e = p.energy(&x);
    let e0 = e;
    let mut rk = Rk4 { step: 1e-4 };
    let mut mode = false;
    for k in 0..10_000 {
        rk.advance(&sys, k as f64 * 1e-3, (k + 1) as f64 * 1e-3, &mut x, &mut mode, &mut |_| {}).unwrap();
        let e1 = p.energy(&x);
        assert!(e1 <= e + 1e-12 * e0.abs(), "energy rose from {e} to {e1} at step {k}");
        e = e1;
    }
    assert!(e < e0 - 1e-3, "damping dissipated nothing: {e0} -> {e}");
}

/// UAV trajectory difference (max |[x, y, theta]| error) between the full and reduced models on
/// the hover scenario with the arm's masses (and its force-valued gains) scaled by `scale`.
fn full_vs_reduced_gap(scale: f64) -> f64 {
    let text = format!(
        r#"duration = 4.0
[plant]
effector_mass = {me}
link_mass = {mm}
link_inertia = 0.0
effector_inertia = 0.0
[initial]
q = [0.0, 1.0, 0.0, 0.0, 0.1]
[controller]
epsilon_m = {eps_m}
[reference]
d_e = {{ offset = 0.1, amplitude = 0.05, frequency = 0.5 }}
d_m = {{ offset = 0.0, amplitude = 0.03, frequency = 0.3 }}
[sim]
output_rate = 100.0
"#,
        me = 0.1 * scale,
        mm = 0.01 * scale,
        // the arm law's gains are forces: scale them with the mass so the arm loop keeps its
        // bandwidth (k2_m / m) and stays well inside the 1 kHz sampling
        eps_m = 0.2 * scale,
    );
    let mut rows = Vec::new();
    for model in ["full", "reduced"] {
        let t = text.replace("[plant]", &format!("[plant]\nmodel = \"{model}\""));
        let s = Scenario::parse(&t, "gap", "gap").unwrap();
        let mut rec = MemoryRecorder::default();
        run(&s, &mut rec, &mut |_| {}).unwrap();
        rows.push(rec.rows);
    }
    rows[0]
        .iter()
        .zip(&rows[1])
        .map(|(a, b)| (0..3).map(|i| (a.state[i] - b.state[i]).abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max)
}

#[test]
fn full_and_reduced_models_agree_when_the_arm_is_light() {
    let gaps: Vec<f64> = [1.0, 0.1, 0.01].iter().map(|&s| full_vs_reduced_gap(s)).collect();
    // The approximation error is first order in m/M (measured: 0.127, 0.0128, 0.00129 m over 4 s):
    // each tenfold lighter arm must shrink the gap at least eightfold.
    assert!(gaps[1] < gaps[0] / 8.0, "gaps {gaps:?}");
    assert!(gaps[2] < gaps[1] / 8.0, "gaps {gaps:?}");
    assert!(gaps[2] < 2e-3, "gaps {gaps:?}");
}

#[test]
fn prebuilt_solver_gives_the_same_derivative() {
    use aeroarm_core::contact::{ContactLaw, Friction};
    let wall = Wall {
        x: 0.25,
        velocity: 0.0,
        law: ContactLaw::KelvinVoigt { stiffness: 1000.0, damping: 10.0 },
        unilateral: true,
        friction: Friction::NONE,
    };
    let p = Plant { wall, ..plant(PlantParams { h: 0.02, damping: [0.1; 5], ..PlantParams::TABLE_I }) };
    let rough = Friction { viscous: 0.5, coulomb: 0.4, velocity_scale: 0.01 };
    let p_rough = Plant { wall: Wall { friction: rough, ..wall }, ..p };
    let solver = p.solver().expect("Table I parameters are in range");
    let u = Input { thrust: 18.5, flap: 0.7, f_m: 1.1, f_e: -0.4 };
    let windy = Loads { uav: [0.8, -0.3], effector: [-0.2, 0.5] };
    let mut x = moving_state();
    for k in 0..50 {
        x[2] = -1.5 + 0.06 * k as f64;
        x[4] = 0.05 + 0.004 * k as f64;
        for mode in [false, true] {
            for (pl, loads) in [(&p, Loads::ZERO), (&p, windy), (&p_rough, windy)] {
                let a = pl.derivative(&x, &u, mode, Some(&loads), None);
                let b = pl.derivative(&x, &u, mode, Some(&loads), Some(&solver));
                assert!((a - b).amax() <= 1e-12 * (1.0 + a.amax()), "k = {k}, mode {mode}: {:e}", (a - b).amax());
            }
        }
    }
}
