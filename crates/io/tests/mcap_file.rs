//! trajectory.mcap is atomic like trajectory.csv: written under `.partial`, renamed (and
//! metadata.yaml written) only by `finish`; a recorder dropped unfinished leaves a partial file
//! that is a complete MCAP of exactly the rows it recorded.

use aeroarm_io::ros2::{Chain, Geometry, McapRecorder, TOPICS};
use aeroarm_sim::runner::{run, MemoryRecorder, Recorder, Row};
use aeroarm_sim::scenario::Scenario;
use std::collections::BTreeMap;
use std::path::Path;

fn rows() -> Vec<Row> {
    let text = "duration = 0.3\n[contact]\nmodel = \"kelvin-voigt\"\nwall_x = 0.2\n[sim]\noutput_rate = 100.0\n";
    let scn = Scenario::parse(text, "mem", "mem").unwrap();
    let mut rec = MemoryRecorder::default();
    run(&scn, &mut rec, &mut |_| {}).unwrap();
    rec.rows
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// Messages per topic and the log times of each, read with the mcap crate's reader.
fn read(path: &Path) -> BTreeMap<String, Vec<u64>> {
    let bytes = std::fs::read(path).unwrap();
    let mut by_topic: BTreeMap<String, Vec<u64>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert_eq!(m.channel.message_encoding, "cdr");
        assert_eq!(m.channel.schema.as_ref().unwrap().encoding, "ros2msg");
        by_topic.entry(m.channel.topic.clone()).or_default().push(m.log_time);
    }
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary section: the file was closed");
    let n: u64 = by_topic.values().map(|v| v.len() as u64).sum();
    assert_eq!(summary.stats.unwrap().message_count, n);
    by_topic
}

fn stamps(rows: &[Row]) -> Vec<u64> {
    rows.iter().map(|r| (r.t * 1e9).round() as u64).collect()
}

#[test]
fn nothing_is_final_before_finish_and_an_unfinished_file_holds_the_rows_so_far() {
    let rows = rows();
    assert!(rows.len() > 20);
    let geometry = Geometry { mount: [0.15, 0.0, 0.0] };
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let mut rec = McapRecorder::<Row>::create(dir, Chain::new(geometry)).unwrap();
    let half = rows.len() / 2;
    for r in &rows[..half] {
        rec.record(r).unwrap();
    }
    assert_eq!(names(dir), ["trajectory.mcap.partial"]);
    drop(rec); // a run that stopped: no rename, no metadata.yaml, a readable partial file
    assert_eq!(names(dir), ["trajectory.mcap.partial"]);
    let got = read(&dir.join("trajectory.mcap.partial"));
    assert_eq!(got.len(), TOPICS.len());
    for (topic, _) in TOPICS {
        assert_eq!(got[topic], stamps(&rows[..half]), "{topic}");
    }

    // a finished one: renamed, then metadata.yaml with the counts
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let mut rec = McapRecorder::<Row>::create(dir, Chain::new(geometry)).unwrap();
    for r in &rows {
        rec.record(r).unwrap();
    }
    let path = rec.finish().unwrap();
    assert_eq!(path, dir.join("trajectory.mcap"));
    assert_eq!(names(dir), ["metadata.yaml", "trajectory.mcap"]);
    let got = read(&path);
    for (topic, _) in TOPICS {
        assert_eq!(got[topic], stamps(&rows), "{topic}");
    }
    let meta = std::fs::read_to_string(dir.join("metadata.yaml")).unwrap();
    let total = rows.len() * TOPICS.len();
    assert!(meta.contains(&format!("  message_count: {total}\n")), "{meta}");
    assert_eq!(meta.matches(&format!("      message_count: {}\n", rows.len())).count(), TOPICS.len());
    let last = stamps(&rows)[rows.len() - 1];
    assert!(meta.contains(&format!("    nanoseconds: {last}\n")), "the duration: {meta}");
}
