//! Helpers shared by the interaction-law tests: a shipped scenario's text, and a run of a
//! scenario text with every row kept.

use aeroarm_sim::runner::{run, MemoryRecorder, Row, RunReport};
use aeroarm_sim::scenario::Scenario;

/// The text of `scenarios/<file>`.
pub fn shipped(file: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(file);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Parse `text` and run it to its end, keeping every row.
pub fn simulate(text: &str) -> (Vec<Row>, RunReport) {
    let s = Scenario::parse(text, "test", "test").unwrap_or_else(|e| panic!("{e}"));
    let mut rec = MemoryRecorder::default();
    let rep = run(&s, &mut rec, &mut |_| {}).unwrap();
    (rec.rows, rep)
}
