//! How `aeroarm check` prints the one report of every family ([`FamilyReport`]): one text and
//! one JSON, whatever the family. A family gives its design numbers as lines (above and below the
//! conditions' table), its verdict in words and its JSON fields; the title, the table, the
//! verdict line, the notes, the exit status and the common JSON keys are written here, once.

use crate::check::{ConditionResult, Verdict};
use crate::family_check::FamilyReport;
use serde_json::{json, Value};
use std::fmt::Write as _;

/// A number with about four significant digits, trailing zeros trimmed.
pub fn num(x: f64) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-4..6).contains(&mag) {
        return format!("{x:.3e}");
    }
    let decimals = (3 - mag).max(0) as usize;
    let s = format!("{x:.decimals$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

fn with_unit(x: f64, unit: &str) -> String {
    if unit.is_empty() {
        num(x)
    } else {
        format!("{} {unit}", num(x))
    }
}

fn signed(x: f64, unit: &str) -> String {
    let s = with_unit(x, unit);
    if x > 0.0 && x.is_finite() {
        format!("+{s}")
    } else {
        s
    }
}

/// The first line of a verdict in words: how many of the `n` conditions hold or fail (with their
/// ids when `ids`), or why none applies (`tail` closes that sentence).
pub fn verdict_head(n: usize, verdict: &Verdict, ids: bool, tail: &str) -> String {
    match verdict {
        Verdict::AllHold => format!("all {n} conditions hold."),
        Verdict::Fails { conditions } if ids => {
            format!("{} of {n} conditions fail: {}.", conditions.len(), conditions.join(", "))
        }
        Verdict::Fails { conditions } => format!("{} of {n} conditions fail.", conditions.len()),
        Verdict::NotApplicable { reason } => format!("not applicable: {reason}{tail}."),
    }
}

/// The conditions as an aligned table (one line each: group, name, equation, value, limit, ratio,
/// difference, OK/FAIL).
fn table(conditions: &[ConditionResult]) -> String {
    let mut o = String::new();
    let header = ["", "condition", "equation", "value", "limit", "ratio", "diff", ""];
    let mut rows: Vec<[String; 8]> = vec![header.map(String::from)];
    for c in conditions {
        rows.push([
            c.group.to_string(),
            c.name.to_string(),
            c.equation.to_string(),
            with_unit(c.value, c.unit),
            with_unit(c.limit, c.unit),
            if !c.margin_ratio.is_finite() { "-".to_string() } else { format!("{}x", num(c.margin_ratio)) },
            signed(c.margin_difference, c.unit),
            if c.holds { "OK".to_string() } else { "FAIL".to_string() },
        ]);
    }
    let mut width = [0usize; 8];
    for row in &rows {
        for (w, cell) in width.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    for row in &rows {
        let mut line = String::from(" ");
        for (k, cell) in row.iter().enumerate() {
            let pad = width[k] - cell.chars().count();
            line.push(' ');
            if (3..=6).contains(&k) {
                line.push_str(&" ".repeat(pad));
                line.push_str(cell);
            } else {
                line.push_str(cell);
                line.push_str(&" ".repeat(pad));
            }
            line.push(' ');
        }
        let _ = writeln!(o, "{}", line.trim_end());
    }
    o
}

impl FamilyReport {
    /// The human-readable report of scenario `name` read from `origin`, closing with the exit
    /// status the command gives (`exit_status`): the title (the planar report, the paper's, is
    /// untagged; the others name their family), the design numbers, the conditions' table, the
    /// family's lines below it, the verdict and its items, the notes.
    pub fn text(&self, name: &str, origin: &str, exit_status: u8) -> String {
        let mut o = String::new();
        let tag = if self.family == "planar" { String::new() } else { format!(" ({})", self.family) };
        let _ = writeln!(o, "aeroarm check{tag}: {name} ({origin})");
        for line in &self.inputs {
            let _ = writeln!(o, "  {line}");
        }
        o.push('\n');
        o.push_str(&table(&self.conditions));
        o.push('\n');
        for line in &self.details {
            let _ = writeln!(o, "  {line}");
        }
        if !self.details.is_empty() {
            o.push('\n');
        }
        let (head, items) = self.verdict_text.split_first().map_or(("", &[][..]), |(h, i)| (h.as_str(), i));
        let _ = writeln!(o, "verdict: {head}");
        for line in items {
            let _ = writeln!(o, "  - {line}");
        }
        for n in &self.notes {
            let _ = writeln!(o, "note: {n}");
        }
        let meaning = match self.verdict {
            Verdict::AllHold => "all hold",
            Verdict::Fails { .. } => "some condition fails",
            Verdict::NotApplicable { .. } => "not applicable",
        };
        let _ = writeln!(o, "exit status: {exit_status} ({meaning})");
        o
    }

    /// The machine-readable report: the keys every family has (`scenario`, `file`, `all_hold`,
    /// `outcome`, `exit_status`, `failed`, `conditions`, `notes`) and the family's own.
    pub fn json(&self, name: &str, origin: &str, exit_status: u8) -> Value {
        let failed: Vec<&str> = self.conditions.iter().filter(|c| !c.holds).map(|c| c.id).collect();
        let mut j = json!({
            "scenario": name,
            "file": origin,
            "all_hold": self.all_hold,
            "outcome": self.verdict,
            "exit_status": exit_status,
            "failed": failed,
            "conditions": self.conditions,
            "notes": self.notes,
        });
        if let Value::Object(map) = &mut j {
            map.extend(self.json.iter().map(|(k, v)| (k.clone(), v.clone())));
        }
        j
    }
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn numbers_have_four_significant_digits() {
        assert_eq!(num(31.819805), "31.82");
        assert_eq!(num(0.07860), "0.0786");
        assert_eq!(num(1.25), "1.25");
        assert_eq!(num(1.0416667), "1.042");
        assert_eq!(num(-3.5532), "-3.553");
        assert_eq!(num(17.658), "17.66");
        assert_eq!(num(150.0), "150");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(f64::INFINITY), "inf");
        assert_eq!(num(2.5e-7), "2.500e-7");
    }
}
