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
//!
//! A figure is data ([`SheetDef`]: its panels, each a named column against named references,
//! with an actuator range or the contact's special panels), drawn by one builder over the run's
//! columns by name: the five figures above are five sheets, and a multirotor run's figures
//! ([`sheets_mr`]: position, attitude, joints, thrusts, efforts, contact) are the same code over
//! its columns (`q_<joint>`, `thrust_<i>`, `tau_<joint>`), sharing the position, attitude and
//! contact sheets.

use crate::chart::{
    clip_to, decimate, metres_to_mm, render_png_svg, robust_limits, spans, wall_surface, write_figures, Band, Panel,
    Series, Shade, ShadeMode, Sheet, Spec, DECIMATION_BUCKETS, LIMIT_COLOR, PALETTE, REF_COLOR, SHADE_COLOR,
};
use crate::data3d::{InputLimits3, Run3};
use crate::data_mr::InfoMr;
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

/// What a panel draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PanelKind {
    /// The measured column against its references (an angle: unwrapped, a start-up spike
    /// clipped, "not commanded" when the first reference is all NaN).
    Series,
    /// f_c, or a note when the run has no wall.
    ContactForce,
    /// The penetration δ \[mm\] with the wall's surface, or a note when the run has no wall.
    Penetration,
}

/// One panel of a figure over named columns.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelDef {
    /// The y axis' label.
    pub y_label: String,
    /// The measured column and its legend label.
    pub measured: (String, String),
    /// Reference columns and their labels (dashed: the first black, a second orange).
    pub refs: Vec<(String, String)>,
    /// Scale of the values (180/π: degrees).
    pub scale: f64,
    /// An angle (unwrapped).
    pub angle: bool,
    /// The smallest y span drawn.
    pub min_span: f64,
    /// The actuator range (dashed lines, the saturated side tinted).
    pub band: Option<[f64; 2]>,
    /// What it draws.
    pub kind: PanelKind,
}

impl PanelDef {
    /// `measured` (its label the column's name) against `refs`.
    pub fn series(
        y_label: &str,
        measured: &str,
        refs: &[(&str, &str)],
        scale: f64,
        angle: bool,
        min_span: f64,
    ) -> Self {
        Self {
            y_label: y_label.into(),
            measured: (measured.into(), measured.into()),
            refs: refs.iter().map(|(c, l)| (c.to_string(), l.to_string())).collect(),
            scale,
            angle,
            min_span,
            band: None,
            kind: PanelKind::Series,
        }
    }
}

/// A figure as data: its file stem, what its title says, its panels top to bottom, and for a
/// figure of inputs whether the actuator ranges are known (the subtitle says so).
#[derive(Clone, Debug, PartialEq)]
pub struct SheetDef {
    /// File stem (`position` → `position.png`, `position.svg`).
    pub stem: String,
    /// The end of its title.
    pub caption: String,
    /// Panels, stacked.
    pub panels: Vec<PanelDef>,
    /// `Some(known)` for a figure of inputs with their ranges.
    pub limits: Option<bool>,
}

impl SheetDef {
    /// Size in pixels (as [`Sheet::size`]).
    pub fn size(&self) -> (u32, u32) {
        (
            crate::chart::WIDTH,
            crate::chart::TITLE_H + self.panels.len() as u32 * crate::chart::PANEL_H + crate::chart::BOTTOM_EXTRA,
        )
    }
    /// The PNG and SVG file names.
    pub fn file_names(&self) -> [String; 2] {
        [format!("{}.png", self.stem), format!("{}.svg", self.stem)]
    }
}

