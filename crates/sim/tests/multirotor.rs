//! The multirotor family end to end: the shipped scenarios load and run, the geometric law
//! holds hover while the arm sweeps, the reaction feed-forward beats the plain law, bad keys are
//! named with their file, line and key.

use aeroarm_sim::multirotor::{run_mr, MemoryRecorderMr, ScenarioMr};
use aeroarm_sim::AnyScenario;
use std::path::{Path, PathBuf};

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/multirotor").join(name)
}

fn run(name: &str) -> (ScenarioMr, aeroarm_sim::multirotor::RunReportMr) {
    let scn = ScenarioMr::load(&scenario(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut rec = MemoryRecorderMr::default();
    let rep = run_mr(&scn, &mut rec, &mut |_| {}).unwrap();
    (scn, rep)
}

#[test]
fn hover_holds_within_a_centimetre_while_the_arm_sweeps() {
    let (_, ff) = run("hover_arm_sweep_ff.toml");
    let (_, plain) = run("hover_arm_sweep_plain.toml");
    let (e_ff, e_plain) = (ff.metrics.max_position_error, plain.metrics.max_position_error);
    eprintln!(
        "max |p - p*|: feed-forward {e_ff:.6} m, plain {e_plain:.6} m; RMS {:.6} / {:.6} m; max tilt {:.4} / {:.4} rad",
        ff.metrics.free_flight.merged(&ff.metrics.in_contact).rms().unwrap_or(f64::NAN),
        plain.metrics.free_flight.merged(&plain.metrics.in_contact).rms().unwrap_or(f64::NAN),
        ff.metrics.max_tilt,
        plain.metrics.max_tilt
    );
    assert!(ff.stop.is_none() && plain.stop.is_none());
    assert!(e_ff < 0.01, "feed-forward law: max position error {e_ff} m");
    assert!(e_ff < e_plain, "the feed-forward reduces the error: {e_ff} vs {e_plain}");
    // the arm tracked its sweep in both
    for m in [&ff.metrics, &plain.metrics] {
        assert!(m.max_joint_error[..3].iter().all(|e| *e < 0.2), "{:?}", m.max_joint_error);
    }
}

#[test]
fn every_shipped_multirotor_scenario_loads_and_runs() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/multirotor");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            match AnyScenario::load(&p) {
                Ok(AnyScenario::Multirotor(s)) => {
                    let rep = run_mr(&s, &mut MemoryRecorderMr::default(), &mut |_| {}).unwrap();
                    assert!(
                        rep.metrics.flipped_t.is_none() || s.controller_kind.as_str() == "open-loop",
                        "{}",
                        p.display()
                    );
                    n += 1;
                }
                Ok(_) => panic!("{}: not a multirotor scenario", p.display()),
                Err(e) => panic!("{}: {e}", p.display()),
            }
        }
    }
    assert!(n >= 3, "{n} scenarios");
}

/// A multirotor scenario text next to the shipped ones (so that its URDF path resolves).
fn parse(text: &str) -> Result<ScenarioMr, String> {
    let origin = scenario("inline.toml").display().to_string();
    ScenarioMr::parse(text, &origin, "inline").map_err(|e| e.to_string())
}

