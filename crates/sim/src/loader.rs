//! A scenario of any plant family: [`AnyScenario`] loads a file through the family its
//! `[plant] model` names ([`Family`], the one registry), and where the file does not read as that
//! family but as another, says so: a 3-D key in a planar file names its family and what to write
//! (`[plant] model = "full-3d"`), a 3-D file without its `model` is told to add it.
//!
//! Every front end (`aeroarm run`, `validate`, `check`, the Python `Scenario`, ...) loads through
//! here; a new family adds one variant and one arm per method.

use crate::multirotor::{ScenarioMr, ScenarioMrFile};
use crate::scenario::{locate, parse_text, Failed, Family, Scenario, ScenarioError, ScenarioFile, SimConfig};
use crate::spatial::{Scenario3, Scenario3File};

/// A validated scenario of one plant family.
#[derive(Clone, Debug)]
pub enum AnyScenario {
    /// The paper's planar vehicle (`model = "full"` or `"reduced"`, or no `model`).
    Planar(Box<Scenario>),
    /// The 3-D vehicle (`model = "full-3d"`).
    Spatial(Box<Scenario3>),
    /// The multirotor with an arm from URDF (`model = "multirotor"`).
    Multirotor(Box<ScenarioMr>),
}

impl AnyScenario {
    crate::scenario::load_and_from_table!("a scenario of any family (the one its `[plant] model` names)");

    /// Parse and validate scenario text of the family its `[plant] model` names; `origin` names
    /// it in errors, `default_name` is used when the file has no `name`.
    pub fn parse(text: &str, origin: &str, default_name: &str) -> Result<Self, ScenarioError> {
        let family = Family::read(text, origin)?;
        let out: Result<Self, Failed> = match family {
            Family::Planar => parse_text(text, origin, default_name).map(|s| AnyScenario::Planar(Box::new(s))),
            Family::Spatial => parse_text(text, origin, default_name).map(|s| AnyScenario::Spatial(Box::new(s))),
            Family::Multirotor => parse_text(text, origin, default_name).map(|s| AnyScenario::Multirotor(Box::new(s))),
        };
        out.map_err(|(e, key)| with_family_hint(e, text, family, key.as_deref()))
    }

    /// The family.
    pub fn family(&self) -> Family {
        match self {
            AnyScenario::Planar(_) => Family::Planar,
            AnyScenario::Spatial(_) => Family::Spatial,
            AnyScenario::Multirotor(_) => Family::Multirotor,
        }
    }

    /// `plant.model` as the run uses it (`"full"`, `"reduced"`, `"full-3d"`).
    pub fn model(&self) -> &'static str {
        match self {
            AnyScenario::Planar(s) => s.plant.model.as_str(),
            AnyScenario::Spatial(_) => Family::Spatial.models()[0],
            AnyScenario::Multirotor(_) => Family::Multirotor.models()[0],
        }
    }

    /// The scenario's name.
    pub fn name(&self) -> &str {
        match self {
            AnyScenario::Planar(s) => &s.name,
            AnyScenario::Spatial(s) => &s.name,
            AnyScenario::Multirotor(s) => &s.name,
        }
    }

    /// The timing of the run.
    pub fn sim(&self) -> &SimConfig {
        match self {
            AnyScenario::Planar(s) => &s.sim,
            AnyScenario::Spatial(s) => &s.sim,
            AnyScenario::Multirotor(s) => &s.sim,
        }
    }

    /// `controller.kind` as written.
    pub fn controller_kind(&self) -> &'static str {
        match self {
            AnyScenario::Planar(s) => s.controller_kind.as_str(),
            AnyScenario::Spatial(s) => s.controller_kind.as_str(),
            AnyScenario::Multirotor(s) => s.controller_kind.as_str(),
        }
    }

    /// Things that are allowed but probably not meant.
    pub fn warnings(&self) -> &[String] {
        match self {
            AnyScenario::Planar(s) => &s.warnings,
            AnyScenario::Spatial(s) => &s.warnings,
            AnyScenario::Multirotor(s) => &s.warnings,
        }
    }
}

/// Whether `table`, with `[plant] model` set to `family`'s default, passes that family's parser
/// (the shapes of its keys; values are not validated).
fn reads_as(family: Family, table: &toml::Table) -> bool {
    let mut t = table.clone();
    if crate::scenario::set_dotted(&mut t, "plant.model", family.models()[0].into()).is_err() {
        return false;
    }
    let Ok(text) = toml::to_string(&t) else { return false };
    match family {
        Family::Planar => crate::scenario::strict::from_str::<ScenarioFile>(&text).is_ok(),
        Family::Spatial => crate::scenario::strict::from_str::<Scenario3File>(&text).is_ok(),
        Family::Multirotor => crate::scenario::strict::from_str::<ScenarioMrFile>(&text).is_ok(),
    }
}

/// The value at a dotted key (`reference.z`, `initial.q`; indices are dropped) of `table`.
fn value_at<'t>(table: &'t toml::Table, key: &str) -> Option<&'t toml::Value> {
    let key = key.split('[').next()?;
    let (last, tables) = key.split('.').collect::<Vec<_>>().split_last().map(|(l, t)| (*l, t.to_vec()))?;
    let mut cur = table;
    for t in tables {
        cur = cur.get(t)?.as_table()?;
    }
    cur.get(last)
}

/// A parse error of `text` as `family`, with what another family would make of it: when the
/// whole file reads as another family, the message says so and what to write in place of serde's
/// type complaint; when only the key the parser stopped at belongs to another family, a line
/// naming that family is added.
fn with_family_hint(e: ScenarioError, text: &str, family: Family, key: Option<&str>) -> ScenarioError {
    let ScenarioError::Parse { path, message } = e else { return e };
    let Ok(table) = text.parse::<toml::Table>() else { return ScenarioError::Parse { path, message } };
    let key = key.map(|k| k.split('[').next().unwrap_or(k)).filter(|k| *k != "plant.model");
    let write = |f: Family| format!("`[plant] model = \"{}\"`", f.models()[0]);
    for other in Family::ALL.into_iter().filter(|f| *f != family) {
        if reads_as(other, &table) {
            let at = key
                .map(|k| match locate(text, k) {
                    Some((l, c)) => {
                        format!(" (`{k}`, line {l}, column {c}, is written as in a {} file)", other.label())
                    }
                    None => format!(" (`{k}` is written as in a {} file)", other.label()),
                })
                .unwrap_or_default();
            let hint = format!(
                "this file reads as a {} scenario, not a {} one{at}: write {} (every family's models: {})",
                other.label(),
                family.label(),
                write(other),
                Family::model_list()
            );
            // serde's "invalid type: sequence, expected f64" says nothing a user can act on
            let kept = match message.rsplit_once('\n') {
                Some((head, last)) if last.starts_with("invalid type") => head.to_string(),
                _ => message,
            };
            return ScenarioError::Parse { path, message: format!("{kept}\n{hint}") };
        }
        let Some(k) = key else { continue };
        let Some(value) = value_at(&table, k) else { continue };
        let mut probe = toml::Table::new();
        probe.insert("duration".into(), 1.0.into());
        if crate::scenario::set_dotted(&mut probe, k, value.clone()).is_ok() && reads_as(other, &probe) {
            let hint = format!(
                "`{k}` is a key of {} scenarios, not of {} ones: a {} scenario says {}",
                other.label(),
                family.label(),
                other.label(),
                write(other)
            );
            return ScenarioError::Parse { path, message: format!("{message}\n{hint}") };
        }
    }
    ScenarioError::Parse { path, message }
}
