//! The four figures of a run (or of several runs overlaid), as PNG and SVG.
//!
//! A figure is first described as data (`Spec`: panels of decimated series, bands and shaded
//! spans), then rendered by one function on any plotters backend, so PNG and SVG show the same
//! thing. Text is rasterized with the DejaVu Sans font embedded in this crate (no system font
//! library is consulted).

use crate::data::Run;
use crate::PlotError;
use aeroarm_io::Col;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The font family name every text element uses (registered from the embedded font; SVG files
/// name it and let the viewer substitute its own sans-serif).
pub const FONT: &str = "sans-serif";

pub(crate) static FONT_BYTES: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// Register the embedded font with plotters (once per process).
pub(crate) fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok());
    if ok {
        Ok(())
    } else {
        Err(PlotError::Draw("the embedded font fonts/DejaVuSans.ttf could not be parsed".into()))
    }
}

/// Figure width \[px\] (PNG; the SVG uses the same user units).
pub const WIDTH: u32 = 1400;
pub(crate) const TITLE_H: u32 = 84;
pub(crate) const PANEL_H: u32 = 300;
pub(crate) const BOTTOM_EXTRA: u32 = 30;
const LEGEND_W: u32 = 290;
const Y_LABEL_W: u32 = 110;
const X_LABELS: usize = 13;
/// Height of one run's contact strip, as a fraction of the panel's data span.
const STRIP_FRACTION: f64 = 0.035;
const Y_LABELS: usize = 7;
/// Buckets of the min/max decimation: about one per pixel column of the plotting area.
pub const DECIMATION_BUCKETS: usize = 1000;
/// At most this many points per series (per run and column) in a figure, whatever the run's
/// length: the first, last, smallest and largest sample of each of the [`DECIMATION_BUCKETS`].
/// The samples themselves are at most [`aeroarm_io::MAX_MEMORY_ROWS`] rows of the run (every
/// row of shorter runs; every 2^k-th row of longer ones), so the figures' memory is bounded too.
pub const MAX_SERIES_POINTS: usize = 4 * DECIMATION_BUCKETS;

/// The figures every run gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Figure {
    /// The paper's Fig. 4: x, y, theta against x*, y*, theta_c, contact shaded.
    Uav,
    /// Arm joints d_e, d_m against d_e*, d_m*.
    Arm,
    /// Inputs T, F, f_m, f_e with the actuator limits.
    Inputs,
    /// Contact force f_c and penetration delta.
    Contact,
}

impl Figure {
    /// All figures, in file order.
    pub const ALL: [Figure; 4] = [Figure::Uav, Figure::Arm, Figure::Inputs, Figure::Contact];

    /// File stem (`fig4_uav` → `fig4_uav.png`, `fig4_uav.svg`).
    pub fn stem(self) -> &'static str {
        match self {
            Figure::Uav => "fig4_uav",
            Figure::Arm => "arm",
            Figure::Inputs => "inputs",
            Figure::Contact => "contact",
        }
    }

    fn panels(self) -> u32 {
        match self {
            Figure::Uav => 3,
            Figure::Arm | Figure::Contact => 2,
            Figure::Inputs => 4,
        }
    }

    /// Size in pixels (width, height).
    pub fn size(self) -> (u32, u32) {
        (WIDTH, TITLE_H + self.panels() * PANEL_H + BOTTOM_EXTRA)
    }

    fn caption(self) -> &'static str {
        match self {
            Figure::Uav => "UAV position and attitude against their references (paper Fig. 4)",
            Figure::Arm => "arm joints against their references",
            Figure::Inputs => "inputs u = [T, F, f_m, f_e] and actuator limits",
            Figure::Contact => "wall contact force and penetration",
        }
    }

    /// The file names this figure writes.
    pub fn file_names(self) -> [String; 2] {
        [format!("{}.png", self.stem()), format!("{}.svg", self.stem())]
    }
}

/// Every file name [`draw_all`] writes.
pub fn all_file_names() -> Vec<String> {
    Figure::ALL.iter().flat_map(|f| f.file_names()).collect()
}

// ---------------------------------------------------------------- figure description

/// How a set of time spans is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum ShadeMode {
    /// Full-height translucent span (one run).
    Full,
    /// A strip along the top edge, `index` of `count` (several runs).
    Strip { index: usize, count: usize },
}

#[derive(Clone, Debug)]
pub(crate) struct Shade {
    pub(crate) spans: Vec<(f64, f64)>,
    pub(crate) color: RGBColor,
    pub(crate) mode: ShadeMode,
    pub(crate) label: String,
}

/// An allowed range [lo, hi]: lines at the limits, the saturated region beyond them tinted.
#[derive(Clone, Debug)]
pub(crate) struct Band {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) color: RGBColor,
    pub(crate) label: String,
}

#[derive(Clone, Debug)]
pub(crate) struct Series {
    pub(crate) label: String,
    pub(crate) color: RGBColor,
    pub(crate) dashed: bool,
    pub(crate) width: u32,
    /// Polyline pieces (split where the data is not finite).
    pub(crate) segments: Vec<Vec<(f64, f64)>>,
}

#[derive(Clone, Debug, Default)]
pub(crate) struct Panel {
    pub(crate) y_label: String,
    pub(crate) series: Vec<Series>,
    pub(crate) bands: Vec<Band>,
    pub(crate) shades: Vec<Shade>,
    /// Text shown inside the panel (e.g. "no wall").
    pub(crate) note: Option<String>,
    /// Smallest y span shown, so that numerical noise is not blown up to the panel height.
    pub(crate) min_span: f64,
    /// Lower y bound imposed on the range (values below are clipped, e.g. clearance from the wall).
    pub(crate) floor: Option<f64>,
    /// Whether the legend lists the contact shading (only the first panel does: once per figure).
    pub(crate) legend_shades: bool,
    /// The data range shown (before padding) when it is not the whole data's: short excursions
    /// beyond it are clipped at its edge and marked ([`Panel::off_scale`]).
    pub(crate) limits: Option<(f64, f64)>,
    /// Excursions beyond [`Panel::limits`]: (series index, t, the extreme value) of each.
    pub(crate) off_scale: Vec<(usize, f64, f64)>,
}

/// A figure as data.
#[derive(Clone, Debug)]
pub(crate) struct Spec {
    pub(crate) title: String,
    pub(crate) subtitle: String,
    pub(crate) t_range: (f64, f64),
    pub(crate) panels: Vec<Panel>,
}

pub(crate) const REF_COLOR: RGBColor = RGBColor(20, 20, 20);
/// The law's own set point (`d_e_cmd`), beside the reference.
pub(crate) const CMD_COLOR: RGBColor = RGBColor(200, 60, 30);
pub(crate) const SHADE_COLOR: RGBColor = RGBColor(255, 160, 40);
pub(crate) const LIMIT_COLOR: RGBColor = RGBColor(70, 70, 70);
/// tab10
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

