//! Issue 12's shared claim: every controller docks on the nominal wall (status ok, in contact at
//! the end). The nominal task is scenarios/tasks/dock.toml as written (the docking experiment's
//! Kelvin-Voigt wall, k = 1000 N/m, b = 10 N s/m at 1.1 m, the arm extending 2 cm past it); the
//! force-regulating laws get the force tasks' set point f_c* = 1 N.

use aeroarm_sim::runner::{run_model, MemoryRecorder};
use aeroarm_sim::scenario::{set_dotted, Scenario};

const KINDS: [&str; 8] = [
    "paper",
    "vtol-baseline",
    "paper-integral",
    "impedance",
    "admittance",
    "energy-tank",
    "hybrid-force",
    "observer-force",
];

#[test]
fn every_controller_docks_on_the_nominal_wall() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/tasks/dock.toml");
    let base: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    for kind in KINDS {
        for f_c in [0.0, 1.0] {
            let mut t = base.clone();
            set_dotted(&mut t, "controller.kind", toml::Value::String(kind.into())).unwrap();
            set_dotted(&mut t, "reference.f_c", toml::Value::Float(f_c)).unwrap();
            let scn = Scenario::from_table(&t, "dock", "dock").unwrap_or_else(|e| panic!("{kind}: {e}"));
            let mut rec = MemoryRecorder::default();
            let rep = run_model(&scn.model(), &mut rec, &mut |_| {}).unwrap();
            let last = rec.rows.last().unwrap();
            assert!(rep.stop.is_none(), "{kind}, f_c* = {f_c}: {:?}", rep.stop);
            assert!(rep.final_in_contact && last.contact.force > 0.0, "{kind}, f_c* = {f_c}: not pushing at the end");
            assert!(
                rep.metrics.time_in_contact > 5.0,
                "{kind}, f_c* = {f_c}: {} s in contact",
                rep.metrics.time_in_contact
            );
        }
    }
}
