//! 3-D scenario loading (`[plant] model = "full-3d"`): every key lands in the right place; unknown
//! keys, wrong lengths and bad values are errors naming the key, the value, the allowed range and
//! the line and column; the planar loader points a 3-D file to the 3-D one and back; a converted
//! planar scenario loads as the planar one mapped.

#[macro_use]
mod keys;

use aeroarm_core::contact::ContactLaw;
use aeroarm_core::spatial::{q_of, Input3};
use aeroarm_sim::scenario::{IntegratorConfig, Scenario, ScenarioError, SignalSpec};
use aeroarm_sim::spatial::scenario::{Controller3Name, PlanePath};
use aeroarm_sim::spatial::{ReferenceSignal3, Scenario3};

/// Every 3-D key, each with a distinctive value.
const ALL_KEYS: &str = concat!(
    r#"
duration = 12.5
name = "all-keys-3d"
[plant]
model = "full-3d"
gravity = 9.7
uav_mass = 1.9
uav_inertia = [0.021, 0.022, 0.031]
link_mass = 0.02
link_inertia = [2e-4, 3e-4, 4e-4]
effector_mass = 0.11
effector_inertia = [5e-4, 6e-4, 7e-4]
r = 0.16
h = 0.01
c = 0.21
damping = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]
[actuators]
thrust = [1.0, 31.0]
flap = [-2.5, 2.6]
yaw_torque = [-0.4, 0.45]
f_m = [-6.0, 6.5]
f_l = [-5.5, 5.6]
f_e = [-5.0, 5.5]
time_constant = { thrust = 0.02, flap = 0.01, flap_y = 0.015, yaw_torque = 0.03, f_m = 0.004, f_l = 0.005, f_e = 0.006 }
rate_limit = { thrust = 100.0, f_l = 50.0 }
[initial]
q = [0.1, 0.2, 1.1, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06]
q_dot = [0.3, 0.4, 0.5, 0.06, 0.07, 0.08, 0.09, 0.1, 0.11]
[contact]
model = "hunt-crossley"
wall_point = [1.2, [[0.0, 0.1], [2.0, 0.3]], { amplitude = 0.01, frequency = 0.5 }]
wall_normal = [-2.0, 0.0, 0.0]
stiffness = 2000.0
damping = 20.0
exponent = 1.4
unilateral = false
friction_viscous = 0.3
friction_coulomb = 0.2
friction_velocity = 0.002
"#,
    cascade_keys!(),
    r#"kp_yaw = 0.6
kd_yaw = 0.7
kappa_m_sign = "stabilizing"
input = [17.0, 0.1, 0.2, 0.3, 0.9, 0.4, 0.5]
[controller.model]
uav_mass = 2.0
uav_inertia = [0.03, 0.03, 0.04]
r = 0.17
[reference]
x = 0.3
y = -0.2
z = [[0.0, 1.0], [5.0, 1.5]]
yaw = 0.4
d_m = { offset = 0.1, amplitude = 0.05, frequency = 0.2, phase = 0.3 }
d_l = 0.02
d_e = [[0.0, 0.05], [30.0, 0.05], [40.0, 0.20]]
f_c = 1.5
[sim]
integrator = "dp5"
step = 2e-4
output_rate = 50.0
rtol = 1e-8
atol = 1e-11
[limits]
ground_z = 0.1
max_tilt = 0.9
d_m = [-0.1, 0.1]
d_l = [-0.15, 0.15]
d_e = [0.0, 0.3]
[sensors]
seed = 9
delay = 3
noise = { pitch = 0.01, y_dot = 0.02 }
bias = { roll = 0.001 }
force = { noise = 0.1, bias = 0.05, bandwidth = 40.0 }
[disturbances]
seed = 4
wind = [0.1, 0.2, 0.3]
gust = { model = "dryden", intensity = [0.4, 0.5, 0.6], correlation_time = 0.7 }
effector_pulse = { force = [0.0, 1.0, 2.0], start = 3.0, length = 0.5 }
"#
);

