//! The step loop does not allocate: a counting global allocator shows that a run's number of heap
//! allocations does not depend on how many steps, control samples, rows and contact switches it
//! has (so whatever is allocated is set-up, not per-step work).

use aeroarm_sim::runner::{run, NullRecorder};
use aeroarm_sim::scenario::Scenario;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Counts allocations (and reallocations) made by the current thread while counting is on.
struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: the thread-locals may already be gone while a thread shuts down.
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

// SAFETY: every call is forwarded unchanged to the system allocator; the bookkeeping touches only
// `const`-initialised thread-locals, which never allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A short docking: hold x* = 0.75 m, extend d_e into the Kelvin-Voigt wall at 1.1 m from t = 0.5 s,
/// withdraw from t = 4 s (so the run has contact onset, pushing and release).
fn docking(duration: f64, integrator: &str) -> Scenario {
    let text = format!(
        r#"
duration = {duration}
[initial]
q = [0.75, 1.0, 0.0, 0.0, 0.05]
[contact]
model = "kelvin-voigt"
wall_x = 1.1
[reference]
x = 0.75
d_e = [[0.5, 0.05], [2.5, 0.22], [4.0, 0.22], [5.0, 0.05]]
[sim]
integrator = "{integrator}"
"#
    );
    Scenario::parse(&text, "no_alloc docking", "no_alloc").expect("valid scenario")
}

/// Allocations made by `runner::run` with a NullRecorder, and the run's contact onsets.
fn allocations_of_run(scn: &Scenario) -> (u64, u64, u64) {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|on| on.set(true));
    let rep = run(scn, &mut NullRecorder, &mut |_| {}).expect("run");
    COUNTING.with(|on| on.set(false));
    assert!(rep.stop.is_none(), "{:?}", rep.stop);
    (COUNT.with(|c| c.get()), rep.stats.steps, rep.metrics.contact_onsets)
}

#[test]
fn counting_allocator_sees_allocations() {
    // The instrument works: a Vec allocates on this thread while counting.
    COUNT.with(|c| c.set(0));
    COUNTING.with(|on| on.set(true));
    let v: Vec<u64> = std::hint::black_box((0..100).collect());
    COUNTING.with(|on| on.set(false));
    assert_eq!(v.len(), 100);
    assert!(COUNT.with(|c| c.get()) >= 1);
}

#[test]
fn rk4_step_loop_does_not_allocate() {
    // 2 s (approach, onset, pushing) against 6 s (and release, free flight again): three times the
    // steps, samples and rows, and more contact switches, for the same number of allocations.
    let (short, short_steps, _) = allocations_of_run(&docking(2.0, "rk4"));
    let (long, long_steps, onsets) = allocations_of_run(&docking(6.0, "rk4"));
    assert!(onsets >= 1, "the long run must touch the wall");
    assert!(long_steps > 2 * short_steps, "{short_steps} vs {long_steps}");
    assert_eq!(long, short, "allocations grow with the run: {short} for {short_steps} steps, {long} for {long_steps}");
}

#[test]
fn dp5_step_loop_does_not_allocate() {
    let (short, short_steps, _) = allocations_of_run(&docking(2.0, "dp5"));
    let (long, long_steps, onsets) = allocations_of_run(&docking(6.0, "dp5"));
    assert!(onsets >= 1, "the long run must touch the wall");
    assert!(long_steps > short_steps);
    assert_eq!(long, short, "allocations grow with the run: {short} for {short_steps} steps, {long} for {long_steps}");
}
