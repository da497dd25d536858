//! `aeroarm bench`: deterministic for any thread count and shard split, the same samples for
//! every controller, and clear errors for a bad bench file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn aeroarm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aeroarm")).args(args).output().unwrap()
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A small bench over two shipped tasks: 2 test and 1 training sample, 2 candidates each.
fn small_bench(dir: &Path, tune_b: &str) -> PathBuf {
    small_bench_of(dir, tune_b, ["dock.toml", "force_push.toml"], r#""contact.wall_x", uniform = [1.08, 1.12]"#)
}

/// [`small_bench`] on the task files `files` (dock, force-push) with the wall parameter `wall`.
fn small_bench_of(dir: &Path, tune_b: &str, files: [&str; 2], wall: &str) -> PathBuf {
    let tasks = repo().join("scenarios/tasks");
    let text = format!(
        r#"name = "small"
seed = 5
samples = 2
train_samples = 1

[[controller]]
kind = "paper"
tune = [{{ "controller.epsilon_m" = 0.2 }}, {{ "controller.epsilon_m" = 0.1 }}]

[[controller]]
kind = "paper-integral"
tune = {tune_b}

[[task]]
name = "dock"
base = "{dock}"
criteria = {{ contact_at_end = true }}
parameters = [{{ key = {wall} }}, {{ key = "contact.stiffness", log_uniform = [1e2, 1e5] }}]
set = {{ duration = 8.0 }}

[[task]]
name = "force-push"
base = "{push}"
criteria = {{ max_force_rmse = 0.3 }}
parameters = [{{ key = "contact.stiffness", log_uniform = [1e2, 1e5] }}]
set = {{ duration = 8.0 }}
"#,
        dock = tasks.join(files[0]).display(),
        push = tasks.join(files[1]).display(),
    );
    let p = dir.join("bench.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(name).display()))
}

#[test]
fn results_are_identical_for_one_and_two_threads_and_for_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let bench = small_bench(tmp.path(), r#"[{ "controller.integral.ki" = 1.0 }, { "controller.integral.ki" = 4.0 }]"#);
    let b = bench.to_str().unwrap();
    let (one, two) = (tmp.path().join("one"), tmp.path().join("two"));
    for (dir, threads) in [(&one, "1"), (&two, "2")] {
        let o = aeroarm(&["bench", b, "--out", dir.to_str().unwrap(), "--threads", threads]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for f in ["results.csv", "results.md", "results.json", "tuning.csv"] {
        assert_eq!(read(&one, f), read(&two, f), "{f} differs between 1 and 2 threads");
    }
    let csv = read(&one, "results.csv");
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 1 + 2 * 2 * 2, "header + tasks x controllers x samples");
    // every controller sees the same samples: same seeds in the same order on each task
    let seeds = |ctl: &str| -> Vec<String> {
        rows[1..]
            .iter()
            .filter(|r| r.split(',').nth(2) == Some(ctl))
            .map(|r| format!("{}:{}", r.split(',').nth(1).unwrap(), r.split(',').nth(5).unwrap()))
            .collect()
    };
    assert_eq!(seeds("paper"), seeds("paper-integral"));
    // the tuning seeds are not the test seeds
    let tuning = read(&one, "tuning.csv");
    let tuning_seeds: Vec<&str> = tuning.lines().skip(1).map(|r| r.split(',').nth(5).unwrap()).collect();
    assert!(seeds("paper").iter().all(|s| !tuning_seeds.contains(&s.split(':').nth(1).unwrap())));
    // two shards hold exactly the full result's rows
    let mut sharded: Vec<String> = Vec::new();
    for k in ["1/2", "2/2"] {
        let d = tmp.path().join(k.replace('/', "of"));
        let o = aeroarm(&["bench", b, "--out", d.to_str().unwrap(), "--shard", k]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        sharded.extend(read(&d, "results.csv").lines().skip(1).map(String::from));
    }
    let mut full: Vec<String> = rows[1..].iter().map(|s| s.to_string()).collect();
    full.sort();
    sharded.sort();
    assert_eq!(full, sharded);
}

#[test]
fn tuning_picks_the_better_candidate_on_the_training_set() {
    // paper-integral with k_I = 0 cannot remove the offset, 4 does: with a criterion on the final
    // position error the tuning run must choose candidate 1 (and the paper's law scores its own)
    let tmp = tempfile::tempdir().unwrap();
    let bench = small_bench(tmp.path(), r#"[{ "controller.integral.ki" = 0.0 }, { "controller.integral.ki" = 4.0 }]"#);
    let text = std::fs::read_to_string(&bench)
        .unwrap()
        .replace("criteria = { contact_at_end = true }", "criteria = { max_final_position_error = 0.02 }")
        .replace("set = { duration = 8.0 }", "");
    std::fs::write(&bench, text).unwrap();
    let out = tmp.path().join("o");
    let o = aeroarm(&["bench", bench.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_str(&read(&out, "results.json")).unwrap();
    let pi = &json["controllers"][1];
    assert_eq!(pi["label"], "paper-integral");
    assert_eq!(pi["chosen_candidate"], 1, "{pi}");
    let scores = pi["tuning_scores"].as_array().unwrap();
    assert!(scores[1]["success_rate"].as_f64().unwrap() > scores[0]["success_rate"].as_f64().unwrap(), "{pi}");
}

#[test]
fn a_bad_bench_file_is_exit_2_naming_the_problem_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    // unequal tuning budgets
    let bench = small_bench(tmp.path(), r#"[{ "controller.integral.ki" = 1.0 }]"#);
    let out = tmp.path().join("o");
    let o = aeroarm(&["bench", bench.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("same tuning budget") && err.contains("paper-integral"), "{err}");
    assert!(!out.exists());
    // a candidate that makes an invalid scenario names its key
    let bench = small_bench(tmp.path(), r#"[{ "controller.integral.ki" = 1.0 }, { "controller.integral.ki" = -4.0 }]"#);
    let o = aeroarm(&["bench", bench.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("controller.integral.ki"), "{err}");
    assert!(!out.exists());
}

const FIGURES: [&str; 7] = [
    "success_rate",
    "box_force_rmse",
    "box_peak_impact_force",
    "box_time_to_steady_contact",
    "box_final_position_error",
    "box_saturated_s",
    "box_arm_energy",
];

fn assert_figures(dir: &Path) {
    for stem in FIGURES {
        let png = std::fs::read(dir.join(format!("{stem}.png")))
            .unwrap_or_else(|e| panic!("{stem}.png in {}: {e}", dir.display()));
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png");
        let svg = read(dir, &format!("{stem}.svg"));
        assert!(svg.starts_with("<svg") && svg.contains("paper-integral"), "{stem}.svg");
    }
}

fn run_ok(args: &[&str]) {
    let o = aeroarm(args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
}

/// exit 2, nothing written to `out`, and the message contains `want`
fn refused(args: &[&str], out: &Path, want: &str) {
    let o = aeroarm(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(want), "{args:?}: {want:?} not in {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists(), "{args:?} wrote {}", out.display());
}

#[test]
fn merged_shards_equal_the_unsharded_run_and_bad_sets_of_shards_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let bench = small_bench(tmp.path(), r#"[{ "controller.integral.ki" = 1.0 }, { "controller.integral.ki" = 4.0 }]"#);
    let b = bench.to_str().unwrap();
    let path = |name: &str| tmp.path().join(name);
    let s = |p: &PathBuf| p.to_str().unwrap().to_string();
    let full = path("full");
    run_ok(&["bench", b, "--out", &s(&full)]);
    assert_figures(&full);
    for k in 1..=3 {
        run_ok(&["bench", b, "--out", &s(&path(&format!("s{k}"))), "--shard", &format!("{k}/3")]);
    }
    let json: serde_json::Value = serde_json::from_str(&read(&path("s2"), "results.json")).unwrap();
    assert_eq!(json["shard"], "2/3");
    assert_eq!(json["test_runs"], 8);
    assert!(json["fingerprint"].as_str().is_some_and(|f| f.len() == 16), "{json}");
    // in any order
    let merged = path("merged");
    run_ok(&["bench-merge", &s(&path("s3")), &s(&path("s1")), &s(&path("s2")), "--out", &s(&merged)]);
    for f in ["results.csv", "results.md", "results.json", "tuning.csv"] {
        assert_eq!(read(&full, f), read(&merged, f), "{f}: merged shards differ from the unsharded run");
    }
    assert_figures(&merged);

    let none = path("none");
    let (s1, s2, s3) = (s(&path("s1")), s(&path("s2")), s(&path("s3")));
    refused(&["bench-merge", &s1, &s3, "--out", &s(&none)], &none, "missing");
    refused(&["bench-merge", &s1, &s2, &s3, &s2, "--out", &s(&none)], &none, "overlap");
    refused(&["bench-merge", &s1, &s2, &s3, &s(&full), "--out", &s(&none)], &none, "overlap");
    refused(&["bench-merge", &s1, &s(&tmp.path().join("nowhere")), "--out", &s(&none)], &none, "results.json");
    // a shard of another bench (another seed)
    let other_dir = path("other");
    std::fs::create_dir(&other_dir).unwrap();
    let other = small_bench(&other_dir, r#"[{ "controller.integral.ki" = 1.0 }, { "controller.integral.ki" = 4.0 }]"#);
    std::fs::write(&other, std::fs::read_to_string(&other).unwrap().replace("seed = 5", "seed = 6")).unwrap();
    run_ok(&["bench", other.to_str().unwrap(), "--out", &s(&path("o2")), "--shard", "2/3"]);
    refused(&["bench-merge", &s1, &s(&path("o2")), &s3, "--out", &s(&none)], &none, "not a shard of the same bench");
    // a row edited into another shard's sample set
    let s2b = path("s2b");
    std::fs::create_dir(&s2b).unwrap();
    for f in ["results.json", "tuning.csv"] {
        std::fs::copy(path("s2").join(f), s2b.join(f)).unwrap();
    }
    let csv = read(&path("s2"), "results.csv").replacen(",dock,paper,", ",dock,nobody,", 1);
    std::fs::write(s2b.join("results.csv"), csv).unwrap();
    refused(&["bench-merge", &s1, &s(&s2b), &s3, "--out", &s(&none)], &none, "controller \"nobody\"");
}

/// The 3-D bench (campaigns/bench_interaction_3d.toml's tasks on the yawed and inclined wall) is
/// deterministic like the planar one: the same files for one and two threads, shards that hold
/// exactly the full run's rows and merge back to it.
#[test]
fn the_3d_bench_is_identical_for_one_and_two_threads_shards_and_merged_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let bench = small_bench_of(
        tmp.path(),
        r#"[{ "controller.integral.ki" = 1.0 }, { "controller.integral.ki" = 4.0 }]"#,
        ["dock_3d.toml", "force_push_3d.toml"],
        r#""contact.wall_point[0]", uniform = [0.31, 0.35]"#,
    );
    let one = same_for_threads_shards_and_merge(tmp.path(), &bench);
    let csv = read(&one, "results.csv");
    assert_eq!(csv.lines().count(), 1 + 2 * 2 * 2, "header + tasks x controllers x samples");
}

/// Runs `bench` (its outputs under `dir`) with one and two threads and as two shards merged back,
/// asserts the four result files are identical in all three, and returns the one-thread output.
fn same_for_threads_shards_and_merge(dir: &Path, bench: &Path) -> PathBuf {
    let b = bench.to_str().unwrap();
    let path = |name: &str| dir.join(name);
    let s = |p: &PathBuf| p.to_str().unwrap().to_string();
    let (one, two) = (path("one"), path("two"));
    run_ok(&["bench", b, "--out", &s(&one), "--threads", "1"]);
    run_ok(&["bench", b, "--out", &s(&two), "--threads", "2"]);
    for f in ["results.csv", "results.md", "results.json", "tuning.csv"] {
        assert_eq!(read(&one, f), read(&two, f), "{f} differs between 1 and 2 threads");
    }
    for k in 1..=2 {
        run_ok(&["bench", b, "--out", &s(&path(&format!("s{k}"))), "--shard", &format!("{k}/2")]);
    }
    let merged = path("merged");
    run_ok(&["bench-merge", &s(&path("s2")), &s(&path("s1")), "--out", &s(&merged)]);
    for f in ["results.csv", "results.md", "results.json", "tuning.csv"] {
        assert_eq!(read(&one, f), read(&merged, f), "{f}: merged shards differ from the unsharded run");
    }
    one
}

/// The multirotor bench (campaigns/bench_interaction_mr.toml, the hexacopter370 on the 3-D
/// bench's wall), reduced to its baseline and one force law and to 2 test and 1 training sample,
/// is deterministic like the others: the same files for one and two threads, shards that hold
/// exactly the full run's rows and merge back to it.
#[test]
fn the_multirotor_bench_is_identical_for_one_and_two_threads_shards_and_merged_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let full = std::fs::read_to_string(repo().join("campaigns/bench_interaction_mr.toml")).unwrap();
    // keep the header, the controllers geometric-ff and hybrid-force, and every task
    let mut text = String::new();
    for (i, block) in full.split("\n[[").enumerate() {
        let keep = i == 0
            || block.starts_with("task]]")
            || block.contains(r#"kind = "geometric-ff""#)
            || block.contains(r#"kind = "hybrid-force""#);
        if keep {
            text.push_str(if i == 0 { "" } else { "\n[[" });
            text.push_str(block);
        }
    }
    let tasks = repo().join("scenarios");
    let text = text
        .replace("samples = 4\n", "samples = 2\n")
        .replace("train_samples = 2\n", "train_samples = 1\n")
        .replace("\"../scenarios", &format!("\"{}", tasks.display()));
    assert!(text.contains("samples = 2\ntrain_samples = 1\n") && text.contains("dock_mr.toml"), "{text}");
    let bench = tmp.path().join("bench_mr.toml");
    std::fs::write(&bench, text).unwrap();
    let one = same_for_threads_shards_and_merge(tmp.path(), &bench);
    let csv = read(&one, "results.csv");
    assert_eq!(csv.lines().count(), 1 + 3 * 2 * 2, "header + tasks x controllers x samples");
    // every row ran to its end (no run refused or stopped) and the table names the multirotor laws
    assert!(csv.lines().skip(1).all(|r| r.split(',').nth(6) == Some("ok")), "{csv}");
    let md = read(&one, "results.md");
    assert!(md.contains("| geometric-ff |") && md.contains("| hybrid-force |"), "{md}");
}
