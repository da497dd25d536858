//! Figures of a campaign (`aeroarm sweep`): a success-rate heat map for a 2-D grid (each cell
//! also gives the drawn metric), success rates for a 1-D grid (bars for a categorical axis such
//! as the controller, a curve for a numeric one), and for Monte Carlo parameters a scatter of the
//! metric against each parameter (pass filled, fail hollow; one colour per grid point, or green
//! and red without a grid) and its histogram. The criterion's bound on the metric is drawn as a
//! dashed line; parameter axes carry their units ([`param_unit`]); each axis has one tick format
//! ([`axis_labels`], [`crate::figures`]' tick formatter); counts have integer ticks.

use crate::chart::{draw_err, encode_png, ensure_font, tick_formatter, write_atomic, FONT};
use crate::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

/// One run of a campaign, as the figures need it.
#[derive(Clone, Debug)]
pub struct CampaignRun {
    /// Grid point.
    pub grid_index: usize,
    /// Parameter values as written in runs.csv, in `Campaign::keys` order.
    pub params: Vec<String>,
    /// Passed the criteria.
    pub pass: bool,
    /// The metric drawn against the parameters.
    pub metric: f64,
}

/// A campaign's results.
#[derive(Clone, Debug)]
pub struct Campaign {
    /// Title.
    pub name: String,
    /// Grid axes: key and values (as written), in order (the last varies fastest).
    pub axes: Vec<(String, Vec<String>)>,
    /// Parameter column names (grid axes first, then Monte Carlo parameters).
    pub keys: Vec<String>,
    /// Name and unit of the metric, e.g. "max position error after 20 s \[m\]".
    pub metric_label: String,
    /// The criterion's upper bound on the metric (a run above it fails), drawn as a dashed line;
    /// `None` when the criteria do not bound this metric.
    pub threshold: Option<f64>,
    /// The runs.
    pub runs: Vec<CampaignRun>,
}

const GREEN: RGBColor = RGBColor(30, 150, 60);
const RED: RGBColor = RGBColor(200, 40, 40);
const THRESHOLD: RGBColor = RGBColor(60, 60, 60);
/// tab10, one per grid point in the scatter
pub(crate) const GRID_COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
];

/// The unit of a scenario key as docs/scenario.md gives it (`contact.stiffness` → `N/m`);
/// `None` for dimensionless or unknown keys.
pub fn param_unit(key: &str) -> Option<&'static str> {
    let last = key.rsplit('.').next().unwrap_or(key);
    let last = last.split('[').next().unwrap_or(last);
    let section = key.split('.').next().unwrap_or("");
    Some(match (section, last) {
        ("contact", "stiffness") => "N/m",
        ("contact", "damping") => "N s/m",
        (_, "wall_x") => "m",
        ("disturbances", "wind") => "N",
        ("actuators", _) if key.contains("time_constant") => "s",
        ("sensors", "x" | "y" | "d_m" | "d_e") => "m",
        ("sensors", "theta") => "rad",
        ("sensors", "theta_dot") => "rad/s",
        ("sensors", "x_dot" | "y_dot" | "d_m_dot" | "d_e_dot") => "m/s",
        (_, "uav_mass" | "link_mass" | "effector_mass") => "kg",
        (_, "uav_inertia" | "link_inertia" | "effector_inertia") => "kg m²",
        (_, "delay") => "s",
        _ => return None,
    })
}

/// An axis title: the key and its unit, `contact.stiffness [N/m]`.
pub fn axis_title(key: &str) -> String {
    match param_unit(key) {
        Some(u) => format!("{key} [{u}]"),
        None => key.to_string(),
    }
}

/// Whether an axis's values are categories (any is not a number, e.g. `controller.kind`).
pub fn is_categorical(values: &[String]) -> bool {
    values.iter().any(|v| v.trim().parse::<f64>().is_err())
}

