//! How a sweep runs each plant family, written once over the family: a run's model, how its
//! report reads as runs.csv's metrics, a run alone, and a chunk of runs advanced together in SIMD
//! lanes ([`aeroarm_sim::batch`]) where the family has lanes.
//!
//! The lanes take what [`aeroarm_sim::batch::eligible`] says (the batched plant supports the
//! plant, a fixed wall, no joint stops, RK4) and run every other job on the scalar path inside the
//! same call (for the multirotor also a run whose tree is not its batch's: the lanes share one
//! URDF). A family plugs its lanes in by implementing [`aeroarm_sim::batch::LaneFamily`] and
//! naming its state size in [`run_together`]'s one match.

use crate::{invalid, run_alone, Outcome, Ran, RunRecord, StopRecorder, Sweep};
use aeroarm_core::control::{Controller, ShippedController};
use aeroarm_core::family::{Multirotor, Planar, Spatial};
use aeroarm_core::multirotor::control::ShippedControllerMr;
use aeroarm_core::multirotor::MAX_ROTORS;
use aeroarm_core::spatial::control::ShippedController3;
use aeroarm_sim::batch::{run_lanes_with, Isa, LaneFamily, LaneJob, LaneStats};
use aeroarm_sim::engine::RunFamily;
use aeroarm_sim::runner::{Model, RunReport, SimData};
use aeroarm_sim::scenario::Family;

/// A plant family a sweep runs: the model of a run and how its report reads as runs.csv's
/// metrics.
pub(crate) trait SweepFamily: RunFamily {
    /// The controller the family's scenarios build (the shipped laws).
    type C: Controller<Self>;
    /// The model of run `index` (with the criteria's `after`), or why its scenario is invalid.
    fn model(s: &Sweep, index: usize) -> Result<Model<Self, Self::C>, String>;
    /// How a run of `model` went, from its report.
    fn outcome(model: &Model<Self, Self::C>, report: &RunReport<Self>) -> Ran;
}

impl SweepFamily for Planar {
    type C = ShippedController;
    fn model(s: &Sweep, index: usize) -> Result<Model, String> {
        let scn = s.scenario(index)?;
        Ok(Model { metrics_after: s.file.criteria.after, ..scn.model() })
    }
    fn outcome(_: &Model, report: &RunReport) -> Ran {
        let mt = &report.metrics;
        let (sf, ss) = (&mt.saturation_fraction, &mt.saturation_seconds);
        // [T, F, f_m, f_e]
        let saturation = [sf[0], sf[1], sf[3], sf[2], ss[0], ss[1], ss[2], ss[3]];
        Outcome::of(report, &mt.common, mt.max_abs_theta_after, saturation)
    }
}

impl SweepFamily for Spatial {
    type C = ShippedController3;
    fn model(s: &Sweep, index: usize) -> Result<Model<Spatial, ShippedController3>, String> {
        let scn = s.scenario3(index)?;
        Ok(Model { metrics_after: s.file.criteria.after, ..scn.model() })
    }
    fn outcome(_: &Model<Spatial, ShippedController3>, report: &RunReport<Spatial>) -> Ran {
        let mt = &report.metrics;
        // [T, F_x, F_y, tau_z, f_m, f_l, f_e]: runs.csv's F is the more saturated flap
        let (sf, ss) = (&mt.saturation_fraction, &mt.saturation_seconds);
        let saturation = [sf[0], sf[1].max(sf[2]), sf[6], sf[4], ss[0], ss[1].max(ss[2]), ss[4], ss[6]];
        Outcome::of(report, &mt.common, mt.max_tilt_after, saturation)
    }
}

impl SweepFamily for Multirotor {
    type C = ShippedControllerMr;
    fn model(s: &Sweep, index: usize) -> Result<Model<Multirotor, ShippedControllerMr>, String> {
        let scn = s.scenario_mr(index)?;
        Ok(Model { metrics_after: s.file.criteria.after, ..scn.model() })
    }
    fn outcome(model: &Model<Multirotor, ShippedControllerMr>, report: &RunReport<Multirotor>) -> Ran {
        let mt = &report.metrics;
        // runs.csv's T is the most saturated rotor, f_e the most saturated joint; F and f_m
        // (no flaps, no second arm force) are NaN
        let (sf, ss) = (&mt.saturation_fraction, &mt.saturation_seconds);
        let (n, k) = (model.nominal.rotor_count, model.nominal.joints());
        let most = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        let (rotors, joints) = (0..n, MAX_ROTORS..MAX_ROTORS + k);
        let nan = f64::NAN;
        let saturation = [
            most(&sf[rotors.clone()]),
            nan,
            most(&sf[joints.clone()]),
            nan,
            most(&ss[rotors]),
            nan,
            nan,
            most(&ss[joints]),
        ];
        Outcome::of(report, &mt.common, mt.max_tilt_after, saturation)
    }
}

