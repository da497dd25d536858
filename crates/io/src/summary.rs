//! `summary.json`: the [`Summary`] of a run, written and read back through serde. Fields are
//! declared in alphabetical order, which is the order the file has always had its keys in.
//! Non-finite numbers are written as `null` (serde_json's rule) and read back as NaN.

use crate::Error;
use aeroarm_core::control::ControllerKind;
use aeroarm_sim::engine::RunFamily;
use aeroarm_sim::runner::{CommonMetrics, RunReport, StopKind};
use aeroarm_sim::scenario::Scenario;
use aeroarm_sim::scenario::SimConfig;
use serde::{Deserialize, Deserializer, Serialize};
use std::path::Path;

pub use crate::summary3::{monitor_events3, VC_BELOW_ARM_HANDLING};
pub(crate) use crate::summary_parts::num;
pub use crate::summary_parts::{FinalState3, Joints3, PerInput3, Spatial3};

/// What the common part of a summary takes from the scenario ([`Summary::common`]).
pub struct RunFacts<'a> {
    /// The scenario's name.
    pub name: &'a str,
    /// Its duration \[s\].
    pub duration: f64,
    /// Its timing.
    pub sim: &'a SimConfig,
    /// Whether the law is closed-loop (Prop. 1's `prop1_bound_held` is `null` for open loop).
    pub closed_loop: bool,
    /// The scenario's warnings.
    pub warnings: &'a [String],
    /// The always-on monitor's events.
    pub monitor_events: Vec<MonitorEvent>,
}

/// How a run ended (`summary.json`'s `status`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Reached `duration`.
    #[default]
    Ok,
    /// The state became non-finite, the DP5 step collapsed, or contact chattered.
    Diverged,
    /// The UAV went below `limits.ground_y`.
    Crashed,
    /// The state left the configured envelope.
    Limit,
    /// `aeroarm serve`: the external controller's command did not come in time (or its node
    /// went away); the rows up to the last command received are in `trajectory.csv.partial`.
    Timeout,
    /// The lockstep peer went away (`aeroarm px4`).
    Disconnected,
}

impl Status {
    /// The word written to summary.json.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Diverged => "diverged",
            Status::Crashed => "crashed",
            Status::Limit => "limit",
            Status::Timeout => "timeout",
            Status::Disconnected => "disconnected",
        }
    }
}

impl From<Option<StopKind>> for Status {
    fn from(k: Option<StopKind>) -> Self {
        match k {
            None => Status::Ok,
            Some(StopKind::Diverged) => Status::Diverged,
            Some(StopKind::Crashed) => Status::Crashed,
            Some(StopKind::Limit) => Status::Limit,
            Some(StopKind::Disconnected) => Status::Disconnected,
        }
    }
}

/// A planar-only number: present (`null`, a non-finite number as written, reads back as NaN)
/// in a planar summary, absent in another family's.
pub(crate) fn planar_num<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    Ok(Some(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN)))
}

/// One value per input `u = [T, F, f_m, f_e]`, keyed as in summary.json.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PerInput<T> {
    /// Flap force F.
    #[serde(rename = "F")]
    pub flap: T,
    /// Propeller thrust T.
    #[serde(rename = "T")]
    pub thrust: T,
    /// Arm joint force f_e.
    pub f_e: T,
    /// Arm joint force f_m.
    pub f_m: T,
}

impl<T: Copy> PerInput<T> {
    /// From `[T, F, f_m, f_e]`.
    pub fn from_array(v: [T; 4]) -> Self {
        Self { thrust: v[0], flap: v[1], f_m: v[2], f_e: v[3] }
    }
    /// As `[T, F, f_m, f_e]`.
    pub fn to_array(self) -> [T; 4] {
        [self.thrust, self.flap, self.f_m, self.f_e]
    }
}

