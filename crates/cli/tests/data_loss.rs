//! Issue 14, "Data loss": no command replaces a file it did not write, or a result of another
//! kind, without `--force`; an interrupted sweep loses no finished run and resumes to the same
//! result; an invalid grid point or sample is refused before anything runs.

use std::path::Path;
use std::process::{Command, Output};

mod common;
use common::stderr;

fn aeroarm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aeroarm")).args(args).output().unwrap()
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
    // nor does a foreign file where the GIF is written first
    let tmp_name = d.join("new.gif.partial");
    std::fs::write(&tmp_name, "precious\n").unwrap();
    let o = anim(&d.join("new.gif"), false);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&tmp_name).unwrap(), "precious\n");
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

const GRID: &str = "base = \"base.toml\"\nseed = 2\n[[grid]]\nkey = \"controller.epsilon\"\nvalues = [0.1, 0.3]\n\
    [monte_carlo]\nsamples = 5\n[[monte_carlo.parameters]]\nkey = \"sensors.noise.x\"\nuniform = [0.0, 0.01]\n";

/// summary.json without its wall-clock fields (the only ones that depend on the machine).
fn summary_sans_time(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let m = v.as_object_mut().unwrap();
    m.remove("wall_clock_s").unwrap();
    m.remove("runs_per_s").unwrap();
    v
}

fn assert_same_result(a: &Path, b: &Path) {
    assert_eq!(std::fs::read(a.join("runs.csv")).unwrap(), std::fs::read(b.join("runs.csv")).unwrap());
    assert_eq!(summary_sans_time(a), summary_sans_time(b));
    for p in ["runs.csv.partial", "sweep.json.partial"] {
        assert!(!b.join(p).exists(), "{p} left behind");
    }
}

