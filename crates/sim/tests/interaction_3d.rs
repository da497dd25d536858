//! The six interaction laws on the 3-D plant (crates/core/src/interaction/, one generic law per
//! kind over the contact frame, `interaction::frame`): each law's defining property on a wall
//! that is neither vertical nor facing x (its inward normal yawed 20 deg about z and inclined
//! 10 deg from the horizontal), and each law's planar restriction (a planar scenario and its 3-D
//! conversion, `aeroarm convert`) equal to the planar law to 1e-9, row by row.

mod common;

use aeroarm_core::spatial::{attitude, to_planar};
use aeroarm_sim::runner::Recorder;
use aeroarm_sim::spatial::{run3, MemoryRecorder3, Row3, RunReport3, Scenario3};
use common::{shipped, simulate};
use nalgebra::Vector3;

const YAW: f64 = 20.0 * std::f64::consts::PI / 180.0;
const INCLINE: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// The wall's inward unit normal nu (into the wall): horizontal heading 20 deg, tilted 10 deg up.
fn nu() -> Vector3<f64> {
    Vector3::new(INCLINE.cos() * YAW.cos(), INCLINE.cos() * YAW.sin(), INCLINE.sin())
}

/// The effector's position with the UAV at `[0, 0, 1]`, heading 20 deg, level, d_m = 0, d_e =
/// `d_e` (Table I: r = 0.15 m, h = 0).
fn effector_at(d_e: f64) -> Vector3<f64> {
    Vector3::new(0.0, 0.0, 1.0) + Vector3::new(YAW.cos(), YAW.sin(), 0.0) * (0.15 + d_e)
}

fn v(x: Vector3<f64>) -> String {
    format!("[{:?}, {:?}, {:?}]", x.x, x.y, x.z)
}

/// A 3-D push: the UAV hovering at `[0, 0, 1]` facing the wall (yaw 20 deg), the wall `gap` m
/// along nu from the effector at d_e = 0.05 m; `controller` the `[controller]` body after
/// `kind`, `reference` the extra `[reference]` lines, rows at `rate` Hz.
fn push3(
    stiffness: f64,
    damping: f64,
    gap: f64,
    duration: f64,
    controller: &str,
    reference: &str,
    rate: f64,
) -> String {
    let point = effector_at(0.05) + nu() * gap;
    format!(
        r#"duration = {duration:?}
[plant]
model = "full-3d"
[initial]
q = [0.0, 0.0, 1.0, 0.0, 0.0, {YAW:?}, 0.0, 0.0, 0.05]
[contact]
model = "kelvin-voigt"
wall_point = {point}
wall_normal = {normal}
stiffness = {stiffness:?}
damping = {damping:?}
[controller]
{controller}
[reference]
x = 0.0
y = 0.0
z = 1.0
yaw = {YAW:?}
d_m = 0.0
d_l = 0.0
{reference}
[sim]
step = 1e-4
output_rate = {rate:?}
[limits]
ground_z = 0.0
max_tilt = 1.0
"#,
        point = v(point),
        normal = v(-nu()),
    )
}

fn run(text: &str) -> (Vec<Row3>, RunReport3) {
    let s = Scenario3::parse(text, "test.toml", "test").unwrap_or_else(|e| panic!("{e}"));
    let mut rec = MemoryRecorder3::default();
    let rep = run3(&s, &mut rec, &mut |_| {}).unwrap();
    (rec.rows, rep)
}

fn ok(rep: &RunReport3, what: &str) {
    assert!(rep.stop.is_none(), "{what}: stopped {:?}", rep.stop);
    assert!(rep.final_in_contact, "{what}: not in contact at the end");
}

