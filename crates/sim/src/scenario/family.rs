//! Which plant family a scenario is: the one registry of `[plant] model` names, and the one
//! generic path from text to a validated scenario that every family's loader takes.
//!
//! A family is named by its `[plant] model` values: planar `"full"` (the default: a file without
//! `model` is planar) and `"reduced"`, 3-D `"full-3d"`. A new family (the coming multirotor) is
//! one more [`Family`] variant with its label and model names here, one [`FamilyScenario`]
//! implementation, and one variant of [`crate::AnyScenario`]; every front end (CLI, Python,
//! sweeps) reads the family through [`Family::of_text`] / [`Family::of_table`] or loads through
//! [`crate::AnyScenario`], never by looking at the text itself.

use super::*;
use serde::de::DeserializeOwned;

/// A plant family.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Family {
    /// The paper's planar vehicle (`docs/scenario-contract.md`).
    Planar,
    /// The 3-D vehicle (`docs/scenario-contract-3d.md`).
    Spatial,
    /// The multirotor with an arm from URDF (`docs/scenario-contract-multirotor.md`).
    Multirotor,
}

/// The `plant.model` of the 3-D family.
pub const MODEL_3D: &str = "full-3d";

impl Family {
    /// Every family, in the order messages list them.
    pub const ALL: [Family; 3] = [Family::Planar, Family::Spatial, Family::Multirotor];

    /// The family's name in messages ("planar", "3-D").
    pub fn label(self) -> &'static str {
        match self {
            Family::Planar => "planar",
            Family::Spatial => "3-D",
            Family::Multirotor => "multirotor",
        }
    }

    /// Its `[plant] model` values, the default first.
    pub fn models(self) -> &'static [&'static str] {
        match self {
            Family::Planar => &["full", "reduced"],
            Family::Spatial => &[MODEL_3D],
            Family::Multirotor => &[crate::multirotor::MODEL_MR],
        }
    }

    /// The family a `[plant] model` value names.
    pub fn of_model(model: &str) -> Option<Family> {
        Family::ALL.into_iter().find(|f| f.models().contains(&model))
    }

    /// Every family's models, for messages: "`full`, `reduced` (planar), `full-3d` (3-D) or `multirotor` (multirotor)".
    pub fn model_list() -> String {
        let parts: Vec<String> = Family::ALL
            .iter()
            .map(|f| {
                let m: Vec<String> = f.models().iter().map(|m| format!("`{m}`")).collect();
                format!("{} ({})", m.join(", "), f.label())
            })
            .collect();
        match parts.split_last() {
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        }
    }

    /// The family of a scenario table: its `[plant] model` (none: planar). An unknown model (or
    /// one that is not a string) is an error naming every family's models.
    pub fn of_table(table: &toml::Table) -> Result<Family, KeyError> {
        let Some(model) = table.get("plant").and_then(|p| p.as_table()).and_then(|p| p.get("model")) else {
            return Ok(Family::Planar);
        };
        let name = model.as_str();
        if let Some(f) = name.and_then(Family::of_model) {
            return Ok(f);
        }
        let all: Vec<&str> = Family::ALL.iter().flat_map(|f| f.models().iter().copied()).collect();
        let near = name.and_then(|n| nearest(n, &all)).map(|n| format!("; did you mean `{n}`?")).unwrap_or_default();
        Err(KeyError {
            key: "plant.model".into(),
            value: model.to_string(),
            allowed: format!("a plant family's model: {}{near}", Family::model_list()),
            location: None,
        })
    }

    /// The family of scenario text (as [`Family::of_table`]; text that is not TOML is planar, so
    /// that the planar parser reports the syntax error), the error at its line and column.
    pub fn of_text(text: &str) -> Result<Family, KeyError> {
        let Ok(table) = text.parse::<toml::Table>() else { return Ok(Family::Planar) };
        Family::of_table(&table).map_err(|e| KeyError { location: locate(text, &e.key), ..e })
    }

    /// [`Family::of_text`] as a scenario error of `origin`.
    pub fn read(text: &str, origin: &str) -> Result<Family, ScenarioError> {
        Family::of_text(text).map_err(|e| ScenarioError::Invalid { path: origin.to_string(), errors: vec![e] })
    }
}

