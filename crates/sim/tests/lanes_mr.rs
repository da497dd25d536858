//! The multirotor on the batched engine (`aeroarm_sim::batch`, `aeroarm_core::multirotor::lanes`):
//! every lane's run equals the scalar run of the same model bit for bit (rows, metrics, work
//! counters, stop), on the shipped multirotor scenarios (free flight, docking, force-push and
//! push-slide with friction, with contact onsets located on the scalar path), for every lane
//! width and instruction set; a plant of another tree (the quadrotor beside the hexacopters) runs
//! on the scalar path inside the same call.

mod batch_runs;

use aeroarm_sim::batch::Isa;
use aeroarm_sim::multirotor::scenario::ScenarioMr;
use aeroarm_sim::multirotor::ModelMr;
use batch_runs::{assert_same, lanes_and_stats, scalar};
use std::path::Path;

fn model(name: &str, duration: f64) -> ModelMr {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../scenarios/multirotor/{name}.toml"));
    let mut m = ScenarioMr::load(&path).unwrap_or_else(|e| panic!("{name}: {e}")).model();
    m.duration = m.duration.min(duration);
    m
}

#[test]
fn every_multirotor_lane_is_its_scalar_run_bit_for_bit() {
    let names =
        ["docking_wall", "force_push", "push_slide", "hover_arm_sweep_ff", "quad_force_push_inclined", "docking_wall"];
    let mut models: Vec<ModelMr> = names.iter().map(|n| model(n, 1.5)).collect();
    // the second docking: a stiffer wall, another contact onset
    if let aeroarm_core::contact::ContactLaw::KelvinVoigt { stiffness, damping } = models[5].plant.wall.law {
        models[5].plant.wall.law =
            aeroarm_core::contact::ContactLaw::KelvinVoigt { stiffness: 3.0 * stiffness, damping };
    }
    let want: Vec<_> = models.iter().map(scalar).collect();
    assert!(want.iter().any(|w| w.0.metrics.common.contact_onsets > 0), "some run touches its wall");
    for (width, isa) in [(4, Isa::detected()), (2, Isa::Baseline), (4, Isa::Portable)] {
        let (got, stats) = lanes_and_stats(&models, width, isa);
        for ((n, g), w) in names.iter().zip(&got).zip(&want) {
            assert_same(&format!("{n} (width {width}, {})", isa.as_str()), w, g);
        }
        // the quadrotor's tree is not the hexacopters': it runs on the scalar path
        assert_eq!((stats.lane_jobs, stats.scalar_jobs), (5, 1), "{stats:?}");
        assert!(stats.batched_steps > 0 && stats.redone_steps > 0, "{stats:?}");
    }
}
