//! aeroarm's side of the 3-D peer comparison (benches/peers/run3d.sh): the open loop of
//! `benches/peers/open_loop_3d.h` (initial state and seven constant inputs, read from that file,
//! which the MuJoCo driver includes) on the contract's example vehicle (`Params3::TABLE_I`, the
//! same as `benches/peers/aeroarm_3d.xml`), no wall, integrated by `aeroarm_sim::integrate::Rk4`
//! at 1e-4 s in 10 ms pieces (a 100 Hz row each, like the MuJoCo driver). Prints one JSON line
//! in the peers' format (best of `--reps` process-CPU and wall times) and writes the rows
//! (t, State3) to `--csv`.
//!
//! `cargo bench -p aeroarm-sim --bench peer3d -- [--duration S] [--reps N] [--csv FILE]`

mod common3d;

use aeroarm_core::spatial::model::Plant3;
use aeroarm_core::spatial::{Input3, Params3, Plane, State3};
use aeroarm_sim::integrate::{Integrator, Rk4};
use std::io::Write;
use std::path::Path;

const STEP: f64 = 1e-4;
const STEPS_PER_ROW: u64 = 100;

/// The numbers of the C array `name[...] = { ... };` in `text` (C comments stripped).
fn c_array(text: &str, name: &str) -> Vec<f64> {
    let mut clean = String::new();
    let mut rest = text;
    while let Some(i) = rest.find("/*") {
        clean.push_str(&rest[..i]);
        rest = &rest[i + rest[i..].find("*/").expect("unterminated comment") + 2..];
    }
    clean.push_str(rest);
    let at = clean.find(&format!("{name}[")).unwrap_or_else(|| panic!("{name} not found"));
    let body = &clean[at..];
    let (open, close) = (body.find('{').expect("{"), body.find('}').expect("}"));
    body[open + 1..close].split(',').map(str::trim).filter(|s| !s.is_empty()).map(|s| s.parse().expect(s)).collect()
}

fn cpu_and_wall() -> (f64, f64) {
    let read = |id| {
        let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: clock_gettime writes one timespec into the valid, exclusively borrowed `ts`.
        let rc = unsafe { libc::clock_gettime(id, &mut ts) };
        assert_eq!(rc, 0);
        ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
    };
    (read(libc::CLOCK_PROCESS_CPUTIME_ID), read(libc::CLOCK_MONOTONIC))
}

fn main() {
    let (mut duration, mut reps, mut csv) = (10.0, 3, None::<String>);
    let args: Vec<String> = std::env::args().collect();
    let mut i = 1;
    while i < args.len() {
        match args[i].as_str() {
            "--duration" => duration = args[i + 1].parse().expect("--duration S"),
            "--reps" => reps = args[i + 1].parse().expect("--reps N"),
            "--csv" => csv = Some(args[i + 1].clone()),
            _ => {
                i += 1; // `--bench` from cargo, or anything else: ignored
                continue;
            }
        }
        i += 2;
    }
    let header = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../benches/peers/open_loop_3d.h");
    let text = std::fs::read_to_string(&header).unwrap_or_else(|e| panic!("{}: {e}", header.display()));
    let x0 = State3::from_column_slice(&c_array(&text, "X0_3D"));
    let u = Input3::from_array(c_array(&text, "U_3D").try_into().expect("U_3D has 7 numbers"));
    let plant = Plant3 { params: Params3::TABLE_I, wall: Plane::NONE };
    let sys = common3d::Held3 { plant: &plant, input: u, loads: None };
    let rows_n = (duration / (STEP * STEPS_PER_ROW as f64)).round() as u64;
    let steps = rows_n * STEPS_PER_ROW;
    let mut rows: Vec<(f64, State3)> = Vec::with_capacity(rows_n as usize + 1);
    let (mut best_cpu, mut best_wall) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..reps {
        rows.clear();
        let (mut x, mut mode) = (x0, false);
        let mut rk4 = Rk4::new(STEP);
        let (c0, w0) = cpu_and_wall();
        for k in 0..rows_n {
            let t = k as f64 * (STEP * STEPS_PER_ROW as f64);
            rows.push((t, x));
            let t1 = (k + 1) as f64 * (STEP * STEPS_PER_ROW as f64);
            rk4.advance(&sys, t, t1, &mut x, &mut mode, &mut |_| {}).expect("integration");
        }
        rows.push((rows_n as f64 * STEP * STEPS_PER_ROW as f64, x));
        let (c1, w1) = cpu_and_wall();
        best_cpu = best_cpu.min(c1 - c0);
        best_wall = best_wall.min(w1 - w0);
    }
    println!(
        "{{\"peer\": \"aeroarm 3-D RK4 (Rk4::advance)\", \"sim_s\": {duration}, \"steps\": {steps}, \"cpu_s\": {best_cpu:.6}, \
         \"wall_s\": {best_wall:.6}, \"steps_per_cpu_s\": {:.0}, \"steps_per_wall_s\": {:.0}}}",
        steps as f64 / best_cpu,
        steps as f64 / best_wall
    );
    if let Some(path) = csv {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&path).expect("--csv"));
        writeln!(
            f,
            "t,x,y,z,qw,qx,qy,qz,d_m,d_l,d_e,x_dot,y_dot,z_dot,omega_x,omega_y,omega_z,d_m_dot,d_l_dot,d_e_dot"
        )
        .unwrap();
        for (t, x) in &rows {
            let cols: Vec<String> = core::iter::once(*t).chain(x.iter().copied()).map(|v| format!("{v:e}")).collect();
            writeln!(f, "{}", cols.join(",")).unwrap();
        }
    }
}
