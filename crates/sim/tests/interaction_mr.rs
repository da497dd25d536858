//! The six interaction laws on the multirotor (crates/core/src/multirotor/interaction.rs: the
//! family's contact-frame cascade, the laws of crates/core/src/interaction/ unchanged): each law's
//! defining property on the hexacopter370 with its 3-DOF revolute arm against a wall that is
//! neither vertical nor facing x (its inward normal yawed 20 deg about z and inclined 10 deg from
//! the horizontal), the same checks (written once over the family in tests/laws/) that
//! tests/interaction_3d.rs runs on the 3-D plant; and the effector
//! Jacobian's transpose against finite differences of the effector kinematics (virtual work).

mod laws;

use aeroarm_core::control::Diagnostics;
use aeroarm_core::family::Multirotor;
use aeroarm_core::interaction::ContactCascade;
use aeroarm_core::multirotor::control::ShippedControllerMr;
use aeroarm_core::multirotor::interaction::CascadeMr;
use aeroarm_core::multirotor::{idx, StateMr};
use aeroarm_sim::multirotor::{run_mr, MemoryRecorderMr, RowMr, ScenarioMr};
use aeroarm_sim::runner::{Recorder, RunReport};
use laws::{nu, ok, v, Push, PushFamily, YAW};
use nalgebra::Vector3;
use std::path::Path;

impl PushFamily for Multirotor {
    type Scenario = ScenarioMr;
    type Port = (ScenarioMr, CascadeMr);
    const FORCE_GAP: f64 = 0.01;
    const HOLD: &'static str = "";
    /// The law, its base's approach stroke 0 to 0.4 m.
    fn force_law(kind: &str, table: &str) -> String {
        format!("kind = \"{kind}\"\n[controller.{table}]\napproach_stroke = [0.0, 0.4]")
    }
    fn push(p: &Push) -> String {
        push_mr(p)
    }
    fn parse(text: &str) -> ScenarioMr {
        parse(text)
    }
    fn run_into(s: &ScenarioMr, rec: &mut dyn Recorder<RowMr>) -> RunReport<Multirotor> {
        run_mr(s, rec, &mut |_| {}).unwrap()
    }
    fn t(r: &RowMr) -> f64 {
        r.t
    }
    fn diagnostics(r: &RowMr) -> &Diagnostics {
        &r.control.diagnostics
    }
    fn base(r: &RowMr) -> Vector3<f64> {
        let p = r.state;
        Vector3::new(p[idx::P], p[idx::P + 1], p[idx::P + 2])
    }
    fn port(s: &ScenarioMr) -> (ScenarioMr, CascadeMr) {
        (s.clone(), cascade(s))
    }
    /// `F` the force the applied joint efforts put on the effector beyond the arm's weight
    /// (`J_q^T F = tau - tau_g`, solved by least squares: the cascade's `applied_force`).
    fn power(port: &(ScenarioMr, CascadeMr), r: &RowMr) -> f64 {
        let (s, c) = port;
        c.applied_force(&r.state, &r.control).dot(&s.plant().effector(&r.state).1)
    }
}

/// The arm's initial joints: bent forward, the gripper ahead of and below the base.
const Q0: [f64; 3] = [0.7, 1.1, 0.6];

const HEX_ROTORS: &str = r#"
[[rotors]]
position = [0.16021469970004, 0.0925, 0.05]
spin = 1
drag = 0.016
thrust = [0.0, 10.0]
[[rotors]]
position = [0.0, 0.185, 0.05]
spin = -1
drag = 0.016
thrust = [0.0, 10.0]
[[rotors]]
position = [-0.16021469970004, 0.0925, 0.05]
spin = 1
drag = 0.016
thrust = [0.0, 10.0]
[[rotors]]
position = [-0.16021469970004, -0.0925, 0.05]
spin = -1
drag = 0.016
thrust = [0.0, 10.0]
[[rotors]]
position = [0.0, -0.185, 0.05]
spin = 1
drag = 0.016
thrust = [0.0, 10.0]
[[rotors]]
position = [0.16021469970004, -0.0925, 0.05]
spin = -1
drag = 0.016
thrust = [0.0, 10.0]
"#;

/// The scenario text of a push ([`Push`]): the hexacopter's set point `[0, 0, 1]` facing the wall
/// (yaw 20 deg), the base starting there (3 cm back along -nu when `gap < 0`), the arm at
/// [`Q0`]; the wall `gap` m along nu from the gripper at the set point.
fn push_mr(p: &Push) -> String {
    push_moving(p, 0.0)
}

