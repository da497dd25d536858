//! The batched engine (`aeroarm_sim::batch`): every lane's run equals the scalar run of the same
//! model bit for bit (rows, metrics, work counters, stop), on a batch with mixed contact timing
//! and realism on, for every lane width and instruction set, run to the end or period by period.

mod batch_runs;

use aeroarm_sim::batch::{run_lanes_with, Isa, LaneJob};
use aeroarm_sim::runner::{step, MemoryRecorder, Model, SimData};
use aeroarm_sim::scenario::{set_dotted, Scenario};
use batch_runs::{assert_same, lanes_and_stats, scalar};
use toml::Value;

fn shipped(name: &str) -> toml::Table {
    let path = format!("{}/../../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap().parse().unwrap()
}

fn scenario(base: &str, settings: &[(&str, Value)]) -> Scenario {
    let mut t = shipped(base);
    for (k, v) in settings {
        set_dotted(&mut t, k, v.clone()).unwrap();
    }
    Scenario::from_table(&t, base, base).unwrap_or_else(|e| panic!("{e}"))
}

fn f(v: f64) -> Value {
    Value::Float(v)
}

/// Docking runs with realism on (sensor noise, actuator lag, wind, Dryden gusts, a push, wall
/// friction), walls at different distances (contact starts at different times, or never), one run
/// that leaves its envelope early, the plain docking (the normal-force path), and the reduced
/// model (not a lane: it runs on the scalar path in the same call).
fn batch(duration: f64) -> Vec<Scenario> {
    let d = ("duration", f(duration));
    let realism = |wall: f64, seed: i64| {
        vec![
            d.clone(),
            ("contact.wall_x", f(wall)),
            ("sensors.seed", Value::Integer(seed)),
            ("sensors.noise.x", f(0.01)),
            ("sensors.noise.y", f(0.005)),
            ("sensors.noise.theta", f(0.004)),
            ("sensors.noise.theta_dot", f(0.02)),
            ("actuators.time_constant.thrust", f(0.02 + 0.01 * seed as f64)),
            ("actuators.time_constant.flap", f(0.005)),
            ("disturbances.seed", Value::Integer(seed + 100)),
        ]
    };
    let mut v = Vec::new();
    for (i, wall) in [1.1, 1.06, 1.14, 1.02, 1.3].iter().enumerate() {
        v.push(scenario("docking_windy_friction", &realism(*wall, i as i64)));
    }
    let mut early = realism(1.1, 9);
    early.push(("limits.max_tilt", f(0.02)));
    v.push(scenario("docking_windy_friction", &early));
    v.push(scenario("docking", &[d.clone(), ("contact.wall_x", f(1.08))]));
    v.push(scenario("docking", std::slice::from_ref(&d)));
    v.push(scenario("docking_reduced", std::slice::from_ref(&d)));
    let mut mc = vec![d.clone(), ("contact.wall_x", f(1.12)), ("sensors.noise.x", f(0.02))];
    mc.push(("actuators.time_constant.thrust", f(0.05)));
    v.push(scenario("docking", &mc));
    v
}

#[test]
fn every_lane_is_its_scalar_run_bit_for_bit_over_a_60_s_docking_with_realism() {
    let scns = batch(60.0);
    let models: Vec<Model> = scns.iter().map(Scenario::model).collect();
    let want: Vec<_> = models.iter().map(scalar).collect();
    // the batch is what it says: contact at different times, one never, one stopped early
    let onsets: Vec<Option<f64>> = want.iter().map(|w| w.0.metrics.first_contact_t).collect();
    assert!(onsets.iter().flatten().count() >= 5, "{onsets:?}");
    assert!(onsets.iter().any(Option::is_none), "{onsets:?}");
    assert!(want.iter().any(|w| w.0.stop.is_some()));
    assert!(want.iter().map(|w| w.0.stats.switches).sum::<u64>() > 10);
    for (width, isa) in [(4, Isa::detected()), (2, Isa::Baseline), (4, Isa::Portable)] {
        let (got, stats) = lanes_and_stats(&models, width, isa);
        eprintln!("width {width}, {}: {stats:?}", isa.as_str());
        // the reduced model runs on the scalar path; the others in lanes, some steps redone
        assert_eq!((stats.scalar_jobs, stats.lane_jobs), (1, models.len() as u64 - 1));
        assert!(stats.redone_steps > 10 && stats.batched_steps > 100 * stats.redone_steps, "{stats:?}");
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            assert_same(&format!("run {i} ({}), width {width}, {}", scns[i].name, isa.as_str()), g, w);
        }
    }
}

