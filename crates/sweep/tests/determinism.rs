//! Campaign determinism: the same runs.csv for any thread count and any shard split; a bad sample
//! is a failed run, never a crash of the sweep.

use aeroarm_sweep::{merge_runs_csv, parse_runs_csv, runs_csv, shard_indices, Sweep, SweepFile};
use std::path::PathBuf;

const BASE: &str = r#"duration = 0.6
[contact]
model = "kelvin-voigt"
wall_x = 0.25
[reference]
d_e = [[0.1, 0.05], [0.5, 0.12]]
[sim]
output_rate = 50.0
"#;

fn sweep(extra: &str) -> Sweep {
    let text = format!(
        r#"base = "unused.toml"
seed = 11
[[grid]]
key = "controller.kind"
values = ["paper", "vtol-baseline"]
[monte_carlo]
samples = 5
[[monte_carlo.parameters]]
key = "sensors.noise.theta"
uniform = [0.0, 0.005]
[[monte_carlo.parameters]]
key = "contact.stiffness"
log_uniform = [1e2, 1e4]
[[monte_carlo.parameters]]
key = "disturbances.wind[0]"
normal = [0.0, 0.3]
[criteria]
max_position_error = 0.05
{extra}"#
    );
    let file: SweepFile = toml::from_str(&text).unwrap();
    let base = format!("{BASE}[disturbances]\nwind = [0.0, 0.0]\n");
    Sweep::new(file, &base, PathBuf::from("base.toml"), "t").unwrap()
}

#[test]
fn same_runs_for_any_thread_count() {
    let s = sweep("");
    let all: Vec<usize> = (0..s.total()).collect();
    let one = runs_csv(&s.parameter_keys(), &s.run(&all, 1, &|_| {}));
    let two = runs_csv(&s.parameter_keys(), &s.run(&all, 2, &|_| {}));
    assert_eq!(one, two);
    assert_eq!(one.lines().count(), 1 + 10);
    // the noise really varies between samples and is shared between the two controllers
    let (_, recs) = parse_runs_csv(&one).unwrap();
    assert_ne!(recs[0].params[1], recs[1].params[1]);
    assert_eq!(recs[0].params[1..], recs[5].params[1..]);
    assert_eq!(recs[0].seed, recs[5].seed);
    assert_ne!(recs[0].metrics, recs[5].metrics, "paper and baseline differ on the same sample");
}

#[test]
fn sharded_and_merged_equals_unsharded() {
    let s = sweep("");
    let keys = s.parameter_keys();
    let all: Vec<usize> = (0..s.total()).collect();
    let whole = runs_csv(&keys, &s.run(&all, 2, &|_| {}));
    let parts: Vec<String> =
        (1..=3).map(|k| runs_csv(&keys, &s.run(&shard_indices(s.total(), k, 3), 1, &|_| {}))).collect();
    assert_eq!(merge_runs_csv(&parts, s.total()).unwrap(), whole);
    // a missing shard is an error, not a silently smaller result
    assert!(merge_runs_csv(&parts[..2], s.total()).unwrap_err().contains("missing"));
    assert!(merge_runs_csv(&[parts[0].clone(), parts[0].clone(), parts[1].clone(), parts[2].clone()], s.total())
        .unwrap_err()
        .contains("twice"));
}

#[test]
fn diverging_and_invalid_samples_are_failed_runs() {
    let file: SweepFile = toml::from_str(
        r#"base = "unused.toml"
[[grid]]
key = "actuators.thrust"
values = [[0.0, 30.0], [1e300, 1e300], [30.0, 0.0]]
"#,
    )
    .unwrap();
    let base = "duration = 1.0\n[controller]\nkind = \"open-loop\"\ninput = [1e300, 0.0, 0.0, 0.0]\n";
    let s = Sweep::new(file, base, PathBuf::from("b.toml"), "t").unwrap();
    let recs = s.run(&[0, 1, 2], 2, &|_| {});
    assert_eq!(recs[0].status, "ok", "{:?}", recs[0]);
    assert_eq!(recs[1].status, "diverged");
    assert!(!recs[1].pass && recs[1].reason.contains("non-finite"), "{:?}", recs[1]);
    assert_eq!(recs[2].status, "invalid");
    assert!(!recs[2].pass && recs[2].reason.contains("actuators.thrust"), "{:?}", recs[2]);
}

