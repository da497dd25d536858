//! Figures of a campaign (`aeroarm sweep`): a success-rate heat map for a 2-D grid, success-rate
//! curves for a 1-D grid, and for Monte Carlo parameters a scatter of the key metric against each
//! parameter (pass green, fail red) and its histogram.

use crate::figures::{draw_err, encode_png, ensure_font, write_atomic, FONT};
use crate::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;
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
    /// The runs.
    pub runs: Vec<CampaignRun>,
}

const GREEN: RGBColor = RGBColor(30, 150, 60);
const RED: RGBColor = RGBColor(200, 40, 40);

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
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{}: success rate", c.name), (FONT, 30))
        .margin(20)
        .x_label_area_size(70)
        .y_label_area_size(110)
        .build_cartesian_2d(0.0..vb.len() as f64, 0.0..va.len() as f64)
        .map_err(draw_err)?;
    let (vbx, vay) = (vb.clone(), va.clone());
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(vb.len() * 2 + 1)
        .y_labels(va.len() * 2 + 1)
        .x_label_formatter(&move |x| {
            let i = (x - 0.5).round();
            if (x - 0.5 - i).abs() < 1e-6 && i >= 0.0 {
                vbx.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .y_label_formatter(&move |y| {
            let i = (y - 0.5).round();
            if (y - 0.5 - i).abs() < 1e-6 && i >= 0.0 {
                vay.get(i as usize).map(|v| short(v)).unwrap_or_default()
            } else {
                String::new()
            }
        })
        .x_desc(kb.as_str())
        .y_desc(ka.as_str())
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 22))
        .draw()
        .map_err(draw_err)?;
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
            let label = if n == 1 {
                if p == 1 {
                    "pass".to_string()
                } else {
                    "fail".into()
                }
            } else {
                format!("{:.0}%", 100.0 * r)
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    label,
                    (x0 + 0.38, y0 + 0.45),
                    (FONT, 20).into_font().color(&WHITE),
                )))
                .map_err(draw_err)?;
        }
    }
    Ok(())
});

both_backends!(RateCurve, |root, c| {
    root.fill(&WHITE).map_err(draw_err)?;
    let (k, vals) = &c.axes[0];
    let s = success(&c.runs, vals.len());
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{}: success rate against {k}", c.name), (FONT, 30))
        .margin(20)
        .x_label_area_size(70)
        .y_label_area_size(90)
        .build_cartesian_2d(-0.5..vals.len() as f64 - 0.5, 0.0..105.0)
        .map_err(draw_err)?;
    let v2 = vals.clone();
    chart
        .configure_mesh()
        .x_labels(vals.len() * 2 + 1)
        .x_label_formatter(&move |x| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                v2.get(i as usize).map(|v| short(v)).unwrap_or_default()
            } else {
                String::new()
            }
        })
        .x_desc(k.as_str())
        .y_desc("runs passed [%]")
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 22))
        .draw()
        .map_err(draw_err)?;
    let pts: Vec<(f64, f64)> = s
        .iter()
        .enumerate()
        .filter(|(_, (_, n))| *n > 0)
        .map(|(i, (p, n))| (i as f64, 100.0 * *p as f64 / *n as f64))
        .collect();
    chart.draw_series(LineSeries::new(pts.clone(), GREEN.stroke_width(3))).map_err(draw_err)?;
    chart.draw_series(pts.iter().map(|p| Circle::new(*p, 6, GREEN.filled()))).map_err(draw_err)?;
    Ok(())
});

/// Index of the Monte Carlo parameter columns (those that are not grid axes).
fn mc_columns(c: &Campaign) -> Vec<usize> {
    (c.axes.len()..c.keys.len()).collect()
}