/// The tick labels of a grid axis's values, all in one format: the values as written for
/// categories; for numbers either fixed decimals (as many as the values need, up to 4) or, for
/// values spanning three decades or more (or very large or small), scientific notation with one
/// mantissa precision, the least that tells the values apart and gives each within 2 %.
pub fn axis_labels(values: &[String]) -> Vec<String> {
    if is_categorical(values) {
        return values.to_vec();
    }
    let x: Vec<f64> = values.iter().map(|v| v.trim().parse::<f64>().unwrap_or(f64::NAN)).collect();
    let nz: Vec<f64> = x.iter().map(|v| v.abs()).filter(|v| *v > 0.0 && v.is_finite()).collect();
    let (lo, hi) = nz.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    let distinct = |l: &[String]| (1..l.len()).all(|i| !l[..i].contains(&l[i]));
    let close = |l: &[String]| {
        l.iter().zip(&x).all(|(s, v)| s.parse::<f64>().is_ok_and(|p| (p - v).abs() <= 0.02 * v.abs() + 1e-12))
    };
    let scientific = !nz.is_empty() && (hi / lo >= 1e3 || hi >= 1e5 || lo < 1e-3);
    if scientific {
        for d in 0..=4 {
            let l: Vec<String> = x.iter().map(|v| if *v == 0.0 { "0".into() } else { format!("{v:.d$e}") }).collect();
            if distinct(&l) && close(&l) {
                return l;
            }
        }
        return x.iter().map(|v| format!("{v:.4e}")).collect();
    }
    for d in 0..=4 {
        let l: Vec<String> = x.iter().map(|v| format!("{v:.d$}")).collect();
        if l.iter().zip(&x).all(|(s, v)| s.parse::<f64>().is_ok_and(|p| (p - v).abs() < 1e-9 * (1.0 + v.abs()))) {
            return l;
        }
    }
    x.iter().map(|v| format!("{v:.4}")).collect()
}

/// The unit in a label's trailing brackets (`max |[f_e, f_m]| [N]` → `N`).
fn unit_of(label: &str) -> &str {
    label.rsplit_once('[').and_then(|(_, u)| u.strip_suffix(']')).unwrap_or("")
}

/// A value with 3 significant digits (cells of the heat map, criterion labels).
fn sig3(v: f64) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let d = (2 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{v:.d$}")
}

fn criterion_text(c: &Campaign) -> Option<String> {
    c.threshold.map(|t| format!("criterion ≤ {t} {}", unit_of(&c.metric_label)).trim_end().to_string())
}

fn rate_color(r: f64) -> RGBColor {
    if !r.is_finite() {
        return RGBColor(200, 200, 200);
    }
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * r).round() as u8;
    RGBColor(mix(215, 40), mix(48, 160), mix(39, 70))
}

fn success(runs: &[CampaignRun], grid_points: usize) -> Vec<(usize, usize)> {
    let mut v = vec![(0, 0); grid_points];
    for r in runs {
        if let Some(c) = v.get_mut(r.grid_index) {
            c.0 += r.pass as usize;
            c.1 += 1;
        }
    }
    v
}

/// Render a figure type on both backends: PNG bytes and SVG text.
macro_rules! render {
    ($size:expr, $fig:ident, $c:expr) => {{
        ensure_font()?;
        let size: (u32, u32) = $size;
        let mut rgb = vec![255u8; (size.0 * size.1 * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
            $fig::go(&root, $c)?;
            root.present().map_err(draw_err)?;
        }
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
            $fig::go(&root, $c)?;
            root.present().map_err(draw_err)?;
        }
        Ok::<_, PlotError>((encode_png(&rgb, size)?, svg))
    }};
}

macro_rules! both_backends {
    ($name:ident, |$root:ident, $c:ident| $body:block) => {
        struct $name;
        impl $name {
            fn go<DB: DrawingBackend>($root: &DrawingArea<DB, Shift>, $c: &Campaign) -> Result<(), PlotError>
            where
                DB::ErrorType: 'static,
            $body
        }
    };
}