fn run_color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Min/max decimation over `buckets` equal time buckets of `[t0, t1]`: each bucket keeps its
/// smallest and largest finite sample in time order, so every extremum survives; series short
/// enough are kept whole. Non-finite samples split the polyline.
pub fn decimate(t: &[f64], v: &[f64], t0: f64, t1: f64, buckets: usize) -> Vec<Vec<(f64, f64)>> {
    let n = t.len().min(v.len());
    let mut segments: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let flush = |cur: &mut Vec<(f64, f64)>, segs: &mut Vec<Vec<(f64, f64)>>| {
        if !cur.is_empty() {
            segs.push(std::mem::take(cur));
        }
    };
    if n <= 2 * buckets || buckets == 0 || t1 <= t0 {
        for i in 0..n {
            if v[i].is_finite() && t[i].is_finite() {
                current.push((t[i], v[i]));
            } else {
                flush(&mut current, &mut segments);
            }
        }
        flush(&mut current, &mut segments);
        return segments;
    }
    let width = (t1 - t0) / buckets as f64;
    let bucket_of = |ti: f64| (((ti - t0) / width).floor().max(0.0) as usize).min(buckets - 1);
    let mut i = 0;
    while i < n {
        if !(v[i].is_finite() && t[i].is_finite()) {
            flush(&mut current, &mut segments);
            i += 1;
            continue;
        }
        let b = bucket_of(t[i]);
        let (mut lo, mut hi) = (i, i);
        let mut j = i + 1;
        while j < n && v[j].is_finite() && t[j].is_finite() && bucket_of(t[j]) == b {
            if v[j] < v[lo] {
                lo = j;
            }
            if v[j] > v[hi] {
                hi = j;
            }
            j += 1;
        }
        // first and last of the bucket too, so joins between buckets are exact
        let mut keep = [i, lo, hi, j - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                current.push((t[k], v[k]));
                last = k;
            }
        }
        i = j;
    }
    flush(&mut current, &mut segments);
    segments
}

/// Drop the points below `floor`, splitting the polylines there.
pub(crate) fn clip_below(segments: Vec<Vec<(f64, f64)>>, floor: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    for seg in segments {
        let mut cur = Vec::new();
        for p in seg {
            if p.1 >= floor {
                cur.push(p);
            } else if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
        }
        if !cur.is_empty() {
            out.push(cur);
        }
    }
    out
}

/// Contiguous spans `[t_start, t_end]` where `flag` holds (a span ends at the first row after it).
pub(crate) fn spans(t: &[f64], flag: &[bool]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start: Option<f64> = None;
    for (i, (&ti, &f)) in t.iter().zip(flag).enumerate() {
        match (f, start) {
            (true, None) => start = Some(ti),
            (false, Some(s)) => {
                out.push((s, ti));
                start = None;
            }
            _ => {}
        }
        if i + 1 == t.len() {
            if let Some(s) = start {
                out.push((s, ti));
            }
        }
    }
    out
}

fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(n - 1).collect();
        t.push('…');
        t
    }
}

/// The measured/reference layout shared by the time-series figures.
struct Builder<'a> {
    runs: &'a [Run],
    t0: f64,
    t1: f64,
    /// Drawing only the rows in `[t0, t1]` (`aeroarm plot --from/--to`).
    window: bool,
}

impl<'a> Builder<'a> {
    #[cfg(test)]
    fn new(runs: &'a [Run]) -> Result<Self, PlotError> {
        Self::with_window(runs, None)
    }

