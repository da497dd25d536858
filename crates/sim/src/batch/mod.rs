//! The batched engine: many independent runs advanced `L` at a time in SIMD lanes.
//!
//! One trajectory is a dependent chain (each RK4 stage waits for the previous one), so a core
//! running one run at a time waits on latency. Campaigns, benchmarks and vector environments run
//! many independent trajectories: [`run_lanes`] puts up to `L` of them side by side, one a lane,
//! and advances their RK4 steps together with the batched plant
//! ([`aeroarm_core::planar::lanes`]), structure of arrays, `L = 4` on AVX2 and 2 on the
//! baseline (SSE2, NEON), chosen at run time ([`Isa::detected`], [`width`]).
//!
//! **Every lane is its scalar run, bit for bit.** The engine runs the runner's own per-period code
//! for every lane, scalar: the control sample (sensors, controller, clamp, actuators,
//! disturbances), the monitors and the output rows ([`crate::runner::step`]'s halves,
//! `begin_segment` / `end_segment`). Between breakpoints it advances the lanes' grid steps with
//! the batched step (`kernel.rs`), which performs each lane's scalar operations in the scalar
//! order. A lane whose step ends with a non-positive contact guard (it crosses a contact switch,
//! or went non-finite) keeps nothing of the batched step: the scalar integrator redoes that lane's
//! grid step (`Rk4::grid_step`: the switch located on the step's dense output, the step split
//! there), the rare case. So a lane's trajectory, rows, metrics and work counters are exactly
//! those of [`crate::runner::step`] on the same model, whatever the other lanes do, whatever
//! `L`, the instruction set or the order of the jobs (tested in `tests/lanes.rs`).
//!
//! The lanes take a model whose plant [`aeroarm_core::planar::lanes::supports`] (the full model,
//! a Kelvin-Voigt wall or none), with a fixed wall and RK4; any other job runs on the scalar path
//! inside the same call ([`eligible`]). `AEROARM_LANES` overrides the width (`off` or `1`: every
//! job on the scalar path; `2`, `4`, `8`), `AEROARM_ISA=baseline` the instruction set.

#![allow(clippy::needless_range_loop)] // lanes and state rows are indexed in lockstep

mod kernel;
#[cfg(target_arch = "x86_64")]
mod simd;

pub use kernel::{Isa, StepIn, StepOut};

use crate::engine::RunFamily;
use crate::integrate::{Rk4, Stats, Switch};
use crate::runner::{begin_segment, end_segment, held_input, record_switch, step, Model, Recorder, RunError, SimData};
use crate::scenario::IntegratorConfig;
use aeroarm_core::contact::ContactLaw;
use aeroarm_core::control::Controller;
use aeroarm_core::family::{Multirotor, Planar, Spatial};
use aeroarm_core::lanes::{F64s, LanePlant};
use aeroarm_core::multirotor::lanes::{HeldLanesMr, PlantLanesMr};
use aeroarm_core::multirotor::model::PlantMr;
use aeroarm_core::multirotor::{InputMr, LoadsMr};
use aeroarm_core::planar::lanes::{HeldLanes, PlantLanes};
use aeroarm_core::planar::plant::Loads;
use aeroarm_core::planar::plant::Plant;
use aeroarm_core::planar::Input;
use aeroarm_core::spatial::lanes::{HeldLanes3, PlantLanes3};
use aeroarm_core::spatial::model::Plant3;
use aeroarm_core::spatial::{Input3, Loads3};
use kernel::{Kernel, Portable};
use nalgebra::SVector;

