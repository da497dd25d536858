//! A plant family written outside the library crates: a 1-D mass m driven by a thruster force u
//! (clamped to its range), pushing on a spring wall (the shipped contact laws), run through the
//! one runner with realism (seeded sensor noise, a force sensor, thruster lag, wind), the monitor,
//! trajectory.csv and summary.json, and through a sweep over the wall's stiffness (rayon).
//!
//! Plant: `m x_ddot = u + w - c x_dot - f_c` with `f_c` the wall's law at `delta = x - x_bar`.
//! Law (force PI, velocity damping): `u = f* + k_p (f* - f_m) + k_i int(f* - f_m) - k_v x_dot`
//! (the integral runs in contact only, bounded). At rest `f_c = u + w` and the integral makes
//! `f_m -> f*`: the steady contact force is the set point whatever the wind, and the wall's
//! static deflection is `delta = f* / k` (Kelvin-Voigt).
//! The example checks both in its own trajectory.csv and exits 1 if either fails.
//!
//! `cargo run --release -p aeroarm-examples --example toy_family -- --out DIR [--force]`
use aeroarm_core::contact::{ContactLaw, ContactState, Friction, NormalForceLaw, Wall};
use aeroarm_core::control::Controller;
use aeroarm_core::family::{Command, Family, ForceSetPoint, Reading, Space};
use aeroarm_core::params::Range;
use aeroarm_io::outdir::{check_dir, prepare_dir, write_marker, Kind};
use aeroarm_io::summary::{RunFacts, Summary};
use aeroarm_io::{Column, CsvRecorder, Tabled, Trajectory};
use aeroarm_sim::engine::{RowAt, RunFamily, SampleAt};
use aeroarm_sim::realism::{
    Actuators, Disturbances, Draw, Entries, ForceSensor, Gust, PointLoads, Realism, RealismFamily, Sensors,
};
use aeroarm_sim::runner::{run_model, CommonMetrics, Model, Observed, SaturationCounts, Stop, StopKind};
use aeroarm_sim::scenario::{IntegratorConfig, SimConfig};
use nalgebra::{SVector, Vector3};
use rayon::prelude::*;
use std::path::Path;

/// The family's marker type. State `[x, x_dot]` (\[m\], \[m/s\]), one input u \[N\].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Toy;
type State = SVector<f64, 2>;
type Input = [f64; 1]; // thrust u [N], along +x (towards the wall)
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Loads(f64); // external force on the mass [N]
#[derive(Clone, Copy, Debug, PartialEq)]
struct Params {
    mass: f64, // m [kg]
    drag: f64, // c [N s/m]
}
#[derive(Clone, Copy, Debug, PartialEq)]
struct Plant<L> {
    params: Params,
    wall: Wall<L>,
}
type Measurement = Reading<State>; // the state as measured and the force sensor's reading [N]
#[derive(Clone, Copy, Debug, PartialEq)]
struct Reference {
    f_c: f64, // set point f* [N]
}
type Output = Command<Input, [bool; 1]>; // commanded, applied (clamped), which inputs were clamped
impl ForceSetPoint for Reference {
    fn force_set_point(&self) -> f64 {
        self.f_c
    }
}

impl Space for Toy {
    type Measurement = Measurement;
    type Reference = Reference;
    type Output = Output;
}

