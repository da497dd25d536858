//! `aeroarm animate DIR --gif OUT.gif`: the viewer's scene as an animated GIF, for slides and
//! papers, of a run of either plant family (one code path, [`Animated`]: what a family's GIF
//! reads and how it draws a frame's scene).
//!
//! The scene is `view.html`'s: for a planar run the display list of [`aeroarm_plot::scene`]
//! (built by [`crate::view::scene_of`] from the run); for a 3-D run the display list of
//! [`aeroarm_plot::scene3d`] projected through an orbit camera that swings slowly about the
//! page's default view (azimuth ± [`SWING`] over the GIF, one sine period, so the loop is
//! seamless and the depth reads). Both are drawn by [`aeroarm_plot::raster`] (tiny-skia, text
//! from the embedded DejaVu Sans), under a time bar with the contact intervals marked and the
//! time. Frames are quantized to one global palette (the scene's colours and their blends); each
//! frame stores only the rectangle that changed.
//!
//! The run is read streamed and thinned ([`load`]): the whole run to at most
//! [`aeroarm_io::MAX_MEMORY_ROWS`] rows (its path, framing and time span) and, for a `--start`/
//! `--end` window, the window's rows thinned among themselves (the frames), so memory stays flat
//! whatever the run's length and a short window of a long run keeps its full time resolution.

use crate::view::{
    load_run_3d, load_run_rows, run_data, scene_of, view_error, view_required, RunData, RunMrView, ViewError,
    VIEW_COLUMNS,
};
use aeroarm_io::Col;
use aeroarm_plot::data3d::{read_info, Run3, VIEW_COLUMNS_3D};
use aeroarm_plot::orbit::Orbit;
use aeroarm_plot::raster::Canvas;
use aeroarm_plot::scene::{color, Camera, Rgba as Rgba4, Scene, State, Trace};
use aeroarm_plot::scene3d::{color3, Scene3, Trace3, PIXELS};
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

type Rgb = [u8; 3];