fn parse(text: &str) -> Result<Scenario3, ScenarioError> {
    Scenario3::parse(text, "test.toml", "test")
}

fn invalid(text: &str) -> Vec<aeroarm_sim::scenario::KeyError> {
    match parse(text) {
        Err(ScenarioError::Invalid { errors, .. }) => errors,
        Err(e) => panic!("expected a validation error, got: {e}"),
        Ok(_) => panic!("expected an error"),
    }
}

fn parse_error(text: &str) -> String {
    match parse(text) {
        Err(ScenarioError::Parse { message, .. }) => message,
        Err(e) => panic!("expected a parse error, got: {e}"),
        Ok(_) => panic!("expected an error"),
    }
}

const MIN: &str = "duration = 1.0\n[plant]\nmodel = \"full-3d\"\n";

#[test]
fn every_key_lands_where_it_belongs() {
    let s = parse(ALL_KEYS).unwrap();
    let p = &s.params;
    assert_eq!(s.name, "all-keys-3d");
    assert_eq!(s.duration, 12.5);
    assert_eq!((p.gravity, p.uav_mass, p.uav_inertia), (9.7, 1.9, [0.021, 0.022, 0.031]));
    assert_eq!((p.link_mass, p.link_inertia), (0.02, [2e-4, 3e-4, 4e-4]));
    assert_eq!((p.effector_mass, p.effector_inertia), (0.11, [5e-4, 6e-4, 7e-4]));
    assert_eq!((p.r, p.h, p.c), (0.16, 0.01, 0.21));
    assert_eq!(p.damping, [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]);
    let l = &s.actuator_limits;
    assert_eq!(
        (l.thrust.lo, l.thrust.hi, l.flap.lo, l.yaw_torque.hi, l.f_l.lo, l.f_e.hi),
        (1.0, 31.0, -2.5, 0.45, -5.5, 5.5)
    );
    let a = s.realism.actuators.as_ref().unwrap();
    assert_eq!(a.time_constant, [0.02, 0.01, 0.015, 0.03, 0.004, 0.005, 0.006], "flap sets F_x, flap_y F_y");
    assert_eq!(a.rate_limit[0], 100.0);
    assert_eq!(a.rate_limit[5], 50.0);
    assert!(a.rate_limit[1].is_infinite());
    // the initial state through the quaternion and back
    let (q, qd) = q_of(&s.initial);
    for i in 0..9 {
        assert!((q[i] - s.initial_q.0[i]).abs() < 1e-15, "q[{i}]");
        assert!((qd[i] - s.initial_q.1[i]).abs() < 1e-14, "q_dot[{i}]");
    }
    // the wall: normalized normal, a point moving in y and z
    assert_eq!(s.wall.normal.as_slice(), &[-1.0, 0.0, 0.0]);
    assert!(
        matches!(s.wall.law, ContactLaw::HuntCrossley { stiffness, damping, exponent } if (stiffness, damping, exponent) == (2000.0, 20.0, 1.4))
    );
    assert!(!s.wall.unilateral);
    assert_eq!((s.wall.friction.viscous, s.wall.friction.coulomb, s.wall.friction.velocity_scale), (0.3, 0.2, 0.002));
    let motion = s.contact.wall_motion().expect("a moving plane");
    let (p0, v0) = motion.at(0.0);
    assert_eq!(p0.as_slice(), &[1.2, 0.1, 0.0]);
    assert_eq!(s.wall.point, p0);
    assert!((v0[2] - 0.01 * std::f64::consts::TAU * 0.5).abs() < 1e-15, "the sine's derivative");
    let (p1, v1) = motion.at(1.0);
    assert!((p1[1] - 0.2).abs() < 1e-15 && v1[1] > 0.0, "half way along the knots, rising");
    assert_eq!(s.controller_kind, Controller3Name::VtolBaseline);
    assert_eq!(s.rate, 500.0);
    let k = &s.gains;
    assert_eq!((k.k1, k.k2, k.lambda1, k.lambda2, k.epsilon, k.epsilon_m), (1.1, 151.0, 5.1, 152.0, 0.12, 0.07));
    assert_eq!((k.kp, k.kd, k.kp_yaw, k.kd_yaw), (31.0, 0.4, 0.6, 0.7));
    assert_eq!(s.input, Input3::from_array([17.0, 0.1, 0.2, 0.3, 0.9, 0.4, 0.5]));
    assert_eq!((s.nominal.uav_mass, s.nominal.uav_inertia, s.nominal.r), (2.0, [0.03, 0.03, 0.04], 0.17));
    assert_eq!((s.nominal.effector_mass, s.nominal.c), (0.11, 0.21), "unset nominal keys are the plant's");
    let r = s.reference.sample(5.0);
    assert_eq!(
        (r.x.value, r.y.value, r.z.value, r.yaw.value, r.d_l.value, r.f_c.value),
        (0.3, -0.2, 1.5, 0.4, 0.02, 1.5)
    );
    assert_eq!(s.sim.integrator, IntegratorConfig::Dp5 { rtol: 1e-8, atol: 1e-11, max_step: 1.0 / 500.0 });
    assert_eq!((s.sim.step, s.sim.steps, s.sim.steps_per_control, s.sim.steps_per_output), (2e-4, 62_500, 10, 100));
    let lim = &s.limits;
    assert_eq!((lim.ground_z, lim.max_tilt, lim.d_l), (Some(0.1), Some(0.9), Some([-0.15, 0.15])));
    let se = s.realism.sensors.as_ref().unwrap();
    assert_eq!((se.noise[4], se.noise[10], se.bias[3], se.delay), (0.01, 0.02, 0.001, 3));
    let fs = s.realism.force_sensor.as_ref().unwrap();
    assert_eq!((fs.noise, fs.bias, fs.bandwidth), (0.1, 0.05, 40.0));
    let d = s.realism.disturbances.as_ref().unwrap();
    assert_eq!(d.wind, [0.1, 0.2, 0.3]);
    assert!(matches!(d.gust, aeroarm_sim::realism::Gust::Dryden { intensity: [0.4, 0.5, 0.6], correlation_time: 0.7 }));
    assert_eq!(d.pulse.unwrap().force, [0.0, 1.0, 2.0]);
}