/// A plant family the lanes run: its batched plant ([`LanePlant`] over its `N`-entry state) and
/// how a run's plant, held input, loads and contact mode are put on a lane. Implemented by
/// [`Planar`] (`N = 10`, [`PlantLanes`]) and [`Spatial`] (`N = 19`, [`PlantLanes3`]).
pub trait LaneFamily<const N: usize>: RunFamily<State = SVector<f64, N>> {
    /// The batched plant of `L` lanes.
    type Lanes<const L: usize>: LanePlant<L, N, Held: Default + Copy> + Default + Copy;
    /// Whether the lanes take this plant (else its job runs on the scalar path).
    fn supports(plant: &Self::Plant<ContactLaw>) -> bool;
    /// Put `plant` on lane `i` (`false` when the lanes do not take it).
    fn set<const L: usize>(lanes: &mut Self::Lanes<L>, i: usize, plant: &Self::Plant<ContactLaw>) -> bool;
    /// Hold `input`, `loads` (`None`: the run has no disturbance model) and the contact mode on
    /// lane `i` for a segment.
    fn hold<const L: usize>(
        lanes: &Self::Lanes<L>,
        held: &mut <Self::Lanes<L> as LanePlant<L, N>>::Held,
        i: usize,
        input: &Self::Input,
        loads: Option<&Self::Loads>,
        in_contact: bool,
    );
    /// Set lane `i`'s contact mode (after a switch located on the scalar path).
    fn set_contact<const L: usize>(held: &mut <Self::Lanes<L> as LanePlant<L, N>>::Held, i: usize, in_contact: bool);
}

impl LaneFamily<10> for Planar {
    type Lanes<const L: usize> = PlantLanes<L>;
    fn supports(plant: &Plant) -> bool {
        aeroarm_core::planar::lanes::supports(plant)
    }
    fn set<const L: usize>(lanes: &mut PlantLanes<L>, i: usize, plant: &Plant) -> bool {
        lanes.set(i, plant)
    }
    fn hold<const L: usize>(
        lanes: &PlantLanes<L>,
        held: &mut HeldLanes<L>,
        i: usize,
        input: &Input,
        loads: Option<&Loads>,
        in_contact: bool,
    ) {
        for (k, v) in input.to_array().iter().enumerate() {
            held.u[k].0[i] = *v;
        }
        let l = loads.copied().unwrap_or(Loads::ZERO);
        for k in 0..2 {
            held.uav[k].0[i] = l.uav[k];
            held.effector[k].0[i] = l.effector[k];
        }
        held.general.0[i] = loads.is_some() || lanes.has_friction(i);
        held.in_contact.0[i] = in_contact;
    }
    fn set_contact<const L: usize>(held: &mut HeldLanes<L>, i: usize, in_contact: bool) {
        held.in_contact.0[i] = in_contact;
    }
}

impl LaneFamily<19> for Spatial {
    type Lanes<const L: usize> = PlantLanes3<L>;
    fn supports(plant: &Plant3) -> bool {
        aeroarm_core::spatial::lanes::supports(plant)
    }
    fn set<const L: usize>(lanes: &mut PlantLanes3<L>, i: usize, plant: &Plant3) -> bool {
        lanes.set(i, plant)
    }
    fn hold<const L: usize>(
        _lanes: &PlantLanes3<L>,
        held: &mut HeldLanes3<L>,
        i: usize,
        input: &Input3,
        loads: Option<&Loads3>,
        in_contact: bool,
    ) {
        for (k, v) in input.to_array().iter().enumerate() {
            held.u[k].0[i] = *v;
        }
        let l = loads.copied().unwrap_or_default();
        for k in 0..3 {
            held.uav[k].0[i] = l.uav[k];
            held.effector[k].0[i] = l.effector[k];
        }
        held.in_contact.0[i] = in_contact;
    }
    fn set_contact<const L: usize>(held: &mut HeldLanes3<L>, i: usize, in_contact: bool) {
        held.in_contact.0[i] = in_contact;
    }
}