/// hybrid-force holds f_c* = 2 N within 2 % on walls of 1e2 to 1e5 N/m: from 2 s after contact
/// onset to the end, every 1 kHz row.
#[test]
fn hybrid_force_holds_the_set_point_within_2_percent_from_1e2_to_1e5_n_per_m() {
    let f = 2.0;
    for (k, b) in [(1e2, 10.0), (1e3, 10.0), (1e4, 10.0), (1e5, 10.0), (1e5, 0.0)] {
        let text = push3(
            k,
            b,
            0.1,
            8.0,
            "kind = \"hybrid-force\"",
            "d_e = 0.05\nf_c = [[0.0, 0.0], [1.0, 0.0], [1.2, 2.0]]",
            1000.0,
        );
        let (rows, rep) = run(&text);
        ok(&rep, &format!("k = {k}"));
        let onset = rows.iter().find(|r| r.contact.force > 0.0).expect("no contact").t;
        let worst =
            rows.iter().filter(|r| r.t >= onset + 2.0).map(|r| (r.contact.force - f).abs() / f).fold(0.0, f64::max);
        println!(
            "hybrid-force k = {k:e} b = {b}: onset {onset:.3} s, max |f_c - f_c*| / f_c* from onset + 2 s: {worst:.2e}"
        );
        assert!(worst <= 0.02, "k = {k}, b = {b}: {worst}");
    }
}

/// impedance at rest against the wall: the contact force is the series spring's,
/// `K k_w / (K + k_w) (nu . p_e* - wall)`, and the law's own spring force along the normal at the
/// measured effector position `K nu . (p_e* - p_e)`.
#[test]
fn impedance_gives_the_series_spring_force() {
    let (k_law, k_w) = (200.0, 1000.0);
    // the set point 2 cm into the wall along nu: d_e* with nu . (p_e*(d_e*) - p_wall) = 0.02
    let c_e = nu().dot(&Vector3::new(YAW.cos(), YAW.sin(), 0.0));
    let gap = 0.05;
    let d_star = 0.05 + (gap + 0.02) / c_e;
    // the link's mass 0 (plant and model): the law compensates the effector's weight only, and
    // an uncompensated link weight moves the balance along an inclined normal (below)
    let text = push3(
        k_w,
        10.0,
        gap,
        30.0,
        "kind = \"impedance\"",
        &format!("d_e = [[0.0, 0.05], [5.0, 0.05], [15.0, {d_star:?}]]"),
        100.0,
    )
    .replace("model = \"full-3d\"", "model = \"full-3d\"\nlink_mass = 0.0");
    let (rows, rep) = run(&text);
    ok(&rep, "impedance");
    let last = rows.last().unwrap();
    let series = k_law * k_w / (k_law + k_w) * 0.02;
    let law_spring = last.control.diagnostics.f_c_estimate;
    let f = last.contact.force;
    println!("impedance: f_c = {f:.4} N, series spring {series:.4} N, K nu.(p_e* - p_e) = {law_spring:.4} N");
    assert!((f - series).abs() / series < 0.005, "f_c = {f}, series {series}");
    assert!((f - law_spring).abs() < 1e-3, "f_c = {f}, the law's spring {law_spring}");
}

/// admittance reaches f_c* (K_a = 0: its virtual dynamics rest only at f_meas = f_c*).
#[test]
fn admittance_reaches_the_set_point() {
    let text = push3(
        5000.0,
        10.0,
        0.1,
        60.0,
        "kind = \"admittance\"",
        "d_e = 0.05\nf_c = [[0.0, 0.0], [1.0, 0.0], [1.2, 3.0]]",
        100.0,
    );
    let (rows, rep) = run(&text);
    ok(&rep, "admittance");
    let f = rows.last().unwrap().contact.force;
    println!("admittance: f_c at 60 s = {f:.4} N (f_c* = 3 N)");
    assert!((f - 3.0).abs() < 0.03, "f_c = {f}");
}

/// observer-force: the momentum observer's estimate within 5 % of the true contact force from
/// 1 s after contact onset, and the regulation on it reaches f_c*; no force sensor is read.
#[test]
fn observer_estimate_is_within_5_percent_after_1_s_of_contact() {
    for k in [1e3, 1e5] {
        let text = push3(
            k,
            10.0,
            0.1,
            8.0,
            "kind = \"observer-force\"",
            "d_e = 0.05\nf_c = [[0.0, 0.0], [1.0, 0.0], [1.2, 2.0]]",
            1000.0,
        );
        let (rows, rep) = run(&text);
        ok(&rep, "observer-force");
        let onset = rows.iter().find(|r| r.contact.force > 0.0).expect("no contact").t;
        let mut worst = 0.0f64;
        let mut worst_k = 0.0f64;
        for r in rows.iter().filter(|r| r.t >= onset + 1.0) {
            let est = r.control.diagnostics.f_c_estimate;
            worst = worst.max((est - r.contact.force).abs() / r.contact.force);
            worst_k = worst_k.max((r.control.diagnostics.stiffness_estimate - k).abs() / k);
        }
        let f = rows.last().unwrap().contact.force;
        println!("observer-force k = {k:e}: max |f_hat - f_c| / f_c {worst:.2e}, max |k_hat - k| / k {worst_k:.2e}, f_c at the end {f:.4} N");
        assert!(worst < 0.05, "k = {k}: {worst}");
        assert!(worst_k < 0.02, "k = {k}: stiffness {worst_k}");
        assert!((f - 2.0).abs() < 0.04, "k = {k}: f_c = {f}");
    }
}