impl Figure3 {
    /// The figure as data; `limits`: the inputs' ranges.
    pub fn sheet(self, limits: Option<&InputLimits3>) -> SheetDef {
        let s = PanelDef::series;
        let panels = match self {
            Figure3::Position => vec![
                s("x [m]", "x", &[("x_ref", "x* (reference)")], 1.0, false, 0.01),
                s("y [m]", "y", &[("y_ref", "y* (reference)")], 1.0, false, 0.01),
                s("z [m]", "z", &[("z_ref", "z* (reference)")], 1.0, false, 0.01),
            ],
            Figure3::Attitude => vec![
                s("roll [deg]", "roll", &[("roll_c", "roll_c (commanded)")], DEG, true, 1.0),
                s("pitch [deg]", "pitch", &[("pitch_c", "pitch_c (commanded)")], DEG, true, 1.0),
                s(
                    "yaw [deg]",
                    "yaw",
                    &[("yaw_c", "yaw_c (commanded)"), ("yaw_ref", "yaw* (reference)")],
                    DEG,
                    true,
                    1.0,
                ),
            ],
            Figure3::Arm => vec![
                s("d_m [m]", "d_m", &[("d_m_ref", "d_m* (reference)")], 1.0, false, 0.01),
                s("d_l [m]", "d_l", &[("d_l_ref", "d_l* (reference)")], 1.0, false, 0.01),
                s("d_e [m]", "d_e", &[("d_e_ref", "d_e* (reference)")], 1.0, false, 0.01),
            ],
            Figure3::Inputs => {
                let labels = ["T [N]", "F_x [N]", "F_y [N]", "τ_z [N m]", "f_m [N]", "f_l [N]", "f_e [N]"];
                let lims = limits.map(|l| l.to_array());
                InputLimits3::COLUMNS
                    .iter()
                    .zip(labels)
                    .enumerate()
                    .map(|(k, (col, label))| PanelDef {
                        band: lims.map(|l| l[k]),
                        ..s(label, col, &[], 1.0, false, if k == 3 { 0.01 } else { 0.1 })
                    })
                    .collect()
            }
            Figure3::Contact => vec![
                PanelDef { kind: PanelKind::ContactForce, ..s("f_c [N]", "f_c", &[], 1.0, false, 0.1) },
                PanelDef {
                    kind: PanelKind::Penetration,
                    ..s("δ = −n·(O_e − p_wall) [mm]", "penetration", &[], 1.0, false, 1.0)
                },
            ],
        };
        SheetDef {
            stem: self.stem().into(),
            caption: self.caption().into(),
            panels,
            limits: (self == Figure3::Inputs).then_some(limits.is_some()),
        }
    }
}

