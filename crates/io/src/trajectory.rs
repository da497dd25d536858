//! `trajectory.csv`: [`RowWriter`] / [`CsvRecorder`] write it (streamed,
//! `.partial` + fsync + rename), [`Trajectory`] reads it back as columns, and
//! [`TrajectoryRecorder`] builds the same [`Trajectory`] in memory while a run streams.

use crate::columns::{Col, Table, Tabled};
use crate::Error;
use aeroarm_sim::runner::{Recorder, Row};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes the header and then one CSV line per row, every column of the rows' table
/// ([`crate::COLUMNS`] for the planar [`Row`], [`crate::columns3::COLUMNS3`] for 3-D rows),
/// numbers in f64's Display (the shortest representation that round-trips), `\n` line ends.
///
/// Every field is a number (or a plain column name), so nothing is ever quoted: the line is
/// formatted into one buffer ([`crate::float::push_display_f64`], the same bytes as Display at a
/// fifth of the cost) and handed to a 64 KiB [`std::io::BufWriter`], which also flushes on drop
/// (an interrupted run keeps the rows so far).
pub struct RowWriter<W: Write, R: Tabled = Row> {
    out: std::io::BufWriter<W>,
    line: Vec<u8>,
    columns: Vec<crate::Column<R>>,
}

impl<W: Write> RowWriter<W> {
    /// Wrap `w` (buffered internally, 64 KiB) and write the planar header.
    pub fn new(w: W) -> std::io::Result<Self> {
        Self::with_table(w)
    }
}

impl<W: Write, R: Tabled> RowWriter<W, R> {
    /// Wrap `w` (buffered internally, 64 KiB) and write the header of `R`'s table.
    pub fn with_table(w: W) -> std::io::Result<Self> {
        Self::with_columns(w, Table::all())
    }

    /// Wrap `w` and write the header of the run's `table` (a selection of `R`'s, renamed).
    pub fn with_columns(w: W, table: Table<R>) -> std::io::Result<Self> {
        let mut out = std::io::BufWriter::with_capacity(1 << 16, w);
        let header: Vec<&str> = table.names().collect();
        out.write_all(header.join(",").as_bytes())?;
        out.write_all(b"\n")?;
        let columns = table.columns().to_vec();
        Ok(Self { out, line: Vec::with_capacity(32 * columns.len()), columns })
    }

    /// Write one row.
    pub fn write(&mut self, row: &R) -> std::io::Result<()> {
        self.line.clear();
        for (i, c) in self.columns.iter().enumerate() {
            if i > 0 {
                self.line.push(b',');
            }
            crate::float::push_display_f64(&mut self.line, (c.get)(row));
        }
        self.line.push(b'\n');
        self.out.write_all(&self.line)
    }

    /// Flush and return the inner writer.
    pub fn into_inner(self) -> std::io::Result<W> {
        self.out.into_inner().map_err(|e| e.into_error())
    }
}

impl<W: Write, R: Tabled> Recorder<R> for RowWriter<W, R> {
    fn record(&mut self, row: &R) -> std::io::Result<()> {
        self.write(row)
    }
}

/// Streams rows to `DIR/trajectory.csv.partial`; [`CsvRecorder::finish`] flushes, syncs and
/// renames it to `trajectory.csv`. A run that never finishes leaves only the `.partial` file.
pub struct CsvRecorder<R: Tabled = Row> {
    out: RowWriter<File, R>,
    partial: PathBuf,
    final_path: PathBuf,
}

impl CsvRecorder {
    /// Create `dir/trajectory.csv.partial` and write the planar header.
    pub fn create(dir: &Path) -> std::io::Result<Self> {
        Self::create_with_table(dir)
    }
}

impl<R: Tabled> CsvRecorder<R> {
    /// Create `dir/trajectory.csv.partial` and write the header of `R`'s table.
    pub fn create_with_table(dir: &Path) -> std::io::Result<Self> {
        Self::create_with_columns(dir, Table::all())
    }

    /// Create `dir/trajectory.csv.partial` and write the header of the run's `table`.
    pub fn create_with_columns(dir: &Path, table: Table<R>) -> std::io::Result<Self> {
        let partial = dir.join("trajectory.csv.partial");
        let out = RowWriter::with_columns(File::create(&partial)?, table)?;
        Ok(Self { out, partial, final_path: dir.join("trajectory.csv") })
    }

