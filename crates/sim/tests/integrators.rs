//! Integrators checked against closed-form solutions: convergence orders, tolerance, event
//! location, accuracy across switches, chatter and blow-up handling.

use aeroarm_sim::integrate::{
    DormandPrince, HybridSystem, IntegrationError, Integrator, Rk4, Stats, Switch, MAX_SWITCHES_PER_STEP,
};
use nalgebra::{SVector, Vector1, Vector2};
use std::cell::{Cell, RefCell};
use std::f64::consts::PI;

const G: f64 = 9.81;

// ------------------------------------------------------------------------------------------------
// Systems

/// x' = [x2, -x1]; x(0) = [1, 0] gives [cos t, -sin t].
struct Oscillator;

impl HybridSystem<2> for Oscillator {
    type Mode = ();
    fn derivative(&self, _t: f64, x: &Vector2<f64>, _: ()) -> Vector2<f64> {
        Vector2::new(x[1], -x[0])
    }
    fn guard(&self, _t: f64, _x: &Vector2<f64>, _: ()) -> f64 {
        1.0
    }
    fn switch(&self, _t: f64, x: &Vector2<f64>, _: ()) -> ((), Vector2<f64>) {
        ((), *x)
    }
}

/// x' = t x; x(0) = 1 gives exp(t^2 / 2). Non-autonomous: checks the stage times.
struct TimesT;

