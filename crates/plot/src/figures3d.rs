//! The figures of a 3-D run, PNG and SVG, drawn by the planar figures' renderer
//! ([`crate::figures`]: the same panels, decimation, contact shading, limit bands, millimetre
//! switch and clipping of start-up spikes), so both kinds of run look alike:
//!
//! - `position`: x, y, z against x*, y*, z*;
//! - `attitude`: roll, pitch, yaw against the commanded roll_c, pitch_c, yaw_c (and yaw*), in
//!   degrees, each angle unwrapped to a continuous curve (a yaw through ±180° does not jump);
//! - `arm`: the joints d_m, d_l, d_e against their references;
//! - `inputs`: the seven inputs T, F_x, F_y, tau_z, f_m, f_l, f_e, each with its actuator range
//!   (dashed lines at the limits, the saturated side tinted);
//! - `contact`: the contact force f_c and the penetration δ = −n·(O_e − wall point) \[mm\].
//!
//! Every panel shades the contact phases. The limits are a parameter ([`InputLimits3`]), the
//! summary's `actuators` by default.

use crate::chart::{
    clip_below, clip_to, decimate, metres_to_mm, render_png_svg, robust_limits, spans, write_figures, Band, Panel,
    Series, Shade, ShadeMode, Sheet, Spec, DECIMATION_BUCKETS, LIMIT_COLOR, PALETTE, REF_COLOR, SHADE_COLOR,
};
use crate::data3d::{InputLimits3, Run3};
use crate::PlotError;
use std::path::{Path, PathBuf};

/// The figures every 3-D run gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Figure3 {
    /// x, y, z against x*, y*, z*.
    Position,
    /// roll, pitch, yaw against roll_c, pitch_c, yaw_c (and yaw*).
    Attitude,
    /// d_m, d_l, d_e against their references.
    Arm,
    /// The seven inputs with their actuator limits.
    Inputs,
    /// f_c and the penetration δ.
    Contact,
}

impl Figure3 {
    /// All figures, in file order.
    pub const ALL: [Figure3; 5] =
        [Figure3::Position, Figure3::Attitude, Figure3::Arm, Figure3::Inputs, Figure3::Contact];
}

impl Sheet for Figure3 {
    fn stem(self) -> &'static str {
        match self {
            Figure3::Position => "position",
            Figure3::Attitude => "attitude",
            Figure3::Arm => "arm",
            Figure3::Inputs => "inputs",
            Figure3::Contact => "contact",
        }
    }

    fn panels(self) -> u32 {
        match self {
            Figure3::Position | Figure3::Attitude | Figure3::Arm => 3,
            Figure3::Inputs => 7,
            Figure3::Contact => 2,
        }
    }

    fn caption(self) -> &'static str {
        match self {
            Figure3::Position => "UAV position against its reference (3-D)",
            Figure3::Attitude => "attitude (ZYX Euler angles) against the commanded attitude",
            Figure3::Arm => "arm joints d_m (z_b), d_l (y_b), d_e (x_b) against their references",
            Figure3::Inputs => "inputs u = [T, F_x, F_y, τ_z, f_m, f_l, f_e] and actuator limits",
            Figure3::Contact => "wall contact force and penetration",
        }
    }
}

/// Every file name [`write_run_figures_3d`] writes.
pub fn all_file_names_3d() -> Vec<String> {
    Figure3::ALL.iter().flat_map(|f| f.file_names()).collect()
}

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// An attitude panel: y label, measured column, (reference column, label) pairs.
type AngleRow<'a> = (&'a str, &'a str, &'a [(&'a str, &'a str)]);

/// `v` made continuous: each step larger than π in magnitude is taken modulo 2π (NaN rows are
/// kept and do not reset the offset). Returns whether anything changed.
pub fn unwrap_angles(v: &mut [f64]) -> bool {
    let tau = 2.0 * std::f64::consts::PI;
    let mut offset = 0.0;
    let mut prev: Option<f64> = None;
    let mut changed = false;
    for x in v.iter_mut() {
        if !x.is_finite() {
            continue;
        }
        let raw = *x;
        if let Some(p) = prev {
            let d = raw - p;
            if d.abs() > std::f64::consts::PI {
                offset -= tau * (d / tau).round();
            }
        }
        prev = Some(raw);
        if offset != 0.0 {
            *x = raw + offset;
            changed = true;
        }
    }
    changed
}

