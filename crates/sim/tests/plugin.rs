//! The open seams: a controller written outside the library crates runs through the same runner
//! (zero-order hold, clamping, realism, metrics, recording) as a shipped one; `step` advances one
//! control period; `[controller.model]` is what the controller believes.

use aeroarm_core::control::{ControlOutput, Controller, ExternalCommand, Measurement};
use aeroarm_core::math::{arg, sat};
use aeroarm_core::planar::Input;
use aeroarm_core::reference::ReferenceSample;
use aeroarm_sim::runner::{run, run_model, step, MemoryRecorder, Row, SimData};
use aeroarm_sim::scenario::Scenario;
use nalgebra::Vector2;

/// The paper's law (eqs. 7-9, 16-18, 20-22), written again from the paper with only the core's
/// `sat` and `arg`, outside the library: no field of the shipped controller is used.
#[derive(Clone, Copy, Debug)]
struct PaperAgain {
    gains: [f64; 4], // k1*, k2*, lambda1*, lambda2*
    eps: f64,
    eps_m: f64,
    kp: f64,
    kd: f64,
    uav_mass: f64,
    m: f64,
    g: f64,
    r: f64,
    h: f64,
    c: f64,
    f_lim: f64, // |f_e|, |f_m| <= f_lim (eq. 16 uses the applied forces)
}

impl PaperAgain {
    /// lambda2 sigma(k2/lambda2 (e_dot + lambda1 sigma(k1/lambda1 e))), componentwise, eqs. (8)/(17)
    fn nested(&self, eps: f64, e: f64, e_dot: f64) -> f64 {
        let [k1, k2, l1, l2] = self.gains;
        let (k1, k2, l1, l2) = (eps * k1, eps * k2, l1, eps * l2);
        l2 * sat(k2 / l2 * (e_dot + l1 * sat(k1 / l1 * e)))
    }
}

impl Controller for PaperAgain {
    type Memory = ();
    fn init(&self) {}
    fn update(&self, _: &mut (), _t: f64, m: &Measurement, r: &ReferenceSample) -> ControlOutput {
        let x = &m.state;
        let (s, c) = libm::sincos(x[2]);
        let mg = self.m * self.g;
        // eq. (7) with the stabilizing sign
        let f_e = s * mg + self.m * r.d_e.d2 - self.nested(self.eps_m, x[4] - r.d_e.value, x[9] - r.d_e.d1);
        let f_m = c * mg + self.m * r.d_m.d2 - self.nested(self.eps_m, x[3] - r.d_m.value, x[8] - r.d_m.d1);
        let (fe, fm) = (f_e.clamp(-self.f_lim, self.f_lim), f_m.clamp(-self.f_lim, self.f_lim));
        // eq. (17): v_c = [0, M g] - kappa
        let vc = Vector2::new(
            -self.nested(self.eps, x[0] - r.x.value, x[5] - r.x.d1),
            self.uav_mass * self.g - self.nested(self.eps, x[1] - r.y.value, x[6] - r.y.d1),
        );
        // eq. (16)
        let root = (vc.norm_squared() - fe * fe).max(0.0).sqrt();
        let theta_c = arg(vc) + arg(Vector2::new(fe, root));
        // eqs. (20)-(22)
        let tau = -(x[3] - self.h) * fe + (self.r + x[4]) * fm - self.kp * ((x[2] - theta_c) + self.kd * x[7]);
        let u = Input { thrust: root + fm, flap: tau / self.c, f_m, f_e };
        ControlOutput { theta_c, v_c: [vc.x, vc.y], ..ControlOutput::from_command(u) }
    }
}

fn paper_again(scn: &Scenario) -> PaperAgain {
    let k = &scn.gains;
    let n = &scn.nominal;
    PaperAgain {
        gains: [k.k1, k.k2, k.lambda1, k.lambda2],
        eps: k.epsilon,
        eps_m: k.epsilon_m,
        kp: k.kp,
        kd: k.kd,
        uav_mass: n.uav_mass,
        m: n.effector_mass,
        g: n.gravity,
        r: n.r,
        h: n.h,
        c: n.c,
        f_lim: scn.controller.limits.f_e.hi,
    }
}