#[test]
fn grid_axes_expand_in_order_and_monte_carlo_follows_its_distributions() {
    let file: SweepFile = toml::from_str(
        r#"base = "unused.toml"
seed = 5
[[grid]]
key = "contact.stiffness"
logspace = [1e2, 1e4, 3]
[[grid]]
key = "controller.epsilon_m"
linspace = [0.1, 0.3, 3]
[monte_carlo]
samples = 400
[[monte_carlo.parameters]]
key = "contact.wall_x"
normal = [1.1, 0.02]
[[monte_carlo.parameters]]
key = "contact.damping"
uniform = [5.0, 15.0]
"#,
    )
    .unwrap();
    let s = Sweep::new(file, BASE, PathBuf::from("b.toml"), "t").unwrap();
    assert_eq!((s.grid_points(), s.total()), (9, 3600));
    let v = |i: usize| s.values(i).3;
    // last axis fastest
    assert_eq!(v(0)[0].1.as_float(), Some(100.0));
    assert!((v(400)[1].1.as_float().unwrap() - 0.2).abs() < 1e-15);
    assert!((v(3 * 400)[0].1.as_float().unwrap() - 1000.0).abs() < 1e-9);
    let walls: Vec<f64> = (0..400).map(|j| v(j)[2].1.as_float().unwrap()).collect();
    let mean = walls.iter().sum::<f64>() / 400.0;
    let std = (walls.iter().map(|w| (w - mean).powi(2)).sum::<f64>() / 399.0).sqrt();
    assert!((mean - 1.1).abs() < 4.0 * 0.02 / 20.0, "mean {mean}");
    assert!((std / 0.02 - 1.0).abs() < 0.15, "std {std}");
    assert!((0..400).all(|j| (5.0..15.0).contains(&v(j)[3].1.as_float().unwrap())));
    // every grid point gets the same samples
    assert_eq!(v(7)[2..], v(7 + 400 * 5)[2..]);
}

#[test]
fn run_each_hands_over_only_finished_runs_and_stops_when_asked() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Mutex;
    let file: aeroarm_sweep::SweepFile =
        toml::from_str("base = \"b.toml\"\n[[grid]]\nkey = \"controller.epsilon\"\nvalues = [0.1, 0.2, 0.3, 0.4]\n")
            .unwrap();
    let sweep = aeroarm_sweep::Sweep::new(file, "duration = 0.2\n", "b.toml".into(), "t").unwrap();
    let all: Vec<usize> = (0..4).collect();
    let got = Mutex::new(Vec::new());
    sweep.run_each(&all, 1, &|| false, &|r| got.lock().unwrap().push(r));
    let mut got = got.into_inner().unwrap();
    got.sort_by_key(|r| r.index);
    // compared as runs.csv text: metrics never measured are NaN, which no == holds for
    let keys = sweep.parameter_keys();
    assert_eq!(aeroarm_sweep::runs_csv(&keys, &got), aeroarm_sweep::runs_csv(&keys, &sweep.run(&all, 2, &|_| {})));
    // stopped after the first record: on one thread no other run starts
    let stop = AtomicBool::new(false);
    let n = Mutex::new(0);
    sweep.run_each(&all, 1, &|| stop.load(Ordering::SeqCst), &|_| {
        *n.lock().unwrap() += 1;
        stop.store(true, Ordering::SeqCst);
    });
    assert_eq!(*n.lock().unwrap(), 1);
    // the text of runs.csv is its header and its rows
    let keys = sweep.parameter_keys();
    let text = aeroarm_sweep::runs_csv(&keys, &got);
    let joined: String = std::iter::once(aeroarm_sweep::runs_csv_header(&keys))
        .chain(got.iter().map(aeroarm_sweep::runs_csv_row))
        .collect();
    assert_eq!(text, joined);
}
