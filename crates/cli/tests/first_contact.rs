//! First contact: a wrong kind of file or directory says what it is and what to run; a file where
//! a directory is wanted is bad input (exit 2); unknown keys suggest the nearest known one; the
//! run's summary line names view.html.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{aeroarm, write};

fn repo(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel).display().to_string()
}

/// Exit 2 with a stderr that contains every one of `needles`.
fn bad_input(o: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for n in needles {
        assert!(err.contains(n), "expected {n:?} in:\n{err}");
    }
}

#[test]
fn a_campaign_given_to_a_scenario_command_says_it_is_a_campaign() {
    let tmp = tempfile::tempdir().unwrap();
    let campaign = repo("campaigns/payload_mass.toml");
    let out = tmp.path().join("out");
    let expected = format!(
        "{campaign} looks like a campaign (it has `base` and `[[grid]]`), not a scenario: use `aeroarm sweep {campaign}"
    );
    bad_input(&aeroarm(&["validate", &campaign]), &[&expected]);
    bad_input(&aeroarm(&["check", &campaign]), &[&expected]);
    bad_input(&aeroarm(&["run", &campaign, "--out", out.to_str().unwrap()]), &[&expected]);
    assert!(!out.exists(), "nothing is written");
    let scn = write(tmp.path(), "s.toml", "duration = 0.1\n");
    bad_input(&aeroarm(&["compare", &scn, &campaign, "--out", out.to_str().unwrap()]), &[&expected]);
    assert!(!out.exists());
}

#[test]
fn a_scenario_given_to_sweep_says_it_is_a_scenario() {
    let tmp = tempfile::tempdir().unwrap();
    let scn = repo("scenarios/docking.toml");
    let out = tmp.path().join("out");
    let o = aeroarm(&["sweep", &scn, "--out", out.to_str().unwrap()]);
    bad_input(
        &o,
        &[
            &format!("{scn} looks like a scenario (it has `duration`"),
            &format!("not a campaign: use `aeroarm run {scn}"),
        ],
    );
    assert!(!String::from_utf8_lossy(&o.stderr).contains("unknown field"));
    assert!(!out.exists());
}

fn sweep_dir(tmp: &Path, marker: bool) -> PathBuf {
    let d = tmp.join(if marker { "sweep" } else { "old_sweep" });
    std::fs::create_dir_all(&d).unwrap();
    if marker {
        write(&d, ".aeroarm-output", "kind: sweep\n");
    }
    write(&d, "runs.csv", "index,status\n0,ok\n");
    write(&d, "summary.json", "{\"runs\": 1}\n");
    d
}

#[test]
fn plot_view_and_animate_of_a_sweep_directory_say_it_is_one() {
    let tmp = tempfile::tempdir().unwrap();
    for marker in [true, false] {
        let d = sweep_dir(tmp.path(), marker);
        let ds = d.to_str().unwrap();
        let gif = tmp.path().join("a.gif");
        for (cmd, o) in [
            ("plot", aeroarm(&["plot", ds])),
            ("view", aeroarm(&["view", ds])),
            ("animate", aeroarm(&["animate", ds, "--gif", gif.to_str().unwrap()])),
        ] {
            bad_input(
                &o,
                &[&format!("{ds} is a sweep's directory"), &format!("`aeroarm {cmd}` takes the --out directory")],
            );
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!err.contains("contact_model") && !err.contains("older aeroarm"), "{err}");
        }
        assert!(!d.join("view.html").exists() && !gif.exists());
    }
}

#[test]
fn a_file_where_a_directory_is_wanted_is_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let file = write(tmp.path(), "notes.txt", "mine\n");
    bad_input(&aeroarm(&["view", &file]), &[&format!("{file} is a file, not a directory")]);
    bad_input(&aeroarm(&["plot", &file]), &[&format!("{file} is a file, not a directory")]);
    let scn = write(tmp.path(), "s.toml", "duration = 0.1\n");
    let msg = format!("--out {file}: a file is there, not a directory");
    bad_input(&aeroarm(&["run", &scn, "--out", &file, "--quiet"]), &[&msg]);
    bad_input(&aeroarm(&["run", &scn, "--out", &file, "--quiet", "--force"]), &[&msg]);
    bad_input(&aeroarm(&["sweep", &repo("campaigns/payload_mass.toml"), "--out", &file]), &[&msg]);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine\n", "the file is untouched");
}

#[test]
fn unknown_keys_suggest_the_nearest_known_one() {
    let tmp = tempfile::tempdir().unwrap();
    let scn = write(tmp.path(), "s.toml", "duration = 1.0\n[contact]\nstifness = 1.0\n");
    bad_input(
        &aeroarm(&["validate", &scn]),
        &[
            "TOML parse error at line 3, column 1",
            "unknown field `stifness`, expected one of",
            "\nunknown key `stifness` in [contact]; did you mean `stiffness`?\n",
        ],
    );
    let scn = write(tmp.path(), "s.toml", "durration = 1.0\n");
    bad_input(&aeroarm(&["validate", &scn]), &["unknown key `durration` at the top level; did you mean `duration`?"]);
    let scn = write(tmp.path(), "s.toml", "duration = 1.0\n[controller.modle]\n");
    bad_input(&aeroarm(&["validate", &scn]), &["unknown key `modle` in [controller]; did you mean `model`?"]);
    // nothing close: no suggestion
    let scn = write(tmp.path(), "s.toml", "duration = 1.0\n[contact]\nzzzzzz = 1.0\n");
    let o = aeroarm(&["validate", &scn]);
    bad_input(&o, &["unknown field `zzzzzz`"]);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("did you mean"));
    // a campaign's own keys too
    write(tmp.path(), "base.toml", "duration = 0.1\n");
    let c =
        write(tmp.path(), "c.toml", "base = \"base.toml\"\nseeed = 1\n[[grid]]\nkey = \"duration\"\nvalues = [0.1]\n");
    let out = tmp.path().join("out");
    bad_input(
        &aeroarm(&["sweep", &c, "--out", out.to_str().unwrap()]),
        &["line 2, column 1", "unknown key `seeed` at the top level; did you mean `seed`?"],
    );
}

#[test]
fn the_summary_line_names_view_html() {
    let tmp = tempfile::tempdir().unwrap();
    let scn = write(tmp.path(), "s.toml", "name = \"short\"\nduration = 0.05\n");
    let out = tmp.path().join("out");
    let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap(), "--no-plots"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    let view = out.join("view.html");
    assert!(err.contains(&format!("-> {} (view: {})\n", out.display(), view.display())), "{err}");
    assert!(view.is_file());
    let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap(), "--no-plots", "--no-view"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(&format!("-> {}\n", out.display())) && !err.contains("(view:"), "{err}");
}
