//! A planar scenario as the 3-D scenario that has it inside (`aeroarm convert PLANAR.toml
//! --to-3d`): the contract's map, planar `(x, y, theta, d_m, d_e)` = 3-D `(x, z, -pitch, d_m,
//! d_e)`, applied to every key, written as commented TOML with every key set.
//!
//! What maps how:
//! - `[plant]`: `model = "full-3d"`; the planar inertias on the body's roll and pitch axes
//!   (`J_xx = J_yy = J`) and a yaw inertia `J_zz = 2 J` (any value leaves the planar motion
//!   unchanged: it only acts out of the plane); link and effector inertias `[J, J, J]`; damping
//!   `[dx, dy, dtheta, dm, de]` -> `[dx, 0, dy, 0, dtheta, 0, dm, 0, de]`.
//! - `[actuators]`: the planar ranges, `flap` for both flaps, `f_l` the range of `f_e`, and the
//!   yaw torque `[-0.5, 0.5]` N m; lags and rate limits as written (`f_l` like `f_e`).
//! - `[initial]`: `q = [x, 0, y, 0, -theta, 0, d_m, 0, d_e]`, the same for `q_dot`.
//! - `[contact]`: the wall `x = x_bar(t)` is the plane through `[x_bar(t), 0, 0]` with normal
//!   `[-1, 0, 0]` (a moving wall's signal becomes the point's first component); the law,
//!   friction and unilaterality as written.
//! - `[controller]`: `paper`, `vtol-baseline` and `open-loop` (input `[T, F, 0, 0, f_m, 0, f_e]`),
//!   the same gains, yaw gains `kp_yaw = kd_yaw = 0.5`, `[controller.model]` mapped as `[plant]`.
//!   The six interaction laws convert with their tables ([`CONVERTIBLE_KINDS`]); the reduced
//!   model is refused.
//! - `[reference]`: `x`, `z = y*`, `y = 0`, `yaw = 0`, `d_m`, `d_l = 0`, `d_e`, `f_c`.
//! - `[sim]` as written; `[limits]` `ground_z = ground_y`, `max_tilt` (in the plane the tilt is
//!   |theta|), the strokes of d_m and d_e.
//! - `[sensors]`: noise and bias of `x, y, theta, d_m, d_e` and rates on `x, z, pitch, d_m, d_e`
//!   and rates (the bias of pitch and pitch_dot negated), same seed and delay; the force sensor
//!   as written. With [`super::realism`]'s draw order the converted scenario sees the planar
//!   noise exactly.
//! - `[disturbances]`: forces `[fx, fy]` -> `[fx, 0, fy]`, same seed.

use crate::scenario::{
    ContactSection, ControllerName, KappaSign, PerInput, PerState, Scenario, ScenarioError, ScenarioFile, SignalSpec,
};
use aeroarm_core::planar::plant::ModelKind;
use std::fmt::Write as _;

/// The planar controller kinds that have a 3-D law: every kind (the interaction laws run on the
/// 3-D plant over the wall's contact frame, `aeroarm_core::interaction::frame`).
pub const CONVERTIBLE_KINDS: [ControllerName; 9] = [
    ControllerName::Paper,
    ControllerName::VtolBaseline,
    ControllerName::OpenLoop,
    ControllerName::PaperIntegral,
    ControllerName::Impedance,
    ControllerName::EnergyTank,
    ControllerName::Admittance,
    ControllerName::HybridForce,
    ControllerName::ObserverForce,
];

/// The interaction law's table of a controller (`[controller.<name>]` and its keys as TOML),
/// `None` for the paper's laws: the same keys and values in 3-D (observer-force's `wall_x` is
/// the planar wall's x, the 3-D wall's offset along its inward normal `e_x`).
fn law_table(kind: &aeroarm_core::control::ControllerKind) -> Option<(&'static str, String)> {
    use aeroarm_core::control::ControllerKind as K;
    let body = |r: Result<String, toml::ser::Error>| r.expect("gains serialize");
    Some(match kind {
        K::PaperIntegral(g) => ("integral", body(toml::to_string(g))),
        K::Impedance(g) => ("impedance", body(toml::to_string(g))),
        K::EnergyTank(g) => ("energy_tank", body(toml::to_string(g))),
        K::Admittance(g) => ("admittance", body(toml::to_string(g))),
        K::HybridForce(g) => ("hybrid", body(toml::to_string(g))),
        K::ObserverForce(g) => ("observer", body(toml::to_string(g))),
        K::Paper | K::VtolBaseline | K::OpenLoop(_) => return None,
    })
}

