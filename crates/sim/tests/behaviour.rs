//! Tests of behaviour through the integrator:
//! - the wall never pulls: the force the integrated derivative actually contains, on releasing
//!   trajectories, for Kelvin-Voigt and Hunt-Crossley walls, with both integrators;
//! - eq. (7)'s acceleration feed-forward: exact tracking of a sine with it, and without it the
//!   steady error of the linear closed loop predicted in closed form.

use aeroarm_core::contact::{ContactLaw, Friction, Wall};
use aeroarm_core::control::ArmLaw;
use aeroarm_core::math::NestedSaturation;
use aeroarm_core::params::PlantParams;
use aeroarm_core::planar::plant::{ModelKind, Plant};
use aeroarm_core::planar::{coords, idx, reduced_model, Coords, Input, State};
use aeroarm_core::reference::{ReferenceSample, Signal, Sine};
use aeroarm_sim::integrate::{DormandPrince, HybridSystem, Integrator, Rk4};
use aeroarm_sim::runner::HeldInput;
use nalgebra::{Vector2, Vector4};
use std::cell::RefCell;

// ---------------------------------------------------------------------------------------------
// The wall never pulls, as integrated
// ---------------------------------------------------------------------------------------------

/// The runner's system (plant with held input), logging every derivative evaluation's state and
/// mode: exactly what the integrator feeds into the state.
struct Logged<'a> {
    inner: HeldInput<'a>,
    log: RefCell<Vec<(f64, State, bool)>>,
    /// Oracle: clip the wall force at 0 on every evaluation.
    clip: bool,
}

impl HybridSystem<10> for Logged<'_> {
    type Mode = bool;
    fn derivative(&self, t: f64, x: &State, mode: bool) -> State {
        self.log.borrow_mut().push((t, *x, mode));
        if self.clip {
            let p = self.inner.plant;
            return with_force(p, x, &self.inner.input, p.mode_force(x, mode).max(0.0));
        }
        self.inner.derivative(t, x, mode)
    }
    fn guard(&self, t: f64, x: &State, mode: bool) -> f64 {
        self.inner.guard(t, x, mode)
    }
    fn switch(&self, t: f64, x: &State, mode: bool) -> (bool, State) {
        self.inner.switch(t, x, mode)
    }
}

/// The derivative with an explicitly given wall force f_c [N] (pushing the effector in -x), out
/// of the contact mode so the plant adds nothing of its own.
fn with_force(p: &aeroarm_core::planar::plant::Plant, x: &State, u: &aeroarm_core::planar::Input, f_c: f64) -> State {
    let loads =
        aeroarm_core::planar::plant::Loads { effector: [-f_c, 0.0], ..aeroarm_core::planar::plant::Loads::ZERO };
    p.derivative(x, u, false, Some(&loads), None)
}

/// The wall force contained in the derivative the integrator uses in `mode`: its difference
/// from the free-flight derivative, projected on the derivative's response to a unit f_c (both
/// models are affine in f_c). Positive pushes the end effector in -x; negative would pull.
fn applied_force(sys: &HeldInput, x: &State, mode: bool) -> f64 {
    let p = sys.plant;
    let unit = with_force(p, x, &sys.input, 1.0) - with_force(p, x, &sys.input, 0.0);
    let used = sys.derivative(0.0, x, mode);
    let free = sys.derivative(0.0, x, false);
    (used - free).dot(&unit) / unit.norm_squared()
}

struct Release {
    /// Step-end states (t, x, mode).
    ends: Vec<(f64, State, bool)>,
    /// Every derivative evaluation (t, x, mode).
    evals: Vec<(f64, State, bool)>,
    switches: Vec<(f64, bool, bool)>,
}

/// The end effector starts pressed 2 mm into the wall at rest, and the arm retracts at full
/// force (f_e = -7 N): the damping term drives the law negative while delta > 0.
fn release(model: ModelKind, law: ContactLaw, unilateral: bool, dp5: bool) -> (Plant, Input, Release) {
    let params = PlantParams::TABLE_I;
    let q = Coords::new(0.0, 1.0, 0.0, 0.0, 0.1);
    let x_e = params.r + q[idx::D_E];
    let wall = Wall { x: x_e - 2e-3, velocity: 0.0, law, unilateral, friction: Friction::NONE };
    let plant = Plant { model, params, wall };
    let m = params.effector_mass;
    let u = Input { thrust: params.total_mass() * params.gravity, flap: 0.0, f_m: m * params.gravity, f_e: -7.0 };
    let rel = release_with(&plant, u, unilateral, dp5, false);
    (plant, u, rel)
}

