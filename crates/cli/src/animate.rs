//! `aeroarm animate DIR --gif OUT.gif`: the viewer's scene as an animated GIF, for slides and
//! papers.
//!
//! The scene is `view.html`'s: the display list of [`aeroarm_plot::scene`] (built by
//! [`crate::view::scene_of`] from the run), drawn by [`aeroarm_plot::raster`] (tiny-skia, text
//! from the embedded DejaVu Sans), under a time bar with the contact intervals marked and the
//! time. Frames are quantized to one global palette (the scene's colours and their blends); each
//! frame stores only the rectangle that changed.
//!
//! The run is read streamed and thinned ([`load`]): the whole run to at most
//! [`aeroarm_io::MAX_MEMORY_ROWS`] rows (its path, framing and time span) and, for a `--start`/
//! `--end` window, the window's rows thinned among themselves (the frames), so memory stays flat
//! whatever the run's length and a short window of a long run keeps its full time resolution.

use crate::view::{load_run_rows, run_data, scene_of, RunData, ViewError, VIEW_COLUMNS};
use aeroarm_io::Col;
use aeroarm_plot::raster::Canvas;
use aeroarm_plot::scene::{color, Camera, Rgba as Rgba4, Scene, State, Trace};
use std::borrow::Cow;
use std::path::Path;

/// GIF options (validated by [`GifOptions::validate`]).
#[derive(Clone, Debug)]
pub struct GifOptions {
    /// Frames per second of the GIF.
    pub fps: f64,
    /// Simulated seconds per second of GIF (the duration scale).
    pub speed: f64,
    /// Width \[px\].
    pub width: u32,
    /// Height \[px\].
    pub height: u32,
    /// First simulated instant \[s\] (default: the first row).
    pub start: Option<f64>,
    /// Last simulated instant \[s\] (default: the last row).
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
// Palette

pub(crate) type Rgb = [u8; 3];

pub(crate) const fn rgb(c: Rgba4) -> Rgb {
    [c[0], c[1], c[2]]
}

/// The time bar's colours.
const BAR: Rgb = [0xd1, 0xd5, 0xdb];
const CONTACT_BAR: Rgb = [0xfc, 0xa5, 0xa5];

const BASE: &[Rgb] = &[
    rgb(color::BG),
    rgb(color::GRID),
    rgb(color::GRID_TEXT),
    rgb(color::DUCT),
    rgb(color::DUCT_FILL),
    rgb(color::FAN),
    rgb(color::HUB),
    rgb(color::VANE),
    rgb(color::ARM),
    rgb(color::ARM_ROD),
    rgb(color::EFFECTOR),
    rgb(color::WALL),
    rgb(color::WALL_FILL),
    rgb(color::GROUND),
    rgb(color::GROUND_FILL),
    rgb(color::TRACE),
    rgb(color::GHOST),
    rgb(color::SETPOINT),
    rgb(color::THRUST),
    rgb(color::CONTACT),
    rgb(color::TEXT),
    rgb(color::WHITE),
    BAR,
    CONTACT_BAR,
];

fn mix(a: Rgb, b: Rgb, u: f64) -> Rgb {
    let m = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * u).round() as u8;
    [m(a[0], b[0]), m(a[1], b[1]), m(a[2], b[2])]
}

/// One global palette: the scene's colours, their blends with the backgrounds (the anti-aliased
/// edges) and a grey ramp; index 255 is reserved for "unchanged" (transparent).
fn palette() -> Vec<Rgb> {
    palette_with(&[])
}

