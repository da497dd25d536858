//! The single-trajectory step as benches/peers/run.sh times it next to the C loop: one scenario
//! run through `runner::run` with the rows dropped (`NullRecorder`; the rows are still built),
//! the scenario parsed once, best of `--reps` runs. Prints `key=value` lines like
//! benches/peers/rk4_loop.c (process CPU time, `CLOCK_PROCESS_CPUTIME_ID`, and wall time).
//!
//! `cargo run --release -p aeroarm-sim --example peer_step -- scenarios/docking.toml --reps 5`

use aeroarm_sim::runner::{run, NullRecorder};
use aeroarm_sim::scenario::Scenario;

fn clock(id: libc::clockid_t) -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec into the valid, exclusively borrowed `ts`.
    let rc = unsafe { libc::clock_gettime(id, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime failed");
    ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
}

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "scenarios/docking.toml".into());
    let mut reps = 5;
    while let Some(a) = args.next() {
        match a.as_str() {
            "--reps" => reps = args.next().and_then(|v| v.parse().ok()).expect("--reps N"),
            other => panic!("unknown argument {other}"),
        }
    }
    let scn = Scenario::load(std::path::Path::new(&path)).unwrap_or_else(|e| panic!("{path}: {e}"));
    let (mut best_cpu, mut best_wall, mut steps, mut rows) = (f64::INFINITY, f64::INFINITY, 0, 0);
    for _ in 0..reps {
        let (c0, w0) = (clock(libc::CLOCK_PROCESS_CPUTIME_ID), clock(libc::CLOCK_MONOTONIC));
        let rep = run(&scn, &mut NullRecorder, &mut |_| {}).expect("run");
        let (c1, w1) = (clock(libc::CLOCK_PROCESS_CPUTIME_ID), clock(libc::CLOCK_MONOTONIC));
        best_cpu = best_cpu.min(c1 - c0);
        best_wall = best_wall.min(w1 - w0);
        (steps, rows) = (scn.sim.steps, rep.rows);
    }
    println!("steps={steps}\nrows={rows}\ncpu_s={best_cpu:.6}\nwall_s={best_wall:.6}");
    println!("steps_per_cpu_s={:.0}\nsteps_per_wall_s={:.0}", steps as f64 / best_cpu, steps as f64 / best_wall);
}