/// The figures of a multirotor run, from its joints' and rotors' names: `position` and
/// `attitude` (the 3-D sheets: the base against its reference), `joints` (each `q_<joint>`
/// against `q_ref_<joint>`; `units`: rad or m per joint), `thrusts` (each `thrust_<i>` applied,
/// and commanded dashed, within its range), `efforts` (each `tau_<joint>` within its URDF effort)
/// and `contact` (the 3-D sheet).
pub fn sheets_mr(info: &InfoMr, units: &[&str]) -> Vec<SheetDef> {
    let mut position = Figure3::Position.sheet(None);
    position.caption = "base position against its reference (multirotor)".into();
    let mut attitude = Figure3::Attitude.sheet(None);
    attitude.caption = "base attitude (ZYX Euler angles), yaw against its reference".into();
    let unit = |j: usize| units.get(j).copied().unwrap_or("rad");
    let short = short_names(&info.joints);
    let joints = info
        .joints
        .iter()
        .enumerate()
        .map(|(j, n)| {
            let (q, r) = (format!("q_{n}"), format!("q_ref_{n}"));
            let label = format!("q_{}* (reference)", short[j]);
            let mut p = PanelDef::series(
                &format!("q_{} [{}]", short[j], unit(j)),
                &q,
                &[(r.as_str(), label.as_str())],
                1.0,
                false,
                0.01,
            );
            p.measured.1 = format!("q_{}", short[j]);
            p
        })
        .collect();
    let ranged = |col: String, name: String, label: String, refs: Vec<(String, String)>, min_span: f64| PanelDef {
        band: info.range(&name),
        refs,
        ..PanelDef::series(&label, &col, &[], 1.0, false, min_span)
    };
    let thrusts: Vec<PanelDef> = (1..=info.rotors)
        .map(|i| {
            let c = format!("thrust_{i}");
            let cmd = vec![(format!("thrust_cmd_{i}"), "commanded".to_string())];
            ranged(c.clone(), format!("T_{i}"), format!("{c} [N]"), cmd, 0.1)
        })
        .collect();
    let efforts: Vec<PanelDef> = info
        .joints
        .iter()
        .enumerate()
        .map(|(j, n)| {
            let u = if unit(j) == "m" { "N" } else { "N m" };
            let mut p =
                ranged(format!("tau_{n}"), format!("tau_{n}"), format!("tau_{} [{u}]", short[j]), Vec::new(), 0.01);
            p.measured.1 = format!("tau_{}", short[j]);
            p
        })
        .collect();
    let known = |p: &[PanelDef]| Some(!p.is_empty() && p.iter().all(|p| p.band.is_some()));
    let prefix = &info.joints.first().map_or("", |j| &j[..j.len() - short[0].len()]);
    let named = if prefix.is_empty() { String::new() } else { format!(" (joints {prefix}…)") };
    let mut out = vec![position, attitude];
    if !info.joints.is_empty() {
        out.push(SheetDef {
            stem: "joints".into(),
            caption: format!("arm joints against their references{named}"),
            panels: joints,
            limits: None,
        });
    }
    out.push(SheetDef {
        stem: "thrusts".into(),
        caption: "rotor thrusts (applied; commanded dashed) and their ranges".into(),
        limits: known(&thrusts),
        panels: thrusts,
    });
    if !info.joints.is_empty() {
        out.push(SheetDef {
            stem: "efforts".into(),
            caption: format!("joint efforts and their URDF limits{named}"),
            limits: known(&efforts),
            panels: efforts,
        });
    }
    out.push(Figure3::Contact.sheet(None));
    out
}

/// The joints' names without the prefix they all share (cut after an `_`), for the figures'
/// labels: `flying_arm_3__j_link_1_link_2` → `link_1_link_2` beside its siblings; a single
/// joint keeps its name.
pub fn short_names(names: &[String]) -> Vec<String> {
    if names.len() < 2 {
        return names.to_vec();
    }
    let first = names[0].as_bytes();
    let mut common = first.len();
    for n in &names[1..] {
        common = common.min(first.iter().zip(n.as_bytes()).take_while(|(a, b)| a == b).count());
    }
    // cut after the last `_` of the common prefix, leaving every name something
    let cut = names[0][..common].rfind('_').map_or(0, |k| k + 1);
    let cut = if names.iter().all(|n| n.len() > cut) { cut } else { 0 };
    names.iter().map(|n| n[cut..].to_string()).collect()
}

/// Every file name [`write_run_figures_3d`] writes.
pub fn all_file_names_3d() -> Vec<String> {
    Figure3::ALL.iter().flat_map(|f| f.file_names()).collect()
}