/// The yaw inertia of a converted vehicle relative to its pitch inertia (`J_zz = 2 J`).
pub const YAW_INERTIA_RATIO: f64 = 2.0;

/// The yaw-torque range of a converted vehicle [N m] (the contract's example).
pub const YAW_TORQUE_RANGE: [f64; 2] = [-0.5, 0.5];

/// Why a planar scenario cannot be converted.
#[derive(Debug, thiserror::Error)]
pub enum ConvertError {
    /// The planar scenario itself does not load.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// It loads, but has no 3-D counterpart.
    #[error("{origin}: cannot convert to 3-D: {reason}")]
    Refused {
        /// The scenario's file (or other origin).
        origin: String,
        /// The key, its value and what converts.
        reason: String,
    },
}

/// The 3-D scenario text of the planar scenario `text` (`origin` names it in messages and in the
/// header comment; `default_name` when the file has no `name`).
pub fn planar_to_3d(text: &str, origin: &str, default_name: &str) -> Result<String, ConvertError> {
    if crate::scenario::Family::of_text(text).ok() == Some(crate::scenario::Family::Spatial) {
        return Err(ConvertError::Refused {
            origin: origin.into(),
            reason: format!("it is already a 3-D scenario (`[plant] model = \"{}\"`)", super::MODEL_3D),
        });
    }
    // validated first: a planar file that does not run does not convert either
    let scn = Scenario::parse(text, origin, default_name)?;
    let file: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Parse {
        path: origin.into(),
        message: crate::scenario::toml_error_message(text, &e),
    })?;
    let refuse = |reason: String| ConvertError::Refused { origin: origin.into(), reason };
    if scn.plant.model == ModelKind::Reduced {
        return Err(refuse(
            "plant.model = \"reduced\": the reduced model (Sec. II-C, eqs. 4-6) has no 3-D counterpart; only the \
             full model (\"full\") converts"
                .into(),
        ));
    }
    if !CONVERTIBLE_KINDS.contains(&scn.controller_kind) {
        let names: Vec<&str> = CONVERTIBLE_KINDS.iter().map(|k| k.as_str()).collect();
        return Err(refuse(format!(
            "controller.kind = \"{}\" has no 3-D law; the kinds that convert: {}",
            scn.controller_kind.as_str(),
            names.join(", ")
        )));
    }
    Ok(write_3d(text, origin, &scn, &file))
}

/// A number as TOML: shortest round-trip representation with a decimal point or exponent
/// (`1.0`, `1e-12`, `inf`), `-0` written as `0.0`.
fn num(x: f64) -> String {
    if x == 0.0 {
        "0.0".into()
    } else {
        format!("{x:?}")
    }
}

/// `-x` as TOML (a zero stays `0.0`).
fn neg(x: f64) -> String {
    num(-x)
}

fn arr(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(", "))
}

fn signal(s: &SignalSpec) -> String {
    match s {
        SignalSpec::Constant(v) => num(*v),
        SignalSpec::Knots(k) => {
            format!("[{}]", k.iter().map(|[t, v]| format!("[{}, {}]", num(*t), num(*v))).collect::<Vec<_>>().join(", "))
        }
        SignalSpec::Sine(s) => format!(
            "{{ offset = {}, amplitude = {}, frequency = {}, phase = {} }}",
            num(s.offset),
            num(s.amplitude),
            num(s.frequency),
            num(s.phase)
        ),
    }
}

/// `planar [x, y]` -> `3-D [x, 0, y]`.
fn xz(v: [f64; 2]) -> String {
    arr(&[v[0], 0.0, v[1]])
}