impl HybridSystem<1> for TimesT {
    type Mode = ();
    fn derivative(&self, t: f64, x: &Vector1<f64>, _: ()) -> Vector1<f64> {
        x * t
    }
    fn guard(&self, _t: f64, _x: &Vector1<f64>, _: ()) -> f64 {
        1.0
    }
    fn switch(&self, _t: f64, x: &Vector1<f64>, _: ()) -> ((), Vector1<f64>) {
        ((), *x)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Ball {
    Falling,
    Resting,
}

/// A ball `[y, v]` under gravity above a floor at y = 0. At impact it comes to rest
/// (`restitution: None`) or bounces with `v -> -e v` (`Some(e)`, mode stays `Falling`).
struct BallSystem {
    restitution: Option<f64>,
}

impl HybridSystem<2> for BallSystem {
    type Mode = Ball;
    fn derivative(&self, _t: f64, x: &Vector2<f64>, m: Ball) -> Vector2<f64> {
        match m {
            Ball::Falling => Vector2::new(x[1], -G),
            Ball::Resting => Vector2::zeros(),
        }
    }
    fn guard(&self, _t: f64, x: &Vector2<f64>, m: Ball) -> f64 {
        match m {
            Ball::Falling => x[0],
            Ball::Resting => 1.0,
        }
    }
    fn switch(&self, _t: f64, x: &Vector2<f64>, _m: Ball) -> (Ball, Vector2<f64>) {
        match self.restitution {
            None => (Ball::Resting, Vector2::new(x[0], 0.0)),
            Some(e) => (Ball::Falling, Vector2::new(x[0], -e * x[1])),
        }
    }
}

/// The falling ball whose "switch" changes nothing: its guard stays <= 0 after every switch.
struct StuckBall;

impl HybridSystem<2> for StuckBall {
    type Mode = Ball;
    fn derivative(&self, _t: f64, x: &Vector2<f64>, _m: Ball) -> Vector2<f64> {
        Vector2::new(x[1], -G)
    }
    fn guard(&self, _t: f64, x: &Vector2<f64>, _m: Ball) -> f64 {
        x[0]
    }
    fn switch(&self, _t: f64, x: &Vector2<f64>, m: Ball) -> (Ball, Vector2<f64>) {
        (m, *x)
    }
}

/// Piecewise oscillator with a jump in the acceleration at x = 0:
/// x'' = -W1^2 x for x > 0 (mode `true`), x'' = -W2^2 x - A for x <= 0 (mode `false`).
/// `split: false` is the naive version: one mode, the branch picked by the sign of x at every
/// stage, no guard.
struct Piecewise {
    split: bool,
}

const W1: f64 = 1.0;
const W2: f64 = 2.0;
const A: f64 = 3.0;

fn piecewise_accel(x: &Vector2<f64>, positive: bool) -> f64 {
    if positive {
        -W1 * W1 * x[0]
    } else {
        -W2 * W2 * x[0] - A
    }
}

impl HybridSystem<2> for Piecewise {
    type Mode = bool;
    fn derivative(&self, _t: f64, x: &Vector2<f64>, positive: bool) -> Vector2<f64> {
        let branch = if self.split { positive } else { x[0] > 0.0 };
        Vector2::new(x[1], piecewise_accel(x, branch))
    }
    fn guard(&self, _t: f64, x: &Vector2<f64>, positive: bool) -> f64 {
        match (self.split, positive) {
            (false, _) => 1.0,
            (true, true) => x[0],
            (true, false) => -x[0],
        }
    }
    fn switch(&self, _t: f64, x: &Vector2<f64>, positive: bool) -> (bool, Vector2<f64>) {
        (!positive, *x)
    }
}

/// Closed form of [`Piecewise`] from x(0) = 1, v(0) = 0: `(x(T), v(T), switch times up to T)`.
fn piecewise_exact(t_end: f64) -> (Vector2<f64>, Vec<f64>) {
    // first phase: x = cos(W1 t) until x = 0, leaving with speed u = W1
    let u = W1;
    let mut t = PI / (2.0 * W1);
    if t_end <= t {
        return (Vector2::new((W1 * t_end).cos(), -W1 * (W1 * t_end).sin()), vec![]);
    }
    let mut switches = vec![t];
    // negative phase from (0, -u): x = -(A/W2^2)(1 - cos W2 s) - (u/W2) sin W2 s, back to 0 at
    // W2 s = 2 (pi - atan(u W2 / A)) with velocity +u; positive phase: x = (u/W1) sin W1 s.
    let neg = 2.0 * (PI - (u * W2 / A).atan()) / W2;
    let pos = PI / W1;
    let mut negative = true;
    loop {
        let d = if negative { neg } else { pos };
        if t + d >= t_end {
            let s = t_end - t;
            let x = if negative {
                let c = A / (W2 * W2);
                Vector2::new(
                    -c * (1.0 - (W2 * s).cos()) - u / W2 * (W2 * s).sin(),
                    -c * W2 * (W2 * s).sin() - u * (W2 * s).cos(),
                )
            } else {
                Vector2::new(u / W1 * (W1 * s).sin(), u * (W1 * s).cos())
            };
            return (x, switches);
        }
        t += d;
        switches.push(t);
        negative = !negative;
    }
}

/// x' = x^2, x(1) = 1: x = 1 / (2 - t), blows up at t = 2.
struct BlowUp;

impl HybridSystem<1> for BlowUp {
    type Mode = ();
    fn derivative(&self, _t: f64, x: &Vector1<f64>, _: ()) -> Vector1<f64> {
        Vector1::new(x[0] * x[0])
    }
    fn guard(&self, _t: f64, _x: &Vector1<f64>, _: ()) -> f64 {
        1.0
    }
    fn switch(&self, _t: f64, x: &Vector1<f64>, _: ()) -> ((), Vector1<f64>) {
        ((), *x)
    }
}

/// Counts guard evaluations and records the times of derivative evaluations.
struct Counting<'a> {
    guards: &'a Cell<u64>,
    times: &'a RefCell<Vec<f64>>,
}

impl HybridSystem<1> for Counting<'_> {
    type Mode = ();
    fn derivative(&self, t: f64, _x: &Vector1<f64>, _: ()) -> Vector1<f64> {
        self.times.borrow_mut().push(t);
        Vector1::new(1.0)
    }
    fn guard(&self, _t: f64, _x: &Vector1<f64>, _: ()) -> f64 {
        self.guards.set(self.guards.get() + 1);
        1.0
    }
    fn switch(&self, _t: f64, x: &Vector1<f64>, _: ()) -> ((), Vector1<f64>) {
        ((), *x)
    }
}

// ------------------------------------------------------------------------------------------------
// Helpers