/// The final state `[q, q_dot]` by name.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct FinalState {
    #[serde(deserialize_with = "num")]
    pub d_e: f64,
    #[serde(deserialize_with = "num")]
    pub d_e_dot: f64,
    #[serde(deserialize_with = "num")]
    pub d_m: f64,
    #[serde(deserialize_with = "num")]
    pub d_m_dot: f64,
    #[serde(deserialize_with = "num")]
    pub theta: f64,
    #[serde(deserialize_with = "num")]
    pub theta_dot: f64,
    #[serde(deserialize_with = "num")]
    pub x: f64,
    #[serde(deserialize_with = "num")]
    pub x_dot: f64,
    #[serde(deserialize_with = "num")]
    pub y: f64,
    #[serde(deserialize_with = "num")]
    pub y_dot: f64,
}

impl FinalState {
    /// From `[x, y, theta, d_m, d_e, x_dot, y_dot, theta_dot, d_m_dot, d_e_dot]`.
    pub fn from_state(s: &aeroarm_core::planar::State) -> Self {
        Self {
            x: s[0],
            y: s[1],
            theta: s[2],
            d_m: s[3],
            d_e: s[4],
            x_dot: s[5],
            y_dot: s[6],
            theta_dot: s[7],
            d_m_dot: s[8],
            d_e_dot: s[9],
        }
    }
}

/// What a viewer needs to draw the scene to scale: the arm base offsets r, h and the flap lever
/// arm c \[m\] (Sec. II-A), and the wall position x-bar \[m\] (`null` without a wall); for a
/// 3-D run the wall plane (`wall_point`, `wall_normal`, `wall_moving`) instead of `wall_x`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    /// Flap lever arm c \[m\].
    #[serde(deserialize_with = "num")]
    pub c: f64,
    /// Arm base offset h \[m\].
    #[serde(deserialize_with = "num")]
    pub h: f64,
    /// Arm base offset r \[m\].
    #[serde(deserialize_with = "num")]
    pub r: f64,
    /// 3-D runs only (absent for a planar run): whether the wall plane translates (the
    /// `wall_point_*` columns then have it at every row).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_moving: Option<bool>,
    /// 3-D runs only: the wall plane's unit normal into the free side; absent without a wall.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_normal: Option<[f64; 3]>,
    /// 3-D runs only: the wall plane's point at t = 0 \[m\]; absent without a wall.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_point: Option<[f64; 3]>,
    /// Wall position \[m\], `None` without a wall (and in 3-D, where the wall is a plane).
    pub wall_x: Option<f64>,
}

/// An early stop: when and why.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StopInfo {
    /// A sentence naming the quantity, its value and the limit.
    pub reason: String,
    /// Simulated time of the stop \[s\].
    #[serde(deserialize_with = "num")]
    pub t: f64,
}

/// Something the runner always monitors, with or without `[limits]`: the UAV below the ground
/// plane y = 0 (`below_ground`) or upside down, |theta| > pi/2 (`flipped`). `summary.json`'s
/// `monitor_events`; when the run went on past it (no envelope stopped it there), `warnings`
/// carries its `message` too.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MonitorEvent {
    /// `below_ground` or `flipped`.
    pub kind: String,
    /// A sentence naming what happened, when, and what followed.
    pub message: String,
    /// Whether the run went on past it (false: `[limits]` stopped the run there).
    pub ran_on: bool,
    /// The first control sample at which it held \[s\].
    #[serde(deserialize_with = "num")]
    pub t: f64,
    /// y \[m\] (`below_ground`) or theta \[rad\] (`flipped`) at that sample.
    #[serde(deserialize_with = "num")]
    pub value: f64,
}

