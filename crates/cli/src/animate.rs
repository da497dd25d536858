//! `aeroarm animate DIR --gif OUT.gif`: the viewer's scene as an animated GIF, for slides and
//! papers.
//!
//! The same scene as `view.html` (assets/viewer.js): the ducted fan tilted by theta, the arm's two
//! prismatic links (p_m^i, p_e^i of Sec. II-A), the end effector, the wall, the thrust, flap and
//! contact-force arrows, the trace and the set point, plus a time bar (contact intervals marked)
//! and the time in a small built-in bitmap font; no system fonts. Every shape is a polygon filled
//! by a small scanline rasterizer at 3x3 samples per pixel (anti-aliasing), quantized to one
//! global palette; each frame stores only the rectangle that changed.

use crate::view::{kept_rows, RunData, ViewError};
use aeroarm_io::Col;
use std::borrow::Cow;
use std::f64::consts::PI;
use std::path::Path;

/// GIF options (validated by [`GifOptions::validate`]).
#[derive(Clone, Debug)]
pub struct GifOptions {
    /// Frames per second of the GIF.
    pub fps: f64,
    /// Simulated seconds per second of GIF (the duration scale).
    pub speed: f64,
    /// Width [px].
    pub width: u32,
    /// Height [px].
    pub height: u32,
    /// First simulated instant [s] (default: the first row).
    pub start: Option<f64>,
    /// Last simulated instant [s] (default: the last row).
    pub end: Option<f64>,
}

/// The most frames a GIF may have.
pub const MAX_FRAMES: usize = 5000;

impl GifOptions {
    /// Check the options against the run; errors name the option and the allowed range.
    pub fn validate(&self, t0: f64, t1: f64) -> Result<(f64, f64, usize), String> {
        if !(self.fps.is_finite() && self.fps > 0.0 && self.fps <= 50.0) {
            return Err(format!("--fps {}: must be in (0, 50]", self.fps));
        }
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return Err(format!("--speed {}: must be a positive number (simulated s per GIF s)", self.speed));
        }
        for (name, v) in [("--width", self.width), ("--height", self.height)] {
            if !(64..=4096).contains(&v) {
                return Err(format!("{name} {v}: must be in [64, 4096] px"));
            }
        }
        let start = self.start.unwrap_or(t0);
        let end = self.end.unwrap_or(t1);
        if !(start.is_finite() && start >= t0 && start <= t1) {
            return Err(format!("--start {start}: must lie in the run's time span [{t0}, {t1}] s"));
        }
        if !(end.is_finite() && end > start && end <= t1 + 1e-9) {
            return Err(format!("--end {end}: must lie in ({start}, {t1}] s"));
        }
        let frames = ((end - start) / self.speed * self.fps).floor() as usize + 1;
        if frames > MAX_FRAMES {
            return Err(format!(
                "{frames} frames (({end} - {start}) s / --speed {} x --fps {}): at most {MAX_FRAMES}; raise --speed or lower --fps",
                self.speed, self.fps
            ));
        }
        Ok((start, end, frames))
    }
}

// -------------------------------------------------------------------------------------------------
// Colours (the viewer's, assets/viewer.js)

type Rgb = [u8; 3];
/// A point (pixels or metres).
type Pt = (f64, f64);

const fn hex(v: u32) -> Rgb {
    [(v >> 16) as u8, (v >> 8) as u8, v as u8]
}

const BG: Rgb = hex(0xfbfbfd);
const GRID: Rgb = hex(0xe6e8ee);
const DUCT: Rgb = hex(0x3d4a5c);
const DUCT_FILL: Rgb = hex(0x5b6b82);
const FAN: Rgb = hex(0x1f2733);
const HUB: Rgb = hex(0x8795a8);
const VANE: Rgb = hex(0xe08a1e);
const ARM: Rgb = hex(0x6b7280);
const ARM_ROD: Rgb = hex(0x9aa3af);
const EFFECTOR: Rgb = hex(0x111827);
const WALL: Rgb = hex(0xb08d6a);
const WALL_FILL: Rgb = hex(0xefe3d3);
const TRACE: Rgb = hex(0x2563eb);
const GHOST: Rgb = hex(0xc7d2fe);
const SETPOINT: Rgb = hex(0x16a34a);
const THRUST: Rgb = hex(0x7c3aed);
const CONTACT: Rgb = hex(0xdc2626);
const CONTACT_BAR: Rgb = hex(0xfca5a5);
const TEXT: Rgb = hex(0x1f2937);
const WHITE: Rgb = hex(0xffffff);
const BAR: Rgb = hex(0xd1d5db);

const BASE: &[Rgb] = &[
    BG,
    GRID,
    DUCT,
    DUCT_FILL,
    FAN,
    HUB,
    VANE,
    ARM,
    ARM_ROD,
    EFFECTOR,
    WALL,
    WALL_FILL,
    TRACE,
    GHOST,
    SETPOINT,
    THRUST,
    CONTACT,
    CONTACT_BAR,
    TEXT,
    WHITE,
    BAR,
];

