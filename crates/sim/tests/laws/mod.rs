//! The interaction laws' defining properties, each written once over the plant family and run
//! for every family whose effector pushes on a plane in space: tests/interaction_3d.rs (the 3-D
//! plant) and tests/interaction_mr.rs (the multirotor). A family says how to parse and run its
//! scenario text, where its base is and what power its arm puts through the effector
//! ([`PushFamily`]); each test file states its family's push (the scenario text, its tuning),
//! these functions the property, its tolerance and the line it prints (docs/numbers.sh reads the
//! 3-D test's lines).
//!
//! The wall of every check is neither vertical nor facing x: its inward normal [`nu`] is yawed
//! 20 deg about z and inclined 10 deg from the horizontal.

use aeroarm_core::control::Diagnostics;
use aeroarm_sim::engine::{EffectorContact, RunFamily};
use aeroarm_sim::runner::{MemoryRecorder, Recorder, RunReport};
use nalgebra::Vector3;
use std::ops::Deref;

/// The wall's heading: its inward normal yawed 20 deg about z \[rad\].
pub const YAW: f64 = 20.0 * std::f64::consts::PI / 180.0;
/// The wall's inclination: its inward normal 10 deg above the horizontal \[rad\].
pub const INCLINE: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// The wall's inward unit normal nu (into the wall): horizontal heading 20 deg, tilted 10 deg up.
pub fn nu() -> Vector3<f64> {
    Vector3::new(INCLINE.cos() * YAW.cos(), INCLINE.cos() * YAW.sin(), INCLINE.sin())
}

/// A vector as a TOML array, every digit kept.
pub fn v(x: Vector3<f64>) -> String {
    format!("[{:?}, {:?}, {:?}]", x.x, x.y, x.z)
}

/// f_c* stepped in: 0 N to 1 s, ramped to `f` \[N\] at `end` \[s\] (a `[reference] f_c` table).
pub fn ramp(end: f64, f: f64) -> String {
    format!("[[0.0, 0.0], [1.0, 0.0], [{end:?}, {f:?}]]")
}

/// The energy tank's `[controller]` body: `T_0 = t0`, `T_min = t_min` \[J\].
pub fn tank_law(t0: f64, t_min: f64) -> String {
    format!("kind = \"energy-tank\"\n[controller.energy_tank]\ntank_initial = {t0:?}\ntank_min = {t_min:?}")
}

/// A push on the wall: what every family's push scenario states alike (its family's
/// [`PushFamily::push`] writes the plant, the initial state and the set point around it).
#[derive(Clone, Copy, Debug)]
pub struct Push<'a> {
    /// The Kelvin-Voigt wall: stiffness k \[N/m\] and damping b \[N s/m\].
    pub wall: (f64, f64),
    /// The wall's distance along nu from the family's effector at its set point \[m\].
    pub gap: f64,
    /// Duration \[s\].
    pub duration: f64,
    /// The `[controller]` body (its `kind` and option tables).
    pub controller: &'a str,
    /// `[reference]` lines beyond the family's set point.
    pub reference: &'a str,
    /// Output rows per second \[Hz\].
    pub rate: f64,
}

impl<'a> Push<'a> {
    /// A push (the fields in order).
    pub fn new(wall: (f64, f64), gap: f64, duration: f64, controller: &'a str, reference: &'a str, rate: f64) -> Self {
        Push { wall, gap, duration, controller, reference, rate }
    }

    /// The `[contact]` section: the wall through `point` with its free side's normal `-nu`.
    pub fn contact(&self, point: Vector3<f64>) -> String {
        let (k, b) = self.wall;
        format!(
            "[contact]\nmodel = \"kelvin-voigt\"\nwall_point = {}\nwall_normal = {}\nstiffness = {k:?}\ndamping = {b:?}\n",
            v(point),
            v(-nu())
        )
    }

    /// The push's `[reference]` lines, then `[sim]` (step 0.1 ms, rows at `rate`) and `[limits]`
    /// (the ground at z = 0, tilt up to 1 rad): the end of the text.
    pub fn tail(&self) -> String {
        format!(
            "{}\n[sim]\nstep = 1e-4\noutput_rate = {:?}\n[limits]\nground_z = 0.0\nmax_tilt = 1.0\n",
            self.reference, self.rate
        )
    }
}