    /// The figures of `runs` over `window` (`[from, to]` \[s\]; `None`: the whole runs).
    fn with_window(runs: &'a [Run], window: Option<(f64, f64)>) -> Result<Self, PlotError> {
        if let Some((a, b)) = window {
            if !(a.is_finite() && b.is_finite() && a < b) {
                return Err(PlotError::Draw(format!("time window [{a}, {b}] s: must be finite with from < to")));
            }
            let inside = runs
                .iter()
                .any(|r| r.trajectory.get(Col::Time).is_some_and(|t| t.iter().any(|&ti| ti >= a && ti <= b)));
            if !inside {
                return Err(PlotError::Draw(format!("time window [{a}, {b}] s: no rows of the run in it")));
            }
            return Ok(Self { runs, t0: a, t1: b, window: true });
        }
        let mut t0 = f64::INFINITY;
        let mut t1 = f64::NEG_INFINITY;
        for r in runs {
            let t = r.trajectory.column(Col::Time)?;
            t0 = t0.min(t.iter().copied().fold(f64::INFINITY, f64::min));
            t1 = t1.max(t.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        }
        if !(t0.is_finite() && t1.is_finite()) {
            return Err(PlotError::Draw("no finite time values".into()));
        }
        if t1 <= t0 {
            t1 = t0 + 1.0;
        }
        Ok(Self { runs, t0, t1, window: false })
    }

    /// The rows of `t` inside the drawn time range (all of them unless windowed).
    fn rows(&self, t: &[f64]) -> std::ops::Range<usize> {
        if !self.window {
            return 0..t.len();
        }
        // rows are in time order
        let a = t.partition_point(|&x| x < self.t0);
        let b = t.partition_point(|&x| x <= self.t1);
        a..b.max(a)
    }

    fn single(&self) -> bool {
        self.runs.len() == 1
    }

    fn series(&self, run: &Run, column: Col, scale: f64) -> Option<Vec<Vec<(f64, f64)>>> {
        let t = run.trajectory.get(Col::Time)?;
        let r = self.rows(t);
        let v: Vec<f64> = run.trajectory.get(column)?[r.clone()].iter().map(|x| x * scale).collect();
        let segs = decimate(&t[r], &v, self.t0, self.t1, DECIMATION_BUCKETS);
        if segs.is_empty() {
            None
        } else {
            Some(segs)
        }
    }

    fn label(&self, symbol: &str, run: &Run) -> String {
        if self.single() {
            symbol.to_string()
        } else {
            let label = format!("{symbol}: {}", truncate(&run.label, 22));
            // a run that ended early is still a result: its legend entry says how it ended
            if run.info.status == "ok" {
                label
            } else {
                format!("{label} ({})", run.info.status)
            }
        }
    }

    /// A panel of `measured` (solid, one per run) against `reference` (dashed; drawn once in
    /// black when all runs share it, else per run in its color).
    fn panel(
        &self,
        y_label: &str,
        measured: (Col, &str),
        reference: Option<(Col, &str)>,
        scale: f64,
        min_span: f64,
    ) -> Panel {
        let mut p = Panel { y_label: y_label.into(), min_span, ..Panel::default() };
        self.add_shades(&mut p);
        for (i, run) in self.runs.iter().enumerate() {
            if let Some(segments) = self.series(run, measured.0, scale) {
                let color = if self.single() { PALETTE[0] } else { run_color(i) };
                p.series.push(Series { label: self.label(measured.1, run), color, dashed: false, width: 2, segments });
            }
        }
        if let Some((col, sym)) = reference {
            let shared = self.runs.windows(2).all(|w| {
                match (
                    w[0].trajectory.get(col),
                    w[1].trajectory.get(col),
                    w[0].trajectory.get(Col::Time),
                    w[1].trajectory.get(Col::Time),
                ) {
                    (Some(a), Some(b), Some(ta), Some(tb)) => {
                        a.len() == b.len()
                            && ta == tb
                            && a.iter()
                                .zip(b)
                                .all(|(x, y)| (x - y).abs() <= 1e-12 * (1.0 + x.abs()) || (x.is_nan() && y.is_nan()))
                    }
                    _ => false,
                }
            });
            if shared {
                if let Some(segments) = self.series(&self.runs[0], col, scale) {
                    p.series.push(Series {
                        label: sym.to_string(),
                        color: REF_COLOR,
                        dashed: true,
                        width: 2,
                        segments,
                    });
                }
            } else {
                for (i, run) in self.runs.iter().enumerate() {
                    if let Some(segments) = self.series(run, col, scale) {
                        let color = if self.single() { REF_COLOR } else { run_color(i) };
                        p.series.push(Series { label: self.label(sym, run), color, dashed: true, width: 2, segments });
                    }
                }
            }
        }
        p
    }

    fn add_shades(&self, p: &mut Panel) {
        let count = self.runs.len();
        for (i, run) in self.runs.iter().enumerate() {
            let (Ok(t), Ok(flag)) = (run.trajectory.column(Col::Time), run.trajectory.in_contact()) else { continue };
            let r = self.rows(t);
            let s: Vec<(f64, f64)> = spans(&t[r.clone()], &flag[r])
                .into_iter()
                .map(|(a, b)| (a.max(self.t0), b.min(self.t1)))
                .filter(|(a, b)| a < b)
                .collect();
            if s.is_empty() {
                continue;
            }
            if self.single() {
                p.shades.push(Shade {
                    spans: s,
                    color: SHADE_COLOR,
                    mode: ShadeMode::Full,
                    label: "in contact".into(),
                });
            } else {
                p.shades.push(Shade {
                    spans: s,
                    color: run_color(i),
                    mode: ShadeMode::Strip { index: i, count },
                    label: format!("contact: {}", truncate(&run.label, 18)),
                });
            }
        }
    }

    fn title(&self, fig: Figure) -> String {
        let names: Vec<&str> = self.runs.iter().map(|r| r.label.as_str()).collect();
        let who =
            if self.single() { names[0].to_string() } else { format!("compare {}", truncate(&names.join(" vs "), 60)) };
        let who = if self.window { format!("{who} (t = {} to {} s)", self.t0, self.t1) } else { who };
        let caption = fig.caption();
        // what the always-on monitor saw (the ground, a flip) when no envelope stopped the run
        let warned: Vec<String> = self
            .runs
            .iter()
            .filter_map(|r| {
                r.info.warning.as_ref().map(|w| if self.single() { w.clone() } else { format!("{}: {w}", r.label) })
            })
            .collect();
        if warned.is_empty() {
            format!("{who} — {caption}")
        } else {
            // the warning before the caption: a long title is cut at its end
            format!("{who} — WARNING: {} — {caption}", truncate(&warned.join("; "), 90))
        }
    }

    fn subtitle(&self, extra: &str) -> String {
        let mut s = if self.single() {
            let i = &self.runs[0].info;
            let wall = match i.wall_x {
                Some(x) => format!("{} wall at x_wall = {x} m", i.contact_model),
                None => "no wall".into(),
            };
            format!("controller {} · {} model · {wall}", i.controller, i.model)
        } else {
            let parts: Vec<String> = self
                .runs
                .iter()
                .map(|r| format!("{}: {} controller, {} model", r.label, r.info.controller, r.info.model))
                .collect();
            truncate(&parts.join(" · "), 150)
        };
        let has_contact = self.runs.iter().any(|r| r.trajectory.in_contact().is_ok_and(|c| c.iter().any(|&b| b)));
        if has_contact {
            s.push_str(if self.single() {
                " · shaded: in contact"
            } else {
                " · strips at the top: contact phase of each run"
            });
        }
        if !extra.is_empty() {
            s.push_str(" · ");
            s.push_str(extra);
        }
        s
    }

    fn spec(&self, fig: Figure) -> Spec {
        let panels: Vec<Panel> = match fig {
            Figure::Uav => vec![
                self.panel("x [m]", (Col::X, "x"), Some((Col::XRef, "x* (reference)")), 1.0, 0.01),
                self.panel("y [m]", (Col::Y, "y"), Some((Col::YRef, "y* (reference)")), 1.0, 0.01),
                {
                    let deg = 180.0 / std::f64::consts::PI;
                    let mut p = self.panel(
                        "θ [deg]",
                        (Col::Theta, "θ"),
                        Some((Col::ThetaC, if self.single() { "θ_c (commanded)" } else { "θ_c" })),
                        deg,
                        1.0,
                    );
                    // A theta_c spike of the first instants (the controller's start-up) would
                    // scale the whole panel: show the range the run spends its time in, clip
                    // short excursions beyond it and mark them.
                    let raw: Vec<f64> = self
                        .runs
                        .iter()
                        .flat_map(|r| {
                            let t = r.trajectory.get(Col::Time).unwrap_or(&[]);
                            let rows = self.rows(t);
                            [Col::Theta, Col::ThetaC]
                                .into_iter()
                                .filter_map(move |c| r.trajectory.get(c).map(|v| v[rows.clone()].to_vec()))
                                .flatten()
                        })
                        .map(|v| v * deg)
                        .collect();
                    if let Some(lim) = robust_limits(&raw, p.min_span) {
                        clip_to(&mut p, lim, (self.t1 - self.t0) / 40.0);
                    }
                    p
                },
            ],
            Figure::Arm => vec![
                {
                    let mut p =
                        self.panel("d_e [m]", (Col::De, "d_e"), Some((Col::DeRef, "d_e* (reference)")), 1.0, 0.01);
                    // what the law commanded where it is not d_e* (the admittance's shaped set
                    // point, the guarded approach's stroke end); absent (NaN) for the others
                    for (i, run) in self.runs.iter().enumerate() {
                        if let Some(segments) = self.series(run, Col::DeCmd, 1.0) {
                            let color = if self.single() { CMD_COLOR } else { run_color(i) };
                            let label = self.label("d_e,cmd (the law's set point)", run);
                            p.series.push(Series { label, color, dashed: true, width: 1, segments });
                        }
                    }
                    p
                },
                self.panel("d_m [m]", (Col::Dm, "d_m"), Some((Col::DmRef, "d_m* (reference)")), 1.0, 0.01),
            ],
            Figure::Inputs => {
                let limits = |run: &Run| run.info.actuators.map(|a| [a.thrust, a.flap, a.f_m, a.f_e]);
                let rows = [
                    ("T [N]", Col::Thrust, "thrust"),
                    ("F [N]", Col::Flap, "flap"),
                    ("f_m [N]", Col::Fm, "f_m"),
                    ("f_e [N]", Col::Fe, "f_e"),
                ];
                rows.iter()
                    .enumerate()
                    .map(|(k, (label, col, _key))| {
                        let mut p = self.panel(label, (*col, col.name()), None, 1.0, 0.1);
                        let mut seen: Vec<[f64; 2]> = Vec::new();
                        for (i, run) in self.runs.iter().enumerate() {
                            if let Some(l) = limits(run) {
                                let lim = l[k];
                                if seen.contains(&lim) {
                                    continue;
                                }
                                seen.push(lim);
                                let (color, label) = if self.single() || i == 0 {
                                    (LIMIT_COLOR, "actuator limits".to_string())
                                } else {
                                    (run_color(i), format!("limits: {}", truncate(&run.label, 18)))
                                };
                                p.bands.push(Band { lo: lim[0], hi: lim[1], color, label });
                            }
                        }
                        p
                    })
                    .collect()
            }
            Figure::Contact => {
                let any_wall = self.runs.iter().any(|r| r.info.wall_x.is_some());
                let mut f = self.panel("f_c [N]", (Col::Fc, "f_c"), None, 1.0, 0.1);
                let mut d = self.panel("δ = x_e − x_wall [mm]", (Col::Penetration, "δ"), None, 1000.0, 1.0);
                if any_wall {
                    // Clearance before the first touch dwarfs the sub-millimetre penetration:
                    // show the penetrated side and clip the approach.
                    let max_pen = self
                        .runs
                        .iter()
                        .filter_map(|r| r.trajectory.get(Col::Penetration))
                        .flat_map(|c| c.iter().copied())
                        .filter(|v| v.is_finite())
                        .fold(f64::NEG_INFINITY, f64::max)
                        * 1000.0;
                    if max_pen > 0.0 {
                        let floor = -max_pen.max(0.5);
                        d.floor = Some(floor);
                        for s in &mut d.series {
                            s.segments = clip_below(std::mem::take(&mut s.segments), floor);
                        }
                        d.note = Some("δ < 0: clear of the wall (off scale below)".into());
                    }
                    d.series.push(Series {
                        label: "wall surface δ = 0".into(),
                        color: REF_COLOR,
                        dashed: true,
                        width: 1,
                        segments: vec![vec![(self.t0, 0.0), (self.t1, 0.0)]],
                    });
                } else {
                    let msg = "no wall in this scenario (contact.model = \"none\")";
                    f.series.clear();
                    d.series.clear();
                    f.note = Some(msg.into());
                    d.note = Some(msg.into());
                }
                vec![f, d]
            }
        };
        let extra = match fig {
            Figure::Inputs if self.runs.iter().all(|r| r.info.actuators.is_none()) => {
                "actuator limits unknown (old summary.json)"
            }
            Figure::Inputs => "tinted: beyond the actuator limits",
            _ => "",
        };
        let mut panels = panels;
        for p in &mut panels {
            metres_to_mm(p);
        }
        if let Some(p) = panels.first_mut() {
            p.legend_shades = true;
        }
        Spec { title: self.title(fig), subtitle: self.subtitle(extra), t_range: (self.t0, self.t1), panels }
    }
}

// ---------------------------------------------------------------- rendering

pub(crate) fn draw_err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// The smallest and largest value of the panel's series (infinite when it has none).
pub(crate) fn data_range(p: &Panel) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in &p.series {
        for seg in &s.segments {
            for &(_, v) in seg {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    (lo, hi)
}

/// Below this span of the data (or of the smallest span shown) a panel in metres is drawn in
/// millimetres \[m\].
pub const MM_BELOW: f64 = 0.1;

/// A panel whose label is in metres (`... [m]`) and whose data spans less than [`MM_BELOW`] is
/// drawn in millimetres: values, smallest span and floor times 1000, the label `[mm]`.
pub(crate) fn metres_to_mm(p: &mut Panel) {
    let Some(stem) = p.y_label.strip_suffix("[m]") else { return };
    let (lo, hi) = p.limits.unwrap_or_else(|| data_range(p));
    if !(lo.is_finite() && hi.is_finite()) || (hi - lo).max(p.min_span) >= MM_BELOW {
        return;
    }
    p.y_label = format!("{stem}[mm]");
    for s in &mut p.series {
        for seg in &mut s.segments {
            for q in seg.iter_mut() {
                q.1 *= 1000.0;
            }
        }
    }
    p.min_span *= 1000.0;
    p.floor = p.floor.map(|f| f * 1000.0);
    p.limits = p.limits.map(|(a, b)| (a * 1000.0, b * 1000.0));
    for o in &mut p.off_scale {
        o.2 *= 1000.0;
    }
}

/// Fraction of the samples at each end that the theta panel's range treats as excursions (see
/// docs/figures.md): the range is the quantiles `ROBUST_TRIM` and `1 - ROBUST_TRIM` of the samples,
/// widened by half their span on each side.
pub const ROBUST_TRIM: f64 = 0.02;

/// The range a signal spends its time in, when short excursions would blow up its panel: the
/// [`ROBUST_TRIM`] and `1 - ROBUST_TRIM` quantiles of `values` (rows are equally spaced in time,
/// so a quantile of the rows is one of the time), widened by half their span (at least
/// `min_span`) on each side. `None` when every value lies in that widened range, or when
/// clipping would gain less than a third of the full span.
pub(crate) fn robust_limits(values: &[f64], min_span: f64) -> Option<(f64, f64)> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.len() < 20 {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
    let (qlo, qhi) = (q(ROBUST_TRIM), q(1.0 - ROBUST_TRIM));
    let (min, max) = (v[0], v[v.len() - 1]);
    let widen = 0.5 * (qhi - qlo).max(min_span);
    let (lo, hi) = ((qlo - widen).max(min), (qhi + widen).min(max));
    let full = max - min;
    if (min >= lo && max <= hi) || hi - lo > full * (2.0 / 3.0) {
        return None;
    }
    Some((lo, hi))
}

/// Show `p` over `lim` only: points beyond are drawn at its edge, and each excursion's extreme
/// is recorded in [`Panel::off_scale`] (drawn as a marker with its value); of the excursions of
/// one series to one side less than `merge_dt` apart only the most extreme is kept.
pub(crate) fn clip_to(p: &mut Panel, (lo, hi): (f64, f64), merge_dt: f64) {
    p.limits = Some((lo, hi));
    for (k, s) in p.series.iter_mut().enumerate() {
        for seg in &mut s.segments {
            // (t, v) of the current excursion's extreme, and its side (+1 above, -1 below)
            let mut ext: Option<(f64, f64, i8)> = None;
            for q in seg.iter_mut() {
                let side = if q.1 > hi {
                    1
                } else if q.1 < lo {
                    -1
                } else {
                    0
                };
                match (ext, side) {
                    (Some(e), _) if side != e.2 => {
                        p.off_scale.push((k, e.0, e.1));
                        ext = (side != 0).then_some((q.0, q.1, side));
                    }
                    (None, s) if s != 0 => ext = Some((q.0, q.1, s)),
                    (Some(e), _) if (q.1 - e.1) * f64::from(side) > 0.0 => ext = Some((q.0, q.1, side)),
                    _ => {}
                }
                q.1 = q.1.clamp(lo, hi);
            }
            if let Some(e) = ext {
                p.off_scale.push((k, e.0, e.1));
            }
        }
    }
    let mut kept: Vec<(usize, f64, f64)> = Vec::new();
    for o in std::mem::take(&mut p.off_scale) {
        let above = o.2 > hi;
        match kept.iter_mut().rev().find(|k| k.0 == o.0 && (k.2 > hi) == above) {
            Some(k) if (o.1 - k.1).abs() < merge_dt => {
                if (o.2 - k.2) * if above { 1.0 } else { -1.0 } > 0.0 {
                    *k = o;
                }
            }
            _ => kept.push(o),
        }
    }
    p.off_scale = kept;
}

/// The legend entry of [`Panel::off_scale`]'s markers.
const OFF_SCALE_LABEL: &str = "clipped: peak value";

pub(crate) fn y_range(p: &Panel) -> (f64, f64) {
    let (mut lo, mut hi) = p.limits.unwrap_or_else(|| data_range(p));
    for b in &p.bands {
        lo = lo.min(b.lo);
        hi = hi.max(b.hi);
    }
    if let Some(f) = p.floor {
        lo = lo.max(f);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    if hi - lo < p.min_span {
        let c = 0.5 * (hi + lo);
        lo = c - 0.5 * p.min_span;
        hi = c + 0.5 * p.min_span;
    }
    let pad = 0.07 * (hi - lo);
    // room at the top for the contact strips of several runs
    let strips = p.shades.iter().filter(|s| matches!(s.mode, ShadeMode::Strip { .. })).count();
    let top = STRIP_FRACTION * strips as f64 * (hi - lo);
    (lo - pad, hi + pad + top)
}

/// The finest tick step plotters may choose for `span` with at most `labels` ticks: it picks
/// steps of 1, 2 or 5 times a power of ten, counting the ticks inside the range, so a step with
/// up to `labels + 1` intervals can pass.
fn finest_tick_step(span: f64, labels: usize) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let mut best = 10f64.powf(span.log10().floor() + 1.0);
    let mut k = span.log10().floor() as i32;
    'search: loop {
        for m in [5.0, 2.0, 1.0] {
            let step = m * 10f64.powi(k);
            if span / step > (labels + 1) as f64 {
                break 'search;
            }
            best = step;
        }
        k -= 1;
    }
    best
}

/// Tick labels with as many decimals as the finest possible tick step needs, no more.
pub(crate) fn tick_formatter(span: f64, labels: usize) -> impl Fn(&f64) -> String {
    let step = finest_tick_step(span, labels);
    let decimals = (-(step.log10() + 1e-9).floor()).clamp(0.0, 9.0) as usize;
    move |v: &f64| {
        let s = format!("{v:.decimals$}");
        // no "-0.00"
        if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
            s.trim_start_matches('-').to_string()
        } else {
            s
        }
    }
}

/// How thick polylines are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Joins {
    /// One path per polyline (SVG: the viewer joins with a miter limit).
    Path,
    /// One path per piece (bitmap: no joins, so no miter spikes).
    Separate,
}