const fn rgb(c: Rgba4) -> Rgb {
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

/// One global palette: the scene's colours (with `more`, the 3-D scene's axes, ...), their blends
/// with the backgrounds (the anti-aliased edges) and a grey ramp; index 255 is reserved for
/// "unchanged" (transparent).
fn palette(more: &[Rgb]) -> Vec<Rgb> {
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
    fn index(&self, c: &[u8]) -> u8 {
        self.lut[((c[0] as usize >> 3) << 10) | ((c[1] as usize >> 3) << 5) | (c[2] as usize >> 3)]
    }
}

// -------------------------------------------------------------------------------------------------
// Reading the run

/// What a GIF is drawn from: the whole run thinned, and the rows of the `--start`/`--end` window
/// when one is asked (`None`: the frames sample the whole run's rows).
pub struct Animation<R = RunData> {
    /// The whole run, at most [`aeroarm_io::MAX_MEMORY_ROWS`] rows plus the last.
    pub whole: R,
    /// The window's rows (at most as many), for the frames.
    pub window: Option<R>,
}

/// A finished run of one plant family as its GIF sees it: how it is read (the whole run and a
/// window's rows, both thinned to [`aeroarm_io::MAX_MEMORY_ROWS`]) and how a frame's scene is
/// drawn; the rest (options, time bar, palette, encoding) is one code path.
pub trait Animated: Sized {
    /// What every frame is drawn from, built once per GIF.
    type Scene;
    /// The colours of the family's scene beyond the planar palette's.
    const EXTRA_COLORS: &'static [Rgb];
    /// The run's times \[s\].
    fn times(&self) -> &[f64];
    /// The contact flag of every row (1: in contact), for the time bar.
    fn contact(&self) -> Option<Cow<'_, [f64]>>;
    /// The whole run in `dir`, streamed and thinned.
    fn load_whole(dir: &Path) -> Result<Self, ViewError>;
    /// The rows of `window` of the run in `dir` thinned among themselves (`whole`: the run read
    /// already); `None` when fewer than two rows lie in it (the whole run's rows interpolate it).
    fn load_window(whole: &Self, dir: &Path, window: (f64, f64)) -> Result<Option<Self>, ViewError>;
    /// The scene of the run, for frames `w` px wide over the top `scene_h` px.
    fn scene(&self, w: f64, scene_h: f64) -> Self::Scene;
    /// Clear `cv` and draw frame `f` of `frames` (instant `t`): the state sampled from `rows`, the
    /// trace along `path` (the whole run).
    #[allow(clippy::too_many_arguments)]
    fn draw_scene(cv: &mut Canvas, rows: &Self, path: &Self, sc: &Self::Scene, f: usize, frames: usize, t: f64);
}

/// Read the run in `dir` for a GIF with `opts`, streamed: memory is bounded by
/// [`aeroarm_io::MAX_MEMORY_ROWS`], not by the file. The options are checked against the run's
/// time span before the window is read.
pub fn load<R: Animated>(dir: &Path, opts: &GifOptions) -> Result<Animation<R>, ViewError> {
    let whole = R::load_whole(dir)?;
    if opts.start.is_none() && opts.end.is_none() {
        return Ok(Animation { whole, window: None });
    }
    let (t0, t1) = time_span(&whole);
    let (start, end, _) = opts.validate(t0, t1).map_err(ViewError::Input)?;
    let window = R::load_window(&whole, dir, (start, end))?;
    Ok(Animation { whole, window })
}

fn time_span<R: Animated>(run: &R) -> (f64, f64) {
    let ts = run.times();
    (ts[0], ts[ts.len() - 1])
}

/// A window's rows as [`aeroarm_io::Trajectory::read_window`] gives them: an error of the file is
/// bad input.
fn window_error(e: aeroarm_io::Error) -> ViewError {
    ViewError::Input(e.to_string())
}

impl Animated for RunData {
    /// The scene, its camera (the run's framing to scale) and the height of the scene area \[px\].
    type Scene = (Scene, Camera, f64);
    const EXTRA_COLORS: &'static [Rgb] = &[];
    fn times(&self) -> &[f64] {
        self.column(Col::Time).expect("load_run checks t")
    }
    fn contact(&self) -> Option<Cow<'_, [f64]>> {
        self.column(Col::Contact).map(Cow::Borrowed)
    }
    fn load_whole(dir: &Path) -> Result<Self, ViewError> {
        load_run_rows(dir, Some(aeroarm_io::MAX_MEMORY_ROWS))
    }
    fn load_window(whole: &Self, dir: &Path, window: (f64, f64)) -> Result<Option<Self>, ViewError> {
        let (summary_path, csv_path) = (dir.join("summary.json"), dir.join("trajectory.csv"));
        let (rows, _) =
            aeroarm_io::Trajectory::read_window(&csv_path, VIEW_COLUMNS, aeroarm_io::MAX_MEMORY_ROWS, window)
                .map_err(window_error)?;
        if rows.len() < 2 {
            return Ok(None);
        }
        run_data(whole.summary.clone(), rows, &summary_path, &csv_path).map(Some)
    }
    fn scene(&self, w: f64, scene_h: f64) -> Self::Scene {
        let sc = scene_of(self);
        let cam = gif_camera(&sc, w, scene_h);
        (sc, cam, scene_h)
    }
    /// Grid and the scene's display list.
    fn draw_scene(
        cv: &mut Canvas,
        rows: &Self,
        path: &Self,
        (sc, cam, scene_h): &Self::Scene,
        _: usize,
        _: usize,
        t: f64,
    ) {
        let (_, s) = sample(rows, t);
        let pt = path.times();
        let now = pt.partition_point(|&ti| ti <= t).saturating_sub(1);
        let trace = Trace { x: path.column(Col::X).expect("checked"), y: path.column(Col::Y).expect("checked"), now };
        cv.clear(color::BG);
        cv.grid(cam, *scene_h);
        cv.draw(&sc.display_list(&s, Some(trace)), cam);
    }
}