impl LaneFamily<{ aeroarm_core::multirotor::idx::N }> for Multirotor {
    type Lanes<const L: usize> = PlantLanesMr<L>;
    fn supports(plant: &PlantMr) -> bool {
        aeroarm_core::multirotor::lanes::supports(plant)
    }
    /// `false` also for a plant whose tree is not the batch's ([`PlantLanesMr::set`]): that job
    /// runs on the scalar path.
    fn set<const L: usize>(lanes: &mut PlantLanesMr<L>, i: usize, plant: &PlantMr) -> bool {
        lanes.set(i, plant)
    }
    fn hold<const L: usize>(
        _lanes: &PlantLanesMr<L>,
        held: &mut HeldLanesMr<L>,
        i: usize,
        input: &InputMr,
        loads: Option<&LoadsMr>,
        in_contact: bool,
    ) {
        for (k, v) in input.iter().enumerate() {
            held.u[k].0[i] = *v;
        }
        let l = loads.copied().unwrap_or_default();
        for k in 0..3 {
            held.base[k].0[i] = l.base[k];
            held.effector[k].0[i] = l.effector[k];
        }
        held.loaded.0[i] = loads.is_some();
        held.in_contact.0[i] = in_contact;
    }
    fn set_contact<const L: usize>(held: &mut HeldLanesMr<L>, i: usize, in_contact: bool) {
        held.in_contact.0[i] = in_contact;
    }
}

/// One run handed to [`run_lanes`]: its model, its data (advanced in place) and its recorder.
/// `F` is the plant family ([`LaneFamily`]: the planar one by default, or [`Spatial`]).
pub struct LaneJob<'a, C: Controller<F>, F: RunFamily = Planar> {
    /// The model.
    pub model: &'a Model<F, C, ContactLaw>,
    /// The run's data, advanced in place.
    pub data: &'a mut SimData<F, C::Memory>,
    /// Where its rows go.
    pub rec: &'a mut dyn Recorder<F::Row>,
    /// How many control periods to advance (calls of [`step`]); `None`: to the run's end.
    pub periods: Option<u64>,
    /// The outcome: `Err` when the recorder failed (the run was abandoned there, as
    /// [`crate::runner::run_model`] would).
    pub result: Result<(), RunError>,
}

impl<'a, C: Controller<F>, F: RunFamily> LaneJob<'a, C, F> {
    /// A job to run `data` on `model` to its end, rows to `rec`.
    pub fn new(
        model: &'a Model<F, C, ContactLaw>,
        data: &'a mut SimData<F, C::Memory>,
        rec: &'a mut dyn Recorder<F::Row>,
    ) -> Self {
        Self { model, data, rec, periods: None, result: Ok(()) }
    }
}

/// Whether the lanes take this model (else [`run_lanes`] runs it on the scalar path): a plant
/// the batched plant supports, a fixed wall, no joint stops, RK4.
pub fn eligible<F: LaneFamily<N>, C: Controller<F>, const N: usize>(model: &Model<F, C, ContactLaw>) -> bool {
    F::supports(&model.plant)
        && model.wall_motion.is_none()
        && model.stops.is_none()
        && matches!(model.sim.integrator, IntegratorConfig::Rk4)
}

/// The lane width [`run_lanes`] uses: `AEROARM_LANES` if set (`off`/`0`/`1`: none), else 4 with
/// AVX2 and 2 on the baseline.
pub fn width() -> usize {
    static W: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *W.get_or_init(|| match std::env::var("AEROARM_LANES").as_deref() {
        Ok("off") | Ok("0") | Ok("1") => 1,
        Ok("2") => 2,
        Ok("4") => 4,
        Ok("8") => 8,
        _ => match Isa::detected() {
            Isa::Avx2 => 4,
            Isa::Baseline | Isa::Portable => 2,
        },
    })
}

