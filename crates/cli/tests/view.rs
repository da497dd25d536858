//! view.html and the GIF end to end: what the page embeds, that it needs nothing from outside,
//! that `aeroarm view` rewrites it identically, and that `aeroarm animate` writes a valid
//! animated GIF; bad input is a clear error with exit code 2 and no half-written file.
//! (The page in a real browser: web/tests/e2e.test.mjs.)

use serde_json::Value;
use std::path::{Path, PathBuf};

mod common;
use common::aeroarm;

const PUSH: &str = "name = \"push\"\nduration = 2.0\n[initial]\nq = [0.0, 1.0, 0.0, 0.0, 0.2]\n\
[contact]\nmodel = \"kelvin-voigt\"\nwall_x = 0.34\n[sim]\noutput_rate = 50.0\n";

/// Run `scenario` into a fresh directory; returns (tempdir guard, out dir).
fn run(scenario: &str) -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let scn = tmp.path().join("s.toml");
    std::fs::write(&scn, scenario).unwrap();
    let out = tmp.path().join("out");
    let o = aeroarm(&["run", scn.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (tmp, out)
}

fn embedded(page: &str) -> Value {
    let open = "<script type=\"application/json\" id=\"aeroarm-run\">";
    let start = page.find(open).expect("the run's data element") + open.len();
    let end = start + page[start..].find("</script>").unwrap();
    serde_json::from_str(&page[start..end]).expect("the embedded data is JSON")
}

fn csv_column(dir: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let j = lines.next().unwrap().split(',').position(|h| h == name).unwrap();
    lines.map(|l| l.split(',').nth(j).unwrap().parse().unwrap()).collect()
}

#[test]
fn run_writes_a_self_contained_view_of_its_trajectory() {
    let (_tmp, out) = run(PUSH);
    let page = std::fs::read_to_string(out.join("view.html")).unwrap();
    // nothing is fetched: no external scripts, styles, images or fonts
    for needle in ["<script src", "<link rel=\"stylesheet\"", "http://", "https://", "@import", "url("] {
        assert!(!page.contains(needle), "view.html contains `{needle}`");
    }
    assert!(page.contains("AeroarmViewer"), "the shared viewer code is embedded");
    let data = embedded(&page);
    let meta = &data["meta"];
    assert_eq!(meta["scenario"], "push");
    assert_eq!(meta["geometry"]["wall_x"], 0.34);
    assert_eq!(meta["geometry"]["r"], 0.15);
    assert_eq!(meta["geometry"]["c"], 0.2);
    assert_eq!(meta["actuators"]["thrust"], serde_json::json!([0.0, 30.0]));
    assert_eq!(meta["stride"], 1);
    // the embedded columns are the CSV's, rounded (1e-6 for lengths and angles, 1e-4 N for forces)
    for (name, tol) in
        [("t", 1e-12), ("x", 5e-7), ("theta", 5e-7), ("d_e", 5e-7), ("x_e", 5e-7), ("f_c", 5e-5), ("T", 5e-5)]
    {
        let csv = csv_column(&out, name);
        let col = data["columns"][name].as_array().unwrap_or_else(|| panic!("column {name}"));
        assert_eq!(col.len(), 101, "{name}: rows at t = 0, 0.02, ..., 2");
        for (a, b) in col.iter().zip(&csv) {
            assert!((a.as_f64().unwrap() - b).abs() <= tol, "{name}: {a} vs {b}");
        }
    }
    // the arm is 0.35 m long at the start and the wall at 0.34 m: pushing from the first row
    assert!(data["columns"]["f_c"][0].as_f64().unwrap() > 0.0);
    assert_eq!(data["columns"]["contact"][0], 1);
}

#[test]
fn summary_names_the_geometry_and_the_actuator_ranges() {
    let (_tmp, out) = run("duration = 0.1\n[plant]\nr = 0.2\nh = 0.05\nc = 0.25\n[actuators]\nflap = [-2.0, 2.5]\n");
    let s: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["geometry"], serde_json::json!({"r": 0.2, "h": 0.05, "c": 0.25, "wall_x": null}));
    assert_eq!(s["actuators"]["F"], serde_json::json!([-2.0, 2.5]));
    assert_eq!(s["actuators"]["f_e"], serde_json::json!([-7.0, 7.0]));
}