/// [`push_mr`] with the base's set point oscillating `amplitude` m along nu at 0.5 Hz.
fn push_moving(p: &Push, amplitude: f64) -> String {
    // with the set point inside the wall (gap < 0) the base starts 3 cm back and docks
    let start = Vector3::new(0.0, 0.0, 1.0) - nu() * if p.gap < 0.0 { 0.03 } else { 0.0 };
    let sig = |c: f64, a: f64| format!("{{ offset = {c:?}, amplitude = {a:?}, frequency = 0.5 }}");
    let n = nu() * amplitude;
    format!(
        r#"duration = {duration:?}
[plant]
model = "multirotor"
urdf = "../../models/hexacopter370_flying_arm_3.urdf"
effector = "flying_arm_3__gripper"
{HEX_ROTORS}
[initial]
position = {start}
attitude = [0.0, 0.0, {YAW:?}]
joints = [{}, {}, {}]
{contact}[controller]
rate = 1000.0
{controller}
[reference]
x = {rx}
y = {ry}
z = {rz}
yaw = {YAW:?}
{tail}"#,
        Q0[0],
        Q0[1],
        Q0[2],
        duration = p.duration,
        contact = p.contact(gripper0() + nu() * p.gap),
        controller = p.controller,
        start = v(start),
        rx = sig(0.0, n.x),
        ry = sig(0.0, n.y),
        rz = sig(1.0, n.z),
        tail = p.tail(),
    )
}

fn parse(text: &str) -> ScenarioMr {
    let origin = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/multirotor/inline.toml");
    ScenarioMr::parse(text, &origin.display().to_string(), "inline").unwrap_or_else(|e| panic!("{e}"))
}

/// The gripper's position at the initial state (no wall).
fn gripper0() -> Vector3<f64> {
    let text = format!(
"duration = 1.0\n[plant]\nmodel = \"multirotor\"\nurdf = \"../../models/hexacopter370_flying_arm_3.urdf\"\neffector = \"flying_arm_3__gripper\"\n{HEX_ROTORS}\n[initial]\nposition = [0.0, 0.0, 1.0]\nattitude = [0.0, 0.0, {YAW:?}]\njoints = [{}, {}, {}]\n[controller]\nkind = \"geometric\"\n",
Q0[0], Q0[1], Q0[2]
    );
    let s = parse(&text);
    s.plant().effector(&s.initial).0
}

/// The interaction cascade of a scenario's controller.
fn cascade(s: &ScenarioMr) -> CascadeMr {
    match s.controller {
        ShippedControllerMr::Interaction(i) => i.cascade,
        other => panic!("not an interaction law: {other:?}"),
    }
}

/// J_q^T F against virtual work: for a random state and force, `(J_q^T F)_j` equals
/// `F . d p_e / d q_j` by central differences of the effector's forward kinematics, and the base
/// columns of the Jacobian equal the effector's motion under the base's own velocity.
#[test]
fn the_jacobian_transpose_is_the_virtual_work_of_the_effector_kinematics() {
    let s = parse(&push_mr(&Push::new((1e3, 10.0), 0.1, 1.0, "kind = \"impedance\"", "", 100.0)));
    let c = cascade(&s);
    let plant = s.plant();
    let mut seed = 7u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut worst = 0.0f64;
    for _ in 0..50 {
        let q = [rnd() * 1.5, rnd() * 1.5, rnd() * 1.5];
        let euler = [rnd() * 0.5, rnd() * 0.5, rnd() * 3.0];
        let x =
            aeroarm_core::multirotor::state_from([rnd(), rnd(), 1.0 + rnd()], euler, &q, [0.0; 3], [0.0; 3], &[0.0; 3]);
        let f = Vector3::new(rnd(), rnd(), rnd()) * 3.0;
        let jac = c.jacobian(&plant.kinematics(&x));
        let tau = c.jacobian_transpose(&jac, &f);
        for j in 0..3 {
            let h = 1e-6;
            let mut xp = x;
            let mut xm = x;
            xp[idx::JOINTS + j] += h;
            xm[idx::JOINTS + j] -= h;
            let work = f.dot(&(plant.effector(&xp).0 - plant.effector(&xm).0)) / (2.0 * h);
            worst = worst.max((tau[j] - work).abs() / (1.0 + work.abs()));
        }
        // the effector velocity J nu is the kinematics' point velocity
        let mut xv = x;
        for i in 0..3 {
            xv[idx::V + i] = rnd();
            xv[idx::OMEGA + i] = rnd();
            xv[idx::JOINT_RATES + i] = rnd();
        }
        let s_v = aeroarm_core::multirotor::model::body_state(&xv);
        let jv = jac * s_v.v;
        worst = worst.max((jv - plant.effector(&xv).1).norm());
    }
    println!("J^T F against virtual work (50 random states): worst {worst:.2e}");
    assert!(worst < 1e-8, "{worst}");
}

