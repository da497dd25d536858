//! The figures' chart: a figure described as data (`Spec`: panels of decimated series, bands
//! of allowed ranges and shaded spans), rendered by one function on any plotters backend, so PNG
//! and SVG show the same thing (`render_png_svg`), for every plant family's figures
//! ([`crate::figures`], [`crate::figures3d`]) and, for its font, axes and files, the sweep's and
//! the bench's ([`crate::campaign`], [`crate::bench`](mod@crate::bench)). Text is rasterized with
//! the DejaVu Sans font embedded in this crate (no system font library is consulted).

use crate::PlotError;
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
pub(crate) const LEGEND_W: u32 = 290;
pub(crate) const Y_LABEL_W: u32 = 110;
pub(crate) const X_LABELS: usize = 13;
/// Height of one run's contact strip, as a fraction of the panel's data span.
pub(crate) const STRIP_FRACTION: f64 = 0.035;
pub(crate) const Y_LABELS: usize = 7;
/// Buckets of the min/max decimation: about one per pixel column of the plotting area.
pub const DECIMATION_BUCKETS: usize = 1000;
/// At most this many points per series (per run and column) in a figure, whatever the run's
/// length: the first, last, smallest and largest sample of each of the [`DECIMATION_BUCKETS`].
/// The samples themselves are at most [`aeroarm_io::MAX_MEMORY_ROWS`] rows of the run (every
/// row of shorter runs; every 2^k-th row of longer ones), so the figures' memory is bounded too.
pub const MAX_SERIES_POINTS: usize = 4 * DECIMATION_BUCKETS;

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

pub(crate) fn run_color(i: usize) -> RGBColor {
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

pub(crate) fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(n - 1).collect();
        t.push('…');
        t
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
pub(crate) const OFF_SCALE_LABEL: &str = "clipped: peak value";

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
pub(crate) fn finest_tick_step(span: f64, labels: usize) -> f64 {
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
pub(crate) fn dash_pieces(seg: &[(f64, f64)], px: (f64, f64), on: f64, off: f64) -> Vec<((f64, f64), (f64, f64))> {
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

pub(crate) fn draw_panel<DB: DrawingBackend>(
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

pub(crate) fn draw_legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), PlotError> {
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

/// A figure of one plant family ([`crate::figures::Figure`], [`crate::figures3d::Figure3`]):
/// what it is called, how many panels it has and what it shows; its size and files follow.
pub trait Sheet: Copy {
    /// File stem (`fig4_uav` → `fig4_uav.png`, `fig4_uav.svg`).
    fn stem(self) -> &'static str;
    /// The number of panels, stacked.
    fn panels(self) -> u32;
    /// What the figure shows (the end of its title).
    fn caption(self) -> &'static str;
    /// Size in pixels (width, height).
    fn size(self) -> (u32, u32) {
        (WIDTH, TITLE_H + self.panels() * PANEL_H + BOTTOM_EXTRA)
    }
    /// The file names this figure writes.
    fn file_names(self) -> [String; 2] {
        [format!("{}.png", self.stem()), format!("{}.svg", self.stem())]
    }
}

/// The figure `spec` of `size` px as PNG bytes and SVG text.
pub(crate) fn render_png_svg(spec: &Spec, size: (u32, u32)) -> Result<(Vec<u8>, String), PlotError> {
    ensure_font()?;
    let mut rgb = vec![255u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        render(&root, spec, Joins::Separate)?;
    }
    let png = encode_png(&rgb, size)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        render(&root, spec, Joins::Path)?;
    }
    Ok((png, svg))
}

/// Write the PNG and SVG of each `(file names, (png, svg))` of `figures` into `dir` (each file
/// under a temporary name first); returns the files written.
pub(crate) fn write_figures(
    dir: &Path,
    figures: impl IntoIterator<Item = Result<([String; 2], (Vec<u8>, String)), PlotError>>,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    for fig in figures {
        let ([png_name, svg_name], (png, svg)) = fig?;
        for (name, bytes) in [(png_name, png.as_slice()), (svg_name, svg.as_bytes())] {
            let path = dir.join(name);
            write_atomic(&path, bytes)?;
            written.push(path);
        }
    }
    Ok(written)
}

/// The penetration panel `d` (δ \[mm\]) over `t`: when the run penetrated the wall (its largest
/// δ, `max_pen` \[mm\], is positive) the clearance before the touch, which would dwarf the
/// penetration, is clipped below −max(`max_pen`, 0.5 mm) and said so; and the wall surface δ = 0.
pub(crate) fn wall_surface(d: &mut Panel, max_pen: f64, (t0, t1): (f64, f64)) {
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
        segments: vec![vec![(t0, 0.0), (t1, 0.0)]],
    });
}
