//! `impedance` (crates/core/src/interaction/impedance.rs) on the full model: it docks on the
//! nominal wall, and its defining property, the steady contact force of a Cartesian spring.

mod common;

use aeroarm_sim::runner::Row;
use common::{shipped, simulate};

/// The law's set point x_e* = x* + r + d_e* at a row (scenarios/impedance.toml: r = 0.15).
fn x_e_star(row: &Row) -> f64 {
    row.reference.x.value + 0.15 + row.reference.d_e.value
}

#[test]
fn impedance_docks_on_the_nominal_wall() {
    let (rows, rep) = simulate(&shipped("impedance.toml"));
    assert!(rep.stop.is_none(), "status: {:?}", rep.stop);
    assert!(rep.final_in_contact, "not in contact at the end");
    let last = rows.last().unwrap();
    assert!(last.contact.force > 1.0, "f_c = {}", last.contact.force);
    // the arm forces stay inside the law's Prop. 1-style bound
    assert!(rep.metrics.max_arm_force < 0.98 + std::f64::consts::SQRT_2 * 5.0 + 0.5, "{}", rep.metrics.max_arm_force);
}

#[test]
fn steady_force_is_the_spring_force_in_series_with_the_wall() {
    // Nominal wall k_w = 1000 N/m, K = 200 N/m, set point 2 cm into the wall. What is tested, at
    // the end of the run (20 s after the set point stopped), within 2 %:
    // (a) the measured contact force equals the law's spring force K (x_e* - x_e) at the measured
    //     effector position (the impedance is what the wall feels);
    // (b) it equals the series combination K k_w / (K + k_w) (x_e* - x_wall) (3.33 N);
    // and the UAV does not hold x*: the force does not depend on its offset.
    let (rows, _) = simulate(&shipped("impedance.toml"));
    let last = rows.last().unwrap();
    let (k, kw, wall) = (200.0, 1000.0, 1.1);
    let f_c = last.contact.force;
    let spring = k * (x_e_star(last) - last.effector[0]);
    assert!((f_c - spring).abs() < 0.02 * spring, "f_c = {f_c}, K (x_e* - x_e) = {spring}");
    let series = k * kw / (k + kw) * (x_e_star(last) - wall);
    eprintln!("f_c = {f_c:.4} N, K (x_e* - x_e) = {spring:.4} N, series = {series:.4} N, x = {:.4}", last.state[0]);
    assert!((f_c - series).abs() < 0.02 * series, "f_c = {f_c}, series = {series}");
    assert!(
        (last.state[0] - 0.75).abs() > 0.03,
        "the UAV holds x* ({}): the test would not show independence",
        last.state[0]
    );
    // at rest
    assert!(last.state.fixed_rows::<5>(5).amax() < 1e-3, "{:?}", last.state);
}

#[test]
fn on_a_stiff_wall_the_force_is_k_times_the_overlap() {
    // k_w = 1e5 N/m (100 times the nominal): the effector barely penetrates, and the force is
    // K (x_e* - x_wall) within 2 % (the series factor k_w / (K + k_w) = 0.998). Halving K halves it (within
    // the 5 N force limit: K = 400 would saturate at 5 N).
    let stiff = shipped("impedance.toml")
        .replace("stiffness = 1000.0", "stiffness = 1.0e5")
        .replace("damping = 10.0", "damping = 100.0");
    for k in [100.0, 200.0] {
        let text = stiff.replace("stiffness = 200.0", &format!("stiffness = {k:.1}"));
        let (rows, rep) = simulate(&text);
        assert!(rep.stop.is_none() && rep.final_in_contact, "K = {k}: {:?}", rep.stop);
        let last = rows.last().unwrap();
        let want = k * (x_e_star(last) - 1.1);
        let f_c = last.contact.force;
        eprintln!("stiff wall, K = {k}: f_c = {f_c:.4} N, K (x_e* - x_wall) = {want:.4} N");
        assert!((f_c - want).abs() < 0.02 * want, "K = {k}: f_c = {f_c}, K (x_e* - x_wall) = {want}");
    }
}

#[test]
fn the_paper_arm_law_on_the_same_task_gives_another_force() {
    // Control: the paper's joint-space arm law on the same set point pushes with a force set by
    // the UAV's offset and eps_m's nested saturation, not 3.33 N; the impedance result above is the
    // law's doing, not the task's.
    let (rows, rep) = simulate(&shipped("impedance.toml").replace("kind = \"impedance\"", "kind = \"paper\""));
    assert!(rep.stop.is_none());
    let f_c = rows.last().unwrap().contact.force;
    assert!((f_c - 3.333).abs() > 0.5, "paper law f_c = {f_c}");
}