fn mix(a: Rgb, b: Rgb, u: f64) -> Rgb {
    let m = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * u).round() as u8;
    [m(a[0], b[0]), m(a[1], b[1]), m(a[2], b[2])]
}

/// One global palette: the scene's colours, their blends with the two backgrounds (the
/// anti-aliased edges) and a grey ramp; index 255 is reserved for "unchanged" (transparent).
fn palette() -> Vec<Rgb> {
    let mut p: Vec<Rgb> = BASE.to_vec();
    for &c in BASE {
        for bg in [BG, WALL_FILL, DUCT_FILL] {
            for u in [0.25, 0.5, 0.75] {
                p.push(mix(bg, c, u));
            }
        }
    }
    for i in 0..16 {
        let v = (i * 17) as u8;
        p.push([v, v, v]);
    }
    p.sort();
    p.dedup();
    p.truncate(255);
    p
}

/// Nearest palette entry of every colour with 5 bits per channel.
struct Quantizer {
    lut: Vec<u8>,
}

impl Quantizer {
    fn new(pal: &[Rgb]) -> Self {
        let mut lut = vec![0u8; 32 * 32 * 32];
        for (i, slot) in lut.iter_mut().enumerate() {
            let c = [((i >> 10) & 31) * 8 + 4, ((i >> 5) & 31) * 8 + 4, (i & 31) * 8 + 4];
            let mut best = (u32::MAX, 0usize);
            for (j, p) in pal.iter().enumerate() {
                let d: u32 = (0..3).map(|k| (c[k] as i32 - p[k] as i32).pow(2) as u32).sum();
                if d < best.0 {
                    best = (d, j);
                }
            }
            *slot = best.1 as u8;
        }
        Self { lut }
    }
    fn index(&self, c: Rgb) -> u8 {
        self.lut[((c[0] as usize >> 3) << 10) | ((c[1] as usize >> 3) << 5) | (c[2] as usize >> 3)]
    }
}

// -------------------------------------------------------------------------------------------------
// Rasterizer

/// Supersampled RGB image; shapes are given in output-pixel coordinates (y down).
struct Raster {
    w: usize,
    h: usize,
    ss: usize,
    px: Vec<Rgb>,
}

impl Raster {
    const SS: usize = 3;
    fn new(w: usize, h: usize) -> Self {
        Self { w, h, ss: Self::SS, px: vec![BG; w * h * Self::SS * Self::SS] }
    }
    fn clear(&mut self, c: Rgb) {
        self.px.fill(c);
    }
    /// Fill a polygon (even-odd rule) with sample centres inside.
    fn polygon(&mut self, pts: &[(f64, f64)], c: Rgb) {
        if pts.len() < 3 {
            return;
        }
        let s = self.ss as f64;
        let (sw, sh) = (self.w * self.ss, self.h * self.ss);
        let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in pts {
            y0 = y0.min(p.1 * s);
            y1 = y1.max(p.1 * s);
        }
        if !(y0.is_finite() && y1.is_finite()) {
            return;
        }
        let r0 = (y0 - 0.5).ceil().max(0.0) as usize;
        let r1 = ((y1 - 0.5).floor() + 1.0).clamp(0.0, sh as f64) as usize;
        let mut xs: Vec<f64> = Vec::with_capacity(8);
        for row in r0..r1 {
            let yc = row as f64 + 0.5;
            xs.clear();
            for k in 0..pts.len() {
                let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
                let (ay, by) = (a.1 * s, b.1 * s);
                if (ay <= yc) != (by <= yc) {
                    xs.push(a.0 * s + (yc - ay) * (b.0 - a.0) * s / (by - ay));
                }
            }
            xs.sort_by(f64::total_cmp);
            for pair in xs.chunks_exact(2) {
                let i0 = (pair[0] - 0.5).ceil().clamp(0.0, sw as f64) as usize;
                let i1 = (pair[1] - 0.5).ceil().clamp(0.0, sw as f64) as usize;
                if i1 > i0 {
                    self.px[row * sw + i0..row * sw + i1].fill(c);
                }
            }
        }
    }
    fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: Rgb) {
        self.polygon(&[(x0, y0), (x1, y0), (x1, y1), (x0, y1)], c);
    }
    fn circle(&mut self, (cx, cy): (f64, f64), r: f64, c: Rgb) {
        let n = ((r * 2.0) as usize).clamp(12, 64);
        let pts: Vec<_> =
            (0..n).map(|i| 2.0 * PI * i as f64 / n as f64).map(|a| (cx + r * a.cos(), cy + r * a.sin())).collect();
        self.polygon(&pts, c);
    }
    /// A segment `width` px wide, with round ends when `round`.
    fn line(&mut self, a: (f64, f64), b: (f64, f64), width: f64, c: Rgb, round: bool) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = dx.hypot(dy);
        let hw = width / 2.0;
        if len > 1e-9 {
            let (nx, ny) = (-dy / len * hw, dx / len * hw);
            self.polygon(&[(a.0 + nx, a.1 + ny), (b.0 + nx, b.1 + ny), (b.0 - nx, b.1 - ny), (a.0 - nx, a.1 - ny)], c);
        }
        if round && hw > 0.6 {
            self.circle(a, hw, c);
            self.circle(b, hw, c);
        }
    }
    fn polyline(&mut self, pts: &[(f64, f64)], width: f64, c: Rgb) {
        for w in pts.windows(2) {
            self.line(w[0], w[1], width, c, true);
        }
    }
    /// Box-filter down to output pixels.
    fn downsample(&self, out: &mut [Rgb]) {
        let (s, sw) = (self.ss, self.w * self.ss);
        let n = (s * s) as u32;
        for y in 0..self.h {
            for x in 0..self.w {
                let mut acc = [0u32; 3];
                for dy in 0..s {
                    let row = (y * s + dy) * sw + x * s;
                    for p in &self.px[row..row + s] {
                        acc[0] += p[0] as u32;
                        acc[1] += p[1] as u32;
                        acc[2] += p[2] as u32;
                    }
                }
                out[y * self.w + x] =
                    [((acc[0] + n / 2) / n) as u8, ((acc[1] + n / 2) / n) as u8, ((acc[2] + n / 2) / n) as u8];
            }
        }
    }
    /// Text in the built-in 5x7 font, `cell` px per font pixel, top-left at (x, y).
    fn text(&mut self, s: &str, x: f64, y: f64, cell: f64, c: Rgb) {
        for (k, ch) in s.chars().enumerate() {
            let g = glyph(ch);
            let gx = x + k as f64 * 6.0 * cell;
            for (row, bits) in g.iter().enumerate() {
                for col in 0..5 {
                    if bits & (0x10 >> col) != 0 {
                        let (px, py) = (gx + col as f64 * cell, y + row as f64 * cell);
                        self.rect(px, py, px + cell, py + cell, c);
                    }
                }
            }
        }
    }
}

