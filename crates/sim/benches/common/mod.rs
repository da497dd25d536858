//! Shared by the benches: scenario loading and a CSV recorder that mirrors the CLI's.

#![allow(dead_code)]

use aeroarm_sim::runner::{Recorder, Row};
use aeroarm_sim::scenario::Scenario;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::measurement::{Measurement, ValueFormatter, WallTime};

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