const BASE: &str = r#"duration = 1.0
[plant]
model = "multirotor"
urdf = "../../models/iris_flying_arm_2.urdf"
layout = "quad-x"
arm_length = 0.25
drag = 0.016
thrust = [0.0, 8.0]
[controller]
kind = "open-loop"
input = [1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
"#;

#[test]
fn bad_keys_name_the_file_the_line_and_the_key() {
    assert!(parse(BASE).is_ok(), "{:?}", parse(BASE).err());
    let e = parse(&BASE.replace("arm_length = 0.25", "arm_length = 0.25\nrotor_count = 4")).unwrap_err();
    assert!(e.contains("inline.toml") && e.contains("line 7") && e.contains("rotor_count"), "{e}");
    let e = parse(&BASE.replace("iris_flying_arm_2.urdf", "nowhere.urdf")).unwrap_err();
    assert!(e.contains("plant.urdf") && e.contains("nowhere.urdf") && e.contains("line 4"), "{e}");
    let e = parse(&BASE.replace("layout = \"quad-x\"", "layout = \"quad-x\"\neffector = \"claw\"")).unwrap_err();
    assert!(e.contains("plant.effector") && e.contains("claw") && e.contains("flying_arm_2__gripper"), "{e}");
    let e = parse(&BASE.replace("[1.0, 1.0, 1.0, 1.0, 0.0, 0.0]", "[1.0, 1.0]")).unwrap_err();
    assert!(e.contains("controller.input") && e.contains("6 values"), "{e}");
    let e = parse(&BASE.replace("\"quad-x\"", "\"octo\"")).unwrap_err();
    assert!(e.contains("plant.layout") && e.contains("hex-x"), "{e}");
    let e = parse(&format!("{BASE}[initial.joints]\nelbow = 0.3\n")).unwrap_err();
    assert!(e.contains("initial.joints.elbow") && e.contains("flying_arm_3__j_base_link_link_1"), "{e}");
}

#[test]
fn a_layout_loads_as_its_explicit_rotor_table() {
    let s = 0.25 * std::f64::consts::FRAC_1_SQRT_2;
    let mut table = String::new();
    for (x, y, spin) in [(s, s, 1), (-s, s, -1), (-s, -s, 1), (s, -s, -1)] {
        table +=
            &format!("[[rotors]]\nposition = [{x:?}, {y:?}, 0.0]\nspin = {spin}\ndrag = 0.016\nthrust = [0.0, 8.0]\n");
    }
    let explicit =
        BASE.replace("layout = \"quad-x\"\narm_length = 0.25\ndrag = 0.016\nthrust = [0.0, 8.0]\n", "") + &table;
    let (a, b) = (parse(BASE).unwrap(), parse(&explicit).unwrap());
    assert_eq!(a.params.rotor_count, 4);
    for (ra, rb) in a.params.rotors.iter().zip(&b.params.rotors) {
        assert!(
            (ra.position - rb.position).norm() < 1e-15
                && ra.spin == rb.spin
                && ra.thrust == rb.thrust
                && ra.drag == rb.drag
        );
    }
}

/// The hexacopter holding hover at (0, 0, 1) with its arm still, with `extra` appended to its file.
fn still_hover(extra: &str) -> ScenarioMr {
    let text = std::fs::read_to_string(scenario("hover_arm_sweep_ff.toml")).unwrap();
    let text = &text[..text.find("[reference.joints]").expect("the sweep's section")];
    let origin = scenario("still_hover.toml");
    ScenarioMr::parse(&format!("{text}\n{extra}"), &origin.display().to_string(), "still_hover")
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The geometric law has no integral term: a constant wind force w on the base (the one realism
/// layer's `[disturbances] wind`, acting at the base origin) leaves the steady offset
/// `e = w / k_x` along the wind to first order (the wind's moment about the centre of mass, which
/// the base origin is not, leaves a small attitude error that tilts the thrust a little more:
/// within 10 %), linear in w, and nothing across it.
#[test]
fn a_constant_wind_leaves_the_geometric_laws_steady_offset_w_over_kx() {
    let kx = 16.0;
    let offset = |w: f64| {
        let scn = still_hover(&format!("[disturbances]\nwind = [{w}, 0.0, 0.0]\n"));
        assert!(scn.realism.disturbances.is_some());
        let mut rec = MemoryRecorderMr::default();
        let rep = run_mr(&scn, &mut rec, &mut |_| {}).unwrap();
        assert!(rep.stop.is_none());
        // the rows carry the load acting
        assert!(rec.rows.iter().skip(1).all(|r| r.external.base == [w, 0.0, 0.0]));
        rep.final_state
    };
    let (x1, x2) = (offset(0.4), offset(0.8));
    eprintln!("offsets {:.6} / {:.6} m (w / k_x = {:.6} / {:.6} m), y {:.2e}", x1[0], x2[0], 0.4 / kx, 0.8 / kx, x2[1]);
    assert!((x2[0] / (0.8 / kx) - 1.0).abs() < 0.1, "x = {} vs w / k_x = {}", x2[0], 0.8 / kx);
    assert!((x2[0] / x1[0] - 2.0).abs() < 0.02, "linear in w: {} vs {}", x2[0], x1[0]);
    assert!(x2[1].abs() < 2e-3 && (x2[2] - 1.0).abs() < 2e-3, "{:?}", (x2[1], x2[2]));
}

/// A biased altimeter: the law holds the *measured* z at z* = 1 m, so the true z settles at
/// `1 - bias`; with noise the same seed gives the same run, another seed another one.
#[test]
fn a_sensor_bias_moves_the_true_state_by_the_bias() {
    let b = 0.02;
    let scn = still_hover(&format!("[sensors]\nseed = 3\n[sensors.bias]\nz = {b}\n"));
    let rep = run_mr(&scn, &mut MemoryRecorderMr::default(), &mut |_| {}).unwrap();
    let z = rep.final_state[2];
    assert!((z - (1.0 - b)).abs() < 1e-3, "z = {z}, expected {}", 1.0 - b);
    let noisy = |seed: u64| {
        let s = still_hover(&format!(
            "[sensors]\nseed = {seed}\n[sensors.noise]\nyaw = 0.01\nqd_flying_arm_3__j_base_link_link_1 = 0.05\n"
        ));
        run_mr(&s, &mut MemoryRecorderMr::default(), &mut |_| {}).unwrap().final_state
    };
    assert_eq!(noisy(1), noisy(1));
    assert_ne!(noisy(1), noisy(2));
}

/// A motor lag in `[actuators]` delays the rotors' commands: the applied thrust trails the
/// commanded one by the lag (rows at 100 Hz), and the run still holds hover.
#[test]
fn actuator_dynamics_act_on_the_multirotors_inputs() {
    let scn =
        still_hover("[reference]\nz = [[0.0, 1.0], [1.0, 1.3]]\n[actuators.time_constant]\nT_1 = 0.05\nT_2 = 0.05\n");
    assert!(scn.realism.actuators.is_some());
    let mut rec = MemoryRecorderMr::default();
    let rep = run_mr(&scn, &mut rec, &mut |_| {}).unwrap();
    assert!(rep.stop.is_none() && rep.metrics.max_position_error < 0.05, "{}", rep.metrics.max_position_error);
    // (a channel without a lag follows its command one integration step later: the layer steps)
    let lag = |i: usize| rec.rows.iter().map(|r| (r.applied[i] - r.control.input[i]).abs()).fold(0.0, f64::max);
    eprintln!("max |applied - commanded|: T_1 {:.4} N, T_3 {:.4} N", lag(0), lag(2));
    assert!(lag(0) > 0.05 && lag(0) > 5.0 * lag(2), "T_1 lags ({}), T_3 follows ({})", lag(0), lag(2));
}

/// The realism sections' keys are the family's names; a wrong one is named with what is allowed.
#[test]
fn the_realism_sections_name_a_bad_key() {
    let text = std::fs::read_to_string(scenario("hover_arm_sweep_ff.toml")).unwrap();
    let origin = scenario("x.toml").display().to_string();
    for (extra, needle) in [
        ("[sensors.noise]\nq_9 = 0.1\n", "q_9"),
        // the joints by their URDF names: the numbered spelling is not one, and the error says
        // which names are
        ("[sensors.bias]\nq_1 = 0.1\n", "sensors.bias.q_1"),
        ("[sensors.noise]\nqd_1 = 0.1\n", "qd_flying_arm_3__j_link_2_link_3"),
        (
            "[sensors.noise]\nq_flying_arm_3__j_base_link_link_1 = -0.1\n",
            "sensors.noise.q_flying_arm_3__j_base_link_link_1",
        ),
        ("[actuators.time_constant]\nT_9 = 0.1\n", "T_9"),
        ("[disturbances]\nwind = [1.0, 2.0]\n", "wind"),
        ("[sensors.noise]\nz = -1.0\n", "sensors.noise.z"),
    ] {
        let e = ScenarioMr::parse(&format!("{text}\n{extra}"), &origin, "x").unwrap_err().to_string();
        assert!(e.contains(needle), "{extra}: {e}");
        assert!(e.contains("x.toml") && e.contains("line"), "{extra}: names the file and line: {e}");
    }
}

#[test]
fn the_geometric_sample_is_its_three_recursions_on_one_local_pass() {
    // Geometric::update shares one rigid-body state and one set of joint transforms between
    // the feed-forward's reaction, the gravity compensation and M's joint diagonal: the same
    // numbers, bit for bit, as the law's parts called one by one
    use aeroarm_core::multirotor::control::{ReferenceMr, ShippedControllerMr};
    use aeroarm_core::multirotor::model::body_state;
    use aeroarm_core::multirotor::{idx, state_from, MAX_ROTORS};
    for name in ["hover_arm_sweep_ff", "hover_arm_sweep_plain"] {
        let scn = ScenarioMr::load(&scenario(&format!("{name}.toml"))).expect("loads");
        let ShippedControllerMr::Geometric(law) = scn.controller else { panic!("{name}: a geometric law") };
        for k in 0..20 {
            let f = k as f64;
            let x = state_from(
                [0.1 * f.sin(), -0.2, 1.0 + 0.01 * f],
                [0.1 * (0.3 * f).cos(), -0.05, 0.3 * f.sin()],
                &[0.3 * f.cos(), -0.4, 0.5 * (0.7 * f).sin()],
                [0.1, -0.05 * f.cos(), 0.02],
                [0.3 * f.sin(), -0.2, 0.1],
                &[0.5, -0.4 * f.sin(), 0.3],
            );
            let mut r = ReferenceMr::default();
            r.z.value = 1.0;
            (r.x.d2, r.z.d2, r.yaw.value) = (0.3 * f.sin(), -0.2, 0.1 * f);
            for (j, s) in r.joints.iter_mut().enumerate().take(3) {
                (s.value, s.d1, s.d2) = (0.1 * j as f64 + 0.05 * f, 0.2 * f.cos(), -0.3 + 0.02 * f);
            }
            let out = law.update(&x, &r);
            // the parts one by one
            let w = law.base_wrench(&x, &r);
            let (mut u, sat) = law.allocate(&w);
            let tg = law.gravity_efforts(&x);
            let body = &law.model.body;
            let m_diag = body.joint_inertias(&body_state(&x));
            let g = &law.gains;
            for j in 0..law.model.joints() {
                let (q, qd) = (x[idx::JOINTS + j], x[idx::JOINT_RATES + j]);
                let s = &r.joints[j];
                let pd = s.d2 + g.kp_joint * (s.value - q) + g.kd_joint * (s.d1 - qd);
                u[MAX_ROTORS + j] = tg[j] + body.damping()[j] * s.d1 + m_diag[j] * pd;
            }
            assert_eq!(out.input, u, "{name}, state {k}");
            assert_eq!(out.wrench.as_slice(), w.as_slice(), "{name}, state {k}");
            assert_eq!(out.allocation_saturated, sat, "{name}, state {k}");
        }
    }
}

/// The arm's inverse kinematics (crates/core/src/multirotor/reach.rs) on the hexacopter's arm:
/// for 200 random configurations within 0.5 rad of the initial joints (and the URDF limits),
/// the effector point they put somewhere is reached again from the initial joints, checked on
/// the multibody's forward kinematics (within 1e-10 m; the arm's three parallel joints reach the
/// plane they move in, so every such target is reachable). Damped least squares is a local
/// method: from the whole joint range (targets across the workspace, the limits clamping on the
/// way) it can stop in a local minimum, which is why set points start it from
/// `reference.joints`, near where they want the arm. A target out of the arm's plane or beyond its reach leaves a residual
/// equal to the distance from the point the solution reaches and no larger than where it
/// started (the 5 cm out of the plane stay, the 1 m ahead shrinks by what the stretched arm
/// gains), never NaN, the joints within their limits.
#[test]
fn the_arms_inverse_kinematics_reaches_what_the_forward_kinematics_puts_nearby() {
    use aeroarm_core::multibody::{JointVector, State};
    use aeroarm_core::multirotor::reach::ArmIk;
    use nalgebra::{Matrix3, Vector3};
    let scn = ScenarioMr::load(&scenario("hover_arm_sweep_ff.toml")).unwrap();
    let p = &scn.params;
    let body = &p.body;
    let fk = |s: &State| body.point_position(&body.kinematics(s), &p.effector, &p.effector_offset);
    let (lo, hi) = (body.lower(), body.upper());
    let mut seed = 11u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let ik = ArmIk::new(Vector3::x());
    let yaw: f64 = 0.4;
    let rz = Matrix3::new(yaw.cos(), -yaw.sin(), 0.0, yaw.sin(), yaw.cos(), 0.0, 0.0, 0.0, 1.0);
    let mut q0 = JointVector::zeros();
    q0.fixed_rows_mut::<3>(0).copy_from_slice(&[0.7, 1.1, 0.6]);
    let start = State::from_contract(
        Vector3::new(0.3, -0.2, 1.0),
        rz,
        &q0,
        Vector3::zeros(),
        Vector3::zeros(),
        &JointVector::zeros(),
    );
    let (mut worst, mut steps) = (0.0f64, 0usize);
    for _ in 0..200 {
        let mut s = start;
        for j in 0..3 {
            s.q[j] = (start.q[j] + 0.5 * (2.0 * rnd() - 1.0)).clamp(lo[j], hi[j]);
        }
        let target = fk(&s);
        let sol = ik.solve(p, &start, &target);
        let mut reached = start;
        reached.q = sol.q;
        worst = worst.max((fk(&reached) - target).norm());
        steps = steps.max(sol.iterations);
        assert!((0..3).all(|j| sol.q[j] >= lo[j] && sol.q[j] <= hi[j]), "{:?}", sol.q);
    }
    println!("IK: worst |FK(IK(p)) - p| {worst:.2e} m over 200 targets, at most {steps} steps");
    assert!(worst < 1e-10, "{worst}");
    // out of the plane and beyond reach: the residual is what is left, the joints in range
    for off in [Vector3::new(0.0, 0.05, 0.0), Vector3::new(1.0, 0.0, 0.0)] {
        let target = fk(&start) + rz * off;
        let sol = ik.solve(p, &start, &target);
        let mut reached = start;
        reached.q = sol.q;
        let left = (target - fk(&reached)).norm();
        println!("IK: target {off:?} off in the base frame: residual {:.4e} m", sol.residual.norm());
        assert!(sol.residual.iter().all(|x| x.is_finite()) && (sol.residual.norm() - left).abs() < 1e-12);
        assert!(sol.residual.norm() > 0.01, "{off:?}: {}", sol.residual.norm());
        // it walked towards the target: no farther than it started
        assert!(sol.residual.norm() <= off.norm() + 1e-12, "{off:?}: {}", sol.residual.norm());
        assert!((0..3).all(|j| sol.q[j] >= lo[j] && sol.q[j] <= hi[j]), "{:?}", sol.q);
    }
}

/// `[controller]`'s gains are the core's `GeometricGains` (its serde keys, through the loader's
/// `Keyed` section): an unknown key still lists the section's keys in their order, a bad value
/// or type still names the key and what is allowed, unset gains are the core's defaults.
#[test]
fn the_controller_gains_are_the_core_type_with_the_same_messages() {
    use aeroarm_core::multirotor::control::{GeometricGains, ShippedControllerMr};
    let text = std::fs::read_to_string(scenario("hover_arm_sweep_ff.toml")).unwrap();
    let origin = scenario("x.toml").display().to_string();
    let with = |line: &str| text.replace("rate = 500.0\n", &format!("rate = 500.0\n{line}\n"));
    let err = |line: &str| ScenarioMr::parse(&with(line), &origin, "x").unwrap_err().to_string();
    let e = err("kq = 3.0");
    assert!(
        e.contains(
            "unknown field `kq`, expected one of `kind`, `rate`, `input`, `kx`, `kv`, `kr`, `kw`, `kp_joint`, \
             `kd_joint`, `feed_forward`, `integral`, `impedance`, `energy_tank`, `admittance`, `hybrid`, `observer`"
        ) && e.contains("line 56, column 1"),
        "{e}"
    );
    let e = err("kx = -3.0");
    assert!(e.contains("line 56, column 6: controller.kx = -3: a number >= 0"), "{e}");
    let e = err("kv = \"x\"");
    assert!(e.contains("line 56, column 6") && e.contains("invalid type: string \"x\", expected f64"), "{e}");
    let gains = |s: &ScenarioMr| match s.controller {
        ShippedControllerMr::Geometric(g) => g.gains,
        other => panic!("{other:?}"),
    };
    let s = ScenarioMr::parse(&text, &origin, "x").unwrap();
    assert_eq!(gains(&s), GeometricGains::DEFAULT);
    let s = ScenarioMr::parse(&with("kp_joint = 300.0\nkw = 0.5"), &origin, "x").unwrap();
    assert_eq!(gains(&s), GeometricGains { kp_joint: 300.0, kw: 0.5, ..GeometricGains::DEFAULT });
}