/// Advance every job as [`step`] would (each `periods` control periods, or to its end), the
/// eligible ones [`width`] at a time in SIMD lanes, the others on the scalar path. A lane that
/// finishes takes the next job, so the lanes stay full until the jobs run out. Each job's result
/// equals its scalar run's exactly (see the module docs), so the jobs' order and grouping never
/// change a result.
pub fn run_lanes<F: LaneFamily<N>, C: Controller<F>, const N: usize>(jobs: &mut [LaneJob<'_, C, F>]) -> LaneStats {
    run_lanes_with(jobs, width(), Isa::detected(), &mut |_, _| {})
}

/// [`run_lanes`] with a given width (1: all scalar; 2, 4 or 8; others are rounded down to one
/// of those) and instruction set ([`Isa::Avx2`] falls back to the baseline on a CPU without
/// it), calling `on_done(i, job)` as soon as job `i` is over (its periods advanced, its run ended,
/// or its recorder failed), each job once.
pub fn run_lanes_with<F: LaneFamily<N>, C: Controller<F>, const N: usize>(
    jobs: &mut [LaneJob<'_, C, F>],
    width: usize,
    isa: Isa,
    on_done: &mut dyn FnMut(usize, &mut LaneJob<'_, C, F>),
) -> LaneStats {
    let mut lanes = Vec::with_capacity(jobs.len());
    for (i, job) in jobs.iter_mut().enumerate() {
        if width >= 2 && eligible(job.model) {
            lanes.push(i);
        } else {
            run_scalar(job);
            on_done(i, job);
        }
    }
    #[cfg(target_arch = "x86_64")]
    let (avx2, sse2) = (isa == Isa::Avx2 && kernel::Avx2::detected().is_some(), isa != Isa::Portable);
    #[cfg(not(target_arch = "x86_64"))]
    let _ = isa; // one build: the portable lanes (NEON on aarch64, scalar code on wasm32)
    let mut stats = match width {
        #[cfg(target_arch = "x86_64")]
        w if w >= 8 && avx2 => Engine::<F, 8, N, kernel::Avx2>::new().run(jobs, &lanes, on_done),
        w if w >= 8 => Engine::<F, 8, N, Portable>::new().run(jobs, &lanes, on_done),
        #[cfg(target_arch = "x86_64")]
        w if w >= 4 && avx2 => Engine::<F, 4, N, kernel::Avx2>::new().run(jobs, &lanes, on_done),
        w if w >= 4 => Engine::<F, 4, N, Portable>::new().run(jobs, &lanes, on_done),
        #[cfg(target_arch = "x86_64")]
        w if w >= 2 && sse2 => Engine::<F, 2, N, kernel::Sse2>::new().run(jobs, &lanes, on_done),
        w if w >= 2 => Engine::<F, 2, N, Portable>::new().run(jobs, &lanes, on_done),
        _ => LaneStats::default(),
    };
    // (the engine counts the jobs it handed back to the scalar path)
    stats.lane_jobs = lanes.len() as u64 - stats.scalar_jobs;
    stats.scalar_jobs += (jobs.len() - lanes.len()) as u64;
    stats
}

/// One RK4 grid step of `L` trajectories of any batched plant at once: the planar
/// [`PlantLanes`] (`N = 10`) or the 3-D [`aeroarm_core::spatial::lanes::PlantLanes3`] (`N = 19`),
/// in the build `isa` asks for (AVX2 registers for 4 and 8 lanes when the CPU has them, SSE2 for
/// 2 on x86_64, lane arrays otherwise). Each lane's end state and guard are the scalar
/// integrator's `Rk4::grid_step` ones bit for bit where `accepted` (the step crosses no contact
/// switch and stays finite); the caller redoes the other lanes on the scalar path, as
/// [`run_lanes`] does.
pub fn rk4_step<P: LanePlant<L, N>, const L: usize, const N: usize>(
    plant: &P,
    input: &StepIn<P::Held, L, N>,
    isa: Isa,
) -> StepOut<L, N>
where
    Builds: LaneWidth<L>,
{
    <Builds as LaneWidth<L>>::rk4_step(plant, input, isa)
}

/// The builds of the batched step for each lane width ([`rk4_step`]).
pub struct Builds;

/// A lane width the batched step is built for (2, 4, 8).
pub trait LaneWidth<const L: usize> {
    /// One RK4 grid step in the best build of `isa` for this width.
    fn rk4_step<P: LanePlant<L, N>, const N: usize>(
        plant: &P,
        input: &StepIn<P::Held, L, N>,
        isa: Isa,
    ) -> StepOut<L, N>;
}

impl LaneWidth<2> for Builds {
    fn rk4_step<P: LanePlant<2, N>, const N: usize>(
        plant: &P,
        input: &StepIn<P::Held, 2, N>,
        isa: Isa,
    ) -> StepOut<2, N> {
        #[cfg(target_arch = "x86_64")]
        if isa != Isa::Portable {
            return kernel::Sse2::rk4_step(plant, input);
        }
        let _ = isa;
        Portable::rk4_step(plant, input)
    }
}

impl LaneWidth<4> for Builds {
    fn rk4_step<P: LanePlant<4, N>, const N: usize>(
        plant: &P,
        input: &StepIn<P::Held, 4, N>,
        isa: Isa,
    ) -> StepOut<4, N> {
        #[cfg(target_arch = "x86_64")]
        if isa == Isa::Avx2 {
            if let Some(k) = kernel::Avx2::detected() {
                return k.rk4_step4(plant, input);
            }
        }
        let _ = isa;
        Portable::rk4_step(plant, input)
    }
}

impl LaneWidth<8> for Builds {
    fn rk4_step<P: LanePlant<8, N>, const N: usize>(
        plant: &P,
        input: &StepIn<P::Held, 8, N>,
        isa: Isa,
    ) -> StepOut<8, N> {
        #[cfg(target_arch = "x86_64")]
        if isa == Isa::Avx2 {
            if let Some(k) = kernel::Avx2::detected() {
                return k.rk4_step8(plant, input);
            }
        }
        let _ = isa;
        Portable::rk4_step(plant, input)
    }
}

/// What a call of [`run_lanes`] did (for tests and profiles).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LaneStats {
    /// Jobs that ran on the scalar path (not eligible, or width 1).
    pub scalar_jobs: u64,
    /// Jobs that ran in lanes.
    pub lane_jobs: u64,
    /// Calls of the batched step.
    pub batched_calls: u64,
    /// Lane steps taken from the batched step.
    pub batched_steps: u64,
    /// Lane steps redone by the scalar integrator (a contact switch inside, or non-finite).
    pub redone_steps: u64,
}

impl core::ops::AddAssign for LaneStats {
    fn add_assign(&mut self, o: Self) {
        self.scalar_jobs += o.scalar_jobs;
        self.lane_jobs += o.lane_jobs;
        self.batched_calls += o.batched_calls;
        self.batched_steps += o.batched_steps;
        self.redone_steps += o.redone_steps;
    }
}

/// A job on the scalar path: [`step`] `periods` times or to the end.
fn run_scalar<F: RunFamily, C: Controller<F>>(job: &mut LaneJob<'_, C, F>) {
    let mut left = job.periods;
    while !job.data.done && left != Some(0) {
        if let Err(e) = step(job.model, job.data, job.rec) {
            job.result = Err(e);
            return;
        }
        left = left.map(|p| p - 1);
    }
}

/// A lane's current segment of grid steps `[n, n1]` (one pass of [`step`]'s loop).
#[derive(Clone, Copy, Debug, Default)]
struct Segment {
    /// The job on the lane.
    job: usize,
    n1: u64,
    t0: f64,
    t1: f64,
    h: f64,
    steps: u64,
    i: u64,
    stats: Stats,
    /// The guard at the current grid point (the previous step's end guard), valid for `i > 0`
    /// (at the segment's start the scalar integrator evaluates it).
    g0: f64,
    /// Control periods completed (calls of [`step`]).
    periods: u64,
}

impl Segment {
    /// `(t_a, t_b)` of grid step `i`, as `Rk4::advance` computes them.
    #[inline(always)]
    fn grid(&self, i: u64) -> (f64, f64) {
        let ta = self.t0 + i as f64 * self.h;
        let tb = if i + 1 == self.steps { self.t1 } else { self.t0 + (i + 1) as f64 * self.h };
        (ta, tb)
    }
}

struct Engine<F: LaneFamily<N>, const L: usize, const N: usize, K: Kernel<L>> {
    kernel: core::marker::PhantomData<K>,
    plant: F::Lanes<L>,
    input: StepIn<<F::Lanes<L> as LanePlant<L, N>>::Held, L, N>,
    seg: [Segment; L],
    active: [bool; L],
    stats: LaneStats,
}

/// What a lane does after its step.
enum Next {
    /// Go on stepping the segment.
    Step,
    /// Start the next segment of the same job.
    Segment,
    /// The job is over: take the next one.
    Refill,
}

impl<F: LaneFamily<N>, const L: usize, const N: usize, K: Kernel<L>> Engine<F, L, N, K> {
    fn new() -> Self {
        let z = F64s::splat(0.0);
        Self {
            kernel: core::marker::PhantomData,
            plant: Default::default(),
            input: StepIn { x: [z; N], held: Default::default(), h: z },
            seg: [Segment::default(); L],
            active: [false; L],
            stats: LaneStats::default(),
        }
    }

    fn run<C: Controller<F>>(
        &mut self,
        jobs: &mut [LaneJob<'_, C, F>],
        order: &[usize],
        on_done: &mut dyn FnMut(usize, &mut LaneJob<'_, C, F>),
    ) -> LaneStats {
        let mut queue = order.iter().copied();
        for lane in 0..L {
            self.refill(lane, jobs, &mut queue, on_done);
        }
        while self.active.iter().any(|&a| a) {
            let out = K::rk4_step(&self.plant, &self.input);
            self.stats.batched_calls += 1;
            for lane in 0..L {
                if !self.active[lane] {
                    continue;
                }
                let job = &mut jobs[self.seg[lane].job];
                match self.finish_step(lane, job, &out) {
                    Next::Step => {}
                    Next::Segment => {
                        if !self.start_segment(lane, job) {
                            self.refill(lane, jobs, &mut queue, on_done);
                        }
                    }
                    Next::Refill => self.refill(lane, jobs, &mut queue, on_done),
                }
            }
        }
        self.stats
    }

    /// The job on `lane` (if any) is over: hand it to `on_done`, and put the next job that still
    /// has a segment to run on the lane (or leave it empty).
    fn refill<C: Controller<F>>(
        &mut self,
        lane: usize,
        jobs: &mut [LaneJob<'_, C, F>],
        queue: &mut impl Iterator<Item = usize>,
        on_done: &mut dyn FnMut(usize, &mut LaneJob<'_, C, F>),
    ) {
        if self.active[lane] {
            self.active[lane] = false;
            let j = self.seg[lane].job;
            on_done(j, &mut jobs[j]);
        }
        // an empty lane steps by 0 on whatever it holds
        self.input.h.0[lane] = 0.0;
        for j in queue.by_ref() {
            let job = &mut jobs[j];
            if !job.data.done && job.periods != Some(0) {
                if !F::set(&mut self.plant, lane, &job.model.plant) {
                    // a plant the batch cannot take beside the others (a multirotor of another
                    // tree): the scalar path
                    self.stats.scalar_jobs += 1;
                    run_scalar(job);
                    on_done(j, job);
                    continue;
                }
                self.seg[lane] = Segment { job: j, ..Segment::default() };
                for k in 0..N {
                    self.input.x[k].0[lane] = job.data.state[k];
                }
                if self.start_segment(lane, job) {
                    self.active[lane] = true;
                    return;
                }
            }
            on_done(j, job);
        }
    }

    /// Run the per-period code up to the next segment of the lane's job and load the segment;
    /// `false` when the job is over (its periods done, the run ended, or the recorder failed).
    /// The lane's state is the job's (`data.state`) on entry.
    fn start_segment<C: Controller<F>>(&mut self, lane: usize, job: &mut LaneJob<'_, C, F>) -> bool {
        let seg = &mut self.seg[lane];
        let (model, data) = (job.model, &mut *job.data);
        loop {
            if data.done || job.periods.is_some_and(|p| seg.periods >= p) {
                return false;
            }
            match begin_segment(model, data, job.rec) {
                Err(e) => {
                    job.result = Err(e);
                    return false;
                }
                Ok(None) => {
                    // the run ended in this call of `step`
                    seg.periods += 1;
                }
                Ok(Some(n1)) => {
                    let h = model.sim.step;
                    let (t0, t1) = (data.n as f64 * h, n1 as f64 * h);
                    seg.n1 = n1;
                    seg.t0 = t0;
                    seg.t1 = t1;
                    seg.h = h;
                    // `Rk4::steps_for(t1 - t0)`, its common answer (one step) without a `round`
                    let r = (t1 - t0) / h;
                    seg.steps = if (r - 1.0).abs() <= 1e-9 * r { 1 } else { Rk4::new(h).steps_for(t1 - t0) };
                    seg.i = 0;
                    seg.stats = Stats::default();
                    let sys = held_input(model, data);
                    F::hold(&self.plant, &mut self.input.held, lane, &sys.input, sys.loads.as_ref(), data.in_contact);
                    let (ta, tb) = seg.grid(0);
                    self.input.h.0[lane] = tb - ta;
                    return true;
                }
            }
        }
    }

    /// Take the batched step's result for one lane (or redo its step on the scalar path), and end
    /// the segment when its last step is done.
    fn finish_step<C: Controller<F>>(&mut self, lane: usize, job: &mut LaneJob<'_, C, F>, out: &StepOut<L, N>) -> Next {
        let (model, data) = (job.model, &mut *job.data);
        let seg = &mut self.seg[lane];
        let inp = &mut self.input;
        if out.accepted.0[lane] {
            for k in 0..N {
                inp.x[k].0[lane] = out.x[k].0[lane];
            }
            seg.g0 = out.guard.0[lane];
            seg.stats.steps += 1;
            seg.stats.evaluations += 4;
            self.stats.batched_steps += 1;
        } else {
            // the rare case: the scalar integrator redoes this grid step (the switch located, the
            // step split there), from the same state, mode and guard as the scalar run's
            self.stats.redone_steps += 1;
            for k in 0..N {
                data.state[k] = inp.x[k].0[lane];
            }
            let (ta, tb) = seg.grid(seg.i);
            let sys = held_input(model, data);
            let mut g0 = if seg.i == 0 {
                crate::integrate::HybridSystem::guard(&sys, seg.t0, &data.state, data.in_contact)
            } else {
                seg.g0
            };
            let metrics = &mut data.metrics;
            let contact_since = &mut data.contact_since;
            let mut on_switch = |s: Switch<bool>| record_switch(metrics, contact_since, s);
            let k1 = crate::integrate::HybridSystem::derivative(&sys, ta, &data.state, data.in_contact);
            let r = Rk4::grid_step(
                &sys,
                ta,
                tb,
                k1,
                false,
                &mut data.state,
                &mut data.in_contact,
                &mut g0,
                &mut on_switch,
                &mut seg.stats,
            );
            if let Err(e) = r {
                // the scalar run's `advance` fails here: its segment's counters are dropped
                let over = end_segment(model, data, Err(e), seg.n1);
                debug_assert!(over && data.done);
                seg.periods += 1;
                return Next::Refill;
            }
            seg.g0 = g0;
            for k in 0..N {
                inp.x[k].0[lane] = data.state[k];
            }
            F::set_contact(&mut inp.held, lane, data.in_contact);
        }
        seg.i += 1;
        if seg.i < seg.steps {
            let (ta, tb) = seg.grid(seg.i);
            inp.h.0[lane] = tb - ta;
            return Next::Step;
        }
        for k in 0..N {
            data.state[k] = inp.x[k].0[lane];
        }
        if end_segment(model, data, Ok(seg.stats), seg.n1) {
            seg.periods += 1;
        }
        Next::Segment
    }
}
