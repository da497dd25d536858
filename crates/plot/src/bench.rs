//! Figures of a bench (`aeroarm bench`, docs/benchmark.md), from plain data ([`BenchData`]:
//! labels and values; this crate knows nothing of the sweep crate's types):
//!
//! - per metric a figure of **box plots by controller, one panel per task**: the box spans the
//!   quartiles with the median across it, the whiskers reach the most extreme run within
//!   [`WHISKER_IQR`] × IQR of the box (Tukey; so they are the min and max when no run is beyond),
//!   the runs beyond are drawn as hollow circles. Runs that did not measure the metric (NaN: no
//!   force set point, never steady, ...) are left out and counted in the panel's label, `dock: n =
//!   0 of 64`, and above a box with fewer runs than the others;
//! - **success-rate bars**: one panel per task, a bar per controller of height k/n labelled `k/n`.
//!
//! Each controller has the same colour in every figure ([`controller_color`]); the legend is
//! drawn once per figure, above the panels. Quartiles are interpolated linearly between order
//! statistics ([`quantile`], as numpy's default).
//!
//! The figures are built first as a display list ([`BoxFigure`], [`BarFigure`]: what each box,
//! whisker, outlier and bar is, in data units) and then drawn from it on the PNG and SVG backends,
//! so tests check the list.

use crate::campaign::GRID_COLORS;
use crate::chart::{draw_err, encode_png, ensure_font, tick_formatter, write_atomic, FONT};
use crate::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

/// One metric of a bench's test runs.
#[derive(Clone, Debug)]
pub struct BenchMetric {
    /// File stem of its figure, e.g. `box_force_rmse`.
    pub stem: String,
    /// Name, e.g. `force RMSE`.
    pub name: String,
    /// Unit, e.g. `N` (empty: none).
    pub unit: String,
    /// `values[task][controller]`: one value per run (NaN: the run did not measure it).
    pub values: Vec<Vec<Vec<f64>>>,
}

/// A bench's results as the figures need them.
#[derive(Clone, Debug)]
pub struct BenchData {
    /// The bench's name (in the titles).
    pub name: String,
    /// Task names, one panel each.
    pub tasks: Vec<String>,
    /// Controller labels, in order (the order of the boxes and bars, and their colours).
    pub controllers: Vec<String>,
    /// The metrics drawn as box plots.
    pub metrics: Vec<BenchMetric>,
    /// `success[task][controller] = (passed, runs)`.
    pub success: Vec<Vec<(usize, usize)>>,
}

/// Whiskers reach the most extreme run within this many interquartile ranges of the box.
pub const WHISKER_IQR: f64 = 1.5;

/// The colour of controller `i` (tab10, repeating after 10), the same in every figure.
pub fn controller_color(i: usize) -> RGBColor {
    GRID_COLORS[i % GRID_COLORS.len()]
}

/// The `p`-quantile (0 ≤ p ≤ 1) of sorted values, interpolated linearly between the order
/// statistics at `(n - 1) p` (numpy's default); NaN for none.
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * p;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// A box of a box plot.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxStats {
    /// Runs drawn (the finite values).
    pub n: usize,
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
    /// Lower whisker end: the smallest value ≥ q1 − 1.5 IQR.
    pub whisker_lo: f64,
    /// Upper whisker end: the largest value ≤ q3 + 1.5 IQR.
    pub whisker_hi: f64,
    /// The values beyond the whiskers, ascending.
    pub outliers: Vec<f64>,
}

/// The box of the finite values (`None` when there is none).
pub fn box_stats(values: &[f64]) -> Option<BoxStats> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let (q1, median, q3) = (quantile(&v, 0.25), quantile(&v, 0.5), quantile(&v, 0.75));
    let iqr = q3 - q1;
    let (lo_fence, hi_fence) = (q1 - WHISKER_IQR * iqr, q3 + WHISKER_IQR * iqr);
    let inside: Vec<f64> = v.iter().copied().filter(|x| *x >= lo_fence && *x <= hi_fence).collect();
    Some(BoxStats {
        n: v.len(),
        q1,
        median,
        q3,
        whisker_lo: inside.first().copied().unwrap_or(q1),
        whisker_hi: inside.last().copied().unwrap_or(q3),
        outliers: v.iter().copied().filter(|x| *x < lo_fence || *x > hi_fence).collect(),
    })
}