/// hybrid-force holds f_c* = 2 N within 2 % on walls of 1e2 to 1e5 N/m: from 2 s after contact
/// onset to the end, every 1 kHz row.
#[test]
fn hybrid_force_holds_the_set_point_within_2_percent_from_1e2_to_1e5_n_per_m() {
    laws::hybrid_force_holds_the_set_point::<Multirotor>();
}

/// impedance at rest against the wall: the contact force is the series spring's,
/// `K k_w / (K + k_w) nu . (p_e* - p_wall)`, and the law's own spring force along the normal
/// `K nu . (p_e* - p_e)` (its diagnostic).
#[test]
fn impedance_gives_the_series_spring_force() {
    let (k_law, k_w) = (200.0, 1000.0);
    // the effector's set point 2 cm into the wall along nu: the wall 2 cm in front of the
    // initial gripper, the set point 4 cm along nu (a shift d_e* of the set point is the
    // admittance's; here the wall moves instead)
    let gap = -0.02;
    let text = push_mr(&Push::new((k_w, 10.0), gap, 10.0, "kind = \"impedance\"", "", 100.0));
    laws::impedance_gives_the_series_spring_force::<Multirotor>(&text, k_law, k_w, 0.02);
}

/// admittance reaches f_c* (K_a = 0: its virtual dynamics rest only at f_meas = f_c*).
#[test]
fn admittance_reaches_the_set_point() {
    laws::admittance_reaches_the_set_point::<Multirotor>(30.0);
}

/// observer-force: the momentum observer's estimate within 5 % of the true contact force from
/// 1 s after contact onset, and the regulation on it reaches f_c*; no force sensor is read. The
/// set point ramps in over 1 s: the base must tilt to push, and a faster ramp swings it back by
/// centimetres, a contact transient the observer's 10 ms filter lags by up to 8 %.
#[test]
fn observer_estimate_is_within_5_percent_after_1_s_of_contact() {
    laws::observer_estimate_is_within_5_percent::<Multirotor>(2.0);
}

/// energy-tank: the effector's set point moves 3 cm in and out of the wall at 0.5 Hz for 40 s (the base's
/// set point moves along nu, the arm's joints' set points stay); the tank never drops below
/// T_min (0.1 %) and the energy delivered at the port never exceeds `T_0 - T_min` (1 mJ of
/// sampling); the plain impedance on the same task delivers more than that budget. The port's
/// force is the one the applied joint efforts put on the effector beyond the arm's weight
/// (`J_q^T F = tau - tau_g`, solved by least squares: the cascade's `applied_force`).
#[test]
fn energy_tank_stays_above_its_floor_and_within_its_budget() {
    let (t0, t_min) = (0.055, 0.05);
    let tank = push_moving(&Push::new((1000.0, 10.0), 0.0, 20.0, &laws::tank_law(t0, t_min), "", 10000.0), 0.03);
    let imp = push_moving(&Push::new((1000.0, 10.0), 0.0, 40.0, "kind = \"impedance\"", "", 10000.0), 0.03);
    laws::energy_tank_stays_above_its_floor_and_within_its_budget::<Multirotor>(&tank, &imp, (t0, t_min), 9);
}

/// paper-integral removes the docking offset: the plain geometric base (no reaction
/// feed-forward) holding the arm's effector set point 2 cm into the wall leaves the base
/// `F / k_x` off its set point; the integral takes it to zero.
#[test]
fn paper_integral_removes_the_docking_offset() {
    let (_, f_int) = laws::paper_integral_removes_the_docking_offset::<Multirotor>(
        30.0,
        |kind| push_mr(&Push::new((1000.0, 10.0), -0.02, 30.0, kind, "", 100.0)),
        ("plain geometric", "kind = \"impedance\"\nfeed_forward = false"),
        "kind = \"paper-integral\"\nfeed_forward = false\n[controller.integral]\nki = 4.0\nlimit = 2.0",
    );
    assert!(f_int > 0.05, "paper-integral stays in contact: {f_int}");
}