/// Integrate with `integ` over `[t0, t1]`, collecting the switches.
fn run<const N: usize, S: HybridSystem<N>, I: Integrator>(
    integ: &mut I,
    sys: &S,
    t0: f64,
    t1: f64,
    x: &mut SVector<f64, N>,
    mode: &mut S::Mode,
) -> (Result<Stats, IntegrationError>, Vec<Switch<S::Mode>>) {
    let mut switches = Vec::new();
    let r = integ.advance(sys, t0, t1, x, mode, &mut |s| switches.push(s));
    (r, switches)
}

/// Like [`run`], in `chunks` equal calls of `advance` (as the runner does between samples).
fn run_chunked<const N: usize, S: HybridSystem<N>, I: Integrator>(
    integ: &mut I,
    sys: &S,
    t1: f64,
    chunks: u32,
    x: &mut SVector<f64, N>,
    mode: &mut S::Mode,
) -> (Stats, Vec<Switch<S::Mode>>) {
    let mut switches = Vec::new();
    let mut stats = Stats::default();
    for i in 0..chunks {
        let (a, b) = (t1 * f64::from(i) / f64::from(chunks), t1 * f64::from(i + 1) / f64::from(chunks));
        stats += integ.advance(sys, a, b, x, mode, &mut |s| switches.push(s)).unwrap();
    }
    (stats, switches)
}

/// A DP5 that takes fixed steps of `h`: tolerances so loose that every step is accepted, and the
/// step proposal pinned to `max_step = h`.
fn dp5_fixed(h: f64) -> DormandPrince {
    DormandPrince { rtol: 1e30, atol: 1e30, max_step: h, min_step: 0.0, h }
}

fn sci(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|e| format!("{e:.2e}")).collect();
    format!("[{}]", items.join(", "))
}

/// Observed orders log2(err(h) / err(h / 2)) of a sequence of errors at halving steps.
fn orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

fn assert_orders(name: &str, errors: &[f64], expected: f64) {
    let p = orders(errors);
    println!("{name}: errors {} orders {p:.3?}", sci(errors));
    for &o in &p {
        assert!((o - expected).abs() <= 0.3, "{name}: observed order {o:.3} not within 0.3 of {expected} ({p:.3?})");
    }
}

fn oscillator_error<I: Integrator>(mut integ: I, t1: f64) -> f64 {
    let mut x = Vector2::new(1.0, 0.0);
    run(&mut integ, &Oscillator, 0.0, t1, &mut x, &mut ()).0.unwrap();
    (x - Vector2::new(t1.cos(), -t1.sin())).norm()
}

fn times_t_error<I: Integrator>(mut integ: I, t1: f64) -> f64 {
    let mut x = Vector1::new(1.0);
    run(&mut integ, &TimesT, 0.0, t1, &mut x, &mut ()).0.unwrap();
    (x[0] - (0.5 * t1 * t1).exp()).abs()
}

// ------------------------------------------------------------------------------------------------
// Convergence

#[test]
fn rk4_converges_with_order_4() {
    let hs = [0.1, 0.05, 0.025, 0.0125];
    let e: Vec<f64> = hs.iter().map(|&h| oscillator_error(Rk4::new(h), 4.0)).collect();
    assert_orders("rk4 oscillator", &e, 4.0);
    let e: Vec<f64> = hs.iter().map(|&h| times_t_error(Rk4::new(h), 2.0)).collect();
    assert_orders("rk4 x' = t x", &e, 4.0);
}

#[test]
fn dp5_fixed_steps_converge_with_order_5() {
    let hs = [0.2, 0.1, 0.05, 0.025];
    let e: Vec<f64> = hs.iter().map(|&h| oscillator_error(dp5_fixed(h), 4.0)).collect();
    assert_orders("dp5 oscillator", &e, 5.0);
    let e: Vec<f64> = hs.iter().map(|&h| times_t_error(dp5_fixed(h), 2.0)).collect();
    assert_orders("dp5 x' = t x", &e, 5.0);
}

#[test]
fn dp5_fixed_takes_the_steps_it_is_given() {
    let mut dp = dp5_fixed(0.1);
    let mut x = Vector2::new(1.0, 0.0);
    let st = run(&mut dp, &Oscillator, 0.0, 4.0, &mut x, &mut ()).0.unwrap();
    assert_eq!((st.steps, st.rejected), (40, 0));
    // FSAL: 6 evaluations per step plus the first
    assert_eq!(st.evaluations, 6 * 40 + 1);
}