/// [`palette`] with the colours `more` among the scene's own (the 3-D scene's axes, ...).
pub(crate) fn palette_with(more: &[Rgb]) -> Vec<Rgb> {
    let base: Vec<Rgb> = BASE.iter().chain(more).copied().collect();
    let mut p: Vec<Rgb> = base.clone();
    let mut extra = Vec::new();
    for &c in &base {
        for bg in [rgb(color::BG), rgb(color::WALL_FILL), rgb(color::DUCT_FILL)] {
            for u in [0.25, 0.5, 0.75] {
                extra.push(mix(bg, c, u));
            }
        }
    }
    for i in 0..8 {
        let v = (i * 36) as u8;
        extra.push([v, v, v]);
    }
    extra.sort();
    extra.dedup();
    // the scene's own colours always; blends as long as they fit
    for c in extra {
        if p.len() == 255 {
            break;
        }
        if !p.contains(&c) {
            p.push(c);
        }
    }
    p
}

/// Nearest palette entry of every colour with 5 bits per channel.
pub(crate) struct Quantizer {
    lut: Vec<u8>,
}

impl Quantizer {
    pub(crate) fn new(pal: &[Rgb]) -> Self {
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
    pub(crate) fn index(&self, c: &[u8]) -> u8 {
        self.lut[((c[0] as usize >> 3) << 10) | ((c[1] as usize >> 3) << 5) | (c[2] as usize >> 3)]
    }
}

// -------------------------------------------------------------------------------------------------
// Reading the run

/// What a GIF is drawn from: the whole run thinned, and the rows of the `--start`/`--end` window
/// when one is asked (`None`: the frames sample the whole run's rows).
pub struct Animation {
    /// The whole run, at most [`aeroarm_io::MAX_MEMORY_ROWS`] rows plus the last.
    pub whole: RunData,
    /// The window's rows (at most as many), for the frames.
    pub window: Option<RunData>,
}

/// Read the run in `dir` for a GIF with `opts`, streamed: memory is bounded by
/// [`aeroarm_io::MAX_MEMORY_ROWS`], not by the file. The options are checked against the run's
/// time span before the window is read.
pub fn load(dir: &Path, opts: &GifOptions) -> Result<Animation, ViewError> {
    let whole = load_run_rows(dir, Some(aeroarm_io::MAX_MEMORY_ROWS))?;
    if opts.start.is_none() && opts.end.is_none() {
        return Ok(Animation { whole, window: None });
    }
    let (t0, t1) = time_span(&whole);
    let (start, end, _) = opts.validate(t0, t1).map_err(ViewError::Input)?;
    let (summary_path, csv_path) = (dir.join("summary.json"), dir.join("trajectory.csv"));
    let (rows, _) =
        aeroarm_io::Trajectory::read_window(&csv_path, VIEW_COLUMNS, aeroarm_io::MAX_MEMORY_ROWS, (start, end))
            .map_err(|e| ViewError::Input(e.to_string()))?;
    // a window between two rows: the whole run's rows interpolate it
    if rows.len() < 2 {
        return Ok(Animation { whole, window: None });
    }
    let window = run_data(whole.summary.clone(), rows, &summary_path, &csv_path)?;
    Ok(Animation { whole, window: Some(window) })
}

fn time_span(run: &RunData) -> (f64, f64) {
    let ts = run.column(Col::Time).expect("load_run checks t");
    (ts[0], ts[ts.len() - 1])
}

// -------------------------------------------------------------------------------------------------
// Sampling the run

/// The state at `t`, linearly interpolated between the rows around it (contact: the nearer
/// row), and the row at or before `t`.
pub fn sample(run: &RunData, t: f64) -> (usize, State) {
    let ts = run.column(Col::Time).expect("load_run checks t");
    let n = ts.len();
    let i = match ts.partition_point(|&ti| ti <= t) {
        0 => 0,
        p => (p - 1).min(n - 1),
    };
    let j = (i + 1).min(n - 1);
    let u = if j > i && ts[j] > ts[i] { ((t - ts[i]) / (ts[j] - ts[i])).clamp(0.0, 1.0) } else { 0.0 };
    let state = State::from_row(|name| {
        let c = run.column(Col::from_name(name)?)?;
        Some(if name == "contact" { c[if u < 0.5 { i } else { j }] } else { c[i] + (c[j] - c[i]) * u })
    });
    (i, state)
}

/// Draw the frame at `t` into `cv`: grid, the scene's display list, the time bar and the time.
/// The state is sampled from `run`'s rows, the trace drawn along `path`'s (the whole run);
/// `window` is the GIF's time span (the time bar), `cam` the camera of the top `scene_h` px.
#[allow(clippy::too_many_arguments)]
fn draw_frame(
    cv: &mut Canvas,
    run: &RunData,
    path: &RunData,
    sc: &Scene,
    cam: &Camera,
    scene_h: f64,
    t: f64,
    window: (f64, f64),
) {
    let (_, s) = sample(run, t);
    let pt = path.column(Col::Time).expect("checked");
    let now = pt.partition_point(|&ti| ti <= t).saturating_sub(1);
    let trace = Trace { x: path.column(Col::X).expect("checked"), y: path.column(Col::Y).expect("checked"), now };
    cv.clear(color::BG);
    cv.grid(cam, scene_h);
    cv.draw(&sc.display_list(&s, Some(trace)), cam);
    time_bar(cv, run.column(Col::Contact).zip(run.column(Col::Time)), scene_h, t, window);
}

/// Below the scene (from `scene_h` px down): the time bar over `window` with the contact
/// intervals of `contact` (the contact flags and the times of the rows) marked, and the time `t`
/// in a box at the top left.
pub(crate) fn time_bar(cv: &mut Canvas, contact: Option<(&[f64], &[f64])>, scene_h: f64, t: f64, window: (f64, f64)) {
    let u = cv.scale;
    let (w, h) = (cv.width() as f64, cv.height() as f64);
    let (t_start, t_end) = window;
    let (bx0, bx1) = (10.0 * u, w - 10.0 * u);
    let by = h - 8.0 * u;
    cv.rect_px(0.0, scene_h, w, h, color::BG);
    cv.rect_px(bx0, by - 2.0 * u, bx1, by + 2.0 * u, rgba(BAR));
    let span = (t_end - t_start).max(1e-12);
    let tx = |t: f64| bx0 + (t.clamp(t_start, t_end) - t_start) / span * (bx1 - bx0);
    if let Some((ct, ts)) = contact {
        let mut on: Option<f64> = None;
        for (k, &c) in ct.iter().enumerate() {
            match (c > 0.5, on) {
                (true, None) => on = Some(ts[k]),
                (false, Some(t0)) => {
                    cv.rect_px(tx(t0), by - 3.0 * u, tx(ts[k]), by + 3.0 * u, rgba(CONTACT_BAR));
                    on = None;
                }
                _ => {}
            }
        }
        if let Some(t0) = on {
            cv.rect_px(tx(t0), by - 3.0 * u, bx1, by + 3.0 * u, rgba(CONTACT_BAR));
        }
    }
    let now = tx(t);
    cv.rect_px(bx0, by - 1.0 * u, now.max(bx0), by + 1.0 * u, color::TRACE);
    cv.disc_px([now, by], 4.0 * u, color::TRACE);
    let label = format!("t = {t:.2} s");
    let size = 14.0 * u;
    let tw = cv.text_width(&label, size);
    cv.rect_px(8.0 * u, 8.0 * u, 16.0 * u + tw, 8.0 * u + size * 1.4, color::WHITE);
    cv.text(&label, 12.0 * u, 8.0 * u + size * 1.05, size, color::TEXT);
}

const fn rgba(c: Rgb) -> Rgba4 {
    [c[0], c[1], c[2], 255]
}

/// The GIF's camera: the run's framing to scale over the top `scene_h` px.
pub fn gif_camera(sc: &Scene, w: f64, scene_h: f64) -> Camera {
    Camera::fit(&sc.bounds, w, scene_h)
}

/// Line-width scale of a `w` x `h` GIF (1 at 640 x 360) and the height of its scene \[px\].
pub fn gif_layout(w: u32, h: u32) -> (f64, f64) {
    let u = (w as f64 / 640.0).min(h as f64 / 360.0).clamp(0.5, 4.0);
    (u, h as f64 - 18.0 * u)
}

// -------------------------------------------------------------------------------------------------
// The GIF

/// Render the run to `path`; returns the number of frames written.
pub fn write_gif(anim: &Animation, opts: &GifOptions, path: &Path, force: bool) -> Result<usize, ViewError> {
    check_target(path, force)?;
    let run = &anim.whole;
    let rows = anim.window.as_ref().unwrap_or(run);
    let (t0, t1) = time_span(run);
    let (start, end, frames) = opts.validate(t0, t1).map_err(ViewError::Input)?;
    let w = opts.width as usize;
    let sc = scene_of(run);
    let (u, scene_h) = gif_layout(opts.width, opts.height);
    let cam = gif_camera(&sc, w as f64, scene_h);
    let mut canvas = Canvas::new(opts.width, opts.height, u).map_err(|e| ViewError::Input(e.to_string()))?;

    encode_gif(path, opts, &mut canvas, &palette(), frames, |cv, f| {
        let t = (start + f as f64 * opts.speed / opts.fps).min(end);
        draw_frame(cv, rows, run, &sc, &cam, scene_h, t, (start, end));
    })?;
    Ok(frames)
}

/// Write the `frames` frames of a GIF to `path` (under its `.partial` name, then renamed):
/// frame `f` is drawn by `draw(canvas, f)`, then quantized to `pal` (index 255: unchanged since
/// the previous frame); the frames are `1 / fps` apart.
pub(crate) fn encode_gif(
    path: &Path,
    opts: &GifOptions,
    canvas: &mut Canvas,
    pal: &[Rgb],
    frames: usize,
    mut draw: impl FnMut(&mut Canvas, usize),
) -> Result<(), ViewError> {
    let (w, h) = (opts.width as usize, opts.height as usize);
    let q = Quantizer::new(pal);
    let mut flat: Vec<u8> = pal.iter().flatten().copied().collect();
    flat.resize(256 * 3, 0);
    const UNCHANGED: u8 = 255;

    let tmp = partial_of(path);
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
    enc.write_raw_extension(gif::Extension::Comment.into(), &[GIF_MARKER]).map_err(enc_err)?;

    let mut prev: Option<Vec<u8>> = None;
    let mut cur = vec![0u8; w * h];
    for f in 0..frames {
        draw(canvas, f);
        for (d, p) in cur.iter_mut().zip(canvas.pixmap.data().chunks_exact(4)) {
            *d = q.index(p);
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
    std::fs::rename(&tmp, path).map_err(io(path))
}

/// `aeroarm animate DIR --gif PATH`: the GIF of the run in `dir` (a 3-D run's through
/// [`crate::animate3d`]); returns the number of frames.
pub fn animate(dir: &Path, opts: &GifOptions, path: &Path, force: bool) -> Result<usize, ViewError> {
    if aeroarm_plot::data3d::is_3d_run(dir) {
        let anim = crate::animate3d::load_3d(dir, opts)?;
        return crate::animate3d::write_gif_3d(&anim, opts, path, force);
    }
    write_gif(&load(dir, opts)?, opts, path, force)
}

/// The comment block every GIF aeroarm writes carries: what makes an existing GIF "aeroarm's".
pub const GIF_MARKER: &[u8] = b"written by aeroarm animate";

/// Whether the file at `path` is a GIF that aeroarm wrote: a GIF header, and [`GIF_MARKER`] in
/// the comment block that follows the palette (within its first 4 KiB).
pub fn is_our_gif(path: &Path) -> bool {
    use std::io::Read;
    let mut head = Vec::new();
    let Ok(f) = std::fs::File::open(path) else { return false };
    if f.take(4096).read_to_end(&mut head).is_err() {
        return false;
    }
    (head.starts_with(b"GIF89a") || head.starts_with(b"GIF87a"))
        && head.windows(GIF_MARKER.len()).any(|w| w == GIF_MARKER)
}

/// Refuse to replace an existing file that is not a GIF aeroarm wrote, unless `force`.
pub(crate) fn check_target(path: &Path, force: bool) -> Result<(), ViewError> {
    if path.is_dir() {
        return Err(ViewError::Input(format!("--gif {}: is a directory", path.display())));
    }
    // the GIF is written as NAME.partial first: that one must be ours (or absent) too
    for p in [path.to_path_buf(), partial_of(path)] {
        if !force && p.exists() && !is_our_gif(&p) {
            return Err(ViewError::Input(format!(
                "--gif {}: {} exists and is not a GIF written by aeroarm; choose another name or pass --force to replace it",
                path.display(),
                p.display()
            )));
        }
    }
    Ok(())
}

/// Where the GIF is written before it is renamed to `path`: `path` with `.partial` appended.
pub(crate) fn partial_of(path: &Path) -> std::path::PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    path.with_file_name(name)
}

/// The rectangle that changed since `prev`, unchanged pixels transparent.
pub(crate) fn delta_frame<'a>(
    prev: &[u8],
    cur: &[u8],
    w: usize,
    h: usize,
    unchanged: u8,
    delay: u16,
) -> gif::Frame<'a> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use aeroarm_core::{kinematics, Coords};
    use serde_json::json;