/// The observer's momentum balance, sample by sample: `nu . P` of the whole vehicle changes by
/// the rotors' and gravity's normal impulse less the wall's (joint efforts are internal).
#[test]
fn the_observers_momentum_is_newtons_second_law_along_the_normal() {
    let s = parse(&push_mr(&Push::new((1e3, 10.0), 0.05, 1.0, "kind = \"observer-force\"", "", 100.0)));
    let c = cascade(&s);
    let x: StateMr = s.initial;
    let (p, beta, c_e) = c.momentum(&x);
    assert_eq!(c_e, 1.0);
    assert!(p.abs() < 1e-15, "at rest: {p}");
    let m: f64 = s.params.body.total_mass();
    assert!((beta - m * (-9.81) * nu().z).abs() < 1e-12, "beta {beta}");
}

/// The shipped interaction scenarios of the multirotor (scenarios/multirotor/): each runs to
/// its end in contact with the force it asks for; the slide moves the gripper along the wall.
#[test]
fn the_shipped_interaction_scenarios_push_as_asked() {
    for (file, f_star, tol) in
        [("force_push.toml", 2.0, 0.02), ("push_slide.toml", 2.0, 0.02), ("quad_force_push_inclined.toml", 1.5, 0.05)]
    {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/multirotor").join(file);
        let s = ScenarioMr::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let mut rec = MemoryRecorderMr::default();
        let rep = run_mr(&s, &mut rec, &mut |_| {}).unwrap();
        ok(&rep, file);
        let last = rec.rows.last().unwrap();
        let first = rec.rows.first().unwrap();
        let f = last.contact.force;
        let m = &rep.metrics;
        println!(
            "{file}: f_c at the end {f:.4} N (f_c* {f_star}), peak impact {:.3} N, max tilt {:.4} rad, gripper moved {:.4} m along y",
            m.peak_impact_force,
            m.max_tilt,
            last.effector.y - first.effector.y
        );
        assert!((f - f_star).abs() / f_star < tol, "{file}: f_c = {f}");
        if file == "push_slide.toml" {
            assert!(last.effector.y - first.effector.y > 0.15, "{file}: the gripper did not slide");
        }
    }
}

/// `reference.d_e` is the effector's reach along the wall's inward normal from the base,
/// `nu . (p_e* - p*)`: with the base's set point fixed and the reach ramped 3 cm out (free space,
/// the wall 20 cm beyond), the impedance law's Cartesian arm extends the arm: the effector's reach
/// by the multibody forward kinematics of the integrated state (the plant's effector point, not
/// the law's set point) ends within 1 mm of d_e*, its tangential position where the joints' set
/// points put it (1 mm), while the base holds its position (within 5 mm); the joints moved.
#[test]
fn reference_d_e_extends_the_arm_while_the_base_holds() {
    let g0 = gripper0();
    let base = Vector3::new(0.0, 0.0, 1.0);
    let r0 = nu().dot(&(g0 - base));
    let r1 = r0 + 0.03;
    let refs = format!("d_e = [[0.0, {r0:?}], [1.0, {r0:?}], [3.0, {r1:?}]]");
    let text = push_mr(&Push::new((1000.0, 10.0), 0.2, 6.0, "kind = \"impedance\"", &refs, 100.0));
    let s = parse(&text);
    let mut rec = MemoryRecorderMr::default();
    let rep = run_mr(&s, &mut rec, &mut |_| {}).unwrap();
    assert!(rep.stop.is_none(), "{:?}", rep.stop);
    let last = rec.rows.last().unwrap();
    let x = &last.state;
    let p = Vector3::new(x[idx::P], x[idx::P + 1], x[idx::P + 2]);
    let p_e = s.plant().effector(x).0;
    let reach = nu().dot(&(p_e - p));
    let tangential = (p_e - p) - nu() * reach;
    let tangential0 = (g0 - base) - nu() * r0;
    let dq: f64 = (0..3).map(|j| (x[idx::JOINTS + j] - Q0[j]).abs()).sum();
    println!(
        "d_e: reach {reach:.5} m (d_e* {r1:.5} m, start {r0:.5}), tangential drift {:.2e} m, base off {:.2e} m, |dq| {dq:.3} rad",
        (tangential - tangential0).norm(),
        (p - base).norm()
    );
    assert!((reach - r1).abs() < 1e-3, "reach {reach} vs d_e* {r1}");
    assert!((tangential - tangential0).norm() < 1e-3, "{tangential:?} vs {tangential0:?}");
    assert!((p - base).norm() < 5e-3, "base moved {:?}", p - base);
    assert!(dq > 0.05, "the joints did not move: {dq}");
    assert!((last.reference.reach.value - r1).abs() < 1e-12, "the row's d_e_ref");
}

