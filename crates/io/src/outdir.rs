//! The output directory of a result: the marker that says aeroarm wrote it (and which kind of
//! result it holds), the check that a new result may go there, and the cleaning of an earlier
//! result of the same kind (docs/hardening.md). The CLI's `run`, `sweep`, `merge` and `compare`
//! and the Python package's `Run.save` go through it.

use std::path::{Path, PathBuf};

/// The marker that says a directory holds aeroarm results, and of which [`Kind`] (its first line
/// is `kind: run`, `kind: sweep` or `kind: compare`). A new result of the same kind may replace it.
pub const MARKER: &str = ".aeroarm-output";

/// The kind of result a directory holds: a result of one kind never replaces another's without
/// `--force`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `aeroarm run` (also each run's subdirectory of a compare).
    Run,
    /// `aeroarm sweep` or `aeroarm merge`.
    Sweep,
    /// `aeroarm compare` (the top directory).
    Compare,
    /// `aeroarm bench`.
    Bench,
}

impl Kind {
    /// The word in the marker and in messages.
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Run => "run",
            Kind::Sweep => "sweep",
            Kind::Compare => "compare",
            Kind::Bench => "bench",
        }
    }

    fn parse(s: &str) -> Option<Kind> {
        [Kind::Run, Kind::Sweep, Kind::Compare, Kind::Bench].into_iter().find(|k| k.as_str() == s)
    }

    /// The kind a set of result file names shows (for markers written before kinds were
    /// recorded): trajectory.csv is a run's, runs.csv a sweep's, compare.md/json a compare's.
    fn of_files(names: &[String]) -> Option<Kind> {
        let has = |n: &str| names.iter().any(|x| x == n || x.strip_suffix(".partial") == Some(n));
        if has("trajectory.csv") || has("view.html") {
            Some(Kind::Run)
        } else if has("runs.csv") || has("sweep.json") {
            Some(Kind::Sweep)
        } else if has("compare.md") || has("compare.json") {
            Some(Kind::Compare)
        } else if has("results.csv") || has("results.json") {
            Some(Kind::Bench)
        } else {
            None
        }
    }
}

/// Why an output directory cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum DirError {
    /// It holds a file of an output's name that aeroarm did not write.
    #[error("output directory {} already holds {} which aeroarm did not write (no {MARKER} marker); choose another --out or pass --force to replace it", .0.display(), .1)]
    NotOurs(PathBuf, String),
    /// It holds aeroarm results of another kind.
    #[error("output directory {} holds the result of {found} (its {MARKER} marker{how}); aeroarm {} would replace it: choose another --out or pass --force to replace it", .dir.display(), .wanted.as_str())]
    OtherKind {
        /// the directory
        dir: PathBuf,
        /// what it holds: `an aeroarm run`, `an aeroarm result of unknown kind`...
        found: String,
        /// how the kind was found
        how: String,
        /// the kind of the new result
        wanted: Kind,
    },
    /// It is an existing file, not a directory.
    #[error("--out {}: a file is there, not a directory; choose a directory (it is created if missing)", .0.display())]
    NotADir(PathBuf),
    /// It cannot be created or cleaned.
    #[error("cannot prepare output directory {}: {}", .0.display(), .1)]
    Io(PathBuf, std::io::Error),
}

/// Whether a file name is one of the outputs a run writes.
fn is_result_name(name: &str) -> bool {
    let ext = Path::new(name).extension().and_then(|e| e.to_str()).unwrap_or("");
    matches!(
        name,
        "trajectory.csv"
            | "trajectory.mcap"
            | "metadata.yaml"
            | "summary.json"
            | "view.html"
            | "runs.csv"
            | "compare.md"
            | "compare.json"
            | "results.csv"
            | "results.md"
            | "results.json"
            | "tuning.csv"
    ) || name.ends_with(".partial")
        || matches!(ext, "png" | "svg" | "gif")
}

/// The output-named files in `dir` (see `is_result_name`).
fn result_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut results = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let p = entry?.path();
        if p.is_file() && p.file_name().and_then(|n| n.to_str()).is_some_and(is_result_name) {
            results.push(p);
        }
    }
    results.sort();
    Ok(results)
}

/// Check that a result of `kind` may be written into `dir` (which may not exist): it holds no
/// output-named file aeroarm did not write, and no aeroarm result of another kind, unless
/// `force`. A marker without a kind (older aeroarm) counts as the kind its files show; when
/// they show none, as the wanted kind. Returns the output-named files found.
pub fn check_dir(dir: &Path, kind: Kind, force: bool) -> Result<Vec<PathBuf>, DirError> {
    let io = |e| DirError::Io(dir.to_path_buf(), e);
    if !dir.exists() {
        return Ok(Vec::new());
    }
    if !dir.is_dir() {
        return Err(DirError::NotADir(dir.to_path_buf()));
    }
    let results = result_files(dir).map_err(io)?;
    if force {
        return Ok(results);
    }
    let marker = match std::fs::read_to_string(dir.join(MARKER)) {
        Ok(t) => Some(t),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(io(e)),
    };
    let Some(marker) = marker else {
        if let Some(p) = results.first() {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            return Err(DirError::NotOurs(dir.to_path_buf(), name));
        }
        return Ok(results);
    };
    let recorded = marker.lines().next().and_then(|l| l.strip_prefix("kind:")).map(str::trim);
    let names: Vec<String> =
        results.iter().filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned())).collect();
    let (found, how) = match recorded {
        Some(k) => match Kind::parse(k) {
            Some(f) => (Some(f), format!(" says `kind: {k}`")),
            None => (None, format!(" says `kind: {k}`, a kind this aeroarm does not know")),
        },
        None => match Kind::of_files(&names) {
            Some(f) => (Some(f), format!(" records no kind; its files are a {}'s", f.as_str())),
            None => (Some(kind), String::new()),
        },
    };
    match found {
        Some(f) if f == kind => Ok(results),
        _ => Err(DirError::OtherKind {
            dir: dir.to_path_buf(),
            found: found.map_or("an aeroarm result of unknown kind".into(), |f| format!("`aeroarm {}`", f.as_str())),
            how,
            wanted: kind,
        }),
    }
}

/// Make `dir` ready for a new result of `kind`. Files of other names (a scenario kept next to
/// its results, say) are never touched. Output files of an earlier aeroarm result of the same
/// kind are removed, summary.json first so that nothing stale looks complete; output-named files
/// that aeroarm did not write, and results of another kind, are never replaced unless `force`
/// ([`check_dir`]).
pub fn prepare_dir(dir: &Path, kind: Kind, force: bool) -> Result<(), DirError> {
    let io = |e| DirError::Io(dir.to_path_buf(), e);
    let mut results = check_dir(dir, kind, force)?;
    std::fs::create_dir_all(dir).map_err(io)?;
    results.sort_by_key(|p| !p.ends_with("summary.json"));
    for p in &results {
        std::fs::remove_file(p).map_err(io)?;
    }
    write_marker(dir, kind)
}

/// Write `dir`'s marker for a result of `kind`.
pub fn write_marker(dir: &Path, kind: Kind) -> Result<(), DirError> {
    let text = format!(
        "kind: {k}\nThis directory holds the output of `aeroarm {k}`; a new `aeroarm {k}` replaces it, other commands refuse it without --force.\n",
        k = kind.as_str()
    );
    std::fs::write(dir.join(MARKER), text).map_err(|e| DirError::Io(dir.to_path_buf(), e))
}