/// Run `index` of `s` alone (not in lanes), of family `F`.
pub(crate) fn run_alone_of<F: SweepFamily>(s: &Sweep, index: usize, stop: &dyn Fn() -> bool) -> Ran {
    let model = match F::model(s, index) {
        Ok(m) => m,
        Err(e) => return invalid(e),
    };
    match run_alone(&model, stop) {
        Ok(report) => F::outcome(&model, &report),
        Err(ran) => ran,
    }
}

/// Run `runs` (run `i` of sweep `s` each, of any families) together, handing `on_record(k,
/// record)` the record of `runs[k]` as soon as its run ends (at once for an invalid scenario):
/// each family's runs in its SIMD lanes ([`in_lanes`]). Each record is the one the run gets alone ([`Sweep::run_one`]), bit for bit. A panic in
/// any run reruns those not handed over yet one by one (so the record of the run that panics says
/// so, and the others are what they would have been). Once `stop()` is true no record is handed
/// over. Returns what the lanes did.
pub(crate) fn run_together(
    runs: &[(&Sweep, usize)],
    stop: &dyn Fn() -> bool,
    on_record: &mut dyn FnMut(usize, RunRecord),
) -> LaneStats {
    let mut stats = LaneStats::default();
    for family in [Family::Planar, Family::Spatial, Family::Multirotor] {
        let ks: Vec<usize> = (0..runs.len()).filter(|&k| runs[k].0.family() == family).collect();
        if ks.is_empty() {
            continue;
        }
        let these: Vec<(&Sweep, usize)> = ks.iter().map(|&k| runs[k]).collect();
        let mut hand = |j: usize, r: RunRecord| on_record(ks[j], r);
        stats += match family {
            Family::Planar => in_lanes::<Planar, 10>(&these, stop, &mut hand),
            Family::Spatial => in_lanes::<Spatial, 19>(&these, stop, &mut hand),
            Family::Multirotor => in_lanes::<Multirotor, { aeroarm_core::multirotor::idx::N }>(&these, stop, &mut hand),
        };
    }
    stats
}

/// Run `runs`, every one of family `F`, in `F`'s SIMD lanes ([`run_lanes_with`]: the eligible
/// ones [`aeroarm_sim::batch::width`] at a time, the others on the scalar path in the same call),
/// as [`run_together`] hands them.
fn in_lanes<F: SweepFamily + LaneFamily<N>, const N: usize>(
    runs: &[(&Sweep, usize)],
    stop: &dyn Fn() -> bool,
    on_record: &mut dyn FnMut(usize, RunRecord),
) -> LaneStats {
    let mut models = Vec::with_capacity(runs.len());
    let mut which = Vec::with_capacity(runs.len());
    for (k, &(s, i)) in runs.iter().enumerate() {
        match F::model(s, i) {
            Ok(model) => {
                models.push(model);
                which.push(k);
            }
            Err(e) => {
                if let Some(r) = s.judge(s.fresh_record(i), invalid(e)) {
                    on_record(k, r);
                }
            }
        }
    }
    let mut handed = vec![false; models.len()];
    let mut stats = LaneStats::default();
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut data: Vec<SimData<F, _>> = models.iter().map(SimData::new).collect();
        let mut recorders: Vec<StopRecorder> = models.iter().map(|_| StopRecorder(stop)).collect();
        let mut jobs: Vec<LaneJob<'_, F::C, F>> = models
            .iter()
            .zip(data.iter_mut())
            .zip(recorders.iter_mut())
            .map(|((m, d), r)| LaneJob::new(m, d, r))
            .collect();
        stats = run_lanes_with(&mut jobs, aeroarm_sim::batch::width(), Isa::detected(), &mut |j, job| {
            handed[j] = true;
            if stop() {
                return;
            }
            let (s, i) = runs[which[j]];
            let result = std::mem::replace(&mut job.result, Ok(()));
            let ran = match crate::caught(Ok(result.map(|_| job.data.report())), stop) {
                Ok(report) => F::outcome(job.model, &report),
                Err(ran) => ran,
            };
            if let Some(r) = s.judge(s.fresh_record(i), ran) {
                on_record(which[j], r);
            }
        });
    }));
    if outcome.is_err() {
        for (j, &k) in which.iter().enumerate() {
            if !handed[j] && !stop() {
                let (s, i) = runs[k];
                if let Some(r) = s.run_one_until(i, stop) {
                    on_record(k, r);
                }
            }
        }
    }
    stats
}