both_backends!(HeatMap, |root, c| {
    root.fill(&WHITE).map_err(draw_err)?;
    let (ka, va) = &c.axes[0];
    let (kb, vb) = &c.axes[1];
    let s = success(&c.runs, va.len() * vb.len());
    let crit = criterion_text(c).map_or(String::new(), |t| format!("; {t}"));
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{}: success rate; in each cell {}{crit}", c.name, c.metric_label), (FONT, 24))
        .margin(20)
        .x_label_area_size(70)
        .y_label_area_size(110)
        .build_cartesian_2d(0.0..vb.len() as f64, 0.0..va.len() as f64)
        .map_err(draw_err)?;
    let (lb, la) = (axis_labels(vb), axis_labels(va));
    let at = |labels: Vec<String>| {
        move |x: &f64| {
            let i = (x - 0.5).round();
            if (x - 0.5 - i).abs() < 1e-6 && i >= 0.0 {
                labels.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        }
    };
    let (fx, fy) = (at(lb), at(la));
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(vb.len() * 2 + 1)
        .y_labels(va.len() * 2 + 1)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .x_desc(axis_title(kb))
        .y_desc(axis_title(ka))
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 22))
        .draw()
        .map_err(draw_err)?;
    // the metric of each cell: its run's, or the largest of its runs'
    let mut worst = vec![f64::NAN; va.len() * vb.len()];
    for r in &c.runs {
        if let Some(w) = worst.get_mut(r.grid_index) {
            if r.metric.is_finite() && (w.is_nan() || *w < r.metric) {
                *w = r.metric;
            }
        }
    }
    for (i, _) in va.iter().enumerate() {
        for (j, _) in vb.iter().enumerate() {
            let (p, n) = s[i * vb.len() + j];
            let r = if n == 0 { f64::NAN } else { p as f64 / n as f64 };
            let (x0, y0) = (j as f64, i as f64);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0 + 0.02, y0 + 0.02), (x0 + 0.98, y0 + 0.98)],
                    rate_color(r).filled(),
                )))
                .map_err(draw_err)?;
            let label = match (n, p) {
                (1, 1) => "pass".to_string(),
                (1, _) => "fail".to_string(),
                _ => format!("{:.0}%", 100.0 * r),
            };
            let unit = unit_of(&c.metric_label);
            let w = worst[i * vb.len() + j];
            let value = match n {
                0 => String::new(),
                1 => format!("{} {unit}", sig3(w)),
                _ => format!("max {} {unit}", sig3(w)),
            };
            let style = |size| {
                TextStyle::from((FONT, size).into_font()).color(&WHITE).pos(Pos::new(HPos::Center, VPos::Center))
            };
            for (text, dy, size) in [(label, 0.62, 20), (value, 0.36, 17)] {
                chart
                    .draw_series(std::iter::once(Text::new(text, (x0 + 0.5, y0 + dy), style(size))))
                    .map_err(draw_err)?;
            }
        }
    }
    Ok(())
});

