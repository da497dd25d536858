//! A finished run as its output directory holds it: `trajectory.csv` (columns by name) and the
//! few facts of `summary.json` that figures and comparisons need.

use crate::PlotError;
use std::path::Path;

/// The columns of `trajectory.csv`, stored column-major and looked up by header name.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl Trajectory {
    /// Parse CSV text: a header row of names, then rows of numbers (`NaN`, `inf` allowed).
    /// `origin` names the source in error messages.
    pub fn parse(text: &str, origin: &str) -> Result<Self, PlotError> {
        let bad = |message: String| PlotError::Data { origin: origin.to_string(), message };
        let mut lines = text.lines();
        let header =
            lines.next().filter(|h| !h.trim().is_empty()).ok_or_else(|| bad("empty file, no header row".into()))?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
        for (i, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let mut n = 0;
            for (j, field) in line.split(',').enumerate() {
                let v: f64 = field.trim().parse().map_err(|_| {
                    bad(format!(
                        "line {}: column `{}`: `{field}` is not a number",
                        i + 2,
                        names.get(j).map_or("?", |s| s)
                    ))
                })?;
                match columns.get_mut(j) {
                    Some(c) => c.push(v),
                    None => {
                        return Err(bad(format!("line {}: more fields than the {} header columns", i + 2, names.len())))
                    }
                }
                n = j + 1;
            }
            if n != names.len() {
                return Err(bad(format!("line {}: {n} fields, the header has {}", i + 2, names.len())));
            }
        }
        if columns.first().is_none_or(|c| c.is_empty()) {
            return Err(bad("no data rows".into()));
        }
        Ok(Self { names, columns })
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A column by its header name.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.names.iter().position(|n| n == name).map(|i| self.columns[i].as_slice())
    }

    /// A column that must exist.
    pub fn column(&self, name: &str) -> Result<&[f64], PlotError> {
        self.get(name).ok_or_else(|| PlotError::Data {
            origin: "trajectory.csv".into(),
            message: format!("missing column `{name}`"),
        })
    }

    /// The time column `t` [s].
    pub fn t(&self) -> Result<&[f64], PlotError> {
        self.column("t")
    }

    /// Whether each row is in contact: the `contact` column (1 in contact), or `f_c > 0` for files
    /// written without it.
    pub fn in_contact(&self) -> Result<Vec<bool>, PlotError> {
        match self.get("contact") {
            Some(c) => Ok(c.iter().map(|&v| v > 0.5).collect()),
            None => Ok(self.column("f_c")?.iter().map(|&f| f > 0.0).collect()),
        }
    }
}

/// Actuator ranges `[lo, hi]` of `u = [T, F, f_m, f_e]` [N] (the scenario's `[actuators]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorRanges {
    /// Propeller thrust T [N].
    pub thrust: [f64; 2],
    /// Flap force F [N].
    pub flap: [f64; 2],
    /// Arm joint force f_m [N].
    pub f_m: [f64; 2],
    /// Arm joint force f_e [N].
    pub f_e: [f64; 2],
}

/// What `summary.json` says about the run, as far as figures and comparisons need it.
#[derive(Clone, Debug, PartialEq)]
pub struct RunInfo {
    /// Scenario name.
    pub scenario: String,
    /// Controller kind (`paper`, `vtol-baseline`, `open-loop`).
    pub controller: String,
    /// Plant model (`full`, `reduced`).
    pub model: String,
    /// Contact model (`none`, `kelvin-voigt`, `hunt-crossley`).
    pub contact_model: String,
    /// Wall position x_bar [m], when there is a wall.
    pub wall_x: Option<f64>,
    /// Actuator ranges, when the summary has them (written since figures exist).
    pub actuators: Option<ActuatorRanges>,
}

impl RunInfo {
    /// Read from the summary's JSON value. Missing optional facts stay `None`.
    pub fn from_summary(v: &serde_json::Value, origin: &str) -> Result<Self, PlotError> {
        let text = |k: &str| -> Result<String, PlotError> {
            v.get(k).and_then(|s| s.as_str()).map(str::to_string).ok_or_else(|| PlotError::Data {
                origin: origin.to_string(),
                message: format!("missing text field `{k}`"),
            })
        };
        // A run that stopped early (docs/hardening.md) is drawn up to its stop, and says so.
        let status = v.get("status").and_then(|s| s.as_str()).unwrap_or("");
        if !matches!(status, "ok" | "diverged" | "crashed" | "limit") {
            return Err(PlotError::Data {
                origin: origin.to_string(),
                message: format!(
                    "`status` is {status:?}, not a finished run (\"ok\", \"diverged\", \"crashed\", \"limit\")"
                ),
            });
        }
        let pair = |a: &serde_json::Value| -> Option<[f64; 2]> {
            let a = a.as_array()?;
            match a.as_slice() {
                [lo, hi] => Some([lo.as_f64()?, hi.as_f64()?]),
                _ => None,
            }
        };
        let actuators = v.get("actuators").and_then(|a| {
            Some(ActuatorRanges {
                thrust: pair(a.get("T")?)?,
                flap: pair(a.get("F")?)?,
                f_m: pair(a.get("f_m")?)?,
                f_e: pair(a.get("f_e")?)?,
            })
        });
        let contact_model = text("contact_model")?;
        let wall_x = if contact_model == "none" { None } else { v.get("wall_x").and_then(|w| w.as_f64()) };
        Ok(Self {
            scenario: match status {
                "ok" => text("scenario")?,
                _ => {
                    let t = v.get("stop").and_then(|s| s.get("t")).and_then(|t| t.as_f64()).unwrap_or(f64::NAN);
                    format!("{} ({status} at t = {t:.3} s)", text("scenario")?)
                }
            },
            controller: text("controller")?,
            model: text("model")?,
            contact_model,
            wall_x,
            actuators,
        })
    }
}