/// A controller's box in a panel.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxMark {
    /// Controller index (its slot on the x axis, from the left).
    pub controller: usize,
    /// Its colour.
    pub color: RGBColor,
    /// Runs of this controller on the task.
    pub runs: usize,
    /// The box of the runs that measured the metric (`None`: none did).
    pub stats: Option<BoxStats>,
}

/// One task's panel of a box-plot figure.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxPanel {
    /// Task.
    pub task: String,
    /// Its label: `force-push: n = 61 of 64`.
    pub label: String,
    /// Runs drawn (that measured the metric), over all controllers.
    pub measured: usize,
    /// Runs, over all controllers.
    pub runs: usize,
    /// Top of the y axis (the bottom is 0: every bench metric is ≥ 0).
    pub y_max: f64,
    /// The boxes, one per controller.
    pub boxes: Vec<BoxMark>,
}

/// A box-plot figure: one metric, one panel per task.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxFigure {
    /// File stem.
    pub stem: String,
    /// Title.
    pub title: String,
    /// The y axis's title with its unit: `force RMSE [N]`.
    pub y_label: String,
    /// Panels, in task order.
    pub panels: Vec<BoxPanel>,
    /// Legend: controller label and colour.
    pub legend: Vec<(String, RGBColor)>,
}

/// One bar of the success-rate figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Bar {
    /// Controller index.
    pub controller: usize,
    /// Its colour.
    pub color: RGBColor,
    /// Runs that passed.
    pub passed: usize,
    /// Runs.
    pub runs: usize,
    /// passed / runs (0 without runs).
    pub height: f64,
    /// `k/n`.
    pub label: String,
}

/// The success-rate figure: one panel per task, a bar per controller.
#[derive(Clone, Debug, PartialEq)]
pub struct BarFigure {
    /// Title.
    pub title: String,
    /// Per task: its name and its bars.
    pub panels: Vec<(String, Vec<Bar>)>,
    /// Legend: controller label and colour.
    pub legend: Vec<(String, RGBColor)>,
}

fn legend(d: &BenchData) -> Vec<(String, RGBColor)> {
    d.controllers.iter().enumerate().map(|(i, c)| (c.clone(), controller_color(i))).collect()
}

/// The y-axis title of a metric: `force RMSE [N]`.
fn y_label(m: &BenchMetric) -> String {
    if m.unit.is_empty() {
        m.name.clone()
    } else {
        format!("{} [{}]", m.name, m.unit)
    }
}

/// The display list of a metric's box plots.
pub fn box_figure(d: &BenchData, m: &BenchMetric) -> BoxFigure {
    let panels = d
        .tasks
        .iter()
        .enumerate()
        .map(|(t, task)| {
            let per_c = m.values.get(t).map(Vec::as_slice).unwrap_or(&[]);
            let boxes: Vec<BoxMark> = (0..d.controllers.len())
                .map(|c| {
                    let v = per_c.get(c).map(Vec::as_slice).unwrap_or(&[]);
                    BoxMark { controller: c, color: controller_color(c), runs: v.len(), stats: box_stats(v) }
                })
                .collect();
            let measured = boxes.iter().map(|b| b.stats.as_ref().map_or(0, |s| s.n)).sum();
            let runs = boxes.iter().map(|b| b.runs).sum();
            let top = per_c.iter().flatten().copied().filter(|x| x.is_finite()).fold(0.0f64, f64::max);
            let y_max = if top > 0.0 { top * 1.12 } else { 1.0 };
            let label =
                format!("{task}: n = {measured} of {runs}{}", if measured == 0 { " (none measured)" } else { "" });
            BoxPanel { task: task.clone(), label, measured, runs, y_max, boxes }
        })
        .collect();
    BoxFigure {
        stem: m.stem.clone(),
        title: format!(
            "{}: {} by controller (box: quartiles and median; whiskers: runs within {WHISKER_IQR} IQR; circles: beyond)",
            d.name,
            y_label(m)
        ),
        y_label: y_label(m),
        panels,
        legend: legend(d),
    }
}

