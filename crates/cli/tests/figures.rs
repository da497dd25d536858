//! Figures end to end: `aeroarm run` draws them next to trajectory.csv (PNG of the intended size,
//! SVG that parses and carries its labels), `aeroarm plot DIR` redraws them from the files alone,
//! `--no-plots` skips them, and the binary links no system font library.

use std::path::Path;
use std::process::Command;

mod common;
use common::{aeroarm, write};

/// The figures and their intended pixel sizes: 1400 px wide, an 84 px title band, 300 px per
/// stacked panel and 30 px for the time axis label.
const FIGURES: [(&str, u32, u32); 4] =
    [("fig4_uav", 1400, 1014), ("arm", 1400, 714), ("inputs", 1400, 1314), ("contact", 1400, 714)];

/// A short run that reaches the wall at once (the end effector starts 0.2 m from the c.g.).
const SHORT_WALL: &str = "name = \"short wall\"\nduration = 2.0\n[contact]\nmodel = \"kelvin-voigt\"\nwall_x = 0.199\n\
[reference]\nd_e = [[0.0, 0.05], [1.0, 0.08]]\n";

/// Width and height from the PNG signature and IHDR chunk, then a full decode.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}: not a PNG", path.display());
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    // it decodes, and it is a drawing, not a blank page
    let dec = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (w, h));
    let px = &buf[..info.buffer_size()];
    let inked = px.chunks(3).filter(|p| p.iter().any(|&c| c < 200)).count();
    let total = (w * h) as usize;
    assert!(inked > total / 200, "{}: only {inked} of {total} pixels drawn", path.display());
    (w, h)
}

/// The SVG parses as XML and its text elements, joined.
fn svg_text(path: &Path) -> String {
    let s = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&s).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants().filter(|n| n.has_tag_name("text")).filter_map(|n| n.text()).collect::<Vec<_>>().join("\n")
}

fn check_figures(dir: &Path, scenario: &str) {
    for (stem, w, h) in FIGURES {
        let png = dir.join(format!("{stem}.png"));
        let svg = dir.join(format!("{stem}.svg"));
        assert!(std::fs::metadata(&png).unwrap().len() > 20_000, "{stem}.png is too small to be a figure");
        assert!(std::fs::metadata(&svg).unwrap().len() > 10_000, "{stem}.svg is too small to be a figure");
        assert_eq!(png_size(&png), (w, h), "{stem}.png size");
        let text = svg_text(&svg);
        assert!(text.contains("t [s]"), "{stem}.svg lacks the time axis label");
        assert!(text.contains(scenario), "{stem}.svg title does not name the scenario `{scenario}`");
        assert!(!dir.join(format!("{stem}.png.partial")).exists());
    }
    let uav = svg_text(&dir.join("fig4_uav.svg"));
    // metres, or millimetres where the range is millimetres
    for label in ["x [m", "y [m", "θ [deg]", "x* (reference)", "y* (reference)", "θ_c (commanded)", "Fig. 4"] {
        assert!(uav.contains(label), "fig4_uav.svg lacks `{label}`");
    }
    let arm = svg_text(&dir.join("arm.svg"));
    for label in ["d_e [m", "d_m [m", "d_e* (reference)", "d_m* (reference)"] {
        assert!(arm.contains(label), "arm.svg lacks `{label}`");
    }
    let inputs = svg_text(&dir.join("inputs.svg"));
    for label in ["T [N]", "F [N]", "f_m [N]", "f_e [N]", "actuator limits"] {
        assert!(inputs.contains(label), "inputs.svg lacks `{label}`");
    }
    let contact = svg_text(&dir.join("contact.svg"));
    assert!(contact.contains("f_c [N]") && contact.contains("[mm]"), "contact.svg axis labels");
}