both_backends!(RateCurve, |root, c| {
    root.fill(&WHITE).map_err(draw_err)?;
    let (k, vals) = &c.axes[0];
    let s = success(&c.runs, vals.len());
    let categorical = is_categorical(vals);
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{}: success rate against {k}", c.name), (FONT, 30))
        .margin(20)
        .x_label_area_size(70)
        .y_label_area_size(90)
        .build_cartesian_2d(-0.5..vals.len() as f64 - 0.5, 0.0..108.0)
        .map_err(draw_err)?;
    let labels = axis_labels(vals);
    let fx = move |x: &f64| {
        let i = x.round();
        if (x - i).abs() < 1e-6 && i >= 0.0 {
            labels.get(i as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
    let fy = |y: &f64| format!("{y:.0}");
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(vals.len() * 2 + 1)
        .y_labels(12)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .x_desc(axis_title(k))
        .y_desc("runs passed [%]")
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 22));
    if categorical {
        mesh.disable_x_mesh();
    }
    mesh.draw().map_err(draw_err)?;
    let pts: Vec<(usize, f64, usize, usize)> = s
        .iter()
        .enumerate()
        .filter(|(_, (_, n))| *n > 0)
        .map(|(i, (p, n))| (i, 100.0 * *p as f64 / *n as f64, *p, *n))
        .collect();
    let label_style = TextStyle::from((FONT, 18).into_font()).color(&BLACK).pos(Pos::new(HPos::Center, VPos::Bottom));
    if categorical {
        // categories have no order: one bar each, no line between them
        chart
            .draw_series(
                pts.iter()
                    .map(|&(i, r, _, _)| Rectangle::new([(i as f64 - 0.3, 0.0), (i as f64 + 0.3, r)], GREEN.filled())),
            )
            .map_err(draw_err)?;
    } else {
        let line: Vec<(f64, f64)> = pts.iter().map(|&(i, r, _, _)| (i as f64, r)).collect();
        chart.draw_series(LineSeries::new(line.clone(), GREEN.stroke_width(3))).map_err(draw_err)?;
        chart.draw_series(line.iter().map(|p| Circle::new(*p, 6, GREEN.filled()))).map_err(draw_err)?;
    }
    chart
        .draw_series(
            pts.iter()
                .map(|&(i, r, p, n)| Text::new(format!("{r:.0}% ({p}/{n})"), (i as f64, r + 1.5), label_style.clone())),
        )
        .map_err(draw_err)?;
    Ok(())
});

/// Index of the Monte Carlo parameter columns (those that are not grid axes).
fn mc_columns(c: &Campaign) -> Vec<usize> {
    (c.axes.len()..c.keys.len()).collect()
}

/// How the scatter marks a run of grid point `g` (of `points`): colour, and shape index.
fn grid_mark(g: usize, points: usize, pass: bool) -> (RGBColor, usize) {
    if points <= 1 {
        (if pass { GREEN } else { RED }, 0)
    } else {
        (GRID_COLORS[g % GRID_COLORS.len()], (g / GRID_COLORS.len()) % 3)
    }
}

both_backends!(Scatter, |root, c| {
    root.fill(&WHITE).map_err(draw_err)?;
    let cols = mc_columns(c);
    let points = c.axes.iter().map(|(_, v)| v.len().max(1)).product::<usize>().max(1);
    let (title, body) = root.split_vertically(if points > 1 { 90 } else { 60 });
    let how = if points > 1 { "filled: pass, hollow: fail" } else { "green: pass, red: fail" };
    let crit = criterion_text(c).map_or(String::new(), |t| format!("; dashed: {t}"));
    let head = format!("{}: {} against the sampled parameters", c.name, c.metric_label);
    if points > 1 {
        title.draw_text(&head, &(FONT, 24).into(), (20, 12)).map_err(draw_err)?;
        // the legend of the grid points ("controller.kind = paper", ...), then how to read it
        let legend_style = TextStyle::from((FONT, 17).into_font()).color(&BLACK);
        let mut x = 30;
        for g in 0..points.min(12) {
            let (color, shape) = grid_mark(g, points, true);
            let text = grid_point_label(c, g);
            draw_marker(&title, (x, 60), shape, color, true)?;
            title.draw(&Text::new(text.clone(), (x + 12, 51), legend_style.clone())).map_err(draw_err)?;
            x += 36 + 9 * text.chars().count() as i32;
        }
        title.draw(&Text::new(format!("({how}{crit})"), (x, 51), legend_style)).map_err(draw_err)?;
    } else {
        title.draw_text(&format!("{head} ({how}{crit})"), &(FONT, 22).into(), (20, 15)).map_err(draw_err)?;
    }
    let ncol = 2usize.min(cols.len().max(1));
    let nrow = cols.len().div_ceil(ncol).max(1);
    let panels = body.split_evenly((nrow, ncol));
    let finite: Vec<f64> = c.runs.iter().map(|r| r.metric).filter(|m| m.is_finite()).collect();
    let ymax = finite.iter().copied().fold(c.threshold.unwrap_or(0.0), f64::max).max(1e-9) * 1.05;
    let yf = tick_formatter(ymax, 6);
    for (panel, &col) in panels.iter().zip(&cols) {
        let xs: Vec<f64> = c.runs.iter().filter_map(|r| r.params[col].parse().ok()).collect();
        let (lo, hi) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        let (lo, hi) = if lo < hi { (lo, hi) } else { (lo - 0.5, lo + 0.5) };
        let pad = 0.02 * (hi - lo);
        let (lo, hi) = (lo - pad, hi + pad);
        let xf = tick_formatter(hi - lo, 6);
        let mut chart = ChartBuilder::on(panel)
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(lo..hi, 0.0..ymax)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(axis_title(&c.keys[col]))
            .y_desc(c.metric_label.as_str())
            .x_labels(6)
            .y_labels(6)
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 18))
            .draw()
            .map_err(draw_err)?;
        if let Some(t) = c.threshold {
            chart
                .draw_series(DashedLineSeries::new(vec![(lo, t), (hi, t)], 10, 6, THRESHOLD.stroke_width(2)))
                .map_err(draw_err)?;
        }
        for pass in [true, false] {
            for r in c.runs.iter().filter(|r| r.pass == pass) {
                let Ok(x) = r.params[col].parse::<f64>() else { continue };
                let y = if r.metric.is_finite() { r.metric.min(ymax) } else { ymax };
                let (color, shape) = grid_mark(r.grid_index, points, pass);
                let (px, py) = chart.backend_coord(&(x, y));
                let area = chart.plotting_area().strip_coord_spec();
                let (ox, oy) = area.get_base_pixel();
                draw_marker(&area, (px - ox, py - oy), shape, color, pass || points <= 1)?;
            }
        }
    }
    Ok(())
});