/// The display list of the success-rate bars.
pub fn success_figure(d: &BenchData) -> BarFigure {
    let panels = d
        .tasks
        .iter()
        .enumerate()
        .map(|(t, task)| {
            let bars = (0..d.controllers.len())
                .map(|c| {
                    let (passed, runs) = d.success.get(t).and_then(|s| s.get(c)).copied().unwrap_or((0, 0));
                    Bar {
                        controller: c,
                        color: controller_color(c),
                        passed,
                        runs,
                        height: if runs == 0 { 0.0 } else { passed as f64 / runs as f64 },
                        label: format!("{passed}/{runs}"),
                    }
                })
                .collect();
            (task.clone(), bars)
        })
        .collect();
    BarFigure {
        title: format!("{}: success rate by controller (runs passing the task's criteria, k/n)", d.name),
        panels,
        legend: legend(d),
    }
}

const WIDTH: u32 = 1500;
const PANEL_H: u32 = 400;
const COLS: usize = 3;
const LEGEND_ENTRY_W: i32 = 175;

fn layout(tasks: usize, entries: usize) -> (usize, usize, u32, u32) {
    let cols = tasks.clamp(1, COLS);
    let rows = tasks.div_ceil(cols).max(1);
    let per_row = ((WIDTH as i32 - 40) / LEGEND_ENTRY_W).max(1) as usize;
    let head = 50 + 28 * entries.div_ceil(per_row).max(1) as u32 + 10;
    (rows, cols, head, head + PANEL_H * rows as u32)
}

/// Title and legend in the top strip.
fn head<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    legend: &[(String, RGBColor)],
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    area.draw(&Text::new(title.to_string(), (20, 14), (FONT, 20))).map_err(draw_err)?;
    let per_row = ((WIDTH as i32 - 40) / LEGEND_ENTRY_W).max(1) as usize;
    for (i, (label, color)) in legend.iter().enumerate() {
        let (x, y) = (20 + (i % per_row) as i32 * LEGEND_ENTRY_W, 50 + (i / per_row) as i32 * 28);
        area.draw(&Rectangle::new([(x, y), (x + 18, y + 18)], color.filled())).map_err(draw_err)?;
        area.draw(&Text::new(label.clone(), (x + 26, y), (FONT, 18))).map_err(draw_err)?;
    }
    Ok(())
}

