//! A moving wall (`contact.wall_x` as a signal, issue 12): checked against physics, not against a
//! second copy of the force law.
//!
//! - Galilean invariance: the whole closed loop translating at a constant velocity with the wall
//!   gives the static case's penetration and contact force.
//! - Contact onset on a sine wall crossing an effector at rest: the closed-form time.
//! - Release and re-contact on a retreating and returning wall: the located times against a
//!   bisection of the guard on the RK4 flow of the step.
//! - The force damps on the rate of the penetration, `x_e_dot - x_bar_dot`, by finite differences
//!   of the recorded penetration.
//! - A number and a wall signal that never moves give the same trajectory, bit for bit.
//! - Bad `contact.wall_x` values are errors naming the key.

use aeroarm_core::contact::{ContactLaw, Friction, Wall};
use aeroarm_core::params::PlantParams;
use aeroarm_core::planar::plant::{ModelKind, Plant};
use aeroarm_core::planar::{idx, Coords, Input, State};
use aeroarm_core::reference::ReferenceSample;
use aeroarm_core::reference::ReferenceSignal;
use aeroarm_sim::integrate::{HybridSystem, Integrator, Rk4, Switch};
use aeroarm_sim::runner::{run_model, HeldInput, MemoryRecorder, Row, WallMotion};
use aeroarm_sim::scenario::{Scenario, ScenarioError, SignalSpec};

fn parse(text: &str) -> Scenario {
    Scenario::parse(text, "test", "test").unwrap_or_else(|e| panic!("{e}"))
}

fn rows_of(model: &aeroarm_sim::runner::Model) -> Vec<Row> {
    let mut rec = MemoryRecorder::default();
    let rep = run_model(model, &mut rec, &mut |_| {}).expect("run");
    assert!(rep.stop.is_none(), "{:?}", rep.stop);
    rec.rows
}

/// The paper's law in contact from 0.4 s on: the arm extends into a KV wall at 1.02 m.
const PUSH: &str = r#"
duration = 3.0
[plant]
model = "full"
[initial]
q = [0.75, 1.0, 0.0, 0.0, 0.10]
[contact]
model = "kelvin-voigt"
wall_x = 1.02
stiffness = 1000.0
damping = 10.0
[controller]
kind = "paper"
[reference]
x = 0.75
y = 1.0
d_e = [[0.1, 0.10], [1.1, 0.20]]
[sim]
output_rate = 1000.0
"#;

/// x* + v t: the references of a frame moving at `v` along x.
struct Boosted<R> {
    inner: R,
    v: f64,
}

impl<R: ReferenceSignal> ReferenceSignal for Boosted<R> {
    fn sample(&self, t: f64) -> ReferenceSample {
        let mut r = self.inner.sample(t);
        r.x.value += self.v * t;
        r.x.d1 += self.v;
        r
    }
}

/// A wall translating at constant velocity: x_bar = x0 + v t.
struct Ramp {
    x0: f64,
    v: f64,
}

impl WallMotion for Ramp {
    fn at(&self, t: f64) -> (f64, f64) {
        (self.x0 + self.v * t, self.v)
    }
}

#[test]
fn a_wall_translating_with_the_whole_system_changes_nothing_galilean_invariance() {
    let scn = parse(PUSH);
    let still = rows_of(&scn.model());
    let v = 0.3;
    let mut moving =
        scn.model().with_reference(Boosted { inner: scn.reference.clone(), v }).with_wall_motion(Ramp { x0: 1.02, v });
    moving.initial[idx::RATE + idx::X] += v;
    let moving = rows_of(&moving);
    assert_eq!(still.len(), moving.len());
    let in_contact = still.iter().filter(|r| r.contact.active).count();
    assert!(in_contact > still.len() / 2, "the static case must push on the wall: {in_contact} rows in contact");
    let peak = still.iter().map(|r| r.contact.force).fold(0.0, f64::max);
    assert!(peak > 0.3, "peak f_c {peak}");
    for (a, b) in still.iter().zip(&moving) {
        assert_eq!(a.t, b.t);
        let shift = v * a.t;
        assert!((b.wall_x - (1.02 + shift)).abs() < 1e-12, "t {}: wall at {}", a.t, b.wall_x);
        assert_eq!(a.contact.active, b.contact.active, "t {}", a.t);
        let close = |x: f64, y: f64, tol: f64, what: &str| assert!((x - y).abs() < tol, "t {}: {what} {x} vs {y}", a.t);
        close(a.contact.penetration, b.contact.penetration, 1e-9, "penetration");
        close(a.contact.penetration_rate, b.contact.penetration_rate, 1e-9, "penetration rate");
        close(a.contact.force, b.contact.force, 1e-9, "f_c");
        close(a.state[idx::X] + shift, b.state[idx::X], 1e-9, "x");
        close(a.state[idx::RATE + idx::X] + v, b.state[idx::RATE + idx::X], 1e-9, "x_dot");
        close(a.state[idx::D_E], b.state[idx::D_E], 1e-9, "d_e");
        close(a.effector[0] + shift, b.effector[0], 1e-9, "x_e");
    }
}

