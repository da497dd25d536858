//! Numerical edge cases: starting inside the wall, contact chatter, extreme stiffness, and a soak
//! of repeated docking-and-release cycles without drift.

use aeroarm_sim::runner::{run, MemoryRecorder, Row};
use aeroarm_sim::scenario::Scenario;

fn simulate(text: &str) -> (Vec<Row>, aeroarm_sim::runner::RunReport) {
    let s = Scenario::parse(text, "test", "test").unwrap();
    let mut rec = MemoryRecorder::default();
    let rep = run(&s, &mut rec, &mut |_| {}).unwrap();
    (rec.rows, rep)
}

#[test]
fn starting_inside_the_wall_pushes_out_and_settles() {
    // x_e(0) = 0 + r + d_e = 0.2 m, the wall at 0.19 m: 1 cm penetration at t = 0.
    let (rows, rep) = simulate(
        "duration = 5.0\n[contact]\nmodel = \"kelvin-voigt\"\nwall_x = 0.19\nstiffness = 1000.0\ndamping = 10.0\n",
    );
    assert!(rep.stop.is_none());
    assert!(rows[0].contact.active && (rows[0].contact.force - 10.0).abs() < 1e-9, "{:?}", rows[0].contact);
    let last = rows.last().unwrap();
    assert!(last.state.iter().all(|v| v.is_finite()));
    // the UAV is pushed back and comes to rest with the arm pressed on the wall
    assert!(last.state.fixed_rows::<5>(5).amax() < 1e-2, "{:?}", last.state);
}

#[test]
fn contact_chatter_is_resolved_without_collapse() {
    // A stiff, undamped wall right where the effector rests, and an arm reference that makes the
    // effector bounce on it: many switches, every one located.
    let text = "duration = 2.0\n[contact]\nmodel = \"kelvin-voigt\"\nwall_x = 0.2001\nstiffness = 1e5\ndamping = 0.0\n\
                [reference]\nd_e = { offset = 0.05, amplitude = 0.002, frequency = 7.0 }\n";
    for integ in ["rk4", "dp5"] {
        let (_, rep) = simulate(&format!("{text}[sim]\nintegrator = \"{integ}\"\n"));
        assert!(rep.stop.is_none(), "{integ}: {:?}", rep.stop);
        assert!(rep.stats.switches >= 20, "{integ}: only {} switches", rep.stats.switches);
        eprintln!(
            "{integ}: {} switches, {} onsets, {} steps",
            rep.stats.switches, rep.metrics.contact_onsets, rep.stats.steps
        );
    }
}

#[test]
fn extreme_stiffness_with_dp5_matches_fine_rk4() {
    let text = "duration = 1.0\n[initial]\nq = [0.0, 1.0, 0.0, 0.0, 0.05]\n[contact]\nmodel = \"kelvin-voigt\"\n\
                wall_x = 0.21\nstiffness = 1e6\ndamping = 50.0\n[reference]\nd_e = [[0.1, 0.05], [0.6, 0.12]]\n";
    let (_, dp) = simulate(&format!("{text}[sim]\nintegrator = \"dp5\"\nrtol = 1e-10\natol = 1e-12\n"));
    let (_, rk) = simulate(&format!("{text}[sim]\nintegrator = \"rk4\"\nstep = 1e-5\n"));
    assert!(dp.stop.is_none() && rk.stop.is_none());
    assert!(dp.metrics.time_in_contact > 0.3, "{:?}", dp.metrics);
    let gap = (dp.final_state - rk.final_state).amax();
    eprintln!(
        "k = 1e6: dp5 {} steps ({} rejected), rk4 {} steps, final-state gap {gap:e}",
        dp.stats.steps, dp.stats.rejected, rk.stats.steps
    );
    assert!(gap < 1e-6, "gap {gap}");
}

#[test]
fn repeated_docking_cycles_do_not_drift() {
    // The arm pushes into the wall and releases every 4 s, 25 times; each cycle must repeat the
    // last one: no drift in the UAV's position, the peak contact force or the energy exchanged.
    let text = "duration = 100.0\n[initial]\nq = [0.0, 1.0, 0.0, 0.0, 0.1]\n[contact]\nmodel = \"kelvin-voigt\"\n\
                wall_x = 0.35\nstiffness = 2000.0\ndamping = 20.0\n[reference]\nx = 0.0\n\
                d_e = { offset = 0.15, amplitude = 0.1, frequency = 0.25 }\n[sim]\noutput_rate = 100.0\n";
    let (rows, rep) = simulate(text);
    assert!(rep.metrics.contact_onsets >= 24, "{} onsets", rep.metrics.contact_onsets);
    let cycle = |k: usize| {
        let r = &rows[k * 400..(k + 1) * 400];
        let peak = r.iter().map(|x| x.contact.force).fold(0.0, f64::max);
        let x_mean = r.iter().map(|x| x.state[0]).sum::<f64>() / 400.0;
        (peak, x_mean, r[0].state)
    };
    // cycle-to-cycle change of the state at the start of each cycle: the loop converges to a
    // periodic orbit (the slow position loop takes a few cycles), so the change must shrink and
    // end up negligible — a drift would keep it constant or growing.
    let change: Vec<f64> = (1..25).map(|k| (cycle(k).2 - cycle(k - 1).2).amax()).collect();
    eprintln!("cycle-to-cycle state change: {:?}", change.iter().map(|c| format!("{c:.1e}")).collect::<Vec<_>>());
    let (p_first, _, _) = cycle(2);
    let (p_last, _, _) = cycle(24);
    assert!(p_first > 0.1, "the arm must really push: peak f_c {p_first}");
    assert!(change[23] < 1e-6, "cycles still change by {:e}", change[23]);
    assert!(change[23] < 0.01 * change[4], "no convergence: {change:?}");
    assert!((p_last - cycle(23).0).abs() < 1e-6, "peak contact force still changing");
}
