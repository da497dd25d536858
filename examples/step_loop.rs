//! Advance the simulation one control period at a time, as a hardware-in-the-loop loop would:
//! the flight law runs outside the simulator (here: the shipped paper law, standing in for the
//! flight computer), reads the state the simulator reports at each control sample, and hands its
//! command in before each period through `ExternalCommand`.
//!
//! `cargo run --release --example step_loop`
use aeroarm_core::control::{Controller, ExternalCommand, Measurement};
use aeroarm_sim::runner::{step, MemoryRecorder, SimData};
use aeroarm_sim::scenario::Scenario;

fn main() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/docking.toml");
    let scn = Scenario::load(&path).expect("scenario");
    let flight = scn.controller; // the law on the "flight computer"
    let sim = scn.model().with_controller(ExternalCommand::default());
    let mut data = SimData::new(&sim);
    let mut flight_memory = flight.init();
    let mut rec = MemoryRecorder::default();
    let mut next_print = 0.0;
    while !data.done {
        let t = data.t(&sim);
        // 1. the flight computer reads the sensors (here ideal: the state and the contact force)
        //    and computes its command
        let reference = sim.reference.sample(t);
        let sensed = Measurement::new(data.state, sim.plant.contact_state(&data.state).force);
        let out = flight.update(&mut flight_memory, t, &sensed, &reference);
        // 2. the command goes to the simulated vehicle for one control period
        data.memory = out.commanded;
        step(&sim, &mut data, &mut rec).expect("step");
        if t >= next_print {
            let s = &data.state;
            println!(
                "t = {t:5.1} s  x = {:+.4} m  y = {:.4} m  theta = {:+.4} rad  d_e = {:.4} m  contact: {}",
                s[0], s[1], s[2], s[4], data.in_contact
            );
            next_print += 10.0;
        }
    }
    let report = data.report();
    println!(
        "{} control periods, {} rows, max f_c = {:.3} N, contact onsets: {}",
        report.samples, report.rows, report.metrics.max_f_c, report.metrics.contact_onsets
    );
}