fn release_with(plant: &Plant, u: Input, unilateral: bool, dp5: bool, clip: bool) -> Release {
    assert_eq!(plant.wall.unilateral, unilateral);
    let q = Coords::new(0.0, 1.0, 0.0, 0.0, 0.1);
    let sys = Logged { inner: HeldInput::new(plant, u), log: RefCell::new(Vec::new()), clip };
    let mut x = aeroarm_core::planar::state_from(&q, &Coords::zeros());
    let mut mode = plant.contact_mode(&x);
    assert!(mode, "starts in contact");
    let mut rel = Release { ends: vec![(0.0, x, mode)], evals: Vec::new(), switches: Vec::new() };
    let (h, n) = (1e-4, 300);
    let mut rk = Rk4::new(h);
    let mut dp = DormandPrince::new(1e-9, 1e-12, h);
    for k in 0..n {
        let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
        let mut on_switch = |s: aeroarm_sim::integrate::Switch<bool>| rel.switches.push((s.t, s.from, s.to));
        if dp5 {
            dp.advance(&sys, t0, t1, &mut x, &mut mode, &mut on_switch).unwrap();
        } else {
            rk.advance(&sys, t0, t1, &mut x, &mut mode, &mut on_switch).unwrap();
        }
        rel.ends.push((t1, x, mode));
    }
    rel.evals = sys.log.into_inner();
    rel
}

fn laws() -> [(&'static str, ContactLaw); 2] {
    [
        // pulls once b delta_dot < -k delta
        ("kelvin-voigt", ContactLaw::KelvinVoigt { stiffness: 5000.0, damping: 200.0 }),
        // pulls once lambda delta_dot < -k, i.e. delta_dot < -0.5 m/s
        ("hunt-crossley", ContactLaw::HuntCrossley { stiffness: 2e4, damping: 4e4, exponent: 1.5 }),
    ]
}

#[test]
fn wall_never_pulls_in_the_integrated_dynamics() {
    for (name, law) in laws() {
        for model in [ModelKind::Full, ModelKind::Reduced] {
            for dp5 in [false, true] {
                let tag = format!("{name}, {model:?}, {}", if dp5 { "dp5" } else { "rk4" });
                let (plant, u, rel) = release(model, law, true, dp5);
                let sys = HeldInput::new(&plant, u);
                // one release, from contact to free flight, and no re-contact
                assert_eq!(rel.switches.len(), 1, "{tag}: {:?}", rel.switches);
                let (t_sw, from, to) = rel.switches[0];
                assert!(from && !to, "{tag}");
                let mut would_pull = 0;
                for &(t, x, mode) in &rel.ends {
                    let (d, dd) = plant.penetration(&x);
                    let law_force = plant.wall.branch_force(d, dd);
                    let f = applied_force(&sys, &x, mode);
                    // in contact the derivative carries exactly the law's force, and it pushes
                    if mode {
                        assert!((f - law_force).abs() <= 1e-9 * (1.0 + law_force.abs()), "{tag}: t {t}");
                        assert!(f >= 0.0, "{tag}: pulling force {f} at t {t}");
                    } else {
                        assert!(f == 0.0, "{tag}: free flight carries a wall force {f} at t {t}");
                    }
                    // wherever the law would pull with the effector still in the wall, the
                    // integrator is in the free mode (the guard switched)
                    if d > 0.0 && law_force < 0.0 {
                        would_pull += 1;
                        assert!(!mode, "{tag}: in contact at t {t} with delta {d} and law force {law_force}");
                    }
                }
                // the trajectory really is a releasing one: the law turned negative inside the
                // wall on several step ends, and the switch came before delta reached zero
                assert!(would_pull >= 3, "{tag}: only {would_pull} step ends with a pulling law inside the wall");
                let after = rel.ends.iter().find(|e| e.0 >= t_sw).unwrap();
                assert!(plant.penetration(&after.1).0 > 0.0, "{tag}: released only at delta <= 0 (t {t_sw})");
                // Every evaluation out of contact carries no wall force. Evaluations in contact
                // pull only on the trial step across the switch, which the integrator discards
                // (it redoes the step up to the located switch): up to the switch time every
                // in-contact evaluation pushes (to a small tolerance at the switch itself) ...
                let (mut worst_trial, mut worst_kept): (f64, f64) = (0.0, 0.0);
                for &(t, x, mode) in &rel.evals {
                    let f = applied_force(&sys, &x, mode);
                    if !mode {
                        assert!(f == 0.0, "{tag}: free-mode evaluation with wall force {f}");
                    } else if t <= t_sw {
                        worst_kept = worst_kept.min(f);
                    } else {
                        worst_trial = worst_trial.min(f);
                    }
                }
                // ... and the accepted trajectory equals that of an oracle whose wall force is
                // clipped at 0 on every evaluation (same guard, same integrator), to within the
                // integration error.
                let oracle = release_with(&plant, u, true, dp5, true);
                let gap = rel.ends.iter().zip(&oracle.ends).map(|(a, b)| (a.1 - b.1).amax()).fold(0.0, f64::max);
                eprintln!(
                    "{tag}: release at t = {t_sw:.6e} s; most negative in-contact force up to the switch {worst_kept:.3e} N, on the discarded trial step {worst_trial:.3e} N; |x - x_clipped| = {gap:.3e}"
                );
                assert!(worst_kept >= -5e-3, "{tag}: an evaluation before the switch pulled with {worst_kept} N");
                assert!(gap < 5e-6, "{tag}: the accepted trajectory differs from the never-pulling oracle by {gap:e}");
            }
        }
    }
}

/// Control experiment: the same trajectory on an adhesive wall (`unilateral = false`) does pull,
/// and `applied_force` sees it, so the test above can fail.
#[test]
fn an_adhesive_wall_does_pull_on_the_same_trajectory() {
    for (name, law) in laws() {
        let (plant, u, rel) = release(ModelKind::Full, law, false, false);
        let sys = HeldInput::new(&plant, u);
        let most = rel.ends.iter().map(|e| applied_force(&sys, &e.1, e.2)).fold(0.0, f64::min);
        assert!(most < -1e-3, "{name}: adhesive wall's most negative force {most}");
    }
}

// ---------------------------------------------------------------------------------------------
// Eq. (7)'s feed-forward m d''*
// ---------------------------------------------------------------------------------------------

/// The arm of the reduced model (eq. 4) with the attitude held at `theta`, closed by the arm law
/// (eqs. 7-8) evaluated continuously. State `[d_e, d_m, d_e', d_m']`. With `feed_forward = false`
/// the same law is evaluated with d''* = 0.
struct ArmLoop<'a> {
    law: ArmLaw,
    params: PlantParams,
    theta: f64,
    d_e: Signal<'a>,
    d_m: Signal<'a>,
    feed_forward: bool,
}