/// Dashes along a polyline, `on` pixels drawn and `off` skipped, as data-space pieces; `px` is
/// pixels per data unit along (t, y).
fn dash_pieces(seg: &[(f64, f64)], px: (f64, f64), on: f64, off: f64) -> Vec<((f64, f64), (f64, f64))> {
    let mut out = Vec::new();
    let mut drawing = true;
    let mut left = on; // pixels left in the current dash or gap
    for w in seg.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = ((b.0 - a.0) * px.0).hypot((b.1 - a.1) * px.1);
        if len <= 0.0 || !len.is_finite() {
            continue;
        }
        let at = |s: f64| (a.0 + (b.0 - a.0) * s / len, a.1 + (b.1 - a.1) * s / len);
        let mut pos = 0.0;
        while pos < len {
            let step = left.min(len - pos);
            if drawing {
                out.push((at(pos), at(pos + step)));
            }
            pos += step;
            left -= step;
            if left <= 1e-9 {
                drawing = !drawing;
                left = if drawing { on } else { off };
            }
        }
    }
    out
}

pub(crate) fn render<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &Spec,
    mode: Joins,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(draw_err)?;
    let (head, body) = root.split_vertically(TITLE_H);
    let title_style = TextStyle::from((FONT, 26).into_font()).color(&BLACK);
    let sub_style = TextStyle::from((FONT, 17).into_font()).color(&RGBColor(80, 80, 80));
    head.draw(&Text::new(spec.title.clone(), (24, 14), title_style)).map_err(draw_err)?;
    head.draw(&Text::new(spec.subtitle.clone(), (24, 52), sub_style)).map_err(draw_err)?;

    let n = spec.panels.len();
    let mut rest = body;
    for (k, panel) in spec.panels.iter().enumerate() {
        let last = k + 1 == n;
        let area = if last {
            rest.clone()
        } else {
            let (a, b) = rest.split_vertically(PANEL_H);
            rest = b;
            a
        };
        draw_panel(&area, panel, spec.t_range, last, mode)?;
    }
    root.present().map_err(draw_err)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    (t0, t1): (f64, f64),
    last: bool,
    mode: Joins,
) -> Result<(), PlotError> {
    let (w, _) = area.dim_in_pixel();
    let (plot_area, legend_area) = area.split_horizontally(w.saturating_sub(LEGEND_W));
    let (y0, y1) = y_range(p);
    let mut chart = ChartBuilder::on(&plot_area)
        .margin_top(10)
        .margin_right(26)
        .margin_left(8)
        .x_label_area_size(if last { 34 + BOTTOM_EXTRA } else { 34 })
        .y_label_area_size(Y_LABEL_W)
        .build_cartesian_2d(t0..t1, y0..y1)
        .map_err(draw_err)?;
    let xf = tick_formatter(t1 - t0, X_LABELS);
    let yf = tick_formatter(y1 - y0, Y_LABELS);
    chart
        .configure_mesh()
        .x_desc(if last { "t [s]" } else { "" })
        .y_desc(p.y_label.clone())
        .label_style((FONT, 17))
        .axis_desc_style((FONT, 20))
        .x_labels(X_LABELS)
        .y_labels(Y_LABELS)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(244, 244, 244))
        .max_light_lines(1)
        .axis_style(RGBColor(90, 90, 90))
        .draw()
        .map_err(draw_err)?;

    // shaded spans first, under everything
    for s in &p.shades {
        let (lo, hi, alpha) = match s.mode {
            ShadeMode::Full => (y0, y1, 0.22),
            ShadeMode::Strip { index, count } => {
                // y_range reserved STRIP_FRACTION of the data span per run above the data
                let span = (y1 - y0) / (1.0 + 2.0 * 0.07 + STRIP_FRACTION * count as f64);
                let h = STRIP_FRACTION * span;
                let top = y1 - index as f64 * h;
                (top - 0.7 * h, top, 0.8)
            }
        };
        chart
            .draw_series(s.spans.iter().map(|&(a, b)| Rectangle::new([(a, lo), (b, hi)], s.color.mix(alpha).filled())))
            .map_err(draw_err)?;
    }
    // saturated regions beyond the limits, and the limit lines
    for b in &p.bands {
        let tint = b.color.mix(0.09).filled();
        if b.hi < y1 {
            chart.draw_series(std::iter::once(Rectangle::new([(t0, b.hi), (t1, y1)], tint))).map_err(draw_err)?;
        }
        if b.lo > y0 {
            chart.draw_series(std::iter::once(Rectangle::new([(t0, y0), (t1, b.lo)], tint))).map_err(draw_err)?;
        }
        for v in [b.lo, b.hi] {
            chart
                .draw_series(DashedLineSeries::new(vec![(t0, v), (t1, v)], 10, 6, b.color.stroke_width(2)))
                .map_err(draw_err)?;
        }
    }
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    let px = (pw as f64 / (t1 - t0), ph as f64 / (y1 - y0));
    for s in &p.series {
        let style = s.color.stroke_width(s.width);
        for seg in &s.segments {
            if seg.len() == 1 {
                chart.draw_series(std::iter::once(Circle::new(seg[0], 2, s.color.filled()))).map_err(draw_err)?;
            } else if mode == Joins::Separate {
                // plotters joins thick polylines with unlimited miters: a sharp reversal (a
                // decimated min/max zigzag) would draw a long spike. Separate pieces have no joins.
                let pieces = if s.dashed {
                    dash_pieces(seg, px, 9.0, 6.0)
                } else {
                    seg.windows(2).map(|w| (w[0], w[1])).collect()
                };
                chart
                    .draw_series(pieces.into_iter().map(|(a, b)| PathElement::new(vec![a, b], style)))
                    .map_err(draw_err)?;
            } else if s.dashed {
                chart.draw_series(DashedLineSeries::new(seg.iter().copied(), 9, 6, style)).map_err(draw_err)?;
            } else {
                chart.draw_series(LineSeries::new(seg.iter().copied(), style)).map_err(draw_err)?;
            }
        }
    }
    if let Some((lo, hi)) = p.limits {
        // clipped excursions: a triangle at the edge pointing off scale, and the extreme value;
        // markers of several runs at the same place are stacked along the edge, not overprinted
        let label_style = TextStyle::from((FONT, 15).into_font()).color(&BLACK);
        let mut placed: Vec<(bool, i32)> = Vec::new();
        for &(k, t, v) in &p.off_scale {
            let color = p.series.get(k).map_or(REF_COLOR, |s| s.color);
            let above = v > hi;
            let edge = (t, if above { hi } else { lo });
            let x = chart.backend_coord(&edge).0;
            let n = placed.iter().filter(|(a, px)| *a == above && (px - x).abs() < 60).count() as i32;
            placed.push((above, x));
            let tip: i32 = if above { -10 } else { 10 };
            // the n-th marker of a group: its triangle and value (in the run's colour) to the
            // right of the others'
            let (dx, dy) = (52 * n, if above { -12 } else { 0 });
            let marker = EmptyElement::at(edge)
                + Polygon::new(vec![(dx - 7, 0), (dx + 7, 0), (dx, tip)], color.filled())
                + Text::new(format!("{v:.1}"), (dx + 10, dy), label_style.clone().color(&color));
            chart.draw_series(std::iter::once(marker)).map_err(draw_err)?;
        }
    }
    if let Some(note) = &p.note {
        let (pw, ph) = chart.plotting_area().dim_in_pixel();
        let style = TextStyle::from((FONT, 18).into_font()).color(&RGBColor(90, 90, 90));
        let no_data = p.series.is_empty();
        let pos = if no_data { (pw as i32 / 2 - 230, ph as i32 / 2 - 10) } else { (10, ph as i32 - 28) };
        chart.plotting_area().strip_coord_spec().draw(&Text::new(note.clone(), pos, style)).map_err(draw_err)?;
    }
    draw_legend(&legend_area, p)
}

