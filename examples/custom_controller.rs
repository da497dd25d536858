//! A controller written outside the library crates, run through the full runner (zero-order
//! hold, clamping, sensors, actuator lag, wind, metrics, recording).
//!
//! The law: the paper's controller with integral action on the UAV position, added by shifting
//! the position set point by `-k_i * integral of (x - x*)`. Its state (the integral) is explicit:
//! it is the law's `Memory`, kept by the runner between samples.
//!
//! `cargo run --release --example custom_controller`
use aeroarm_core::control::{ControlOutput, Controller, ControllerMemory, Measurement, ShippedController};
use aeroarm_core::family::Planar;
use aeroarm_core::reference::ReferenceSample;
use aeroarm_sim::runner::{run_model, MemoryRecorder, Model};
use aeroarm_sim::scenario::Scenario;

/// The paper's law with integral action on x and y.
struct WithIntegral {
    inner: ShippedController,
    /// Integral gain k_i [1/s].
    ki: f64,
}

/// The integral of the position error [m s] and the time of the last sample [s].
#[derive(Clone, Debug, Default)]
struct Integral {
    inner: ControllerMemory,
    e: [f64; 2],
    t_last: Option<f64>,
}

impl Controller for WithIntegral {
    type Memory = Integral;
    fn init(&self) -> Integral {
        Integral::default()
    }
    fn update(&self, m: &mut Integral, t: f64, meas: &Measurement, r: &ReferenceSample) -> ControlOutput {
        let x = &meas.state;
        let dt = m.t_last.map_or(0.0, |t0| t - t0);
        m.t_last = Some(t);
        m.e[0] = (m.e[0] + dt * (x[0] - r.x.value)).clamp(-1.0, 1.0); // anti-windup: |integral| <= 1 m s
        m.e[1] = (m.e[1] + dt * (x[1] - r.y.value)).clamp(-1.0, 1.0);
        let mut shifted = *r;
        shifted.x.value -= self.ki * m.e[0];
        shifted.y.value -= self.ki * m.e[1];
        self.inner.sample(&mut m.inner, x, &shifted)
    }
}

fn final_offset<C: Controller>(model: &Model<Planar, C>) -> (f64, String) {
    let mut rec = MemoryRecorder::default();
    let report = run_model(model, &mut rec, &mut |_| {}).expect("run");
    let last = rec.rows.last().expect("rows");
    let status = report.stop.map_or("ok".to_string(), |s| s.reason);
    (last.state[0] - last.reference.x.value, status)
}

fn main() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/docking.toml");
    let mut scn = Scenario::load(&path).expect("scenario");
    // some realism: the law sees noisy, biased, delayed measurements through lagging actuators
    scn.realism.sensors = Some(aeroarm_sim::realism::Sensors::new([1e-3; 10], [0.0; 10], 2, 1));
    scn.realism.actuators = Some(aeroarm_sim::realism::Actuators::new([0.01; 4], [f64::INFINITY; 4]));
    let (paper, status_p) = final_offset(&scn.model());
    let ours = WithIntegral { inner: scn.controller, ki: 0.2 };
    let (integral, status_i) = final_offset(&scn.model().with_controller(ours));
    println!(
        "docking, final x - x*: paper law {:+.4} m ({status_p}), with integral action {:+.4} m ({status_i})",
        paper, integral
    );
}