fn per_input(p: &PerInput) -> String {
    // f_l (the lateral stage) like f_e; the yaw torque (no planar counterpart) without dynamics
    let parts: Vec<String> = [("thrust", p.thrust), ("flap", p.flap), ("f_m", p.f_m), ("f_l", p.f_e), ("f_e", p.f_e)]
        .into_iter()
        .filter_map(|(k, v)| v.map(|x| format!("{k} = {}", num(x))))
        .collect();
    format!("{{ {} }}", parts.join(", "))
}

/// The 3-D coordinates of planar per-state values (noise: as is; bias: pitch negated).
fn per_state(p: &PerState<aeroarm_core::planar::State, 10>, negate_pitch: bool) -> [(&'static str, String); 18] {
    let a = p.to_array();
    let pitch = |x: f64| if negate_pitch { neg(x) } else { num(x) };
    [
        ("x", num(a[0])),
        ("y", num(0.0)),
        ("z", num(a[1])),
        ("roll", num(0.0)),
        ("pitch", pitch(a[2])),
        ("yaw", num(0.0)),
        ("d_m", num(a[3])),
        ("d_l", num(0.0)),
        ("d_e", num(a[4])),
        ("x_dot", num(a[5])),
        ("y_dot", num(0.0)),
        ("z_dot", num(a[6])),
        ("roll_dot", num(0.0)),
        ("pitch_dot", pitch(a[7])),
        ("yaw_dot", num(0.0)),
        ("d_m_dot", num(a[8])),
        ("d_l_dot", num(0.0)),
        ("d_e_dot", num(a[9])),
    ]
}

fn write_3d(text: &str, origin: &str, scn: &Scenario, file: &ScenarioFile) -> String {
    let mut o = String::new();
    let w = &mut o;
    let p = &scn.plant.params;
    let n = &scn.nominal;
    let inertia = |j: f64| arr(&[j, j, YAW_INERTIA_RATIO * j]);
    let iso = |j: f64| arr(&[j, j, j]);

    // header: where it comes from, the map, and the planar file's own description
    let _ = writeln!(w, "# {} in 3-D: written by `aeroarm convert {origin} --to-3d`.", scn.name);
    let _ = writeln!(w, "#");
    let _ = writeln!(w, "# The planar scenario inside the 3-D model (docs/scenario-contract-3d.md, \"The planar case");
    let _ = writeln!(w, "# inside\"): planar (x, y, theta, d_m, d_e) = 3-D (x, z, -pitch, d_m, d_e), F = F_x, and");
    let _ = writeln!(w, "# everything out of the x-z plane (y, roll, yaw, d_l, F_y, tau_z, f_l) stays exactly 0.");
    let _ = writeln!(w, "# Running it gives the planar trajectory under that map (crates/cli/tests/plane_inside.rs).");
    let description: Vec<&str> = text.lines().take_while(|l| l.trim_start().starts_with('#')).collect();
    if !description.is_empty() {
        let _ = writeln!(w, "#");
        let _ = writeln!(w, "# The planar scenario's description:");
        for l in description {
            let _ = writeln!(w, "#   {}", l.trim_start().trim_start_matches('#').trim_start());
        }
    }
    let _ = writeln!(w, "name = {}", toml::Value::String(format!("{}-3d", scn.name)));
    let _ = writeln!(w, "duration = {}", num(scn.duration));

    let _ = writeln!(w, "\n[plant]");
    let _ = writeln!(w, "model = \"{}\"", super::MODEL_3D);
    let _ = writeln!(w, "gravity = {}", num(p.gravity));
    let _ = writeln!(w, "uav_mass = {}", num(p.uav_mass));
    let _ = writeln!(
        w,
        "uav_inertia = {}   # body diag(Jxx, Jyy, Jzz): the planar J on roll and pitch, Jzz = {YAW_INERTIA_RATIO} J (acts out of the plane only)",
        inertia(p.uav_inertia)
    );
    let _ = writeln!(w, "link_mass = {}", num(p.link_mass));
    let _ = writeln!(w, "link_inertia = {}", iso(p.link_inertia));
    let _ = writeln!(w, "effector_mass = {}", num(p.effector_mass));
    let _ = writeln!(w, "effector_inertia = {}", iso(p.effector_inertia));
    let _ = writeln!(w, "r = {}", num(p.r));
    let _ = writeln!(w, "h = {}", num(p.h));
    let _ = writeln!(w, "c = {}", num(p.c));
    let d = p.damping;
    let _ = writeln!(
        w,
        "damping = {}   # [D_x, D_y, D_z, D_roll, D_pitch, D_yaw, D_m, D_l, D_e] from the planar [dx, dy, dtheta, dm, de]",
        arr(&[d[0], 0.0, d[1], 0.0, d[2], 0.0, d[3], 0.0, d[4]])
    );
    // the joint stops as written (d_l, which stays 0, gets none)
    let stops = &file.plant.extra.stops;
    if stops.joint_stops || stops.stroke.iter().any(Option::is_some) {
        let _ = writeln!(w, "joint_stops = {}", stops.joint_stops);
        let _ = writeln!(w, "stop_stiffness = {}", num(stops.stop_stiffness));
        let _ = writeln!(w, "stop_damping = {}", num(stops.stop_damping));
        for (name, r) in ["d_m", "d_e"].iter().zip(stops.stroke) {
            if let Some(r) = r {
                let _ = writeln!(w, "stroke_{name} = {}", arr(&r));
            }
        }
    }

    let l = &scn.controller.limits;
    let _ = writeln!(w, "\n[actuators]                # every commanded input is clamped to its range");
    let _ = writeln!(w, "thrust = {}", arr(&[l.thrust.lo, l.thrust.hi]));
    let _ = writeln!(w, "flap = {}   # F_x and F_y each", arr(&[l.flap.lo, l.flap.hi]));
    let _ = writeln!(w, "yaw_torque = {}   # N m (no planar counterpart)", arr(&YAW_TORQUE_RANGE));
    let _ = writeln!(w, "f_m = {}", arr(&[l.f_m.lo, l.f_m.hi]));
    let _ = writeln!(w, "f_l = {}   # the lateral stage, ranged like f_e", arr(&[l.f_e.lo, l.f_e.hi]));
    let _ = writeln!(w, "f_e = {}", arr(&[l.f_e.lo, l.f_e.hi]));
    let dynamics = &file.actuators.extra;
    match &dynamics.time_constant {
        Some(t) => {
            let _ = writeln!(w, "time_constant = {}   # s, first-order lag", per_input(t));
        }
        None => {
            let _ = writeln!(w, "# time_constant = {{ thrust = 0.0, ... }}   (none: no lag)");
        }
    }
    match &dynamics.rate_limit {
        Some(r) => {
            let _ = writeln!(w, "rate_limit = {}   # N/s", per_input(r));
        }
        None => {
            let _ = writeln!(w, "# rate_limit = {{ thrust = inf, ... }}   (none: no rate limit)");
        }
    }

    let (q, qd) = (&file.initial.q, &file.initial.q_dot);
    let map_q = |q: &[f64; 5]| {
        format!("[{}, 0.0, {}, 0.0, {}, 0.0, {}, 0.0, {}]", num(q[0]), num(q[1]), neg(q[2]), num(q[3]), num(q[4]))
    };
    let _ = writeln!(w, "\n[initial]");
    let _ = writeln!(w, "q = {}   # x y z roll pitch yaw d_m d_l d_e (pitch = -theta)", map_q(q));
    let _ = writeln!(w, "q_dot = {}   # their time derivatives", map_q(qd));

    let c: &ContactSection = &file.contact;
    let _ = writeln!(w, "\n[contact]");
    let _ = writeln!(w, "model = \"{}\"", c.model.as_str());
    let _ = writeln!(
        w,
        "wall_point = [{}, 0.0, 0.0]   # the planar wall x = x_bar{}",
        signal(&c.geometry.wall_x),
        if matches!(c.geometry.wall_x, SignalSpec::Constant(_)) { "" } else { "(t): a plane translating along x" }
    );
    let _ = writeln!(w, "wall_normal = [-1.0, 0.0, 0.0]   # into the free side (towards the vehicle)");
    let _ = writeln!(w, "stiffness = {}", num(c.stiffness));
    let _ = writeln!(w, "damping = {}", num(c.damping));
    let _ = writeln!(w, "exponent = {}", num(c.exponent));
    let _ = writeln!(w, "unilateral = {}", c.unilateral);
    let _ = writeln!(w, "friction_viscous = {}", num(c.friction_viscous));
    let _ = writeln!(w, "friction_coulomb = {}", num(c.friction_coulomb));
    let _ = writeln!(w, "friction_velocity = {}", num(c.friction_velocity));

    let k = &scn.gains;
    let u = file.controller.extra.input;
    let _ = writeln!(w, "\n[controller]");
    let _ = writeln!(w, "kind = \"{}\"", scn.controller_kind.as_str());
    let _ = writeln!(w, "rate = {}", num(scn.rate));
    for (key, v) in [
        ("k1", k.k1),
        ("k2", k.k2),
        ("lambda1", k.lambda1),
        ("lambda2", k.lambda2),
        ("epsilon", k.epsilon),
        ("epsilon_m", k.epsilon_m),
        ("kp", k.kp),
        ("kd", k.kd),
    ] {
        let _ = writeln!(w, "{key} = {}", num(v));
    }
    let [kp_yaw, kd_yaw] = super::scenario::defaults3::YAW_GAINS;
    let _ = writeln!(w, "kp_yaw = {}   # yaw (no planar counterpart)", num(kp_yaw));
    let _ = writeln!(w, "kd_yaw = {}", num(kd_yaw));
    let _ = writeln!(
        w,
        "kappa_m_sign = \"{}\"",
        match k.kappa_m_sign {
            KappaSign::Stabilizing => "stabilizing",
            KappaSign::Printed => "printed",
        }
    );
    let _ = writeln!(
        w,
        "input = {}   # open-loop only: T F_x F_y tau_z f_m f_l f_e",
        arr(&[u[0], u[1], 0.0, 0.0, u[2], 0.0, u[3]])
    );
    let _ = writeln!(w, "\n[controller.model]          # the parameters the controller believes");
    let _ = writeln!(w, "uav_mass = {}", num(n.uav_mass));
    let _ = writeln!(w, "uav_inertia = {}", inertia(n.uav_inertia));
    let _ = writeln!(w, "link_mass = {}", num(n.link_mass));
    let _ = writeln!(w, "link_inertia = {}", iso(n.link_inertia));
    let _ = writeln!(w, "effector_mass = {}", num(n.effector_mass));
    let _ = writeln!(w, "effector_inertia = {}", iso(n.effector_inertia));
    let _ = writeln!(w, "r = {}", num(n.r));
    let _ = writeln!(w, "h = {}", num(n.h));
    let _ = writeln!(w, "c = {}", num(n.c));
    if let Some((table, body)) = law_table(&scn.controller.kind) {
        let _ = write!(w, "\n[controller.{table}]          # the planar table, the same keys\n{body}");
    }

    let r = &scn.reference;
    let _ = writeln!(w, "\n[reference]");
    let _ = writeln!(w, "x = {}", signal(&r.x));
    let _ = writeln!(w, "y = 0.0");
    let _ = writeln!(w, "z = {}   # the planar y*", signal(&r.y));
    let _ = writeln!(w, "yaw = 0.0");
    let _ = writeln!(w, "d_m = {}", signal(&r.d_m));
    let _ = writeln!(w, "d_l = 0.0");
    let _ = writeln!(w, "d_e = {}", signal(&r.d_e));
    let _ = writeln!(w, "f_c = {}", signal(&r.f_c));

    let s = &file.sim;
    let _ = writeln!(w, "\n[sim]");
    let _ = writeln!(w, "integrator = \"{}\"", s.integrator.as_str());
    let _ = writeln!(w, "step = {}", num(s.step));
    let _ = writeln!(w, "output_rate = {}", num(s.output_rate));
    let _ = writeln!(w, "rtol = {}   # dp5 only", num(s.rtol));
    let _ = writeln!(w, "atol = {}   # dp5 only", num(s.atol));
    match s.max_step {
        Some(m) => {
            let _ = writeln!(w, "max_step = {}", num(m));
        }
        None => {
            let _ = writeln!(w, "# max_step = (dp5 only; default one control period)");
        }
    }

    let lim = &file.limits;
    let _ = writeln!(w, "\n[limits]                   # the envelope: a run that leaves it stops");
    let opt = |w: &mut String, key: &str, v: Option<String>, note: &str| {
        let _ = match v {
            Some(v) => writeln!(w, "{key} = {v}{note}"),
            None => writeln!(w, "# {key} = (unset: not checked)"),
        };
    };
    opt(w, "ground_z", lim.ground_y.map(num), "   # the planar ground_y");
    opt(w, "max_tilt", lim.max_tilt.map(num), "   # the angle between z_b and z (in the plane |theta|)");
    opt(w, "d_m", lim.d_m.map(|r| arr(&r)), "");
    let _ = writeln!(w, "# d_l = (unset: not checked)");
    opt(w, "d_e", lim.d_e.map(|r| arr(&r)), "");

    let se = &file.sensors;
    let _ = writeln!(
        w,
        "\n[sensors]                  # the planar noise on x, z, pitch, d_m, d_e and rates (pitch bias negated)"
    );
    let _ = writeln!(w, "seed = {}", se.seed);
    let _ = writeln!(w, "delay = {}", se.delay);
    for (table, per, negate) in [("noise", &se.noise, false), ("bias", &se.bias, true)] {
        let _ = writeln!(w, "\n[sensors.{table}]");
        for (name, v) in per_state(per, negate) {
            let _ = writeln!(w, "{name} = {v}");
        }
    }
    let f = &se.force;
    let _ = writeln!(w, "\n[sensors.force]");
    let _ = writeln!(w, "noise = {}", num(f.noise));
    let _ = writeln!(w, "bias = {}", num(f.bias));
    let _ = writeln!(w, "bandwidth = {}", num(f.bandwidth));

    let di = &file.disturbances;
    let g = &di.gust;
    let _ = writeln!(w, "\n[disturbances]             # planar [fx, fy] -> 3-D [fx, 0, fy]");
    let _ = writeln!(w, "seed = {}", di.seed);
    let _ = writeln!(w, "wind = {}", xz(di.wind));
    let _ = writeln!(w, "\n[disturbances.gust]");
    let _ = writeln!(w, "model = \"{}\"", gust_name(g.model));
    let _ = writeln!(w, "intensity = {}", xz(g.intensity));
    let _ = writeln!(w, "correlation_time = {}", num(g.correlation_time));
    let _ = writeln!(w, "amplitude = {}", xz(g.amplitude));
    let _ = writeln!(w, "start = {}", num(g.start));
    let _ = writeln!(w, "length = {}", num(g.length));
    match &di.effector_pulse {
        Some(pl) => {
            let _ = writeln!(w, "\n[disturbances.effector_pulse]");
            let _ = writeln!(w, "force = {}", xz(pl.force));
            let _ = writeln!(w, "start = {}", num(pl.start));
            let _ = writeln!(w, "length = {}", num(pl.length));
        }
        None => {
            let _ = writeln!(w, "# [disturbances.effector_pulse]   (none)");
        }
    }
    let _ = writeln!(w, "\n[output]");
    let _ = writeln!(w, "mcap = {}   # also write trajectory.mcap (docs/ros2.md)", file.output.mcap);
    o
}

fn gust_name(g: crate::scenario::GustName) -> &'static str {
    use crate::scenario::GustName;
    match g {
        GustName::None => "none",
        GustName::Dryden => "dryden",
        GustName::OneMinusCosine => "one-minus-cosine",
    }
}
