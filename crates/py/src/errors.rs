//! `aeroarm.ScenarioError`: a `ValueError` with the CLI's message and the offending key, line
//! and column as attributes.

use aeroarm_sim::scenario::ScenarioError as RustError;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

pyo3::create_exception!(
    _native,
    ScenarioError,
    PyValueError,
    "A scenario (or campaign) that cannot be loaded: the message is the one `aeroarm` prints; `key`, `line` and `column` locate the first problem (None where unknown), `errors` lists every problem as dicts."
);

/// `line N, column M` in a parser message (the toml crate's `TOML parse error at line N, column M`).
fn line_column(message: &str) -> Option<(usize, usize)> {
    let at = message.find("line ")?;
    let rest = &message[at + 5..];
    let (line, rest) = rest.split_once(',')?;
    let rest = rest.trim_start().strip_prefix("column ")?;
    let col: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
    Some((line.trim().parse().ok()?, col.parse().ok()?))
}

/// The key a parser message names: `unknown key `K` in [S]` (the did-you-mean hint), `unknown
/// field `K``, `missing field `K``.
fn parse_key(message: &str) -> Option<String> {
    if let Some(i) = message.find("unknown key `") {
        let rest = &message[i + 13..];
        let (name, rest) = rest.split_once('`')?;
        if let Some(j) = rest.find("in [") {
            let section = rest[j + 4..].split(']').next()?;
            return Some(format!("{section}.{name}"));
        }
        return Some(name.to_string());
    }
    for p in ["unknown field `", "missing field `", "unknown variant `"] {
        if let Some(i) = message.find(p) {
            return message[i + p.len()..].split('`').next().map(String::from);
        }
    }
    None
}

/// One problem as (key, line, column, message).
type Problem = (Option<String>, Option<usize>, Option<usize>, String);

/// The `[table]` header in force at 1-based `line` of TOML `text` (empty at the top level).
fn section_at_line(text: &str, line: usize) -> String {
    let mut section = String::new();
    for l in text.lines().take(line.saturating_sub(1)) {
        let l = l.trim();
        if l.starts_with('[') {
            section = l.trim_start_matches('[').split(']').next().unwrap_or("").trim().to_string();
        }
    }
    section
}

fn problems(e: &RustError, text: Option<&str>) -> Vec<Problem> {
    match e {
        RustError::Io { .. } => vec![(None, None, None, e.to_string())],
        RustError::Parse { message, .. } => {
            let lc = line_column(message);
            let mut key = parse_key(message);
            // a bare key (no did-you-mean hint): qualify it with the table it is in
            if let (Some(k), Some(text), Some((line, _))) = (&key, text, lc) {
                if !k.contains('.') {
                    let section = section_at_line(text, line);
                    if !section.is_empty() {
                        key = Some(format!("{section}.{k}"));
                    }
                }
            }
            vec![(key, lc.map(|x| x.0), lc.map(|x| x.1), message.clone())]
        }
        RustError::Invalid { errors, .. } => errors
            .iter()
            .map(|k| (Some(k.key.clone()), k.location.map(|l| l.0), k.location.map(|l| l.1), k.to_string()))
            .collect(),
    }
}

/// The Python exception for a scenario error.
pub fn scenario_error(py: Python<'_>, e: &RustError) -> PyErr {
    scenario_error_in(py, e, None)
}

/// The Python exception for a scenario error in `text` (which locates bare keys' tables).
pub fn scenario_error_in(py: Python<'_>, e: &RustError, text: Option<&str>) -> PyErr {
    let err = ScenarioError::new_err(e.to_string());
    let set = || -> PyResult<()> {
        let v = err.value(py);
        let all = problems(e, text);
        let first = all.first().cloned().unwrap_or((None, None, None, String::new()));
        v.setattr("key", first.0)?;
        v.setattr("line", first.1)?;
        v.setattr("column", first.2)?;
        let list = pyo3::types::PyList::empty(py);
        for (key, line, column, message) in all {
            let d = PyDict::new(py);
            d.set_item("key", key)?;
            d.set_item("line", line)?;
            d.set_item("column", column)?;
            d.set_item("message", message)?;
            list.append(d)?;
        }
        v.setattr("errors", list)?;
        Ok(())
    };
    match set() {
        Ok(()) => err,
        Err(other) => other,
    }
}

/// A `ScenarioError` with a message only (campaign problems, which name their key in the text).
pub fn plain_scenario_error(py: Python<'_>, message: String) -> PyErr {
    let err = ScenarioError::new_err(message.clone());
    let v = err.value(py);
    let key = parse_key(&message);
    let lc = line_column(&message);
    let _ = v.setattr("key", key);
    let _ = v.setattr("line", lc.map(|x| x.0));
    let _ = v.setattr("column", lc.map(|x| x.1));
    let _ = v.setattr("errors", pyo3::types::PyList::empty(py));
    err
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locations_and_keys_are_read_from_parser_messages() {
        assert_eq!(line_column("TOML parse error at line 3, column 12\n  |"), Some((3, 12)));
        assert_eq!(line_column("no location"), None);
        assert_eq!(
            parse_key("unknown field `stifness`, expected ...\nunknown key `stifness` in [contact]; did you mean `stiffness`?"),
            Some("contact.stifness".into())
        );
        assert_eq!(parse_key("unknown field `nope`, expected one of `a`"), Some("nope".into()));
        assert_eq!(parse_key("something else"), None);
        assert_eq!(section_at_line("a = 1\n[plant]\nx = 2\n[controller.model]\ny = 3\n", 5), "controller.model");
        assert_eq!(section_at_line("a = 1\n", 1), "");
    }
}