/// `key = value` of each grid axis at grid point `g` (the last axis varies fastest).
fn grid_point_label(c: &Campaign, g: usize) -> String {
    let mut rest = g;
    let mut parts = Vec::new();
    for (k, v) in c.axes.iter().rev() {
        let n = v.len().max(1);
        let labels = axis_labels(v);
        parts.push(format!("{k} = {}", labels.get(rest % n).cloned().unwrap_or_default()));
        rest /= n;
    }
    parts.reverse();
    parts.join(", ")
}

/// A scatter marker centred at pixel `at` of `area`: shape 0 circle, 1 triangle, 2 square;
/// hollow (a 2 px outline) unless `filled`.
fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    shape: usize,
    color: RGBColor,
    filled: bool,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let style = if filled { color.mix(0.8).filled() } else { color.stroke_width(2) };
    match shape {
        0 => area.draw(&Circle::new((x, y), 4, style)),
        1 => area.draw(&Polygon::new(vec![(x - 5, y + 4), (x + 5, y + 4), (x, y - 5)], style)).and_then(|()| {
            if filled {
                Ok(())
            } else {
                area.draw(&PathElement::new(vec![(x - 5, y + 4), (x + 5, y + 4), (x, y - 5), (x - 5, y + 4)], style))
            }
        }),
        _ => area.draw(&Rectangle::new([(x - 4, y - 4), (x + 4, y + 4)], style)),
    }
    .map_err(draw_err)
}

both_backends!(Histogram, |root, c| {
    root.fill(&WHITE).map_err(draw_err)?;
    let finite: Vec<(f64, bool)> = c.runs.iter().filter(|r| r.metric.is_finite()).map(|r| (r.metric, r.pass)).collect();
    let hi = finite.iter().map(|m| m.0).fold(c.threshold.unwrap_or(0.0), f64::max).max(1e-9);
    let bins = 40usize;
    let w = hi / bins as f64;
    let mut counts = vec![(0usize, 0usize); bins];
    for (m, p) in &finite {
        let b = ((m / w) as usize).min(bins - 1);
        if *p {
            counts[b].0 += 1
        } else {
            counts[b].1 += 1
        }
    }
    // runs are counted: an integer axis, so every tick is a whole number of runs
    let top = (counts.iter().map(|(a, b)| a + b).max().unwrap_or(1).max(1) as f64 * 1.1).ceil() as u32 + 1;
    let crit = criterion_text(c).map_or(String::new(), |t| format!("; dashed: {t}"));
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "{}: distribution of {} ({} runs; green pass, red fail{crit})",
                c.name,
                c.metric_label,
                c.runs.len()
            ),
            (FONT, 20),
        )
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..hi * 1.02, 0u32..top)
        .map_err(draw_err)?;
    let xf = tick_formatter(hi, 10);
    chart
        .configure_mesh()
        .x_desc(c.metric_label.as_str())
        .y_desc("runs")
        .x_label_formatter(&xf)
        .y_labels((top as usize + 1).min(11))
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 20))
        .draw()
        .map_err(draw_err)?;
    for (b, (p, f)) in counts.iter().enumerate() {
        let x0 = b as f64 * w;
        let (p, f) = (*p as u32, *f as u32);
        chart
            .draw_series(std::iter::once(Rectangle::new([(x0, 0), (x0 + w * 0.95, p)], GREEN.filled())))
            .map_err(draw_err)?;
        chart
            .draw_series(std::iter::once(Rectangle::new([(x0, p), (x0 + w * 0.95, p + f)], RED.filled())))
            .map_err(draw_err)?;
    }
    if let Some(t) = c.threshold {
        chart
            .draw_series(DashedLineSeries::new(vec![(t, 0), (t, top)], 10, 6, THRESHOLD.stroke_width(2)))
            .map_err(draw_err)?;
    }
    Ok(())
});