both_backends!(Scatter, |root, c| {
    root.fill(&WHITE).map_err(draw_err)?;
    let cols = mc_columns(c);
    let (title, body) = root.split_vertically(60);
    title
        .draw_text(
            &format!("{}: {} against the sampled parameters (green pass, red fail)", c.name, c.metric_label),
            &(FONT, 26).into(),
            (20, 15),
        )
        .map_err(draw_err)?;
    let ncol = 2usize.min(cols.len().max(1));
    let nrow = cols.len().div_ceil(ncol).max(1);
    let panels = body.split_evenly((nrow, ncol));
    let finite: Vec<f64> = c.runs.iter().map(|r| r.metric).filter(|m| m.is_finite()).collect();
    let ymax = finite.iter().copied().fold(0.0, f64::max).max(1e-9) * 1.05;
    for (panel, &col) in panels.iter().zip(&cols) {
        let xs: Vec<f64> = c.runs.iter().filter_map(|r| r.params[col].parse().ok()).collect();
        let (lo, hi) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        let (lo, hi) = if lo < hi { (lo, hi) } else { (lo - 0.5, lo + 0.5) };
        let mut chart = ChartBuilder::on(panel)
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(lo..hi, 0.0..ymax)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(c.keys[col].as_str())
            .x_labels(6)
            .y_labels(6)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 18))
            .draw()
            .map_err(draw_err)?;
        for pass in [true, false] {
            let color = if pass { GREEN } else { RED };
            let pts = c.runs.iter().filter(|r| r.pass == pass).filter_map(|r| {
                let x: f64 = r.params[col].parse().ok()?;
                let y = if r.metric.is_finite() { r.metric.min(ymax) } else { ymax };
                Some(Circle::new((x, y), 3, color.mix(0.7).filled()))
            });
            chart.draw_series(pts).map_err(draw_err)?;
        }
    }
    Ok(())
});

both_backends!(Histogram, |root, c| {
    root.fill(&WHITE).map_err(draw_err)?;
    let finite: Vec<(f64, bool)> = c.runs.iter().filter(|r| r.metric.is_finite()).map(|r| (r.metric, r.pass)).collect();
    let hi = finite.iter().map(|m| m.0).fold(0.0, f64::max).max(1e-9);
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
    let top = counts.iter().map(|(a, b)| a + b).max().unwrap_or(1).max(1) as f64 * 1.1;
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!("{}: distribution of {} ({} runs; green pass, red fail)", c.name, c.metric_label, c.runs.len()),
            (FONT, 24),
        )
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..hi, 0.0..top)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(c.metric_label.as_str())
        .y_desc("runs")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 20))
        .draw()
        .map_err(draw_err)?;
    for (b, (p, f)) in counts.iter().enumerate() {
        let x0 = b as f64 * w;
        chart
            .draw_series(std::iter::once(Rectangle::new([(x0, 0.0), (x0 + w * 0.95, *p as f64)], GREEN.filled())))
            .map_err(draw_err)?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x0, *p as f64), (x0 + w * 0.95, (*p + *f) as f64)],
                RED.filled(),
            )))
            .map_err(draw_err)?;
    }
    Ok(())
});

fn short(v: &str) -> String {
    match v.parse::<f64>() {
        Ok(x) if x != 0.0 && (x.abs() >= 1e4 || x.abs() < 1e-3) => format!("{x:.0e}"),
        Ok(x) => format!("{}", (x * 1e4).round() / 1e4),
        Err(_) => v.to_string(),
    }
}

/// Draw the figures that fit the campaign into `dir`; returns the files written.
pub fn draw_campaign(c: &Campaign, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let mut figs: Vec<(&str, (Vec<u8>, String))> = Vec::new();
    match c.axes.len() {
        2 => figs.push(("success_map", render!((1200, 900), HeatMap, c)?)),
        1 => figs.push(("success_rate", render!((1200, 700), RateCurve, c)?)),
        _ => {}
    }
    if !mc_columns(c).is_empty() && c.runs.len() > 1 {
        let rows = mc_columns(c).len().div_ceil(2) as u32;
        figs.push(("scatter", render!((1400, 60 + 380 * rows.max(1)), Scatter, c)?));
        figs.push(("histogram", render!((1200, 700), Histogram, c)?));
    }
    let mut out = Vec::new();
    for (stem, (png, svg)) in figs {
        for (ext, bytes) in [("png", png.as_slice()), ("svg", svg.as_bytes())] {
            let p = dir.join(format!("{stem}.{ext}"));
            write_atomic(&p, bytes)?;
            out.push(p);
        }
    }
    Ok(out)
}