#[test]
fn run_draws_the_four_figures_and_plot_redraws_them_from_the_files() {
    let tmp = tempfile::tempdir().unwrap();
    let scn = write(tmp.path(), "s.toml", SHORT_WALL);
    let out = tmp.path().join("out");
    let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_figures(&out, "short wall");
    // in contact from the start: the Fig. 4 panels are shaded and say so
    assert!(svg_text(&out.join("fig4_uav.svg")).contains("in contact"));
    // the summary carries what the inputs figure draws
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["actuators"]["T"], serde_json::json!([0.0, 30.0]));
    assert_eq!(summary["actuators"]["f_e"], serde_json::json!([-7.0, 7.0]));
    assert_eq!(summary["wall_x"], 0.199);

    // `plot` redraws from trajectory.csv + summary.json alone: identical files...
    let first = std::fs::read(out.join("fig4_uav.png")).unwrap();
    for (stem, _, _) in FIGURES {
        std::fs::remove_file(out.join(format!("{stem}.png"))).unwrap();
        std::fs::remove_file(out.join(format!("{stem}.svg"))).unwrap();
    }
    let o = aeroarm(&["plot", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_figures(&out, "short wall");
    assert_eq!(std::fs::read(out.join("fig4_uav.png")).unwrap(), first, "redrawing is deterministic");
    // ...and what the files say is what is drawn
    let s = std::fs::read_to_string(out.join("summary.json")).unwrap().replace("\"short wall\"", "\"renamed run\"");
    std::fs::write(out.join("summary.json"), s).unwrap();
    assert!(aeroarm(&["plot", out.to_str().unwrap()]).status.success());
    assert!(svg_text(&out.join("arm.svg")).contains("renamed run"));
}

#[test]
fn plot_from_to_draws_a_window_and_bad_windows_are_exit_2_naming_the_flag() {
    let tmp = tempfile::tempdir().unwrap();
    let scn = write(tmp.path(), "s.toml", &SHORT_WALL.replace("duration = 2.0", "duration = 30.0"));
    let out = tmp.path().join("out");
    let dir = out.to_str().unwrap();
    assert!(aeroarm(&["run", &scn, "--out", dir, "--no-view"]).status.success());
    let whole = svg_text(&out.join("fig4_uav.svg"));
    assert!(!whole.contains("t = 10 to 20 s"));
    let o = aeroarm(&["plot", dir, "--from", "10", "--to", "20"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_figures(&out, "short wall");
    for (stem, _, _) in FIGURES {
        let text = svg_text(&out.join(format!("{stem}.svg")));
        assert!(text.contains("(t = 10 to 20 s)"), "{stem}.svg title gives the window");
        // the time axis is the window's: 10 s in steps of 1 s (the whole run's 30 s go by 5 s)
        for tick in ["10", "11", "19", "20"] {
            assert!(text.lines().any(|l| l == tick), "{stem}.svg lacks the time tick {tick}");
        }
    }
    // one side only: up to the end of the run
    let o = aeroarm(&["plot", dir, "--from", "25"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(svg_text(&out.join("arm.svg")).contains("(t = 25 to 30 s)"));
    for (args, needle) in [
        (vec!["--from", "20", "--to", "10"], "--from 20 must be less than --to 10"),
        (vec!["--from", "5", "--to", "5"], "--from 5 must be less than --to 5"),
        (vec!["--from", "-1"], "--from -1: must be a time in seconds, finite and >= 0"),
        (vec!["--to", "NaN"], "--to NaN: must be a time in seconds"),
        (vec!["--from", "40"], "--from 40: must lie before the end of the run's time span [0, 30] s"),
        (vec!["--from", "10", "--to", "31"], "--to 31: must lie in the run's time span [0, 30] s"),
    ] {
        let mut a = vec!["plot", dir];
        a.extend(&args);
        let o = aeroarm(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // the failed calls left the last figures in place
    assert!(svg_text(&out.join("arm.svg")).contains("(t = 25 to 30 s)"));
}

#[test]
fn no_wall_draws_a_labelled_empty_contact_figure_and_no_plots_skips_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let scn = write(tmp.path(), "free.toml", "name = \"free\"\nduration = 0.5\n");
    let out = tmp.path().join("free");
    let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_figures(&out, "free");
    assert!(svg_text(&out.join("contact.svg")).contains("no wall"));
    assert!(!svg_text(&out.join("fig4_uav.svg")).contains("in contact"), "nothing to shade without contact");

    // --no-plots: the run's data, no figures; and a rerun removes stale figures first
    let o = aeroarm(&["run", &scn, "--out", out.to_str().unwrap(), "--no-plots"]);
    assert!(o.status.success());
    assert!(out.join("trajectory.csv").exists() && out.join("summary.json").exists());
    for (stem, _, _) in FIGURES {
        assert!(!out.join(format!("{stem}.png")).exists() && !out.join(format!("{stem}.svg")).exists());
    }
}

#[test]
fn plot_of_a_directory_without_a_completed_run_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let o = aeroarm(&["plot", tmp.path().to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("summary.json") && !err.contains("panicked"), "{err}");
    // a summary with a broken trajectory names the file and line
    let scn = write(tmp.path(), "s.toml", "duration = 0.1\n");
    let out = tmp.path().join("o");
    assert!(aeroarm(&["run", &scn, "--out", out.to_str().unwrap(), "--no-plots"]).status.success());
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    std::fs::write(out.join("trajectory.csv"), csv.replacen("\n0,", "\nzero,", 1)).unwrap();
    let o = aeroarm(&["plot", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("trajectory.csv") && err.contains("line 2"), "{err}");
    assert!(!out.join("fig4_uav.png").exists(), "no figure from a broken file");
}

#[test]
fn the_binary_links_no_system_font_library() {
    // plotters' default `ttf` feature would bring font-kit (fontconfig, freetype, expat)
    let lock = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../Cargo.lock")).unwrap();
    for name in ["font-kit", "yeslogic-fontconfig-sys", "servo-fontconfig", "freetype", "freetype-sys", "expat-sys"] {
        assert!(!lock.contains(&format!("name = \"{name}\"")), "Cargo.lock has `{name}`");
    }
    assert!(lock.contains("name = \"ab_glyph\""), "text is rasterized by ab_glyph");
    // and, where ldd exists, the linked libraries say the same
    if let Ok(o) = Command::new("ldd").arg(env!("CARGO_BIN_EXE_aeroarm")).output() {
        let libs = String::from_utf8_lossy(&o.stdout).to_lowercase();
        for lib in ["fontconfig", "freetype", "expat"] {
            assert!(!libs.contains(lib), "aeroarm links {lib}:\n{libs}");
        }
    }
}
