//! PX4 software-in-the-loop for the multirotor family (docs/px4.md): the simulation side of
//! `aeroarm px4`, free of any wire format (the MAVLink link is the CLI's).
//!
//! - [`frames`]: aeroarm's ENU/FLU and PX4's NED/FRD, the one conversion;
//! - [`motor`]: PX4's normalised motor outputs to rotor thrusts;
//! - [`sensors`]: IMU (specific force, body rates; white noise and bias random walk),
//!   magnetometer, ISA barometer, GPS, seeded;
//! - [`Px4Controller`]: the controller the one runner ([`crate::runner::step`]) samples: the rotor
//!   thrusts PX4 commanded, the scenario's own law for the arm's joints;
//! - [`Lockstep`]: one control period per actuator message — simulated time advances only when
//!   [`Lockstep::actuate`] is called — and the readings due at each sample ([`Readings`]).

pub mod frames;
pub mod motor;
pub mod sensors;

use crate::multirotor::{ModelMr, RowMr, RunReportMr, ScenarioMr};
use crate::runner::{step, Recorder, RunError, SimData, Stop, StopKind};
use aeroarm_core::control::Controller;
use aeroarm_core::family::{Family, Multirotor};
use aeroarm_core::multirotor::control::{MeasurementMr, OutputMr, ReferenceMr, ShippedControllerMr};
use aeroarm_core::multirotor::{idx, rotation, MAX_ROTORS};
use motor::MotorModel;
use nalgebra::Vector3;
use sensors::{BaroReading, GpsReading, Home, ImuReading, NoiseConfig, Sensors, Truth};

/// The controller of a PX4 run: rotor thrust commands from outside (PX4's, through the
/// [`MotorModel`]), the arm's joint efforts from the scenario's shipped law (its joint PD with
/// gravity compensation, or its open-loop efforts). The runner clamps both to their ranges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Px4Controller {
    /// The scenario's law; only its joint efforts are used.
    pub joint_law: ShippedControllerMr,
    /// The rotor thrust commands held until the next actuator message \[N\].
    pub thrust: [f64; MAX_ROTORS],
    /// Rotors of the vehicle.
    pub rotors: usize,
    /// Joint efforts commanded from outside (`aeroarm px4 --ros2`'s `/aeroarm/command`), held;
    /// `None`: the scenario's law's effort for that joint \[N m or N\].
    pub efforts: [Option<f64>; aeroarm_core::multirotor::MAX_JOINTS],
}

impl Controller<Multirotor> for Px4Controller {
    type Memory = <ShippedControllerMr as Controller<Multirotor>>::Memory;
    fn init(&self) -> Self::Memory {
        self.joint_law.init()
    }
    fn update(&self, mem: &mut Self::Memory, t: f64, m: &MeasurementMr, r: &ReferenceMr) -> OutputMr {
        let mut out = self.joint_law.update(mem, t, m, r);
        for i in 0..MAX_ROTORS {
            let v = if i < self.rotors { self.thrust[i] } else { 0.0 };
            out.input[i] = v;
            out.commanded[i] = v;
        }
        for (j, e) in self.efforts.iter().enumerate() {
            if let Some(e) = *e {
                out.input[MAX_ROTORS + j] = e;
                out.commanded[MAX_ROTORS + j] = e;
            }
        }
        // the law's own base wrench and allocation are not what acts
        out.wrench = [0.0; 6];
        out.allocation_saturated = false;
        out
    }
}

/// How often each reading goes out \[Hz\] (the IMU goes with every sample; a rate is rounded to
/// a whole number of samples, at least one: the rate used is `rate / round(rate / f)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    /// Magnetometer (HIL_SENSOR's mag fields).
    pub mag: f64,
    /// Barometer (HIL_SENSOR's pressure fields).
    pub baro: f64,
    /// HIL_GPS.
    pub gps: f64,
    /// HIL_STATE_QUATERNION (ground truth).
    pub state: f64,
}