const DEG: f64 = 180.0 / std::f64::consts::PI;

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
        let sheet = fig.sheet(self.limits.as_ref());
        self.spec_of(&sheet)
    }

    /// One panel of `d`.
    fn panel_of(&mut self, d: &PanelDef) -> Panel {
        let refs: Vec<(&str, &str)> = d.refs.iter().map(|(c, l)| (c.as_str(), l.as_str())).collect();
        let measured = (d.measured.0.as_str(), d.measured.1.as_str());
        match d.kind {
            PanelKind::Series => {
                let mut p = self.panel(&d.y_label, measured, &refs, d.scale, d.angle, d.min_span);
                if d.angle {
                    // a start-up spike of the commanded angle would scale the whole panel
                    let raw: Vec<f64> =
                        p.series.iter().flat_map(|s| s.segments.iter().flatten().map(|q| q.1)).collect();
                    if let Some(lim) = robust_limits(&raw, p.min_span) {
                        clip_to(&mut p, lim, (self.t1 - self.t0) / 40.0);
                    }
                    if let Some(r) = refs.first() {
                        if self.run.get(r.0).is_some_and(|c| c.iter().all(|v| v.is_nan())) {
                            p.note = Some(format!("{} not commanded (open loop)", r.0));
                        }
                    }
                }
                if let Some(b) = d.band {
                    p.bands.push(Band { lo: b[0], hi: b[1], color: LIMIT_COLOR, label: "actuator limits".into() });
                }
                p
            }
            PanelKind::ContactForce => {
                let mut f = self.panel(&d.y_label, measured, &refs, d.scale, d.angle, d.min_span);
                if !self.run.has_wall() {
                    f.series.clear();
                    f.note = Some(NO_WALL.into());
                }
                f
            }
            PanelKind::Penetration => {
                let mut p = Panel { y_label: d.y_label.clone(), min_span: d.min_span, ..Panel::default() };
                self.shades(&mut p);
                if self.run.has_wall() {
                    let pen: Vec<f64> = self.run.penetration().iter().map(|v| v * 1000.0).collect();
                    if let Some(segments) = self.segments(&pen) {
                        p.series.push(Series {
                            label: "δ".into(),
                            color: PALETTE[0],
                            dashed: false,
                            width: 2,
                            segments,
                        });
                    }
                    // clearance before the touch dwarfs the penetration: show the penetrated side
                    let max_pen = pen.iter().copied().filter(|v| v.is_finite()).fold(f64::NEG_INFINITY, f64::max);
                    wall_surface(&mut p, max_pen, (self.t0, self.t1));
                } else {
                    p.note = Some(NO_WALL.into());
                }
                p
            }
        }
    }

    /// The figure `sheet` of the run.
    fn spec_of(&mut self, sheet: &SheetDef) -> Spec {
        let mut panels: Vec<Panel> = sheet.panels.iter().map(|d| self.panel_of(d)).collect();
        for p in &mut panels {
            metres_to_mm(p);
        }
        if let Some(p) = panels.first_mut() {
            p.legend_shades = true;
        }
        let extra = match sheet.limits {
            Some(false) => "actuator limits unknown (not in summary.json)",
            Some(true) => "tinted: beyond the actuator limits",
            None if self.unwrapped && sheet.panels.iter().any(|p| p.angle) => "angles unwrapped to continuous curves",
            None => "",
        };
        Spec { title: self.title(&sheet.caption), subtitle: self.subtitle(extra), t_range: (self.t0, self.t1), panels }
    }

    fn title(&self, caption: &str) -> String {
        let who = if self.run.info.status == "ok" {
            self.run.label.clone()
        } else {
            format!("{} ({})", self.run.label, self.run.info.status)
        };
        format!("{who} — {caption}")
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

const NO_WALL: &str = "no wall in this scenario (contact.model = \"none\")";

/// The figure `sheet` of `run` (3-D or multirotor) as PNG bytes and SVG text.
pub fn render_sheet(run: &Run3, sheet: &SheetDef) -> Result<(Vec<u8>, String), PlotError> {
    let spec = Builder3::new(run, None)?.spec_of(sheet);
    render_png_svg(&spec, sheet.size())
}

/// Draw each of `sheets` of `run` into `out_dir` (`STEM.png`, `STEM.svg`), each file under a
/// temporary name first; returns the files written.
pub fn write_sheets(run: &Run3, sheets: &[SheetDef], out_dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let mut b = Builder3::new(run, None)?;
    write_figures(
        out_dir,
        sheets.iter().map(|sh| {
            let spec = b.spec_of(sh);
            Ok((sh.file_names(), render_png_svg(&spec, sh.size())?))
        }),
    )
}

/// `position_error.png` and `.svg`: the base position error |p − p*| \[mm\] of each run over
/// time, overlaid (e.g. a law with and without a feed-forward on the same scenario), each run's
/// maximum and RMS in the subtitle; into `out_dir`.
pub fn write_position_error_overlay(runs: &[&Run3], out_dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let what = Overlay {
        stem: "position_error",
        title: "base position error",
        y_label: "|p − p*| [mm]",
        unit: "mm",
        subtitle: "|p − p*| of the base over each run's rows",
        columns: &["x", "y", "z", "x_ref", "y_ref", "z_ref"],
        value: |v| 1000.0 * ((v[0] - v[3]).powi(2) + (v[1] - v[4]).powi(2) + (v[2] - v[5]).powi(2)).sqrt(),
    };
    write_overlay(runs, &what, out_dir)
}

/// `position_error.*` ([`write_position_error_overlay`]) and `contact_force.*` (the normal
/// contact force f_c \[N\] of each run, overlaid): the figures `aeroarm compare` draws of 3-D and
/// multirotor runs; into `out_dir`.
pub fn write_compare_overlays(runs: &[&Run3], out_dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let mut files = write_position_error_overlay(runs, out_dir)?;
    let what = Overlay {
        stem: "contact_force",
        title: "contact force",
        y_label: "f_c [N]",
        unit: "N",
        subtitle: "normal contact force f_c over each run's rows",
        columns: &["f_c"],
        value: |v| v[0],
    };
    files.extend(write_overlay(runs, &what, out_dir)?);
    Ok(files)
}

/// One overlaid quantity: the figure's file stem and texts, the columns it reads and its value
/// from them (in that order).
struct Overlay {
    stem: &'static str,
    title: &'static str,
    y_label: &'static str,
    unit: &'static str,
    subtitle: &'static str,
    columns: &'static [&'static str],
    value: fn(&[f64]) -> f64,
}