impl Family for Toy {
    const NAME: &'static str = "toy";
    const STATE_NAMES: &'static [&'static str] = &["x", "x_dot"];
    const INPUT_NAMES: &'static [&'static str] = &["u"];
    type State = State;
    type Input = Input;
    type InputFlags = [bool; 1];
    type Loads = Loads;
    type Params = Params;
    type Limits = Range;
    type Plant<L: NormalForceLaw> = Plant<L>;
    type Solver = ();
    fn input_range(limits: &Range, _i: usize) -> Range {
        *limits
    }
    fn params<L: NormalForceLaw>(plant: &Plant<L>) -> &Params {
        &plant.params
    }
    fn derivative<L: NormalForceLaw>(p: &Plant<L>, _: &(), x: &State, u: &Input, c: bool, w: Option<&Loads>) -> State {
        let (delta, delta_dot) = p.wall.penetration(x[0], x[1]);
        // in contact the smooth branch acts (the guard locates where it reaches zero)
        let f_c = if c { p.wall.branch_force(delta, delta_dot) } else { 0.0 };
        let f = u[0] + w.map_or(0.0, |w| w.0) - p.params.drag * x[1] - f_c;
        State::new(x[1], f / p.params.mass)
    }
    fn guard<L: NormalForceLaw>(p: &Plant<L>, x: &State, in_contact: bool) -> f64 {
        p.wall.guard(x[0], x[1], in_contact) // phi in contact, -phi out of it, 1 without a wall
    }
    fn contact_state<L: NormalForceLaw>(p: &Plant<L>, x: &State) -> ContactState {
        let (d, dd) = p.wall.penetration(x[0], x[1]);
        p.wall.state(d, dd)
    }
    fn wall<L: NormalForceLaw>(p: &Plant<L>) -> Option<(Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
        let w = &p.wall;
        w.exists().then(|| (Vector3::new(w.x, 0.0, 0.0), -Vector3::x(), Vector3::new(w.velocity, 0.0, 0.0)))
    }
    fn effector<L: NormalForceLaw>(_p: &Plant<L>, x: &State) -> (Vector3<f64>, Vector3<f64>) {
        (Vector3::new(x[0], 0.0, 0.0), Vector3::new(x[1], 0.0, 0.0))
    }
}

impl PointLoads<1> for Loads {
    const GUST_DRAWS: [Draw; 1] = Draw::in_order::<1>();
    fn from_points(body: [f64; 1], effector: [f64; 1]) -> Self {
        Loads(body[0] + effector[0]) // one body: both points are the mass
    }
}
impl RealismFamily for Toy {
    type Sensors = Sensors<Entries<Toy, 2>, 2>; // the state measured as it is, named by STATE_NAMES
    type Actuators = Actuators<1>;
    type Disturbances = Disturbances<Loads, 1>;
}

/// One output row, and its column table (what `CsvRecorder` writes).
#[derive(Clone, Copy, Debug)]
struct Row {
    t: f64,
    x: State,
    u: Input,
    contact: ContactState, // by the wall's law at the row's state
    f_m: f64,
    f_star: f64,
    in_contact: bool,
}
impl Tabled for Row {
    const COLUMNS: &'static [Column<Row>] = &[
        Column { name: "t", unit: "s", description: "time", get: |r| r.t },
        Column { name: "x", unit: "m", description: "mass position", get: |r| r.x[0] },
        Column { name: "x_dot", unit: "m/s", description: "mass velocity", get: |r| r.x[1] },
        Column { name: "u", unit: "N", description: "thrust applied", get: |r| r.u[0] },
        Column { name: "f_c", unit: "N", description: "true contact force", get: |r| r.contact.force },
        Column { name: "f_c_meas", unit: "N", description: "force-sensor reading", get: |r| r.f_m },
        Column { name: "f_c_ref", unit: "N", description: "set point f*", get: |r| r.f_star },
        Column { name: "penetration", unit: "m", description: "delta = x - x_bar", get: |r| r.contact.penetration },
        Column { name: "in_contact", unit: "-", description: "contact mode", get: |r| r.in_contact as u8 as f64 },
    ];
}