/// A family's validated scenario: its file type and the validation that builds it. The text,
/// table and path entry points (`parse_text`, `read_path`, `table_text`) are written once.
pub trait FamilyScenario: Sized {
    /// The family.
    const FAMILY: Family;
    /// The file as written.
    type File: DeserializeOwned;
    /// Validate a parsed file and build the runtime types; every problem found.
    fn from_file(file: Self::File, default_name: &str) -> Result<Self, Vec<KeyError>>;
    /// [`FamilyScenario::from_file`] for a file read from `origin` (a family whose files name
    /// other files, as the multirotor's URDF, finds them from there).
    fn from_file_at(file: Self::File, default_name: &str, origin: &str) -> Result<Self, Vec<KeyError>> {
        let _ = origin;
        Self::from_file(file, default_name)
    }
}

/// A parse error and the dotted key it is about (when there is one), for the family hints of
/// [`crate::AnyScenario`].
pub(crate) type Failed = (ScenarioError, Option<String>);

/// Parse and validate `text` as family `S`: a text whose `[plant] model` names another family
/// says which; the parser's errors name the line, column and key; validation errors are sorted in
/// file order, problems with defaults last.
pub(crate) fn parse_text<S: FamilyScenario>(text: &str, origin: &str, default_name: &str) -> Result<S, Failed> {
    let path = || origin.to_string();
    let family = Family::read(text, origin).map_err(|e| (e, Some("plant.model".to_string())))?;
    if family != S::FAMILY {
        let message = format!(
            "this is a {} scenario (`[plant] model` {}), not a {} one: load it with aeroarm_sim::AnyScenario, which \
             reads `plant.model` (as `aeroarm run` does)",
            family.label(),
            match family {
                Family::Planar => "unset or \"full\" / \"reduced\"".to_string(),
                f => format!("= \"{}\"", f.models()[0]),
            },
            S::FAMILY.label(),
        );
        return Err((ScenarioError::Parse { path: path(), message }, None));
    }
    let file: S::File = strict::from_str(text)
        .map_err(|(e, key)| (ScenarioError::Parse { path: path(), message: toml_error_message(text, &e) }, key))?;
    S::from_file_at(file, default_name, origin).map_err(|mut errors| {
        for e in &mut errors {
            e.location = locate(text, &e.key);
        }
        errors.sort_by_key(|e| e.location.unwrap_or((usize::MAX, 0)));
        (ScenarioError::Invalid { path: path(), errors }, None)
    })
}

/// `load(path)` and `from_table(table, origin, default_name)` of a scenario type with a
/// `parse(text, origin, default_name)`: read the file (its stem the default name) or write the
/// table out (so that errors name a line and column of that text), then parse. `$what` says
/// which scenarios (`"a scenario"`, `"a 3-D scenario"`, ...). One body for every family.
macro_rules! load_and_from_table {
    ($what:literal) => {
        #[doc = concat!("Read, parse and validate ", $what, " file.")]
        pub fn load(path: &std::path::Path) -> Result<Self, $crate::scenario::ScenarioError> {
            let (text, stem) = $crate::scenario::read_path(path)?;
            Self::parse(&text, &path.display().to_string(), &stem)
        }

        #[doc = concat!(
                            "Parse and validate ", $what, " built as a TOML table (a base with `set_dotted` or ",
                            "`merge_table` applied). The table is written out and parsed, so that errors name a ",
                            "line and column of that text, as for a file."
                        )]
        pub fn from_table(
            table: &toml::Table,
            origin: &str,
            default_name: &str,
        ) -> Result<Self, $crate::scenario::ScenarioError> {
            Self::parse(&$crate::scenario::table_text(table, origin)?, origin, default_name)
        }
    };
}
pub(crate) use load_and_from_table;

/// Read `path` as text, and its stem (the default name).
pub(crate) fn read_path(path: &Path) -> Result<(String, String), ScenarioError> {
    let text = std::fs::read_to_string(path)
        .map_err(|source| ScenarioError::Io { path: path.display().to_string(), source })?;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    Ok((text, stem))
}

/// Write a scenario table out as text (so that errors name a line and column of it).
pub(crate) fn table_text(table: &toml::Table, origin: &str) -> Result<String, ScenarioError> {
    toml::to_string(table).map_err(|e| ScenarioError::Parse { path: origin.to_string(), message: e.to_string() })
}
