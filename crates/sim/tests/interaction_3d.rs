//! The six interaction laws on the 3-D plant (crates/core/src/interaction/, one generic law per
//! kind over the contact frame, `interaction::frame`): each law's defining property on a wall
//! that is neither vertical nor facing x (its inward normal yawed 20 deg about z and inclined
//! 10 deg from the horizontal), and each law's planar restriction (a planar scenario and its 3-D
//! conversion, `aeroarm convert`) equal to the planar law to 1e-9, row by row. The properties
//! are written once over the family in tests/laws/ (the multirotor's tests/interaction_mr.rs
//! runs the same checks); this file states the 3-D pushes.

mod common;
mod laws;

use aeroarm_core::control::Diagnostics;
use aeroarm_core::family::Spatial;
use aeroarm_core::spatial::model::Plant3;
use aeroarm_core::spatial::{attitude, to_planar};
use aeroarm_sim::runner::{Recorder, RunReport};
use aeroarm_sim::spatial::{run3, Row3, Scenario3};
use common::{shipped, simulate};
use laws::{nu, Push, PushFamily, YAW};
use nalgebra::Vector3;

impl PushFamily for Spatial {
    type Scenario = Scenario3;
    type Port = Plant3;
    const FORCE_GAP: f64 = 0.1;
    const HOLD: &'static str = "d_e = 0.05\n";
    fn force_law(kind: &str, _table: &str) -> String {
        format!("kind = \"{kind}\"")
    }
    /// A 3-D push: the UAV hovering at `[0, 0, 1]` facing the wall (yaw 20 deg), the wall `gap`
    /// m along nu from the effector at d_e = 0.05 m, the arm's d_m and d_l held at 0.
    fn push(p: &Push) -> String {
        format!(
            r#"duration = {duration:?}
[plant]
model = "full-3d"
[initial]
q = [0.0, 0.0, 1.0, 0.0, 0.0, {YAW:?}, 0.0, 0.0, 0.05]
{contact}[controller]
{controller}
[reference]
x = 0.0
y = 0.0
z = 1.0
yaw = {YAW:?}
d_m = 0.0
d_l = 0.0
{tail}"#,
            duration = p.duration,
            contact = p.contact(effector_at(0.05) + nu() * p.gap),
            controller = p.controller,
            tail = p.tail(),
        )
    }
    fn parse(text: &str) -> Scenario3 {
        Scenario3::parse(text, "test.toml", "test").unwrap_or_else(|e| panic!("{e}"))
    }
    fn run_into(s: &Scenario3, rec: &mut dyn Recorder<Row3>) -> RunReport<Spatial> {
        run3(s, rec, &mut |_| {}).unwrap()
    }
    fn t(r: &Row3) -> f64 {
        r.t
    }
    fn diagnostics(r: &Row3) -> &Diagnostics {
        &r.control.diagnostics
    }
    fn base(r: &Row3) -> Vector3<f64> {
        Vector3::new(r.q[0], r.q[1], r.q[2])
    }
    fn port(s: &Scenario3) -> Plant3 {
        s.plant()
    }
    /// `F = R f_applied - m g e_z`: the arm's force on the effector less the weight it
    /// compensates (Table I: m = 0.1 kg).
    fn power(plant: &Plant3, r: &Row3) -> f64 {
        let rot = attitude(&r.state).to_rotation_matrix();
        let u = &r.applied;
        let force = rot * Vector3::new(u.f_e, u.f_l, u.f_m) - Vector3::new(0.0, 0.0, 0.1 * 9.81);
        force.dot(&plant.effector(&r.state).1)
    }
}

/// The effector's position with the UAV at `[0, 0, 1]`, heading 20 deg, level, d_m = 0, d_e =
/// `d_e` (Table I: r = 0.15 m, h = 0).
fn effector_at(d_e: f64) -> Vector3<f64> {
    Vector3::new(0.0, 0.0, 1.0) + Vector3::new(YAW.cos(), YAW.sin(), 0.0) * (0.15 + d_e)
}

/// hybrid-force holds f_c* = 2 N within 2 % on walls of 1e2 to 1e5 N/m: from 2 s after contact
/// onset to the end, every 1 kHz row.
#[test]
fn hybrid_force_holds_the_set_point_within_2_percent_from_1e2_to_1e5_n_per_m() {
    laws::hybrid_force_holds_the_set_point::<Spatial>();
}

