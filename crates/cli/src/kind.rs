//! Which kind of input a file or directory looks like, so that a campaign given to `run`, a
//! scenario given to `sweep`, or a sweep's directory given to `plot` gets a message that says so
//! instead of the parser's first complaint (`unknown field `base``).

use crate::error::CliError;
use std::path::Path;

/// Top-level keys only a campaign (sweep file) has, as they are written.
const CAMPAIGN_KEYS: &[(&str, &str)] =
    &[("base", "`base`"), ("grid", "`[[grid]]`"), ("monte_carlo", "`[monte_carlo]`"), ("criteria", "`[criteria]`")];

/// Top-level keys only a scenario has, as they are written.
const SCENARIO_KEYS: &[(&str, &str)] = &[
    ("duration", "`duration`"),
    ("plant", "`[plant]`"),
    ("controller", "`[controller]`"),
    ("contact", "`[contact]`"),
    ("reference", "`[reference]`"),
    ("initial", "`[initial]`"),
    ("actuators", "`[actuators]`"),
    ("sim", "`[sim]`"),
];

/// The keys of `keys` that the TOML file at `path` has at its top level (at most two, for the
/// message); empty when it cannot be read or parsed.
fn evidence(path: &Path, keys: &[(&str, &'static str)]) -> Vec<&'static str> {
    let Some(table) = std::fs::read_to_string(path).ok().and_then(|t| t.parse::<toml::Table>().ok()) else {
        return Vec::new();
    };
    keys.iter().filter(|(k, _)| table.contains_key(*k)).map(|(_, shown)| *shown).take(2).collect()
}

fn and(items: &[&str]) -> String {
    items.join(" and ")
}

/// If the file at `path` (which failed to load as a scenario) looks like a campaign, the message
/// that says so and what to run.
pub fn campaign_not_scenario(path: &Path) -> Option<String> {
    let has = evidence(path, CAMPAIGN_KEYS);
    (!has.is_empty()).then(|| {
        let p = path.display();
        format!("{p} looks like a campaign (it has {}), not a scenario: use `aeroarm sweep {p} --out DIR`", and(&has))
    })
}

/// If the file at `path` (which failed to load as a campaign) looks like a scenario, the message
/// that says so and what to run.
pub fn scenario_not_campaign(path: &Path) -> Option<String> {
    if !evidence(path, CAMPAIGN_KEYS).is_empty() {
        return None;
    }
    let has = evidence(path, SCENARIO_KEYS);
    (!has.is_empty()).then(|| {
        let p = path.display();
        format!(
            "{p} looks like a scenario (it has {}), not a campaign: use `aeroarm run {p} --out DIR`, or write a campaign \
             whose `base` is it (docs/robustness.md)",
            and(&has)
        )
    })
}

pub use aeroarm_sim::AnyScenario;

/// Load a scenario of any family (the one `plant.model` names, [`AnyScenario::load`]); a file
/// that is a campaign is told so.
pub fn load_any(path: &Path) -> Result<AnyScenario, CliError> {
    AnyScenario::load(path).map_err(|e| match (&e, campaign_not_scenario(path)) {
        (aeroarm_sim::scenario::ScenarioError::Parse { .. }, Some(message)) => CliError::Input(message),
        _ => CliError::from(e),
    })
}

/// Check that `dir` may hold a finished run for `plot`, `view` or `animate`: a directory, and not
/// a sweep's or a compare's result (which have no trajectory.csv of their own).
pub fn run_dir(dir: &Path, command: &str) -> Result<(), CliError> {
    let d = dir.display();
    if dir.exists() && !dir.is_dir() {
        return Err(CliError::Input(format!(
            "{d} is a file, not a directory: `aeroarm {command}` takes the --out directory of a finished `aeroarm run`"
        )));
    }
    let marker = std::fs::read_to_string(dir.join(crate::output::MARKER)).unwrap_or_default();
    let kind = marker.lines().next().and_then(|l| l.strip_prefix("kind:")).map(str::trim);
    let sweep = kind == Some("sweep") || (kind.is_none() && dir.join("runs.csv").is_file());
    let compare = kind == Some("compare") || (kind.is_none() && dir.join("compare.md").is_file());
    if sweep {
        return Err(CliError::Input(format!(
            "{d} is a sweep's directory (`aeroarm sweep`: runs.csv, summary.json and the campaign's figures, already \
             drawn), not a run's: `aeroarm {command}` takes the --out directory of `aeroarm run`; to look at one of the \
             sweep's runs, run its scenario with `aeroarm run SCENARIO --out DIR` and `aeroarm {command} DIR`"
        )));
    }
    if compare {
        return Err(CliError::Input(format!(
            "{d} is a compare's directory (`aeroarm compare`: compare.md and the overlaid figures), not a run's: each \
             run is in a subdirectory, `aeroarm {command} {}`",
            dir.join("NAME").display()
        )));
    }
    Ok(())
}