/// The port energy `int F . p_e_dot dt` with `F = R f_applied - m g e_z` (the arm's force on the
/// effector less the weight it compensates), trapezoid over the rows, and the tank's lowest level.
struct Port {
    plant: aeroarm_core::spatial::model::Plant3,
    last: Option<(f64, f64)>,
    energy: f64,
    peak: f64,
    tank_min: f64,
    rows: u64,
}

impl Port {
    fn new(s: &Scenario3) -> Self {
        Port { plant: s.plant(), last: None, energy: 0.0, peak: 0.0, tank_min: f64::NAN, rows: 0 }
    }
}

impl Recorder<Row3> for Port {
    fn record(&mut self, r: &Row3) -> std::io::Result<()> {
        let rot = attitude(&r.state).to_rotation_matrix();
        let u = &r.applied;
        let force = rot * Vector3::new(u.f_e, u.f_l, u.f_m) - Vector3::new(0.0, 0.0, 0.1 * 9.81);
        let (_, v_e) = self.plant.effector(&r.state);
        let power = force.dot(&v_e);
        if let Some((t0, p0)) = self.last {
            self.energy += 0.5 * (power + p0) * (r.t - t0);
        }
        self.peak = self.peak.max(self.energy);
        self.last = Some((r.t, power));
        let tank = r.control.diagnostics.tank_energy;
        self.tank_min = if self.rows == 0 { tank } else { self.tank_min.min(tank) };
        self.rows += 1;
        Ok(())
    }
}

/// energy-tank: the set point oscillates 3 cm in and out of the wall at 0.5 Hz; the tank never
/// drops below T_min and the energy delivered at the port never exceeds `T_0 - T_min` (the
/// storage starts with the spring at rest), within 1 mJ of sampling.
#[test]
fn energy_tank_stays_above_its_floor_and_within_its_budget() {
    let (t0, t_min) = (0.07, 0.05);
    let d_touch = 0.05 + 0.0; // the wall at the effector's initial position
    let text = push3(
        1000.0,
        10.0,
        0.0,
        20.0,
        &format!("kind = \"energy-tank\"\n[controller.energy_tank]\ntank_initial = {t0:?}\ntank_min = {t_min:?}"),
        &format!("d_e = {{ offset = {d_touch:?}, amplitude = 0.03, frequency = 0.5 }}"),
        10000.0,
    );
    let s = Scenario3::parse(&text, "test.toml", "test").unwrap_or_else(|e| panic!("{e}"));
    let mut port = Port::new(&s);
    let rep = run3(&s, &mut port, &mut |_| {}).unwrap();
    assert!(rep.stop.is_none(), "{:?}", rep.stop);
    let budget = t0 - t_min;
    println!(
        "energy-tank: lowest tank {:.5} J (floor {t_min}), port energy peak {:.5} J, end {:.5} J (budget {budget:.4} J)",
        port.tank_min, port.peak, port.energy
    );
    // the floor binds (the tank was exercised) and holds exactly: the floor step pays the
    // sampled exchange's deficit from the spring
    assert!(port.tank_min < t_min + 1e-3, "the tank was not exercised: {}", port.tank_min);
    assert!(port.tank_min >= t_min, "tank {:e} J, {:e} J under T_min", port.tank_min, t_min - port.tank_min);
    assert!(port.peak <= budget + 1e-3, "port energy {} > {budget}", port.peak);
    // the tank is what limits it: the plain impedance on the same task delivers more
    let imp = text
        .replace("kind = \"energy-tank\"", "kind = \"impedance\"")
        .replace("[controller.energy_tank]", "[controller.impedance]")
        .replace(&format!("tank_initial = {t0:?}\ntank_min = {t_min:?}"), "");
    let s = Scenario3::parse(&imp, "test.toml", "test").unwrap_or_else(|e| panic!("{e}"));
    let mut port_imp = Port::new(&s);
    run3(&s, &mut port_imp, &mut |_| {}).unwrap();
    println!("impedance on the same task: port energy peak {:.5} J", port_imp.peak);
    assert!(port_imp.peak > budget + 5e-3, "the task must need more than the budget: {}", port_imp.peak);
}