impl MonitorEvent {
    /// The events of a run, from its monitor.
    pub fn of(rep: &RunReport) -> Vec<Self> {
        let m = &rep.metrics;
        let ran_on = |t: f64| rep.stop.as_ref().is_none_or(|s| s.t > t);
        let mut v = Vec::new();
        if let (Some(t), Some(y)) = (m.ground_crossed_t, m.ground_crossed_y) {
            let message = if ran_on(t) {
                format!(
                    "the UAV went below the ground (y = {y:.4} m < 0) at t = {t:.3} s and the run went on \
                     (set [limits] ground_y = 0.0 to stop there); y = {:.3} m at t = {:.3} s",
                    rep.final_state[1], rep.t_end
                )
            } else {
                format!("the UAV went below the ground (y = {y:.4} m < 0) at t = {t:.3} s; the run stopped there")
            };
            v.push(Self { kind: "below_ground".into(), message, ran_on: ran_on(t), t, value: y });
        }
        if let (Some(t), Some(th)) = (m.flipped_t, m.flipped_theta) {
            let message = if ran_on(t) {
                format!(
                    "the UAV flipped (|theta| = {:.4} rad > pi/2) at t = {t:.3} s and the run went on \
                     (set [limits] max_tilt = 1.0 to stop there); max |theta| {:.3} rad",
                    th.abs(),
                    m.max_abs_theta
                )
            } else {
                format!("the UAV flipped (|theta| = {:.4} rad > pi/2) at t = {t:.3} s; the run stopped there", th.abs())
            };
            v.push(Self { kind: "flipped".into(), message, ran_on: ran_on(t), t, value: th });
        }
        v.sort_by(|a, b| a.t.total_cmp(&b.t));
        v
    }

    /// A few words for a figure title: `below ground at t = 33.95 s`.
    pub fn short(&self) -> String {
        let what = match self.kind.as_str() {
            "below_ground" => "below ground",
            "flipped" => "flipped",
            k => k,
        };
        format!("{what} at t = {:.2} s", self.t)
    }
}

/// The interaction metrics of a run (docs/benchmark.md), from the runner's monitor at every
/// control sample and the located contact switches (fields in file order: alphabetical).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Interaction {
    /// `∫ |f_e d_e_dot| + |f_m d_m_dot| dt`, the arm actuators' mechanical energy \[J\].
    pub arm_energy: f64,
    /// Contact releases (losses of contact).
    pub contact_releases: u64,
    /// First contact onset \[s\]; null without contact.
    pub first_contact_t: Option<f64>,
    /// RMS of `|f_c - f_c*|` over the control samples in contact \[N\]; null without contact.
    pub force_rmse: Option<f64>,
    /// Largest f_c within 0.5 s of a contact onset \[N\].
    pub peak_impact_force: f64,
    /// From the first onset to the start of the final stretch of steady contact \[s\]; null
    /// when the run does not end in steady contact.
    pub time_to_steady_contact: Option<f64>,
}

/// The UAV position error over one phase of a run (free flight or contact), from the runner's
/// monitor at every control sample; the max and RMS are null when the phase has no sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Phase {
    /// max |[x - x*, y - y*]| \[m\].
    pub max_position_error: Option<f64>,
    /// RMS of |[x - x*, y - y*]| \[m\].
    pub rms_position_error: Option<f64>,
    /// Control samples in the phase.
    pub samples: u64,
}

impl Phase {
    /// From the monitor's accumulator.
    pub fn of(p: &aeroarm_sim::runner::PhaseError) -> Self {
        Self { max_position_error: (p.samples > 0).then_some(p.max), rms_position_error: p.rms(), samples: p.samples }
    }
}

/// How eq. (16) treats `|v_c| < |f_e|` (written into summary.json next to the counts).
pub const VC_BELOW_FE_HANDLING: &str = "root clipped at zero: s = sqrt(max(|v_c|^2 - f_e^2, 0)) = 0, T_c = f_m, \
theta_c = arg(v_c) - sign(f_e) pi/2; the force R(theta_c)[-f_e, T_c - f_m] then points along v_c with magnitude \
|f_e|, too large by |f_e| - |v_c| (max in vc_below_fe_max_excess)";