#[test]
fn dp5_adaptive_meets_its_tolerance_over_ten_periods() {
    let t1 = 20.0 * PI;
    let mut prev_steps = 0;
    for &tol in &[1e-5, 1e-7, 1e-9, 1e-11] {
        let mut dp = DormandPrince::new(tol, tol, f64::INFINITY);
        let mut x = Vector2::new(1.0, 0.0);
        let st = run(&mut dp, &Oscillator, 0.0, t1, &mut x, &mut ()).0.unwrap();
        let err = (x - Vector2::new(t1.cos(), -t1.sin())).norm();
        println!("dp5 tol {tol:e}: error {err:.3e} ({:.1} tol), {st:?}", err / tol);
        assert!(err <= 100.0 * tol, "tol {tol:e}: global error {err:e}");
        // not absurdly over-accurate either: the step count grows like tol^(-1/5)
        assert!(st.steps > prev_steps);
        prev_steps = st.steps;
        assert!(dp.h > 0.0, "the step proposal is carried");
    }
}

#[test]
fn dp5_in_chunks_matches_one_call() {
    let t1 = 2.0 * PI;
    let mut dp = DormandPrince::new(1e-9, 1e-9, f64::INFINITY);
    let mut x = Vector2::new(1.0, 0.0);
    let (st, _) = run_chunked(&mut dp, &Oscillator, t1, 1000, &mut x, &mut ());
    let err = (x - Vector2::new(t1.cos(), -t1.sin())).norm();
    assert!(err < 1e-8, "{err:e}");
    // each chunk costs at least one step; the carried proposal avoids restarting small
    assert!(st.steps >= 1000 && st.steps < 1100, "{st:?}");
}

// ------------------------------------------------------------------------------------------------
// Step grid and work counts

#[test]
fn rk4_grid_and_work_counts() {
    let guards = Cell::new(0);
    let times = RefCell::new(Vec::new());
    let sys = Counting { guards: &guards, times: &times };
    let t0 = 0.3;
    // a whole multiple (up to rounding): 10 steps of exactly 1e-3, stage 1 at t0 + i h
    let mut rk = Rk4::new(1e-3);
    let mut x = Vector1::new(0.0);
    let st = rk.advance(&sys, t0, t0 + 0.01, &mut x, &mut (), &mut |_| {}).unwrap();
    assert_eq!((st.steps, st.evaluations, st.switches, st.rejected), (10, 40, 0, 0));
    assert_eq!(guards.get(), 11, "one guard evaluation per step plus the first");
    let t = times.borrow();
    for i in 0..10 {
        assert_eq!(t[4 * i], t0 + i as f64 * 1e-3, "step {i} starts on the grid");
        assert_eq!(t[4 * i + 1], t0 + i as f64 * 1e-3 + 0.5e-3);
    }
    assert_eq!(t[39], t0 + 0.01, "the last step ends exactly on t1");
    assert!((x[0] - 0.01).abs() < 1e-15);
    drop(t);
    // not a multiple: ceil, the last step shortened to land on t1
    times.borrow_mut().clear();
    let st = rk.advance(&sys, 0.0, 0.0105, &mut x, &mut (), &mut |_| {}).unwrap();
    assert_eq!(st.steps, 11);
    let t = times.borrow();
    assert_eq!(t[40], 0.01);
    assert_eq!(t[43], 0.0105);
    assert_eq!(rk.steps_for(0.0105), 11);
    assert_eq!(rk.steps_for(0.01 * (1.0 + 1e-12)), 10);
    assert_eq!(rk.steps_for(1e-3 * 0.3), 1);
}

#[test]
fn empty_interval_does_nothing() {
    let mut x = Vector2::new(1.0, 0.0);
    let st = Rk4::new(0.1).advance(&Oscillator, 1.0, 1.0, &mut x, &mut (), &mut |_| {}).unwrap();
    assert_eq!(st, Stats::default());
    let st = DormandPrince::default().advance(&Oscillator, 1.0, 1.0, &mut x, &mut (), &mut |_| {}).unwrap();
    assert_eq!(st, Stats::default());
    assert_eq!(x, Vector2::new(1.0, 0.0));
}