#[test]
fn an_interrupted_sweep_keeps_its_finished_runs_and_resumes_to_the_same_result() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("base.toml"), BASE).unwrap();
    std::fs::write(d.join("s.toml"), GRID).unwrap();
    let sw = d.join("s.toml");
    let (full, part) = (d.join("full"), d.join("part"));
    assert!(aeroarm(&["sweep", s(&sw), "--out", s(&full)]).status.success());
    // stopped after 3 runs, as by Ctrl-C
    let o = Command::new(env!("CARGO_BIN_EXE_aeroarm"))
        .args(["sweep", s(&sw), "--out", s(&part), "--threads", "2"])
        .env("AEROARM_TEST_INTERRUPT_AFTER", "3")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("interrupted") && e.contains("--resume") && e.lines().count() == 1, "{e}");
    let rows = std::fs::read_to_string(part.join("runs.csv.partial")).unwrap();
    assert!(rows.lines().count() >= 4, "header and the finished runs: {rows}");
    assert!(!part.join("summary.json").exists() && !part.join("runs.csv").exists());
    // rerunning without --resume does not throw the finished runs away
    let o = aeroarm(&["sweep", s(&sw), "--out", s(&part)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted sweep") && stderr(&o).contains("--resume"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(part.join("runs.csv.partial")).unwrap(), rows);
    // a different campaign does not resume it
    std::fs::write(d.join("other.toml"), GRID.replace("seed = 2", "seed = 3")).unwrap();
    let o = aeroarm(&["sweep", s(&d.join("other.toml")), "--out", s(&part), "--resume"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("another sweep"), "{}", stderr(&o));
    let o = aeroarm(&["sweep", s(&sw), "--out", s(&part), "--resume", "--threads", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("resumed"), "{}", stderr(&o));
    assert_same_result(&full, &part);
    // resuming a finished sweep changes nothing
    let o = aeroarm(&["sweep", s(&sw), "--out", s(&part), "--resume"]);
    assert!(o.status.success() && stderr(&o).contains("already complete"), "{}", stderr(&o));
    assert_same_result(&full, &part);

    // a crash mid-write: the partial file cut to 2 rows and half of a third
    let cut = d.join("cut");
    let o = Command::new(env!("CARGO_BIN_EXE_aeroarm"))
        .args(["sweep", s(&sw), "--out", s(&cut), "--threads", "1"])
        .env("AEROARM_TEST_INTERRUPT_AFTER", "6")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(130));
    let text = std::fs::read_to_string(cut.join("runs.csv.partial")).unwrap();
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let torn = format!("{}{}{}", lines[0], lines[1..3].concat(), &lines[3][..lines[3].len() / 2]);
    std::fs::write(cut.join("runs.csv.partial"), torn).unwrap();
    let o = aeroarm(&["sweep", s(&sw), "--out", s(&cut), "--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("2 resumed, 8 run now"), "{}", stderr(&o));
    assert_same_result(&full, &cut);

    // --resume on a run's directory is refused
    let run = d.join("run");
    run_into(d, &run);
    let o = aeroarm(&["sweep", s(&sw), "--out", s(&run), "--resume"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// Send SIGINT to a child once `ready` holds, and wait for it (at most 60 s).
fn interrupt_when(child: &mut std::process::Child, ready: impl Fn() -> bool) -> std::process::ExitStatus {
    let t0 = std::time::Instant::now();
    while !ready() {
        assert!(t0.elapsed().as_secs() < 60, "never ready");
        if let Some(st) = child.try_wait().unwrap() {
            panic!("ended before the signal: {st}");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
    loop {
        if let Some(st) = child.try_wait().unwrap() {
            return st;
        }
        if t0.elapsed().as_secs() > 60 {
            child.kill().unwrap();
            panic!("did not stop on SIGINT");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

#[cfg(unix)]
#[test]
fn sigint_stops_a_run_and_a_sweep_in_one_line_and_leaves_partial_files() {
    use std::process::Stdio;
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("long.toml"), "duration = 3000.0\n[sim]\noutput_rate = 50.0\n").unwrap();
    let out = d.join("run");
    let mut child = Command::new(env!("CARGO_BIN_EXE_aeroarm"))
        .args(["run", s(&d.join("long.toml")), "--out", s(&out), "--no-plots"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let partial = out.join("trajectory.csv.partial");
    let st = interrupt_when(&mut child, || std::fs::metadata(&partial).is_ok_and(|m| m.len() > 10_000));
    let mut e = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut e).unwrap();
    assert_eq!(st.code(), Some(130), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains("interrupted (SIGINT)") && e.contains("trajectory.csv.partial"), "{e}");
    assert!(partial.exists() && !out.join("summary.json").exists() && !out.join("trajectory.csv").exists());

    // a sweep: SIGINT after two finished runs, then --resume equals an uninterrupted sweep
    std::fs::write(d.join("base.toml"), "duration = 60.0\n[sim]\noutput_rate = 50.0\n").unwrap();
    std::fs::write(d.join("s.toml"), GRID).unwrap();
    let sw = d.join("s.toml");
    let (full, part) = (d.join("full"), d.join("part"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_aeroarm"))
        .args(["sweep", s(&sw), "--out", s(&part), "--threads", "1"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let rows = part.join("runs.csv.partial");
    let st = interrupt_when(&mut child, || std::fs::read_to_string(&rows).is_ok_and(|t| t.lines().count() >= 3));
    let mut e = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut e).unwrap();
    assert_eq!(st.code(), Some(130), "{e}");
    assert!(e.contains("interrupted (SIGINT)"), "{e}");
    assert!(!part.join("summary.json").exists());
    let o = aeroarm(&["sweep", s(&sw), "--out", s(&part), "--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(aeroarm(&["sweep", s(&sw), "--out", s(&full)]).status.success());
    assert_same_result(&full, &part);
}

/// `aeroarm sweep ARGS` in `dir`, interrupted (exit 130) after `after` new runs when given.
fn sweep_in(dir: &Path, args: &[&str], after: Option<usize>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_aeroarm"));
    c.current_dir(dir).arg("sweep").args(args);
    if let Some(n) = after {
        c.env("AEROARM_TEST_INTERRUPT_AFTER", n.to_string());
    }
    c.output().unwrap()
}

fn finished_rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("runs.csv.partial")).unwrap().lines().count() - 1
}

#[test]
fn resume_knows_the_campaign_by_any_spelling_of_its_path_and_refuses_another_or_an_edited_one() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::create_dir(d.join("sub")).unwrap();
    std::fs::write(d.join("base.toml"), BASE).unwrap();
    std::fs::write(d.join("s.toml"), GRID).unwrap();
    let abs = d.join("s.toml");
    let full = d.join("full");
    assert!(aeroarm(&["sweep", s(&abs), "--out", s(&full), "--threads", "1"]).status.success());

    // interrupted as an absolute path; resumed (and interrupted again) as a relative one, as
    // ./s.toml and as sub/../s.toml from the directory, and from elsewhere
    let o = sweep_in(d, &[s(&abs), "--out", "part", "--threads", "1"], Some(2));
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let mut rows = finished_rows(&d.join("part"));
    for spelling in ["s.toml", "./s.toml", "sub/../s.toml"] {
        let o = sweep_in(d, &[spelling, "--out", "part", "--resume", "--threads", "1"], Some(2));
        assert_eq!(o.status.code(), Some(130), "{spelling}: {}", stderr(&o));
        let now = finished_rows(&d.join("part"));
        assert_eq!(now, rows + 2, "{spelling}: resumed, two more runs");
        rows = now;
    }

    // refused, exit 2, the finished rows untouched: another campaign file (even with the same
    // text), another shard, an edited campaign, an edited base scenario
    let before = std::fs::read_to_string(d.join("part/runs.csv.partial")).unwrap();
    std::fs::write(d.join("copy.toml"), GRID).unwrap();
    let refused = |args: &[&str], why: &str| {
        let o = sweep_in(d, args, None);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(why) && e.contains("--resume part") && e.contains("--force"), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{e}");
        assert_eq!(std::fs::read_to_string(d.join("part/runs.csv.partial")).unwrap(), before);
    };
    let copy = d.join("copy.toml").canonicalize().unwrap();
    let mine = abs.canonicalize().unwrap();
    refused(
        &["copy.toml", "--out", "part", "--resume"],
        &format!(
            "another sweep: it holds an interrupted run of the campaign {}, not {}",
            mine.display(),
            copy.display()
        ),
    );
    refused(&["s.toml", "--out", "part", "--resume", "--shard", "2/2"], "it holds shard 1/1 of this campaign, not 2/2");
    std::fs::write(d.join("s.toml"), GRID.replace("samples = 5", "samples = 4")).unwrap();
    refused(&["s.toml", "--out", "part", "--resume"], &format!("the campaign {} changed since", mine.display()));
    std::fs::write(d.join("s.toml"), GRID).unwrap();
    std::fs::write(d.join("base.toml"), BASE.replace("0.3", "0.4")).unwrap();
    let base = d.join("base.toml").canonicalize().unwrap();
    refused(&["s.toml", "--out", "part", "--resume"], &format!("the base scenario {} changed since", base.display()));

    // restored, it resumes to the uninterrupted sweep's result (but for the base path as spelled)
    std::fs::write(d.join("base.toml"), BASE).unwrap();
    let o = sweep_in(&d.join("sub"), &["../s.toml", "--out", "../part", "--resume", "--threads", "1"], None);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains(&format!("({rows} resumed, {} run now)", 10 - rows)), "{}", stderr(&o));
    let part = d.join("part");
    assert_eq!(std::fs::read(full.join("runs.csv")).unwrap(), std::fs::read(part.join("runs.csv")).unwrap());
    let (mut a, mut b) = (summary_sans_time(&full), summary_sans_time(&part));
    for v in [&mut a, &mut b] {
        v["sweep"].as_object_mut().unwrap().remove("base").unwrap();
    }
    assert_eq!(a, b);
    assert!(!part.join("sweep.json.partial").exists());
}