/// A rendered campaign figure: its file stem, and its PNG bytes and SVG text.
pub type Rendered = (&'static str, (Vec<u8>, String));

/// The figures that fit the campaign.
pub fn render_campaign(c: &Campaign) -> Result<Vec<Rendered>, PlotError> {
    let mut figs: Vec<Rendered> = Vec::new();
    match c.axes.len() {
        2 => figs.push(("success_map", render!((1200, 900), HeatMap, c)?)),
        1 => figs.push(("success_rate", render!((1200, 700), RateCurve, c)?)),
        _ => {}
    }
    if !mc_columns(c).is_empty() && c.runs.len() > 1 {
        let rows = mc_columns(c).len().div_ceil(2) as u32;
        let head = if c.axes.is_empty() { 60 } else { 90 };
        figs.push(("scatter", render!((1400, head + 380 * rows.max(1)), Scatter, c)?));
        figs.push(("histogram", render!((1200, 700), Histogram, c)?));
    }
    Ok(figs)
}

/// Draw the figures that fit the campaign into `dir`; returns the files written.
pub fn draw_campaign(c: &Campaign, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let mut out = Vec::new();
    for (stem, (png, svg)) in render_campaign(c)? {
        for (ext, bytes) in [("png", png.as_slice()), ("svg", svg.as_bytes())] {
            let p = dir.join(format!("{stem}.{ext}"));
            write_atomic(&p, bytes)?;
            out.push(p);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strings(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    /// `grid` axes, `mc` Monte Carlo parameter keys; run i of grid point g has parameters
    /// `0.01 i` and metric `m(g, i)`, passing below `threshold`.
    fn campaign(
        axes: Vec<(String, Vec<String>)>,
        mc: &[&str],
        per_point: usize,
        threshold: Option<f64>,
        m: impl Fn(usize, usize) -> f64,
    ) -> Campaign {
        let points: usize = axes.iter().map(|a| a.1.len()).product::<usize>().max(1);
        let mut keys: Vec<String> = axes.iter().map(|a| a.0.clone()).collect();
        keys.extend(mc.iter().map(|k| k.to_string()));
        let mut runs = Vec::new();
        for g in 0..points {
            for i in 0..per_point {
                let mut params: Vec<String> = axes.iter().map(|a| a.1[g % a.1.len()].clone()).collect();
                params.extend(mc.iter().map(|_| format!("{}", 0.01 * i as f64)));
                let metric = m(g, i);
                runs.push(CampaignRun { grid_index: g, params, pass: threshold.is_none_or(|t| metric <= t), metric });
            }
        }
        Campaign {
            name: "t".into(),
            axes,
            keys,
            metric_label: "max position error after 20 s [m]".into(),
            threshold,
            runs,
        }
    }

    fn svg_of(c: &Campaign, stem: &str) -> String {
        render_campaign(c).unwrap().into_iter().find(|f| f.0 == stem).unwrap_or_else(|| panic!("no {stem}")).1 .1
    }

    fn texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim().to_string()))
            .collect()
    }

    fn hex(c: RGBColor) -> String {
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    }

    #[test]
    fn each_axis_has_one_tick_format() {
        let log = strings(&[
            "100",
            "316.22776601683796",
            "1000",
            "3162.2776601683795",
            "10000",
            "31622.776601683792",
            "100000",
        ]);
        let l = axis_labels(&log);
        assert_eq!(l, strings(&["1.0e2", "3.2e2", "1.0e3", "3.2e3", "1.0e4", "3.2e4", "1.0e5"]));
        assert_eq!(axis_labels(&strings(&["1", "1.05", "1.1", "1.15"])), strings(&["1.00", "1.05", "1.10", "1.15"]));
        assert_eq!(axis_labels(&strings(&["0.02", "0.05", "0.1", "0.4"])), strings(&["0.02", "0.05", "0.10", "0.40"]));
        assert_eq!(axis_labels(&strings(&["100", "200"])), strings(&["100", "200"]));
        assert_eq!(axis_labels(&strings(&["paper", "vtol-baseline"])), strings(&["paper", "vtol-baseline"]));
        // one format: all scientific or all with the same decimals
        for vals in [log, strings(&["0.0001", "0.001", "0.01"]), strings(&["2", "2.5", "10"])] {
            let l = axis_labels(&vals);
            let sci = l.iter().filter(|s| s.contains('e')).count();
            assert!(sci == 0 || sci == l.len(), "{l:?}");
            let dec = |s: &String| s.split(['.', 'e']).nth(1).map_or(0, |d| if s.contains('.') { d.len() } else { 0 });
            assert!(l.iter().all(|s| dec(s) == dec(&l[0])), "{l:?}");
        }
    }

    #[test]
    fn parameter_axes_carry_their_units() {
        assert_eq!(axis_title("contact.stiffness"), "contact.stiffness [N/m]");
        assert_eq!(axis_title("contact.wall_x"), "contact.wall_x [m]");
        assert_eq!(axis_title("disturbances.wind[0]"), "disturbances.wind[0] [N]");
        assert_eq!(axis_title("sensors.noise.theta"), "sensors.noise.theta [rad]");
        assert_eq!(axis_title("actuators.time_constant.thrust"), "actuators.time_constant.thrust [s]");
        assert_eq!(axis_title("plant.effector_mass"), "plant.effector_mass [kg]");
        assert_eq!(axis_title("controller.epsilon_m"), "controller.epsilon_m", "dimensionless");
        let c = campaign(vec![], &["contact.wall_x", "sensors.noise.x"], 30, None, |_, i| i as f64);
        let t = texts(&svg_of(&c, "scatter"));
        assert!(t.iter().any(|s| s == "contact.wall_x [m]") && t.iter().any(|s| s == "sensors.noise.x [m]"), "{t:?}");
    }

    #[test]
    fn a_categorical_grid_axis_gets_bars_a_numeric_one_a_curve() {
        let cat = campaign(
            vec![("controller.kind".into(), strings(&["paper", "vtol-baseline"]))],
            &[],
            4,
            Some(0.5),
            |g, i| 0.2 * (g + i) as f64,
        );
        let svg = svg_of(&cat, "success_rate");
        let bars = svg.matches(&format!("fill=\"{}\"", hex(GREEN))).count();
        assert_eq!(bars, 2, "one bar per controller");
        assert!(
            !svg.contains("<polyline") || !svg.contains(&format!("stroke=\"{}\"", hex(GREEN))),
            "no line joins them"
        );
        let t = texts(&svg);
        assert!(t.iter().any(|s| s == "75% (3/4)") && t.iter().any(|s| s == "50% (2/4)"), "{t:?}");
        let num = campaign(
            vec![("plant.effector_mass".into(), strings(&["0.05", "0.1", "0.2"]))],
            &[],
            2,
            Some(0.5),
            |g, _| 0.3 * g as f64,
        );
        let svg = svg_of(&num, "success_rate");
        assert!(svg.contains("<polyline") && svg.contains(&format!("stroke=\"{}\"", hex(GREEN))), "a curve");
        assert!(texts(&svg).iter().any(|s| s == "plant.effector_mass [kg]"));
    }

    #[test]
    fn histogram_ticks_are_whole_runs_and_the_criterion_is_drawn() {
        // at most 3 runs in a bin: a float axis would tick at 0.5
        let c = campaign(vec![], &["contact.wall_x"], 6, Some(0.03), |_, i| 0.01 * (i / 2) as f64 + 0.001);
        let svg = svg_of(&c, "histogram");
        let t = texts(&svg);
        let numbers: Vec<&String> = t.iter().filter(|s| s.parse::<f64>().is_ok()).collect();
        let x_decimals = |s: &str| s.split_once('.').map(|(_, d)| d.len());
        let ints: Vec<&&String> = numbers.iter().filter(|s| !s.contains('.')).collect();
        assert!(["0", "1", "2"].iter().all(|v| ints.iter().any(|s| s.as_str() == *v)), "{numbers:?}");
        // the x ticks all have the same decimals, and no count tick has any
        let d: Vec<Option<usize>> = numbers.iter().filter(|s| s.contains('.')).map(|s| x_decimals(s)).collect();
        assert!(!d.is_empty() && d.iter().all(|x| *x == d[0]), "{numbers:?}");
        assert!(!numbers.iter().any(|s| s.ends_with(".5") && x_decimals(s) == Some(1)), "{numbers:?}");
        assert!(t.iter().any(|s| s.contains("criterion ≤ 0.03 m")), "{t:?}");
        assert!(svg.contains(&format!("stroke=\"{}\"", hex(THRESHOLD))), "the criterion line");
        let none = campaign(vec![], &["contact.wall_x"], 6, None, |_, i| i as f64);
        assert!(!svg_of(&none, "histogram").contains(&format!("stroke=\"{}\"", hex(THRESHOLD))));
    }

    #[test]
    fn scatter_marks_tell_grid_points_apart_and_pass_from_fail() {
        let c = campaign(
            vec![("controller.kind".into(), strings(&["paper", "vtol-baseline"]))],
            &["contact.wall_x"],
            10,
            Some(0.5),
            |g, i| 0.1 * i as f64 * (1.0 + g as f64),
        );
        let svg = svg_of(&c, "scatter");
        let circles: Vec<&str> = svg.split("<circle").skip(1).map(|c| c.split_once("/>").map_or(c, |x| x.0)).collect();
        let of = |color: RGBColor, filled: bool| {
            let h = hex(color);
            circles
                .iter()
                .filter(|c| {
                    if filled {
                        c.contains(&format!("fill=\"{h}\""))
                    } else {
                        c.contains(&format!("stroke=\"{h}\"")) && c.contains("fill=\"none\"")
                    }
                })
                .count()
        };
        // grid point 0 (paper): metrics 0..0.9, 6 pass (<= 0.5) and 4 fail; grid point 1: 3 pass, 7 fail
        let (c0, c1) = (GRID_COLORS[0], GRID_COLORS[1]);
        assert_eq!((of(c0, true), of(c0, false)), (6 + 1, 4), "paper: filled pass (+1 in the legend), hollow fail");
        assert_eq!((of(c1, true), of(c1, false)), (3 + 1, 7), "baseline");
        let t = texts(&svg);
        assert!(
            t.iter().any(|s| s == "controller.kind = paper")
                && t.iter().any(|s| s == "controller.kind = vtol-baseline")
        );
        assert!(svg.contains(&format!("stroke=\"{}\"", hex(THRESHOLD))), "the criterion line");
        // no grid: green and red
        let mc = campaign(vec![], &["contact.wall_x"], 10, Some(0.5), |_, i| 0.1 * i as f64);
        let circles = svg_of(&mc, "scatter");
        assert_eq!(circles.matches(&format!("fill=\"{}\"", hex(GREEN))).count(), 6);
        assert_eq!(circles.matches(&format!("fill=\"{}\"", hex(RED))).count(), 4);
    }

    #[test]
    fn the_heat_map_gives_each_cells_metric() {
        let axes = vec![
            ("contact.stiffness".to_string(), strings(&["100", "10000", "1000000"])),
            ("contact.wall_x".to_string(), strings(&["1", "1.1"])),
        ];
        let mut c = campaign(axes, &[], 1, Some(2.0), |g, _| 1.0 + 0.25 * g as f64);
        // campaign() indexes each axis by g % len; the heat map reads grid_index: fine for the values
        c.metric_label = "max |[f_e, f_m]| [N]".into();
        let t = texts(&svg_of(&c, "success_map"));
        for v in ["1.00 N", "1.25 N", "2.25 N"] {
            assert!(t.iter().any(|s| s == v), "{v} in {t:?}");
        }
        assert!(t.iter().any(|s| s.contains("criterion ≤ 2 N")), "{t:?}");
        assert!(t.iter().any(|s| s == "contact.stiffness [N/m]") && t.iter().any(|s| s == "1e2"), "{t:?}");
    }
}
