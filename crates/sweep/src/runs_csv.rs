//! runs.csv: one run's row ([`RunRecord`], its [`METRICS`] columns), the file's text from rows,
//! merging shards' files, and reading one back.

use toml::Value;

/// What one run's row says.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRecord {
    /// Run index.
    pub index: usize,
    /// Grid point.
    pub grid_index: usize,
    /// Monte Carlo sample.
    pub sample: usize,
    /// Seed given to the run's sensors and disturbances.
    pub seed: u64,
    /// The run's parameter values, in the sweep's parameter-key order (`Sweep::parameter_keys`).
    pub params: Vec<String>,
    /// `ok`, `diverged`, `crashed`, `limit`, or `invalid` (the sample made an invalid scenario).
    pub status: String,
    /// Whether the run passed the criteria.
    pub pass: bool,
    /// Why it failed (empty when it passed).
    pub reason: String,
    /// Metrics, in [`METRICS`] order.
    pub metrics: Vec<f64>,
}

/// Metric columns of runs.csv.
pub const METRICS: [&str; 22] = [
    "t_end",
    "max_position_error",
    "max_position_error_after",
    "final_position_error",
    "max_abs_theta_after",
    "max_arm_force",
    "max_f_c",
    "time_in_contact",
    "final_in_contact",
    "saturation_T",
    "saturation_F",
    "saturation_f_e",
    "saturation_f_m",
    "saturated_s_T",
    "saturated_s_F",
    "saturated_s_f_m",
    "saturated_s_f_e",
    "contact_releases",
    "force_rmse",
    "peak_impact_force",
    "time_to_steady_contact",
    "arm_energy",
];

/// A value as written in runs.csv.
pub fn value_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Float(f) => format!("{f}"),
        other => other.to_string(),
    }
}

/// The runs.csv text of records (deterministic: shortest round-trip numbers, index order),
/// written with the `csv` crate (a field is quoted when it holds `,`, `"` or a line break).
/// It is [`runs_csv_header`] followed by each record's [`runs_csv_row`].
pub fn runs_csv(sweep_keys: &[String], records: &[RunRecord]) -> String {
    let mut text = runs_csv_header(sweep_keys);
    for r in records {
        text.push_str(&runs_csv_row(r));
    }
    text
}

/// The header line of runs.csv (with its line break).
pub fn runs_csv_header(sweep_keys: &[String]) -> String {
    let mut header = vec!["index".to_string(), "grid_index".into(), "sample".into(), "seed".into()];
    header.extend(sweep_keys.iter().cloned());
    header.extend(["status", "pass"].map(String::from));
    header.extend(METRICS.iter().map(|s| s.to_string()));
    header.push("reason".into());
    csv_line(&header)
}

/// One record's line of runs.csv (with its line break).
pub fn runs_csv_row(r: &RunRecord) -> String {
    let mut f = vec![r.index.to_string(), r.grid_index.to_string(), r.sample.to_string(), r.seed.to_string()];
    f.extend(r.params.iter().cloned());
    f.push(r.status.clone());
    f.push(if r.pass { "1" } else { "0" }.into());
    f.extend(r.metrics.iter().map(|m| format!("{m}")));
    f.push(r.reason.clone());
    csv_line(&f)
}

fn csv_line(fields: &[String]) -> String {
    let mut w = csv_writer();
    w.write_record(fields).expect("writing to memory");
    csv_text(w)
}

fn csv_writer() -> csv::Writer<Vec<u8>> {
    csv::WriterBuilder::new().from_writer(Vec::new())
}

fn csv_text(w: csv::Writer<Vec<u8>>) -> String {
    let bytes = w.into_inner().expect("writing to memory");
    String::from_utf8(bytes).expect("fields are UTF-8")
}

/// The records of runs.csv text (header first), each with its line number.
fn csv_records(text: &str) -> Result<Vec<(u64, csv::StringRecord)>, String> {
    let mut r = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(text.as_bytes());
    r.records()
        .map(|rec| {
            let rec = rec.map_err(|e| format!("runs.csv: {e}"))?;
            Ok((rec.position().map_or(0, |p| p.line()), rec))
        })
        .collect()
}