/// 5x7 glyphs for the time label ("t = 12.50 s"): digits, '.', '-', '=', 't', 's', ' '.
fn glyph(c: char) -> [u8; 7] {
    match c {
        '0' => [0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e],
        '1' => [0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e],
        '2' => [0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f],
        '3' => [0x1e, 0x01, 0x01, 0x0e, 0x01, 0x01, 0x1e],
        '4' => [0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02],
        '5' => [0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e],
        '6' => [0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e],
        '7' => [0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e],
        '9' => [0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c],
        '.' => [0, 0, 0, 0, 0, 0x0c, 0x0c],
        '-' => [0, 0, 0, 0x1f, 0, 0, 0],
        '=' => [0, 0, 0x1f, 0, 0x1f, 0, 0],
        't' => [0x08, 0x08, 0x1c, 0x08, 0x08, 0x09, 0x06],
        's' => [0, 0, 0x0f, 0x10, 0x0e, 0x01, 0x1e],
        _ => [0; 7],
    }
}

// -------------------------------------------------------------------------------------------------
// The scene

/// The run's columns the scene uses, with the state at one instant interpolated between rows.
struct Scene<'a> {
    t: &'a [f64],
    cols: Vec<Option<&'a [f64]>>,
    r: f64,
    h: f64,
    c: f64,
    wall_x: Option<f64>,
    thrust_max: f64,
    flap_max: f64,
    max_fc: f64,
}

const COLS: [Col; 13] = [
    Col::X,
    Col::Y,
    Col::Theta,
    Col::Dm,
    Col::De,
    Col::XRef,
    Col::YRef,
    Col::Thrust,
    Col::Flap,
    Col::Fc,
    Col::Xe,
    Col::Ye,
    Col::Contact,
];
const X: usize = 0;
const Y: usize = 1;
const TH: usize = 2;
const DM: usize = 3;
const DE: usize = 4;
const XR: usize = 5;
const YR: usize = 6;
const TT: usize = 7;
const FF: usize = 8;
const FC: usize = 9;
const XE: usize = 10;
const YE: usize = 11;
const CT: usize = 12;

#[derive(Clone, Copy, Debug)]
struct Sample {
    /// Time [s].
    t: f64,
    /// Row at or before t.
    i: usize,
    /// Values of COLS at t.
    v: [f64; 13],
}

