//! A sweep over a 3-D base runs its eligible runs in the 3-D SIMD lanes (`aeroarm_sim::batch`)
//! and the others on the scalar path, and its runs.csv is byte for byte the one of every run
//! alone (`Sweep::run_one`, the scalar path), for any thread count and any shard split.

use aeroarm_sweep::{merge_runs_csv, parse_runs_csv, runs_csv, shard_indices, Sweep, METRICS};
use std::path::PathBuf;

/// The shipped 3-D docking, shortened: the vehicle starts at its set point and the arm extends
/// into walls drawn at different distances and yaws (contact at different times, or never), with
/// sensor noise and actuator lags drawn per sample (some push so hard that the vehicle tilts
/// past its envelope and stops); half of the grid has a Hunt-Crossley wall
/// (not a lane: those runs take the scalar path in the same call). 2 x 19 = 38 runs: a full chunk
/// of 32 (8 lanes' worth at width 4, a finished lane taking the next run) and a remainder of 6.
fn sweep() -> Sweep {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/3d/docking_3d.toml");
    let base = std::fs::read_to_string(&path).unwrap();
    let text = r#"base = "docking_3d.toml"
seed = 7
[set]
duration = 2.5
"sim.output_rate" = 20.0
"initial.q" = [0.75, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.05]
"reference.x" = 0.75
"reference.d_e" = [[0.0, 0.05], [0.3, 0.05], [1.3, 0.2]]
[[grid]]
key = "contact.model"
values = ["kelvin-voigt", "hunt-crossley"]
[monte_carlo]
samples = 19
[[monte_carlo.parameters]]
key = "contact.wall_point[0]"
uniform = [1.0, 1.2]
[[monte_carlo.parameters]]
key = "contact.wall_normal[1]"
uniform = [-0.3, 0.3]
[[monte_carlo.parameters]]
key = "sensors.noise.x"
uniform = [0.0, 0.01]
[[monte_carlo.parameters]]
key = "sensors.noise.pitch"
uniform = [0.0, 0.005]
[[monte_carlo.parameters]]
key = "actuators.time_constant.thrust"
log_uniform = [1e-3, 0.05]
[criteria]
after = 1.0
max_position_error = 0.05
min_time_in_contact = 0.5
"#;
    Sweep::from_texts(text, "lanes_3d.toml", path, &base, "lanes_3d").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_3d_sweep_runs_in_lanes_and_its_runs_csv_is_the_scalar_one_byte_for_byte() {
    let s = sweep();
    assert!(s.is_3d());
    let keys = s.parameter_keys();
    let all: Vec<usize> = (0..s.total()).collect();
    assert_eq!(all.len(), 38);
    let (recs, stats) = s.run_counted(&all, 1, &|_| {});
    eprintln!("{stats:?}");
    let lanes = runs_csv(&keys, &recs);
    // the Kelvin-Voigt half in lanes (unless lanes are switched off), the Hunt-Crossley half scalar
    if aeroarm_sim::batch::width() >= 2 {
        assert_eq!((stats.lane_jobs, stats.scalar_jobs), (19, 19), "{stats:?}");
        assert!(stats.batched_steps > 100_000 && stats.redone_steps > 0, "{stats:?}");
    }
    // every run alone, on the scalar path
    let alone: Vec<_> = all.iter().map(|&i| s.run_one(i)).collect();
    assert_eq!(lanes, runs_csv(&keys, &alone));
    // the campaign is what it says: contact at different times, or never; the runs that push
    // hardest into a near wall tilt past limits.max_tilt and stop early (their lane takes the next
    // run), the others run to the end
    let (_, parsed) = parse_runs_csv(&lanes).unwrap();
    let c = METRICS.iter().position(|m| *m == "time_in_contact").unwrap();
    let t_in_contact: Vec<f64> = parsed.iter().map(|r| r.metrics[c]).collect();
    assert!(t_in_contact.iter().filter(|&&t| t > 0.0).count() >= 20, "{t_in_contact:?}");
    assert!(t_in_contact.contains(&0.0), "{t_in_contact:?}");
    let count = |status: &str| parsed.iter().filter(|r| r.status == status).count();
    assert!(count("ok") >= 15 && count("limit") >= 5 && count("ok") + count("limit") == 38, "{lanes}");
    let mut distinct = t_in_contact.clone();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    assert!(distinct.len() >= 20, "{distinct:?}");
    // threads and shards: the same bytes
    assert_eq!(runs_csv(&keys, &s.run(&all, 2, &|_| {})), lanes);
    let parts: Vec<String> =
        (1..=3).map(|k| runs_csv(&keys, &s.run(&shard_indices(s.total(), k, 3), 2, &|_| {}))).collect();
    assert_eq!(merge_runs_csv(&parts, s.total()).unwrap(), lanes);
}
