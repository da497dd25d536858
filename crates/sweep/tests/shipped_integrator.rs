//! The shipped campaigns that run DP5 (`"sim.integrator" = "dp5"` in their `[set]`, or in every
//! bench task's `set`) give the verdicts of the scenarios' contract default, RK4 at 1e-4 s: every
//! run the same status and the same pass/fail, and the bench the same tuning choices. The metrics
//! of the runs that end `ok` agree to 1e-2 relative here: that catches a setting that goes wrong,
//! not the last digits (the saturation fractions count control samples at which a chattering flap
//! command is beyond its range, and RK4 at 1e-4 s is itself off by up to 2e-3 on them where DP5 is
//! the closer of the two to a high-accuracy solution; scripts/integrator_study.py checks the 1e-6
//! criterion of docs/performance.md against that solution).

use aeroarm_sweep::bench::{Bench, BenchFile};
use aeroarm_sweep::{RunRecord, Sweep, METRICS};
use std::path::{Path, PathBuf};

fn campaigns() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../campaigns")
}

/// The campaign text with its integrator keys removed (the scenario's own `[sim]`: RK4, 1e-4 s).
fn contract_default(text: &str) -> String {
    let keys = ["\"sim.integrator\"", "\"sim.rtol\"", "\"sim.atol\""];
    let mut out = String::new();
    for line in text.lines() {
        let l = line.trim_start();
        if keys.iter().any(|k| l.starts_with(k)) {
            continue;
        }
        if l.starts_with("set = {") && keys.iter().any(|k| l.contains(k)) {
            continue; // a bench task's set holds only the integrator keys
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

fn rel(a: f64, b: f64) -> f64 {
    if a.is_nan() && b.is_nan() {
        return 0.0;
    }
    (a - b).abs() / a.abs().max(b.abs()).max(1e-3)
}

fn same_verdicts(what: &str, dp5: &[RunRecord], rk4: &[RunRecord]) {
    assert_eq!(dp5.len(), rk4.len(), "{what}");
    let mut worst = (0.0, "");
    for (a, b) in dp5.iter().zip(rk4) {
        assert_eq!(
            (a.index, &a.status, a.pass),
            (b.index, &b.status, b.pass),
            "{what}: run {} ({})",
            a.index,
            b.reason
        );
        if b.status == "ok" {
            for (i, name) in METRICS.iter().enumerate() {
                let d = rel(a.metrics[i], b.metrics[i]);
                assert!(d <= 1e-2, "{what}: run {} {name}: dp5 {} rk4 {}", a.index, a.metrics[i], b.metrics[i]);
                if d > worst.0 {
                    worst = (d, name);
                }
            }
        }
    }
    println!(
        "{what}: {} runs, same statuses and verdicts; largest relative metric difference (ok runs) {:.1e} ({})",
        dp5.len(),
        worst.0,
        worst.1
    );
}

#[test]
fn the_dp5_sweeps_keep_the_contract_defaults_verdicts() {
    let mut checked = 0;
    for entry in std::fs::read_dir(campaigns()).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        if path.extension().is_none_or(|e| e != "toml") || !text.contains("base = ") || text.contains("[[task]]") {
            continue;
        }
        if !text.contains("\"sim.integrator\" = \"dp5\"") {
            continue;
        }
        let shipped = Sweep::load(&path).unwrap();
        let base_path = path.parent().unwrap().join(&shipped.file.base);
        let base_text = std::fs::read_to_string(&base_path).unwrap();
        let origin = path.display().to_string();
        let rk4 = Sweep::from_texts(&contract_default(&text), &origin, base_path, &base_text, "rk4").unwrap();
        assert_eq!(shipped.total(), rk4.total());
        let all: Vec<usize> = (0..shipped.total()).collect();
        let (a, b) = (shipped.run(&all, 0, &|_| {}), rk4.run(&all, 0, &|_| {}));
        same_verdicts(&origin, &a, &b);
        checked += 1;
    }
    assert!(checked >= 4, "the four DP5 sweeps: {checked} checked");
}

#[test]
fn the_dp5_bench_keeps_the_contract_defaults_tuning_and_verdicts() {
    // the shipped bench with fewer samples (its full run is in scripts/integrator_study.py):
    // every task and controller, the tuning run deciding on 1 training sample, 2 test samples
    let path = campaigns().join("bench_interaction.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("set = { \"sim.integrator\" = \"dp5\""), "the bench runs DP5");
    let small = text.replace("samples = 8\n", "samples = 2\n").replace("train_samples = 3\n", "train_samples = 1\n");
    let load = |t: &str| {
        let file: BenchFile = toml::from_str(t).unwrap();
        Bench::new(file, path.parent().unwrap(), "bench", t).unwrap()
    };
    let (dp5, rk4) = (load(&small), load(&contract_default(&small)));
    let (ta, tb) = (dp5.run_tuning(0), rk4.run_tuning(0));
    let runs = |r: &[aeroarm_sweep::bench::BenchRecord]| r.iter().map(|x| x.run.clone()).collect::<Vec<_>>();
    same_verdicts("bench tuning", &runs(&ta), &runs(&tb));
    let (ca, cb) = (dp5.choose(&ta), rk4.choose(&tb));
    assert_eq!(ca.iter().map(|c| c.chosen).collect::<Vec<_>>(), cb.iter().map(|c| c.chosen).collect::<Vec<_>>());
    let (ra, rb) = (dp5.run_test(&ca, 0, None), rk4.run_test(&cb, 0, None));
    same_verdicts("bench test", &runs(&ra), &runs(&rb));
}
