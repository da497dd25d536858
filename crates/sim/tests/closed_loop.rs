//! Closed-loop properties the paper proves, on the full model with a stable gain set.

use aeroarm_sim::runner::{run, MemoryRecorder, Row};
use aeroarm_sim::scenario::Scenario;

fn simulate(text: &str) -> (Scenario, Vec<Row>, aeroarm_sim::runner::RunReport) {
    let s = Scenario::parse(text, "test", "test").unwrap();
    let mut rec = MemoryRecorder::default();
    let rep = run(&s, &mut rec, &mut |_| {}).unwrap();
    (s, rec.rows, rep)
}

const HOVER: &str = r#"duration = 20.0
[plant]
model = "full"
[initial]
q = [0.0, 1.0, 0.0, 0.0, 0.1]
[controller]
epsilon = 0.3
epsilon_m = 0.2
kp = 80.0
kd = 0.35
[reference]
x = 0.0
y = 1.0
d_m = 0.0
d_e = 0.1
"#;

#[test]
fn hover_holds() {
    let (_, rows, rep) = simulate(HOVER);
    let last = rows.last().unwrap();
    // The full model's small-body force (the flap holding the arm's weight torque) leaves a
    // steady lateral offset (docs/paper-notes.md: ~0.1 m for eps = 0.3); altitude and attitude hold.
    assert!((last.state[1] - 1.0).abs() < 0.02, "y = {}", last.state[1]);
    assert!(last.state[0].abs() < 0.2, "x = {}", last.state[0]);
    // At rest the horizontal forces balance: the flap force F that holds the arm's weight torque
    // pushes sideways, and the thrust tilts against it: -sin(theta) T + cos(theta) F = 0.
    let (t, f) = (last.control.input.thrust, last.control.input.flap);
    assert!(f > 1.0, "F = {f}: the flap must hold the arm's weight torque (r + d_e) m g / c");
    assert!((last.state[2] - f.atan2(t)).abs() < 1e-5, "theta = {} vs atan(F/T) = {}", last.state[2], f.atan2(t));
    // at rest
    assert!(last.state.fixed_rows::<5>(5).amax() < 3e-4, "{:?}", last.state);
    assert_eq!(rep.metrics.assumption_15_violations, 0);
}

#[test]
fn hover_without_arm_weight_torque_returns_to_the_set_point() {
    // Reduced model: no small-body force, so the nested-saturation loop regulates x, y exactly.
    let text = HOVER.replace("model = \"full\"", "model = \"reduced\"").replace("q = [0.0, 1.0", "q = [0.3, 0.8");
    let (_, rows, _) = simulate(&text);
    let last = rows.last().unwrap();
    assert!(last.state[0].abs() < 3e-3 && (last.state[1] - 1.0).abs() < 3e-3, "{:?}", last.state);
}

#[test]
fn arm_tracks_a_sine_with_forces_inside_the_prop1_bound() {
    let text = HOVER.replace(
        "d_m = 0.0\nd_e = 0.1",
        "d_m = { amplitude = 0.03, frequency = 0.1 }\nd_e = { offset = 0.1, amplitude = 0.05, frequency = 0.2 }",
    );
    let (s, rows, rep) = simulate(&text);
    let r = s.reference.reference();
    // practical tracking after the transient (Prop. 1, third item; f_c = 0 here)
    let worst = rows
        .iter()
        .filter(|row| row.t > 5.0)
        .map(|row| (row.state[4] - row.reference.d_e.value).abs().max((row.state[3] - row.reference.d_m.value).abs()))
        .fold(0.0, f64::max);
    // the link mass m_m is not compensated in the full model: d_m sags by m_m g / (k1 k2 of the arm)
    assert!(worst < 0.05, "arm tracking error {worst}");
    let de_err = rows
        .iter()
        .filter(|row| row.t > 5.0)
        .map(|row| (row.state[4] - row.reference.d_e.value).abs())
        .fold(0.0, f64::max);
    assert!(de_err < 2e-4, "d_e tracking error {de_err}");
    // Prop. 1: |[f_e, f_m]| <= m g + m |d''*|_inf + sqrt(2) lambda_2* eps_m
    let acc = r.d_e.max_abs_d2().hypot(r.d_m.max_abs_d2());
    let bound = s.controller.arm.force_bound(acc);
    assert!(rep.metrics.max_arm_force_commanded <= bound, "{} > {bound}", rep.metrics.max_arm_force_commanded);
    // and the arm really worked (the test can fail): forces of the order of m g at least
    assert!(rep.metrics.max_arm_force > 0.9 * 0.1 * 9.81);
}

#[test]
fn printed_sign_of_kappa_m_diverges() {
    // Erratum: eq. (7) prints +kappa_m. With d_tilde = d - d* that is positive feedback: the arm
    // runs away from its reference within a second or two (until the joint forces saturate).
    let text =
        HOVER.replace("[reference]", "[reference]\n").replace("kd = 0.35", "kd = 0.35\nkappa_m_sign = \"printed\"");
    let text = text.replace("duration = 20.0", "duration = 3.0").replace("d_e = 0.1", "d_e = 0.1001");
    let (_, rows, _) = simulate(&text);
    let worst = rows.iter().map(|row| (row.state[4] - row.reference.d_e.value).abs()).fold(0.0, f64::max);
    assert!(worst > 0.5, "printed sign should diverge; max |d_e - d_e*| = {worst}");
    // the same scenario with the stabilizing sign stays put
    let (_, rows, _) = simulate(&text.replace("kappa_m_sign = \"printed\"", "kappa_m_sign = \"stabilizing\""));
    let worst = rows.iter().map(|row| (row.state[4] - row.reference.d_e.value).abs()).fold(0.0, f64::max);
    assert!(worst < 2e-3, "stabilizing sign: max |d_e - d_e*| = {worst}");
}