/// Docking with every realism model on: sensor noise, bias and delay, actuator lag and rate
/// limits, wind and a gust, wall friction, and h != 0 so eq. (21)'s (d_m - h) term acts.
const REALISTIC_DOCKING: &str = r#"
duration = 12.0
[plant]
h = 0.03
[initial]
q = [0.0, 1.0, 0.0, 0.0, 0.05]
[contact]
model = "kelvin-voigt"
wall_x = 0.95
stiffness = 2000.0
damping = 20.0
friction_viscous = 0.5
friction_coulomb = 0.2
[reference]
x = [[0.0, 0.0], [4.0, 0.75]]
d_e = [[0.0, 0.05], [5.0, 0.05], [8.0, 0.2]]
[sensors]
noise = { x = 1e-3, y = 1e-3, theta = 2e-3, theta_dot = 1e-2 }
bias = { x = 2e-3 }
delay = 2
seed = 7
[actuators]
time_constant = { thrust = 0.02, flap = 0.01 }
rate_limit = { f_e = 200.0 }
[disturbances]
wind = [0.3, -0.1]
gust = { model = "one-minus-cosine", amplitude = [0.5, 0.2], start = 3.0, length = 1.0 }
seed = 3
"#;

fn rows_of<C: Controller, L: aeroarm_core::contact::NormalForceLaw>(
    model: &aeroarm_sim::runner::Model<aeroarm_core::family::Planar, C, L>,
) -> (Vec<Row>, aeroarm_sim::runner::RunReport) {
    let mut rec = MemoryRecorder::default();
    let rep = run_model(model, &mut rec, &mut |_| {}).unwrap();
    (rec.rows, rep)
}

fn assert_same_rows(a: &[Row], b: &[Row]) {
    assert_eq!(a.len(), b.len());
    for (ra, rb) in a.iter().zip(b) {
        let (va, vb) = (aeroarm_io::values(ra), aeroarm_io::values(rb));
        for (i, (x, y)) in va.iter().zip(vb.iter()).enumerate() {
            let same = x == y || (x.is_nan() && y.is_nan());
            assert!(same, "t = {}: column {} differs: {x} vs {y}", ra.t, aeroarm_io::COLUMNS[i].name);
        }
    }
}

#[test]
fn an_outside_controller_gets_the_same_hold_clamping_realism_and_metrics() {
    let scn = Scenario::parse(REALISTIC_DOCKING, "realistic", "realistic").unwrap();
    assert!(scn.realism.sensors.is_some() && scn.realism.actuators.is_some() && scn.realism.disturbances.is_some());
    let (shipped, rep_s) = rows_of(&scn.model());
    let (outside, rep_o) = rows_of(&scn.model().with_controller(paper_again(&scn)));
    // the run touches the wall and saturates something, so clamping and contact are exercised
    assert!(rep_s.metrics.contact_onsets >= 1, "{:?}", rep_s.metrics);
    assert!(shipped.iter().any(|r| r.contact.force > 1.0));
    // Same law, same arithmetic: the same trajectories, column for column, bit for bit.
    assert_same_rows(&shipped, &outside);
    assert!(rep_s.stop.is_none(), "{:?}", rep_s.stop);
    assert_eq!(rep_s.metrics.contact_onsets, rep_o.metrics.contact_onsets);
    assert_eq!(rep_s.metrics.saturation_first_t, rep_o.metrics.saturation_first_t);
    assert!((rep_s.metrics.max_position_error - rep_o.metrics.max_position_error).abs() < 1e-9);
}

#[test]
fn the_runner_clamps_what_an_outside_law_commands() {
    // A law that commands far outside every range: the applied input is the range's edge and the
    // saturation metrics count every sample.
    #[derive(Clone, Copy)]
    struct Wild;
    impl Controller for Wild {
        type Memory = u64;
        fn init(&self) -> u64 {
            0
        }
        fn update(&self, k: &mut u64, _: f64, _: &Measurement, _: &ReferenceSample) -> ControlOutput {
            *k += 1;
            ControlOutput::from_command(Input { thrust: 1e3, flap: -1e3, f_m: 1e3, f_e: -1e3 })
        }
    }
    let scn = Scenario::parse("duration = 0.05\n[initial]\nq = [0.0, 5.0, 0.0, 0.0, 0.05]\n", "w", "w").unwrap();
    let (rows, rep) = rows_of(&scn.model().with_controller(Wild));
    let lim = scn.controller.limits;
    for r in &rows {
        assert_eq!(r.applied.to_array(), [lim.thrust.hi, lim.flap.lo, lim.f_m.hi, lim.f_e.lo]);
        assert_eq!(r.control.commanded.thrust, 1e3);
    }
    assert_eq!(rep.metrics.saturation_fraction, [1.0; 4]);
    assert_eq!(rep.samples, 51);
}