// ------------------------------------------------------------------------------------------------
// Event location

const Y0: f64 = 1.3;
const V0: f64 = 0.7;

/// First impact of the ball thrown up from (Y0, V0).
fn impact_time() -> f64 {
    (V0 + (V0 * V0 + 2.0 * G * Y0).sqrt()) / G
}

/// Impact times of the bouncing ball with restitution `e`.
fn bounce_times(e: f64, n: usize) -> Vec<f64> {
    let mut t = impact_time();
    let mut u = e * (V0 * V0 + 2.0 * G * Y0).sqrt();
    let mut out = vec![t];
    while out.len() < n {
        t += 2.0 * u / G;
        u *= e;
        out.push(t);
    }
    out
}

/// The integrators of the event tests, fresh copies each time.
fn integrators() -> [(&'static str, Either); 4] {
    [
        ("rk4 h=1e-2", Either::Rk(Rk4::new(1e-2))),
        ("rk4 h=1e-3", Either::Rk(Rk4::new(1e-3))),
        ("dp5 rtol=1e-10", Either::Dp(DormandPrince::new(1e-10, 1e-12, f64::INFINITY))),
        ("dp5 rtol=1e-10 max_step=1e-2", Either::Dp(DormandPrince::new(1e-10, 1e-12, 1e-2))),
    ]
}

#[derive(Clone, Copy)]
enum Either {
    Rk(Rk4),
    Dp(DormandPrince),
}

impl Integrator for Either {
    fn advance<const N: usize, S: HybridSystem<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        t1: f64,
        x: &mut SVector<f64, N>,
        mode: &mut S::Mode,
        on_switch: &mut dyn FnMut(Switch<S::Mode>),
    ) -> Result<Stats, IntegrationError> {
        match self {
            Either::Rk(i) => i.advance(sys, t0, t1, x, mode, on_switch),
            Either::Dp(i) => i.advance(sys, t0, t1, x, mode, on_switch),
        }
    }
}

#[test]
fn falling_mass_impact_is_located_to_1e_9() {
    let t_star = impact_time();
    for (name, proto) in integrators() {
        for chunks in [1, 100] {
            let mut integ = proto;
            let mut x = Vector2::new(Y0, V0);
            let mut mode = Ball::Falling;
            let (st, sw) = run_chunked(&mut integ, &BallSystem { restitution: None }, 1.0, chunks, &mut x, &mut mode);
            assert_eq!(sw.len(), 1, "{name}");
            let err = sw[0].t - t_star;
            println!("{name}, {chunks} chunk(s): impact error {err:.2e}, final y {:.2e}, {st:?}", x[0]);
            assert!(err.abs() <= 1e-9, "{name}: impact at {} vs {t_star}", sw[0].t);
            assert_eq!((sw[0].from, sw[0].to), (Ball::Falling, Ball::Resting));
            assert_eq!(mode, Ball::Resting);
            assert_eq!(st.switches, 1);
            // the state at the switch was integrated up to the switch, not across it
            assert!(x[0].abs() < 1e-9 && x[1] == 0.0, "{name}: {x:?}");
        }
    }
}

#[test]
fn bouncing_ball_first_five_bounces_match_closed_form() {
    let e = 0.8;
    let exact = bounce_times(e, 6);
    let t1 = 0.5 * (exact[4] + exact[5]);
    for (name, proto) in integrators() {
        for chunks in [1, 320] {
            let mut integ = proto;
            let mut x = Vector2::new(Y0, V0);
            let mut mode = Ball::Falling;
            let (st, sw) = run_chunked(&mut integ, &BallSystem { restitution: Some(e) }, t1, chunks, &mut x, &mut mode);
            let errs: Vec<f64> = sw.iter().zip(&exact).map(|(s, t)| s.t - t).collect();
            println!("{name}, {chunks} chunk(s): bounce time errors {}, {st:?}", sci(&errs));
            assert_eq!(sw.len(), 5, "{name}: {sw:?}");
            for (k, err) in errs.iter().enumerate() {
                assert!(err.abs() <= 1e-9, "{name}: bounce {k} off by {err:e}");
            }
            assert!(sw.windows(2).all(|w| w[0].t < w[1].t));
            // between bounces 5 and 6 the ball is in the air, on the closed-form parabola
            let u5 = e.powi(5) * (V0 * V0 + 2.0 * G * Y0).sqrt();
            let s = t1 - exact[4];
            let y = u5 * s - 0.5 * G * s * s;
            assert!((x[0] - y).abs() < 1e-8 && (x[1] - (u5 - G * s)).abs() < 1e-8, "{name}: {x:?} vs {y}");
        }
    }
}

