//! Reading columns by header name (what the 3-D pictures read: `z`, `roll`, ... are not in the
//! planar [`aeroarm_io::COLUMNS`]).

use aeroarm_io::Trajectory;

fn file(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trajectory.csv");
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

#[test]
fn named_columns_are_read_thinned_in_file_order_and_unknown_names_ignored() {
    let mut text = String::from("t,z,extra,roll,x\n");
    for i in 0..1001 {
        text.push_str(&format!("{},{},{},{},{}\n", i as f64 * 0.01, 1.0 + i as f64, -1, 0.5 * i as f64, 2 * i));
    }
    let (_d, path) = file(&text);
    let t = Trajectory::read_thinned_named(&path, &["roll", "t", "z", "nope"], 100).unwrap();
    assert_eq!(t.names(), ["t", "z", "roll"], "file order, only the names asked for that exist");
    // the same rows the Col-based reader keeps: every 16th (1001 rows > 100 * 8) and the last
    let by_col = Trajectory::read_thinned(&path, &[aeroarm_io::Col::Time], 100).unwrap();
    assert_eq!(t.get_named("t").unwrap(), by_col.get_named("t").unwrap());
    assert_eq!(t.source_rows(), 1001);
    let z = t.get_named("z").unwrap();
    assert_eq!((z[0], z[1], *z.last().unwrap()), (1.0, 1.0 + t.source_stride() as f64, 1001.0));
    let (w, span) = Trajectory::read_window_named(&path, &["t", "roll"], 200, (1.995, 3.005)).unwrap();
    assert_eq!(span, (0.0, 10.0));
    assert_eq!(w.len(), 101);
    assert_eq!(w.get_named("roll").unwrap()[0], 100.0);
    assert_eq!(Trajectory::read_header(&path).unwrap(), ["t", "z", "extra", "roll", "x"]);
}

#[test]
fn a_bad_field_is_named_even_in_a_column_not_kept() {
    let (_d, path) = file("t,z,roll\n0,1,2\n0.1,x,2\n");
    let e = Trajectory::read_thinned_named(&path, &["t", "roll"], 100).unwrap_err().to_string();
    assert!(e.contains("line 3") && e.contains("`z`") && e.contains("not a number"), "{e}");
    let (_d, empty) = file("");
    assert!(Trajectory::read_header(&empty).unwrap_err().to_string().contains("no header"));
}