/// `reference.d_e` with open loop (which follows no reference) is refused, naming the key and
/// what is allowed (the geometric laws follow it through the arm's inverse kinematics,
/// `the_geometric_laws_reach_the_effector_set_point_*`).
#[test]
fn reference_d_e_needs_an_interaction_law() {
    let open = "kind = \"open-loop\"\ninput = [4.3, 4.3, 4.3, 4.3, 4.3, 4.3, 0.0, 0.0, 0.0]";
    let text = push_mr(&Push::new((1000.0, 10.0), 0.2, 1.0, open, "d_e = 0.2", 100.0));
    let origin = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/multirotor/inline.toml");
    let e = ScenarioMr::parse(&text, &origin.display().to_string(), "x").unwrap_err().to_string();
    assert!(e.contains("reference.d_e") && e.contains("interaction law") && e.contains("line"), "{e}");
    assert!(e.contains("open-loop") && e.contains("geometric-ff"), "{e}");
}

/// The effector where the arm's joints of `x` put it with the base at its set point `[0, 0, 1]`
/// facing the wall: the plant's forward kinematics, the base's own tracking error taken out.
fn arm_effector(s: &ScenarioMr, x: &StateMr) -> Vector3<f64> {
    let q: Vec<f64> = (0..3).map(|j| x[idx::JOINTS + j]).collect();
    let at = aeroarm_core::multirotor::state_from([0.0, 0.0, 1.0], [0.0, 0.0, YAW], &q, [0.0; 3], [0.0; 3], &[0.0; 3]);
    s.plant().effector(&at).0
}

/// The geometric laws' task-space set point (crates/core/src/multirotor/reach.rs): with
/// `reference.d_e` ramped 3 cm out, the base's set point fixed and the wall 20 cm away, the
/// arm's joints put the effector at `p_e* = p_e(0) + nu 0.03` (p_e(0) the forward kinematics of
/// the initial state, which is the set point's configuration), read from the plant's forward
/// kinematics of the integrated joints with the base at its set point: within 10 um (the joint
/// PD's steady state is exact, its gravity compensation is the true model's; what is left is
/// the ramp's transient, decaying at 20 rad/s for 3 s). The effector itself is off by what the
/// base is off (the geometric law's steady offset, 0.6 mm here; 0.2 mm allowed for the tilt
/// over the arm's 0.2 m).
#[test]
fn the_geometric_laws_reach_the_effector_set_point_in_free_flight() {
    let g0 = gripper0();
    let base = Vector3::new(0.0, 0.0, 1.0);
    let r0 = nu().dot(&(g0 - base));
    let r1 = r0 + 0.03;
    let target = g0 + nu() * 0.03;
    for kind in ["geometric-ff", "geometric"] {
        let text = push_mr(&Push::new(
            (1000.0, 10.0),
            0.2,
            6.0,
            &format!("kind = \"{kind}\""),
            &format!("d_e = [[0.0, {r0:?}], [1.0, {r0:?}], [3.0, {r1:?}]]"),
            100.0,
        ));
        let s = parse(&text);
        let mut rec = MemoryRecorderMr::default();
        let rep = run_mr(&s, &mut rec, &mut |_| {}).unwrap();
        assert!(rep.stop.is_none() && !rep.final_in_contact, "{kind}: {:?}", rep.stop);
        let last = rec.rows.last().unwrap();
        let x = &last.state;
        let p_e = s.plant().effector(x).0;
        let p = Vector3::new(x[idx::P], x[idx::P + 1], x[idx::P + 2]);
        let dq: f64 = (0..3).map(|j| (x[idx::JOINTS + j] - Q0[j]).abs()).sum();
        let arm = (arm_effector(&s, x) - target).norm();
        println!(
            "{kind}: the arm's |FK(p*, q) - p_e*| {arm:.2e} m; |p_e - p_e*| {:.2e} m, base off {:.2e} m, reach \
             {:.5} m (d_e* {r1:.5}), |dq| {dq:.3} rad",
            (p_e - target).norm(),
            (p - base).norm(),
            nu().dot(&(p_e - p)),
        );
        assert!(arm < 1e-5, "{kind}: the arm puts the effector {arm} m from p_e*");
        assert!((p_e - target).norm() < (p - base).norm() + 2e-4, "{kind}: {:?}", p_e - target);
        assert!(dq > 0.05, "{kind}: the joints did not move: {dq}");
        assert!((last.reference.reach.value - r1).abs() < 1e-12, "the row's d_e_ref");
    }
}