/// Half the camera's swing in azimuth over a 3-D run's GIF \[rad\] (20 degrees).
pub const SWING: f64 = 0.35;

/// The camera of frame `f` of `frames` of a 3-D run's GIF: the page's default view of the scene
/// over `w` x `h` px, its azimuth swung by `SWING sin(2 pi f / frames)`.
pub fn gif_orbit(sc: &Scene3, w: f64, h: f64, f: usize, frames: usize) -> Orbit {
    let mut cam = sc.default_view(w, h);
    cam.azimuth += SWING * (2.0 * std::f64::consts::PI * f as f64 / frames.max(1) as f64).sin();
    cam
}

impl Animated for Run3 {
    /// The scene and the size of the frames' scene area \[px\].
    type Scene = (Scene3, f64, f64);
    const EXTRA_COLORS: &'static [Rgb] =
        &[rgb(color3::AXIS_X), rgb(color3::AXIS_Y), rgb(color3::AXIS_Z), rgb(color3::SHADOW), rgb(color3::SETPOINT)];
    fn times(&self) -> &[f64] {
        self.get("t").expect("required")
    }
    fn contact(&self) -> Option<Cow<'_, [f64]>> {
        Some(Cow::Owned(self.in_contact().iter().map(|&c| f64::from(u8::from(c))).collect()))
    }
    fn load_whole(dir: &Path) -> Result<Self, ViewError> {
        load_run_3d(dir, aeroarm_io::MAX_MEMORY_ROWS)
    }
    fn load_window(_: &Self, dir: &Path, window: (f64, f64)) -> Result<Option<Self>, ViewError> {
        let csv = dir.join("trajectory.csv");
        let (rows, _) =
            aeroarm_io::Trajectory::read_window_named(&csv, &VIEW_COLUMNS_3D, aeroarm_io::MAX_MEMORY_ROWS, window)
                .map_err(window_error)?;
        if rows.len() < 2 {
            return Ok(None);
        }
        let info = read_info(dir).map_err(view_error)?;
        Run3::new(info, rows, &view_required(), &csv.display().to_string()).map(Some).map_err(view_error)
    }
    fn scene(&self, w: f64, scene_h: f64) -> Self::Scene {
        (Scene3::of_run(self), w, scene_h)
    }
    /// The scene through [`gif_orbit`]'s camera of the frame.
    fn draw_scene(cv: &mut Canvas, rows: &Self, path: &Self, sc: &Self::Scene, f: usize, frames: usize, t: f64) {
        let (sc, w, scene_h) = sc;
        let cam = gif_orbit(sc, *w, *scene_h, f, frames);
        let (_, ch) = aeroarm_plot::data3d::sample(rows, t);
        let now = path.times().partition_point(|&ti| ti <= t).saturating_sub(1);
        let get = |n: &str| path.get(n);
        let trace = Trace3 { get: &get, now };
        cv.clear(color::BG);
        cv.draw(&sc.display_list(&ch, Some(&trace), &cam), &PIXELS);
    }
}

