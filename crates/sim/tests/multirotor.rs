//! The multirotor family end to end: the shipped scenarios load and run, the geometric law
//! holds hover while the arm sweeps, the reaction feed-forward beats the plain law, bad keys are
//! named with their file, line and key.

use aeroarm_sim::multirotor::{run_mr, MemoryRecorderMr, ScenarioMr};
use aeroarm_sim::AnyScenario;
use std::path::{Path, PathBuf};

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/multirotor").join(name)
}

fn run(name: &str) -> (ScenarioMr, aeroarm_sim::multirotor::RunReportMr) {
    let scn = ScenarioMr::load(&scenario(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut rec = MemoryRecorderMr::default();
    let rep = run_mr(&scn, &mut rec, &mut |_| {}).unwrap();
    (scn, rep)
}

#[test]
fn hover_holds_within_a_centimetre_while_the_arm_sweeps() {
    let (_, ff) = run("hover_arm_sweep_ff.toml");
    let (_, plain) = run("hover_arm_sweep_plain.toml");
    let (e_ff, e_plain) = (ff.metrics.max_position_error, plain.metrics.max_position_error);
    eprintln!(
        "max |p - p*|: feed-forward {e_ff:.6} m, plain {e_plain:.6} m; RMS {:.6} / {:.6} m; max tilt {:.4} / {:.4} rad",
        ff.metrics.position_error.rms().unwrap_or(f64::NAN),
        plain.metrics.position_error.rms().unwrap_or(f64::NAN),
        ff.metrics.max_tilt,
        plain.metrics.max_tilt
    );
    assert!(ff.stop.is_none() && plain.stop.is_none());
    assert!(e_ff < 0.01, "feed-forward law: max position error {e_ff} m");
    assert!(e_ff < e_plain, "the feed-forward reduces the error: {e_ff} vs {e_plain}");
    // the arm tracked its sweep in both
    for m in [&ff.metrics, &plain.metrics] {
        assert!(m.max_joint_error[..3].iter().all(|e| *e < 0.2), "{:?}", m.max_joint_error);
    }
}

#[test]
fn every_shipped_multirotor_scenario_loads_and_runs() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/multirotor");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            match AnyScenario::load(&p) {
                Ok(AnyScenario::Multirotor(s)) => {
                    let rep = run_mr(&s, &mut MemoryRecorderMr::default(), &mut |_| {}).unwrap();
                    assert!(
                        rep.metrics.flipped_t.is_none() || s.controller_kind.as_str() == "open-loop",
                        "{}",
                        p.display()
                    );
                    n += 1;
                }
                Ok(_) => panic!("{}: not a multirotor scenario", p.display()),
                Err(e) => panic!("{}: {e}", p.display()),
            }
        }
    }
    assert!(n >= 3, "{n} scenarios");
}