struct Builder3<'a> {
    run: &'a Run3,
    limits: Option<InputLimits3>,
    t: &'a [f64],
    t0: f64,
    t1: f64,
    contact: Vec<bool>,
    unwrapped: bool,
}

impl<'a> Builder3<'a> {
    fn new(run: &'a Run3, limits: Option<&InputLimits3>) -> Result<Self, PlotError> {
        let t = run.column("t")?;
        let finite = t.iter().copied().filter(|v| v.is_finite());
        let t0 = finite.clone().fold(f64::INFINITY, f64::min);
        let mut t1 = finite.fold(f64::NEG_INFINITY, f64::max);
        if !(t0.is_finite() && t1.is_finite()) {
            return Err(PlotError::Draw("no finite time values".into()));
        }
        if t1 <= t0 {
            t1 = t0 + 1.0;
        }
        let limits = limits.copied().or(run.info.limits);
        Ok(Self { run, limits, t, t0, t1, contact: run.in_contact(), unwrapped: false })
    }

    fn segments(&self, v: &[f64]) -> Option<Vec<Vec<(f64, f64)>>> {
        let segs = decimate(self.t, v, self.t0, self.t1, DECIMATION_BUCKETS);
        (!segs.is_empty()).then_some(segs)
    }

    fn values(&mut self, name: &str, scale: f64, angle: bool) -> Option<Vec<f64>> {
        let mut v: Vec<f64> = self.run.get(name)?.to_vec();
        if angle && unwrap_angles(&mut v) {
            self.unwrapped = true;
        }
        Some(v.into_iter().map(|x| x * scale).collect())
    }

    fn shades(&self, p: &mut Panel) {
        let s = spans(self.t, &self.contact);
        if !s.is_empty() {
            p.shades.push(Shade { spans: s, color: SHADE_COLOR, mode: ShadeMode::Full, label: "in contact".into() });
        }
    }

    /// `measured` solid against `refs` dashed (the first black, a second one orange).
    fn panel(
        &mut self,
        y_label: &str,
        measured: (&str, &str),
        refs: &[(&str, &str)],
        scale: f64,
        angle: bool,
        min_span: f64,
    ) -> Panel {
        let mut p = Panel { y_label: y_label.into(), min_span, ..Panel::default() };
        self.shades(&mut p);
        if let Some(segments) = self.values(measured.0, scale, angle).and_then(|v| self.segments(&v)) {
            p.series.push(Series { label: measured.1.into(), color: PALETTE[0], dashed: false, width: 2, segments });
        }
        for (k, (col, label)) in refs.iter().enumerate() {
            if let Some(segments) = self.values(col, scale, angle).and_then(|v| self.segments(&v)) {
                let color = if k == 0 { REF_COLOR } else { PALETTE[3] };
                p.series.push(Series { label: (*label).into(), color, dashed: true, width: 2, segments });
            }
        }
        p
    }