impl RunFamily for Toy {
    type Motion = (); // the wall stays put
    type Signal = Reference; // a constant set point
    type Envelope = f64; // the stroke: |x| beyond this [m] stops the run
    type Metrics = CommonMetrics<1>;
    type Monitor = SaturationCounts<1>;
    type Row = Row;
    type Stops = ();
    fn with_contact_law<L: NormalForceLaw, M: NormalForceLaw>(p: Plant<L>, law: M) -> Plant<M> {
        Plant { params: p.params, wall: p.wall.with_law(law) }
    }
    fn reference(signal: &Reference, _t: f64) -> Reference {
        *signal
    }
    fn envelope_violation(stroke: &f64, x: &State, t: f64) -> Option<Stop> {
        let reason = || format!("x = {:.6} m outside the stroke |x| <= {stroke} m", x[0]);
        (x[0].abs() > *stroke).then(|| Stop { kind: StopKind::Limit, t, reason: reason() })
    }
    fn monitor(
        mon: &mut SaturationCounts<1>,
        m: &mut CommonMetrics<1>,
        s: &SampleAt<'_, Self>,
        r: &Reference,
        c: &Output,
        _u: &Input,
    ) {
        // a force task: no position reference, no arm
        m.observe(mon, s, r.f_c, &Observed { saturated: &c.saturated, ..Observed::default() });
    }
    fn row<L: NormalForceLaw>(p: &Plant<L>, r: &Reference, at: &RowAt<'_, Self>) -> Row {
        let (t, x, u, f_m, contact) =
            (at.t, *at.state, *at.applied, at.measured.contact_force, Self::contact_state(p, at.state));
        Row { t, x, u, contact, f_m, f_star: r.f_c, in_contact: at.in_contact }
    }
}

/// The force law (module docs); its memory is the force-error integral \[N s\].
struct ForcePi {
    kp: f64,    // [-]
    ki: f64,    // [1/s]
    kv: f64,    // [N s/m]
    dt: f64,    // control period [s]
    i_max: f64, // integral bound [N s]
}
impl Controller<Toy> for ForcePi {
    type Memory = f64;
    fn init(&self) -> f64 {
        0.0
    }
    fn update(&self, integral: &mut f64, _t: f64, m: &Measurement, r: &Reference) -> Output {
        let (e, f_m) = (r.f_c - m.contact_force, m.contact_force);
        if f_m > 0.5 * r.f_c {
            // in contact only, and bounded (no wind-up on the approach or through an impact)
            *integral = (*integral + e * self.dt).clamp(-self.i_max, self.i_max);
        }
        Command::new([r.f_c + self.kp * e + self.ki * *integral - self.kv * m.state[1]])
    }
}

const F_STAR: f64 = 5.0; // set point f* [N]
const MASS: f64 = 1.0; // m [kg]

/// A model of the toy on a Kelvin-Voigt wall of stiffness `k` \[N/m\] at x_bar = 0.3 m, damping
/// ratio 0.5, with noisy sensors (seed `seed`), a 5 ms thruster lag and 0.5 N of wind away from it.
fn model(k: f64, seed: u64) -> Model<Toy, ForcePi> {
    let (h, rate, duration) = (1e-4, 1000.0, 3.0);
    let law = ContactLaw::KelvinVoigt { stiffness: k, damping: (k * MASS).sqrt() };
    let (steps, integrator) = ((duration / h) as u64, IntegratorConfig::Rk4);
    let sim = SimConfig { integrator, step: h, steps, steps_per_control: 10, steps_per_output: 10, output_rate: 1e3 };
    let realism = Realism::<Toy> {
        sensors: Some(Sensors::new([1e-5, 1e-3], [0.0; 2], 0, seed)),
        force_sensor: Some(ForceSensor::new(0.05, 0.0, f64::INFINITY, seed + 1)),
        actuators: Some(Actuators::new([0.005], [f64::INFINITY])),
        disturbances: Some(Disturbances::new([-0.5], Gust::None, None, seed + 2)),
    };
    let wall = Wall { x: 0.3, velocity: 0.0, law, unilateral: true, friction: Friction::NONE };
    Model {
        plant: Plant { params: Params { mass: MASS, drag: 0.1 }, wall },
        wall_motion: None,
        nominal: Params { mass: MASS, drag: 0.1 },
        controller: ForcePi { kp: 0.5, ki: 20.0, kv: 20.0, dt: 1.0 / rate, i_max: 0.1 },
        actuator_limits: Range { lo: -20.0, hi: 20.0 },
        reference: Box::new(Reference { f_c: F_STAR }),
        rate,
        duration,
        initial: State::zeros(),
        sim,
        envelope: 1.0,
        realism,
        metrics_after: 0.0,
        stops: None,
    }
}