    /// A two-row run pushing on the wall, in contact.
    fn pushing() -> RunData {
        let header: Vec<String> =
            ["t", "x", "y", "theta", "d_m", "d_e", "x_ref", "y_ref", "T", "F", "f_c", "x_e", "y_e", "contact"]
                .iter()
                .map(|s| s.to_string())
                .collect();
        let row = [0.85, 1.0, 0.04, 0.01, 0.1, 0.8, 1.0, 16.0, 0.3, 0.6, f64::NAN, f64::NAN, 1.0];
        let mut columns = vec![vec![0.0, 1.0]];
        for v in row {
            columns.push(vec![v, v]);
        }
        let summary = json!({
            "status": "ok",
            "geometry": {"r": 0.15, "h": 0.0, "c": 0.2, "wall_x": 1.1},
            "actuators": {"T": [0.0, 30.0], "F": [-3.0, 3.0], "f_m": [-7.0, 7.0], "f_e": [-7.0, 7.0]},
        });
        let summary = aeroarm_io::Summary::parse(&summary.to_string(), "test").expect("summary");
        RunData { summary, trajectory: aeroarm_io::Trajectory::from_columns(header, columns) }
    }

    #[test]
    fn a_long_run_is_read_thinned_and_a_window_keeps_its_rows() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let summary = json!({
            "status": "ok",
            "geometry": {"r": 0.15, "h": 0.0, "c": 0.2, "wall_x": 1.1},
            "actuators": {"T": [0.0, 30.0], "F": [-3.0, 3.0], "f_m": [-7.0, 7.0], "f_e": [-7.0, 7.0]},
        });
        std::fs::write(d.join("summary.json"), summary.to_string()).unwrap();
        // 500 s at 100 Hz: 2.5 times the rows kept in memory
        let rows = 50_001;
        let mut csv = String::from("t,x,y,theta,d_m,d_e,x_ref,y_ref,T,F,f_c,contact,unused\n");
        for i in 0..rows {
            let t = i as f64 * 0.01;
            csv.push_str(&format!("{t},{},1,0.05,0.01,0.1,0.8,1,16,0.2,0,0,7\n", 0.8 + 0.01 * (t / 3.0).sin()));
        }
        std::fs::write(d.join("trajectory.csv"), csv).unwrap();
        let opts = GifOptions { fps: 5.0, speed: 2.0, width: 128, height: 96, start: None, end: None };
        let a = load(d, &opts).unwrap();
        assert!(a.whole.rows() <= aeroarm_io::MAX_MEMORY_ROWS + 1 && a.window.is_none(), "{}", a.whole.rows());
        assert_eq!(a.whole.trajectory.source_rows(), rows);
        assert!(a.whole.trajectory.get_named("unused").is_none(), "only the viewer's columns");
        // a 10 s window: every one of its rows, though the whole run is thinned
        let w = GifOptions { start: Some(100.0), end: Some(110.0), ..opts.clone() };
        let a = load(d, &w).unwrap();
        let ts = a.window.as_ref().unwrap().column(Col::Time).unwrap();
        assert_eq!(ts.len(), 1001);
        assert!(ts.iter().all(|t| (100.0..=110.0).contains(t)));
        let gif = d.join("w.gif");
        assert_eq!(write_gif(&a, &w, &gif, false).unwrap(), 26);
        // a window outside the run is refused before it is read
        let bad = GifOptions { start: Some(600.0), ..opts };
        let e = load(d, &bad).err().expect("refused").to_string();
        assert!(e.contains("--start 600"), "{e}");
    }

    #[test]
    fn a_gif_frame_shows_the_effector_and_the_wall_where_the_scene_puts_them() {
        let run = pushing();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.gif");
        let opts = GifOptions { fps: 1.0, speed: 1.0, width: 640, height: 360, start: None, end: None };
        let anim = Animation { whole: pushing(), window: None };
        assert_eq!(write_gif(&anim, &opts, &path, false).unwrap(), 2);
        let mut d = gif::DecodeOptions::new();
        d.set_color_output(gif::ColorOutput::RGBA);
        let mut dec = d.read_info(std::fs::File::open(&path).unwrap()).unwrap();
        let f = dec.read_next_frame().unwrap().unwrap();
        assert_eq!((f.width, f.height), (640, 360), "the first frame is whole");
        let px = f.buffer.to_vec();
        if let Ok(out) = std::env::var("AEROARM_DUMP_FRAME") {
            let file = std::io::BufWriter::new(std::fs::File::create(out).unwrap());
            let mut e = png::Encoder::new(file, 640, 360);
            e.set_color(png::ColorType::Rgba);
            e.write_header().unwrap().write_image_data(&px).unwrap();
        }
        let at = |p: [f64; 2]| {
            let i = (p[1].round() as usize * 640 + p[0].round() as usize) * 4;
            [px[i], px[i + 1], px[i + 2]]
        };
        let sc = scene_of(&run);
        let (_, scene_h) = gif_layout(640, 360);
        let cam = gif_camera(&sc, 640.0, scene_h);
        let (_, s) = sample(&run, 0.0);
        let pe = kinematics::p_e(&Coords::new(s.x, s.y, s.theta, s.d_m, s.d_e), 0.15, 0.0);
        let near = |a: [u8; 3], b: Rgba4, tol: i32| (0..3).all(|k| (a[k] as i32 - b[k] as i32).abs() <= tol);
        // just behind the pad's face at O_e: the contact red; the wall 5 cm in: its fill
        let pad = at(cam.px([pe.x - 0.006 * s.theta.cos(), pe.y - 0.006 * s.theta.sin()]));
        assert!(near(pad, color::CONTACT, 16), "pad pixel {pad:?}");
        let wall = at(cam.px([1.15, s.y - 0.25]));
        assert!(near(wall, color::WALL_FILL, 40) && !near(wall, color::BG, 6), "wall pixel {wall:?}");
        // the wall's edge column is the wall colour, the background left of it
        let edge = cam.px([1.1, s.y - 0.25]);
        assert!(near(at(edge), color::WALL, 40), "edge pixel {:?}", at(edge));
        assert!(
            near(at([edge[0] - 7.0, edge[1]]), color::BG, 8),
            "left of the wall {:?}",
            at([edge[0] - 7.0, edge[1]])
        );
    }
}
