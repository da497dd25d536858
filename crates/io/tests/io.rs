//! The output files: bytes written, read back, and built in memory.

use aeroarm_io::{values, Col, CsvRecorder, RowWriter, Status, Summary, Tee, Trajectory, TrajectoryRecorder, COLUMNS};
use aeroarm_sim::runner::{run, MemoryRecorder, Row};
use aeroarm_sim::scenario::Scenario;

const OPEN_LOOP: &str =
    "name = \"drop\"\nduration = 0.5\n[controller]\nkind = \"open-loop\"\ninput = [17.0, 0.1, 0.98, 0.0]\n\
[contact]\nmodel = \"kelvin-voigt\"\nwall_x = 0.3\n";

fn rows(toml: &str) -> (Scenario, Vec<Row>, aeroarm_sim::runner::RunReport) {
    let scn = Scenario::parse(toml, "mem", "mem").unwrap();
    let mut rec = MemoryRecorder::default();
    let rep = run(&scn, &mut rec, &mut |_| {}).unwrap();
    (scn, rec.rows, rep)
}

/// The line format trajectory.csv has always had: Display of each value, `,`, `\n`.
fn by_hand(rows: &[Row]) -> String {
    let mut s = COLUMNS.iter().map(|c| c.name).collect::<Vec<_>>().join(",");
    s.push('\n');
    for r in rows {
        aeroarm_io::columns::write_line(r, &mut s);
    }
    s
}

#[test]
fn the_csv_writer_writes_the_hand_format_byte_for_byte_nan_included() {
    let (_, rows, _) = rows(OPEN_LOOP);
    assert!(rows.iter().all(|r| r.control.theta_c.is_nan()), "open loop: theta_c is NaN");
    let mut w = RowWriter::new(Vec::new()).unwrap();
    for r in &rows {
        w.write(r).unwrap();
    }
    let bytes = w.into_inner().unwrap();
    assert_eq!(String::from_utf8(bytes).unwrap(), by_hand(&rows));
}

#[test]
fn a_file_reads_back_to_the_same_numbers_and_matches_the_memory_trajectory() {
    let (_, rows, _) = rows(OPEN_LOOP);
    let dir = tempfile::tempdir().unwrap();
    let mut rec = Tee(CsvRecorder::create(dir.path()).unwrap(), TrajectoryRecorder::new(&Col::ALL));
    for r in &rows {
        aeroarm_sim::runner::Recorder::record(&mut rec, r).unwrap();
    }
    assert!(dir.path().join("trajectory.csv.partial").exists());
    let path = rec.0.finish().unwrap();
    assert!(!dir.path().join("trajectory.csv.partial").exists());
    let file = Trajectory::read(&path).unwrap();
    let mem = rec.1.into_trajectory();
    assert_eq!(file.len(), rows.len());
    for c in Col::ALL {
        let (a, b) = (file.get(c).unwrap(), mem.get(c).unwrap());
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            let want = values(&rows[i])[c as usize];
            assert!(x.to_bits() == y.to_bits() && x.to_bits() == want.to_bits() || (x.is_nan() && y.is_nan()));
        }
    }
    assert_eq!(file.names().len(), COLUMNS.len());
}

#[test]
fn bad_files_name_the_file_line_and_column() {
    let t = Trajectory::parse("t,x,penetration\n0,1,NaN\n\n0.5,2,-inf\n", "mem").unwrap();
    assert_eq!(t.len(), 2);
    assert_eq!(t.get(Col::X).unwrap(), &[1.0, 2.0]);
    assert!(t.get(Col::Penetration).unwrap()[0].is_nan());
    assert_eq!(t.get(Col::Penetration).unwrap()[1], f64::NEG_INFINITY);
    assert!(t.get(Col::Y).is_none());
    let e = Trajectory::parse("t,x\n0,1\n0.1,abc\n", "f.csv").unwrap_err().to_string();
    assert!(e.starts_with("f.csv: line 3, column `x`: `abc` is not a number"), "{e}");
    let e = Trajectory::parse("t,x\n0,1,2\n", "f.csv").unwrap_err().to_string();
    assert!(e.contains("line 2") && e.contains("more fields"), "{e}");
    let e = Trajectory::parse("t,x\n0\n", "f.csv").unwrap_err().to_string();
    assert!(e.contains("line 2: 1 fields, the header has 2"), "{e}");
    assert!(Trajectory::parse("t,x\n", "f.csv").unwrap_err().to_string().contains("no data rows"));
    assert!(Trajectory::parse("", "f.csv").unwrap_err().to_string().contains("no header"));
    let e = Trajectory::read(std::path::Path::new("/nonexistent/trajectory.csv")).unwrap_err();
    assert!(matches!(e, aeroarm_io::Error::Io { .. }) && e.to_string().contains("/nonexistent/trajectory.csv"));
}

#[test]
fn contact_falls_back_to_force() {
    let t = Trajectory::parse("t,f_c\n0,0\n1,0.5\n", "m").unwrap();
    assert_eq!(t.in_contact().unwrap(), vec![false, true]);
    let t = Trajectory::parse("t,f_c,contact\n0,0,1\n1,0.5,0\n", "m").unwrap();
    assert_eq!(t.in_contact().unwrap(), vec![true, false]);
}

