//! Through the binary: a fixed-length array of the wrong length, a key or a file of another
//! family, an unknown `[plant] model` are input errors: exit 2, the file, line, column and key
//! named, nothing written (crates/sim/tests/scenario_families.rs has every key of every family).

use std::path::Path;
use std::process::{Command, Output};

fn aeroarm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aeroarm")).args(args).output().expect("run aeroarm")
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn wrong_lengths_and_other_families_exit_2_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: &[(&str, &[&str])] = &[
        // a 3-D q pasted into a planar file (was: "ok", the first five numbers taken)
        (
            "duration = 1.0\n[initial]\nq = [0, 0, 1, 0, 0, 0, 0, 0, 0.05]\n",
            &[
                "line 3, column 5",
                "`initial.q` has 9 entries: expected an array of length 5",
                "reads as a 3-D scenario",
            ],
        ),
        (
            "duration = 1.0\n[actuators]\nthrust = [0, 30, 50]\n",
            &["line 3, column 10", "`actuators.thrust` has 3 entries"],
        ),
        ("duration = 1.0\n[plant]\ndamping = [0, 0, 0, 0, 0, 0]\n", &["line 3, column 11", "`plant.damping` has 6"]),
        (
            "duration = 1.0\n[plant]\nmodel = \"full-3d\"\n[initial]\nq = [0, 0, 1, 0, 0, 0, 0, 0, 0.05, 0]\n",
            &["line 5, column 5", "`initial.q` has 10 entries: expected an array of length 9"],
        ),
        (
            "duration = 1.0\n[contact]\nmodel = \"kelvin-voigt\"\n[reference]\nx = 0.5\nz = 1.0\n",
            &["line 6, column 1", "3-D", "`[plant] model = \\\"full-3d\\\"`"],
        ),
        (
            "duration = 1.0\n[plant]\nuav_inertia = [0.019, 0.019, 0.03]\n",
            &["line 3, column 15", "this file reads as a 3-D scenario", "write `[plant] model = \"full-3d\"`"],
        ),
        (
            "duration = 1.0\n[plant]\nmodel = \"fancy\"\n",
            &["line 3, column 9", "`full`, `reduced` (planar), `full-3d` (3-D) or `multirotor` (multirotor)"],
        ),
    ];
    for (i, (text, needles)) in cases.iter().enumerate() {
        let scn = write(tmp.path(), &format!("s{i}.toml"), text);
        for args in [vec!["validate", &scn], vec!["check", &scn]] {
            let o = aeroarm(&args);
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{args:?}\n{text}\n{err}");
            assert!(err.contains(&scn), "{err}");
            for n in *needles {
                assert!(err.contains(&n.replace("\\\"", "\"")), "`{n}` missing for\n{text}\n{err}");
            }
            assert!(!err.contains("invalid type") && !err.contains("panicked"), "{err}");
        }
        let out = tmp.path().join(format!("out{i}"));
        let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap(), "--no-plots", "--no-view"]);
        assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(!out.exists(), "run wrote {}", out.display());
    }
}
