//! Shared by the benches: scenario loading and a CSV recorder that mirrors the CLI's.

#![allow(dead_code)]

use aeroarm_core::planar::plant::Plant;
use aeroarm_core::planar::{Input, State};
use aeroarm_sim::integrate::{HybridSystem, Integrator};
use aeroarm_sim::runner::{Recorder, Row};
use aeroarm_sim::scenario::Scenario;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::BenchmarkGroup;
use nalgebra::SVector;

/// CPU time of the benchmarking thread (`CLOCK_THREAD_CPUTIME_ID`) as a criterion measurement.
///
/// The benchmark machine is shared (2 cores, load averages well above 2 while other jobs build):
/// wall-clock time then counts the time the thread waits for a core. Thread CPU time does not,
/// so the numbers are what one core delivers (cache and frequency effects of the neighbours
/// remain). Values are in nanoseconds, formatted like wall time.
pub struct ThreadCpuTime;

fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec into the valid, exclusively borrowed `ts`.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

impl Measurement for ThreadCpuTime {
    type Intermediate = u64;
    type Value = Duration;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, started: u64) -> Duration {
        Duration::from_nanos(thread_cpu_ns().saturating_sub(started))
    }
    fn add(&self, a: &Duration, b: &Duration) -> Duration {
        *a + *b
    }
    fn zero(&self) -> Duration {
        Duration::ZERO
    }
    fn to_f64(&self, v: &Duration) -> f64 {
        v.as_nanos() as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        static WALL: WallTime = WallTime;
        WALL.formatter()
    }
}

/// A shipped scenario by file name (`scenarios/NAME`).
pub fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(name);
    Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The CLI's trajectory.csv writer (`aeroarm_io::RowWriter`, which `CsvRecorder` wraps: same
/// format, buffer size and number formatting), so the bench measures what `aeroarm run` pays for
/// its output; only the final `sync_all` and rename are left out (disk latency is not the
/// simulator's).
pub struct BenchCsvRecorder {
    out: aeroarm_io::RowWriter<File>,
    /// Where it writes.
    pub path: PathBuf,
}

impl BenchCsvRecorder {
    /// Create (truncate) `path` and write the header (the CLI's columns).
    pub fn create(path: &Path) -> std::io::Result<Self> {
        Ok(Self { out: aeroarm_io::RowWriter::new(File::create(path)?)?, path: path.to_path_buf() })
    }

    /// Flush the buffer.
    pub fn finish(self) -> std::io::Result<()> {
        self.out.into_inner().map(drop)
    }
}

impl Recorder for BenchCsvRecorder {
    fn record(&mut self, row: &Row) -> std::io::Result<()> {
        self.out.write(row)
    }
}

/// The benches' criterion settings: thread CPU time ([`ThreadCpuTime`]), `samples` samples after
/// `warm_up`, measured over `measurement`.
pub fn config(samples: usize, warm_up: Duration, measurement: Duration) -> criterion::Criterion<ThreadCpuTime> {
    criterion::Criterion::default()
        .with_measurement(ThreadCpuTime)
        .sample_size(samples)
        .warm_up_time(warm_up)
        .measurement_time(measurement)
}

/// [`config`] for the benches of one call (a derivative, a step): the machine is shared (2
/// cores), so short, few samples (30 samples, 0.3 s warm-up, 1 s measured).
pub fn short() -> criterion::Criterion<ThreadCpuTime> {
    config(30, Duration::from_millis(300), Duration::from_secs(1))
}

/// A planar state pushing on the docking wall of `plant` (x_e - wall_x = +1 mm, moving in).
pub fn docking_state(plant: &Plant) -> State {
    let de = plant.wall.x - 0.75 - plant.params.r + 1e-3;
    State::from_row_slice(&[0.75, 1.0, 0.01, 0.0, de, 0.01, -0.02, 0.05, 0.0, 0.01])
}

/// A planar state 1 m up, the arm out, at rest and away from the wall.
pub fn free_state() -> State {
    State::from_row_slice(&[0.0, 1.0, 0.0, 0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0])
}

/// The planar inputs near hover on the docking wall.
pub fn hover_input() -> Input {
    Input { thrust: 18.7, flap: 0.3, f_m: 0.98, f_e: 0.5 }
}

/// Bench `name` in `g`: `integrator` advancing `sys` from `(x0, mode)` over `[t0, t1]`, from the
/// same start (and a fresh copy of the integrator, so an adaptive one starts from its initial
/// step) at every iteration.
#[allow(clippy::too_many_arguments)]
pub fn bench_advance<I: Integrator + Clone, const N: usize, S: HybridSystem<N>>(
    g: &mut BenchmarkGroup<'_, ThreadCpuTime>,
    name: &str,
    integrator: &I,
    sys: &S,
    (x0, mode): (SVector<f64, N>, S::Mode),
    t0: f64,
    t1: f64,
) {
    g.bench_function(name, |b| {
        b.iter(|| {
            let (mut x, mut mode, mut integrator) = (x0, mode, integrator.clone());
            let st = integrator.advance(sys, t0, t1, &mut x, &mut mode, &mut |_| {});
            (x, st)
        })
    });
}
