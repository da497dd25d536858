//! `aeroarm animate DIR --gif OUT.gif` of a 3-D run: the 3-D scene of view.html
//! ([`aeroarm_plot::scene3d`]) projected through an orbit camera that swings slowly about the
//! page's default view (azimuth ± [`SWING`] over the GIF, one sine period, so the loop is
//! seamless and the depth reads), drawn by the planar GIFs' rasterizer ([`aeroarm_plot::raster`])
//! under the same time bar, quantized to one global palette, each frame storing only what changed.
//!
//! Memory is bounded as for planar runs: the whole run is read thinned to
//! [`aeroarm_io::MAX_MEMORY_ROWS`] rows (the traces), and a `--start`/`--end` window's rows
//! thinned among themselves (the frames).

use crate::animate::{check_target, encode_gif, gif_layout, palette_with, rgb, time_bar, GifOptions};
use crate::view::ViewError;
use crate::view3d::{load_run_3d, view_error, view_required, VIEW_COLUMNS_3D};
use aeroarm_plot::data3d::{read_info, Run3};
use aeroarm_plot::raster::Canvas;
use aeroarm_plot::scene::color;
use aeroarm_plot::scene3d::{color3, sample, Orbit, Scene3, Trace3, PIXELS};
use std::path::Path;

/// Half the camera's swing in azimuth over a GIF \[rad\] (20 degrees).
pub const SWING: f64 = 0.35;

/// What a 3-D GIF is drawn from (as [`crate::animate::Animation`]).
pub struct Animation3 {
    /// The whole run, thinned.
    pub whole: Run3,
    /// The window's rows, for the frames.
    pub window: Option<Run3>,
}

fn span(run: &Run3) -> (f64, f64) {
    let t = run.get("t").expect("required");
    (t[0], t[t.len() - 1])
}

/// Read the 3-D run in `dir` for a GIF with `opts`, streamed.
pub fn load_3d(dir: &Path, opts: &GifOptions) -> Result<Animation3, ViewError> {
    let whole = load_run_3d(dir, aeroarm_io::MAX_MEMORY_ROWS)?;
    if opts.start.is_none() && opts.end.is_none() {
        return Ok(Animation3 { whole, window: None });
    }
    let (t0, t1) = span(&whole);
    let (start, end, _) = opts.validate(t0, t1).map_err(ViewError::Input)?;
    let csv = dir.join("trajectory.csv");
    let (rows, _) =
        aeroarm_io::Trajectory::read_window_named(&csv, &VIEW_COLUMNS_3D, aeroarm_io::MAX_MEMORY_ROWS, (start, end))
            .map_err(|e| ViewError::Input(e.to_string()))?;
    if rows.len() < 2 {
        return Ok(Animation3 { whole, window: None });
    }
    let info = read_info(dir).map_err(view_error)?;
    let window = Run3::new(info, rows, &view_required(), &csv.display().to_string()).map_err(view_error)?;
    Ok(Animation3 { whole, window: Some(window) })
}

/// The camera of frame `f` of `frames`: the page's default view of the scene over `w` x `h` px,
/// its azimuth swung by `SWING sin(2 pi f / frames)`.
pub fn gif_orbit(sc: &Scene3, w: f64, h: f64, f: usize, frames: usize) -> Orbit {
    let mut cam = sc.default_view(w, h);
    cam.azimuth += SWING * (2.0 * std::f64::consts::PI * f as f64 / frames.max(1) as f64).sin();
    cam
}

/// The 3-D scene's colours beyond the planar palette's.
const EXTRA: [[u8; 3]; 5] =
    [rgb(color3::AXIS_X), rgb(color3::AXIS_Y), rgb(color3::AXIS_Z), rgb(color3::SHADOW), rgb(color3::SETPOINT)];

/// Draw frame `f` (instant `t`) into `cv`.
#[allow(clippy::too_many_arguments)]
fn draw_frame_3d(
    cv: &mut Canvas,
    rows: &Run3,
    path: &Run3,
    sc: &Scene3,
    cam: &Orbit,
    scene_h: f64,
    t: f64,
    window: (f64, f64),
) {
    let (_, ch) = sample(rows, t);
    let pt = path.get("t").expect("required");
    let now = pt.partition_point(|&ti| ti <= t).saturating_sub(1);
    let get = |n: &str| path.get(n);
    let trace = Trace3 { get: &get, now };
    cv.clear(color::BG);
    cv.draw(&sc.display_list(&ch, Some(&trace), cam), &PIXELS);
    let contact: Vec<f64> = rows.in_contact().iter().map(|&c| f64::from(u8::from(c))).collect();
    time_bar(cv, Some((&contact, rows.get("t").expect("required"))), scene_h, t, window);
}

/// Render the 3-D run to `path`; returns the number of frames written.
pub fn write_gif_3d(anim: &Animation3, opts: &GifOptions, path: &Path, force: bool) -> Result<usize, ViewError> {
    check_target(path, force)?;
    let run = &anim.whole;
    let rows = anim.window.as_ref().unwrap_or(run);
    let (t0, t1) = span(run);
    let (start, end, frames) = opts.validate(t0, t1).map_err(ViewError::Input)?;
    let sc = Scene3::of_run(run);
    let (u, scene_h) = gif_layout(opts.width, opts.height);
    let mut canvas = Canvas::new(opts.width, opts.height, u).map_err(|e| ViewError::Input(e.to_string()))?;
    encode_gif(path, opts, &mut canvas, &palette_with(&EXTRA), frames, |cv, f| {
        let t = (start + f as f64 * opts.speed / opts.fps).min(end);
        let cam = gif_orbit(&sc, opts.width as f64, scene_h, f, frames);
        draw_frame_3d(cv, rows, run, &sc, &cam, scene_h, t, (start, end));
    })?;
    Ok(frames)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view3d::tests::fixture_dir;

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
        let anim = load_3d(d.path(), &opts).unwrap();
        let gif = d.path().join("a.gif");
        let n = write_gif_3d(&anim, &opts, &gif, false).unwrap();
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
        let anim = load_3d(d.path(), &opts).unwrap();
        let w = anim.window.as_ref().expect("a window");
        let t = w.get("t").unwrap();
        assert_eq!(t.len(), 31, "every row of [4, 5.5] s at 20 Hz");
        assert!(t.iter().all(|x| (4.0..=5.5).contains(x)));
        assert_eq!(anim.whole.rows(), 161);
        let gif = d.path().join("w.gif");
        assert_eq!(write_gif_3d(&anim, &opts, &gif, false).unwrap(), 16);
        assert!(crate::animate::is_our_gif(&gif));
        let bad = GifOptions { start: Some(9.0), ..opts.clone() };
        let e = load_3d(d.path(), &bad).err().expect("refused").to_string();
        assert!(e.contains("--start 9"), "{e}");
        // an existing file that is not ours is kept
        let other = d.path().join("other.gif");
        std::fs::write(&other, b"not a gif").unwrap();
        let e = write_gif_3d(&anim, &opts, &other, false).unwrap_err().to_string();
        assert!(e.contains("not a GIF written by aeroarm"), "{e}");
    }
}
