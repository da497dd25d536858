//! Issue 14, "Data loss": no command replaces a file it did not write, or a result of another
//! kind, without `--force`; an interrupted sweep loses no finished run and resumes to the same
//! result; an invalid grid point or sample is refused before anything runs.

use std::path::Path;
use std::process::{Command, Output};

fn aeroarm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aeroarm")).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

const BASE: &str = "duration = 0.3\n[sim]\noutput_rate = 50.0\n";

/// A short run into `dir`.
fn run_into(d: &Path, dir: &Path) {
    std::fs::write(d.join("base.toml"), BASE).unwrap();
    let o = aeroarm(&["run", s(&d.join("base.toml")), "--out", s(dir), "--no-plots", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn animate_never_overwrites_a_file_it_did_not_write() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let run = d.join("run");
    run_into(d, &run);
    let anim = |gif: &Path, force: bool| {
        let mut a = vec!["animate", s(&run), "--gif", s(gif), "--fps", "2", "--width", "64", "--height", "64"];
        if force {
            a.push("--force");
        }
        aeroarm(&a)
    };
    // a text file, and a GIF aeroarm did not write, survive
    let notes = d.join("notes.txt");
    std::fs::write(&notes, "my notes\n").unwrap();
    let foreign = d.join("foreign.gif");
    let foreign_bytes = b"GIF89a\x01\x00\x01\x00\x00\x00\x00;".to_vec();
    std::fs::write(&foreign, &foreign_bytes).unwrap();
    for (p, bytes) in [(&notes, b"my notes\n".to_vec()), (&foreign, foreign_bytes)] {
        let o = anim(p, false);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(s(p)) && e.contains("--force"), "{e}");
        assert_eq!(std::fs::read(p).unwrap(), bytes);
    }
    // a GIF aeroarm wrote is replaced; --force replaces anything
    let ours = d.join("ours.gif");
    assert!(anim(&ours, false).status.success());
    let o = anim(&ours, false);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = anim(&notes, true);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read(&notes).unwrap().starts_with(b"GIF89a"));
}

#[test]
fn a_result_of_another_kind_is_never_replaced_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let out = d.join("docking");
    run_into(d, &out);
    assert!(std::fs::read_to_string(out.join(".aeroarm-output")).unwrap().starts_with("kind: run\n"));
    std::fs::write(
        d.join("s.toml"),
        "base = \"base.toml\"\n[[grid]]\nkey = \"controller.epsilon\"\nvalues = [0.1, 0.3]\n",
    )
    .unwrap();
    let files = ["trajectory.csv", "summary.json", "view.html"];
    let before: Vec<Vec<u8>> = files.iter().map(|f| std::fs::read(out.join(f)).unwrap()).collect();
    let o = aeroarm(&["sweep", s(&d.join("s.toml")), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains(s(&out)) && e.contains("`aeroarm run`") && e.contains("aeroarm sweep") && e.contains("--force"),
        "{e}"
    );
    let after: Vec<Vec<u8>> = files.iter().map(|f| std::fs::read(out.join(f)).unwrap()).collect();
    assert_eq!(before, after);
    // a marker of an older aeroarm (no kind): the files tell the kind
    std::fs::write(out.join(".aeroarm-output"), "This directory holds the output of `aeroarm run`.\n").unwrap();
    let o = aeroarm(&["sweep", s(&d.join("s.toml")), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("records no kind"), "{}", stderr(&o));
    // an unknown kind is refused too
    std::fs::write(out.join(".aeroarm-output"), "kind: bench\n").unwrap();
    let o = aeroarm(&["run", s(&d.join("base.toml")), "--out", s(&out), "--no-plots", "-q"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("kind: bench"), "{}", stderr(&o));
    // the same kind replaces it; --force replaces another kind
    std::fs::write(out.join(".aeroarm-output"), "kind: run\n").unwrap();
    run_into(d, &out);
    let o = aeroarm(&["sweep", s(&d.join("s.toml")), "--out", s(&out), "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.join("trajectory.csv").exists());
    assert!(std::fs::read_to_string(out.join(".aeroarm-output")).unwrap().starts_with("kind: sweep\n"));
    // and a sweep is not replaced by a run
    let o = aeroarm(&["run", s(&d.join("base.toml")), "--out", s(&out), "--no-plots", "-q"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(out.join("runs.csv").exists());
}

#[test]
fn every_grid_point_and_sample_is_validated_before_anything_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("base.toml"), BASE).unwrap();
    // run 0 is valid; grid value -1.0 (line 6) and negative stiffness samples (line 13) are not
    std::fs::write(
        d.join("s.toml"),
        "# a campaign\nbase = \"base.toml\"\n\n[[grid]]\nkey = \"controller.epsilon\"\nvalues = [0.1, -1.0, 0.3]\n\
         [monte_carlo]\nsamples = 4\nseed = 0\n\n[[monte_carlo.parameters]]\nkey = \"contact.stiffness\"\n\
         normal = [100.0, 1000.0]\n",
    )
    .unwrap();
    let out = d.join("out");
    let o = aeroarm(&["sweep", s(&d.join("s.toml")), "--out", s(&out)]);
    let e = stderr(&o);
    // `seed` inside [monte_carlo] is an unknown key: fix the file and retry
    assert_eq!(o.status.code(), Some(2), "{e}");
    std::fs::write(
        d.join("s.toml"),
        "# a campaign\nbase = \"base.toml\"\n\n[[grid]]\nkey = \"controller.epsilon\"\nvalues = [0.1, -1.0, 0.3]\n\
         [monte_carlo]\nsamples = 4\n\n[[monte_carlo.parameters]]\nkey = \"contact.stiffness\"\n\
         normal = [100.0, 1000.0]\n",
    )
    .unwrap();
    let o = aeroarm(&["sweep", s(&d.join("s.toml")), "--out", s(&out)]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("s.toml") && e.contains("nothing was run"), "{e}");
    assert!(e.contains("line 6: grid[0]: controller.epsilon = -1: a number > 0"), "{e}");
    assert!(e.contains("line 12: monte_carlo.parameters[0]: contact.stiffness = -"), "{e}");
    assert!(!out.exists(), "nothing is written");
}
