//! The four figures of a planar run (or of several runs overlaid), as PNG and SVG: described as
//! data by `Builder` and drawn by the shared chart ([`crate::chart`]).

use crate::chart::run_color;
use crate::chart::{
    clip_to, decimate, metres_to_mm, render_png_svg, robust_limits, spans, truncate, wall_surface, write_figures, Band,
    Panel, Series, Shade, ShadeMode, Sheet, Spec, CMD_COLOR, DECIMATION_BUCKETS, LIMIT_COLOR, PALETTE, REF_COLOR,
    SHADE_COLOR,
};
use crate::data::Run;
use crate::PlotError;
use aeroarm_io::Col;
use std::path::{Path, PathBuf};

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
}

impl Sheet for Figure {
    fn stem(self) -> &'static str {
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

    fn caption(self) -> &'static str {
        match self {
            Figure::Uav => "UAV position and attitude against their references (paper Fig. 4)",
            Figure::Arm => "arm joints against their references",
            Figure::Inputs => "inputs u = [T, F, f_m, f_e] and actuator limits",
            Figure::Contact => "wall contact force and penetration",
        }
    }
}

/// Every file name [`draw_all`] writes.
pub fn all_file_names() -> Vec<String> {
    Figure::ALL.iter().flat_map(|f| f.file_names()).collect()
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
                let limits = |run: &Run| run.info.actuators.map(|a| a.to_array());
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
                    wall_surface(&mut d, max_pen, (self.t0, self.t1));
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

/// Render one figure of `runs` (one run, or several overlaid) into PNG bytes and SVG text.
pub fn render_figure(runs: &[Run], fig: Figure) -> Result<(Vec<u8>, String), PlotError> {
    render_figure_in(runs, fig, None)
}

/// [`render_figure`] over the time window `[from, to]` \[s\] only (`None`: the whole runs).
pub fn render_figure_in(runs: &[Run], fig: Figure, window: Option<(f64, f64)>) -> Result<(Vec<u8>, String), PlotError> {
    if runs.is_empty() {
        return Err(PlotError::Draw("no runs to draw".into()));
    }
    let spec = Builder::with_window(runs, window)?.spec(fig);
    render_png_svg(&spec, fig.size())
}

/// Draw all four figures of `runs` into `dir` (`fig4_uav.png`, `fig4_uav.svg`, ...); one run gets
/// its own figures, several runs are overlaid. Returns the files written.
pub fn draw_all(runs: &[Run], dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    draw_all_in(runs, dir, None)
}

/// [`draw_all`] over the time window `[from, to]` \[s\] only (`aeroarm plot --from/--to`; the
/// titles give the window; `None`: the whole runs).
pub fn draw_all_in(runs: &[Run], dir: &Path, window: Option<(f64, f64)>) -> Result<Vec<PathBuf>, PlotError> {
    write_figures(dir, Figure::ALL.map(|fig| Ok((fig.file_names(), render_figure_in(runs, fig, window)?))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chart::*;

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