/// `summary.json` of a run (docs/hardening.md, docs/scenario.md). Every key but `status` may be
/// missing when reading (a summary of an older aeroarm): it then takes its default (`None` for
/// `actuators` and `geometry`, NaN-free zeros otherwise).
///
/// One summary for every family: a common part (status, timing, the integrator's counts, the
/// contact and interaction metrics, position errors, arm forces, Prop. 1) and a family part.
/// The planar family's part is `actuators`, `final_state`, `max_abs_theta`, the four-input
/// `saturation_*` and `wall_x` at the top level (where a planar summary has always had them;
/// `Some` in a planar summary, absent from another family's); the 3-D part is `spatial`
/// ([`Spatial3`], absent from a planar summary).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct Summary {
    /// Actuator ranges `[lo, hi]` \[N\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuators: Option<PerInput<[f64; 2]>>,
    #[serde(default)]
    pub assumption_15_first_t: Option<f64>,
    #[serde(default)]
    pub assumption_15_violations: u64,
    /// `none`, `kelvin-voigt`, `hunt-crossley`.
    #[serde(default)]
    pub contact_model: String,
    #[serde(default)]
    pub contact_onsets: u64,
    #[serde(default)]
    pub contact_switches: u64,
    #[serde(default)]
    pub control_samples: u64,
    /// `paper`, `vtol-baseline`, `open-loop`.
    #[serde(default)]
    pub controller: String,
    #[serde(default)]
    pub derivative_evaluations: u64,
    #[serde(default, deserialize_with = "num")]
    pub duration: f64,
    #[serde(default)]
    pub final_in_contact: bool,
    /// |[x - x*, y - y*]| at the last control sample \[m\].
    #[serde(default)]
    pub final_position_error: f64,
    /// The planar final state (planar family part).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_state: Option<FinalState>,
    /// Position error over the control samples out of contact.
    #[serde(default)]
    pub free_flight: Phase,
    #[serde(default)]
    pub geometry: Option<Geometry>,
    /// `rk4`, `dp5`.
    /// Position error over the control samples in contact.
    #[serde(default)]
    pub in_contact: Phase,
    #[serde(default)]
    pub integrator: String,
    #[serde(default)]
    pub integrator_steps: u64,
    /// Contact quality and effort: force error, impact, steady contact, arm energy.
    #[serde(default)]
    pub interaction: Interaction,
    #[serde(default)]
    pub kappa_m_sign: String,
    #[serde(default, deserialize_with = "num")]
    pub max_abs_f_e: f64,
    #[serde(default, deserialize_with = "num")]
    pub max_abs_f_m: f64,
    /// max |theta| \[rad\] (planar family part).
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "planar_num")]
    pub max_abs_theta: Option<f64>,
    #[serde(default, deserialize_with = "num")]
    pub max_arm_force: f64,
    #[serde(default, deserialize_with = "num")]
    pub max_arm_force_commanded: f64,
    #[serde(default, deserialize_with = "num")]
    pub max_f_c: f64,
    #[serde(default, deserialize_with = "num")]
    pub max_position_error: f64,
    /// `full`, `reduced`.
    #[serde(default)]
    pub model: String,
    /// What the runner's always-on monitor saw (the ground, a flip), stopped or not.
    #[serde(default)]
    pub monitor_events: Vec<MonitorEvent>,
    /// A multirotor run's own numbers (`model = "multirotor"`; absent for the other families,
    /// whose files are unchanged; `Summary::new_mr`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub multirotor: Option<crate::summary_parts::MultirotorPart>,
    /// Whether Prop. 1's bound held (`None` for open loop and for laws the bound does not apply
    /// to: `prop1_force_bound` is then `null` too).
    #[serde(default)]
    pub prop1_bound_held: Option<bool>,
    #[serde(default, deserialize_with = "num")]
    pub prop1_force_bound: f64,
    #[serde(default, deserialize_with = "num")]
    pub prop1_ratio: f64,
    #[serde(default, deserialize_with = "num")]
    pub prop1_ratio_commanded: f64,
    #[serde(default, deserialize_with = "num")]
    pub real_time_factor: f64,
    #[serde(default)]
    pub rejected_steps: u64,
    #[serde(default)]
    pub rows: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub saturation_first_t: Option<PerInput<Option<f64>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub saturation_fraction: Option<PerInput<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub saturation_seconds: Option<PerInput<f64>>,
    #[serde(default)]
    pub scenario: String,
    /// A 3-D run's own numbers (`model = "full-3d"`; absent for a planar run, whose file is
    /// unchanged): the seven inputs, the plane, the 3-D state and metrics ([`Summary::new3`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spatial: Option<Spatial3>,
    /// `aeroarm serve`'s numbers (mode, commands, late and malformed ones, jitter; absent for
    /// `aeroarm run`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub serve: Option<crate::ros2::dds::ServePart>,
    pub status: Status,
    #[serde(default)]
    pub steps: u64,
    #[serde(default, deserialize_with = "num")]
    pub steps_per_s: f64,
    #[serde(default)]
    pub stop: Option<StopInfo>,
    #[serde(default, deserialize_with = "num")]
    pub t_end: f64,
    #[serde(default, deserialize_with = "num")]
    pub time_in_contact: f64,
    #[serde(default)]
    pub vc_below_fe_first_t: Option<f64>,
    #[serde(default)]
    pub vc_below_fe_handling: String,
    #[serde(default, deserialize_with = "num")]
    pub vc_below_fe_max_excess: f64,
    #[serde(default)]
    pub vc_below_fe_samples: u64,
    #[serde(default, deserialize_with = "num")]
    pub wall_clock_s: f64,
    /// The scenario's `contact.wall_x` (also without a wall; see `geometry.wall_x`); for a moving
    /// wall its position at t = 0 (the `wall_x` column has it at every row).
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "planar_num")]
    pub wall_x: Option<f64>,
    #[serde(default)]
    pub warnings: Vec<String>,
}