/// A family whose effector pushes on a plane in space: what the checks need of its runs.
pub trait PushFamily: RunFamily<Row: Deref<Target = EffectorContact>> {
    /// A validated scenario of the family.
    type Scenario;
    /// What the port's power needs of the scenario (its plant, ...), built once a run.
    type Port;
    /// The wall's distance along nu in the force-regulation pushes \[m\].
    const FORCE_GAP: f64;
    /// The `[reference]` lines before `f_c` in a force-regulation push (holding the arm).
    const HOLD: &'static str;
    /// The `[controller]` body of the force-regulating law `kind`, its option table `table`.
    fn force_law(kind: &str, table: &str) -> String;
    /// The scenario text of a push (the wall `p.gap` m along nu from the effector at the set
    /// point, facing it at yaw [`YAW`]).
    fn push(p: &Push) -> String;
    /// Parse scenario text (panics with the loader's message).
    fn parse(text: &str) -> Self::Scenario;
    /// Run a scenario, sending its rows to `rec`.
    fn run_into(s: &Self::Scenario, rec: &mut dyn Recorder<Self::Row>) -> RunReport<Self>;
    /// A row's time \[s\].
    fn t(r: &Self::Row) -> f64;
    /// The law's diagnostics of a row.
    fn diagnostics(r: &Self::Row) -> &Diagnostics;
    /// The base's position in a row \[m\].
    fn base(r: &Self::Row) -> Vector3<f64>;
    /// What [`PushFamily::power`] reads of the scenario.
    fn port(s: &Self::Scenario) -> Self::Port;
    /// The power the arm's applied input puts through the effector at a row, `F . p_e_dot` \[W\]
    /// (`F` the arm's force on the effector beyond the weight it compensates).
    fn power(port: &Self::Port, r: &Self::Row) -> f64;

    /// Parse and run scenario text to its end, keeping every row.
    fn run_text(text: &str) -> (Vec<Self::Row>, RunReport<Self>) {
        let s = Self::parse(text);
        let mut rec = MemoryRecorder { rows: Vec::new() };
        let rep = Self::run_into(&s, &mut rec);
        (rec.rows, rep)
    }
}

/// The run ended as planned (no stop) and in contact.
pub fn ok<F: RunFamily>(rep: &RunReport<F>, what: &str) {
    assert!(rep.stop.is_none(), "{what}: stopped {:?}", rep.stop);
    assert!(rep.final_in_contact, "{what}: not in contact at the end");
}

/// The first row in contact's time \[s\].
fn onset<F: PushFamily>(rows: &[F::Row]) -> f64 {
    F::t(rows.iter().find(|r| r.contact.force > 0.0).expect("no contact"))
}

/// hybrid-force holds f_c* = 2 N within 2 % on walls of 1e2 to 1e5 N/m: from 2 s after contact
/// onset to the end, every 1 kHz row (f_c* ramped in from 1 to 1.2 s, the runs 8 s).
pub fn hybrid_force_holds_the_set_point<F: PushFamily>() {
    let f = 2.0;
    let law = F::force_law("hybrid-force", "hybrid");
    let refs = format!("{}f_c = {}", F::HOLD, ramp(1.2, f));
    for (k, b) in [(1e2, 10.0), (1e3, 10.0), (1e4, 10.0), (1e5, 10.0), (1e5, 0.0)] {
        let (rows, rep) = F::run_text(&F::push(&Push::new((k, b), F::FORCE_GAP, 8.0, &law, &refs, 1000.0)));
        ok(&rep, &format!("k = {k}"));
        let onset = onset::<F>(&rows);
        let worst =
            rows.iter().filter(|r| F::t(r) >= onset + 2.0).map(|r| (r.contact.force - f).abs() / f).fold(0.0, f64::max);
        println!(
            "hybrid-force k = {k:e} b = {b}: onset {onset:.3} s, max |f_c - f_c*| / f_c* from onset + 2 s: {worst:.2e}"
        );
        assert!(worst <= 0.02, "k = {k}, b = {b}: {worst}");
    }
}