fn draw_boxes<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, f: &BoxFigure) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(draw_err)?;
    let (rows, cols, head_h, _) = layout(f.panels.len(), f.legend.len());
    let (top, body) = root.split_vertically(head_h);
    head(&top, &f.title, &f.legend)?;
    let areas = body.split_evenly((rows, cols));
    for (p, area) in f.panels.iter().zip(&areas) {
        let nc = p.boxes.len().max(1) as f64;
        let mut chart = ChartBuilder::on(area)
            .caption(p.label.as_str(), (FONT, 20))
            .margin(12)
            .x_label_area_size(12)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..nc, 0.0..p.y_max)
            .map_err(draw_err)?;
        let yf = tick_formatter(p.y_max, 6);
        chart
            .configure_mesh()
            .disable_x_mesh()
            .light_line_style(WHITE)
            .x_labels(0)
            .x_label_formatter(&|_| String::new())
            .y_labels(6)
            .y_label_formatter(&yf)
            .y_desc(f.y_label.as_str())
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .draw()
            .map_err(draw_err)?;
        let most = p.boxes.iter().map(|b| b.runs).max().unwrap_or(0);
        for b in &p.boxes {
            let x = b.controller as f64 + 0.5;
            let c = b.color;
            let Some(s) = &b.stats else {
                // no run measured it: say so where the box would be
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at((x, 0.0))
                            + Text::new(
                                "n = 0",
                                (0, -6),
                                (FONT, 14).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Bottom)),
                            ),
                    ))
                    .map_err(draw_err)?;
                continue;
            };
            let w = 0.3;
            let line = |pts: Vec<(f64, f64)>, width: u32| PathElement::new(pts, c.stroke_width(width));
            chart
                .draw_series([
                    Rectangle::new([(x - w, s.q1), (x + w, s.q3)], c.mix(0.3).filled()),
                    Rectangle::new([(x - w, s.q1), (x + w, s.q3)], c.stroke_width(2)),
                ])
                .map_err(draw_err)?;
            chart
                .draw_series([
                    line(vec![(x, s.q3), (x, s.whisker_hi)], 2),
                    line(vec![(x, s.q1), (x, s.whisker_lo)], 2),
                    line(vec![(x - w / 2.0, s.whisker_hi), (x + w / 2.0, s.whisker_hi)], 2),
                    line(vec![(x - w / 2.0, s.whisker_lo), (x + w / 2.0, s.whisker_lo)], 2),
                    PathElement::new(vec![(x - w, s.median), (x + w, s.median)], BLACK.stroke_width(3)),
                ])
                .map_err(draw_err)?;
            chart
                .draw_series(s.outliers.iter().map(|&v| Circle::new((x, v), 4, c.stroke_width(2))))
                .map_err(draw_err)?;
            if s.n < most {
                let top = s.outliers.last().copied().unwrap_or(s.whisker_hi).max(s.whisker_hi);
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at((x, top))
                            + Text::new(
                                format!("n = {}", s.n),
                                (0, -6),
                                (FONT, 14).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Bottom)),
                            ),
                    ))
                    .map_err(draw_err)?;
            }
        }
    }
    Ok(())
}

fn draw_bars<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, f: &BarFigure) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(draw_err)?;
    let (rows, cols, head_h, _) = layout(f.panels.len(), f.legend.len());
    let (top, body) = root.split_vertically(head_h);
    head(&top, &f.title, &f.legend)?;
    let areas = body.split_evenly((rows, cols));
    for ((task, bars), area) in f.panels.iter().zip(&areas) {
        let nc = bars.len().max(1) as f64;
        let mut chart = ChartBuilder::on(area)
            .caption(task.as_str(), (FONT, 20))
            .margin(12)
            .x_label_area_size(12)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..nc, 0.0..1.15)
            .map_err(draw_err)?;
        let yf = tick_formatter(1.0, 6);
        chart
            .configure_mesh()
            .disable_x_mesh()
            .light_line_style(WHITE)
            .x_labels(0)
            .x_label_formatter(&|_| String::new())
            .y_labels(6)
            .y_label_formatter(&|v: &f64| if *v <= 1.0 + 1e-9 { yf(v) } else { String::new() })
            .y_desc("success rate (passed / runs)")
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .draw()
            .map_err(draw_err)?;
        for b in bars {
            let x = b.controller as f64;
            chart
                .draw_series(std::iter::once(Rectangle::new([(x + 0.15, 0.0), (x + 0.85, b.height)], b.color.filled())))
                .map_err(draw_err)?;
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((x + 0.5, b.height))
                        + Text::new(
                            b.label.clone(),
                            (0, -4),
                            (FONT, 15).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Bottom)),
                        ),
                ))
                .map_err(draw_err)?;
        }
    }
    Ok(())
}

/// A rendered figure: file stem, PNG bytes, SVG text.
pub type RenderedBench = (String, Vec<u8>, String);

fn both<
    F: Fn(&DrawingArea<BitMapBackend, Shift>) -> Result<(), PlotError>,
    G: Fn(&DrawingArea<SVGBackend, Shift>) -> Result<(), PlotError>,