impl<'a> Scene<'a> {
    fn new(run: &'a RunData) -> Self {
        let t = run.column(Col::Time).expect("load_run checks t");
        let cols = COLS.iter().map(|c| run.column(*c)).collect();
        let thrust = run.actuator("thrust").unwrap_or([0.0, 30.0]);
        let flap = run.actuator("flap").unwrap_or([-3.0, 3.0]);
        let max_fc =
            run.column(Col::Fc).map_or(0.0, |f| f.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max));
        Self {
            t,
            cols,
            r: run.geometry("r").unwrap_or(0.15),
            h: run.geometry("h").unwrap_or(0.0),
            c: run.geometry("c").unwrap_or(0.2),
            wall_x: run.geometry("wall_x"),
            thrust_max: thrust[1].max(1e-9),
            flap_max: flap[0].abs().max(flap[1].abs()).max(1e-9),
            max_fc,
        }
    }

    fn col(&self, k: usize) -> Option<&'a [f64]> {
        self.cols[k]
    }

    fn sample(&self, t: f64) -> Sample {
        let n = self.t.len();
        let i = match self.t.partition_point(|&ti| ti <= t) {
            0 => 0,
            p => (p - 1).min(n - 1),
        };
        let j = (i + 1).min(n - 1);
        let u = if j > i && self.t[j] > self.t[i] {
            ((t - self.t[i]) / (self.t[j] - self.t[i])).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let mut v = [f64::NAN; 13];
        for (k, slot) in v.iter_mut().enumerate() {
            if let Some(c) = self.col(k) {
                *slot = if k == CT { c[if u < 0.5 { i } else { j }] } else { c[i] + (c[j] - c[i]) * u };
            }
        }
        if self.col(CT).is_none() {
            v[CT] = if v[FC] > 0.0 { 1.0 } else { 0.0 };
        }
        Sample { t, i, v }
    }

    /// Same framing as the viewer's `sceneBounds`.
    fn bounds(&self) -> (f64, f64, f64, f64) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for k in [X, XE, XR] {
            for &v in self.col(k).unwrap_or(&[]) {
                if v.is_finite() {
                    x0 = x0.min(v);
                    x1 = x1.max(v);
                }
            }
        }
        for k in [Y, YE, YR] {
            for &v in self.col(k).unwrap_or(&[]) {
                if v.is_finite() {
                    y0 = y0.min(v);
                    y1 = y1.max(v);
                }
            }
        }
        if !x0.is_finite() || !y0.is_finite() {
            return (-0.5, 0.5, 0.5, 1.5);
        }
        x0 -= self.r.abs() + 0.3;
        x1 += 0.25;
        if let Some(w) = self.wall_x {
            x1 = x1.max(w + 0.25);
        }
        y0 -= (self.c.abs() + 0.15).max(0.3);
        y1 += 0.55;
        (x0, x1, y0, y1)
    }
}

/// World (metres, y up) to pixels, and a body frame on top of it.
#[derive(Clone, Copy)]
struct View {
    k: f64,
    ox: f64,
    oy: f64,
}

impl View {
    fn px(&self, (x, y): (f64, f64)) -> (f64, f64) {
        (self.ox + x * self.k, self.oy - y * self.k)
    }
}

#[derive(Clone, Copy)]
struct Body {
    x: f64,
    y: f64,
    s: f64,
    c: f64,
    view: View,
}

impl Body {
    fn px(&self, (bx, by): (f64, f64)) -> (f64, f64) {
        self.view.px((self.x + self.c * bx - self.s * by, self.y + self.s * bx + self.c * by))
    }
    fn poly(&self, pts: &[(f64, f64)]) -> Vec<(f64, f64)> {
        pts.iter().map(|&p| self.px(p)).collect()
    }
}

fn rounded_rect(x0: f64, y0: f64, x1: f64, y1: f64, r: f64) -> Vec<(f64, f64)> {
    let r = r.min((x1 - x0).abs() / 2.0).min((y1 - y0).abs() / 2.0);
    let mut v = Vec::with_capacity(24);
    for (cx, cy, a0) in
        [(x1 - r, y0 + r, -PI / 2.0), (x1 - r, y1 - r, 0.0), (x0 + r, y1 - r, PI / 2.0), (x0 + r, y0 + r, PI)]
    {
        for k in 0..=5 {
            let a = a0 + PI / 2.0 * k as f64 / 5.0;
            v.push((cx + r * a.cos(), cy + r * a.sin()));
        }
    }
    v
}

fn ellipse(cx: f64, cy: f64, rx: f64, ry: f64, rot: f64, n: usize) -> Vec<(f64, f64)> {
    let (s, c) = rot.sin_cos();
    (0..n)
        .map(|i| {
            let a = 2.0 * PI * i as f64 / n as f64;
            let (ex, ey) = (rx * a.cos(), ry * a.sin());
            (cx + c * ex - s * ey, cy + s * ex + c * ey)
        })
        .collect()
}

fn quad_bezier(p0: (f64, f64), p1: (f64, f64), p2: (f64, f64), out: &mut Vec<(f64, f64)>) {
    for k in 1..=6 {
        let u = k as f64 / 6.0;
        let a = (1.0 - u) * (1.0 - u);
        let b = 2.0 * u * (1.0 - u);
        let c = u * u;
        out.push((a * p0.0 + b * p1.0 + c * p2.0, a * p0.1 + b * p1.1 + c * p2.1));
    }
}