impl ArmLoop<'_> {
    fn reference(&self, t: f64) -> ReferenceSample {
        let mut r = ReferenceSample { d_e: self.d_e.sample(t), d_m: self.d_m.sample(t), ..ReferenceSample::default() };
        if !self.feed_forward {
            r.d_e.d2 = 0.0;
            r.d_m.d2 = 0.0;
        }
        r
    }
    fn plant_state(&self, x: &Vector4<f64>) -> State {
        let mut s = State::zeros();
        s[idx::THETA] = self.theta;
        s[idx::D_E] = x[0];
        s[idx::D_M] = x[1];
        s[idx::RATE + idx::D_E] = x[2];
        s[idx::RATE + idx::D_M] = x[3];
        s
    }
}

impl HybridSystem<4> for ArmLoop<'_> {
    type Mode = ();
    fn derivative(&self, t: f64, x: &Vector4<f64>, _: ()) -> Vector4<f64> {
        let s = self.plant_state(x);
        let f = self.law.forces(&s, &self.reference(t));
        let u = Input { thrust: 0.0, flap: 0.0, f_m: f.y, f_e: f.x };
        let a = reduced_model::accelerations(&coords(&s), &u, [0.0; 2], [0.0; 2], &self.params);
        Vector4::new(x[2], x[3], a[idx::D_E], a[idx::D_M])
    }
    fn guard(&self, _t: f64, _x: &Vector4<f64>, _: ()) -> f64 {
        1.0
    }
    fn switch(&self, _t: f64, x: &Vector4<f64>, _: ()) -> ((), Vector4<f64>) {
        ((), *x)
    }
}

const DE: Sine = Sine { offset: 0.1, amplitude: 0.05, frequency: 0.5, phase: 0.0 };
const DM: Sine = Sine { offset: 0.0, amplitude: 0.03, frequency: 0.3, phase: 0.4 };