>(
    size: (u32, u32),
    png: F,
    svg: G,
) -> Result<(Vec<u8>, String), PlotError> {
    let mut rgb = vec![255u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        png(&root)?;
        root.present().map_err(draw_err)?;
    }
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        svg(&root)?;
        root.present().map_err(draw_err)?;
    }
    Ok((encode_png(&rgb, size)?, text))
}

/// Every figure of the bench: `success_rate` and one `box_<metric>` per metric.
pub fn render_bench(d: &BenchData) -> Result<Vec<RenderedBench>, PlotError> {
    ensure_font()?;
    let (_, _, _, height) = layout(d.tasks.len(), d.controllers.len());
    let size = (WIDTH, height);
    let mut out = Vec::new();
    let bars = success_figure(d);
    let (png, svg) = both(size, |r| draw_bars(r, &bars), |r| draw_bars(r, &bars))?;
    out.push(("success_rate".to_string(), png, svg));
    for m in &d.metrics {
        let f = box_figure(d, m);
        let (png, svg) = both(size, |r| draw_boxes(r, &f), |r| draw_boxes(r, &f))?;
        out.push((f.stem.clone(), png, svg));
    }
    Ok(out)
}

/// Draw every figure of the bench into `dir` (PNG and SVG, each written under a temporary name
/// and renamed); returns the files written.
pub fn draw_bench(d: &BenchData, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let mut out = Vec::new();
    for (stem, png, svg) in render_bench(d)? {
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

    const NAN: f64 = f64::NAN;

    /// Two tasks, three controllers; the metric's values are given per (task, controller).
    fn data(values: Vec<Vec<Vec<f64>>>, success: Vec<Vec<(usize, usize)>>) -> BenchData {
        BenchData {
            name: "t".into(),
            tasks: vec!["dock".into(), "force-push".into()],
            controllers: vec!["paper".into(), "hybrid-force".into(), "admittance".into()],
            metrics: vec![BenchMetric {
                stem: "box_force_rmse".into(),
                name: "force RMSE".into(),
                unit: "N".into(),
                values,
            }],
            success,
        }
    }

    fn texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim().to_string()))
            .collect()
    }

    #[test]
    fn a_box_is_the_quartiles_whiskers_and_outliers_of_its_finite_runs() {
        // paper on force-push: 1..8, one far run (100) and a NaN. Sorted finite: 1 2 3 4 5 6 7 8 100
        // (n = 9): q1 at rank (9-1)/4 = 2 -> 3, median rank 4 -> 5, q3 rank 6 -> 7; IQR 4, fences
        // -3 and 13: whiskers 1 and 8, 100 an outlier.
        let paper = vec![5.0, 1.0, 100.0, 2.0, NAN, 8.0, 3.0, 7.0, 4.0, 6.0];
        // hybrid-force: 0.1 0.2 0.4 0.8 (n = 4): q1 at rank 0.75 -> 0.1 + 0.75 0.1 = 0.175, median
        // rank 1.5 -> 0.3, q3 rank 2.25 -> 0.4 + 0.25 0.4 = 0.5; IQR 0.325, fences within the
        // data: whiskers at min and max, no outlier.
        let hybrid = vec![0.8, 0.1, 0.4, 0.2, NAN, NAN, NAN, NAN, NAN, NAN];
        let none = vec![NAN; 10];
        let d = data(
            vec![vec![none.clone(), none.clone(), none.clone()], vec![paper, hybrid, none]],
            vec![vec![(0, 10); 3]; 2],
        );
        let f = box_figure(&d, &d.metrics[0]);
        assert_eq!(f.y_label, "force RMSE [N]");
        let dock = &f.panels[0];
        assert_eq!((dock.measured, dock.runs), (0, 30));
        assert!(dock.label.contains("n = 0 of 30"), "{}", dock.label);
        assert!(dock.boxes.iter().all(|b| b.stats.is_none()));
        let push = &f.panels[1];
        assert_eq!(push.label, "force-push: n = 13 of 30");
        let p = push.boxes[0].stats.as_ref().unwrap();
        assert_eq!((p.n, p.q1, p.median, p.q3), (9, 3.0, 5.0, 7.0));
        assert_eq!((p.whisker_lo, p.whisker_hi, p.outliers.clone()), (1.0, 8.0, vec![100.0]));
        let h = push.boxes[1].stats.as_ref().unwrap();
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert_eq!(h.n, 4);
        assert!(close(h.q1, 0.175) && close(h.median, 0.3) && close(h.q3, 0.5), "{h:?}");
        assert_eq!((h.whisker_lo, h.whisker_hi), (0.1, 0.8));
        assert!(h.outliers.is_empty());
        assert!(push.boxes[2].stats.is_none());
        // the axis holds the outlier
        assert!(push.y_max > 100.0);
        // the drawing carries the labels: panels' counts, the short box's n
        let (_, _, svg) = render_bench(&d).unwrap().into_iter().find(|f| f.0 == "box_force_rmse").unwrap();
        let t = texts(&svg);
        for want in ["force-push: n = 13 of 30", "force RMSE [N]", "n = 4", "n = 9"] {
            assert!(t.iter().any(|s| s == want), "{want:?} not in {t:?}");
        }
        assert!(t.iter().any(|s| s.starts_with("dock: n = 0 of 30")), "{t:?}");
    }

    #[test]
    fn quantiles_match_a_sort_and_count_definition() {
        // independent check of the interpolation: for p = k / (n - 1) the quantile is the k-th
        // smallest value exactly
        let v: Vec<f64> = (0..11).map(|i| ((i * 7) % 11) as f64 * 0.5).collect();
        let mut s = v.clone();
        s.sort_by(f64::total_cmp);
        for k in 0..11 {
            let want = v.iter().filter(|x| **x < s[k]).count() as f64 * 0.5;
            assert_eq!(quantile(&s, k as f64 / 10.0), want);
        }
    }

    #[test]
    fn bars_are_k_over_n_and_colours_are_the_controllers_everywhere() {
        let one = vec![vec![vec![1.0, 2.0]; 3]; 2];
        let d = data(one, vec![vec![(3, 8), (8, 8), (0, 8)], vec![(0, 8), (5, 8), (0, 0)]]);
        let f = success_figure(&d);
        let heights: Vec<Vec<f64>> = f.panels.iter().map(|(_, b)| b.iter().map(|b| b.height).collect()).collect();
        assert_eq!(heights, vec![vec![0.375, 1.0, 0.0], vec![0.0, 0.625, 0.0]]);
        let labels: Vec<&str> = f.panels[0].1.iter().map(|b| b.label.as_str()).collect();
        assert_eq!(labels, ["3/8", "8/8", "0/8"]);
        assert_eq!(f.panels[1].1[2].label, "0/0");
        let boxes = box_figure(&d, &d.metrics[0]);
        assert_eq!(f.legend, boxes.legend);
        for (c, (label, color)) in f.legend.iter().enumerate() {
            assert_eq!(label, &d.controllers[c]);
            assert_eq!(*color, f.panels[0].1[c].color);
            assert_eq!(*color, boxes.panels[1].boxes[c].color);
        }
        let colors: Vec<_> = f.legend.iter().map(|l| l.1).collect();
        assert!(colors[0] != colors[1] && colors[1] != colors[2] && colors[0] != colors[2]);
        let rendered = render_bench(&d).unwrap();
        let stems: Vec<&str> = rendered.iter().map(|r| r.0.as_str()).collect();
        assert_eq!(stems, ["success_rate", "box_force_rmse"]);
        let t = texts(&rendered[0].2);
        for want in ["3/8", "8/8", "5/8", "success rate (passed / runs)", "hybrid-force"] {
            assert!(t.iter().any(|s| s == want), "{want:?} not in {t:?}");
        }
        // the legend appears once per figure
        assert_eq!(t.iter().filter(|s| *s == "admittance").count(), 1, "{t:?}");
        // PNG signature
        assert_eq!(&rendered[0].1[..8], b"\x89PNG\r\n\x1a\n");
    }
}