/// impedance at rest against the wall (`text`: the law of stiffness `k_law`, the wall of
/// stiffness `k_w`, the effector's set point `depth` m into it along nu): the contact force is the
/// series spring's, `K k_w / (K + k_w) depth` (0.5 %), and the law's own spring force along the
/// normal at the measured effector position `K nu . (p_e* - p_e)`, its diagnostic (1 mN).
pub fn impedance_gives_the_series_spring_force<F: PushFamily>(text: &str, k_law: f64, k_w: f64, depth: f64) {
    let (rows, rep) = F::run_text(text);
    ok(&rep, "impedance");
    let last = rows.last().unwrap();
    let series = k_law * k_w / (k_law + k_w) * depth;
    let law_spring = F::diagnostics(last).f_c_estimate;
    let f = last.contact.force;
    println!("impedance: f_c = {f:.4} N, series spring {series:.4} N, K nu.(p_e* - p_e) = {law_spring:.4} N");
    assert!((f - series).abs() / series < 0.005, "f_c = {f}, series {series}");
    assert!((f - law_spring).abs() < 1e-3, "f_c = {f}, the law's spring {law_spring}");
}

/// admittance reaches f_c* = 3 N (10 mN) by the end of a push of `duration` s on a wall of
/// 5e3 N/m (K_a = 0: its virtual dynamics rest only at f_meas = f_c*).
pub fn admittance_reaches_the_set_point<F: PushFamily>(duration: f64) {
    let law = F::force_law("admittance", "admittance");
    let refs = format!("{}f_c = {}", F::HOLD, ramp(1.2, 3.0));
    let (rows, rep) = F::run_text(&F::push(&Push::new((5000.0, 10.0), F::FORCE_GAP, duration, &law, &refs, 100.0)));
    ok(&rep, "admittance");
    let f = rows.last().unwrap().contact.force;
    println!("admittance: f_c at {duration} s = {f:.4} N (f_c* = 3 N)");
    assert!((f - 3.0).abs() < 0.03, "f_c = {f}");
}

/// observer-force on walls of 1e3 and 1e5 N/m (f_c* ramped to 2 N from 1 s to `ramp_end` s, the
/// runs 8 s, rows at 1 kHz): the momentum observer's estimate within 5 % of the true contact
/// force from 1 s after contact onset, its stiffness estimate within 2 %, and the regulation on
/// it reaches f_c* (40 mN); no force sensor is read.
pub fn observer_estimate_is_within_5_percent<F: PushFamily>(ramp_end: f64) {
    let law = F::force_law("observer-force", "observer");
    let refs = format!("{}f_c = {}", F::HOLD, ramp(ramp_end, 2.0));
    for k in [1e3, 1e5] {
        let (rows, rep) = F::run_text(&F::push(&Push::new((k, 10.0), F::FORCE_GAP, 8.0, &law, &refs, 1000.0)));
        ok(&rep, "observer-force");
        let onset = onset::<F>(&rows);
        let mut worst = 0.0f64;
        let mut worst_k = 0.0f64;
        for r in rows.iter().filter(|r| F::t(r) >= onset + 1.0) {
            let d = F::diagnostics(r);
            worst = worst.max((d.f_c_estimate - r.contact.force).abs() / r.contact.force);
            worst_k = worst_k.max((d.stiffness_estimate - k).abs() / k);
        }
        let f = rows.last().unwrap().contact.force;
        println!("observer-force k = {k:e}: max |f_hat - f_c| / f_c {worst:.2e}, max |k_hat - k| / k {worst_k:.2e}, f_c at the end {f:.4} N");
        assert!(worst < 0.05, "k = {k}: {worst}");
        assert!(worst_k < 0.02, "k = {k}: stiffness {worst_k}");
        assert!((f - 2.0).abs() < 0.04, "k = {k}: f_c = {f}");
    }
}

/// The port energy `int F . p_e_dot dt` ([`PushFamily::power`]), trapezoid over the rows, its
/// peak, and the tank's lowest level.
struct Port<F: PushFamily> {
    port: F::Port,
    last: Option<(f64, f64)>,
    energy: f64,
    peak: f64,
    tank_min: f64,
    rows: u64,
}