    fn spec(&mut self, fig: Figure3) -> Spec {
        let mut panels = match fig {
            Figure3::Position => vec![
                self.panel("x [m]", ("x", "x"), &[("x_ref", "x* (reference)")], 1.0, false, 0.01),
                self.panel("y [m]", ("y", "y"), &[("y_ref", "y* (reference)")], 1.0, false, 0.01),
                self.panel("z [m]", ("z", "z"), &[("z_ref", "z* (reference)")], 1.0, false, 0.01),
            ],
            Figure3::Attitude => {
                let rows: [AngleRow; 3] = [
                    ("roll [deg]", "roll", &[("roll_c", "roll_c (commanded)")]),
                    ("pitch [deg]", "pitch", &[("pitch_c", "pitch_c (commanded)")]),
                    ("yaw [deg]", "yaw", &[("yaw_c", "yaw_c (commanded)"), ("yaw_ref", "yaw* (reference)")]),
                ];
                rows.iter()
                    .map(|(label, col, refs)| {
                        let mut p = self.panel(label, (col, col), refs, DEG, true, 1.0);
                        // a start-up spike of the commanded angle would scale the whole panel
                        let raw: Vec<f64> =
                            p.series.iter().flat_map(|s| s.segments.iter().flatten().map(|q| q.1)).collect();
                        if let Some(lim) = robust_limits(&raw, p.min_span) {
                            clip_to(&mut p, lim, (self.t1 - self.t0) / 40.0);
                        }
                        if self.run.get(refs[0].0).is_some_and(|c| c.iter().all(|v| v.is_nan())) {
                            p.note = Some(format!("{} not commanded (open loop)", refs[0].0));
                        }
                        p
                    })
                    .collect()
            }
            Figure3::Arm => vec![
                self.panel("d_m [m]", ("d_m", "d_m"), &[("d_m_ref", "d_m* (reference)")], 1.0, false, 0.01),
                self.panel("d_l [m]", ("d_l", "d_l"), &[("d_l_ref", "d_l* (reference)")], 1.0, false, 0.01),
                self.panel("d_e [m]", ("d_e", "d_e"), &[("d_e_ref", "d_e* (reference)")], 1.0, false, 0.01),
            ],
            Figure3::Inputs => {
                let labels = ["T [N]", "F_x [N]", "F_y [N]", "τ_z [N m]", "f_m [N]", "f_l [N]", "f_e [N]"];
                let lims = self.limits.map(|l| l.to_array());
                InputLimits3::COLUMNS
                    .iter()
                    .zip(labels)
                    .enumerate()
                    .map(|(k, (col, label))| {
                        let mut p = self.panel(label, (col, col), &[], 1.0, false, if k == 3 { 0.01 } else { 0.1 });
                        if let Some(l) = lims {
                            p.bands.push(Band {
                                lo: l[k][0],
                                hi: l[k][1],
                                color: LIMIT_COLOR,
                                label: "actuator limits".into(),
                            });
                        }
                        p
                    })
                    .collect()
            }
            Figure3::Contact => {
                let mut f = self.panel("f_c [N]", ("f_c", "f_c"), &[], 1.0, false, 0.1);
                let mut d =
                    Panel { y_label: "δ = −n·(O_e − p_wall) [mm]".into(), min_span: 1.0, ..Panel::default() };
                self.shades(&mut d);
                if self.run.has_wall() {
                    let pen: Vec<f64> = self.run.penetration().iter().map(|v| v * 1000.0).collect();
                    if let Some(segments) = self.segments(&pen) {
                        d.series.push(Series {
                            label: "δ".into(),
                            color: PALETTE[0],
                            dashed: false,
                            width: 2,
                            segments,
                        });
                    }
                    // clearance before the touch dwarfs the penetration: show the penetrated side
                    let max_pen = pen.iter().copied().filter(|v| v.is_finite()).fold(f64::NEG_INFINITY, f64::max);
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
                    f.note = Some(msg.into());
                    d.note = Some(msg.into());
                }
                vec![f, d]
            }
        };
        for p in &mut panels {
            metres_to_mm(p);
        }
        if let Some(p) = panels.first_mut() {
            p.legend_shades = true;
        }
        let extra = match fig {
            Figure3::Inputs if self.limits.is_none() => "actuator limits unknown (not in summary.json)",
            Figure3::Inputs => "tinted: beyond the actuator limits",
            Figure3::Attitude if self.unwrapped => "angles unwrapped to continuous curves",
            _ => "",
        };
        Spec { title: self.title(fig), subtitle: self.subtitle(extra), t_range: (self.t0, self.t1), panels }
    }

    fn title(&self, fig: Figure3) -> String {
        let who = if self.run.info.status == "ok" {
            self.run.label.clone()
        } else {
            format!("{} ({})", self.run.label, self.run.info.status)
        };
        format!("{who} — {}", fig.caption())
    }

    fn subtitle(&self, extra: &str) -> String {
        let i = &self.run.info;
        let wall = match (self.run.has_wall(), self.run.wall_at(0)) {
            (true, Some(w)) => {
                let v = |a: [f64; 3]| format!("({:.3}, {:.3}, {:.3})", a[0], a[1], a[2]);
                let moving = self.run.get("wall_point_x").is_some_and(|c| c.iter().any(|&x| x != c[0]));
                format!(
                    "{} wall through {} m, n = {}{}",
                    i.contact_model,
                    v(w.point),
                    v(w.normal),
                    if moving { " at t = 0 (moving)" } else { "" }
                )
            }
            _ => "no wall".into(),
        };
        let ctrl = if i.controller.is_empty() { "?" } else { &i.controller };
        let mut s = format!("controller {ctrl} · {} model · {wall}", i.model);
        if self.contact.iter().any(|&c| c) {
            s.push_str(" · shaded: in contact");
        }
        if !extra.is_empty() {
            s.push_str(" · ");
            s.push_str(extra);
        }
        s
    }
}