/// Run the toy on a wall of stiffness `k` into `dir`; check the physics in its own
/// trajectory.csv. Returns the line of the sweep table and whether the checks held.
fn run_one(dir: &Path, k: f64, force: bool) -> Result<(String, bool), Box<dyn std::error::Error + Send + Sync>> {
    prepare_dir(dir, Kind::Run, force)?;
    let mut rec = CsvRecorder::<Row>::create_with_table(dir)?;
    let sim = model(k, 7);
    let rep = run_model(&sim, &mut rec, &mut |_| {})?;
    rec.finish()?;
    // the checks read what the run wrote: mean f_c and delta over the last second
    let traj = Trajectory::read(&dir.join("trajectory.csv"))?;
    let col = |name: &'static str| traj.get_named(name).ok_or(name);
    let (t, f, d) = (col("t")?, col("f_c")?, col("penetration")?);
    let last: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= t[t.len() - 1] - 1.0).collect();
    let mean = |v: &[f64]| last.iter().map(|&i| v[i]).sum::<f64>() / last.len() as f64;
    let (f_mean, d_mean) = (mean(f), mean(d));
    let (f_err, d_err) = ((f_mean - F_STAR).abs() / F_STAR, (d_mean * k / F_STAR - 1.0).abs());
    let ok = rep.stop.is_none() && rep.final_in_contact && f_err < 0.02 && d_err < 0.02;
    // the one summary.json of every family: its common part, with a failed check as a warning
    let m = &rep.metrics;
    let warnings = if ok { vec![] } else { vec![format!("check failed: f_c {f_mean} N, delta {d_mean} m")] };
    let (name, duration, closed_loop, monitor_events) = ("toy", sim.duration, true, vec![]);
    let facts = RunFacts { name, duration, sim: &sim.sim, closed_loop, warnings: &warnings, monitor_events };
    let (controller, contact_model) = ("force-pi".into(), "kelvin-voigt".into());
    Summary { controller, contact_model, ..Summary::common(&rep, m, facts, 0.0) }.write(dir)?;
    write_marker(dir, Kind::Run)?;
    let (delta0, check) = (F_STAR / k, if ok { "ok" } else { "FAILED" });
    let line = format!("{k:>9.0} {f_mean:>9.4} {d_mean:>11.4e} {delta0:>11.4e} {:>8.4} {check}", m.peak_impact_force);
    Ok((line, ok))
}

fn fail(code: i32, message: &str) -> ! {
    eprintln!("{message}");
    std::process::exit(code)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let force = args.iter().any(|a| a == "--force");
    let Some(out) = args.iter().position(|a| a == "--out").and_then(|i| args.get(i + 1)) else {
        fail(2, "usage: toy_family --out DIR [--force]")
    };
    // the sweep: one run per wall stiffness, in parallel, each a complete run directory
    let (ks, out) = ([1e3, 1e4, 1e5], std::path::PathBuf::from(out));
    let dir = |k: f64| out.join(format!("k_{k:.0}"));
    // check every run directory before any run writes (a bad one writes nothing)
    if let Some(e) = ks.iter().find_map(|&k| check_dir(&dir(k), Kind::Run, force).err()) {
        fail(2, &format!("error: {e}"));
    }
    let results: Vec<_> = ks.par_iter().map(|&k| run_one(&dir(k), k, force)).collect();
    println!("toy family: 1-D thruster mass on a Kelvin-Voigt wall, f* = {F_STAR} N (means over the last 1 s)");
    println!("{:>9} {:>9} {:>11} {:>11} {:>8} check", "k [N/m]", "f_c [N]", "delta [m]", "f*/k [m]", "impact");
    let mut all_ok = true;
    for r in results {
        let (line, ok) = r.unwrap_or_else(|e| fail(2, &format!("error: {e}")));
        println!("{line}");
        all_ok &= ok;
    }
    if !all_ok {
        fail(1, "toy family: the steady contact force or the static deflection is off by more than 2 %");
    }
    println!("wrote {}/k_*/{{trajectory.csv,summary.json}}", out.display());
}
