//! `energy-tank` (crates/core/src/interaction/energy_tank.rs) on the full model: it docks on the
//! nominal wall, its tank never empties, and the energy balance at the effector's port shows the
//! law passive: along the recorded (continuous) trajectory it never delivers more energy than its
//! storage held at the start, while the plain impedance on the same task does.

use aeroarm_core::interaction::{EnergyTank, EnergyTankGains};
use aeroarm_sim::runner::{run, MemoryRecorder, Row, RunReport};
use aeroarm_sim::scenario::Scenario;
use nalgebra::Vector2;

const EFFECTOR_MASS: f64 = 0.1;
const G: f64 = 9.81;

fn shipped() -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/energy_tank.toml"))
        .unwrap()
}

fn simulate(text: &str) -> (Scenario, Vec<Row>, RunReport) {
    let s = Scenario::parse(text, "test", "test").unwrap();
    let mut rec = MemoryRecorder::default();
    let rep = run(&s, &mut rec, &mut |_| {}).unwrap();
    (s, rec.rows, rep)
}

/// The force the arm puts on the effector beyond its weight's compensation,
/// `R(theta) [f_e, f_m] - [0, m g]`, from the recorded applied inputs \[N\].
fn port_force(row: &Row) -> Vector2<f64> {
    let (s, c) = row.state[2].sin_cos();
    let (fe, fm) = (row.applied.f_e, row.applied.f_m);
    Vector2::new(c * fe - s * fm, s * fe + c * fm - EFFECTOR_MASS * G)
}

/// Running energy delivered at the effector's port, `int F . dp_e` (trapezoid over the rows).
fn port_energy(rows: &[Row]) -> Vec<f64> {
    let mut w = vec![0.0];
    for pair in rows.windows(2) {
        let dp = Vector2::from(pair[1].effector) - Vector2::from(pair[0].effector);
        let f = (port_force(&pair[0]) + port_force(&pair[1])) * 0.5;
        w.push(w.last().unwrap() + f.dot(&dp));
    }
    w
}

/// Energy absorbed by the wall at the contact port, `int f_c d(delta)/dt dt`.
fn wall_energy(rows: &[Row]) -> f64 {
    rows.windows(2)
        .map(|p| {
            0.5 * (p[0].contact.force + p[1].contact.force) * (p[1].contact.penetration - p[0].contact.penetration)
        })
        .sum()
}

#[test]
fn energy_tank_docks_on_the_nominal_wall_with_the_impedance_force() {
    let (_, rows, rep) = simulate(&shipped());
    assert!(rep.stop.is_none(), "status: {:?}", rep.stop);
    assert!(rep.final_in_contact, "not in contact at the end");
    let last = rows.last().unwrap();
    // the tank paid for the whole task: the force is the impedance's series value 3.33 N
    let series = 200.0 * 1000.0 / 1200.0 * (last.reference.x.value + 0.15 + last.reference.d_e.value - 1.1);
    let f_c = last.contact.force;
    assert!((f_c - series).abs() < 0.02 * series, "f_c = {f_c}, series = {series}");
    let t_min = rows.iter().map(|r| r.control.diagnostics.tank_energy).fold(f64::INFINITY, f64::min);
    eprintln!("docking: f_c = {f_c:.4} N (series {series:.4}), lowest tank {t_min:.4} J");
    assert!(t_min >= EnergyTankGains::DEFAULT.tank_min, "tank fell to {t_min}");
}

