//! Scenario loading: every contract key is parsed into the right place; unknown keys and bad
//! values are errors that name the key, the value and what is allowed.

#[macro_use]
mod keys;

use aeroarm_core::contact::ContactLaw;
use aeroarm_core::control::ControllerKind;
use aeroarm_core::planar::plant::ModelKind;
use aeroarm_sim::scenario::{IntegratorConfig, Scenario, ScenarioError};

/// Every key of the contract, each with a distinctive value.
const ALL_KEYS: &str = concat!(
    r#"
name = "all-keys"
duration = 12.5
[plant]
model = "reduced"
gravity = 9.7
uav_mass = 1.9
uav_inertia = 0.021
link_mass = 0.02
link_inertia = 2e-4
effector_mass = 0.11
effector_inertia = 3e-4
r = 0.16
h = 0.01
c = 0.21
damping = [0.1, 0.2, 0.3, 0.4, 0.5]
[actuators]
thrust = [1.0, 31.0]
flap = [-2.5, 2.6]
f_m = [-6.0, 6.5]
f_e = [-5.0, 5.5]
[initial]
q = [0.1, 1.1, 0.01, 0.02, 0.06]
q_dot = [0.3, 0.4, 0.05, 0.06, 0.07]
[contact]
model = "hunt-crossley"
wall_x = 1.2
stiffness = 2000.0
damping = 20.0
exponent = 1.4
"#,
    cascade_keys!(),
    r#"input = [17.0, 0.1, 0.9, 0.2]
[reference]
x = 0.3
y = [[0.0, 1.0], [5.0, 1.5]]
d_m = { offset = 0.1, amplitude = 0.05, frequency = 0.2, phase = 0.3 }
d_e = [[0.0, 0.05], [30.0, 0.05], [40.0, 0.20]]
[sim]
integrator = "rk4"
step = 2e-4
output_rate = 50.0
"#
);

fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::parse(text, "test.toml", "test")
}