#[test]
fn several_bounces_inside_one_step_are_all_found() {
    // elastic balls: dropped from 2 cm, an impact every 0.128 s, about 4 per 0.5 s step; from
    // 0.01 mm, every 2.9 ms, about 35 per 0.1 s step (flights shorter than the guard's uniform
    // sampling of the step: found by its geometric sampling near the start)
    for (y0, step, t1) in [(0.02, 0.5, 2.0), (1e-5, 0.1, 0.2)] {
        let t_fall = (2.0 * y0 / G).sqrt();
        let n = ((t1 - t_fall) / (2.0 * t_fall)).floor() as usize + 1;
        for integ in [Either::Rk(Rk4::new(step)), Either::Dp(DormandPrince::new(1e-10, 1e-12, step))] {
            let mut integ = integ;
            let mut x = Vector2::new(y0, 0.0);
            let mut mode = Ball::Falling;
            let (r, sw) = run(&mut integ, &BallSystem { restitution: Some(1.0) }, 0.0, t1, &mut x, &mut mode);
            r.unwrap();
            assert_eq!(sw.len(), n, "y0 {y0}");
            for (k, s) in sw.iter().enumerate() {
                let exact = t_fall * (1 + 2 * k) as f64;
                assert!((s.t - exact).abs() < 1e-9, "y0 {y0}: bounce {k}: {} vs {exact}", s.t);
            }
        }
    }
}

/// A ball with a time-dependent extra pull, y'' = -G - C t^P, coming to rest at the floor. Its
/// solution is a polynomial of degree P + 2, integrated exactly by RK4 (P = 2) and DP5 (P = 3)
/// but not reproduced by their interpolants.
struct PolyDrop<const P: i32>;

const C: f64 = 30.0;

impl<const P: i32> PolyDrop<P> {
    fn exact(t: f64) -> Vector2<f64> {
        let p = f64::from(P);
        Vector2::new(
            Y0 + V0 * t - 0.5 * G * t * t - C * t.powi(P + 2) / ((p + 1.0) * (p + 2.0)),
            V0 - G * t - C * t.powi(P + 1) / (p + 1.0),
        )
    }
    fn impact() -> f64 {
        let mut t = impact_time();
        for _ in 0..50 {
            let x = Self::exact(t);
            t -= x[0] / x[1];
        }
        t
    }
}

impl<const P: i32> HybridSystem<2> for PolyDrop<P> {
    type Mode = Ball;
    fn derivative(&self, t: f64, x: &Vector2<f64>, m: Ball) -> Vector2<f64> {
        match m {
            Ball::Falling => Vector2::new(x[1], -G - C * t.powi(P)),
            Ball::Resting => Vector2::zeros(),
        }
    }
    fn guard(&self, _t: f64, x: &Vector2<f64>, m: Ball) -> f64 {
        match m {
            Ball::Falling => x[0],
            Ball::Resting => 1.0,
        }
    }
    fn switch(&self, _t: f64, x: &Vector2<f64>, _m: Ball) -> (Ball, Vector2<f64>) {
        (Ball::Resting, *x)
    }
}

fn check_state_at_switch<const P: i32, I: Integrator>(name: &str, mut integ: I, t1: f64) {
    let mut x = Vector2::new(Y0, V0);
    let mut mode = Ball::Falling;
    let (r, sw) = run(&mut integ, &PolyDrop::<P>, 0.0, t1, &mut x, &mut mode);
    r.unwrap();
    assert_eq!(sw.len(), 1);
    let ts = sw[0].t;
    let state_err = (x - PolyDrop::<P>::exact(ts)).norm();
    println!(
        "{name}: switch time error {:.2e} (interpolant), state error at the switch {state_err:.2e}",
        ts - PolyDrop::<P>::impact()
    );
    // the switch is located on the interpolant, but the state there is a fresh exact step
    assert!((ts - PolyDrop::<P>::impact()).abs() < 1e-4, "{name}");
    assert!(state_err < 1e-12, "{name}: state at the switch off by {state_err:e}");
}