#[test]
fn the_memory_trajectory_is_bounded_and_keeps_the_first_grid_and_last_rows() {
    let (_, rows, _) = rows(OPEN_LOOP);
    assert_eq!(rows.len(), 51);
    for max in [2, 3, 7, 10, 25, 50, 51, 100] {
        let mut rec = TrajectoryRecorder::with_max_rows(&[Col::Time, Col::X, Col::Time], max);
        for r in &rows {
            aeroarm_sim::runner::Recorder::record(&mut rec, r).unwrap();
        }
        let s = rec.stride();
        let t = rec.into_trajectory();
        assert_eq!(t.names(), &["t".to_string(), "x".to_string()]);
        let tt = t.get(Col::Time).unwrap();
        assert!(tt.len() <= max + 1, "max {max}: {} rows", tt.len());
        let mut want: Vec<f64> = rows.iter().step_by(s).map(|r| r.t).collect();
        if want.last() != Some(&rows[50].t) {
            want.push(rows[50].t);
        }
        assert_eq!(tt, want.as_slice(), "max {max}, stride {s}");
        if max >= 51 {
            assert_eq!(s, 1);
        }
    }
}

#[test]
fn the_summary_round_trips_with_nan_as_null_in_the_file_order() {
    let (scn, _, rep) = rows(OPEN_LOOP);
    let mut s = Summary::new(&scn, &rep, 0.25);
    // a law without Prop. 1's bound (an outside controller) has NaN there
    (s.prop1_force_bound, s.prop1_ratio) = (f64::NAN, f64::NAN);
    let text = s.to_json();
    assert!(text.contains("\"prop1_force_bound\": null") && text.contains("\"prop1_bound_held\": null"), "{text}");
    // keys in the order a serde_json::Value (a sorted map) writes them: today's files
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(serde_json::to_string_pretty(&v).unwrap() + "\n", text);
    let back = Summary::parse(&text, "mem").unwrap();
    assert_eq!(back.to_json(), text);
    assert!(back.prop1_ratio.is_nan());
    assert_eq!(back.status, Status::Ok);
    assert_eq!(back.geometry.unwrap().wall_x, Some(0.3));
    let e = Summary::parse("{\"status\": \"failed\"}", "s.json").unwrap_err().to_string();
    assert!(e.contains("s.json") && e.contains("failed"), "{e}");
    let old = Summary::parse("{\"status\": \"ok\"}", "s.json").unwrap();
    assert!(old.geometry.is_none() && old.actuators.is_none());
}

#[test]
fn reading_thinned_keeps_what_the_recorder_keeps_and_only_the_columns_asked_for() {
    let (_, rows, _) = rows(OPEN_LOOP);
    let text = by_hand(&rows);
    let cols = [Col::X, Col::Time, Col::Fc];
    for max in [2, 3, 7, 10, 25, 50, 51, 100] {
        let mut rec = TrajectoryRecorder::with_max_rows(&cols, max);
        for r in &rows {
            aeroarm_sim::runner::Recorder::record(&mut rec, r).unwrap();
        }
        let mem = rec.into_trajectory();
        let file = Trajectory::from_reader_thinned(text.as_bytes(), "mem", &cols, max).unwrap();
        assert_eq!(file.names(), &["t", "x", "f_c"]);
        assert!(file.len() <= max + 1, "max {max}: {} rows", file.len());
        for c in cols {
            let (a, b) = (file.get(c).unwrap(), mem.get(c).unwrap());
            assert_eq!(a.len(), b.len(), "max {max}");
            assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()), "max {max}, {}", c.name());
        }
    }
    // a long file stays within the bound; bad fields outside the kept columns are still errors
    let mut long = String::from("t,x,junk\n");
    for i in 0..100_000 {
        long.push_str(&format!("{},{},0\n", i as f64 * 1e-3, (i as f64).sin()));
    }
    let t = Trajectory::from_reader_thinned(long.as_bytes(), "long", &[Col::Time, Col::X], 1000).unwrap();
    assert!(t.len() <= 1001 && t.len() > 500, "{}", t.len());
    assert_eq!(t.get(Col::Time).unwrap().last(), Some(&99.999));
    let e = Trajectory::from_reader_thinned("t,x,junk\n0,1,a\n".as_bytes(), "bad", &[Col::Time], 10).unwrap_err();
    assert!(e.to_string().contains("column `junk`"), "{e}");
}

#[test]
fn reading_a_window_keeps_only_its_rows_thinned_among_themselves_and_the_file_span() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trajectory.csv");
    let mut long = String::from("t,x,junk\n");
    for i in 0..100_001 {
        long.push_str(&format!("{},{},0\n", i as f64 * 1e-2, i));
    }
    std::fs::write(&path, &long).unwrap();
    // 10 s of a 1000 s file at 100 Hz: all 1001 rows, though the whole file would be thinned
    let (t, span) = Trajectory::read_window(&path, &[Col::Time, Col::X], 2000, (10.0, 20.0)).unwrap();
    assert_eq!(span, (0.0, 1000.0));
    let ts = t.get(Col::Time).unwrap();
    assert_eq!(ts.len(), 1001);
    assert!(ts.iter().all(|&x| (10.0..=20.0).contains(&x)), "{:?}", &ts[..3]);
    assert_eq!(t.names(), &["t", "x"]);
    // a long window is thinned to the bound
    let (t, _) = Trajectory::read_window(&path, &[Col::Time], 2000, (0.0, 900.0)).unwrap();
    assert!(t.len() <= 2001 && t.len() > 1000 && t.get(Col::Time).unwrap().last() == Some(&900.0), "{}", t.len());
    // no row in the window: empty, with the span to say why
    let (t, span) = Trajectory::read_window(&path, &[Col::Time], 2000, (2000.0, 3000.0)).unwrap();
    assert!(t.is_empty() && span.1 == 1000.0);
    let e = Trajectory::read_window(&path, &[Col::X], 10, (0.0, 1.0));
    assert!(e.is_ok(), "t need not be kept to select by it");
    std::fs::write(&path, "x\n1\n").unwrap();
    let e = Trajectory::read_window(&path, &[Col::X], 10, (0.0, 1.0)).unwrap_err();
    assert!(e.to_string().contains("no `t` column"), "{e}");
}