#[test]
fn defaults_are_the_contracts_example() {
    let s = parse(MIN).unwrap();
    assert_eq!(s.params, aeroarm_core::spatial::Params3::TABLE_I);
    assert_eq!(s.actuator_limits, aeroarm_core::spatial::ActuatorLimits3::TABLE_I);
    assert_eq!(s.initial_q.0.as_slice(), &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.05]);
    assert_eq!(s.controller_kind, Controller3Name::Paper);
    assert_eq!(
        (s.gains.epsilon, s.gains.epsilon_m, s.gains.kp, s.gains.kd, s.gains.kp_yaw, s.gains.kd_yaw),
        (0.3, 0.2, 80.0, 0.35, 0.5, 0.5)
    );
    assert!(!s.wall.exists(), "no wall by default");
    assert!(s.realism.sensors.is_none() && s.realism.actuators.is_none() && s.realism.disturbances.is_none());
    // references default to the initial coordinates, yaw* to the initial yaw, f_c* to 0
    let r = s.reference.sample(0.3);
    assert_eq!(
        (r.x.value, r.y.value, r.z.value, r.yaw.value, r.d_e.value, r.f_c.value),
        (0.0, 0.0, 1.0, 0.0, 0.05, 0.0)
    );
    assert!(s.warnings.is_empty());
    assert_eq!(s.sim.integrator, IntegratorConfig::Rk4);
}