/// The shadings a panel's legend lists: the contact shading once per figure (its first panel).
pub(crate) fn legend_shades(p: &Panel) -> impl Iterator<Item = &Shade> {
    p.shades.iter().filter(|_| p.legend_shades)
}

fn draw_legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), PlotError> {
    let style = TextStyle::from((FONT, 17).into_font()).color(&BLACK);
    let mut y = 22;
    let x0 = 8;
    for s in legend_shades(p) {
        let alpha = if matches!(s.mode, ShadeMode::Full) { 0.22 } else { 0.8 };
        area.draw(&Rectangle::new([(x0, y - 7), (x0 + 34, y + 7)], s.color.mix(alpha).filled())).map_err(draw_err)?;
        area.draw(&Text::new(s.label.clone(), (x0 + 44, y - 9), style.clone())).map_err(draw_err)?;
        y += 26;
    }
    for b in &p.bands {
        area.draw(&DashedPathElement::new(vec![(x0, y), (x0 + 34, y)], 8, 5, b.color.stroke_width(2)))
            .map_err(draw_err)?;
        area.draw(&Text::new(b.label.clone(), (x0 + 44, y - 9), style.clone())).map_err(draw_err)?;
        y += 26;
    }
    for s in &p.series {
        let st = s.color.stroke_width(s.width.max(2));
        if s.dashed {
            area.draw(&DashedPathElement::new(vec![(x0, y), (x0 + 34, y)], 8, 5, st)).map_err(draw_err)?;
        } else {
            area.draw(&PathElement::new(vec![(x0, y), (x0 + 34, y)], st)).map_err(draw_err)?;
        }
        area.draw(&Text::new(s.label.clone(), (x0 + 44, y - 9), style.clone())).map_err(draw_err)?;
        y += 26;
    }
    if !p.off_scale.is_empty() {
        let c = RGBColor(90, 90, 90);
        area.draw(&Polygon::new(vec![(x0 + 3, y + 5), (x0 + 15, y + 5), (x0 + 9, y - 6)], c.filled()))
            .map_err(draw_err)?;
        area.draw(&Polygon::new(vec![(x0 + 19, y - 5), (x0 + 31, y - 5), (x0 + 25, y + 6)], c.filled()))
            .map_err(draw_err)?;
        area.draw(&Text::new(OFF_SCALE_LABEL, (x0 + 44, y - 9), style)).map_err(draw_err)?;
    }
    Ok(())
}