/// Simulate the arm loop from `x0_offset` off the reference for `t_end` s; returns the samples
/// (t, [e_de, e_dm]) every 10 ms.
fn arm_loop(theta: f64, feed_forward: bool, offset: f64, t_end: f64) -> (ArmLaw, Vec<(f64, Vector2<f64>)>) {
    let p = PlantParams::TABLE_I;
    let law = ArmLaw {
        // eps_m = 0.2 (the gain set of NOTES.md): k1 = 0.2 1/s, k2 = 30 N s/m, lambda2 = 30 N
        gains: NestedSaturation::scheduled(1.0, 150.0, 5.0, 150.0, 0.2),
        mass: p.effector_mass,
        gravity: p.gravity,
        kappa_sign: -1.0,
    };
    let sys = ArmLoop { law, params: p, theta, d_e: Signal::Sine(DE), d_m: Signal::Sine(DM), feed_forward };
    let (re, rm) = (sys.d_e.sample(0.0), sys.d_m.sample(0.0));
    let mut x = Vector4::new(re.value + offset, rm.value - offset, re.d1, rm.d1);
    let mut rk = Rk4::new(5e-4);
    let mut out = Vec::new();
    let dt = 1e-2;
    for k in 0..(t_end / dt).round() as usize {
        let t1 = (k + 1) as f64 * dt;
        rk.advance(&sys, k as f64 * dt, t1, &mut x, &mut (), &mut |_| {}).unwrap();
        let (re, rm) = (sys.d_e.sample(t1), sys.d_m.sample(t1));
        out.push((t1, Vector2::new(x[0] - re.value, x[1] - rm.value)));
    }
    (law, out)
}

/// Steady error amplitude of the linear loop without the feed-forward:
/// m e'' + k2 e' + k1 k2 e = -m d''*, so |e| = m A w^2 / |k1 k2 - m w^2 + i k2 w|.
fn predicted_lag(law: &ArmLaw, s: &Sine) -> f64 {
    let (m, k1, k2) = (law.mass, law.gains.k1, law.gains.k2);
    let w = std::f64::consts::TAU * s.frequency;
    m * s.amplitude * w * w / (k1 * k2 - m * w * w).hypot(k2 * w)
}

#[test]
fn arm_feed_forward_gives_exact_tracking_and_its_absence_the_predicted_lag() {
    for theta in [0.0, 0.3] {
        // started on the reference: with m d''* the error dynamics are unforced, e stays 0
        let (_, with) = arm_loop(theta, true, 0.0, 40.0);
        let worst_with = with.iter().map(|s| s.1.amax()).fold(0.0, f64::max);
        // the same law evaluated with d''* = 0: a forced linear loop
        let (law, without) = arm_loop(theta, false, 0.0, 40.0);
        let tail = |i: usize| without.iter().filter(|s| s.0 > 30.0).map(|s| s.1[i].abs()).fold(0.0, f64::max);
        let (lag_de, lag_dm) = (tail(0), tail(1));
        let (want_de, want_dm) = (predicted_lag(&law, &DE), predicted_lag(&law, &DM));
        eprintln!(
            "theta {theta}: with feed-forward max |e| = {worst_with:e}; without: |e_de| {lag_de:e} (predicted {want_de:e}), |e_dm| {lag_dm:e} (predicted {want_dm:e})"
        );
        assert!(worst_with < 1e-10, "theta {theta}: tracking error with the feed-forward {worst_with:e}");
        assert!((lag_de / want_de - 1.0).abs() < 0.02, "theta {theta}: d_e lag {lag_de:e} vs {want_de:e}");
        assert!((lag_dm / want_dm - 1.0).abs() < 0.02, "theta {theta}: d_m lag {lag_dm:e} vs {want_dm:e}");
        assert!(lag_de.min(lag_dm) > 1e5 * worst_with.max(1e-15));
    }
}

/// From an initial error the loop with the feed-forward converges to the moving reference
/// (Prop. 1, f_c = 0: asymptotic tracking), at the slow pole -k1 of the linear region.
#[test]
fn arm_with_feed_forward_converges_to_a_moving_reference_at_rate_k1() {
    let (law, s) = arm_loop(0.3, true, 0.01, 30.0);
    let at = |t: f64| s.iter().find(|x| (x.0 - t).abs() < 1e-9).unwrap().1;
    let (e10, e20, e30) = (at(10.0), at(20.0), at(30.0));
    // slow root of m s^2 + k2 s + k1 k2 = 0 (about -k1 for m k1 << k2)
    let (m, k1, k2) = (law.mass, law.gains.k1, law.gains.k2);
    let rate = (k2 - (k2 * k2 - 4.0 * m * k1 * k2).sqrt()) / (2.0 * m);
    assert!((rate / k1 - 1.0).abs() < 1e-3);
    for i in 0..2 {
        // pure exponential decay of the slow mode: e(t + 10) / e(t) = exp(-10 rate)
        let r1 = e20[i] / e10[i];
        let r2 = e30[i] / e20[i];
        let want = (-10.0 * rate).exp();
        eprintln!("component {i}: e(10) {:e}, ratios {r1} {r2} vs exp(-10 rate) = {want}", e10[i]);
        assert!((r1 / want - 1.0).abs() < 1e-5 && (r2 / want - 1.0).abs() < 1e-5, "{r1} {r2} vs {want}");
    }
    assert!(e30.amax() < 0.01 * 5e-3, "{e30:?}");
}