/// At rest with the effector on the wall's surface, the set point oscillates 3 cm in and out of
/// the wall (d_e* = 0.20 + 0.03 sin(pi t), x* = 0.75: the effector starts at its set point, V(0) = 0),
/// and the tank starts 20 mJ above its floor (T_0 = 0.07 J, T_min = 0.05 J).
fn oscillating(kind: &str) -> String {
    shipped()
        .replace("kind = \"energy-tank\"", &format!("kind = \"{kind}\""))
        .replace("duration = 60.0", "duration = 40.0")
        .replace("q = [0.0, 1.0, 0.0, 0.0, 0.05]", "q = [0.75, 1.0, 0.0, 0.0, 0.20]")
        .replace("x = [[2.0, 0.0], [17.0, 0.75]]", "x = 0.75")
        .replace(
            "d_e = [[0.0, 0.05], [30.0, 0.05], [40.0, 0.22]]",
            "d_e = { offset = 0.20, amplitude = 0.03, frequency = 0.5 }",
        )
        .replace("output_rate = 100.0", "output_rate = 10000.0")
        .replace("tank_initial = 0.5", "tank_initial = 0.07")
}

#[test]
fn with_the_set_point_moving_the_tank_never_empties_and_the_port_stays_passive() {
    let g = EnergyTankGains { tank_initial: 0.07, ..EnergyTankGains::DEFAULT };
    let (scn, rows, rep) = simulate(&oscillating("energy-tank"));
    assert!(rep.stop.is_none(), "{:?}", rep.stop);
    // H_0 = T_0 + V(p_e(0) - p_e*(0)): the law's storage at the start
    let law = EnergyTank { paper: aeroarm_core::control::ShippedController::laws(&controller(&scn)), gains: g };
    let r0 = &rows[0];
    let p_star0 = Vector2::new(r0.reference.x.value + 0.15 + r0.reference.d_e.value, r0.reference.y.value);
    let h0 = g.tank_initial + law.spring_energy(Vector2::from(r0.effector) - p_star0);
    let tank: Vec<f64> = rows.iter().map(|r| r.control.diagnostics.tank_energy).collect();
    let lowest = tank.iter().copied().fold(f64::INFINITY, f64::min);
    let w = port_energy(&rows);
    let w_max = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let w_end = *w.last().unwrap();
    let e_wall = wall_energy(&rows);

    let (_, rows_i, rep_i) = simulate(&oscillating("impedance"));
    assert!(rep_i.stop.is_none());
    let w_i = port_energy(&rows_i).into_iter().fold(f64::NEG_INFINITY, f64::max);
    let e_wall_i = wall_energy(&rows_i);
    eprintln!(
        "H_0 = {h0:.4} J; energy-tank: lowest tank {lowest:.4} J, port energy max {w_max:.4} J end {w_end:.4} J, \
         wall absorbed {e_wall:.4} J; impedance: port energy max {w_i:.4} J, wall absorbed {e_wall_i:.4} J"
    );
    // the tank is used (the moving set point drains it to its floor) but never empties
    assert!(lowest < g.tank_min + 1e-3, "the tank was not exercised: lowest {lowest}");
    // never below the floor, exactly (the floor step pays the sampled exchange's deficit from
    // the spring)
    assert!(lowest >= g.tank_min, "the tank fell to {lowest:e} J, {:e} J under T_min", g.tank_min - lowest);
    // passivity at the port: H = T + V >= T_min, so the law can deliver at most H_0 - T_min
    // (1 mJ for what the sampled observer and the rows' quadrature miss)
    let budget = h0 - g.tank_min;
    assert!(w_max <= budget + 1e-3, "delivered {w_max} J > H_0 - T_min = {budget} J");
    // at the contact port: the wall absorbed what the effector port delivered, less what the
    // effector and the UAV kept (not bounded by the law alone: the UAV's loop could feed it too);
    // here it stays within the same budget
    assert!(e_wall <= budget + 1e-3, "the wall absorbed {e_wall} J > {budget} J");
    // the same task without the tank delivers more, and keeps delivering: the bound is the tank's doing
    assert!(w_i > 1.5 * budget, "impedance delivered only {w_i} J (budget {budget} J)");
}

fn controller(scn: &Scenario) -> aeroarm_core::control::ShippedController {
    scn.model().controller
}