#[test]
fn step_with_an_external_command_reproduces_run() {
    // A hardware-in-the-loop loop: the flight law runs outside the simulator, on the state the
    // simulator reports at each control sample, and its command is handed in before each period.
    let scn =
        Scenario::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/docking.toml")).unwrap();
    let mut short = scn.clone();
    short.duration = 20.0;
    short.sim.steps = (20.0 / short.sim.step).round() as u64;
    let (reference_rows, _) = rows_of(&short.model());
    let flight = short.controller;
    let sim = short.model().with_controller(ExternalCommand::default());
    let mut data = SimData::new(&sim);
    let mut flight_mem = flight.init();
    let mut rec = MemoryRecorder::default();
    let mut periods = 0;
    while !data.done {
        let t = data.t(&sim);
        let r = sim.reference.sample(t);
        data.memory = flight.update(&mut flight_mem, t, &Measurement::new(data.state, f64::NAN), &r).commanded;
        step(&sim, &mut data, &mut rec).unwrap();
        periods += 1;
    }
    assert_eq!(periods, 20_001, "one step per control sample, the one at t = duration included");
    // theta_c and v_c are the flight computer's, not recorded by the external law: compare the rest
    let strip = |rows: &[Row]| -> Vec<Row> {
        rows.iter()
            .map(|r| {
                let mut r = *r;
                r.control = ControlOutput { theta_c: 0.0, v_c: [0.0; 2], ..r.control };
                r.control.assumption_15_violated = false;
                r
            })
            .collect()
    };
    assert_same_rows(&strip(&reference_rows), &strip(&rec.rows));
}

#[test]
fn step_and_run_agree_and_step_after_the_end_does_nothing() {
    let scn = Scenario::parse(REALISTIC_DOCKING, "realistic", "realistic").unwrap();
    let model = scn.model();
    let (rows, rep) = rows_of(&model);
    let mut data = SimData::new(&model);
    let mut rec = MemoryRecorder::default();
    while !data.done {
        step(&model, &mut data, &mut rec).unwrap();
    }
    assert_same_rows(&rows, &rec.rows);
    assert_eq!(data.report().metrics, rep.metrics);
    let before = (data.n, data.state, rec.rows.len());
    step(&model, &mut data, &mut rec).unwrap();
    assert_eq!(before, (data.n, data.state, rec.rows.len()));
}

#[test]
fn nominal_model_equal_to_the_plant_changes_nothing() {
    let base = Scenario::parse(REALISTIC_DOCKING, "a", "a").unwrap();
    let same = REALISTIC_DOCKING.replace(
        "[plant]\nh = 0.03",
        "[plant]\nh = 0.03\n[controller.model]\nuav_mass = 1.8\neffector_mass = 0.1\nr = 0.15\nh = 0.03\nc = 0.2",
    );
    let same = Scenario::parse(&same, "b", "b").unwrap();
    assert_eq!(same.nominal, base.nominal);
    let (a, _) = rows_of(&base.model());
    let (b, _) = rows_of(&same.model());
    assert_same_rows(&a, &b);
}

#[test]
fn the_controller_uses_the_nominal_model_not_the_plant() {
    // The controller believes the effector is 0.2 kg (true: 0.1 kg). At hover with the arm at its
    // reference, eq. (7) commands f_m = m_nominal g and the thrust carries M_nominal g + f_m.
    let text = "duration = 0.01\n[initial]\nq = [0.0, 1.0, 0.0, 0.0, 0.05]\n[controller.model]\neffector_mass = 0.2\nuav_mass = 2.0\nr = 0.2\n";
    let scn = Scenario::parse(text, "n", "n").unwrap();
    assert_eq!(scn.plant.params.effector_mass, 0.1);
    let (rows, _) = rows_of(&scn.model());
    let u = rows[0].control.commanded;
    let g = 9.81;
    assert!((u.f_m - 0.2 * g).abs() < 1e-12, "f_m = {}", u.f_m);
    assert!((u.thrust - (2.0 * g + 0.2 * g)).abs() < 1e-12, "T = {}", u.thrust);
    // eq. (21) with the nominal r: F c = (r + d_e) f_m
    assert!((u.flap * 0.2 - (0.2 + 0.05) * 0.2 * g).abs() < 1e-12, "F = {}", u.flap);
    // and the true plant then accelerates upward: more thrust than its weight
    assert!(rows.last().unwrap().state[6] > 0.0);
}

#[test]
fn a_bad_nominal_value_names_its_key() {
    let e = Scenario::parse("duration = 1.0\n[controller.model]\nuav_mass = -1.0\n", "f.toml", "f").unwrap_err();
    let e = e.to_string();
    assert!(e.contains("controller.model.uav_mass") && e.contains("-1"), "{e}");
    let e = Scenario::parse("duration = 1.0\n[controller.model]\nmass = 1.0\n", "f.toml", "f").unwrap_err();
    assert!(e.to_string().contains("mass"), "{e}");
}