#[test]
fn unknown_keys_are_named_with_their_place_and_the_allowed_ones() {
    let m = parse_error(&format!("{MIN}[contact]\nmodel = \"kelvin-voigt\"\nstifness = 3.0\n"));
    assert!(m.contains("line 6, column 1"), "{m}");
    assert!(m.contains("unknown field `stifness`") && m.contains("`wall_normal`"), "{m}");
    assert!(m.contains("did you mean `stiffness`?"), "{m}");
    // a planar key in a 3-D file
    let m = parse_error(&format!("{MIN}[contact]\nwall_x = 1.0\n"));
    assert!(m.contains("unknown field `wall_x`") && m.contains("`wall_point`"), "{m}");
    let m = parse_error(&format!("{MIN}[sensors.noise]\ntheta = 0.1\n"));
    assert!(m.contains("unknown field `theta`") && m.contains("`pitch`"), "{m}");
    let m = parse_error(&format!("{MIN}uav_inertia_x = 0.1\n"));
    assert!(m.contains("unknown field `uav_inertia_x`") && m.contains("`model`"), "{m}");
    let m = parse_error(&format!("{MIN}[actuators]\ntime_constant = {{ flap_z = 0.1 }}\n"));
    assert!(m.contains("unknown field `flap_z`") && m.contains("`flap_y`"), "{m}");
    // the kinds are the planar ones, the interaction laws included
    let m = parse_error(&format!("{MIN}[controller]\nkind = \"impedence\"\n"));
    assert!(
        m.contains("unknown variant `impedence`") && m.contains("`impedance`") && m.contains("`vtol-baseline`"),
        "{m}"
    );
    let m = parse_error(&format!("{MIN}[controller.hybrid]\nkii = 1.0\n"));
    assert!(m.contains("unknown field `kii`") && m.contains("`ki`"), "{m}");
}

#[test]
fn wrong_lengths_are_named_at_their_place() {
    for (key, text, len) in [
        ("initial.q", "[initial]\nq = [0.0, 0.0, 1.0, 0.0, 0.0]\n", 5),
        ("uav_inertia", "uav_inertia = 0.019\n", 0),
        ("plant.damping", "damping = [0, 0, 0, 0, 0]\n", 5),
        ("controller.input", "[controller]\ninput = [17.66, 0, 0.98, 0]\n", 4),
        ("contact.wall_point", "[contact]\nwall_point = [1.1, 0.0]\n", 2),
        ("disturbances.wind", "[disturbances]\nwind = [0.1, 0.2]\n", 2),
    ] {
        let m = parse_error(&format!("{MIN}{text}"));
        assert!(m.contains("line "), "{key}: {m}");
        if len > 0 {
            assert!(m.contains(&format!("`{key}` has {len} entries: expected an array of length")), "{key}: {m}");
        }
    }
}

#[test]
fn bad_values_name_key_value_range_and_place() {
    let errors = invalid(&format!(
        "{MIN}uav_mass = -1.0\nuav_inertia = [0.019, 0.0, 0.03]\n\
         [contact]\nmodel = \"kelvin-voigt\"\nwall_normal = [0, 0.0, 0]\nexponent = 11.0\n\
         [controller]\nkp_yaw = -0.5\n[limits]\nd_l = [0.1, -0.1]\n[sensors]\nnoise = {{ yaw_dot = -1.0 }}\n\
         [disturbances]\ngust = {{ model = \"dryden\", intensity = [0.1, -0.2, 0.0] }}\n"
    ));
    let find =
        |k: &str| errors.iter().find(|e| e.key == k).unwrap_or_else(|| panic!("no error for {k}: {errors:?}")).clone();
    let e = find("plant.uav_mass");
    assert_eq!((e.value.as_str(), e.location), ("-1", Some((4, 12))));
    assert!(e.allowed.contains("> 0"));
    assert!(find("plant.uav_inertia[1]").allowed.contains("> 0"));
    let e = find("contact.wall_normal");
    assert_eq!(e.value, "[0, 0, 0]");
    assert!(e.allowed.contains("non-zero"), "{e}");
    assert_eq!(e.location, Some((8, 15)));
    assert!(find("contact.exponent").allowed.contains("(0, 10]"));
    assert!(find("controller.kp_yaw").allowed.contains(">= 0"));
    assert!(find("limits.d_l").allowed.contains("lo <= hi"));
    assert!(find("sensors.noise.yaw_dot").allowed.contains(">= 0"));
    assert!(find("disturbances.gust.intensity[1]").allowed.contains(">= 0"));
    // in file order
    let lines: Vec<usize> = errors.iter().filter_map(|e| e.location.map(|l| l.0)).collect();
    assert!(lines.windows(2).all(|w| w[0] <= w[1]), "{lines:?}");
    // the whole message, as `aeroarm run` prints it
    let text = ScenarioError::Invalid { path: "x.toml".into(), errors }.to_string();
    assert!(text.contains("line 8, column 15: contact.wall_normal = [0, 0, 0]"), "{text}");
}