fn err(text: &str) -> String {
    match parse(text) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn every_contract_key_is_parsed_into_its_place() {
    let s = parse(ALL_KEYS).unwrap();
    assert_eq!(s.name, "all-keys");
    assert_eq!(s.duration, 12.5);
    let p = &s.plant.params;
    assert_eq!(s.plant.model, ModelKind::Reduced);
    assert_eq!(
        [p.gravity, p.uav_mass, p.uav_inertia, p.link_mass, p.link_inertia, p.effector_mass, p.effector_inertia],
        [9.7, 1.9, 0.021, 0.02, 2e-4, 0.11, 3e-4]
    );
    assert_eq!([p.r, p.h, p.c], [0.16, 0.01, 0.21]);
    assert_eq!(p.damping, [0.1, 0.2, 0.3, 0.4, 0.5]);
    let l = &s.controller.limits;
    assert_eq!([l.thrust.lo, l.thrust.hi, l.flap.lo, l.flap.hi], [1.0, 31.0, -2.5, 2.6]);
    assert_eq!([l.f_m.lo, l.f_m.hi, l.f_e.lo, l.f_e.hi], [-6.0, 6.5, -5.0, 5.5]);
    assert_eq!(s.initial.as_slice(), &[0.1, 1.1, 0.01, 0.02, 0.06, 0.3, 0.4, 0.05, 0.06, 0.07]);
    assert_eq!(s.plant.wall.x, 1.2);
    assert_eq!(s.plant.wall.law, ContactLaw::HuntCrossley { stiffness: 2000.0, damping: 20.0, exponent: 1.4 });
    assert!(s.plant.wall.unilateral);
    assert_eq!(s.controller.kind, ControllerKind::VtolBaseline);
    assert_eq!(s.rate, 500.0);
    // eq. (9)/(18) scheduling of k*, lambda* with eps, eps_m
    let a = s.controller.arm.gains;
    assert!((a.k1 - 0.07 * 1.1).abs() < 1e-15 && (a.k2 - 0.07 * 151.0).abs() < 1e-12);
    assert!((a.lambda1 - 5.1).abs() < 1e-15 && (a.lambda2 - 0.07 * 152.0).abs() < 1e-12);
    let g = s.controller.position.gains;
    assert!((g.k1 - 0.12 * 1.1).abs() < 1e-15 && (g.lambda2 - 0.12 * 152.0).abs() < 1e-12);
    assert_eq!((s.controller.attitude.kp, s.controller.attitude.kd), (31.0, 0.4));
    assert_eq!(s.controller.arm.mass, 0.11);
    assert_eq!(s.controller.position.mass, 1.9);
    // unused by vtol-baseline, so not on the Scenario: read where the file puts it
    let file: aeroarm_sim::scenario::ScenarioFile = toml::from_str(ALL_KEYS).unwrap();
    assert_eq!(file.controller.extra.input, [17.0, 0.1, 0.9, 0.2]);
    let r = s.reference.reference();
    assert_eq!(r.x.sample(3.0).value, 0.3);
    assert_eq!(r.y.sample(10.0).value, 1.5);
    assert!((r.d_m.sample(0.0).value - (0.1 + 0.05 * 0.3f64.sin())).abs() < 1e-15);
    assert_eq!(r.d_e.sample(45.0).value, 0.20);
    assert_eq!(s.sim.integrator, IntegratorConfig::Rk4);
    assert_eq!((s.sim.step, s.sim.steps, s.sim.steps_per_control, s.sim.steps_per_output), (2e-4, 62500, 10, 100));
}

#[test]
fn open_loop_input_and_defaults() {
    let s = parse("duration = 1.0\n[controller]\nkind = \"open-loop\"\ninput = [17.0, 0.1, 0.9, 0.2]").unwrap();
    assert_eq!(
        s.controller.kind,
        ControllerKind::OpenLoop(aeroarm_core::planar::Input { thrust: 17.0, flap: 0.1, f_m: 0.9, f_e: 0.2 })
    );
    // documented defaults: Table I plant, no wall, stable NOTES gains, references = initial q
    let d = parse("duration = 2.0").unwrap();
    assert_eq!(d.plant.params, aeroarm_core::params::PlantParams::TABLE_I);
    assert_eq!(d.plant.wall.law, ContactLaw::None);
    assert_eq!(d.controller.kind, ControllerKind::Paper);
    assert_eq!((d.controller.attitude.kp, d.controller.attitude.kd), (80.0, 0.35));
    assert_eq!(d.reference.reference().d_e.sample(0.0).value, 0.05);
    assert_eq!(d.reference.reference().y.sample(0.0).value, 1.0);
    assert_eq!((d.sim.steps, d.sim.steps_per_control, d.sim.steps_per_output), (20000, 10, 100));
}

#[test]
fn unknown_keys_are_errors_naming_the_key() {
    for (text, key) in [
        ("duration = 1.0\nbogus = 3", "bogus"),
        ("duration = 1.0\n[plant]\nuav_mas = 1.8", "uav_mas"),
        ("duration = 1.0\n[contact]\nstifness = 1.0", "stifness"),
        ("duration = 1.0\n[controller]\nepsilon_n = 0.1", "epsilon_n"),
        ("duration = 1.0\n[sim]\nstep_size = 1e-4", "step_size"),
        ("duration = 1.0\n[initial]\nqdot = [0,0,0,0,0]", "qdot"),
        ("duration = 1.0\n[actuators]\ntorque = [0, 1]", "torque"),
        ("duration = 1.0\n[reference]\ntheta = 0.0", "theta"),
        ("duration = 1.0\n[sensor]\nnoise = 1", "sensor"),
        ("duration = 1.0\n[sensors.noise]\ntheta_dott = 0.1", "theta_dott"),
        ("duration = 1.0\n[disturbances.gust]\nmodel = \"dryden\"\nsigma = 1.0", "sigma"),
    ] {
        let e = err(text);
        assert!(e.contains(key), "error for unknown key `{key}` does not name it: {e}");
        assert!(e.contains("test.toml"), "error does not name the file: {e}");
    }
}

#[test]
fn type_and_shape_errors_name_the_key() {
    let e = err("duration = 1.0\n[plant]\nuav_mass = \"heavy\"");
    assert!(e.contains("uav_mass"), "{e}");
    let e = err("duration = 1.0\n[initial]\nq = [0.0, 1.0, 0.0]");
    assert!(e.contains("q") && e.contains("length"), "{e}");
    let e = err("[plant]\nmodel = \"full\"");
    assert!(e.contains("duration"), "missing required key must be named: {e}");
    let e = err("duration = 1.0\n[plant]\nmodel = \"fancy\"");
    assert!(e.contains("fancy") && e.contains("reduced"), "{e}");
}

#[test]
fn bad_values_name_key_value_and_allowed_range() {
    for (text, needles) in [
        ("duration = 1.0\n[plant]\nuav_mass = -1.8", &["plant.uav_mass", "-1.8", "> 0"][..]),
        ("duration = 1.0\n[plant]\neffector_mass = 0.0", &["plant.effector_mass", "> 0"]),
        ("duration = 0.0", &["duration", "> 0"]),
        ("duration = 1.0\n[sim]\nstep = -1e-4", &["sim.step", "-0.0001", "> 0"]),
        ("duration = 1.0\n[sim]\nstep = 0.0", &["sim.step", "> 0"]),
        ("duration = 1.0\n[controller]\nrate = 3000.0", &["controller.rate", "3000", "whole number"]),
        ("duration = 1.0\n[sim]\noutput_rate = 300.0", &["sim.output_rate", "whole number"]),
        ("duration = 1.00005\n[sim]\nstep = 1e-3", &["duration", "whole number"]),
        ("duration = 1.0\n[actuators]\nthrust = [30.0, 0.0]", &["actuators.thrust", "[30, 0]", "lo <= hi"]),
        ("duration = 1.0\n[plant]\ngravity = nan", &["plant.gravity", "NaN", "finite"]),
        ("duration = inf", &["duration", "inf", "finite"]),
        ("duration = 1.0\n[initial]\nq = [0.0, 1.0, inf, 0.0, 0.0]", &["initial.q[2]", "finite"]),
        (
            "duration = 1.0\n[reference]\nd_e = [[0.0, 0.05], [0.0, 0.2]]",
            &["reference.d_e[1][0]", "strictly increasing"],
        ),
        ("duration = 1.0\n[reference]\nd_e = []", &["reference.d_e", "non-empty"]),
        (
            "duration = 1.0\n[reference]\nd_m = { amplitude = 0.1, frequency = -1.0 }",
            &["reference.d_m.frequency", "-1", ">= 0"],
        ),
        ("duration = 1.0\n[contact]\nstiffness = -5.0", &["contact.stiffness", ">= 0"]),
        ("duration = 1.0\n[contact]\nexponent = 0.0", &["contact.exponent", "(0, 10]"]),
        ("duration = 1.0\n[controller]\nepsilon_m = 0.0", &["controller.epsilon_m", "> 0"]),
        ("duration = 1.0\n[plant]\ndamping = [0.0, -1.0, 0.0, 0.0, 0.0]", &["plant.damping[1]", ">= 0"]),
    ] {
        let e = err(text);
        for n in needles {
            assert!(e.contains(n), "error for\n{text}\nlacks `{n}`:\n{e}");
        }
    }
}

#[test]
fn every_problem_is_reported_at_once() {
    let e = err("duration = 1.0\n[plant]\nuav_mass = -1.0\nc = 0.0\n[sim]\noutput_rate = -5.0");
    for k in ["plant.uav_mass", "plant.c", "sim.output_rate"] {
        assert!(e.contains(k), "{e}");
    }
}

#[test]
fn shipped_scenarios_load() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            Scenario::load(&p).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 4, "expected the shipped scenarios in {}", dir.display());
}