/// Merge the runs.csv texts of shards: same header required; rows sorted by index; duplicates
/// and gaps (against `total`) are errors.
pub fn merge_runs_csv(parts: &[String], total: usize) -> Result<String, String> {
    let mut header: Option<csv::StringRecord> = None;
    let mut rows: Vec<(usize, csv::StringRecord)> = Vec::new();
    for (i, p) in parts.iter().enumerate() {
        let mut recs = csv_records(p).map_err(|e| format!("shard {i}: {e}"))?.into_iter();
        let (_, h) = recs.next().ok_or(format!("shard {i}: empty runs.csv"))?;
        match &header {
            None => header = Some(h),
            Some(h0) if *h0 != h => return Err(format!("shard {i}: its runs.csv columns differ from shard 0's")),
            _ => {}
        }
        for (line, rec) in recs {
            let idx: usize = rec
                .get(0)
                .and_then(|s| s.parse().ok())
                .ok_or(format!("shard {i}: bad row at line {line}: `{}`", rec.iter().collect::<Vec<_>>().join(",")))?;
            rows.push((idx, rec));
        }
    }
    rows.sort_by_key(|r| r.0);
    for (k, w) in rows.windows(2).enumerate() {
        if w[0].0 == w[1].0 {
            return Err(format!("run {} appears twice (row {k})", w[0].0));
        }
    }
    if rows.len() != total || rows.iter().enumerate().any(|(k, r)| r.0 != k) {
        let have: std::collections::BTreeSet<usize> = rows.iter().map(|r| r.0).collect();
        let missing: Vec<usize> = (0..total).filter(|i| !have.contains(i)).take(10).collect();
        return Err(format!("the shards hold {} of {total} runs; missing e.g. {missing:?}", rows.len()));
    }
    let mut w = csv_writer();
    for rec in header.iter().chain(rows.iter().map(|(_, r)| r)) {
        w.write_record(rec).map_err(|e| e.to_string())?;
    }
    Ok(csv_text(w))
}

/// The run indices of shard `k` of `n` (1-based k): every n-th run, interleaved for balance.
pub fn shard_indices(total: usize, k: usize, n: usize) -> Vec<usize> {
    (0..total).filter(|i| i % n == k - 1).collect()
}

/// Parse runs.csv text back into (parameter keys, records).
pub fn parse_runs_csv(text: &str) -> Result<(Vec<String>, Vec<RunRecord>), String> {
    let mut lines = csv_records(text)?.into_iter();
    let header: Vec<String> = lines.next().ok_or("empty runs.csv")?.1.iter().map(String::from).collect();
    let fixed = 4 + 2 + METRICS.len() + 1;
    if header.len() < fixed || header[..4] != ["index", "grid_index", "sample", "seed"] {
        return Err("runs.csv does not have the sweep's columns".into());
    }
    let np = header.len() - fixed;
    let keys = header[4..4 + np].to_vec();
    let mut recs = Vec::new();
    for (n, (_, rec)) in lines.enumerate() {
        let f: Vec<String> = rec.iter().map(String::from).collect();
        if f.len() != header.len() {
            return Err(format!("runs.csv row {}: {} fields, expected {}", n + 1, f.len(), header.len()));
        }
        let num =
            |i: usize| f[i].parse::<usize>().map_err(|_| format!("runs.csv row {}: bad number `{}`", n + 1, f[i]));
        recs.push(RunRecord {
            index: num(0)?,
            grid_index: num(1)?,
            sample: num(2)?,
            seed: f[3].parse().map_err(|_| format!("runs.csv row {}: bad seed", n + 1))?,
            params: f[4..4 + np].to_vec(),
            status: f[4 + np].clone(),
            pass: f[5 + np] == "1",
            metrics: f[6 + np..6 + np + METRICS.len()].iter().map(|v| v.parse().unwrap_or(f64::NAN)).collect(),
            reason: f[header.len() - 1].clone(),
        });
    }
    Ok((keys, recs))
}