#[test]
fn view_rewrites_the_same_page_from_the_run_files() {
    let (_tmp, out) = run(PUSH);
    let first = std::fs::read(out.join("view.html")).unwrap();
    std::fs::remove_file(out.join("view.html")).unwrap();
    let o = aeroarm(&["view", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), out.join("view.html").display().to_string());
    assert_eq!(std::fs::read(out.join("view.html")).unwrap(), first);
    assert!(!out.join("view.html.partial").exists());
}

#[test]
fn view_of_a_directory_without_a_run_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let o = aeroarm(&["view", tmp.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("summary.json") && err.contains("not found"), "{err}");
    assert!(!tmp.path().join("view.html").exists());

    // a damaged trajectory names the line and the column
    let (_t, out) = run(PUSH);
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let damaged = csv.replacen("\n0.02,", "\n0.02x,", 1);
    std::fs::write(out.join("trajectory.csv"), damaged).unwrap();
    std::fs::remove_file(out.join("view.html")).unwrap();
    let o = aeroarm(&["view", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("line 3") && err.contains("`t`") && err.contains("0.02x"), "{err}");
    assert!(!err.contains("panicked"));
    assert!(!out.join("view.html").exists());

    // a summary from before the geometry was recorded
    let (_t2, out) = run(PUSH);
    std::fs::write(out.join("summary.json"), "{\"status\": \"ok\"}").unwrap();
    let o = aeroarm(&["view", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("geometry"));
}

/// Decode a GIF: (width, height, frames, delays in cs, composited RGBA of the first and last frame).
#[allow(clippy::type_complexity)]
fn decode(path: &Path) -> (u16, u16, usize, Vec<u16>, Vec<u8>, Vec<u8>) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let (w, h) = (dec.width(), dec.height());
    let mut canvas = vec![0u8; w as usize * h as usize * 4];
    let (mut first, mut delays) = (None, Vec::new());
    while let Some(f) = dec.read_next_frame().unwrap() {
        delays.push(f.delay);
        // composite (every frame keeps the previous one: transparent = unchanged)
        for y in 0..f.height as usize {
            for x in 0..f.width as usize {
                let s = (y * f.width as usize + x) * 4;
                if f.buffer[s + 3] == 0 {
                    continue;
                }
                let d = ((y + f.top as usize) * w as usize + x + f.left as usize) * 4;
                canvas[d..d + 4].copy_from_slice(&f.buffer[s..s + 4]);
            }
        }
        if first.is_none() {
            first = Some(canvas.clone());
        }
    }
    let n = delays.len();
    (w, h, n, delays, first.unwrap(), canvas)
}

#[test]
fn animate_writes_an_animated_gif_of_the_run() {
    let (tmp, out) = run(PUSH);
    let gif = tmp.path().join("push.gif");
    let o = aeroarm(&[
        "animate",
        out.to_str().unwrap(),
        "--gif",
        gif.to_str().unwrap(),
        "--fps",
        "10",
        "--speed",
        "0.5",
        "--width",
        "240",
        "--height",
        "160",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(&gif).unwrap();
    assert_eq!(&bytes[..6], b"GIF89a");
    let (w, h, frames, delays, first, last) = decode(&gif);
    assert_eq!((w, h), (240, 160));
    // 2 s of simulation at half speed and 10 fps: frames at t = 0, 0.05, ..., 2.0
    assert_eq!(frames, 41);
    assert!(delays.iter().all(|&d| d == 10), "{delays:?}");
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), format!("{}: 41 frames, 240 x 160 px", gif.display()));
    assert_ne!(first, last, "the frames must differ");
    // the wall's fill (#efe3d3) is in the picture, and the first frame is fully opaque
    let has = |img: &[u8], c: [u8; 3]| img.chunks(4).any(|p| p[..3] == c);
    assert!(has(&first, [0xef, 0xe3, 0xd3]));
    assert!(first.chunks(4).all(|p| p[3] == 255));
    assert!(!tmp.path().join("push.gif.partial").exists());

    // a time window
    let o = aeroarm(&[
        "animate",
        out.to_str().unwrap(),
        "--gif",
        gif.to_str().unwrap(),
        "--start",
        "1.0",
        "--end",
        "1.5",
        "--speed",
        "1",
        "--fps",
        "4",
        "--width",
        "64",
        "--height",
        "64",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(decode(&gif).2, 3, "t = 1.0, 1.25, 1.5");
}

#[test]
fn animate_rejects_bad_options_by_name() {
    let (tmp, out) = run(PUSH);
    let gif = tmp.path().join("bad.gif");
    let base = ["animate", out.to_str().unwrap(), "--gif", gif.to_str().unwrap()];
    for (extra, needle) in [
        (&["--fps", "0"][..], "--fps"),
        (&["--fps", "nan"][..], "--fps"),
        (&["--speed=-1"][..], "--speed"),
        (&["--width", "10"][..], "--width"),
        (&["--height", "5000"][..], "--height"),
        (&["--start", "5"][..], "--start"),
        (&["--start", "1", "--end", "0.5"][..], "--end"),
        (&["--speed", "0.0001"][..], "frames"),
    ] {
        let args: Vec<&str> = base.iter().chain(extra).copied().collect();
        let o = aeroarm(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert!(!gif.exists() && !tmp.path().join("bad.gif.partial").exists());
    }
    let o = aeroarm(&["animate", tmp.path().join("nothing").to_str().unwrap(), "--gif", gif.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_long_run_embeds_at_most_the_documented_frames_and_view_rewrites_it_identically() {
    // 30 001 rows: more than the rows kept in memory (aeroarm_io::MAX_MEMORY_ROWS = 20 000)
    let (_tmp, out) = run("name = \"long\"\nduration = 30.0\n[sim]\noutput_rate = 1000.0\n");
    let page = std::fs::read_to_string(out.join("view.html")).unwrap();
    let data = embedded(&page);
    let frames = data["columns"]["t"].as_array().unwrap().len();
    assert!(frames <= 12_000, "{frames} frames (view.rs MAX_ROWS = 12 000)");
    // the footer's numbers are rows of trajectory.csv: all of them, and the step between those shown
    assert_eq!(data["meta"]["rows"], 30_001);
    let stride = data["meta"]["stride"].as_u64().unwrap() as usize;
    assert!(stride >= 3, "stride {stride}");
    let t = csv_column(&out, "t");
    for (k, v) in data["columns"]["t"].as_array().unwrap().iter().enumerate().take(frames - 1) {
        assert!((v.as_f64().unwrap() - t[k * stride]).abs() < 1e-6, "frame {k}");
    }
    assert_eq!(data["columns"]["t"][frames - 1], 30.0);
    // `aeroarm view` reads the file thinned the same way: the same page
    let o = aeroarm(&["view", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(out.join("view.html")).unwrap(), page);
    let o = aeroarm(&["plot", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn no_plots_and_no_view_skip_the_figures_and_the_page_independently() {
    let tmp = tempfile::tempdir().unwrap();
    let scn = tmp.path().join("s.toml");
    std::fs::write(&scn, "name = \"s\"\nduration = 0.2\n").unwrap();
    for (i, (flags, figures, view)) in [
        (&[][..], true, true),
        (&["--no-plots"][..], false, true),
        (&["--no-view"][..], true, false),
        (&["--no-plots", "--no-view"][..], false, false),
    ]
    .into_iter()
    .enumerate()
    {
        let out = tmp.path().join(format!("o{i}"));
        let mut args = vec!["run", scn.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
        args.extend(flags);
        let o = aeroarm(&args);
        assert!(o.status.success(), "{flags:?}: {}", String::from_utf8_lossy(&o.stderr));
        assert!(out.join("trajectory.csv").exists() && out.join("summary.json").exists());
        assert_eq!(out.join("fig4_uav.png").exists(), figures, "{flags:?}");
        assert_eq!(out.join("contact.svg").exists(), figures, "{flags:?}");
        assert_eq!(out.join("view.html").exists(), view, "{flags:?}");
    }
}
