//! `aeroarm check`: the design conditions of a scenario of any family, as an aligned table with
//! margins and a plain-language verdict, or as JSON. The conditions are pure functions of the core
//! (`aeroarm_core::conditions` and each family's), their verdict, notes and printed form for a
//! scenario are `aeroarm_sim::family_check`'s one report; this module only adds where the
//! scenario came from and the exit status.

use crate::error::CliError;
use aeroarm_sim::family_check::FamilyReport;
use aeroarm_sim::AnyScenario;
use serde_json::Value;

/// Everything `aeroarm check` reports for one scenario: the library's report, and where it came
/// from.
pub struct Check {
    /// The conditions, the verdict, the notes and the family's design numbers.
    pub report: FamilyReport,
    /// Scenario name.
    pub name: String,
    /// Where it came from.
    pub origin: String,
}

impl Check {
    /// Evaluate the design conditions of a loaded scenario of any family.
    pub fn of(scn: &AnyScenario, origin: &str) -> Self {
        Self { report: FamilyReport::of(scn), name: scn.name().to_string(), origin: origin.to_string() }
    }

    /// The exit status the verdict asks for: 0, or [`CliError::ConditionsFail`]'s when some
    /// condition fails.
    pub fn exit_status(&self) -> u8 {
        if self.report.verdict.passes() {
            0
        } else {
            CliError::ConditionsFail.exit_code()
        }
    }

    /// The human-readable report.
    pub fn text(&self) -> String {
        self.report.text(&self.name, &self.origin, self.exit_status())
    }

    /// The machine-readable report.
    pub fn json(&self) -> Value {
        self.report.json(&self.name, &self.origin, self.exit_status())
    }
}