impl Default for Rates {
    /// Gazebo classic's defaults for PX4's vehicles (mag 100 Hz, baro 50 Hz, GPS 10 Hz) and
    /// ground truth at 50 Hz.
    fn default() -> Self {
        Rates { mag: 100.0, baro: 50.0, gps: 10.0, state: 50.0 }
    }
}

/// What a PX4 run is configured with besides the scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Px4Config {
    /// The thrust curve.
    pub motor: MotorModel,
    /// Sensor noise and seed.
    pub noise: NoiseConfig,
    /// The home point and the magnetic field.
    pub home: Home,
    /// For each rotor in `[[rotors]]` order, the index of PX4's output that drives it
    /// (HIL_ACTUATOR_CONTROLS' `controls[...]`, from 0); default the identity.
    pub motor_map: Vec<usize>,
    /// Reading rates.
    pub rates: Rates,
    /// Hold the base at its initial pose while the rotors' collective thrust is below the
    /// vehicle's weight, until the first period it is not (a launch stand: aeroarm has no
    /// ground contact, and PX4 boots, arms and idles for seconds before it takes off).
    pub ground_hold: bool,
}

impl Px4Config {
    /// The defaults for a vehicle of `rotors` rotors.
    pub fn new(rotors: usize) -> Self {
        Px4Config {
            motor: MotorModel::default(),
            noise: NoiseConfig::default(),
            home: Home::default(),
            motor_map: (0..rotors).collect(),
            rates: Rates::default(),
            ground_hold: true,
        }
    }
}

/// The readings of one sample, PX4's frames; the slower ones only when due.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Readings {
    /// Simulated time \[s\].
    pub t: f64,
    /// The wire's `time_usec` \[us\] ([`TIME_EPOCH_US`] + t in microseconds).
    pub time_usec: u64,
    /// Accelerometer and gyroscope, FRD.
    pub imu: ImuReading,
    /// Magnetometer, FRD \[gauss\], when due.
    pub mag: Option<Vector3<f64>>,
    /// Barometer, when due.
    pub baro: Option<BaroReading>,
    /// GPS, when due.
    pub gps: Option<GpsReading>,
    /// The true state for HIL_STATE_QUATERNION, when due.
    pub state: Option<StateTruth>,
}

/// The true state in PX4's frames (HIL_STATE_QUATERNION).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateTruth {
    /// FRD to NED `[w, x, y, z]`.
    pub quaternion: [f64; 4],
    /// Body rates, FRD \[rad/s\].
    pub body_rates: Vector3<f64>,
    /// Latitude, longitude \[deg\], altitude MSL \[m\].
    pub lat_lon_alt: [f64; 3],
    /// Velocity, NED \[m/s\].
    pub vel_ned: Vector3<f64>,
    /// Specific force, FRD \[m/s^2\].
    pub accel: Vector3<f64>,
}

/// The wire's time of t = 0 \[us\]: PX4 reads a timestamp 0 as "never", so the first sample
/// goes out at 1 ms.
pub const TIME_EPOCH_US: u64 = 1_000;

/// What the lockstep saw of the actuator messages.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ActuatorTally {
    /// Messages applied (one control period each).
    pub applied: u64,
    /// Of those, messages while PX4 reported the vehicle disarmed (thrust at the range's low end).
    pub disarmed: u64,
    /// Non-finite motor commands replaced by 0.
    pub non_finite: u64,
    /// Simulated time the ground hold released the base \[s\] (`None`: never).
    pub released_t: Option<f64>,
}

/// A lockstep PX4 run (module docs): the one runner's [`step`] over a [`Px4Controller`].
pub struct Lockstep {
    model: ModelMr<Px4Controller>,
    data: SimData<Multirotor, <Px4Controller as Controller<Multirotor>>::Memory>,
    sensors: Sensors,
    config: Px4Config,
    ranges: [[f64; 2]; MAX_ROTORS],
    weight: f64,
    holding: bool,
    last_imu_t: Option<f64>,
    /// The actuator messages so far.
    pub tally: ActuatorTally,
}

