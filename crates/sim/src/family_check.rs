//! The one report of `aeroarm check` for every family ([`FamilyReport`]): the planar and 3-D
//! design conditions ([`crate::check`], [`crate::spatial::check`]) and the multirotor's plant and
//! set-up conditions, as one list of [`ConditionResult`]s with a verdict. Its own module, above
//! both family checks, so that neither imports the other.

use crate::check::CheckReport;
use crate::check_text::{table, ConditionResult, Verdict};
use serde::Serialize;
use serde_json::{json, Value};
use std::fmt::Write as _;

/// The one report of `aeroarm check` for every family: the conditions that apply to it (each a
/// [`ConditionResult`]: its name, the measured value, the bound, pass/fail, the paper's or the
/// source's equation), the verdict and the notes, one sentence each, and what its text prints
/// besides (the family's design numbers, its verdict in words, its JSON fields). The planar and
/// 3-D reports ([`CheckReport`], `spatial::check::CheckReport3`) give theirs through
/// [`FamilyReport::of`]; the multirotor's conditions are [`FamilyReport::multirotor`]'s. One
/// printer, [`FamilyReport::text`] and [`FamilyReport::json`] (`crate::check_text`), prints every
/// family's report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FamilyReport {
    /// `planar`, `3-D`, `multirotor`.
    pub family: &'static str,
    /// The conditions, in report order.
    pub conditions: Vec<ConditionResult>,
    /// The verdict.
    pub verdict: Verdict,
    /// Remarks that do not change the verdict.
    pub notes: Vec<String>,
    /// Whether every condition holds (for the gains in the file, used or not; the planar
    /// family counts `m < M` too).
    pub all_hold: bool,
    /// The family's design numbers the text prints above the conditions' table, one line each.
    #[serde(skip)]
    pub inputs: Vec<String>,
    /// The family's lines below the table (the planar (23), Prop. 1 and (15) numbers).
    #[serde(skip)]
    pub details: Vec<String>,
    /// The verdict in words: its first line, then the items below it.
    #[serde(skip)]
    pub verdict_text: Vec<String>,
    /// The family's JSON fields besides the common ones ([`FamilyReport::json`]).
    #[serde(skip)]
    pub json: serde_json::Map<String, serde_json::Value>,
}

/// The thrust margin of hover feasibility: the rotors' maximum thrust along the base's z must
/// exceed the weight by this fraction, so that hovering leaves attitude authority (hover at no
/// more than 1/(1 + margin) = 2/3 of the maximum; a common multirotor design rule).
pub const HOVER_THRUST_MARGIN: f64 = 0.5;

/// The largest `omega_c h` the contact-stiffness condition allows: at least 2 pi / 0.5 = 12.6
/// integrator steps per period of the effector's contact oscillation (RK4 is stable up to
/// `omega h = 2 sqrt 2` on the imaginary axis; accuracy needs far less).
pub const CONTACT_OMEGA_STEP: f64 = 0.5;

/// How many instants of the run the reference configuration's effort condition samples.
const REFERENCE_SAMPLES: usize = 400;