#[test]
fn lanes_of_every_width_and_order_agree_and_period_by_period_is_step_by_step() {
    let scns = batch(12.0);
    let mut models: Vec<Model> = scns.iter().map(Scenario::model).collect();
    let want: Vec<_> = models.iter().map(scalar).collect();
    for (width, isa) in [(1, Isa::detected()), (2, Isa::Portable), (4, Isa::Baseline), (8, Isa::detected())] {
        let got = lanes_and_stats(&models, width, isa).0;
        for (g, w) in got.iter().zip(&want) {
            assert_same(&format!("width {width}"), g, w);
        }
    }
    // another order (other lane mates) changes nothing
    models.reverse();
    let got = lanes_and_stats(&models, 4, Isa::detected()).0;
    for (g, w) in got.iter().zip(want.iter().rev()) {
        assert_same("reversed", g, w);
    }
    models.reverse();

    // 7 control periods at a time (a vector env's frame skip) = 7 calls of `step`
    let mut data: Vec<_> = models.iter().map(SimData::new).collect();
    let mut recs: Vec<MemoryRecorder> = models.iter().map(|_| MemoryRecorder::default()).collect();
    let mut sdata: Vec<_> = models.iter().map(SimData::new).collect();
    let mut srecs: Vec<MemoryRecorder> = models.iter().map(|_| MemoryRecorder::default()).collect();
    for _call in 0..5 {
        let mut jobs: Vec<_> = models
            .iter()
            .zip(data.iter_mut())
            .zip(recs.iter_mut())
            .map(|((m, d), r)| LaneJob { periods: Some(7), ..LaneJob::new(m, d, r) })
            .collect();
        run_lanes_with(&mut jobs, 4, Isa::detected(), &mut |_, _| {});
        drop(jobs);
        for ((m, d), r) in models.iter().zip(sdata.iter_mut()).zip(srecs.iter_mut()) {
            for _ in 0..7 {
                if !d.done {
                    step(m, d, r).unwrap();
                }
            }
        }
        for (a, b) in data.iter().zip(&sdata) {
            assert_eq!(a.n, b.n);
            assert_eq!(format!("{:?}", a.report()), format!("{:?}", b.report()));
        }
    }
    for (a, b) in recs.iter().zip(&srecs) {
        assert_eq!(format!("{:?}", a.rows), format!("{:?}", b.rows));
    }
}

/// The 3-D lanes: every shipped 3-D scenario (walls facing x and yawed 30 deg, friction in two
/// tangent directions, a gust in contact, hovering without contact, the baseline controller),
/// with walls moved so contact starts at other times or never, and one on a Hunt-Crossley wall
/// (not a lane: the scalar path in the same call). Each lane's report and rows equal its scalar
/// run's bit for bit, for every width and instruction set.
#[test]
fn every_3d_lane_is_its_scalar_run_bit_for_bit() {
    use aeroarm_core::spatial::control::ShippedController3;
    use aeroarm_sim::spatial::{Model3, Scenario3};
    let dir = format!("{}/../../scenarios/3d", env!("CARGO_MANIFEST_DIR"));
    let load = |name: &str, settings: &[(&str, Value)]| {
        let mut t: toml::Table = std::fs::read_to_string(format!("{dir}/{name}.toml")).unwrap().parse().unwrap();
        for (k, v) in settings {
            set_dotted(&mut t, k, v.clone()).unwrap();
        }
        Scenario3::from_table(&t, name, name).unwrap_or_else(|e| panic!("{e}"))
    };
    let arr = |v: [f64; 3]| Value::Array(v.iter().map(|x| f(*x)).collect());
    let d = |s: f64| ("duration", f(s));
    let scns = vec![
        load("docking_3d", &[d(45.0)]),
        load("docking_3d", &[d(45.0), ("contact.wall_point", arr([1.06, 0.0, 0.0]))]),
        load("docking_3d", &[d(45.0), ("contact.wall_point", arr([1.5, 0.0, 0.0]))]),
        load("docking_3d_baseline", &[d(45.0)]),
        load("docking_yawed_wall", &[d(45.0)]),
        load("docking_yawed_wall", &[d(45.0), ("contact.model", Value::String("hunt-crossley".into()))]),
        load("push_slide_3d", &[]),
        load("gust_in_contact_3d", &[]),
        load("hover_3d", &[]),
    ];
    let models: Vec<Model3<ShippedController3>> = scns.iter().map(Scenario3::model).collect();
    let want: Vec<_> = models.iter().map(scalar).collect();
    let onsets: Vec<Option<f64>> = want.iter().map(|w| w.0.metrics.first_contact_t).collect();
    assert!(onsets.iter().flatten().count() >= 5 && onsets.iter().any(Option::is_none), "{onsets:?}");
    for (width, isa) in [(4, Isa::detected()), (2, Isa::Baseline), (4, Isa::Portable), (8, Isa::detected())] {
        let (got, stats) = lanes_and_stats(&models, width, isa);
        eprintln!("3-D, width {width}, {}: {stats:?}", isa.as_str());
        assert_eq!((stats.scalar_jobs, stats.lane_jobs), (1, models.len() as u64 - 1));
        assert!(stats.redone_steps > 5 && stats.batched_steps > 100 * stats.redone_steps, "{stats:?}");
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            assert_same(&format!("3-D run {i} ({}), width {width}, {}", scns[i].name, isa.as_str()), g, w);
        }
    }
}