#[test]
fn timing_must_be_whole_steps() {
    let errors = invalid(&format!("{MIN}[controller]\nrate = 300.0\n"));
    assert_eq!(errors[0].key, "controller.rate");
    assert!(errors[0].allowed.contains("whole number of integration steps"));
}

#[test]
fn the_two_loaders_point_to_each_other() {
    // a 3-D file in the planar loader, a planar file (or one without a model) in the 3-D loader:
    // each names the file's family and the loader that reads any (tests/scenario_families.rs)
    let message = |r: Result<(), ScenarioError>| match r {
        Err(ScenarioError::Parse { message, .. }) => message,
        other => panic!("expected a parse error: {other:?}"),
    };
    let m = message(Scenario::parse(MIN, "x.toml", "x").map(|_| ()));
    assert!(m.contains("this is a 3-D scenario") && m.contains("aeroarm_sim::AnyScenario"), "{m}");
    for text in ["duration = 1.0\n[plant]\nmodel = \"full\"\n", "duration = 1.0\n"] {
        let m = message(Scenario3::parse(text, "x.toml", "x").map(|_| ()));
        assert!(m.contains("this is a planar scenario") && m.contains("aeroarm_sim::AnyScenario"), "{m}");
    }
}

#[test]
fn hover_warnings_name_the_actuator_that_cannot_hold() {
    let s =
        parse(&format!("{MIN}[actuators]\nthrust = [0.0, 10.0]\n[initial]\nq = [0, 0, 1, 0, 0, 0, 0, 0.3, 0.05]\n"))
            .unwrap();
    assert!(s.warnings.iter().any(|w| w.starts_with("actuators.thrust = [0, 10]")), "{:?}", s.warnings);
    let s = parse(&format!("{MIN}[actuators]\nflap = [-0.1, 0.1]\n[initial]\nq = [0, 0, 1, 0, 0, 0, 0, 0.3, 0.05]\n"))
        .unwrap();
    assert!(s.warnings.iter().any(|w| w.contains("F_y = d_l m_e g / c")), "{:?}", s.warnings);
}