/// One finished run: its label (used in legends and tables), summary facts and trajectory.
#[derive(Clone, Debug)]
pub struct Run {
    /// Label in legends and tables (the scenario name, or the comparison's directory name).
    pub label: String,
    /// Facts from `summary.json`.
    pub info: RunInfo,
    /// `trajectory.csv`.
    pub trajectory: Trajectory,
}

impl Run {
    /// Load `dir/trajectory.csv` and `dir/summary.json` of a completed run.
    pub fn load(dir: &Path) -> Result<Self, PlotError> {
        let csv_path = dir.join("trajectory.csv");
        let summary_path = dir.join("summary.json");
        let read = |p: &Path| {
            std::fs::read_to_string(p).map_err(|source| {
                let partial = dir.join("trajectory.csv.partial").exists();
                PlotError::Io {
                    path: p.to_path_buf(),
                    source,
                    hint: if partial {
                        " (trajectory.csv.partial exists: the run did not complete)"
                    } else {
                        " (not the output directory of a completed `aeroarm run`?)"
                    },
                }
            })
        };
        let summary_text = read(&summary_path)?;
        let summary: serde_json::Value = serde_json::from_str(&summary_text).map_err(|e| PlotError::Data {
            origin: summary_path.display().to_string(),
            message: format!("not valid JSON: {e}"),
        })?;
        let info = RunInfo::from_summary(&summary, &summary_path.display().to_string())?;
        let trajectory = Trajectory::parse(&read(&csv_path)?, &csv_path.display().to_string())?;
        for c in ["t", "x", "y", "theta", "x_ref", "y_ref"] {
            if trajectory.get(c).is_none() {
                return Err(PlotError::Data {
                    origin: csv_path.display().to_string(),
                    message: format!("missing column `{c}`"),
                });
            }
        }
        Ok(Self { label: info.scenario.clone(), info, trajectory })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_columns_by_name_with_nan() {
        let t = Trajectory::parse("t,x,penetration\n0,1,NaN\n0.5,2,-inf\n", "mem").unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.get("x").unwrap(), &[1.0, 2.0]);
        assert!(t.get("penetration").unwrap()[0].is_nan());
        assert_eq!(t.get("penetration").unwrap()[1], f64::NEG_INFINITY);
        assert!(t.get("nope").is_none());
    }

    #[test]
    fn bad_rows_name_line_and_column() {
        let e = Trajectory::parse("t,x\n0,1\n0.1,abc\n", "f.csv").unwrap_err().to_string();
        assert!(e.contains("f.csv") && e.contains("line 3") && e.contains("`x`"), "{e}");
        let e = Trajectory::parse("t,x\n0,1,2\n", "f.csv").unwrap_err().to_string();
        assert!(e.contains("line 2"), "{e}");
        let e = Trajectory::parse("t,x\n0\n", "f.csv").unwrap_err().to_string();
        assert!(e.contains("1 fields"), "{e}");
        assert!(Trajectory::parse("t,x\n", "f.csv").unwrap_err().to_string().contains("no data rows"));
    }

    #[test]
    fn contact_falls_back_to_force() {
        let t = Trajectory::parse("t,f_c\n0,0\n1,0.5\n", "m").unwrap();
        assert_eq!(t.in_contact().unwrap(), vec![false, true]);
        let t = Trajectory::parse("t,f_c,contact\n0,0,1\n1,0.5,0\n", "m").unwrap();
        assert_eq!(t.in_contact().unwrap(), vec![true, false]);
    }

    #[test]
    fn summary_facts() {
        let v: serde_json::Value = serde_json::from_str(
            r#"{"status":"ok","scenario":"s","controller":"paper","model":"full","contact_model":"kelvin-voigt",
                "wall_x":1.1,"actuators":{"T":[0,30],"F":[-3,3],"f_m":[-7,7],"f_e":[-6,5]}}"#,
        )
        .unwrap();
        let i = RunInfo::from_summary(&v, "s.json").unwrap();
        assert_eq!(i.wall_x, Some(1.1));
        assert_eq!(i.actuators.unwrap().f_e, [-6.0, 5.0]);
        let v: serde_json::Value = serde_json::from_str(
            r#"{"status":"ok","scenario":"s","controller":"paper","model":"full","contact_model":"none","wall_x":1.0}"#,
        )
        .unwrap();
        let i = RunInfo::from_summary(&v, "s.json").unwrap();
        assert_eq!((i.wall_x, i.actuators), (None, None));
        let v: serde_json::Value = serde_json::from_str(r#"{"status":"failed"}"#).unwrap();
        assert!(RunInfo::from_summary(&v, "s.json").unwrap_err().to_string().contains("status"));
    }
}
