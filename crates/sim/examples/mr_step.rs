//! The multirotor's hot paths one at a time, for instruction counts under callgrind (steadier than
//! timings on a shared machine) and for quick timings: the plant's state derivative, the
//! controller's sample, or a whole closed-loop run with the rows dropped.
//!
//! ```text
//! cargo build --release -p aeroarm-sim --example mr_step
//! valgrind --tool=callgrind target/release/examples/mr_step derivative 10000
//! target/release/examples/mr_step run scenarios/multirotor/hover_arm_sweep_ff.toml
//! ```
//!
//! `derivative N`, `contact N` (the derivative in contact with a wall through the effector),
//! `aba N` (`Multibody::aba` alone, the loads given), `controller N` and `controller_hover N` (the
//! control sample at a saturating state and near hover) evaluate the
//! hexacopter370 + 3-DOF arm (`scenarios/multirotor/hover_arm_sweep_ff.toml`'s plant and
//! `geometric-ff` law) N times at a general state (attitude off every axis, every rate non-zero,
//! rotor thrusts near hover, joint efforts) and print a checksum and the process CPU time per
//! call; the instructions per call are the difference of two counts (N = 1000 and N = 11000)
//! over 10000. `run FILE [--reps R]` runs the scenario through the runner (`NullRecorder`),
//! best of R, and prints steps/s of process CPU time.

use aeroarm_core::control::Controller;
use aeroarm_core::multibody::{DofVector, Loads};
use aeroarm_core::multirotor::control::{MeasurementMr, ReferenceMr};
use aeroarm_core::multirotor::model::{body_state, PlantMr};
use aeroarm_core::multirotor::{rotors, state_from};
use aeroarm_core::spatial::Plane;
use aeroarm_sim::multirotor::runner::run_mr;
use aeroarm_sim::multirotor::scenario::ScenarioMr;
use aeroarm_sim::runner::NullRecorder;
use std::hint::black_box;
use std::path::Path;

#[path = "../benches/common_mr/mod.rs"]
mod common_mr;

fn cpu() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec into the valid, exclusively borrowed `ts`.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime failed");
    ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let what = args.first().map(String::as_str).unwrap_or("derivative");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    if what == "run" {
        let path =
            args.get(1).map(Into::into).unwrap_or_else(|| root.join("scenarios/multirotor/hover_arm_sweep_ff.toml"));
        let reps: usize = match args.get(2).map(String::as_str) {
            Some("--reps") => args.get(3).and_then(|v| v.parse().ok()).expect("--reps N"),
            _ => 1,
        };
        let scn = ScenarioMr::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut best = f64::INFINITY;
        for _ in 0..reps {
            let c0 = cpu();
            run_mr(&scn, &mut NullRecorder, &mut |_| {}).expect("run");
            best = best.min(cpu() - c0);
        }
        println!("steps={}\ncpu_s={best:.6}\nsteps_per_cpu_s={:.0}", scn.sim.steps, scn.sim.steps as f64 / best);
        return;
    }
    let n: usize = args.get(1).and_then(|v| v.parse().ok()).unwrap_or(10_000);
    let scn = common_mr::scenario("hover_arm_sweep_ff.toml");
    let plant = scn.plant();
    let (x, u) = (common_mr::general_state(), common_mr::general_input());
    let mut sum = 0.0;
    let c0 = cpu();
    match what {
        "derivative" => {
            for _ in 0..n {
                sum += plant.derivative(black_box(&x), black_box(&u), false, None)[20];
            }
        }
        "contact" => {
            // a wall through the effector point, 1 mm deep (the docking scenario's law)
            let (p_e, _) = plant.effector(&x);
            let wall = common_mr::scenario("docking_wall.toml").wall;
            let n_w = wall.normal;
            let touching = PlantMr { wall: Plane { point: p_e + n_w * 1e-3, ..wall }, ..plant };
            for _ in 0..n {
                sum += touching.derivative(black_box(&x), black_box(&u), true, None)[20];
            }
        }
        "aba" => {
            let mb = &plant.params.body;
            let s = body_state(&x);
            let tau = DofVector::from_fn(|i, _| if (6..9).contains(&i) { 0.1 * i as f64 - 0.7 } else { 0.0 });
            let mut loads = Loads::zero();
            loads.wrench[0] = rotors::wrench(&plant.params.rotors, &u[..plant.params.rotor_count]);
            for _ in 0..n {
                sum += mb.aba(black_box(&s), black_box(&tau), black_box(&loads))[2];
            }
        }
        "controller" | "controller_hover" => {
            // `controller`: the general state, 0.5 m above z* and turning, where the allocation
            // saturates (its bisection is most of the sample); `controller_hover`: near hover
            // with the arm moving, the closed-loop runs' case (no saturation)
            let x = if what == "controller" {
                x
            } else {
                state_from(
                    [0.0, 0.0, 1.0],
                    [0.01, -0.02, 0.0],
                    &[0.3, -0.4, 0.5],
                    [0.0; 3],
                    [0.0; 3],
                    &[0.5, -0.4, 0.3],
                )
            };
            let m = MeasurementMr { state: x, contact_force: 0.0 };
            let mut r = ReferenceMr::default();
            r.z.value = 1.0;
            for (j, s) in r.joints.iter_mut().enumerate().take(3) {
                (s.value, s.d1, s.d2) = (0.1 * j as f64, 0.2, -0.3);
            }
            let mut mem = scn.controller.init();
            for _ in 0..n {
                sum += scn.controller.update(&mut mem, 0.0, black_box(&m), black_box(&r)).input[0];
            }
        }
        other => panic!("unknown mode {other} (derivative, contact, aba, controller, controller_hover, run)"),
    }
    let cpu_s = cpu() - c0;
    println!("{what} x{n}: checksum {sum:.17e}");
    println!("calls={n}\ncpu_s={cpu_s:.6}\nper_s={:.0}\nns_each={:.1}", n as f64 / cpu_s, 1e9 * cpu_s / n as f64);
}
