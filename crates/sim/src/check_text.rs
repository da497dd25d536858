//! What every family's `aeroarm check` is made of: a condition evaluated
//! ([`ConditionResult`]), the verdict ([`Verdict`]), and how they print (numbers, the
//! conditions' table, the verdict line). The one report of every family
//! (`family_check::FamilyReport`) prints its text and JSON from these; the families' checks
//! (`check`, `spatial::check`, `family_check`) stand above this module, which imports none of
//! them.

use aeroarm_core::conditions::Condition;
use serde::Serialize;
use std::fmt::Write as _;

/// One design condition, evaluated: the inequality `value relation limit` and its margin.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConditionResult {
    /// Stable identifier (`eq10_first`, `eq23_together`, ...).
    pub id: &'static str,
    /// Which group of the paper it belongs to (`(10)`, `(23)`, `Prop. 1`, ...).
    pub group: &'static str,
    /// Short description.
    pub name: &'static str,
    /// The inequality as written in the paper.
    pub equation: &'static str,
    /// The left-hand side.
    pub value: f64,
    /// `<` or `<=`.
    pub relation: &'static str,
    /// The right-hand side.
    pub limit: f64,
    /// Unit of value and limit (empty: none).
    pub unit: &'static str,
    /// Whether the inequality holds.
    pub holds: bool,
    /// `limit / value` (> 1 with room to spare).
    pub margin_ratio: f64,
    /// `limit - value` (> 0 with room to spare).
    pub margin_difference: f64,
}

impl From<&Condition> for ConditionResult {
    fn from(c: &Condition) -> Self {
        let q = c.inequality;
        Self {
            id: c.id,
            group: c.group.label(),
            name: c.name,
            equation: c.equation,
            value: q.value,
            relation: q.relation.symbol(),
            limit: q.limit,
            unit: c.unit,
            holds: q.holds(),
            margin_ratio: q.ratio(),
            margin_difference: q.difference(),
        }
    }
}

/// What the conditions say about a scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Verdict {
    /// Every condition holds.
    AllHold,
    /// These conditions (ids) fail. They are sufficient, not necessary.
    Fails {
        /// The ids of the failing conditions, in report order.
        conditions: Vec<&'static str>,
    },
    /// The conditions are about gains the scenario does not use.
    NotApplicable {
        /// Why.
        reason: String,
    },
}

impl Verdict {
    /// The verdict of a family's conditions: not applicable (`not_applicable`, the reason: the
    /// scenario uses none of the gains), every condition holds (`all_hold`), or the ids of those
    /// that fail.
    pub fn of(not_applicable: Option<&str>, all_hold: bool, conditions: &[ConditionResult]) -> Self {
        if let Some(reason) = not_applicable {
            Verdict::NotApplicable { reason: reason.to_string() }
        } else if all_hold {
            Verdict::AllHold
        } else {
            Verdict::Fails { conditions: conditions.iter().filter(|c| !c.holds).map(|c| c.id).collect() }
        }
    }

    /// Whether nothing is wrong with the gains as far as the conditions can tell (every
    /// condition holds, or none applies).
    pub fn passes(&self) -> bool {
        !matches!(self, Verdict::Fails { .. })
    }
}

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
pub(crate) fn table(conditions: &[ConditionResult]) -> String {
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