/// The figure `fig` of a 3-D `run` as PNG bytes and SVG text; `limits`: the actuator ranges
/// drawn on the inputs (`None`: the summary's).
pub fn render_figure_3d(
    run: &Run3,
    limits: Option<&InputLimits3>,
    fig: Figure3,
) -> Result<(Vec<u8>, String), PlotError> {
    let spec = Builder3::new(run, limits)?.spec(fig);
    render_png_svg(&spec, fig.size())
}

/// Draw the five figures of a 3-D `run` into `out_dir` (`position.png`, `position.svg`,
/// `attitude.*`, `arm.*`, `inputs.*`, `contact.*`), each file written under a temporary name and
/// renamed; `limits`: the actuator ranges drawn on the inputs (`None`: the summary's). Returns the
/// files written.
pub fn write_run_figures_3d(
    run: &Run3,
    limits: Option<&InputLimits3>,
    out_dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    write_figures(out_dir, Figure3::ALL.map(|fig| Ok((fig.file_names(), render_figure_3d(run, limits, fig)?))))
}

/// [`write_run_figures_3d`] of the finished 3-D run in `run_dir` (its `trajectory.csv`, read by
/// header name, and `summary.json`), into `out_dir`.
pub fn write_run_figures_3d_of_dir(
    run_dir: &Path,
    limits: Option<&InputLimits3>,
    out_dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    write_run_figures_3d(&Run3::load(run_dir)?, limits, out_dir)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chart::data_range;
    use crate::fixture3d;

    fn minmax(v: &[f64]) -> (f64, f64) {
        v.iter()
            .copied()
            .filter(|x| x.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)))
    }

    #[test]
    fn limit_lines_sit_at_the_given_limits_or_the_summarys() {
        let run = fixture3d::run();
        let spec = Builder3::new(&run, None).unwrap().spec(Figure3::Inputs);
        assert_eq!(spec.panels.len(), 7);
        for (k, p) in spec.panels.iter().enumerate() {
            assert_eq!(p.bands.len(), 1, "panel {k}");
            assert_eq!([p.bands[0].lo, p.bands[0].hi], fixture3d::LIMITS[k], "panel {k}: the summary's limits");
            assert_eq!(p.series[0].label, InputLimits3::COLUMNS[k]);
            // the series is the column, whole
            let (lo, hi) = data_range(p);
            let want = minmax(run.get(InputLimits3::COLUMNS[k]).unwrap());
            assert_eq!((lo, hi), want, "{}", InputLimits3::COLUMNS[k]);
        }
        // limits passed in replace the summary's
        let mine = InputLimits3::from_array(std::array::from_fn(|k| [-(k as f64) - 1.0, 2.0 * k as f64 + 0.5]));
        let spec = Builder3::new(&run, Some(&mine)).unwrap().spec(Figure3::Inputs);
        for (k, p) in spec.panels.iter().enumerate() {
            assert_eq!([p.bands[0].lo, p.bands[0].hi], mine.to_array()[k]);
        }
        // no limits anywhere: no bands, and the subtitle says so
        let mut bare = run.clone();
        bare.info.limits = None;
        let spec = Builder3::new(&bare, None).unwrap().spec(Figure3::Inputs);
        assert!(spec.panels.iter().all(|p| p.bands.is_empty()));
        assert!(spec.subtitle.contains("actuator limits unknown"), "{}", spec.subtitle);
        // tau_z saturates at 0.4: its series touches the upper limit line
        assert_eq!(data_range(&Builder3::new(&run, None).unwrap().spec(Figure3::Inputs).panels[3]).1, 0.4);
    }

    #[test]
    fn series_are_the_columns_in_their_units_and_yaw_is_continuous() {
        let run = fixture3d::run();
        let mut b = Builder3::new(&run, None).unwrap();
        let pos = b.spec(Figure3::Position);
        for (k, col) in ["x", "y", "z"].iter().enumerate() {
            let p = &pos.panels[k];
            assert_eq!(p.y_label, format!("{col} [m]"));
            let m = p.series.iter().find(|s| s.label == *col).unwrap();
            let r = minmax(&m.segments.iter().flatten().map(|q| q.1).collect::<Vec<_>>());
            assert_eq!(r, minmax(run.get(col).unwrap()), "{col}");
            assert!(p.series.iter().any(|s| s.dashed && s.label.starts_with(&format!("{col}*"))));
        }
        let arm = b.spec(Figure3::Arm);
        // d_l spans 8 cm: drawn in millimetres
        assert_eq!(arm.panels[1].y_label, "d_l [mm]");
        let (lo, hi) = minmax(run.get("d_l").unwrap());
        let d_l = arm.panels[1].series.iter().find(|s| s.label == "d_l").unwrap();
        let r = minmax(&d_l.segments.iter().flatten().map(|q| q.1).collect::<Vec<_>>());
        assert!((r.0 - lo * 1000.0).abs() < 1e-9 && (r.1 - hi * 1000.0).abs() < 1e-9, "{r:?}");
        let att = b.spec(Figure3::Attitude);
        assert!(att.subtitle.contains("unwrapped"), "{}", att.subtitle);
        let yaw = &att.panels[2];
        assert_eq!(yaw.y_label, "yaw [deg]");
        let pts: Vec<(f64, f64)> = yaw.series[0].segments.iter().flatten().copied().collect();
        assert!(pts.windows(2).all(|w| (w[1].1 - w[0].1).abs() < 90.0), "no jump through ±180°");
        // one turn of the helix: yaw grows by about 360°
        assert!(pts.last().unwrap().1 - pts[0].1 > 300.0, "{:?} .. {:?}", pts[0], pts.last());
        assert_eq!(yaw.series.len(), 3, "yaw, yaw_c and yaw*");
        // roll in degrees
        let (lo, hi) = minmax(run.get("roll").unwrap());
        let roll = att.panels[0].series.iter().find(|s| s.label == "roll").unwrap();
        let r = minmax(&roll.segments.iter().flatten().map(|q| q.1).collect::<Vec<_>>());
        assert!((r.0 - lo * DEG).abs() < 1e-9 && (r.1 - hi * DEG).abs() < 1e-9);
    }

    #[test]
    fn contact_phases_are_shaded_and_the_penetration_is_drawn_from_the_wall() {
        let run = fixture3d::run();
        let t = run.get("t").unwrap();
        let c = run.in_contact();
        let first = t[c.iter().position(|&x| x).unwrap()];
        let after = t[c.iter().rposition(|&x| x).unwrap() + 1];
        let mut b = Builder3::new(&run, None).unwrap();
        for fig in Figure3::ALL {
            let spec = b.spec(fig);
            for p in &spec.panels {
                assert_eq!(p.shades.len(), 1, "{fig:?} {}", p.y_label);
                assert_eq!(p.shades[0].spans, vec![(first, after)], "{fig:?}");
            }
            assert!(spec.subtitle.contains("moving"), "{}", spec.subtitle);
        }
        let spec = b.spec(Figure3::Contact);
        let d = &spec.panels[1];
        let delta = d.series.iter().find(|s| s.label == "δ").unwrap();
        let peak = delta.segments.iter().flatten().map(|q| q.1).fold(f64::NEG_INFINITY, f64::max);
        let want = minmax(run.get("penetration").unwrap()).1 * 1000.0;
        assert!((peak - want).abs() < 1e-9, "{peak} mm vs {want} mm");
        assert_eq!(d.floor, Some(-want.max(0.5)));
        // without the penetration column the same δ comes from the wall columns and O_e
        let mut names: Vec<String> = run.trajectory.names().to_vec();
        let k = names.iter().position(|n| n == "penetration").unwrap();
        names.remove(k);
        let cols: Vec<Vec<f64>> = names.iter().map(|n| run.get(n).unwrap().to_vec()).collect();
        let mut no_pen = run.clone();
        no_pen.trajectory = aeroarm_io::Trajectory::from_columns(names, cols);
        let spec = Builder3::new(&no_pen, None).unwrap().spec(Figure3::Contact);
        let peak2 = spec.panels[1].series[0].segments.iter().flatten().map(|q| q.1).fold(f64::NEG_INFINITY, f64::max);
        assert!((peak2 - want).abs() < 1e-9, "{peak2}");
        // no wall: notes instead of curves
        let mut none = run.clone();
        none.info.contact_model = "none".into();
        let spec = Builder3::new(&none, None).unwrap().spec(Figure3::Contact);
        assert!(spec.panels[0].series.is_empty() && spec.panels[1].note.as_deref().unwrap().contains("no wall"));
    }

    #[test]
    fn the_files_are_written_and_a_missing_column_is_named() {
        let dir = std::env::temp_dir().join(format!("aeroarm-fig3d-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let files = write_run_figures_3d_of_dir(&fixture3d::dir(), None, &dir).unwrap();
        assert_eq!(files.len(), 10);
        for fig in Figure3::ALL {
            let [png, svg] = fig.file_names();
            let bytes = std::fs::read(dir.join(&png)).unwrap();
            let dec = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().unwrap();
            let (w, h) = fig.size();
            assert_eq!((dec.info().width, dec.info().height), (w, h), "{png}");
            let text = std::fs::read_to_string(dir.join(&svg)).unwrap();
            assert!(text.starts_with("<svg") && text.contains("helix_fixture_3d"), "{svg}");
        }
        assert_eq!(all_file_names_3d().len(), 10);
        if let Ok(keep) = std::env::var("AEROARM_KEEP_FIGURES") {
            for f in &files {
                std::fs::copy(f, Path::new(&keep).join(f.file_name().unwrap())).unwrap();
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
        // a file without tau_z: the error names the column and the file
        let src = std::fs::read_to_string(fixture3d::dir().join("trajectory.csv")).unwrap();
        let bad = src.replacen(",tau_z,", ",tau_zz,", 1);
        let d2 = std::env::temp_dir().join(format!("aeroarm-fig3d-bad-{}", std::process::id()));
        std::fs::create_dir_all(&d2).unwrap();
        std::fs::write(d2.join("trajectory.csv"), bad).unwrap();
        std::fs::copy(fixture3d::dir().join("summary.json"), d2.join("summary.json")).unwrap();
        let e = write_run_figures_3d_of_dir(&d2, None, &d2).unwrap_err().to_string();
        assert!(e.contains("`tau_z`") && e.contains("trajectory.csv"), "{e}");
        std::fs::remove_dir_all(&d2).unwrap();
    }

    /// `run` with the columns `names` replaced by `f(name, old column)`.
    fn with_columns(run: &Run3, f: impl Fn(&str, &[f64]) -> Option<Vec<f64>>) -> Run3 {
        let names: Vec<String> = run.trajectory.names().to_vec();
        let cols =
            names.iter().map(|n| f(n, run.get(n).unwrap()).unwrap_or_else(|| run.get(n).unwrap().to_vec())).collect();
        let mut r = run.clone();
        r.trajectory = aeroarm_io::Trajectory::from_columns(names, cols);
        r
    }

    #[test]
    fn an_open_loop_run_says_its_attitude_is_not_commanded() {
        let run = fixture3d::run();
        let open = with_columns(&run, |n, c| n.ends_with("_c").then(|| vec![f64::NAN; c.len()]));
        let spec = Builder3::new(&open, None).unwrap().spec(Figure3::Attitude);
        for (k, c) in ["roll_c", "pitch_c", "yaw_c"].iter().enumerate() {
            let p = &spec.panels[k];
            assert_eq!(p.note.as_deref(), Some(format!("{c} not commanded (open loop)").as_str()));
            assert!(p.series.iter().all(|s| !s.label.starts_with(c)), "no {c} curve");
        }
        assert!(render_figure_3d(&open, None, Figure3::Attitude).is_ok());
    }

    #[test]
    fn unwrapping_keeps_continuity_across_nan() {
        let pi = std::f64::consts::PI;
        let mut v = vec![3.0, 3.1, f64::NAN, -3.1, -3.0, 3.1];
        assert!(unwrap_angles(&mut v));
        assert!((v[3] - (2.0 * pi - 3.1)).abs() < 1e-12 && (v[5] - 3.1).abs() < 1e-12, "{v:?}");
        let mut flat = vec![0.1, 0.2, -0.1];
        assert!(!unwrap_angles(&mut flat));
    }
}