impl Summary {
    /// The summary of a run of `scn` that took `wall_time` seconds.
    pub fn new(scn: &Scenario, rep: &RunReport, wall_time: f64) -> Self {
        let m = &rep.metrics;
        let p = &scn.plant.params;
        let run = RunFacts {
            name: &scn.name,
            duration: scn.duration,
            sim: &scn.sim,
            closed_loop: !matches!(scn.controller.kind, ControllerKind::OpenLoop(_)),
            warnings: &scn.warnings,
            monitor_events: MonitorEvent::of(rep),
        };
        Summary {
            actuators: Some(PerInput {
                thrust: scn.controller.limits.thrust.into(),
                flap: scn.controller.limits.flap.into(),
                f_m: scn.controller.limits.f_m.into(),
                f_e: scn.controller.limits.f_e.into(),
            }),
            contact_model: scn.contact.model.as_str().into(),
            controller: scn.controller_kind.as_str().into(),
            final_state: Some(FinalState::from_state(&rep.final_state)),
            geometry: Some(Geometry {
                r: p.r,
                h: p.h,
                c: p.c,
                wall_moving: None,
                wall_normal: None,
                wall_point: None,
                wall_x: scn.contact.wall_x(),
            }),
            kappa_m_sign: scn.gains.kappa_m_sign.as_str().into(),
            max_abs_f_e: m.max_abs_f_e,
            max_abs_f_m: m.max_abs_f_m,
            max_abs_theta: Some(m.max_abs_theta),
            model: scn.plant.model.as_str().into(),
            saturation_first_t: Some(PerInput::from_array(m.saturation_first_t)),
            saturation_fraction: Some(PerInput::from_array(m.saturation_fraction)),
            saturation_seconds: Some(PerInput::from_array(m.saturation_seconds)),
            vc_below_fe_first_t: m.vc_below_fe_first_t,
            vc_below_fe_handling: VC_BELOW_FE_HANDLING.into(),
            vc_below_fe_max_excess: m.vc_below_fe_max_excess,
            vc_below_fe_samples: m.vc_below_fe_samples,
            wall_x: Some(scn.contact.wall_x_at(0.0)),
            ..Summary::common(rep, &m.common, run, wall_time)
        }
    }