/// `STEM.png` and `.svg`: the quantity `what` of each run over time, overlaid, each run's max
/// and RMS in the subtitle.
fn write_overlay(runs: &[&Run3], what: &Overlay, out_dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let mut panel = Panel { y_label: what.y_label.into(), min_span: 1.0, ..Panel::default() };
    let (mut t0, mut t1) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut stats = Vec::new();
    for r in runs {
        let t = r.column("t")?;
        t0 = t.iter().copied().fold(t0, f64::min);
        t1 = t.iter().copied().fold(t1, f64::max);
    }
    if !(t0.is_finite() && t1 > t0) {
        return Err(PlotError::Draw("no time span".into()));
    }
    for (k, r) in runs.iter().enumerate() {
        let t = r.column("t")?;
        let cols = what.columns.iter().map(|n| r.column(n)).collect::<Result<Vec<_>, _>>()?;
        let mut row = vec![0.0; cols.len()];
        let e: Vec<f64> = (0..t.len())
            .map(|i| {
                for (v, c) in row.iter_mut().zip(&cols) {
                    *v = c[i];
                }
                (what.value)(&row)
            })
            .collect();
        let finite: Vec<f64> = e.iter().copied().filter(|v| v.is_finite()).collect();
        let max = finite.iter().copied().fold(0.0, f64::max);
        let rms = (finite.iter().map(|v| v * v).sum::<f64>() / finite.len().max(1) as f64).sqrt();
        let unit = what.unit;
        stats.push(format!("{}: max {max:.1} {unit}, RMS {rms:.1} {unit}", r.label));
        panel.series.push(Series {
            label: r.label.clone(),
            color: PALETTE[k % PALETTE.len()],
            dashed: false,
            width: 2,
            segments: decimate(t, &e, t0, t1, DECIMATION_BUCKETS),
        });
    }
    let names: Vec<&str> = runs.iter().map(|r| r.label.as_str()).collect();
    let spec = Spec {
        title: format!("{} — {}", what.title, names.join(" vs ")),
        subtitle: format!("{} · {}", what.subtitle, stats.join(" · ")),
        t_range: (t0, t1),
        panels: vec![panel],
    };
    let size = (crate::chart::WIDTH, crate::chart::TITLE_H + crate::chart::PANEL_H + crate::chart::BOTTOM_EXTRA);
    let files = [format!("{}.png", what.stem), format!("{}.svg", what.stem)];
    write_figures(out_dir, [Ok((files, render_png_svg(&spec, size)?))])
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