#[test]
fn set_dotted_and_merge_table_build_the_same_scenario() {
    use aeroarm_sim::scenario::{merge_table, set_dotted};
    let base: toml::Table = "duration = 1.0\n[controller]\nkp = 80.0\n".parse().unwrap();
    let mut a = base.clone();
    set_dotted(&mut a, "controller.kp", toml::Value::Float(20.0)).unwrap();
    set_dotted(
        &mut a,
        "initial.q",
        toml::Value::Array(vec![0.0.into(), 1.0.into(), 0.0.into(), 0.0.into(), 0.1.into()]),
    )
    .unwrap();
    set_dotted(&mut a, "initial.q[4]", toml::Value::Float(0.05)).unwrap();
    assert!(set_dotted(&mut a, "duration.x", toml::Value::Float(1.0))
        .unwrap_err()
        .contains("`duration` is not a table"));
    let mut b = base;
    merge_table(&mut b, "[controller]\nkp = 20.0\n[initial]\nq = [0.0, 1.0, 0.0, 0.0, 0.05]\n".parse().unwrap());
    assert_eq!(a, b);
    let s = Scenario::from_table(&a, "test", "t").unwrap();
    assert_eq!((s.gains.kp, s.controller.attitude.kp), (20.0, 20.0));
    set_dotted(&mut a, "plant.uav_mass", toml::Value::Float(-1.0)).unwrap();
    let e = Scenario::from_table(&a, "test", "t").unwrap_err().to_string();
    assert!(e.contains("line ") && e.contains("plant.uav_mass = -1: a number > 0"), "{e}");
}

/// docs/hardening.md: every shipped scenario turns the ground and tilt checks on.
#[test]
fn every_shipped_scenario_has_limits() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let text = std::fs::read_to_string(&p).unwrap();
            assert!(text.lines().any(|l| l.trim_start().starts_with("[limits]")), "{} has no [limits]", p.display());
            let s = aeroarm_sim::scenario::Scenario::load(&p).unwrap();
            assert_eq!(s.limits.ground_y, Some(0.0), "{}: limits.ground_y", p.display());
            assert_eq!(s.limits.max_tilt, Some(1.0), "{}: limits.max_tilt", p.display());
            n += 1;
        }
    }
    assert!(n >= 10, "{n} scenarios");
}