/// paper-integral removes the docking offset the small-body force leaves (the paper's law ends
/// centimetres past p*): docking on the wall with the set point 2 cm in.
#[test]
fn paper_integral_removes_the_docking_offset() {
    let c_e = nu().dot(&Vector3::new(YAW.cos(), YAW.sin(), 0.0));
    let gap = 0.05;
    let d_star = 0.05 + (gap + 0.02) / c_e;
    let refs = format!("d_e = [[0.0, 0.05], [5.0, 0.05], [15.0, {d_star:?}]]");
    let offset = |kind: &str| {
        let (rows, rep) = run(&push3(1000.0, 10.0, gap, 60.0, kind, &refs, 100.0));
        ok(&rep, kind);
        let last = rows.last().unwrap();
        let e = Vector3::new(last.q[0], last.q[1], last.q[2] - 1.0).norm();
        (e, last.contact.force)
    };
    let (paper, f_paper) = offset("kind = \"paper\"");
    let (integral, f_int) = offset("kind = \"paper-integral\"\n[controller.integral]\nki = 4.0");
    println!("docking at 60 s: |p - p*| paper {paper:.4} m (f_c {f_paper:.3} N), paper-integral {integral:.2e} m (f_c {f_int:.3} N)");
    assert!(paper > 0.01, "the paper's law has an offset to remove: {paper}");
    assert!(integral < 2e-3, "paper-integral: {integral}");
}

/// Each law's planar restriction: the shipped planar scenario of the law and its 3-D conversion,
/// run to `duration`, agree row by row to 1e-9 (state through `to_planar`, contact force, the
/// law's diagnostics), and nothing leaves the plane.
#[test]
fn every_laws_planar_restriction_is_the_planar_law() {
    for (file, duration) in [
        ("docking_integral.toml", 45.0),
        ("impedance.toml", 45.0),
        ("energy_tank.toml", 45.0),
        ("admittance.toml", 50.0),
        ("hybrid_force.toml", 40.0),
        ("observer_force.toml", 40.0),
    ] {
        let text = shipped(file).replace("duration = 60.0", &format!("duration = {duration:?}"));
        let converted = aeroarm_sim::spatial::convert::planar_to_3d(&text, file, "p").unwrap_or_else(|e| panic!("{e}"));
        let (rows3, rep3) = run(&converted);
        let (rows, rep) = simulate(&text);
        assert_eq!(rows.len(), rows3.len(), "{file}");
        assert!(rep.metrics.contact_onsets > 0, "{file}: the run reaches the wall");
        assert_eq!(rep.metrics.contact_onsets, rep3.metrics.contact_onsets, "{file}");
        let mut worst = 0.0f64;
        for (a, b) in rows.iter().zip(&rows3) {
            let p = to_planar(&b.state);
            for i in 0..10 {
                worst = worst.max((a.state[i] - p[i]).abs());
            }
            worst = worst.max((a.contact.force - b.contact.force).abs());
            worst = worst.max((a.applied.f_e - b.applied.f_e).abs()).max((a.applied.f_m - b.applied.f_m).abs());
            for (x, y) in [
                (a.control.diagnostics.f_c_estimate, b.control.diagnostics.f_c_estimate),
                (a.control.diagnostics.tank_energy, b.control.diagnostics.tank_energy),
                (a.control.diagnostics.d_e_command, b.control.diagnostics.d_e_command),
            ] {
                assert_eq!(x.is_nan(), y.is_nan(), "{file} t = {}", a.t);
                if x.is_finite() {
                    worst = worst.max((x - y).abs());
                }
            }
            assert_eq!((b.applied.flap_y, b.applied.f_l), (0.0, 0.0), "{file} t = {}: out of the plane", b.t);
        }
        println!("{file} to t = {duration} s: worst difference {worst:.2e}");
        assert!(worst < 1e-9, "{file}: {worst:e}");
    }
}