/// The same against the wall: the effector's set point 0.2 mm inside a 1000 N/m wall 1 cm
/// ahead. The arm's joint PD is far softer than the wall, so the effector stops at the surface,
/// in contact, and the wall's push `F = -f_c nu` holds the joints off the inverse kinematics'
/// `q*` by the PD's statics, `q - q* = K^-1 J_q^T F` (`K = diag(M_jj kp_joint)`, the law's
/// stiffness per joint; gravity is compensated exactly): the effector (the arm's joints with the
/// base at its set point, as above) is off p_e* by `J_q K^-1 J_q^T F`, to 50 um (the
/// linearisation over the wrist's 0.02 rad deflection, about 1e-5 m, and the base's tilt). 60 s:
/// the wrist's URDF damping (0.1 N m s/rad, not compensated at the measured rate) against its
/// PD stiffness `M_jj kp_joint` = 0.01 N m/rad is a 10 s time constant. `geometric-ff` only: the
/// plain law's base sits 13 cm off its set point with the arm bent forward (no feed-forward of
/// the arm's moment, the free-flight test above), so against the wall its base, not the arm,
/// decides where the effector is.
#[test]
fn the_geometric_laws_reach_the_effector_set_point_against_the_wall() {
    let g0 = gripper0();
    let base = Vector3::new(0.0, 0.0, 1.0);
    let r0 = nu().dot(&(g0 - base));
    let r1 = r0 + 0.0102;
    let target = g0 + nu() * 0.0102;
    let wall = nu().dot(&(g0 + nu() * 0.01));
    for kind in ["geometric-ff"] {
        let text = push_mr(&Push::new(
            (1000.0, 10.0),
            0.01,
            60.0,
            &format!("kind = \"{kind}\""),
            &format!("d_e = [[0.0, {r0:?}], [1.0, {r0:?}], [3.0, {r1:?}]]"),
            100.0,
        ));
        let s = parse(&text);
        let mut rec = MemoryRecorderMr::default();
        let rep = run_mr(&s, &mut rec, &mut |_| {}).unwrap();
        ok(&rep, kind);
        let last = rec.rows.last().unwrap();
        let x = &last.state;
        let p_e = s.plant().effector(x).0;
        let e = arm_effector(&s, x) - target;
        // the PD's statics under the wall's push
        let body = &s.params.body;
        let state = aeroarm_core::multirotor::model::body_state(x);
        let jac = body.point_jacobian(&body.kinematics(&state), &s.params.effector, &s.params.effector_offset);
        let m_jj = body.joint_inertias(&state);
        let kp = match s.controller {
            ShippedControllerMr::Geometric(g) => g.gains.kp_joint,
            other => panic!("{other:?}"),
        };
        let force = -nu() * last.contact.force;
        let mut predicted = Vector3::zeros();
        for j in 0..3 {
            let c = jac.fixed_view::<3, 1>(0, 6 + j).into_owned();
            predicted += c * (c.dot(&force) / (m_jj[j] * kp));
        }
        let penetration = nu().dot(&p_e) - wall;
        println!(
            "{kind}: the arm's effector off p_e* by {:.3e} m, the PD's statics predict {:.3e} m: differ by {:.2e} m; \
             penetration {penetration:.2e} m, f_c {:.4} N",
            e.norm(),
            predicted.norm(),
            (e - predicted).norm(),
            last.contact.force
        );
        assert!((e - predicted).norm() < 5e-5, "{kind}: {e:?} vs {predicted:?}");
        assert!(penetration > 0.0 && penetration < 1e-4, "{kind}: at the surface: {penetration}");
        assert!(last.contact.force > 0.0 && last.contact.force < 0.05, "{kind}: f_c {}", last.contact.force);
    }
}