#[test]
fn run_of_a_scenario_is_run_model_of_its_model() {
    let scn = Scenario::parse(REALISTIC_DOCKING, "a", "a").unwrap();
    let mut rec = MemoryRecorder::default();
    run(&scn, &mut rec, &mut |_| {}).unwrap();
    assert_same_rows(&rec.rows, &rows_of(&scn.model()).0);
}

/// A normal-force law written outside the crates: a spring-damper `f = k delta + b delta_dot`
/// with the trait's default contact indicator `min(delta, f)` (the shipped Kelvin-Voigt law scales
/// the force to a length instead: a different guard function with the same roots).
#[derive(Clone, Copy, Debug, PartialEq)]
struct SpringDamper {
    k: f64,
    b: f64,
}

impl aeroarm_core::contact::NormalForceLaw for SpringDamper {
    fn branch_force(&self, delta: f64, delta_dot: f64) -> f64 {
        self.k * delta + self.b * delta_dot
    }
}

#[test]
fn an_outside_contact_law_runs_through_the_plant_and_the_event_location() {
    let scn = Scenario::parse(REALISTIC_DOCKING, "kv", "kv").unwrap();
    let (shipped, rep_s) = rows_of(&scn.model());
    let (outside, rep_o) = rows_of(&scn.model().with_contact_law(SpringDamper { k: 2000.0, b: 20.0 }));
    assert!(rep_s.metrics.contact_onsets >= 1 && rep_s.metrics.max_f_c > 1.0, "{:?}", rep_s.metrics);
    assert_eq!(rep_s.metrics.contact_onsets, rep_o.metrics.contact_onsets);
    // switch times agree to the root finder's tolerance
    assert!((rep_s.metrics.time_in_contact - rep_o.metrics.time_in_contact).abs() < 1e-9);
    let worst = shipped
        .iter()
        .zip(&outside)
        .flat_map(|(a, b)| {
            aeroarm_io::values(a).into_iter().zip(aeroarm_io::values(b)).map(|(x, y)| (x - y).abs() / (1.0 + x.abs()))
        })
        .filter(|d| !d.is_nan())
        .fold(0.0f64, f64::max);
    assert!(worst < 1e-9, "the law through the trait and the shipped Kelvin-Voigt law differ by {worst:e}");
    // and a law that is not the shipped one changes the run: the seam is really used
    let (stiffer, _) = rows_of(&scn.model().with_contact_law(SpringDamper { k: 8000.0, b: 20.0 }));
    let max_f = |rows: &[Row]| rows.iter().map(|r| r.contact.force).fold(0.0, f64::max);
    assert!((max_f(&stiffer) - max_f(&shipped)).abs() > 0.05, "{} vs {}", max_f(&stiffer), max_f(&shipped));
}

/// A reference generator written outside the crates: hold x* at a constant and the rest at the
/// initial values, as a planner or a teleoperation input would hand them in.
struct HoldX {
    x: f64,
    y: f64,
    d_e: f64,
}

impl aeroarm_core::reference::ReferenceSignal for HoldX {
    fn sample(&self, _t: f64) -> ReferenceSample {
        use aeroarm_core::reference::Sample;
        let c = |v| Sample { value: v, ..Sample::default() };
        ReferenceSample { x: c(self.x), y: c(self.y), d_m: c(0.0), d_e: c(self.d_e), f_c: c(0.0) }
    }
    fn arm_accel_bound(&self) -> f64 {
        0.0
    }
}

#[test]
fn an_outside_reference_is_what_the_controller_follows() {
    // The same set point written in the file and handed in through the seam: the same rows.
    let base = "duration = 4.0\n[initial]\nq = [0.0, 1.0, 0.0, 0.0, 0.05]\n";
    let in_file = Scenario::parse(&format!("{base}[reference]\nx = 0.3\n"), "f", "f").unwrap();
    let scn = Scenario::parse(base, "b", "b").unwrap();
    let (a, rep_a) = rows_of(&in_file.model());
    let (b, rep_b) = rows_of(&scn.model().with_reference(HoldX { x: 0.3, y: 1.0, d_e: 0.05 }));
    assert_same_rows(&a, &b);
    assert_eq!(rep_a.metrics.prop1_force_bound, rep_b.metrics.prop1_force_bound);
    // and it is really followed: the UAV moves towards x* = 0.3
    assert!(b.last().unwrap().state[0] > 0.1, "x = {}", b.last().unwrap().state[0]);
}