#[test]
fn docking_pushes_on_the_wall_with_bounded_arm_forces() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/docking.toml");
    let s = Scenario::load(&path).unwrap();
    let mut rec = MemoryRecorder::default();
    let rep = run(&s, &mut rec, &mut |_| {}).unwrap();
    let m = &rep.metrics;
    assert!(m.time_in_contact > 10.0, "time in contact {}", m.time_in_contact);
    assert!(m.max_f_c > 0.1, "max f_c {}", m.max_f_c);
    let r = s.reference.reference();
    let bound = s.controller.arm.force_bound(r.d_e.max_abs_d2().hypot(r.d_m.max_abs_d2()));
    assert!(m.max_arm_force_commanded <= bound);
    // the runtime monitor agrees: Prop. 1's bound held, whatever f_c was
    assert_eq!(m.prop1_force_bound, bound);
    assert!(m.prop1_bound_held() && m.prop1_ratio_commanded() < 1.0 && m.prop1_ratio() <= m.prop1_ratio_commanded());
    assert_eq!(m.assumption_15_violations, 0);
    // the wall never pulls
    assert!(rec.rows.iter().all(|row| row.contact.force >= 0.0));
    // the UAV is still flying near its set point at the end
    let last = rec.rows.last().unwrap();
    assert!((last.state[1] - 1.0).abs() < 0.015 && (last.state[0] - 0.75).abs() < 0.3, "{:?}", last.state);
}

/// A short closed-loop contact scenario: the arm extends into a stiff wall and stays there.
const CONTACT: &str = r#"duration = 3.0
[initial]
q = [0.0, 1.0, 0.0, 0.0, 0.05]
[contact]
model = "kelvin-voigt"
wall_x = 0.28
stiffness = 5000.0
damping = 20.0
[reference]
d_e = [[0.2, 0.05], [1.2, 0.2]]
[sim]
output_rate = 100.0
"#;

fn final_state(text: &str) -> (aeroarm_core::planar::State, aeroarm_sim::runner::RunReport) {
    let (_, _, rep) = simulate(text);
    (rep.final_state, rep)
}

#[test]
fn rk4_converges_at_order_four_through_contact_onset() {
    // Same controller samples (1 kHz) for every step size: the only difference is integration.
    let (reference, rep) =
        final_state(&CONTACT.replace("[sim]", "[sim]\nintegrator = \"dp5\"\nrtol = 1e-12\natol = 1e-14\nstep = 1e-4"));
    assert!(rep.metrics.contact_onsets >= 1 && rep.metrics.time_in_contact > 1.0, "{:?}", rep.metrics);
    let err = |h: f64| {
        let (x, _) = final_state(&CONTACT.replace("[sim]", &format!("[sim]\nstep = {h}")));
        (x - reference).amax()
    };
    let e: Vec<f64> = [1e-3, 5e-4, 2.5e-4].iter().map(|&h| err(h)).collect();
    let orders: Vec<f64> = e.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("RK4 through contact: errors {e:?}, observed orders {orders:?}");
    for o in &orders {
        assert!(*o > 3.5, "RK4 order through contact: {orders:?} (errors {e:?})");
    }
}

#[test]
fn dp5_and_rk4_agree_on_docking() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/docking.toml");
    let text = std::fs::read_to_string(path).unwrap().replace("duration = 60.0", "duration = 40.0");
    let (a, ra) = final_state(&text);
    let (b, rb) = final_state(&text.replace("integrator = \"rk4\"", "integrator = \"dp5\""));
    eprintln!("docking 40 s: |rk4 - dp5| = {:e}, steps rk4 {} dp5 {}", (a - b).amax(), ra.stats.steps, rb.stats.steps);
    assert!((a - b).amax() < 1e-11, "rk4 vs dp5 final states differ by {}", (a - b).amax());
    assert!((ra.metrics.time_in_contact - rb.metrics.time_in_contact).abs() < 1e-10);
    assert!(rb.stats.steps < ra.stats.steps, "dp5 should need fewer steps than rk4 at 1e-4 s");
}

/// docs/paper.md, Fig. 4: when x* moves on into the wall while the arm pushes, the paper's law
/// keeps x on x* (it compensates the arm force it applies; f_c reaches the UAV only through the
/// arm) and the soft arm yields. In the design model, where this is exact, x ends on x*.
#[test]
fn moving_the_set_point_into_the_wall_compresses_the_arm_not_the_uav() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/docking_into_wall.toml");
    let text = std::fs::read_to_string(path).unwrap().replace("model = \"full\"", "model = \"reduced\"");
    let (_, rows, rep) = simulate(&text);
    let last = rows.last().unwrap();
    assert_eq!(last.reference.x.value, 0.95);
    assert!((last.state[0] - 0.95).abs() < 2e-5, "x = {} should follow x* = 0.95", last.state[0]);
    // the arm was pushed back by (nearly) the 0.2 m the set point moved
    assert!(last.state[4] < 0.01, "d_e = {}", last.state[4]);
    assert!(last.contact.force > 0.5 && last.contact.active, "f_c = {}", last.contact.force);
    // the vehicle leans back against the arm's push: theta ~ -f_e / T
    let lean = -last.control.input.f_e / last.control.input.thrust;
    assert!((last.state[2] - lean).abs() < 0.1 * lean.abs(), "theta {} vs -f_e/T {}", last.state[2], lean);
    assert!(rep.metrics.prop1_bound_held());
}