#[test]
fn the_state_at_a_switch_is_integrated_not_interpolated() {
    // sanity: without the floor both methods are exact for these polynomials
    let mut x = Vector2::new(Y0, V0);
    Rk4::new(0.05).advance(&PolyDrop::<2>, 0.0, 0.3, &mut x, &mut Ball::Falling, &mut |_| {}).unwrap();
    assert!((x - PolyDrop::<2>::exact(0.3)).norm() < 1e-14);
    check_state_at_switch::<2, _>("rk4 h=0.05, y'' = -g - c t^2", Rk4::new(0.05), 1.0);
    check_state_at_switch::<3, _>("dp5 max_step=0.2, y'' = -g - c t^3", DormandPrince::new(1e-6, 1e-6, 0.2), 1.0);
}

#[test]
fn rk4_keeps_order_4_across_switches() {
    let t1 = 10.0;
    let (exact, exact_switches) = piecewise_exact(t1);
    assert_eq!(exact_switches.len(), 4);
    let hs = [0.04, 0.02, 0.01, 0.005];
    let mut split = Vec::new();
    let mut naive = Vec::new();
    let mut switch_err = Vec::new();
    for &h in &hs {
        let mut x = Vector2::new(1.0, 0.0);
        let mut mode = true;
        let (r, sw) = run(&mut Rk4::new(h), &Piecewise { split: true }, 0.0, t1, &mut x, &mut mode);
        r.unwrap();
        assert_eq!(sw.len(), 4);
        // the switch times are as accurate as the state that reaches them
        let dt = sw.iter().zip(&exact_switches).map(|(s, t)| (s.t - t).abs()).fold(0.0, f64::max);
        switch_err.push(dt);
        split.push((x - exact).norm());
        let mut x = Vector2::new(1.0, 0.0);
        run(&mut Rk4::new(h), &Piecewise { split: false }, 0.0, t1, &mut x, &mut true).0.unwrap();
        naive.push((x - exact).norm());
    }
    assert_orders("rk4 split at switches", &split, 4.0);
    assert_orders("rk4 switch times", &switch_err, 4.0);
    let p = orders(&naive);
    println!("rk4 stepping across the jump: errors {} orders {p:.2?}", sci(&naive));
    let mean = (naive[0] / naive[3]).log2() / 3.0;
    assert!(mean < 2.5, "naive stepping should lose the order: mean order {mean}");
    assert!(naive[3] > 100.0 * split[3]);
}

#[test]
fn dp5_is_accurate_across_switches() {
    let t1 = 10.0;
    let (exact, _) = piecewise_exact(t1);
    for &tol in &[1e-6, 1e-9] {
        let mut x = Vector2::new(1.0, 0.0);
        let mut mode = true;
        let mut dp = DormandPrince::new(tol, tol, f64::INFINITY);
        let (r, sw) = run(&mut dp, &Piecewise { split: true }, 0.0, t1, &mut x, &mut mode);
        let st = r.unwrap();
        let err = (x - exact).norm();
        println!("dp5 tol {tol:e} piecewise: error {err:.2e}, {st:?}");
        assert_eq!(sw.len(), 4);
        assert!(err < 100.0 * tol, "tol {tol:e}: {err:e}");
    }
}

// ------------------------------------------------------------------------------------------------
// Failure modes

#[test]
fn chatter_is_an_error_not_a_hang() {
    for (name, proto) in integrators() {
        let mut integ = proto;
        let mut x = Vector2::new(Y0, V0);
        let mut mode = Ball::Falling;
        let (r, sw) = run(&mut integ, &StuckBall, 0.0, 1.0, &mut x, &mut mode);
        match r {
            Err(IntegrationError::Chatter { t, count }) => {
                assert_eq!(count, MAX_SWITCHES_PER_STEP + 1, "{name}");
                assert!((t - impact_time()).abs() < 1e-9, "{name}: {t}");
            }
            other => panic!("{name}: expected chatter, got {other:?}"),
        }
        assert_eq!(sw.len(), MAX_SWITCHES_PER_STEP);
    }
}