/// A converted planar scenario is the planar one under the contract's map, key by key.
#[test]
fn a_converted_planar_scenario_loads_as_the_planar_one_mapped() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let path = root.join("scenarios/docking_windy_friction.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let planar = Scenario::parse(&text, "p", "p").unwrap();
    let converted = aeroarm_sim::spatial::convert::planar_to_3d(&text, "p", "p").unwrap();
    let s = parse(&converted).unwrap_or_else(|e| panic!("{e}\n{converted}"));
    let p = &planar.plant.params;
    assert_eq!(s.params.uav_inertia, [p.uav_inertia, p.uav_inertia, 2.0 * p.uav_inertia]);
    assert_eq!(s.params.damping[4], p.damping[2]);
    assert_eq!(s.wall.point.as_slice(), &[planar.plant.wall.x, 0.0, 0.0]);
    assert_eq!(s.wall.friction, planar.plant.wall.friction);
    assert_eq!(
        (s.gains.k1, s.gains.epsilon, s.gains.kp, s.gains.kd),
        (planar.gains.k1, planar.gains.epsilon, planar.gains.kp, planar.gains.kd)
    );
    assert_eq!(s.sim, planar.sim);
    let (d3, d) = (s.realism.disturbances.as_ref().unwrap(), planar.realism.disturbances.as_ref().unwrap());
    assert_eq!(d3.wind, [d.wind[0], 0.0, d.wind[1]]);
    assert_eq!(d3.pulse.unwrap().force, [0.0, 0.0, d.pulse.unwrap().force[1]]);
    for t in [0.0, 10.0, 20.0, 35.0] {
        let (r3, r) = (s.reference.sample(t), planar.reference.reference().sample(t));
        assert_eq!((r3.x, r3.z, r3.d_m, r3.d_e, r3.f_c), (r.x, r.y, r.d_m, r.d_e, r.f_c), "t = {t}");
        assert_eq!((r3.y.value, r3.yaw.value, r3.d_l.value), (0.0, 0.0, 0.0));
    }
    // a moving wall's signal becomes the plane point's x
    let text = std::fs::read_to_string(root.join("scenarios/contact_loss.toml")).unwrap();
    let s = parse(&aeroarm_sim::spatial::convert::planar_to_3d(&text, "p", "p").unwrap()).unwrap();
    let planar = Scenario::parse(&text, "p", "p").unwrap();
    let SignalSpec::Knots(k) = &s.contact.geometry.wall_point[0] else { panic!("a knot list") };
    assert_eq!(Some(&SignalSpec::Knots(k.clone())), planar.contact.wall_motion().as_ref());
    let path = PlanePath(s.contact.geometry.wall_point.clone());
    assert_eq!(path.at(45.7).0[0], planar.contact.wall_x_at(45.7));
}

#[test]
fn conversion_refuses_what_has_no_3d_counterpart() {
    use aeroarm_sim::spatial::convert::{planar_to_3d, ConvertError};
    let refused = |text: &str| match planar_to_3d(text, "p.toml", "p") {
        Err(ConvertError::Refused { reason, .. }) => reason,
        other => panic!("expected a refusal: {other:?}"),
    };
    let r = refused("duration = 1.0\n[plant]\nmodel = \"reduced\"\n");
    assert!(r.contains("plant.model = \"reduced\""), "{r}");
    // the interaction laws convert (they run on the 3-D plant), with their table's keys
    for (kind, table) in [
        ("paper-integral", "integral"),
        ("impedance", "impedance"),
        ("energy-tank", "energy_tank"),
        ("admittance", "admittance"),
        ("hybrid-force", "hybrid"),
        ("observer-force", "observer"),
    ] {
        let text = format!("duration = 1.0\n[controller]\nkind = \"{kind}\"\n[controller.{table}]\nki = 2.5\n")
            .replace("[controller.impedance]\nki", "[controller.impedance]\nstiffness")
            .replace("[controller.energy_tank]\nki", "[controller.energy_tank]\nstiffness")
            .replace("[controller.admittance]\nki", "[controller.admittance]\ndamping");
        let converted = aeroarm_sim::spatial::convert::planar_to_3d(&text, "p.toml", "p").unwrap();
        assert!(converted.contains(&format!("[controller.{table}]")), "{kind}: {converted}");
        let s = parse(&converted).unwrap_or_else(|e| panic!("{kind}: {e}"));
        assert_eq!(s.controller_kind.as_str(), kind);
        assert_eq!(s.controller.kind.as_str(), kind);
    }
    assert!(refused(MIN).contains("already a 3-D scenario"));
    // an invalid planar scenario is the planar loader's error
    assert!(matches!(
        planar_to_3d("duration = -1.0\n", "p", "p"),
        Err(ConvertError::Scenario(ScenarioError::Invalid { .. }))
    ));
}