/// Free fall (no input): every body falls alike, so x, theta and the joints stay put and the end
/// effector's x stays at x_e = x + r + d_e.
fn free_plant(wall_x: f64) -> Plant {
    let law = ContactLaw::KelvinVoigt { stiffness: 1000.0, damping: 10.0 };
    Plant {
        model: ModelKind::Full,
        params: PlantParams::TABLE_I,
        wall: Wall { x: wall_x, velocity: 0.0, law, unilateral: true, friction: Friction::NONE },
    }
}

#[test]
fn onset_on_a_sine_wall_crossing_an_effector_at_rest_is_the_closed_form_time() {
    // x_e = 0 + r + d_e = 0.2 m; the wall x_bar = 0.25 + 0.1 sin(pi t) first reaches it when
    // sin(pi t) = -1/2 on its way down: t* = 7/6 s.
    let sine =
        SignalSpec::Sine(aeroarm_core::reference::Sine { offset: 0.25, amplitude: 0.1, frequency: 0.5, phase: 0.0 });
    let want = 7.0 / 6.0;
    for step in [1e-3, 1e-4] {
        let plant = free_plant(0.25);
        let sys = HeldInput::new(&plant, Input::default()).with_wall_motion(Some(&sine));
        let q = Coords::new(0.0, 1.0, 0.0, 0.0, 0.05);
        let mut x = aeroarm_core::planar::state_from(&q, &Coords::zeros());
        let mut mode = false;
        let mut switches = Vec::new();
        Rk4 { step }.advance(&sys, 0.0, 1.2, &mut x, &mut mode, &mut |s: Switch<bool>| switches.push(s)).unwrap();
        // (the struck effector is knocked off the wall again at ~1.19 s)
        assert!(!switches.is_empty() && switches.iter().filter(|s| s.to).count() == 1, "{switches:?}");
        let s = switches[0];
        assert!(s.to && !s.from);
        assert!((s.t - want).abs() < 1e-9, "step {step}: onset at {} s, closed form {want} s", s.t);
        // a wall fixed where the moving one starts would never be touched
        let fixed = HeldInput::new(&plant, Input::default());
        let mut x = aeroarm_core::planar::state_from(&q, &Coords::zeros());
        let mut mode = false;
        let mut none = 0;
        Rk4 { step }.advance(&fixed, 0.0, 1.2, &mut x, &mut mode, &mut |_| none += 1).unwrap();
        assert_eq!(none, 0);
    }
}

