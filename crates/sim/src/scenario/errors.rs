//! Errors: one problem with one key, where it is in the file, and the parser's messages with
//! a did-you-mean line.

use super::*;

/// One problem with one key.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyError {
    /// Dotted key, e.g. `plant.uav_mass`, `initial.q[2]`.
    pub key: String,
    /// The offending value.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
    /// Line and column (1-based) of the value in the file; `None` when the key is not in the file
    /// (its default, or a combination of keys, is at fault).
    pub location: Option<(usize, usize)>,
}

impl fmt::Display for KeyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.location {
            Some((line, col)) => write!(f, "line {line}, column {col}: ")?,
            None => write!(f, "(not set in the file, default used): ")?,
        }
        write!(f, "{} = {}: {}", self.key, self.value, self.allowed)
    }
}

/// Find the line and column of a dotted key path (`a.b[2][0].c`) in TOML text.
pub(crate) fn locate(text: &str, key: &str) -> Option<(usize, usize)> {
    let doc = toml_edit::ImDocument::parse(text).ok()?;
    let mut item: &toml_edit::Item = doc.as_item();
    let mut value: Option<&toml_edit::Value> = None;
    let mut span = None;
    for part in key.split('.') {
        let (name, indices) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            match value {
                None => {
                    let (k, it) = item.as_table_like()?.get_key_value(name)?;
                    span = k.span();
                    item = it;
                    value = it.as_value();
                }
                Some(v) => {
                    let (k, v2) = v.as_inline_table()?.get_key_value(name)?;
                    span = k.span();
                    value = Some(v2.as_value()?);
                }
            }
            span = value.and_then(|v| v.span()).or(span);
        }
        for idx in indices.split(['[', ']']).filter(|s| !s.is_empty()) {
            let i: usize = idx.parse().ok()?;
            let v = value?.as_array()?.get(i)?;
            span = v.span().or(span);
            value = Some(v);
        }
    }
    let start = span?.start;
    let before = &text[..start.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Some((line, col))
}

/// The message of a TOML parse error of `text`: the parser's (line, column, caret and serde's
/// text), and for an unknown key or variant one more line naming its section and the nearest
/// allowed name, e.g. "unknown key `stifness` in `[contact]`; did you mean `stiffness`?".
pub fn toml_error_message(text: &str, e: &toml::de::Error) -> String {
    let message = e.to_string().trim_end().to_string();
    match did_you_mean(text, e) {
        Some(hint) => format!("{message}\n{hint}"),
        None => message,
    }
}

/// "unknown key `K` in [SECTION]; did you mean `NEAR`?" for serde's "unknown field `K`, expected
/// ..." (or variant), when an allowed name is within a small edit distance of `K`.
fn did_you_mean(text: &str, e: &toml::de::Error) -> Option<String> {
    let m = e.message();
    let (what, rest) = if let Some(r) = m.strip_prefix("unknown field `") {
        ("key", r)
    } else {
        ("value", m.strip_prefix("unknown variant `")?)
    };
    let (name, expected) = rest.split_once('`')?;
    let allowed: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    let near = nearest(name, &allowed)?;
    if what == "value" {
        return Some(format!("unknown value `{name}`; did you mean `{near}`?"));
    }
    let section = e.span().map(|s| section_at(text, s.start)).unwrap_or_default();
    let place = if section.is_empty() { "at the top level".to_string() } else { format!("in [{section}]") };
    Some(format!("unknown key `{name}` {place}; did you mean `{near}`?"))
}

/// The table a byte offset of TOML text is in: the last `[header]` (or `[[header]]`) before its
/// line; when the offset is on a header line itself, that header's parent.
fn section_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let header = |l: &str| {
        let l = l.trim();
        l.starts_with('[').then(|| l.trim_start_matches('[').split(']').next().unwrap_or("").trim().to_string())
    };
    let line_end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    if let Some(h) = header(&text[line_start..line_end]) {
        return h.rsplit_once('.').map_or(String::new(), |(parent, _)| parent.trim().to_string());
    }
    text[..line_start].lines().rev().find_map(header).unwrap_or_default()
}

/// The allowed name nearest to `name` by edit distance, if it is close: at most 2 edits, and
/// fewer than half of `name`'s characters.
pub(crate) fn nearest<'a>(name: &str, allowed: &[&'a str]) -> Option<&'a str> {
    let (d, best) = allowed.iter().map(|a| (levenshtein(name, a), *a)).min_by_key(|(d, _)| *d)?;
    (d > 0 && d <= 2 && 2 * d < name.chars().count()).then_some(best)
}

/// Edit distance (insertions, deletions, substitutions) between two strings, by characters.
pub fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (diag + usize::from(ca != *cb)).min(row[j] + 1).min(row[j + 1] + 1);
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario {path}: {source}")]
    Io {
        /// path
        path: String,
        /// cause
        source: std::io::Error,
    },
    /// TOML syntax, a wrong type, a missing required key or an unknown key.
    #[error("{path}: {message}")]
    Parse {
        /// path
        path: String,
        /// the parser's message (names the line, column and key)
        message: String,
    },
    /// Values out of their allowed ranges.
    #[error("{path}: invalid scenario:\n{}", .errors.iter().map(|e| format!("  - {e}")).collect::<Vec<_>>().join("\n"))]
    Invalid {
        /// path
        path: String,
        /// every problem found
        errors: Vec<KeyError>,
    },
}