/// A multirotor run: the 3-D run's GIF (the same camera, scene drawing and time bar) of the
/// scene drawn from its URDF.
impl Animated for RunMrView {
    type Scene = (Scene3, f64, f64);
    const EXTRA_COLORS: &'static [Rgb] = <Run3 as Animated>::EXTRA_COLORS;
    fn times(&self) -> &[f64] {
        Animated::times(&self.run.run)
    }
    fn contact(&self) -> Option<Cow<'_, [f64]>> {
        Animated::contact(&self.run.run)
    }
    fn load_whole(dir: &Path) -> Result<Self, ViewError> {
        RunMrView::load(dir, None, aeroarm_io::MAX_MEMORY_ROWS, false)
    }
    fn load_window(whole: &Self, dir: &Path, window: (f64, f64)) -> Result<Option<Self>, ViewError> {
        let csv = dir.join("trajectory.csv");
        let info = &whole.run.info;
        let (cols, req) = (info.picture_columns(), info.required_columns());
        let names: Vec<&str> = cols.iter().map(String::as_str).collect();
        let (rows, _) = aeroarm_io::Trajectory::read_window_named(&csv, &names, aeroarm_io::MAX_MEMORY_ROWS, window)
            .map_err(window_error)?;
        if rows.len() < 2 {
            return Ok(None);
        }
        let required: Vec<&str> = req.iter().map(String::as_str).collect();
        let run =
            Run3::new(whole.run.run.info.clone(), rows, &required, &csv.display().to_string()).map_err(view_error)?;
        let run = aeroarm_plot::data_mr::RunMr { run, info: info.clone() };
        Ok(Some(RunMrView { run, scene: whole.scene.clone() }))
    }
    fn scene(&self, w: f64, scene_h: f64) -> Self::Scene {
        (self.scene.clone(), w, scene_h)
    }
    fn draw_scene(cv: &mut Canvas, rows: &Self, path: &Self, sc: &Self::Scene, f: usize, frames: usize, t: f64) {
        <Run3 as Animated>::draw_scene(cv, &rows.run.run, &path.run.run, sc, f, frames, t)
    }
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