/// One classic RK4 step of length `t1 - t0` in `mode`: the integrator's own flow map.
fn rk4<S: HybridSystem<10, Mode = bool>>(sys: &S, t0: f64, t1: f64, x: &State, mode: bool) -> State {
    let h = t1 - t0;
    let k1 = sys.derivative(t0, x, mode);
    let k2 = sys.derivative(t0 + 0.5 * h, &(x + k1 * (0.5 * h)), mode);
    let k3 = sys.derivative(t0 + 0.5 * h, &(x + k2 * (0.5 * h)), mode);
    let k4 = sys.derivative(t1, &(x + k3 * h), mode);
    x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

/// The first zero of `guard(s, x(s))` along the RK4 flow of `sys` from `(t0, x0)` in `mode`
/// inside `(t0, t1]`, by bisection (no interpolant, no regula falsi: independent of the
/// integrator's location).
fn bisect_guard<S: HybridSystem<10, Mode = bool>>(
    sys: &S,
    guard: impl Fn(f64, &State) -> f64,
    (t0, t1): (f64, f64),
    x0: &State,
    mode: bool,
) -> f64 {
    let g = |s: f64| guard(s, &rk4(sys, t0, s, x0, mode));
    assert!(guard(t0, x0) > 0.0 && g(t1) <= 0.0, "no crossing bracketed in [{t0}, {t1}]");
    let (mut a, mut b) = (t0, t1);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if g(m) > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    b
}

#[test]
fn release_and_return_on_a_retreating_wall_are_located_on_the_moving_guard() {
    // The effector pushes with f_e = 0.05 N on a wall that backs off 5 cm in 0.1 s (faster than
    // the pushed effector follows: contact is lost), waits, and comes back: re-contact while the
    // wall moves. Every switch must be where the guard of the wall *at that time* vanishes.
    let x_e = PlantParams::TABLE_I.r + 0.05;
    let w0 = x_e - 0.05 / 1000.0; // f_c = f_e at the start
    let knots = SignalSpec::Knots(vec![[0.05, w0], [0.15, w0 + 0.05], [0.35, w0 + 0.05], [0.45, w0]]);
    let plant = free_plant(w0);
    let u = Input { thrust: 0.0, flap: 0.0, f_m: 0.0, f_e: 0.05 };
    let sys = HeldInput::new(&plant, u).with_wall_motion(Some(&knots));
    let q = Coords::new(0.0, 1.0, 0.0, 0.0, 0.05);
    let mut x = aeroarm_core::planar::state_from(&q, &Coords::zeros());
    let mut mode = plant.contact_mode(&x);
    assert!(mode, "starts pressed 0.05 mm into the wall");
    let h = 1e-4;
    let mut checked = Vec::new();
    for n in 0..6000 {
        let (t0, t1) = (n as f64 * h, (n + 1) as f64 * h);
        let (x0, mode0) = (x, mode);
        let mut sw = Vec::new();
        Rk4 { step: h }.advance(&sys, t0, t1, &mut x, &mut mode, &mut |s: Switch<bool>| sw.push(s)).unwrap();
        if let Some(s) = sw.first() {
            // the guard of the wall where the knot list puts it at s, straight from the plant
            let guard = |s: f64, x: &State| {
                let (x_bar, x_bar_dot) = knots.at(s);
                plant.with_wall_at(x_bar, x_bar_dot).guard(x, mode0)
            };
            let t_bis = bisect_guard(&sys, guard, (t0, t1), &x0, mode0);
            assert!((s.t - t_bis).abs() < 1e-9, "switch to {} at {} s, bisection {t_bis} s", s.to, s.t);
            checked.push((s.t, s.to));
        }
    }
    let kinds: Vec<bool> = checked.iter().map(|c| c.1).collect();
    // (the light effector struck by the returning wall bounces off it: a third switch, checked too)
    assert_eq!(kinds[..2], [false, true], "a release, then an onset: {checked:?}");
    let (t_release, t_onset) = (checked[0].0, checked[1].0);
    assert!((0.05..0.15).contains(&t_release), "released while the wall retreats: {t_release}");
    assert!((0.35..0.45).contains(&t_onset), "struck while the wall returns: {t_onset}");
}

#[test]
fn the_contact_force_damps_on_the_rate_of_the_penetration_relative_to_the_wall() {
    // A wall oscillating by 2 mm at 2 Hz under the pushing arm; rows every step. The recorded
    // force must be k delta + b d(delta)/dt, with d(delta)/dt by central differences of the
    // recorded penetration x_e - x_bar(t): the wall's own velocity is in it. The differences
    // never straddle a control sample (the held input jumps there, and delta'' with it); rows
    // are every step, control samples every 10 steps.
    let text = PUSH
        .replace("wall_x = 1.02", "wall_x = { offset = 1.02, amplitude = 0.002, frequency = 2.0 }")
        .replace("output_rate = 1000.0", "output_rate = 10000.0");
    let scn = parse(&text);
    assert!(scn.model().wall_motion.is_some());
    let rows = rows_of(&scn.model());
    let (k, b) = (1000.0, 10.0);
    let w = std::f64::consts::TAU * 2.0;
    let (mut compared, mut wall_term) = (0, 0.0f64);
    let h = rows[1].t - rows[0].t;
    for i in 2..rows.len() - 2 {
        let r = &rows[i];
        let d = |j: usize| rows[j].contact.penetration;
        // five-point central difference (error h^4 delta^(5) / 30), one control period
        if !rows[i - 2..=i + 2].iter().all(|x| x.contact.active) || matches!(i % 10, 9 | 0 | 1) {
            continue;
        }
        let rate = (d(i - 2) - 8.0 * d(i - 1) + 8.0 * d(i + 1) - d(i + 2)) / (12.0 * h);
        let want = k * r.contact.penetration + b * rate;
        let tol = 1e-6 * (1.0 + want.abs());
        assert!((r.contact.force - want).abs() < tol, "t {}: f_c {} vs k d + b d' = {want}", r.t, r.contact.force);
        let x_bar_dot = 0.002 * w * (w * r.t).cos();
        assert!((r.wall_x - (1.02 + 0.002 * (w * r.t).sin())).abs() < 1e-15);
        wall_term = wall_term.max((b * x_bar_dot).abs());
        compared += 1;
    }
    assert!(compared > 5000, "{compared} rows compared");
    // the wall's velocity contributes up to b * 2 mm * 4 pi/s = 0.25 N: a law damping on x_e_dot alone fails
    assert!(wall_term > 0.2, "{wall_term}");
}

#[test]
fn a_number_and_a_wall_signal_that_never_moves_give_the_same_trajectory() {
    let docking = include_str!("../../../scenarios/docking.toml");
    assert!(docking.contains("wall_x = 1.1\n"));
    let number = parse(docking);
    assert!(number.model().wall_motion.is_none(), "a number is a fixed wall");
    let want = format!("{:?}", rows_of(&number.model()));
    for still in ["[[0.0, 1.1]]", "[[5.0, 1.1], [20.0, 1.1]]", "{ offset = 1.1, amplitude = 0.0, frequency = 1.0 }"] {
        let scn = parse(&docking.replace("wall_x = 1.1\n", &format!("wall_x = {still}\n")));
        assert!(scn.model().wall_motion.is_some(), "{still} takes the moving-wall path");
        assert_eq!(scn.plant.wall, number.plant.wall);
        assert!(format!("{:?}", rows_of(&scn.model())) == want, "{still}: trajectory differs from wall_x = 1.1");
    }
}

#[test]
fn the_shipped_contact_loss_scenario_loses_and_regains_contact() {
    let scn = Scenario::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/contact_loss.toml").as_ref())
        .unwrap_or_else(|e| panic!("{e}"));
    let mut rec = MemoryRecorder::default();
    let rep = aeroarm_sim::runner::run(&scn, &mut rec, &mut |_| {}).unwrap();
    assert!(rep.stop.is_none());
    assert_eq!(rep.metrics.contact_onsets, 2, "docking, then the wall's return");
    assert!(rep.final_in_contact);
    let at = |t: f64| rec.rows.iter().find(|r| (r.t - t).abs() < 1e-9).unwrap();
    assert!(at(44.0).contact.active && (at(44.0).wall_x - 1.1).abs() < 1e-15);
    assert!(!at(46.0).contact.active && (at(46.0).wall_x - 1.15).abs() < 1e-15, "free while the wall is back");
    // the same steady contact after the return as before the retreat
    let (before, after) = (at(44.0).contact.force, at(60.0).contact.force);
    assert!((after - before).abs() < 0.02 * before, "steady f_c {before} N before, {after} N after");
}

fn err(text: &str) -> String {
    match Scenario::parse(text, "bad.toml", "bad") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e @ (ScenarioError::Invalid { .. } | ScenarioError::Parse { .. })) => e.to_string(),
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn bad_wall_signals_are_errors_naming_contact_wall_x() {
    let base = "duration = 1.0\n[contact]\nmodel = \"kelvin-voigt\"\nwall_x = ";
    for (value, needles) in [
        ("[[1.0, 1.1], [0.5, 1.2]]", &["contact.wall_x[1][0]", "0.5", "strictly increasing"][..]),
        ("[]", &["contact.wall_x", "non-empty"]),
        ("[[0.0, nan]]", &["contact.wall_x[0][1]", "NaN", "finite"]),
        ("[[0.0, 1.0, 2.0]]", &["wall_x", "knot 0", "pair"]),
        ("{ amplitude = 0.1, frequency = -1.0 }", &["contact.wall_x.frequency", "-1", ">= 0"]),
        ("{ amplitude = 0.1 }", &["wall_x", "frequency", "missing"]),
        ("{ amplitude = 0.1, frequency = 1.0, speed = 2.0 }", &["wall_x", "unknown sine key `speed`"]),
        ("\"far\"", &["wall_x", "a number, a knot list"]),
        ("inf", &["contact.wall_x", "inf", "finite"]),
    ] {
        let text = format!("{base}{value}\n");
        let e = err(&text);
        for n in needles {
            assert!(e.contains(n), "error for\n{text}\nlacks `{n}`:\n{e}");
        }
        // the error points at the line of wall_x
        assert!(e.contains("line 4"), "{e}");
    }
}

#[test]
fn a_sweep_may_set_a_moving_wall_to_a_number() {
    let text = PUSH.replace("wall_x = 1.02", "wall_x = [[0.5, 1.02], [1.0, 1.05]]");
    let mut table: toml::Table = toml::from_str(&text).unwrap();
    let moving = Scenario::from_table(&table, "base", "base").unwrap();
    assert!(moving.model().wall_motion.is_some());
    aeroarm_sim::scenario::set_dotted(&mut table, "contact.wall_x", toml::Value::Float(1.03)).unwrap();
    let fixed = Scenario::from_table(&table, "run 0", "base").unwrap();
    assert!(fixed.model().wall_motion.is_none());
    assert_eq!(fixed.plant.wall.x, 1.03);
    // and a knot list through the same key
    let knots = toml::Value::try_from(vec![vec![0.5, 1.02], vec![1.0, 1.04]]).unwrap();
    aeroarm_sim::scenario::set_dotted(&mut table, "contact.wall_x", knots).unwrap();
    let again = Scenario::from_table(&table, "run 1", "base").unwrap();
    assert_eq!(again.contact.geometry.wall_x, SignalSpec::Knots(vec![[0.5, 1.02], [1.0, 1.04]]));
}