    /// Flush, sync and rename to `trajectory.csv`; returns its path.
    pub fn finish(self) -> std::io::Result<PathBuf> {
        let file = self.out.into_inner()?;
        file.sync_all()?;
        std::fs::rename(&self.partial, &self.final_path)?;
        Ok(self.final_path)
    }
}

impl<R: Tabled> Recorder<R> for CsvRecorder<R> {
    fn record(&mut self, row: &R) -> std::io::Result<()> {
        self.out.write(row)
    }
}

/// Sends every row to two recorders (e.g. the CSV file and a [`TrajectoryRecorder`]).
pub struct Tee<A, B>(pub A, pub B);

impl<R, A: Recorder<R>, B: Recorder<R>> Recorder<R> for Tee<A, B> {
    fn record(&mut self, row: &R) -> std::io::Result<()> {
        self.0.record(row)?;
        self.1.record(row)
    }
}

/// The columns of a trajectory, column-major, by header name (a file may hold any columns in
/// any order; [`Col`] handles look up the known ones).
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    /// Rows of the source (the run or the file) these were kept from, and the step between them.
    source: (usize, usize),
}

impl Trajectory {
    /// From names and equally long columns.
    pub fn from_columns(names: Vec<String>, columns: Vec<Vec<f64>>) -> Self {
        debug_assert_eq!(names.len(), columns.len());
        let n = columns.first().map_or(0, Vec::len);
        Self { names, columns, source: (n, 1) }
    }