/// An arrow from `a` along `d` (pixels).
fn arrow(r: &mut Raster, a: (f64, f64), d: (f64, f64), width: f64, c: Rgb) {
    let len = d.0.hypot(d.1);
    if len < 2.0 {
        return;
    }
    let (ux, uy) = (d.0 / len, d.1 / len);
    let head = (len * 0.45).min(width * 3.5 + 4.0);
    let tip = (a.0 + d.0, a.1 + d.1);
    r.line(a, (tip.0 - ux * head * 0.8, tip.1 - uy * head * 0.8), width, c, true);
    let base = (tip.0 - ux * head, tip.1 - uy * head);
    r.polygon(
        &[
            tip,
            (base.0 - uy * head * 0.45, base.1 + ux * head * 0.45),
            (base.0 + uy * head * 0.45, base.1 - ux * head * 0.45),
        ],
        c,
    );
}

fn nice_step(span: f64, count: f64) -> f64 {
    let raw = span / count.max(1.0);
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

/// Draw the frame at `s` into `r`; `u` = output px per px of the viewer at 640 x 360 (line
/// widths), `window` the GIF's time span (the time bar), `trace` the whole path (x, y).
fn draw_frame(r: &mut Raster, sc: &Scene, s: &Sample, view: View, u: f64, window: (f64, f64), trace: &[(f64, f64)]) {
    let (t_start, t_end) = window;
    let (w, h) = (r.w as f64, r.h as f64);
    let scene_h = h - 14.0 * u;
    r.clear(BG);
    // grid
    let (wx0, wx1) = (-view.ox / view.k, (w - view.ox) / view.k);
    let (wy0, wy1) = ((view.oy - scene_h) / view.k, view.oy / view.k);
    let step = nice_step(wx1 - wx0, 10.0);
    let mut gx = (wx0 / step).ceil() * step;
    while gx <= wx1 {
        let p = view.px((gx, 0.0)).0;
        r.rect(p - 0.5, 0.0, p + 0.5, scene_h, GRID);
        gx += step;
    }
    let mut gy = (wy0 / step).ceil() * step;
    while gy <= wy1 {
        let p = view.px((0.0, gy)).1;
        r.rect(0.0, p - 0.5, w, p + 0.5, GRID);
        gy += step;
    }
    // wall
    if let Some(wx) = sc.wall_x {
        let xw = view.px((wx, 0.0)).0;
        if xw < w {
            r.rect(xw, 0.0, w, scene_h, WALL_FILL);
            let gap = 12.0 * u;
            let mut d = -scene_h;
            while d < w - xw {
                // hatch, clipped to the wall
                let (a, b) = ((xw + d, scene_h), (xw + d + scene_h, 0.0));
                if let Some((a, b)) = clip_x(a, b, xw, w) {
                    r.line(a, b, 1.0 * u, mix(WALL_FILL, WALL, 0.5), false);
                }
                d += gap;
            }
            r.rect(xw - 1.25 * u, 0.0, xw + 1.25 * u, scene_h, WALL);
        }
    }
    // the whole path (faint), the trace so far
    let ghost: Vec<_> = trace.iter().map(|&p| view.px(p)).collect();
    r.polyline(&thin(&ghost, 1.5 * u), 1.5 * u, GHOST);
    let upto = trace_prefix(trace, s);
    let past: Vec<_> = upto.iter().map(|&p| view.px(p)).collect();
    r.polyline(&thin(&past, 1.5 * u), 2.0 * u, TRACE);
    // body and arm
    let (sn, cs) = s.v[TH].sin_cos();
    let b = Body { x: s.v[X], y: s.v[Y], s: sn, c: cs, view };
    draw_body(r, sc, s, &b, u);
    // set point, on top of the body (with a white halo)
    let (xr, yr) = (s.v[XR], s.v[YR]);
    if xr.is_finite() && yr.is_finite() {
        let p = view.px((xr, yr));
        let rr = 9.0 * u;
        for (width, col) in [(4.5 * u, WHITE), (2.0 * u, SETPOINT)] {
            r.line((p.0 - rr, p.1), (p.0 + rr, p.1), width, col, false);
            r.line((p.0, p.1 - rr), (p.0, p.1 + rr), width, col, false);
            ring(r, p, rr * 0.6, width, col);
        }
    }
    // contact force on the end effector, along -x
    let fc = s.v[FC];
    if fc > 0.0 && s.v[XE].is_finite() && sc.max_fc > 0.0 {
        let a = view.px((s.v[XE], s.v[YE]));
        arrow(r, a, (-fc * 0.25 / sc.max_fc * view.k, 0.0), 4.0 * u, CONTACT);
    }
    // time bar with the contact intervals, and the time
    let (bx0, bx1) = (10.0 * u, w - 10.0 * u);
    let by = h - 8.0 * u;
    r.rect(bx0, by - 2.0 * u, bx1, by + 2.0 * u, BAR);
    let span = (t_end - t_start).max(1e-12);
    let tx = |t: f64| bx0 + (t - t_start) / span * (bx1 - bx0);
    if let Some(ct) = sc.col(CT) {
        let mut on: Option<f64> = None;
        for (i, &c) in ct.iter().enumerate() {
            let t = sc.t[i];
            match (c > 0.5, on) {
                (true, None) => on = Some(t),
                (false, Some(t0)) => {
                    bar_span(r, tx(t0.max(t_start)), tx(t.min(t_end)), by, u);
                    on = None;
                }
                _ => {}
            }
        }
        if let Some(t0) = on {
            bar_span(r, tx(t0.max(t_start)), bx1, by, u);
        }
    }
    let now = tx(s.t);
    r.rect(bx0, by - 1.0 * u, now.max(bx0), by + 1.0 * u, TRACE);
    r.circle((now, by), 4.0 * u, TRACE);
    let cell = (2.0 * u).round().max(1.0);
    let label = format!("t = {:.2} s", s.t);
    r.rect(8.0 * u, 8.0 * u, 8.0 * u + (label.len() as f64 * 6.0 + 3.0) * cell, 8.0 * u + 10.0 * cell, WHITE);
    r.text(&label, 8.0 * u + 2.0 * cell, 8.0 * u + 1.5 * cell, cell, TEXT);
}

fn bar_span(r: &mut Raster, x0: f64, x1: f64, by: f64, u: f64) {
    if x1 > x0 {
        r.rect(x0, by - 3.0 * u, x1, by + 3.0 * u, CONTACT_BAR);
    }
}

fn ring(r: &mut Raster, c: (f64, f64), radius: f64, width: f64, col: Rgb) {
    let n = 32;
    let pts: Vec<_> = (0..=n)
        .map(|i| 2.0 * PI * i as f64 / n as f64)
        .map(|a| (c.0 + radius * a.cos(), c.1 + radius * a.sin()))
        .collect();
    for w in pts.windows(2) {
        r.line(w[0], w[1], width, col, false);
    }
}

/// Clip segment a-b to x0 <= x <= x1 (None when it lies outside).
fn clip_x(a: Pt, b: Pt, x0: f64, x1: f64) -> Option<(Pt, Pt)> {
    let at = |x: f64| (x, a.1 + (x - a.0) * (b.1 - a.1) / (b.0 - a.0));
    let (mut p, mut q) = (a, b);
    if p.0 < x0 {
        if q.0 < x0 {
            return None;
        }
        p = at(x0);
    }
    if q.0 > x1 {
        if p.0 > x1 {
            return None;
        }
        q = at(x1);
    }
    Some((p, q))
}

/// Drop points closer than `min` px to the previous kept one (keeps the last).
fn thin(pts: &[(f64, f64)], min: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(pts.len().min(4096));
    for (k, &p) in pts.iter().enumerate() {
        if !(p.0.is_finite() && p.1.is_finite()) {
            continue;
        }
        match out.last() {
            Some(&l) if (p.0 - l.0).abs() < min && (p.1 - l.1).abs() < min && k + 1 < pts.len() => {}
            _ => out.push(p),
        }
    }
    out
}

fn trace_prefix(trace: &[(f64, f64)], s: &Sample) -> Vec<(f64, f64)> {
    let mut v = trace[..=s.i.min(trace.len() - 1)].to_vec();
    v.push((s.v[X], s.v[Y]));
    v
}

/// The ducted fan and the arm (body frame; the same shapes as assets/viewer.js `drawBody`).
fn draw_body(r: &mut Raster, sc: &Scene, s: &Sample, b: &Body, u: f64) {
    let w = (0.72 * sc.r.abs()).clamp(0.04, 0.1);
    let ww = 0.02;
    let top = 0.07;
    let c = sc.c.abs();
    let bottom = -(c - 0.03).clamp(0.06, 0.17);
    let vx = 0.55 * w;
    // struts and vane supports
    for yy in [top - 0.055, bottom + 0.035] {
        r.line(b.px((-w, yy)), b.px((w, yy)), 2.5 * u, HUB, false);
    }
    r.line(b.px((-vx, bottom)), b.px((-vx, -c)), 2.5 * u, HUB, false);
    r.line(b.px((vx, bottom)), b.px((vx, -c)), 2.5 * u, HUB, false);
    // centre body
    let body = b.poly(&rounded_rect(-0.022, bottom + 0.015, 0.022, top - 0.02, 0.012));
    r.polygon(&body, DUCT);
    let inner = b.poly(&rounded_rect(
        -0.022 + 1.5 / b.view.k,
        bottom + 0.015 + 1.5 / b.view.k,
        0.022 - 1.5 / b.view.k,
        top - 0.02 - 1.5 / b.view.k,
        0.01,
    ));
    r.polygon(&inner, HUB);
    // rotor
    r.polygon(&b.poly(&ellipse(0.0, top - 0.022, w - 0.004, 0.006, 0.0, 32)), FAN);
    r.polygon(&b.poly(&rounded_rect(-0.012, top - 0.032, 0.012, top - 0.008, 0.004)), DUCT_FILL);
    // duct walls
    for side in [-1.0, 1.0] {
        let (xi, xo) = (side * w, side * (w + ww));
        let mut pts = vec![(xi, bottom), (xi, top - 0.012)];
        quad_bezier((xi, top - 0.012), (xi, top + 0.004), ((xi + xo) / 2.0, top + 0.006), &mut pts);
        quad_bezier(((xi + xo) / 2.0, top + 0.006), (xo, top + 0.004), (xo, top - 0.012), &mut pts);
        pts.push((xo, bottom + 0.01));
        let outline = b.poly(&pts);
        r.polygon(&outline, DUCT);
        // inset fill: shrink towards the wall's centre line by ~1.5 px
        let cxm = (xi + xo) / 2.0;
        let e = 1.5 / b.view.k;
        let shrunk: Vec<_> = pts
            .iter()
            .map(|&(x, y)| (x + (cxm - x).signum() * e.min((cxm - x).abs()), y + if y > top - 0.02 { -e } else { e }))
            .collect();
        r.polygon(&b.poly(&shrunk), DUCT_FILL);
    }
    // vanes
    let deflect = if s.v[FF].is_finite() { 0.35 * (s.v[FF] / sc.flap_max).clamp(-1.0, 1.0) } else { 0.0 };
    for xx in [-vx, 0.0, vx] {
        r.polygon(&b.poly(&ellipse(xx, -c, 0.006, 0.022, deflect, 20)), VANE);
    }
    // c.g. marker
    let rc = (0.011f64).max(5.0 / b.view.k);
    let centre = b.px((0.0, 0.0));
    let rpx = rc * b.view.k;
    r.circle(centre, rpx + 0.8 * u, FAN);
    r.circle(centre, rpx, WHITE);
    for q in [0.0, PI] {
        let mut pie = vec![(0.0, 0.0)];
        for k in 0..=8 {
            let a = q + PI / 2.0 * k as f64 / 8.0;
            pie.push((rc * a.cos(), rc * a.sin()));
        }
        r.polygon(&b.poly(&pie), FAN);
    }
    // arm: base plate at r t - h n, first link along n to O_m, second along t to O_e
    let (ar, ah) = (sc.r, sc.h);
    let a = s.v[DM] - ah;
    let bb = ar + s.v[DE];
    let side = if ar >= 0.0 { 1.0 } else { -1.0 };
    r.line(b.px((side * (w + ww), -ah)), b.px((ar, -ah)), 5.0 * u, ARM, false);
    r.polygon(&b.poly(&rounded_rect(ar - 0.009, -ah - 0.035, ar + 0.009, -ah + 0.035, 0.003)), ARM);
    let rod = (0.007f64 * b.view.k).max(3.0 * u);
    r.line(b.px((ar, -ah)), b.px((ar, a)), rod, ARM_ROD, false);
    r.polygon(&b.poly(&rounded_rect(ar - 0.012, a - 0.011, ar + 0.045, a + 0.011, 0.004)), ARM);
    let rod2 = (0.008f64 * b.view.k).max(3.0 * u);
    if bb - 0.008 > ar + 0.04 {
        r.line(b.px((ar + 0.04, a)), b.px((bb - 0.008, a)), rod2, ARM_ROD, false);
    }
    let om = b.px((ar, a));
    let rj = (0.006 * b.view.k).max(3.0 * u);
    r.circle(om, rj + 0.8 * u, EFFECTOR);
    r.circle(om, rj, WHITE);
    let pad = if s.v[CT] > 0.5 { CONTACT } else { EFFECTOR };
    r.polygon(&b.poly(&rounded_rect(bb - 0.012, a - 0.03, bb, a + 0.03, 0.003)), pad);
    // thrust along n from the inlet, flap force along t at the vanes
    if s.v[TT].is_finite() {
        let l = 0.45 * s.v[TT] / sc.thrust_max;
        let p0 = b.px((0.0, top + 0.012));
        let p1 = b.px((0.0, top + 0.012 + l));
        arrow(r, p0, (p1.0 - p0.0, p1.1 - p0.1), 3.5 * u, THRUST);
    }
    if s.v[FF].is_finite() {
        let l = 0.15 * s.v[FF] / sc.flap_max;
        let p0 = b.px((0.0, -c - 0.035));
        let p1 = b.px((l, -c - 0.035));
        arrow(r, p0, (p1.0 - p0.0, p1.1 - p0.1), 2.5 * u, VANE);
    }
}

// -------------------------------------------------------------------------------------------------
// The GIF

/// Render the run to `path`; returns the number of frames written.
pub fn write_gif(run: &RunData, opts: &GifOptions, path: &Path) -> Result<usize, ViewError> {
    let sc = Scene::new(run);
    let (t0, t1) = (sc.t[0], sc.t[sc.t.len() - 1]);
    let (start, end, frames) = opts.validate(t0, t1).map_err(ViewError::Input)?;
    let (w, h) = (opts.width as usize, opts.height as usize);
    // line widths scale with the image; 1 at 640 x 360
    let u = (w as f64 / 640.0).min(h as f64 / 360.0).clamp(0.5, 4.0);
    let (x0, x1, y0, y1) = sc.bounds();
    let scene_h = h as f64 - 14.0 * u;
    let k = (w as f64 / (x1 - x0)).min(scene_h / (y1 - y0));
    let view = View { k, ox: w as f64 / 2.0 - (x0 + x1) / 2.0 * k, oy: scene_h / 2.0 + (y0 + y1) / 2.0 * k };
    // the trace: every row, thinned to whole pixels when drawn
    let xs = sc.col(X).expect("load_run checks x");
    let ys = sc.col(Y).expect("load_run checks y");
    let trace: Vec<(f64, f64)> = kept_rows(xs.len(), 1).into_iter().map(|i| (xs[i], ys[i])).collect();

    let pal = palette();
    let q = Quantizer::new(&pal);
    let mut flat: Vec<u8> = pal.iter().flatten().copied().collect();
    flat.resize(256 * 3, 0);
    const UNCHANGED: u8 = 255;

    let tmp = path.with_extension("gif.partial");
    let io = |p: &Path| {
        let p = p.display().to_string();
        move |e: std::io::Error| ViewError::Io { path: p, source: e }
    };
    let enc_err = |e: gif::EncodingError| match e {
        gif::EncodingError::Io(e) => ViewError::Io { path: tmp.display().to_string(), source: e },
        other => ViewError::Input(format!("GIF encoding failed: {other}")),
    };
    let file = std::io::BufWriter::new(std::fs::File::create(&tmp).map_err(io(&tmp))?);
    let mut enc = gif::Encoder::new(file, w as u16, h as u16, &flat).map_err(enc_err)?;
    enc.set_repeat(gif::Repeat::Infinite).map_err(enc_err)?;

    let mut raster = Raster::new(w, h);
    let mut rgb = vec![BG; w * h];
    let mut prev: Option<Vec<u8>> = None;
    let mut cur = vec![0u8; w * h];
    for f in 0..frames {
        let t = (start + f as f64 * opts.speed / opts.fps).min(end);
        let s = sc.sample(t);
        draw_frame(&mut raster, &sc, &s, view, u, (start, end), &trace);
        raster.downsample(&mut rgb);
        for (d, p) in cur.iter_mut().zip(&rgb) {
            *d = q.index(*p);
        }
        let delay =
            ((100.0 * (f + 1) as f64 / opts.fps).round() - (100.0 * f as f64 / opts.fps).round()).max(1.0) as u16;
        let frame = match &prev {
            None => gif::Frame {
                width: w as u16,
                height: h as u16,
                buffer: Cow::Borrowed(&cur),
                delay,
                dispose: gif::DisposalMethod::Keep,
                ..gif::Frame::default()
            },
            Some(p) => delta_frame(p, &cur, w, h, UNCHANGED, delay),
        };
        enc.write_frame(&frame).map_err(enc_err)?;
        match &mut prev {
            Some(p) => p.copy_from_slice(&cur),
            None => prev = Some(cur.clone()),
        }
    }
    drop(enc);
    std::fs::rename(&tmp, path).map_err(io(path))?;
    Ok(frames)
}

/// The rectangle that changed since `prev`, unchanged pixels transparent.
fn delta_frame<'a>(prev: &[u8], cur: &[u8], w: usize, h: usize, unchanged: u8, delay: u16) -> gif::Frame<'a> {
    let (mut x0, mut x1, mut y0, mut y1) = (w, 0, h, 0);
    for y in 0..h {
        for x in 0..w {
            if prev[y * w + x] != cur[y * w + x] {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    if x0 > x1 {
        // nothing changed: one transparent pixel holds the delay
        (x0, x1, y0, y1) = (0, 0, 0, 0);
    }
    let (fw, fh) = (x1 - x0 + 1, y1 - y0 + 1);
    let mut buf = Vec::with_capacity(fw * fh);
    for y in y0..=y1 {
        for x in x0..=x1 {
            let i = y * w + x;
            buf.push(if prev[i] == cur[i] { unchanged } else { cur[i] });
        }
    }
    gif::Frame {
        left: x0 as u16,
        top: y0 as u16,
        width: fw as u16,
        height: fh as u16,
        buffer: Cow::Owned(buf),
        delay,
        dispose: gif::DisposalMethod::Keep,
        transparent: Some(unchanged),
        ..gif::Frame::default()
    }
}