impl Lockstep {
    /// The run of `scn` under `config`, at t = 0.
    pub fn new(scn: &ScenarioMr, config: Px4Config) -> Self {
        let rotors = scn.params.rotor_count;
        let controller = Px4Controller {
            joint_law: scn.controller,
            thrust: [0.0; MAX_ROTORS],
            rotors,
            efforts: [None; aeroarm_core::multirotor::MAX_JOINTS],
        };
        let model = scn.model().with_controller(controller);
        let data = SimData::new(&model);
        let mut ranges = [[0.0; 2]; MAX_ROTORS];
        for (i, r) in ranges.iter_mut().enumerate().take(rotors) {
            let range = Multirotor::input_range(&scn.limits, i);
            *r = [range.lo, range.hi];
        }
        let weight = scn.params.body.total_mass() * scn.params.body.gravity.norm();
        let holding = config.ground_hold;
        Lockstep {
            sensors: Sensors::new(config.noise, config.home),
            model,
            data,
            config,
            ranges,
            weight,
            holding,
            last_imu_t: None,
            tally: ActuatorTally::default(),
        }
    }

    /// The same run with its references moved by `points` (`aeroarm px4 --ros2`: the arm's set
    /// points for the joint law; [`crate::set_point`]).
    pub fn steered(mut self, points: crate::set_point::SetPoints) -> Self {
        use crate::set_point::{SetPointFamily, Steered};
        let base = self.model.reference;
        self.model.reference = Multirotor::boxed(Steered::new(base, points));
        self
    }

    /// Joint `j`'s effort is `effort` from the next control sample on, instead of the joint
    /// law's (`None`: the law's again) \[N m or N\].
    pub fn command_joint(&mut self, j: usize, effort: Option<f64>) {
        if let Some(e) = self.model.controller.efforts.get_mut(j) {
            *e = effort;
        }
    }

    /// What the controller measured at the latest control sample (the state through the
    /// scenario's sensor models, the force sensor's f_c): the joint law's input, and what
    /// `aeroarm px4 --ros2` publishes on `/aeroarm/measurement`.
    pub fn measured(&self) -> &MeasurementMr {
        &self.data.measured
    }

    /// Simulated time \[s\] of the current sample.
    pub fn t(&self) -> f64 {
        self.data.t(&self.model)
    }

    /// Control samples taken (actuator messages applied).
    pub fn sample_index(&self) -> u64 {
        self.data.n / self.model.sim.steps_per_control
    }

    /// Whether the run has ended.
    pub fn done(&self) -> bool {
        self.data.done
    }

    /// Whether the next period is the scenario's last sample (t = duration), which needs no
    /// command: [`Self::finish`].
    pub fn at_end(&self) -> bool {
        self.data.n >= self.model.sim.steps
    }

    /// The truth at the current sample: the state, and the acceleration with the input held
    /// over the period that just ended (the left limit; zero input at t = 0). A held base stands
    /// still.
    pub fn truth(&self) -> Truth {
        let x = &self.data.state;
        let plant = self.model.plant_at(self.t());
        let xd = Multirotor::derivative(&plant, &(), x, &self.data.applied, self.data.in_contact, None);
        let acceleration = if self.holding { Vector3::zeros() } else { xd.fixed_rows::<3>(idx::V).into_owned() };
        Truth {
            position: x.fixed_rows::<3>(idx::P).into_owned(),
            velocity: x.fixed_rows::<3>(idx::V).into_owned(),
            acceleration,
            rotation: rotation(x),
            body_rates: x.fixed_rows::<3>(idx::OMEGA).into_owned(),
            gravity: self.model.plant.params.body.gravity,
        }
    }