fn condition(
    id: &'static str,
    group: &'static str,
    name: &'static str,
    equation: &'static str,
    (value, relation, limit): (f64, &'static str, f64),
    unit: &'static str,
) -> ConditionResult {
    let holds = match relation {
        "<" => value < limit,
        "<=" => value <= limit,
        _ => value >= limit,
    };
    let (margin_ratio, margin_difference) =
        if relation == ">=" { (value / limit, value - limit) } else { (limit / value, limit - value) };
    ConditionResult { id, group, name, equation, value, relation, limit, unit, holds, margin_ratio, margin_difference }
}

impl FamilyReport {
    /// The report of a scenario of any family.
    pub fn of(scn: &crate::AnyScenario) -> Self {
        match scn {
            crate::AnyScenario::Planar(s) => Self::from_planar(&CheckReport::of(s)),
            crate::AnyScenario::Spatial(s) => Self::from_spatial(&crate::spatial::check::CheckReport3::of(s)),
            crate::AnyScenario::Multirotor(s) => Self::multirotor(s),
        }
    }

    /// The planar report: its conditions, verdict and notes, and the design numbers it prints.
    pub fn from_planar(r: &CheckReport) -> Self {
        let notes = r.notes.iter().map(ToString::to_string).collect();
        Self {
            inputs: r.input_lines(),
            details: r.detail_lines(),
            verdict_text: r.verdict_text(),
            json: r.json_fields(),
            all_hold: r.all_hold(),
            ..Self::new("planar", r.conditions.clone(), r.verdict.clone(), notes)
        }
    }

    /// The 3-D report: its conditions, verdict and notes, and the design numbers it prints.
    pub fn from_spatial(r: &crate::spatial::check::CheckReport3) -> Self {
        Self {
            inputs: r.input_lines(),
            verdict_text: r.verdict_text(),
            json: r.json_fields(),
            all_hold: r.design.all_hold(),
            ..Self::new("3-D", r.conditions.clone(), r.verdict.clone(), r.notes.clone())
        }
    }

    /// A family's report of these conditions, verdict and notes, with nothing else to print than
    /// the table, the verdict (one line, naming the failing conditions) and the notes.
    pub fn new(family: &'static str, conditions: Vec<ConditionResult>, verdict: Verdict, notes: Vec<String>) -> Self {
        Self {
            family,
            all_hold: conditions.iter().all(|c| c.holds),
            verdict_text: vec![crate::check_text::verdict_head(conditions.len(), &verdict, true, "")],
            conditions,
            verdict,
            notes,
            inputs: Vec::new(),
            details: Vec::new(),
            json: serde_json::Map::new(),
        }
    }

    /// The conditions of a multirotor scenario (docs/multirotor.md, "aeroarm check"): about the
    /// vehicle, the run's set-up and what the configured law (`controller.kind`) needs (the
    /// paper's gain conditions are about the ducted fan and do not apply). Every kind:
    /// - `contact_step`: `h sqrt(k / m_eff) <= 0.5`, m_eff the effector's effective mass along
    ///   the wall normal at the initial state (`1 / (n^T J M^-1 J^T n)`), when there is a wall.
    ///
    /// `open-loop` (no feedback: no hover, allocation, gravity compensation or gain conditions):
    /// - `input_range`: `max_i dist(u_i, [lo_i, hi_i]) <= 0`, the file's constant input within
    ///   the rotors' thrust ranges and the joints' URDF efforts (else the runner clamps it and the
    ///   run is not the input written).
    ///
    /// Every feedback law (`geometric`, `geometric-ff` and the interaction laws, which run on the
    /// geometric base law and its allocation):
    /// - `hover_thrust_max`: `(1 + margin) M g <= sum_i T_max,i (a_i . z_b)`, M the whole tree's
    ///   mass, a_i the rotor axes (base frame);
    /// - `hover_thrust_min`: `sum_i T_min,i (a_i . z_b) <= M g` (the rotors can go down to hover);
    /// - `allocation_rank`: `rank B >= 4`, B the map from the rotor thrusts to `[f_z, tau_x,
    ///   tau_y, tau_z]` (the rows of the rotors' unit wrenches `[a_i; r_i x a_i - s_i k_i a_i]`
    ///   the geometric law commands): below 4 the mixer cannot produce some commanded wrench;
    /// - `effort_initial` / `effort_reference`: `max_j |tau_g,j(q)| / effort_j <= 1`, tau_g the
    ///   joint efforts that hold the arm against gravity (recursive Newton-Euler at rest), at the
    ///   initial state and over the joint reference (level base, `REFERENCE_SAMPLES` instants);
    /// - `control_period_rotor_lag`: `1 / rate <= min_i tau_m,i` (the controller samples faster
    ///   than the rotors respond), when the rotors have a lag;
    /// - `attitude_sampling`: `k_W T / J_min <= 1`, the attitude law's rate feedback sampled at
    ///   `T = 1 / rate` on the base's smallest principal inertia about its origin;
    /// - `reach_reachable` (with `reference.d_e`): `max_t |p_e*(t) - FK(IK(p_e*(t)))| <= 1 mm`
    ///   over the reference (`REFERENCE_SAMPLES` instants): the arm can put the effector at its
    ///   set point within its joint limits ([`aeroarm_core::multirotor::reach::ArmIk`]).
    ///
    /// `geometric`, `geometric-ff` (the joint-space PD):
    /// - `joint_pd_sampling`: `k_d,joint T <= 1` (the PD's rate feedback per joint, scaled by the
    ///   joint's inertia).
    ///
    /// The interaction laws (the Cartesian arm law on the effector's apparent mass m_e):
    /// - `arm_damping_sampling`: `D T / m_e <= 1`, D the law's damping on the effector (its
    ///   `damping` key: impedance, energy-tank, hybrid-force, observer-force; `m_e kd_joint` for
    ///   paper-integral and admittance, whose arm law is the Cartesian PD);
    /// - `admittance_sampling` (admittance): `D_a T / M_a <= 1`, its virtual dynamics sampled;
    /// - `observer_sampling` (observer-force): `K_O T <= 1`, the sampled momentum observer.
    ///
    /// A sampled rate feedback `v_{k+1} = (1 - c T) v_k` is stable for `c T < 2` and flips sign
    /// from sample to sample above 1: the bound 1 (the planar check's note on `K_O T`).
    pub fn multirotor(scn: &crate::multirotor::ScenarioMr) -> Self {
        use aeroarm_core::multibody::{DofVector, Loads};
        let p = &scn.params;
        let body = &p.body;
        let nj = p.joints();
        let rotors = &p.rotors[..p.rotor_count];
        let g = p.g0().norm();
        let weight = body.total_mass() * g;
        let mut conditions = Vec::new();
        let mut notes = Vec::new();
        let feedback = scn.controller_kind != crate::multirotor::ControllerMrName::OpenLoop;
        let up = |r: &aeroarm_core::multirotor::rotors::Rotor, t: f64| t * r.axis[2];
        let t_max: f64 = rotors.iter().map(|r| up(r, r.thrust.hi)).sum();
        let t_min: f64 = rotors.iter().map(|r| up(r, r.thrust.lo)).sum();
        if let aeroarm_core::multirotor::control::ShippedControllerMr::OpenLoop(u) = &scn.controller {
            // the used inputs: the rotors', then the joints'
            let used = (0..p.rotor_count).chain((0..nj).map(|j| aeroarm_core::multirotor::MAX_ROTORS + j));
            let (worst, i) = used
                .map(|i| {
                    let r = scn.limits.ranges[i];
                    let half = 0.5 * (r.hi - r.lo);
                    ((u[i] - 0.5 * (r.hi + r.lo)).abs() / half.max(1e-300), i)
                })
                .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
            conditions.push(condition(
                "input_range",
                "inputs",
                "open-loop input within the actuators' ranges",
                "max_i |u_i - mid_i| / half_i <= 1",
                (worst, "<=", 1.0),
                "",
            ));
            notes.push(format!(
                "controller.kind = open-loop: the constant input is applied as written (its largest share of a \
                 range is input {}, {worst:.4}); the feedback conditions (hover, allocation, gravity compensation, \
                 sampling) do not apply",
                <aeroarm_core::family::Multirotor as aeroarm_core::family::Family>::INPUT_NAMES[i]
            ));
        }
        if feedback {
            conditions.push(condition(
                "hover_thrust_max",
                "hover",
                "max thrust lifts the weight with margin",
                "(1 + 0.5) M g <= sum T_max,i (a_i . z_b)",
                ((1.0 + HOVER_THRUST_MARGIN) * weight, "<=", t_max),
                "N",
            ));
            conditions.push(condition(
                "hover_thrust_min",
                "hover",
                "min thrust lets it hover",
                "sum T_min,i (a_i . z_b) <= M g",
                (t_min, "<=", weight),
                "N",
            ));
            // the unused rotors' columns are zero: they change no rank
            let b = nalgebra::SMatrix::<f64, 4, { aeroarm_core::multirotor::MAX_ROTORS }>::from_fn(|i, k| {
                rotors.get(k).map_or(0.0, |r| r.unit_wrench()[2 + i])
            });
            let sv = b.svd(false, false).singular_values;
            let smax = sv.iter().copied().fold(0.0, f64::max);
            let rank = sv.iter().filter(|&&v| v > 1e-9 * smax.max(1e-300)).count();
            conditions.push(condition(
                "allocation_rank",
                "allocation",
                "rotors produce any [f_z, tau]",
                "rank B(f_z, tau) >= 4",
                (rank as f64, ">=", 4.0),
                "",
            ));
        }
        // the efforts holding the arm at rest against gravity, and the worst joint's share
        let worst = |state: &aeroarm_core::multibody::State| -> (f64, usize, f64) {
            let tau = body.rnea(state, &DofVector::zeros(), &Loads::zero());
            (0..nj)
                .map(|j| (tau[6 + j].abs() / p.efforts[j].hi.abs().max(1e-300), j, tau[6 + j]))
                .fold((0.0, 0, 0.0), |a, b| if b.0 > a.0 { b } else { a })
        };
        let mut at_rest = aeroarm_core::multirotor::model::body_state(&scn.initial);
        at_rest.v = DofVector::zeros();
        let initial = worst(&at_rest);
        let name = |j: usize| scn.urdf.joint_names.get(j).cloned().unwrap_or_default();
        if nj > 0 && feedback {
            conditions.push(condition(
                "effort_initial",
                "efforts",
                "efforts hold the arm (initial)",
                "max_j |tau_g,j(q_0)| / effort_j <= 1",
                (initial.0, "<=", 1.0),
                "",
            ));
            let mut level = at_rest;
            level.base.rotation = nalgebra::Matrix3::identity();
            let mut reference = (0.0, 0, 0.0, 0.0);
            for k in 0..=REFERENCE_SAMPLES {
                let t = scn.duration * k as f64 / REFERENCE_SAMPLES as f64;
                for (j, r) in scn.reference.joints.iter().enumerate().take(nj) {
                    level.q[j] = r.signal().sample(t).value;
                }
                let w = worst(&level);
                if w.0 > reference.0 {
                    reference = (w.0, w.1, w.2, t);
                }
            }
            conditions.push(condition(
                "effort_reference",
                "efforts",
                "efforts hold the arm (reference)",
                "max_t,j |tau_g,j(q*(t))| / effort_j <= 1",
                (reference.0, "<=", 1.0),
                "",
            ));
            notes.push(format!(
                "gravity on the arm: at the initial state the largest share is {} ({:.4} of its effort, tau_g = {:.4}); \
                 over the reference {} at t = {:.3} s ({:.4}, tau_g = {:.4})",
                name(initial.1),
                initial.0,
                initial.2,
                name(reference.1),
                reference.3,
                reference.0,
                reference.2
            ));
        }
        let lag = rotors.iter().map(|r| r.time_constant).fold(f64::INFINITY, f64::min);
        if !feedback {
        } else if rotors.iter().all(|r| r.time_constant > 0.0) {
            conditions.push(condition(
                "control_period_rotor_lag",
                "timing",
                "control period within the rotor lag",
                "1 / rate <= min tau_m,i",
                (1.0 / scn.rate, "<=", lag),
                "s",
            ));
        } else {
            notes.push("the rotors have no lag (time_constant = 0): the control period is not bounded by it".into());
        }
        if feedback {
            law_conditions(scn, &mut conditions, &mut notes);
        }
        if scn.contact.model != crate::scenario::ContactName::None && scn.contact.stiffness > 0.0 {
            let kin = body.kinematics(&at_rest);
            let jac = body.point_jacobian(&kin, &p.effector, &p.effector_offset);
            let n = 6 + nj;
            // M of the used coordinates, the identity on the unused ones (J^T n is zero there)
            let mut m = body.crba(&at_rest);
            for i in n..m.nrows() {
                m[(i, i)] = 1.0;
            }
            let jn =
                DofVector::from_fn(
                    |i, _| if i < n { (0..3).map(|r| jac[(r, i)] * scn.wall.normal[r]).sum() } else { 0.0 },
                );
            let inv_mass = m.cholesky().map(|c| jn.dot(&c.solve(&jn))).unwrap_or(f64::NAN);
            let omega = (scn.contact.stiffness * inv_mass).sqrt();
            conditions.push(condition(
                "contact_step",
                "timing",
                "integrator step resolves the contact",
                "h sqrt(k / m_eff) <= 0.5",
                (scn.sim.step * omega, "<=", CONTACT_OMEGA_STEP),
                "",
            ));
            notes.push(format!(
                "contact: k = {} N/m on the effector's effective mass {:.4} kg along the wall normal: omega_c = {:.1} \
                 rad/s, {:.1} steps of h = {} s per period",
                scn.contact.stiffness,
                1.0 / inv_mass,
                omega,
                std::f64::consts::TAU / (omega * scn.sim.step),
                scn.sim.step
            ));
        }
        let verdict = Verdict::of(None, conditions.iter().all(|c| c.holds), &conditions);
        let json = [("family".to_string(), "multirotor".into())].into_iter().collect();
        Self { json, ..Self::new("multirotor", conditions, verdict, notes) }
    }
}

/// The conditions of what the configured feedback law needs ([`FamilyReport::multirotor`]): the
/// attitude law's and the arm law's sampling, the interaction laws' own gains, the reach's
/// reachability.
fn law_conditions(scn: &crate::multirotor::ScenarioMr, conditions: &mut Vec<ConditionResult>, notes: &mut Vec<String>) {
    use aeroarm_core::multirotor::control::ShippedControllerMr as Law;
    use aeroarm_core::multirotor::interaction::LawMr;
    let t = 1.0 / scn.rate;
    let body = &scn.params.body;
    let gains = match &scn.controller {
        Law::Geometric(g) => g.gains,
        Law::Interaction(i) => i.cascade.law.gains,
        Law::OpenLoop(_) => return,
    };
    // the base's rotational inertia about its origin, its smallest principal moment
    let base = body.body_inertia(0);
    let hc = aeroarm_core::spatial::rotation::hat(&base.com);
    let j0 = base.inertia - hc * hc * base.mass;
    let j_min = j0.symmetric_eigenvalues().iter().copied().fold(f64::INFINITY, f64::min);
    conditions.push(condition(
        "attitude_sampling",
        "sampling",
        "attitude rate feedback resolved by the control rate",
        "k_W T / J_min <= 1",
        (gains.kw * t / j_min, "<=", 1.0),
        "",
    ));
    match &scn.controller {
        Law::Geometric(_) => conditions.push(condition(
            "joint_pd_sampling",
            "sampling",
            "joint PD's rate feedback resolved by the control rate",
            "k_d,joint T <= 1",
            (gains.kd_joint * t, "<=", 1.0),
            "",
        )),
        Law::Interaction(i) => {
            let m_e = i.cascade.effector_mass;
            let (damping, key) = match i.kind {
                LawMr::Impedance(g) => (g.damping, "controller.impedance.damping"),
                LawMr::EnergyTank(g) => (g.damping, "controller.energy_tank.damping"),
                LawMr::HybridForce(g) => (g.damping, "controller.hybrid.damping"),
                LawMr::ObserverForce(g) => (g.damping, "controller.observer.damping"),
                LawMr::PaperIntegral(_) | LawMr::Admittance(_) => (m_e * gains.kd_joint, "m_e controller.kd_joint"),
            };
            conditions.push(condition(
                "arm_damping_sampling",
                "sampling",
                "arm law's damping on the effector resolved by the control rate",
                "D T / m_e <= 1",
                (damping * t / m_e, "<=", 1.0),
                "",
            ));
            notes.push(format!(
                "the arm law's damping D = {damping} N s/m ({key}) on the effector's apparent mass m_e = {m_e:.4} kg \
                 along the wall normal: D T / m_e = {:.3}",
                damping * t / m_e
            ));
            if let LawMr::Admittance(g) = i.kind {
                conditions.push(condition(
                    "admittance_sampling",
                    "sampling",
                    "admittance's virtual dynamics resolved by the control rate",
                    "D_a T / M_a <= 1",
                    (g.damping * t / g.mass, "<=", 1.0),
                    "",
                ));
            }
            if let LawMr::ObserverForce(g) = i.kind {
                conditions.push(condition(
                    "observer_sampling",
                    "sampling",
                    "momentum observer resolved by the control rate",
                    "K_O T <= 1",
                    (g.bandwidth * t, "<=", 1.0),
                    "",
                ));
            }
        }
        Law::OpenLoop(_) => {}
    }
    if scn.reference.d_e.is_some() {
        use crate::multirotor::ReferenceSignalMr;
        let nu = aeroarm_core::interaction::WallFrame::new(
            nalgebra::Vector3::from(scn.contact.geometry.wall_normal),
            nalgebra::Vector3::zeros(),
        )
        .nu;
        let ik = aeroarm_core::multirotor::reach::ArmIk::new(nu);
        let (mut worst, mut at) = (0.0, 0.0);
        for k in 0..=REFERENCE_SAMPLES {
            let time = scn.duration * k as f64 / REFERENCE_SAMPLES as f64;
            let (start, target) = ik.target(&scn.params, &scn.reference.sample(time), 0.0);
            let e = ik.solve(&scn.params, &start, &target).residual.norm();
            if e > worst || e.is_nan() {
                (worst, at) = (e, time);
            }
        }
        conditions.push(condition(
            "reach_reachable",
            "reach",
            "the arm reaches the effector's set point",
            "max_t |p_e* - FK(IK(p_e*))| <= 0.001 m",
            (worst, "<=", REACH_TOLERANCE),
            "m",
        ));
        notes.push(format!(
            "reach: the effector's set point from reference.d_e is reached by the arm's inverse kinematics within \
             {worst:.3e} m at worst (t = {at:.3} s)"
        ));
    }
}

/// The largest distance \[m\] between the effector's set point and what the arm's inverse
/// kinematics reaches that `reach_reachable` allows (1 mm: the bench's gaps are cm).
pub const REACH_TOLERANCE: f64 = 1e-3;

impl FamilyReport {
    /// The human-readable report of scenario `name` read from `origin`, closing with the exit
    /// status the command gives (`exit_status`): the title (the planar report, the paper's, is
    /// untagged; the others name their family), the design numbers, the conditions' table, the
    /// family's lines below it, the verdict and its items, the notes.
    pub fn text(&self, name: &str, origin: &str, exit_status: u8) -> String {
        let mut o = String::new();
        let tag = if self.family == "planar" { String::new() } else { format!(" ({})", self.family) };
        let _ = writeln!(o, "aeroarm check{tag}: {name} ({origin})");
        for line in &self.inputs {
            let _ = writeln!(o, "  {line}");
        }
        o.push('\n');
        o.push_str(&table(&self.conditions));
        o.push('\n');
        for line in &self.details {
            let _ = writeln!(o, "  {line}");
        }
        if !self.details.is_empty() {
            o.push('\n');
        }
        let (head, items) = self.verdict_text.split_first().map_or(("", &[][..]), |(h, i)| (h.as_str(), i));
        let _ = writeln!(o, "verdict: {head}");
        for line in items {
            let _ = writeln!(o, "  - {line}");
        }
        for n in &self.notes {
            let _ = writeln!(o, "note: {n}");
        }
        let meaning = match self.verdict {
            Verdict::AllHold => "all hold",
            Verdict::Fails { .. } => "some condition fails",
            Verdict::NotApplicable { .. } => "not applicable",
        };
        let _ = writeln!(o, "exit status: {exit_status} ({meaning})");
        o
    }

    /// The machine-readable report: the keys every family has (`scenario`, `file`, `all_hold`,
    /// `outcome`, `exit_status`, `failed`, `conditions`, `notes`) and the family's own.
    pub fn json(&self, name: &str, origin: &str, exit_status: u8) -> Value {
        let failed: Vec<&str> = self.conditions.iter().filter(|c| !c.holds).map(|c| c.id).collect();
        let mut j = json!({
            "scenario": name,
            "file": origin,
            "all_hold": self.all_hold,
            "outcome": self.verdict,
            "exit_status": exit_status,
            "failed": failed,
            "conditions": self.conditions,
            "notes": self.notes,
        });
        if let Value::Object(map) = &mut j {
            map.extend(self.json.iter().map(|(k, v)| (k.clone(), v.clone())));
        }
        j
    }
}