// ---------------------------------------------------------------- files

/// Write `bytes` to `path` under a temporary name first, so that no half-written figure exists.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    let tmp = path.with_extension(format!("{}.partial", path.extension().and_then(|e| e.to_str()).unwrap_or("")));
    let io = |source| PlotError::Io { path: path.to_path_buf(), source, hint: "" };
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

pub(crate) fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, PlotError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        let mut writer = enc.write_header().map_err(draw_err)?;
        writer.write_image_data(rgb).map_err(draw_err)?;
    }
    Ok(out)
}

/// Render one figure of `runs` (one run, or several overlaid) into PNG bytes and SVG text.
pub fn render_figure(runs: &[Run], fig: Figure) -> Result<(Vec<u8>, String), PlotError> {
    render_figure_in(runs, fig, None)
}

/// [`render_figure`] over the time window `[from, to]` \[s\] only (`None`: the whole runs).
pub fn render_figure_in(runs: &[Run], fig: Figure, window: Option<(f64, f64)>) -> Result<(Vec<u8>, String), PlotError> {
    if runs.is_empty() {
        return Err(PlotError::Draw("no runs to draw".into()));
    }
    ensure_font()?;
    let spec = Builder::with_window(runs, window)?.spec(fig);
    let size = fig.size();
    let mut rgb = vec![255u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        render(&root, &spec, Joins::Separate)?;
    }
    let png = encode_png(&rgb, size)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        render(&root, &spec, Joins::Path)?;
    }
    Ok((png, svg))
}

/// Draw all four figures of `runs` into `dir` (`fig4_uav.png`, `fig4_uav.svg`, ...); one run gets
/// its own figures, several runs are overlaid. Returns the files written.
pub fn draw_all(runs: &[Run], dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    draw_all_in(runs, dir, None)
}