    fn due(&self, f: f64) -> bool {
        let every = ((self.model.rate / f).round() as u64).max(1);
        self.sample_index().is_multiple_of(every)
    }

    /// The readings at the current sample (the IMU, and what is due at [`Rates`]).
    pub fn readings(&mut self) -> Readings {
        let t = self.t();
        let truth = self.truth();
        let dt = match self.last_imu_t {
            Some(t0) if t > t0 => t - t0,
            _ => 1.0 / self.model.rate,
        };
        self.last_imu_t = Some(t);
        let imu = self.sensors.imu(&truth, dt);
        let r = self.config.rates;
        let mag = self.due(r.mag).then(|| self.sensors.mag(&truth));
        let baro = self.due(r.baro).then(|| self.sensors.baro(&truth));
        let gps = self.due(r.gps).then(|| self.sensors.gps(&truth));
        let state = self.due(r.state).then(|| {
            let home = &self.sensors.home;
            let (lat, lon) = home.lat_lon(truth.position[0], truth.position[1]);
            StateTruth {
                quaternion: frames::quaternion_ned_frd(&truth.rotation),
                body_rates: frames::flu_to_frd(&truth.body_rates),
                lat_lon_alt: [lat, lon, home.alt + truth.position[2]],
                vel_ned: frames::enu_to_ned(&truth.velocity),
                accel: frames::flu_to_frd(&truth.specific_force_flu()),
            }
        });
        Readings { t, time_usec: time_usec(t), imu, mag, baro, gps, state }
    }

    /// Apply one actuator message — PX4's normalised outputs `controls` and whether it reports
    /// the vehicle armed — and advance one control period through the runner's [`step`].
    pub fn actuate(&mut self, controls: &[f32], armed: bool, rec: &mut dyn Recorder<RowMr>) -> Result<(), RunError> {
        let mut thrust = [0.0; MAX_ROTORS];
        for (i, t) in thrust.iter_mut().enumerate().take(self.model.controller.rotors) {
            let u = controls.get(self.config.motor_map[i]).copied().unwrap_or(0.0) as f64;
            let u = if !u.is_finite() {
                self.tally.non_finite += 1;
                0.0
            } else if armed {
                u
            } else {
                0.0
            };
            *t = self.config.motor.thrust(u, self.ranges[i]);
        }
        self.tally.applied += 1;
        if !armed {
            self.tally.disarmed += 1;
        }
        self.model.controller.thrust = thrust;
        if self.holding && self.collective_up(&thrust) >= self.weight {
            self.holding = false;
            self.tally.released_t = Some(self.t());
        }
        step(&self.model, &mut self.data, rec)?;
        if self.holding {
            let x0 = self.model.initial;
            for i in (idx::P..idx::JOINTS).chain(idx::V..idx::JOINT_RATES) {
                self.data.state[i] = x0[i];
            }
        }
        Ok(())
    }

    /// The rotors' collective thrust along inertial up \[N\] at the current attitude.
    fn collective_up(&self, thrust: &[f64; MAX_ROTORS]) -> f64 {
        let r = rotation(&self.data.state);
        let p = &self.model.plant.params;
        (0..p.rotor_count).map(|i| thrust[i] * (r * p.rotors[i].axis)[2]).sum()
    }

    /// The last sample at t = duration (its row), with the last command held.
    pub fn finish(&mut self, rec: &mut dyn Recorder<RowMr>) -> Result<(), RunError> {
        while !self.data.done {
            step(&self.model, &mut self.data, rec)?;
        }
        Ok(())
    }

    /// End the run now (the peer is gone): status `disconnected` with `reason`, a last row at the
    /// current sample.
    pub fn stop(&mut self, reason: String, rec: &mut dyn Recorder<RowMr>) -> Result<(), RunError> {
        if !self.data.done {
            self.data.stop = Some(Stop { kind: StopKind::Disconnected, t: self.t(), reason });
            self.finish(rec)?;
        }
        Ok(())
    }

