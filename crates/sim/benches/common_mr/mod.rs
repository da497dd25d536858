//! Shared by the multirotor bench (`benches/multibody.rs`) and `examples/mr_step.rs` (which
//! counts the same calls' instructions): the hexacopter370 + 3-DOF arm of
//! `scenarios/multirotor/hover_arm_sweep_ff.toml` at one general operating point.

#![allow(dead_code)]

use aeroarm_core::multirotor::{state_from, InputMr, StateMr, INPUTS, MAX_ROTORS};
use aeroarm_sim::multirotor::scenario::ScenarioMr;
use std::path::{Path, PathBuf};

/// The repository's root (where `scenarios/` and `models/` are).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The shipped multirotor scenario `scenarios/multirotor/NAME`.
pub fn scenario(name: &str) -> ScenarioMr {
    let path = root().join("scenarios/multirotor").join(name);
    ScenarioMr::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A general state: attitude off every axis, every body and joint rate non-zero.
pub fn general_state() -> StateMr {
    state_from(
        [0.5, -0.2, 1.5],
        [0.1, -0.05, 0.3],
        &[0.3, -0.4, 0.5],
        [0.1, -0.05, 0.02],
        [0.3, -0.2, 0.1],
        &[0.5, -0.4, 0.3],
    )
}

/// Six rotor thrusts near hover (4.0 to 4.5 N) and three joint efforts \[N m\].
pub fn general_input() -> InputMr {
    let mut u: InputMr = [0.0; INPUTS];
    for (i, t) in u.iter_mut().take(6).enumerate() {
        *t = 4.0 + 0.1 * i as f64;
    }
    u[MAX_ROTORS..MAX_ROTORS + 3].copy_from_slice(&[0.2, -0.1, 0.05]);
    u
}