/// The extension d_e* that puts the effector's set point 2 cm into the wall along nu, the wall
/// `gap` m beyond the effector at d_e = 0.05 m: `nu . (p_e*(d_e*) - p_wall) = 0.02`.
fn two_cm_in(gap: f64) -> f64 {
    let c_e = nu().dot(&Vector3::new(YAW.cos(), YAW.sin(), 0.0));
    0.05 + (gap + 0.02) / c_e
}

/// impedance at rest against the wall: the contact force is the series spring's,
/// `K k_w / (K + k_w) (nu . p_e* - wall)`, and the law's own spring force along the normal at the
/// measured effector position `K nu . (p_e* - p_e)`.
#[test]
fn impedance_gives_the_series_spring_force() {
    let (k_law, k_w) = (200.0, 1000.0);
    let gap = 0.05;
    let d_star = two_cm_in(gap);
    // the link's mass 0 (plant and model): the law compensates the effector's weight only, and
    // an uncompensated link weight moves the balance along an inclined normal (below)
    let refs = format!("d_e = [[0.0, 0.05], [5.0, 0.05], [15.0, {d_star:?}]]");
    let text = Spatial::push(&Push::new((k_w, 10.0), gap, 30.0, "kind = \"impedance\"", &refs, 100.0))
        .replace("model = \"full-3d\"", "model = \"full-3d\"\nlink_mass = 0.0");
    laws::impedance_gives_the_series_spring_force::<Spatial>(&text, k_law, k_w, 0.02);
}

/// admittance reaches f_c* (K_a = 0: its virtual dynamics rest only at f_meas = f_c*).
#[test]
fn admittance_reaches_the_set_point() {
    laws::admittance_reaches_the_set_point::<Spatial>(60.0);
}

/// observer-force: the momentum observer's estimate within 5 % of the true contact force from
/// 1 s after contact onset, and the regulation on it reaches f_c*; no force sensor is read.
#[test]
fn observer_estimate_is_within_5_percent_after_1_s_of_contact() {
    laws::observer_estimate_is_within_5_percent::<Spatial>(1.2);
}

/// energy-tank: the set point oscillates 3 cm in and out of the wall at 0.5 Hz; the tank never
/// drops below T_min and the energy delivered at the port never exceeds `T_0 - T_min` (the
/// storage starts with the spring at rest), within 1 mJ of sampling. The port's force is
/// `F = R f_applied - m g e_z` (the arm's force on the effector less the weight it compensates).
#[test]
fn energy_tank_stays_above_its_floor_and_within_its_budget() {
    let (t0, t_min) = (0.07, 0.05);
    let d_touch = 0.05 + 0.0; // the wall at the effector's initial position
    let refs = format!("d_e = {{ offset = {d_touch:?}, amplitude = 0.03, frequency = 0.5 }}");
    let text = Spatial::push(&Push::new((1000.0, 10.0), 0.0, 20.0, &laws::tank_law(t0, t_min), &refs, 10000.0));
    let imp = text
        .replace("kind = \"energy-tank\"", "kind = \"impedance\"")
        .replace("[controller.energy_tank]", "[controller.impedance]")
        .replace(&format!("tank_initial = {t0:?}\ntank_min = {t_min:?}"), "");
    laws::energy_tank_stays_above_its_floor_and_within_its_budget::<Spatial>(&text, &imp, (t0, t_min), 5);
}

/// paper-integral removes the docking offset the small-body force leaves (the paper's law ends
/// centimetres past p*): docking on the wall with the set point 2 cm in.
#[test]
fn paper_integral_removes_the_docking_offset() {
    let gap = 0.05;
    let refs = format!("d_e = [[0.0, 0.05], [5.0, 0.05], [15.0, {:?}]]", two_cm_in(gap));
    laws::paper_integral_removes_the_docking_offset::<Spatial>(
        60.0,
        |kind| Spatial::push(&Push::new((1000.0, 10.0), gap, 60.0, kind, &refs, 100.0)),
        ("paper", "kind = \"paper\""),
        "kind = \"paper-integral\"\n[controller.integral]\nki = 4.0",
    );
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
        let (rows3, rep3) = Spatial::run_text(&converted);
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