/// [`draw_all`] over the time window `[from, to]` \[s\] only (`aeroarm plot --from/--to`; the
/// titles give the window; `None`: the whole runs).
pub fn draw_all_in(runs: &[Run], dir: &Path, window: Option<(f64, f64)>) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    for fig in Figure::ALL {
        let (png, svg) = render_figure_in(runs, fig, window)?;
        let [png_name, svg_name] = fig.file_names();
        for (name, bytes) in [(png_name, png.as_slice()), (svg_name, svg.as_bytes())] {
            let path = dir.join(name);
            write_atomic(&path, bytes)?;
            written.push(path);
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_of_a_long_run_have_at_most_the_documented_points_per_series() {
        // a run far longer than MAX_MEMORY_ROWS: 10^6 rows, some in contact
        let rows = 1_000_000;
        let names: Vec<String> = crate::FIGURE_COLUMNS.iter().map(|c| c.name().to_string()).collect();
        let columns = crate::FIGURE_COLUMNS
            .iter()
            .enumerate()
            .map(|(j, c)| {
                (0..rows)
                    .map(|i| match c {
                        Col::Time => i as f64 * 1e-3,
                        Col::Contact => f64::from(i % 5000 < 1000),
                        _ => (i as f64 * 1e-3 * (j + 1) as f64).sin(),
                    })
                    .collect()
            })
            .collect();
        let summary = aeroarm_io::Summary::parse(
            r#"{"status":"ok","scenario":"long","controller":"paper","model":"full","contact_model":"kelvin-voigt",
                "wall_x":1.1,"actuators":{"T":[0,30],"F":[-3,3],"f_m":[-7,7],"f_e":[-6,5]}}"#,
            "mem",
        )
        .unwrap();
        let run = Run::new(&summary, crate::Trajectory::from_columns(names, columns), "mem").unwrap();
        let runs = [run];
        let b = Builder::new(&runs).unwrap();
        for fig in Figure::ALL {
            let spec = b.spec(fig);
            let mut n_series = 0;
            for p in &spec.panels {
                for s in &p.series {
                    let points: usize = s.segments.iter().map(Vec::len).sum();
                    assert!(points <= MAX_SERIES_POINTS, "{fig:?} {}: {points} points", s.label);
                    n_series += 1;
                }
            }
            assert!(n_series > 0, "{fig:?}");
        }
    }

    /// A synthetic single run of `secs` s at 100 Hz: `f(column, t)` gives each figure column.
    fn synthetic(secs: f64, f: impl Fn(Col, f64) -> f64) -> Run {
        let n = (secs * 100.0) as usize + 1;
        let names: Vec<String> = crate::FIGURE_COLUMNS.iter().map(|c| c.name().to_string()).collect();
        let columns = crate::FIGURE_COLUMNS
            .iter()
            .map(|&c| (0..n).map(|i| if c == Col::Time { i as f64 * 0.01 } else { f(c, i as f64 * 0.01) }).collect())
            .collect();
        let summary = aeroarm_io::Summary::parse(
            r#"{"status":"ok","scenario":"syn","controller":"paper","model":"full","contact_model":"kelvin-voigt",
                "wall_x":1.1,"actuators":{"T":[0,30],"F":[-3,3],"f_m":[-7,7],"f_e":[-6,5]}}"#,
            "syn",
        )
        .unwrap();
        Run::new(&summary, crate::Trajectory::from_columns(names, columns), "syn").unwrap()
    }

    /// Docking-like: contact from 35 s, x 0 -> 0.8 m, y 5 mm above y* = 1 m, d_m -16 mm,
    /// theta 3 deg, theta_c 13 deg during the first 0.8 s.
    fn docking_like(c: Col, t: f64) -> f64 {
        let deg = std::f64::consts::PI / 180.0;
        match c {
            Col::Contact => f64::from(t >= 35.0),
            Col::X => 0.8 * (t / 15.0).min(1.0),
            Col::XRef => 0.75 * (t / 15.0).min(1.0),
            Col::Y => 1.0 + 0.005 * (1.0 - (-t).exp()),
            Col::YRef => 1.0,
            Col::De => 0.05 + 0.1 * ((t - 30.0) / 10.0).clamp(0.0, 1.0),
            Col::DeRef => 0.05 + 0.15 * ((t - 30.0) / 10.0).clamp(0.0, 1.0),
            Col::Dm => -0.016 * (1.0 - (-t / 5.0).exp()),
            Col::DmRef => 0.0,
            Col::Theta => 3.0 * deg + 0.2 * deg * (t / 7.0).sin(),
            Col::ThetaC if t < 0.8 => 13.0 * deg,
            Col::ThetaC => 3.0 * deg,
            Col::Fc => f64::from(t >= 35.0) * 0.6,
            Col::Penetration => {
                if t >= 35.0 {
                    0.0005
                } else {
                    -0.2
                }
            }
            _ => 1.0,
        }
    }

    #[test]
    fn the_in_contact_legend_appears_once_per_figure() {
        let runs = [synthetic(60.0, docking_like)];
        let b = Builder::new(&runs).unwrap();
        for fig in Figure::ALL {
            let spec = b.spec(fig);
            assert!(spec.panels.iter().all(|p| !p.shades.is_empty()), "{fig:?}: every panel shaded");
            let n: usize =
                spec.panels.iter().map(|p| legend_shades(p).filter(|s| s.label == "in contact").count()).sum();
            assert_eq!(n, 1, "{fig:?}: `in contact` legend entries");
        }
    }

    #[test]
    fn panels_of_millimetre_range_are_in_millimetres() {
        let runs = [synthetic(60.0, docking_like)];
        let b = Builder::new(&runs).unwrap();
        let uav = b.spec(Figure::Uav);
        assert_eq!(uav.panels[0].y_label, "x [m]", "0.8 m of range stays in metres");
        assert_eq!(uav.panels[1].y_label, "y [mm]", "5 mm of range");
        let (lo, hi) = data_range(&uav.panels[1]);
        assert!((lo - 1000.0).abs() < 1e-6 && (hi - 1005.0).abs() < 0.01, "y in mm: {lo}..{hi}");
        let arm = b.spec(Figure::Arm);
        assert_eq!(arm.panels[0].y_label, "d_e [m]", "0.15 m of range");
        assert_eq!(arm.panels[1].y_label, "d_m [mm]", "16 mm of range");
        let (lo, _) = data_range(&arm.panels[1]);
        assert!((lo + 16.0).abs() < 0.1, "d_m in mm: {lo}");
        // the threshold: a range just above it stays in metres
        let wide = [synthetic(60.0, |c, t| if c == Col::Y { 1.0 + 0.11 * t / 60.0 } else { docking_like(c, t) })];
        assert_eq!(Builder::new(&wide).unwrap().spec(Figure::Uav).panels[1].y_label, "y [m]");
    }

    #[test]
    fn the_theta_panel_clips_a_short_start_up_spike_and_marks_it() {
        let runs = [synthetic(60.0, docking_like)];
        let spec = Builder::new(&runs).unwrap().spec(Figure::Uav);
        let th = &spec.panels[2];
        let (y0, y1) = y_range(th);
        assert!(y1 < 13.0 && y0 < 2.8 && y1 > 3.2, "range {y0}..{y1} holds theta, not the 13 deg spike");
        assert!(th.series.iter().flat_map(|s| s.segments.iter().flatten()).all(|p| p.1 <= y1 && p.1 >= y0));
        assert_eq!(th.off_scale.len(), 1, "{:?}", th.off_scale);
        let (k, t, v) = th.off_scale[0];
        assert!(th.series[k].label.starts_with("θ_c") && t < 0.8 && (v - 13.0).abs() < 1e-9, "{:?}", th.off_scale);
        // two runs with their own spikes: one marker each, in the run's colour
        let other =
            synthetic(60.0, |c, t| if c == Col::ThetaC && t < 0.8 { -9f64.to_radians() } else { docking_like(c, t) });
        let two = [synthetic(60.0, docking_like), other];
        let th = &Builder::new(&two).unwrap().spec(Figure::Uav).panels[2];
        let peaks: Vec<(String, f64)> = th.off_scale.iter().map(|o| (th.series[o.0].label.clone(), o.2)).collect();
        assert_eq!(peaks.len(), 2, "{peaks:?}");
        assert!(peaks[0].0.starts_with("θ_c: syn") && (peaks[0].1 - 13.0).abs() < 1e-9, "{peaks:?}");
        assert!(
            (peaks[1].1 + 9.0).abs() < 1e-9 && th.series[th.off_scale[1].0].color != th.series[th.off_scale[0].0].color
        );
        // without the spike the whole range is shown
        let calm =
            [synthetic(60.0, |c, t| if c == Col::ThetaC { docking_like(Col::Theta, t) } else { docking_like(c, t) })];
        let th = &Builder::new(&calm).unwrap().spec(Figure::Uav).panels[2];
        assert!(th.limits.is_none() && th.off_scale.is_empty());
        // a long excursion is the signal, not a spike: shown whole
        let long =
            [synthetic(
                60.0,
                |c, t| {
                    if c == Col::ThetaC && t < 20.0 {
                        13.0_f64.to_radians()
                    } else {
                        docking_like(c, t)
                    }
                },
            )];
        let th = &Builder::new(&long).unwrap().spec(Figure::Uav).panels[2];
        assert!(th.limits.is_none() && y_range(th).1 > 13.0);
    }

    #[test]
    fn a_time_window_draws_only_its_rows() {
        let runs = [synthetic(60.0, docking_like)];
        let b = Builder::with_window(&runs, Some((10.0, 20.0))).unwrap();
        for fig in Figure::ALL {
            let spec = b.spec(fig);
            assert_eq!(spec.t_range, (10.0, 20.0));
            assert!(spec.title.contains("t = 10 to 20 s"), "{}", spec.title);
            let mut points = 0;
            for p in &spec.panels {
                for s in &p.series {
                    let pts: Vec<f64> = s.segments.iter().flatten().map(|p| p.0).collect();
                    assert!(pts.iter().all(|&t| (10.0..=20.0).contains(&t)), "{fig:?} {}", s.label);
                    points += pts.len();
                }
            }
            assert!(points > 0, "{fig:?}");
        }
        // contact shading clipped to the window; none before contact
        let b = Builder::with_window(&runs, Some((30.0, 40.0))).unwrap();
        let sp = &b.spec(Figure::Uav).panels[0].shades[0].spans;
        assert!(sp.len() == 1 && (sp[0].0 - 35.0).abs() < 1e-9 && sp[0].1 == 40.0, "{sp:?}");
        for bad in [(20.0, 10.0), (5.0, 5.0), (f64::NAN, 1.0), (70.0, 80.0)] {
            assert!(Builder::with_window(&runs, Some(bad)).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn decimation_keeps_every_extremum_and_endpoints() {
        // 60 001 samples of a fast oscillation with one spike: far more than the buckets
        let n = 60_001;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let mut v: Vec<f64> = t.iter().map(|&x| (2.0 * std::f64::consts::PI * 37.0 * x).sin()).collect();
        v[12_345] = 5.0;
        v[40_000] = -4.0;
        let segs = decimate(&t, &v, 0.0, 60.0, 1000);
        assert_eq!(segs.len(), 1);
        let s = &segs[0];
        assert!(s.len() <= 4 * 1000, "{} points", s.len());
        assert!(s.len() < n / 10);
        assert!(s.contains(&(t[12_345], 5.0)) && s.contains(&(t[40_000], -4.0)));
        assert_eq!(s.first(), Some(&(0.0, v[0])));
        assert_eq!(s.last(), Some(&(t[n - 1], v[n - 1])));
        assert!(s.windows(2).all(|w| w[0].0 < w[1].0), "time order");
        // every bucket's max and min survive: the envelope matches
        for b in 0..1000 {
            let (a, z) = (b * 60, (b + 1) * 60);
            let in_b = |p: &&(f64, f64)| p.0 >= a as f64 * 1e-3 - 1e-12 && p.0 < z as f64 * 1e-3 - 1e-12;
            let kept_max = s.iter().filter(in_b).map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            let true_max = v[a..z.min(n)].iter().copied().fold(f64::NEG_INFINITY, f64::max);
            assert_eq!(kept_max, true_max, "bucket {b}");
        }
    }

    #[test]
    fn decimation_splits_at_non_finite_and_keeps_short_series() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let v = [1.0, f64::NAN, 2.0, 3.0, f64::INFINITY];
        assert_eq!(decimate(&t, &v, 0.0, 4.0, 1000), vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
        assert!(decimate(&t, &[f64::NAN; 5], 0.0, 4.0, 1000).is_empty());
    }

    #[test]
    fn dashes_alternate_along_the_pixel_length() {
        // 30 px along t at 1 px per unit: dashes [0, 9], [15, 24], then [30, 30] is empty
        let d = dash_pieces(&[(0.0, 0.0), (10.0, 0.0), (30.0, 0.0)], (1.0, 1.0), 9.0, 6.0);
        let ends: Vec<(f64, f64)> = d.iter().map(|(a, b)| (a.0, b.0)).collect();
        assert_eq!(ends, vec![(0.0, 9.0), (15.0, 24.0)]);
        // a dash crossing a vertex continues on the next piece
        let d = dash_pieces(&[(0.0, 0.0), (5.0, 0.0), (5.0, 10.0)], (1.0, 1.0), 9.0, 6.0);
        assert_eq!(d[0], ((0.0, 0.0), (5.0, 0.0)));
        assert_eq!(d[1], ((5.0, 0.0), (5.0, 4.0)));
    }

    #[test]
    fn contact_spans() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(spans(&t, &[false, true, true, false, true, true]), vec![(1.0, 3.0), (4.0, 5.0)]);
        assert!(spans(&t, &[false; 6]).is_empty());
    }

    #[test]
    fn ticks_have_enough_decimals_and_no_negative_zero() {
        let f = tick_formatter(0.01, 7);
        assert_eq!(f(&0.995), "0.995");
        assert_eq!(tick_formatter(60.0, 13)(&-0.0), "0");
        assert_eq!(tick_formatter(1.0, 7)(&-0.0001), "0.0");
        assert_eq!(tick_formatter(35.0, 7)(&30.0), "30");
        assert_eq!(tick_formatter(10.0, 13)(&3.0), "3", "integer steps, no decimals");
        assert_eq!(tick_formatter(0.5, 13)(&0.25), "0.25", "a 0.05 step needs two");
    }

    #[test]
    fn tick_steps_are_one_two_five() {
        assert_eq!(finest_tick_step(10.0, 13), 1.0);
        assert_eq!(finest_tick_step(60.0, 13), 5.0);
        assert_eq!(finest_tick_step(1.0, 7), 0.2);
        assert!((finest_tick_step(0.01, 7) - 0.002).abs() < 1e-15);
    }
}
