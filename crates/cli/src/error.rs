//! The one error type of the commands, and the one table of exit codes (README, docs/hardening.md).

use aeroarm_sim::runner::StopKind;

/// Why a command did not succeed. `main` prints the message (if any) and exits with
/// [`CliError::exit_code`].
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input: a scenario, a sweep, arguments, a run directory, or an output directory that
    /// is not aeroarm's.
    #[error("{0}")]
    Input(String),
    /// An I/O error writing (or drawing) results.
    #[error("{0}")]
    Io(String),
    /// `aeroarm check`: some design condition fails (the report is already on stdout).
    #[error("some condition fails")]
    ConditionsFail,
    /// SIGINT: the command stopped (already reported on stderr in one line); exit 130.
    #[error("interrupted")]
    Interrupted,
    /// The run stopped early (already reported on stderr and in summary.json).
    #[error("the run stopped early: {}", .0.as_str())]
    Stopped(StopKind),
    /// `aeroarm serve`: the external controller's command did not come in time (the message
    /// says which sample, how long, where the rows are); exit 7.
    #[error("{0}")]
    Timeout(String),
}

impl CliError {
    /// The process exit code: 0 ok (not an error); 1 a condition fails; 2 bad input; 3 diverged;
    /// 4 crashed; 5 left the envelope; 6 an I/O error; 7 the lockstep peer timed out or went away
    /// (`aeroarm serve`, `aeroarm px4`); 130 interrupted by SIGINT.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::ConditionsFail => 1,
            CliError::Input(_) => 2,
            CliError::Stopped(StopKind::Diverged) => 3,
            CliError::Stopped(StopKind::Crashed) => 4,
            CliError::Stopped(StopKind::Limit) => 5,
            CliError::Stopped(StopKind::Disconnected) => 7,
            CliError::Io(_) => 6,
            CliError::Timeout(_) => 7,
            CliError::Interrupted => crate::interrupt::EXIT_CODE,
        }
    }

    /// Whether the command has already said what happened (then `main` prints nothing more).
    pub fn reported(&self) -> bool {
        matches!(self, CliError::ConditionsFail | CliError::Stopped(_) | CliError::Interrupted)
    }
}

impl From<aeroarm_sim::scenario::ScenarioError> for CliError {
    fn from(e: aeroarm_sim::scenario::ScenarioError) -> Self {
        CliError::Input(e.to_string())
    }
}

impl From<aeroarm_sweep::SweepError> for CliError {
    fn from(e: aeroarm_sweep::SweepError) -> Self {
        CliError::Input(e.to_string())
    }
}

impl From<std::io::Error> for CliError {
    fn from(e: std::io::Error) -> Self {
        CliError::Io(e.to_string())
    }
}

impl From<crate::view::ViewError> for CliError {
    fn from(e: crate::view::ViewError) -> Self {
        match e {
            crate::view::ViewError::Input(_) => CliError::Input(e.to_string()),
            crate::view::ViewError::Io { .. } => CliError::Io(e.to_string()),
        }
    }
}

impl From<aeroarm_io::outdir::DirError> for CliError {
    fn from(e: aeroarm_io::outdir::DirError) -> Self {
        match e {
            aeroarm_io::outdir::DirError::NotOurs(..)
            | aeroarm_io::outdir::DirError::NotADir(..)
            | aeroarm_io::outdir::DirError::OtherKind { .. } => CliError::Input(e.to_string()),
            aeroarm_io::outdir::DirError::Io(..) => CliError::Io(e.to_string()),
        }
    }
}

/// Reading run directories and computing comparison metrics: their content is the input.
impl From<aeroarm_plot::PlotError> for CliError {
    fn from(e: aeroarm_plot::PlotError) -> Self {
        CliError::Input(e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exit_codes_are_the_documented_ones() {
        assert_eq!(CliError::ConditionsFail.exit_code(), 1);
        assert_eq!(CliError::Input(String::new()).exit_code(), 2);
        assert_eq!(CliError::Stopped(StopKind::Diverged).exit_code(), 3);
        assert_eq!(CliError::Stopped(StopKind::Crashed).exit_code(), 4);
        assert_eq!(CliError::Stopped(StopKind::Limit).exit_code(), 5);
        assert_eq!(CliError::Stopped(StopKind::Disconnected).exit_code(), 7);
        assert_eq!(CliError::Io(String::new()).exit_code(), 6);
        assert_eq!(CliError::Interrupted.exit_code(), 130);
    }
}
