//! trajectory.mcap is streamed: the writer's heap does not grow with the run's length (one test
//! in its own binary, so that the counting allocator sees nothing else).

use aeroarm_io::ros2::{Chain, Geometry, McapRecorder};
use aeroarm_sim::runner::{run, MemoryRecorder, Recorder, Row};
use aeroarm_sim::scenario::Scenario;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::SeqCst};

/// Live heap bytes and their peak.
struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(l) };
        if !p.is_null() {
            let now = LIVE.fetch_add(l.size(), SeqCst) + l.size();
            PEAK.fetch_max(now, SeqCst);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) };
        LIVE.fetch_sub(l.size(), SeqCst);
    }
}

#[global_allocator]
static A: Counting = Counting;

/// Rows of a short docking run (in contact, so every topic carries numbers), to repeat.
fn sample_rows() -> Vec<Row> {
    let text = "duration = 0.5\n[contact]\nmodel = \"kelvin-voigt\"\nwall_x = 0.2\n[sim]\noutput_rate = 100.0\n";
    let scn = Scenario::parse(text, "mem", "mem").unwrap();
    let mut rec = MemoryRecorder::default();
    run(&scn, &mut rec, &mut |_| {}).unwrap();
    rec.rows
}

/// Record `n` rows (the sample, repeated, at 100 Hz) into `dir`; the peak heap above what was
/// live before the recorder existed, and the file's size.
fn peak_of(dir: &std::path::Path, rows: &[Row], n: usize) -> (usize, u64) {
    let base = LIVE.load(SeqCst);
    PEAK.store(base, SeqCst);
    let mut rec = McapRecorder::<Row>::create(dir, Chain::new(Geometry { mount: [0.15, 0.0, 0.0] })).unwrap();
    for i in 0..n {
        let mut row = rows[i % rows.len()];
        row.t = i as f64 / 100.0;
        rec.record(&row).unwrap();
    }
    let path = rec.finish().unwrap();
    (PEAK.load(SeqCst) - base, std::fs::metadata(path).unwrap().len())
}

#[test]
fn the_heap_stays_flat_while_the_file_grows_tenfold() {
    let rows = sample_rows();
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (short, short_len) = peak_of(a.path(), &rows, 2_000);
    let (long, long_len) = peak_of(b.path(), &rows, 20_000);
    eprintln!("peak heap: {short} B for {short_len} B of MCAP, {long} B for {long_len} B");
    assert!(long_len > 9 * short_len, "the long file holds ten times the rows");
    // the encoder's buffer, the chunk's message index, the file buffer: nothing per row
    assert!(short < 1 << 20, "{short} B");
    // the long run adds only one index entry per finished chunk (~ 40 chunks more)
    assert!(long < short + (64 << 10), "{long} B after {short} B: grows with the run");
}