    /// The common part of every family's summary (the family's constructor sets the rest):
    /// status and stop, timing, the integrator's counts, contact, the interaction metrics, the
    /// position errors, the arm forces and Prop. 1's numbers from the run's [`CommonMetrics`],
    /// and the warnings with the monitor's events that ran on. A family outside the crates
    /// writes its summary.json with it (`examples/toy_family.rs`).
    pub fn common<F: RunFamily, const M: usize>(
        rep: &RunReport<F>,
        m: &CommonMetrics<M>,
        run: RunFacts<'_>,
        wall_time: f64,
    ) -> Self {
        let steps = run.sim.steps;
        let per_time = |x: f64| if wall_time > 0.0 { x / wall_time } else { f64::INFINITY };
        let mut warnings = run.warnings.to_vec();
        warnings.extend(run.monitor_events.iter().filter(|e| e.ran_on).map(|e| e.message.clone()));
        Summary {
            assumption_15_first_t: m.assumption_15_first_t,
            assumption_15_violations: m.assumption_15_violations,
            contact_onsets: m.contact_onsets,
            contact_switches: rep.stats.switches,
            control_samples: rep.samples,
            derivative_evaluations: rep.stats.evaluations,
            duration: run.duration,
            final_in_contact: rep.final_in_contact,
            final_position_error: m.final_position_error,
            free_flight: Phase::of(&m.free_flight),
            in_contact: Phase::of(&m.in_contact),
            interaction: Interaction {
                contact_releases: m.contact_releases,
                first_contact_t: m.first_contact_t,
                force_rmse: m.force_error.rms(),
                peak_impact_force: m.peak_impact_force,
                time_to_steady_contact: m.time_to_steady_contact(),
                arm_energy: m.arm_energy,
            },
            integrator: run.sim.integrator.as_str().into(),
            integrator_steps: rep.stats.steps,
            max_arm_force: m.max_arm_force,
            max_arm_force_commanded: m.max_arm_force_commanded,
            max_f_c: m.max_f_c,
            max_position_error: m.max_position_error,
            monitor_events: run.monitor_events,
            prop1_bound_held: (run.closed_loop && m.prop1_applies()).then(|| m.prop1_bound_held()),
            prop1_force_bound: m.prop1_force_bound,
            prop1_ratio: m.prop1_ratio(),
            prop1_ratio_commanded: m.prop1_ratio_commanded(),
            real_time_factor: per_time(run.duration),
            rejected_steps: rep.stats.rejected,
            rows: rep.rows,
            scenario: run.name.to_string(),
            status: rep.stop.as_ref().map(|s| s.kind).into(),
            steps,
            steps_per_s: per_time(steps as f64),
            stop: rep.stop.as_ref().map(|s| StopInfo { reason: s.reason.clone(), t: s.t }),
            t_end: rep.t_end,
            time_in_contact: m.time_in_contact,
            wall_clock_s: wall_time,
            warnings,
            ..Summary::default()
        }
    }

    /// Parse summary.json text; `origin` names the source in error messages.
    pub fn parse(text: &str, origin: &str) -> Result<Self, Error> {
        serde_json::from_str(text).map_err(|e| Error::Data {
            origin: origin.to_string(),
            message: format!("not the summary.json of a finished run: {e}"),
        })
    }

    /// Read `path`.
    pub fn read(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// The file's text: pretty JSON and a final newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a summary always serializes");
        s.push('\n');
        s
    }

    /// Write `dir/summary.json` atomically (`summary.json.partial`, fsync, rename).
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        crate::write_atomic(&dir.join("summary.json"), self.to_json().as_bytes())
    }
}