    /// The run's report (complete once [`Self::done`]).
    pub fn report(&self) -> RunReportMr {
        self.data.report()
    }

    /// The control rate \[Hz\]: one sample per actuator message.
    pub fn rate(&self) -> f64 {
        self.model.rate
    }
}

/// The wire's `time_usec` of simulated time `t` \[s\].
#[inline]
pub fn time_usec(t: f64) -> u64 {
    TIME_EPOCH_US + (t * 1e6).round() as u64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multirotor::MemoryRecorderMr;
    use aeroarm_core::multirotor::control::MeasurementMr;

    fn hover() -> ScenarioMr {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/multirotor/hover_arm_sweep_ff.toml");
        ScenarioMr::load(&path).unwrap()
    }

    #[test]
    fn time_moves_only_with_actuator_messages_and_the_inputs_combine() {
        let scn = hover();
        let mut config = Px4Config::new(6);
        config.ground_hold = false;
        config.noise.noise = false;
        let mut ls = Lockstep::new(&scn, config);
        let mut rec = MemoryRecorderMr::default();
        assert_eq!(ls.readings().time_usec, TIME_EPOCH_US);
        assert_eq!(ls.readings().time_usec, TIME_EPOCH_US, "readings alone do not advance time");
        let x0 = ls.data.state;
        ls.actuate(&[0.5; 16], true, &mut rec).unwrap();
        assert_eq!(ls.readings().time_usec, TIME_EPOCH_US + 2000);
        assert_eq!(ls.sample_index(), 1);
        // the row at t = 0: the rotors at the motor model's thrust (quadratic: a quarter of 10 N),
        // the joints at the scenario's own law's efforts at the same state
        let row = &rec.rows[0];
        for i in 0..6 {
            assert_eq!(row.applied[i], 2.5);
        }
        let r = crate::multirotor::ReferenceSignalMr::sample(&scn.reference, 0.0);
        let m = MeasurementMr { state: x0, contact_force: 0.0 };
        let law = scn.controller.update(&mut scn.controller.init(), 0.0, &m, &r);
        for j in 0..3 {
            let (lo, hi) = (scn.limits.ranges[MAX_ROTORS + j].lo, scn.limits.ranges[MAX_ROTORS + j].hi);
            assert_eq!(row.applied[MAX_ROTORS + j], law.input[MAX_ROTORS + j].clamp(lo, hi));
        }
        // disarmed: idle rotors
        ls.actuate(&[0.75; 16], false, &mut rec).unwrap();
        assert_eq!(ls.model.controller.thrust[..6], [0.0; 6]);
        ls.actuate(&[0.75; 16], true, &mut rec).unwrap();
        assert_eq!(ls.model.controller.thrust[0], 5.625);
        assert_eq!(ls.tally.disarmed, 1);
        // a motor map: rotor 1 reads output 5
        let mut config = Px4Config::new(6);
        config.motor_map = vec![5, 1, 2, 3, 4, 0];
        let mut ls = Lockstep::new(&scn, config);
        let mut rec = MemoryRecorderMr::default();
        let mut u = [0.0f32; 16];
        u[5] = 1.0;
        ls.actuate(&u, true, &mut rec).unwrap();
        assert_eq!(rec.rows[0].applied[0], 10.0);
        assert_eq!(rec.rows[0].applied[5], 0.0);
    }

    #[test]
    fn the_ground_hold_keeps_the_base_until_the_thrust_lifts_it() {
        let scn = hover();
        let mut ls = Lockstep::new(&scn, Px4Config::new(6));
        let mut rec = MemoryRecorderMr::default();
        let x0 = ls.data.state;
        for _ in 0..50 {
            ls.actuate(&[0.1; 16], true, &mut rec).unwrap();
        }
        for i in (idx::P..idx::JOINTS).chain(idx::V..idx::JOINT_RATES) {
            assert_eq!(ls.data.state[i], x0[i]);
        }
        // held: the accelerometer reads the stand's reaction, -g along FRD z
        assert_eq!(ls.truth().specific_force_flu(), Vector3::new(0.0, 0.0, 9.81));
        assert!(ls.tally.released_t.is_none());
        // full thrust (60 N against 25 N of weight) lifts it
        ls.actuate(&[1.0; 16], true, &mut rec).unwrap();
        assert_eq!(ls.tally.released_t, Some(0.1));
        assert!(ls.data.state[idx::P + 2] > x0[idx::P + 2]);
    }

    /// `--ros2`'s two inputs: a joint set point moves the joint law's reference from the sample
    /// it is made effective at, and a commanded effort replaces the law's from the next sample,
    /// until the joint is handed back (`None`): the law's effort again from the next sample.
    #[test]
    fn set_points_and_commanded_efforts_act_from_the_next_sample() {
        use crate::set_point::{Channel, SetPoints};
        let scn = hover();
        let mut config = Px4Config::new(6);
        config.ground_hold = false;
        let points = SetPoints::new();
        let mut ls = Lockstep::new(&scn, config.clone()).steered(points.clone());
        let mut plain = Lockstep::new(&scn, config);
        let (mut rec, mut rec0) = (MemoryRecorderMr::default(), MemoryRecorderMr::default());
        for k in 0..26u64 {
            if k == 3 {
                points.set(Channel::Joint(0), 0.3, 4.0 / ls.rate());
            }
            if k == 6 {
                ls.command_joint(1, Some(0.05));
            }
            if k == 11 {
                ls.command_joint(1, None);
            }
            ls.actuate(&[0.5; 16], true, &mut rec).unwrap();
            plain.actuate(&[0.5; 16], true, &mut rec0).unwrap();
        }
        assert!(rec.rows.len() >= 3);
        for (a, b) in rec.rows.iter().zip(&rec0.rows) {
            let k = (a.t * plain.rate()).round() as u64;
            let q_ref = a.reference.joints[0].value;
            if k < 4 {
                assert_eq!(q_ref, b.reference.joints[0].value, "k = {k}");
                assert_eq!(a.state, b.state);
            } else {
                assert_eq!((q_ref, a.reference.joints[0].d1), (0.3, 0.0), "k = {k}");
                assert_ne!(a.applied[MAX_ROTORS], b.applied[MAX_ROTORS], "the law pulls joint 0 to 0.3");
            }
            assert_eq!(a.applied[MAX_ROTORS + 1] == 0.05, (7..12).contains(&k), "k = {k}");
            if k >= 12 {
                // handed back: the joint law's effort (memoryless geometric law) at the row's
                // measurement and reference, clamped to the joint's range
                let law = scn.controller.update(&mut scn.controller.init(), a.t, &a.measured, &a.reference);
                let range = scn.limits.ranges[MAX_ROTORS + 1];
                assert_eq!(a.applied[MAX_ROTORS + 1], law.input[MAX_ROTORS + 1].clamp(range.lo, range.hi), "k = {k}");
            }
        }
    }

    #[test]
    fn a_stop_ends_the_run_as_disconnected_with_a_last_row() {
        let scn = hover();
        let mut ls = Lockstep::new(&scn, Px4Config::new(6));
        let mut rec = MemoryRecorderMr::default();
        ls.actuate(&[0.5; 16], true, &mut rec).unwrap();
        ls.stop("gone".into(), &mut rec).unwrap();
        assert!(ls.done());
        let rep = ls.report();
        let stop = rep.stop.unwrap();
        assert_eq!((stop.kind, stop.t, stop.reason.as_str()), (StopKind::Disconnected, 0.002, "gone"));
        assert_eq!(rec.rows.last().unwrap().t, 0.002);
    }
}