/// Below the scene (from `scene_h` px down): the time bar over `window` with the contact
/// intervals of `contact` (the contact flags and the times of the rows) marked, and the time `t`
/// in a box at the top left.
fn time_bar(cv: &mut Canvas, contact: Option<(&[f64], &[f64])>, scene_h: f64, t: f64, window: (f64, f64)) {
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
pub fn write_gif<R: Animated>(
    anim: &Animation<R>,
    opts: &GifOptions,
    path: &Path,
    force: bool,
) -> Result<usize, ViewError> {
    check_target(path, force)?;
    let run = &anim.whole;
    let rows = anim.window.as_ref().unwrap_or(run);
    let (t0, t1) = time_span(run);
    let (start, end, frames) = opts.validate(t0, t1).map_err(ViewError::Input)?;
    let (u, scene_h) = gif_layout(opts.width, opts.height);
    let sc = run.scene(opts.width as f64, scene_h);
    let mut canvas = Canvas::new(opts.width, opts.height, u).map_err(|e| ViewError::Input(e.to_string()))?;
    let contact = rows.contact();
    encode_gif(path, opts, &mut canvas, &palette(R::EXTRA_COLORS), frames, |cv, f| {
        let t = (start + f as f64 * opts.speed / opts.fps).min(end);
        R::draw_scene(cv, rows, run, &sc, f, frames, t);
        time_bar(cv, contact.as_deref().map(|c| (c, rows.times())), scene_h, t, (start, end));
    })?;
    Ok(frames)
}

/// Write the `frames` frames of a GIF to `path` (under its `.partial` name, then renamed):
/// frame `f` is drawn by `draw(canvas, f)`, then quantized to `pal` (index 255: unchanged since
/// the previous frame); the frames are `1 / fps` apart.
fn encode_gif(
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

/// `aeroarm animate DIR --gif PATH`: the GIF of the run in `dir`, of either family (a 3-D run's
/// header has `z` and `roll`); returns the number of frames.
pub fn animate(dir: &Path, opts: &GifOptions, path: &Path, force: bool) -> Result<usize, ViewError> {
    if aeroarm_plot::data_mr::is_multirotor_run(dir) {
        return write_gif(&load::<RunMrView>(dir, opts)?, opts, path, force);
    }
    if aeroarm_plot::data3d::is_3d_run(dir) {
        return write_gif(&load::<Run3>(dir, opts)?, opts, path, force);
    }
    write_gif(&load::<RunData>(dir, opts)?, opts, path, force)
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
fn check_target(path: &Path, force: bool) -> Result<(), ViewError> {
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
fn partial_of(path: &Path) -> std::path::PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    path.with_file_name(name)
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

#[cfg(test)]
mod tests {
    use super::*;
    use aeroarm_core::planar::{kinematics, Coords};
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
        let a = load::<RunData>(d, &opts).unwrap();
        assert!(a.whole.rows() <= aeroarm_io::MAX_MEMORY_ROWS + 1 && a.window.is_none(), "{}", a.whole.rows());
        assert_eq!(a.whole.trajectory.source_rows(), rows);
        assert!(a.whole.trajectory.get_named("unused").is_none(), "only the viewer's columns");
        // a 10 s window: every one of its rows, though the whole run is thinned
        let w = GifOptions { start: Some(100.0), end: Some(110.0), ..opts.clone() };
        let a = load::<RunData>(d, &w).unwrap();
        let ts = a.window.as_ref().unwrap().column(Col::Time).unwrap();
        assert_eq!(ts.len(), 1001);
        assert!(ts.iter().all(|t| (100.0..=110.0).contains(t)));
        let gif = d.join("w.gif");
        assert_eq!(write_gif(&a, &w, &gif, false).unwrap(), 26);
        // a window outside the run is refused before it is read
        let bad = GifOptions { start: Some(600.0), ..opts };
        let e = load::<RunData>(d, &bad).err().expect("refused").to_string();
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

    use crate::view::tests::fixture_dir;

    fn decode(path: &Path) -> Vec<Vec<u8>> {
        let mut d = gif::DecodeOptions::new();
        d.set_color_output(gif::ColorOutput::RGBA);
        let mut dec = d.read_info(std::fs::File::open(path).unwrap()).unwrap();
        let (w, h) = (dec.width() as usize, dec.height() as usize);
        let mut canvas = vec![0u8; w * h * 4];
        let mut out = Vec::new();
        while let Some(f) = dec.read_next_frame().unwrap() {
            // compose the frame over the previous (transparent pixels: unchanged)
            for y in 0..f.height as usize {
                for x in 0..f.width as usize {
                    let s = (y * f.width as usize + x) * 4;
                    if f.buffer[s + 3] == 0 {
                        continue;
                    }
                    let d = ((y + f.top as usize) * w + x + f.left as usize) * 4;
                    canvas[d..d + 4].copy_from_slice(&f.buffer[s..s + 4]);
                }
            }
            out.push(canvas.clone());
        }
        out
    }

    #[test]
    fn a_3d_gif_shows_the_effector_where_the_camera_puts_it_and_the_camera_swings() {
        let d = fixture_dir();
        let opts = GifOptions { fps: 4.0, speed: 2.0, width: 640, height: 360, start: None, end: None };
        let anim = load::<Run3>(d.path(), &opts).unwrap();
        let gif = d.path().join("a.gif");
        let n = write_gif(&anim, &opts, &gif, false).unwrap();
        assert_eq!(n, 17, "8 s at 0.5 s per frame");
        let frames = decode(&gif);
        assert_eq!(frames.len(), n);
        if let Ok(out) = std::env::var("AEROARM_DUMP_FRAME") {
            let file = std::io::BufWriter::new(std::fs::File::create(out).unwrap());
            let mut e = png::Encoder::new(file, 640, 360);
            e.set_color(png::ColorType::Rgba);
            e.write_header()
                .unwrap()
                .write_image_data(
                    &frames[std::env::var("AEROARM_DUMP_INDEX").ok().and_then(|v| v.parse().ok()).unwrap_or(5)],
                )
                .unwrap();
        }
        let run = &anim.whole;
        let sc = Scene3::of_run(run);
        let (_, scene_h) = gif_layout(640, 360);
        let contact = run.in_contact();
        let ts = run.get("t").unwrap();
        let mut checked_contact = false;
        let mut visible = 0;
        for (f, px) in frames.iter().enumerate() {
            let t = (f as f64 * opts.speed / opts.fps).min(8.0);
            let i = ts.iter().rposition(|&x| x <= t + 1e-9).unwrap();
            let cam = gif_orbit(&sc, 640.0, scene_h, f, n);
            let oe = [run.get("x_e").unwrap()[i], run.get("y_e").unwrap()[i], run.get("z_e").unwrap()[i]];
            let q = cam.project(oe).unwrap();
            // the arm pointing away from the camera: the duct (0.1 m around p) may hide the effector
            let p =
                cam.project([run.get("x").unwrap()[i], run.get("y").unwrap()[i], run.get("z").unwrap()[i]]).unwrap();
            let beside = (q[0] - p[0]).hypot(q[1] - p[1]) > 1.3 * cam.focal() * 0.1 / p[2] + 8.0;
            if q[2] > p[2] - 0.05 && !beside {
                continue;
            }
            visible += 1;
            let want = if contact[i] { color::CONTACT } else { color::EFFECTOR };
            // the effector dot (6 px): most pixels within 4 px of its centre are its colour
            let mut hits = 0;
            let mut total = 0;
            for dy in -4i32..=4 {
                for dx in -4i32..=4 {
                    if dx * dx + dy * dy > 16 {
                        continue;
                    }
                    let (x, y) = (q[0].round() as i32 + dx, q[1].round() as i32 + dy);
                    let k = (y as usize * 640 + x as usize) * 4;
                    let c = &px[k..k + 3];
                    total += 1;
                    if (0..3).all(|j| (c[j] as i32 - want[j] as i32).abs() <= 24) {
                        hits += 1;
                    }
                }
            }
            assert!(
                hits * 2 > total,
                "frame {f} (t = {t}, row {i}, contact {}): {hits} of {total} effector pixels at {q:?}",
                contact[i]
            );
            checked_contact |= contact[i];
        }
        assert!(visible >= 3 && checked_contact, "{visible} frames with the effector in front checked, one in contact");
        // the camera swings: the ground grid of frame 1 is not frame 0's
        assert_ne!(frames[0], frames[1]);
        let c0 = gif_orbit(&sc, 640.0, scene_h, 0, n);
        let c2 = gif_orbit(&sc, 640.0, scene_h, 2, n);
        assert!((c2.azimuth - c0.azimuth - SWING * (4.0 * std::f64::consts::PI / 17.0).sin()).abs() < 1e-12);
    }

    #[test]
    fn a_window_reads_its_rows_and_bad_options_are_refused() {
        let d = fixture_dir();
        let opts = GifOptions { fps: 10.0, speed: 1.0, width: 160, height: 96, start: Some(4.0), end: Some(5.5) };
        let anim = load::<Run3>(d.path(), &opts).unwrap();
        let w = anim.window.as_ref().expect("a window");
        let t = w.get("t").unwrap();
        assert_eq!(t.len(), 31, "every row of [4, 5.5] s at 20 Hz");
        assert!(t.iter().all(|x| (4.0..=5.5).contains(x)));
        assert_eq!(anim.whole.rows(), 161);
        let gif = d.path().join("w.gif");
        assert_eq!(write_gif(&anim, &opts, &gif, false).unwrap(), 16);
        assert!(is_our_gif(&gif));
        let bad = GifOptions { start: Some(9.0), ..opts.clone() };
        let e = load::<Run3>(d.path(), &bad).err().expect("refused").to_string();
        assert!(e.contains("--start 9"), "{e}");
        // an existing file that is not ours is kept
        let other = d.path().join("other.gif");
        std::fs::write(&other, b"not a gif").unwrap();
        let e = write_gif(&anim, &opts, &other, false).unwrap_err().to_string();
        assert!(e.contains("not a GIF written by aeroarm"), "{e}");
    }
}