    /// Read `path` (streamed; errors name the file, the line and the column).
    pub fn read(path: &Path) -> Result<Self, Error> {
        let file = File::open(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        Self::from_reader(std::io::BufReader::with_capacity(1 << 16, file), &path.display().to_string())
    }

    /// Parse CSV text: a header row of names, then rows of numbers (`NaN`, `inf` allowed); blank
    /// lines are skipped. `origin` names the source in error messages.
    pub fn parse(text: &str, origin: &str) -> Result<Self, Error> {
        Self::from_reader(text.as_bytes(), origin)
    }

    /// Parse CSV from a reader (see [`Trajectory::parse`]).
    pub fn from_reader(r: impl std::io::Read, origin: &str) -> Result<Self, Error> {
        Self::read_columns(r, origin, None, usize::MAX)
    }

    /// Read `path` streamed, keeping only the columns of `cols` the file has (file order) and at
    /// most `max_rows` rows plus the last, thinned as [`TrajectoryRecorder`] thins them: memory
    /// is bounded by `cols` and `max_rows`, not by the file (every field is still checked).
    pub fn read_thinned(path: &Path, cols: &[Col], max_rows: usize) -> Result<Self, Error> {
        let file = File::open(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        let r = std::io::BufReader::with_capacity(1 << 16, file);
        Self::read_columns(r, &path.display().to_string(), Some(cols), max_rows)
    }

    /// [`Trajectory::read_thinned`] of the rows with `from <= t <= to` only (thinned among
    /// themselves, so a short window of a long run keeps every row), and the first and last `t`
    /// of the whole file (every row is still read and checked). The trajectory is empty when no
    /// row lies in the window; the file must have a `t` column.
    pub fn read_window(
        path: &Path,
        cols: &[Col],
        max_rows: usize,
        (from, to): (f64, f64),
    ) -> Result<(Self, (f64, f64)), Error> {
        let file = File::open(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        let r = std::io::BufReader::with_capacity(1 << 16, file);
        let keep = |n: &str| cols.iter().any(|c| c.name() == n);
        Self::read_rows(r, &path.display().to_string(), Some(&keep), max_rows, Some((from, to)))
    }

    /// [`Trajectory::read_thinned`] of the columns named `names` (the file's columns outside
    /// [`COLUMNS`](crate::COLUMNS) too, e.g. a 3-D run's `z`, `roll`): the ones the file has, in file order.
    pub fn read_thinned_named(path: &Path, names: &[&str], max_rows: usize) -> Result<Self, Error> {
        let file = File::open(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        let r = std::io::BufReader::with_capacity(1 << 16, file);
        let keep = |n: &str| names.contains(&n);
        Self::read_rows(r, &path.display().to_string(), Some(&keep), max_rows, None).map(|(t, _)| t)
    }

    /// [`Trajectory::read_window`] of the columns named `names` (see
    /// [`Trajectory::read_thinned_named`]).
    pub fn read_window_named(
        path: &Path,
        names: &[&str],
        max_rows: usize,
        (from, to): (f64, f64),
    ) -> Result<(Self, (f64, f64)), Error> {
        let file = File::open(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        let r = std::io::BufReader::with_capacity(1 << 16, file);
        let keep = |n: &str| names.contains(&n);
        Self::read_rows(r, &path.display().to_string(), Some(&keep), max_rows, Some((from, to)))
    }

    /// The header names of the CSV file at `path` (only its first line is read).
    pub fn read_header(path: &Path) -> Result<Vec<String>, Error> {
        let file = File::open(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        let mut rdr = csv::ReaderBuilder::new().flexible(true).trim(csv::Trim::All).from_reader(file);
        let origin = path.display().to_string();
        let h = rdr.headers().map_err(|e| Error::Data { origin: origin.clone(), message: e.to_string() })?;
        let names: Vec<String> = h.iter().map(str::to_string).collect();
        if names.iter().all(String::is_empty) {
            return Err(Error::Data { origin, message: "empty file, no header row".into() });
        }
        Ok(names)
    }

    /// [`Trajectory::read_thinned`] from a reader (`origin` names it in messages).
    pub fn from_reader_thinned(
        r: impl std::io::Read,
        origin: &str,
        cols: &[Col],
        max_rows: usize,
    ) -> Result<Self, Error> {
        Self::read_columns(r, origin, Some(cols), max_rows)
    }

    fn read_columns(r: impl std::io::Read, origin: &str, cols: Option<&[Col]>, max_rows: usize) -> Result<Self, Error> {
        let keep = |n: &str| cols.is_none_or(|cols| cols.iter().any(|c| c.name() == n));
        Self::read_rows(r, origin, cols.map(|_| &keep as &dyn Fn(&str) -> bool), max_rows, None).map(|(t, _)| t)
    }

    fn read_rows(
        r: impl std::io::Read,
        origin: &str,
        cols: Option<&dyn Fn(&str) -> bool>,
        max_rows: usize,
        window: Option<(f64, f64)>,
    ) -> Result<(Self, (f64, f64)), Error> {
        let mut rows: Option<Thinning> = None;
        let (names, span) = Self::scan(r, origin, cols, window, &mut |names, values| {
            let n = names.len();
            rows.get_or_insert_with(|| {
                if max_rows == usize::MAX {
                    Thinning { max_rows, stride: 1, seen: 0, columns: vec![Vec::new(); n], last: None }
                } else {
                    Thinning::new(n, max_rows)
                }
            })
            .push(values)
        })?;
        let rows = rows.unwrap_or_else(|| Thinning::new(names.len(), 2));
        let source = (rows.seen, rows.stride);
        Ok((Self { names, columns: rows.into_columns(), source }, span))
    }

    /// Stream `path` row by row: `f` gets the names of the columns of `cols` the file has (file
    /// order, as [`Trajectory::names`] of [`Trajectory::read_thinned`] would give them) and their
    /// values, one row at a time, so nothing is kept. Returns those column names. Every field is
    /// checked as [`Trajectory::read`] checks it.
    pub fn for_each_row(path: &Path, cols: &[Col], mut f: impl FnMut(&[String], &[f64])) -> Result<Vec<String>, Error> {
        let file = File::open(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        let r = std::io::BufReader::with_capacity(1 << 16, file);
        let keep = |n: &str| cols.iter().any(|c| c.name() == n);
        Self::scan(r, &path.display().to_string(), Some(&keep), None, &mut f).map(|(names, _)| names)
    }

    /// [`Trajectory::for_each_row`] of the columns named `names` (any family's columns: a 3-D
    /// run's `z`, a multirotor run's `q_ref_<joint>`).
    pub fn for_each_row_named(
        path: &Path,
        names: &[&str],
        mut f: impl FnMut(&[String], &[f64]),
    ) -> Result<Vec<String>, Error> {
        let file = File::open(path).map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
        let r = std::io::BufReader::with_capacity(1 << 16, file);
        let keep = |n: &str| names.contains(&n);
        Self::scan(r, &path.display().to_string(), Some(&keep), None, &mut f).map(|(names, _)| names)
    }

    /// Parse rows, give the kept values of each row in `window` (by `t`) to `sink` (with the
    /// kept names); the kept names and the first and last `t` of the file.
    fn scan(
        r: impl std::io::Read,
        origin: &str,
        cols: Option<&dyn Fn(&str) -> bool>,
        window: Option<(f64, f64)>,
        sink: &mut dyn FnMut(&[String], &[f64]),
    ) -> Result<(Vec<String>, (f64, f64)), Error> {
        let bad = |message: String| Error::Data { origin: origin.to_string(), message };
        let csv_err = |e: csv::Error| {
            let at = e.position().map_or_else(String::new, |p| format!("line {}: ", p.line()));
            bad(format!("{at}{e}"))
        };
        let mut rdr = csv::ReaderBuilder::new().flexible(true).trim(csv::Trim::All).from_reader(r);
        let all: Vec<String> = rdr.headers().map_err(csv_err)?.iter().map(str::to_string).collect();
        if all.iter().all(String::is_empty) {
            return Err(bad("empty file, no header row".into()));
        }
        // which fields are kept (all, or the first of each wanted name)
        let keep: Vec<bool> = match cols {
            None => vec![true; all.len()],
            Some(wanted) => all.iter().enumerate().map(|(j, n)| wanted(n) && !all[..j].contains(n)).collect(),
        };
        let names: Vec<String> = all.iter().zip(&keep).filter(|(_, k)| **k).map(|(n, _)| n.clone()).collect();
        let time = all.iter().position(|n| n == Col::Time.name());
        if window.is_some() && time.is_none() {
            return Err(bad(format!("no `{}` column: a time window cannot be read", Col::Time.name())));
        }
        let (mut first_t, mut last_t, mut rows_read) = (f64::NAN, f64::NAN, 0usize);
        let mut values = Vec::with_capacity(names.len());
        let mut rec = csv::ByteRecord::new();
        while rdr.read_byte_record(&mut rec).map_err(csv_err)? {
            let line = rec.position().map_or(0, |p| p.line());
            if rec.len() > all.len() {
                return Err(bad(format!("line {line}: more fields than the {} header columns", all.len())));
            }
            if rec.len() < all.len() {
                return Err(bad(format!("line {line}: {} fields, the header has {}", rec.len(), all.len())));
            }
            values.clear();
            for (j, field) in rec.iter().enumerate() {
                let v = std::str::from_utf8(field).ok().and_then(|s| s.parse::<f64>().ok()).ok_or_else(|| {
                    bad(format!(
                        "line {line}, column `{}`: `{}` is not a number",
                        all[j],
                        String::from_utf8_lossy(field)
                    ))
                })?;
                if keep[j] {
                    values.push(v);
                }
                if Some(j) == time {
                    if rows_read == 0 {
                        first_t = v;
                    }
                    last_t = v;
                }
            }
            rows_read += 1;
            if let Some((from, to)) = window {
                if !(last_t >= from && last_t <= to) {
                    continue;
                }
            }
            sink(&names, &values);
        }
        if rows_read == 0 {
            return Err(bad("no data rows".into()));
        }
        Ok((names, (first_t, last_t)))
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Rows of the run (or file) these rows were kept from: [`Trajectory::len`] unless thinned.
    pub fn source_rows(&self) -> usize {
        self.source.0
    }

    /// The step between the kept rows in the source (1 unless thinned; the last row is kept too).
    pub fn source_stride(&self) -> usize {
        self.source.1
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Header names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// A column, if present.
    pub fn get(&self, col: Col) -> Option<&[f64]> {
        self.get_named(col.name())
    }

    /// A column by header name (for columns outside [`COLUMNS`](crate::COLUMNS)).
    pub fn get_named(&self, name: &str) -> Option<&[f64]> {
        self.names.iter().position(|n| n == name).map(|i| self.columns[i].as_slice())
    }

    /// A column that must be present.
    pub fn column(&self, col: Col) -> Result<&[f64], Error> {
        self.get(col).ok_or_else(|| Error::Data {
            origin: "trajectory.csv".into(),
            message: format!("missing column `{}`", col.name()),
        })
    }

    /// Whether each row is in contact: the `contact` column (1 in contact), or `f_c > 0` for
    /// files written without it.
    pub fn in_contact(&self) -> Result<Vec<bool>, Error> {
        match self.get(Col::Contact) {
            Some(c) => Ok(c.iter().map(|&v| v > 0.5).collect()),
            None => Ok(self.column(Col::Fc)?.iter().map(|&f| f > 0.0).collect()),
        }
    }
}

/// At most this many rows (plus the last) are kept in memory by [`TrajectoryRecorder::new`]
/// (what `aeroarm run` draws its figures and view.html from) and by [`Trajectory::read_thinned`]
/// (what `aeroarm plot DIR` and `aeroarm view DIR` read): runs with more rows are thinned to
/// every 2^k-th row (see [`TrajectoryRecorder`]), so memory is bounded whatever the duration
/// (about 8 bytes x columns x this, 4 MB for the 26 columns the CLI keeps). 200 s at 100 Hz
/// (the docking scenarios write 6 001 rows) fit whole.
pub const MAX_MEMORY_ROWS: usize = 20_000;

/// Every row until there are more than `max_rows`, then every 2^k-th one (k growing) and the
/// last: the bounded column store behind [`TrajectoryRecorder`] and [`Trajectory::read_thinned`].
struct Thinning {
    max_rows: usize,
    stride: usize,
    seen: usize,
    columns: Vec<Vec<f64>>,
    last: Option<Vec<f64>>,
}

impl Thinning {
    fn new(n: usize, max_rows: usize) -> Self {
        let max_rows = max_rows.max(2);
        // reserved once, never regrown: a Vec that doubles would hold twice the rows' memory
        let cap = (max_rows + 2).min(1 << 20);
        Self { max_rows, stride: 1, seen: 0, columns: (0..n).map(|_| Vec::with_capacity(cap)).collect(), last: None }
    }

    fn push(&mut self, values: &[f64]) {
        let i = self.seen;
        self.seen += 1;
        if !i.is_multiple_of(self.stride) {
            match &mut self.last {
                Some(l) => l.copy_from_slice(values),
                None => self.last = Some(values.to_vec()),
            }
            return;
        }
        for (c, &v) in self.columns.iter_mut().zip(values) {
            c.push(v);
        }
        self.last = None;
        if self.columns.first().map_or(0, Vec::len) > self.max_rows {
            for c in &mut self.columns {
                let mut k = 0;
                c.retain(|_| {
                    k += 1;
                    (k - 1usize).is_multiple_of(2)
                });
            }
            self.stride *= 2;
            if !i.is_multiple_of(self.stride) {
                // the row just pushed fell off the new grid: it is still the last one
                self.last = Some(values.to_vec());
            }
        }
    }

    fn into_columns(mut self) -> Vec<Vec<f64>> {
        if let Some(last) = self.last.take() {
            for (c, v) in self.columns.iter_mut().zip(last) {
                c.push(v);
            }
        }
        self.columns
    }
}

/// Builds a [`Trajectory`] of some columns in memory as rows arrive, in bounded memory: every
/// row is kept until there are more than `max_rows`; then every other kept row is dropped and
/// from then on only every `stride`-th row is kept (`stride` doubling each time), so the rows
/// kept are those at indices `0, s, 2s, ...` and the last row. Runs with at most `max_rows` rows
/// give exactly what reading `trajectory.csv` back gives (for those columns), and any run gives
/// what [`Trajectory::read_thinned`] gives for its file.
pub struct TrajectoryRecorder {
    cols: Vec<Col>,
    rows: Thinning,
    values: Vec<f64>,
}

impl TrajectoryRecorder {
    /// Keep `cols` (duplicates dropped, file order), at most [`MAX_MEMORY_ROWS`] rows.
    pub fn new(cols: &[Col]) -> Self {
        Self::with_max_rows(cols, MAX_MEMORY_ROWS)
    }

    /// Keep `cols`, at most `max_rows` (>= 2) rows plus the last.
    pub fn with_max_rows(cols: &[Col], max_rows: usize) -> Self {
        let mut cols = cols.to_vec();
        cols.sort();
        cols.dedup();
        let n = cols.len();
        Self { cols, rows: Thinning::new(n, max_rows), values: Vec::with_capacity(n) }
    }

    /// Rows recorded so far (kept or not).
    pub fn rows_seen(&self) -> usize {
        self.rows.seen
    }

    /// The kept rows' index step (1 while nothing was dropped).
    pub fn stride(&self) -> usize {
        self.rows.stride
    }

    /// The kept rows as a trajectory.
    pub fn into_trajectory(self) -> Trajectory {
        let names = self.cols.iter().map(|c| c.name().to_string()).collect();
        let source = (self.rows.seen, self.rows.stride);
        Trajectory { names, columns: self.rows.into_columns(), source }
    }
}

impl Recorder for TrajectoryRecorder {
    fn record(&mut self, row: &Row) -> std::io::Result<()> {
        self.values.clear();
        self.values.extend(self.cols.iter().map(|c| c.get(row)));
        self.rows.push(&self.values);
        Ok(())
    }
}