#[test]
fn blow_up_is_reported() {
    let mut x = Vector1::new(1.0);
    let r = Rk4::new(0.01).advance(&BlowUp, 1.0, 3.0, &mut x, &mut (), &mut |_| {});
    match r {
        Err(IntegrationError::NonFinite { t }) => assert!(t > 2.0 - 0.1 && t <= 3.0, "{t}"),
        other => panic!("expected NonFinite, got {other:?}"),
    }
    assert!(x[0].is_finite(), "the state is left at the last finite value");

    let mut x = Vector1::new(1.0);
    let mut dp = DormandPrince::new(1e-8, 1e-8, f64::INFINITY);
    let r = dp.advance(&BlowUp, 1.0, 3.0, &mut x, &mut (), &mut |_| {});
    match r {
        Err(IntegrationError::StepSizeCollapse { t, .. } | IntegrationError::NonFinite { t }) => {
            assert!((t - 2.0).abs() < 1e-3, "{t}")
        }
        other => panic!("expected a failure, got {other:?}"),
    }
    // until the failure the solution is right
    assert!(x[0].is_finite() && x[0] > 1e3);
}

/// Ten coupled nonlinear oscillators with a never-firing guard, like the plant's state size.
struct Chain;

impl HybridSystem<10> for Chain {
    type Mode = bool;
    #[inline]
    fn derivative(&self, _t: f64, x: &SVector<f64, 10>, _m: bool) -> SVector<f64, 10> {
        let mut d = SVector::<f64, 10>::zeros();
        for i in 0..5 {
            let (q, v) = (x[i], x[i + 5]);
            let left = if i > 0 { x[i - 1] } else { 0.0 };
            d[i] = v;
            d[i + 5] = -q.sin() + 0.1 * (left - q) - 0.01 * v;
        }
        d
    }
    #[inline]
    fn guard(&self, _t: f64, x: &SVector<f64, 10>, _m: bool) -> f64 {
        10.0 - x[0]
    }
    fn switch(&self, _t: f64, x: &SVector<f64, 10>, m: bool) -> (bool, SVector<f64, 10>) {
        (!m, *x)
    }
}

/// Throughput probe (not a check): `cargo test --release --test integrators -- --ignored --nocapture`.
#[test]
#[ignore]
fn rk4_throughput() {
    let n_steps = 500_000u64;
    let h = 1e-4;
    let x0 = SVector::<f64, 10>::from_fn(|i, _| 0.1 * i as f64);
    let best = |f: &mut dyn FnMut() -> SVector<f64, 10>| {
        (0..7)
            .map(|_| {
                let start = std::time::Instant::now();
                std::hint::black_box(f());
                n_steps as f64 / start.elapsed().as_secs_f64() / 1e6
            })
            .fold(0.0, f64::max)
    };
    let advance = best(&mut || {
        let (mut x, mut mode, mut rk) = (x0, false, Rk4::new(h));
        // chunks of 10 steps, as the runner calls it between control samples
        for k in 0..n_steps / 10 {
            let t0 = k as f64 * 10.0 * h;
            rk.advance(&Chain, t0, t0 + 10.0 * h, &mut x, &mut mode, &mut |_| {}).unwrap();
        }
        x
    });
    let bare = best(&mut || {
        let mut x = x0;
        for i in 0..n_steps {
            let t = i as f64 * h;
            let k1 = Chain.derivative(t, &x, false);
            let k2 = Chain.derivative(t + 0.5 * h, &(x + k1 * (0.5 * h)), false);
            let k3 = Chain.derivative(t + 0.5 * h, &(x + k2 * (0.5 * h)), false);
            let k4 = Chain.derivative(t + h, &(x + k3 * h), false);
            x += (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
        }
        x
    });
    println!("Rk4::advance {advance:.2} M steps/s, bare RK4 loop {bare:.2} M steps/s (best of 7)");
}