impl<F: PushFamily> Recorder<F::Row> for Port<F> {
    fn record(&mut self, r: &F::Row) -> std::io::Result<()> {
        let (t, power) = (F::t(r), F::power(&self.port, r));
        if let Some((t0, p0)) = self.last {
            self.energy += 0.5 * (power + p0) * (t - t0);
        }
        self.peak = self.peak.max(self.energy);
        self.last = Some((t, power));
        let tank = F::diagnostics(r).tank_energy;
        self.tank_min = if self.rows == 0 { tank } else { self.tank_min.min(tank) };
        self.rows += 1;
        Ok(())
    }
}

/// Run `text` through a [`Port`]: the run's report and the port.
fn port_run<F: PushFamily>(text: &str) -> (RunReport<F>, Port<F>) {
    let s = F::parse(text);
    let mut port = Port::<F> { port: F::port(&s), last: None, energy: 0.0, peak: 0.0, tank_min: f64::NAN, rows: 0 };
    let rep = F::run_into(&s, &mut port);
    (rep, port)
}

/// energy-tank (`tank`: the law with `T_0 = t0`, `T_min = t_min`, its set point moving in and out
/// of the wall): the tank never drops below T_min, and binds (it comes within 1 mJ of it); the
/// energy delivered at the port never exceeds `T_0 - T_min` (the storage starts with the spring at
/// rest), within 1 mJ of sampling; the plain impedance on the same task (`impedance`) delivers
/// more than the budget (by 5 mJ). The lowest tank is printed with `tank_digits` decimals.
pub fn energy_tank_stays_above_its_floor_and_within_its_budget<F: PushFamily>(
    tank: &str,
    impedance: &str,
    (t0, t_min): (f64, f64),
    tank_digits: usize,
) {
    let (rep, port) = port_run::<F>(tank);
    assert!(rep.stop.is_none(), "{:?}", rep.stop);
    let budget = t0 - t_min;
    println!(
        "energy-tank: lowest tank {:.*} J (floor {t_min}), port energy peak {:.5} J, end {:.5} J (budget {budget:.4} J)",
        tank_digits, port.tank_min, port.peak, port.energy
    );
    // the floor binds (the tank was exercised) and holds exactly: the floor step pays the
    // sampled exchange's deficit (of the zero-order hold) from the spring
    assert!(port.tank_min < t_min + 1e-3, "the tank was not exercised: {}", port.tank_min);
    assert!(port.tank_min >= t_min, "tank {:e} J, {:e} J under T_min", port.tank_min, t_min - port.tank_min);
    assert!(port.peak <= budget + 1e-3, "port energy {} > {budget}", port.peak);
    // the tank is what limits it: the plain impedance on the same task delivers more
    let (_, port_imp) = port_run::<F>(impedance);
    println!("impedance on the same task: port energy peak {:.5} J", port_imp.peak);
    assert!(port_imp.peak > budget + 5e-3, "the task must need more than the budget: {}", port_imp.peak);
}

/// paper-integral removes the docking offset a law without integral action leaves: `push(kind)`
/// the family's docking run of `duration` s with the `[controller]` body `kind` (the base's set
/// point `[0, 0, 1]`); `plain` that law's label and body. The plain law ends more than 1 cm off
/// the set point, paper-integral within 2 mm. Returns the contact forces at the end, plain and
/// integral \[N\].
pub fn paper_integral_removes_the_docking_offset<F: PushFamily>(
    duration: f64,
    push: impl Fn(&str) -> String,
    (label, plain): (&str, &str),
    integral: &str,
) -> (f64, f64) {
    let offset = |kind: &str| {
        let (rows, rep) = F::run_text(&push(kind));
        ok(&rep, kind);
        let last = rows.last().unwrap();
        ((F::base(last) - Vector3::new(0.0, 0.0, 1.0)).norm(), last.contact.force)
    };
    let (e_plain, f_plain) = offset(plain);
    let (e_int, f_int) = offset(integral);
    println!("docking at {duration} s: |p - p*| {label} {e_plain:.4} m (f_c {f_plain:.3} N), paper-integral {e_int:.2e} m (f_c {f_int:.3} N)");
    assert!(e_plain > 0.01, "the {label} law has an offset to remove: {e_plain}");
    assert!(e_int < 2e-3, "paper-integral: {e_int}");
    (f_plain, f_int)
}
