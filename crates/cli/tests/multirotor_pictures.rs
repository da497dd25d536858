//! The pictures of a multirotor run: `aeroarm run` writes view.html and the figures, `aeroarm
//! view`, `plot` and `animate` redraw them from the directory; the page's data carries the links
//! drawn from the URDF (its bodies), and the GIF shows the arm where the forward kinematics puts
//! it.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn aeroarm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aeroarm")).args(args).output().unwrap()
}

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(p)
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}\n{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
}

fn embedded(page: &str) -> Value {
    let open = "<script type=\"application/json\" id=\"aeroarm-run\">";
    let start = page.find(open).expect("the run's data element") + open.len();
    let end = start + page[start..].find("</script>").unwrap();
    serde_json::from_str(&page[start..end]).expect("the embedded data is JSON")
}

const FIGURES: [&str; 6] = ["position", "attitude", "joints", "thrusts", "efforts", "contact"];

/// Runs `scenario` into a temporary directory.
fn run(scenario: &str) -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let o = aeroarm(&["run", repo(scenario).to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    ok(&o);
    d
}

#[test]
fn run_writes_the_page_and_the_figures_and_view_and_plot_redraw_them() {
    let d = run("scenarios/multirotor/hover_arm_sweep_ff.toml");
    let out = d.path().join("out");
    for f in FIGURES {
        let png = std::fs::read(out.join(format!("{f}.png"))).unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(&png)).read_info().unwrap();
        assert_eq!(dec.info().width, 1400, "{f}");
        assert!(png.len() > 20_000, "{f}.png: {} bytes", png.len());
        let svg = std::fs::read_to_string(out.join(format!("{f}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("hover_arm_sweep_ff"), "{f}.svg");
    }
    // six rotors: six thrust panels (84 + 6 x 300 + 30 px), three joints
    let h = |f: &str| {
        let png = std::fs::read(out.join(format!("{f}.png"))).unwrap();
        png::Decoder::new(std::io::Cursor::new(png)).read_info().unwrap().info().height
    };
    assert_eq!(h("thrusts"), 84 + 6 * 300 + 30);
    assert_eq!(h("joints"), 84 + 3 * 300 + 30);
    let svg = std::fs::read_to_string(out.join("joints.svg")).unwrap();
    assert!(svg.contains("q_link_1_link_2") && svg.contains("flying_arm_3__j_"), "the joints by URDF name");
    let page = std::fs::read_to_string(out.join("view.html")).unwrap();
    assert!(page.len() > 100_000 && page.len() < 5_000_000, "view.html: {} bytes", page.len());
    assert!(page.contains("AeroarmViewer3D") && page.contains("hover_arm_sweep_ff (multirotor)"));
    let v = embedded(&page);
    assert_eq!(v["meta"]["kind"], "3d", "drawn by the 3-D viewer");
    assert_eq!(v["meta"]["family"], "multirotor");
    assert_eq!(v["meta"]["rotors"], 6);
    // the bodies: the base, the three arm links and the gripper from the URDF's visuals, the rotors
    let bodies = v["scene"]["bodies"].as_array().unwrap();
    let names: Vec<&str> = bodies.iter().map(|b| b["name"].as_str().unwrap()).collect();
    for link in
        ["hexacopter370__base_link", "flying_arm_3__link_1", "flying_arm_3__link_2", "flying_arm_3__link_3", "rotors"]
    {
        assert!(names.contains(&link), "{link} in {names:?}");
    }
    let rotors = bodies.iter().find(|b| b["name"] == "rotors").unwrap();
    assert_eq!(rotors["parts"].as_array().unwrap().len(), 6);
    assert!(rotors["parts"].as_array().unwrap().iter().all(|p| p["k"] == "disc"));
    let kinds: Vec<&str> =
        bodies.iter().flat_map(|b| b["parts"].as_array().unwrap()).map(|p| p["k"].as_str().unwrap()).collect();
    assert!(kinds.contains(&"box") && kinds.contains(&"cylinder"), "{kinds:?}");
    // the links move with frames chained joint by joint on the q_ columns
    let frames = v["scene"]["frames"].as_array().unwrap();
    let joints: Vec<&Value> = frames.iter().filter(|f| f["rot"]["joint"].is_object()).collect();
    assert_eq!(joints.len(), 3);
    assert_eq!(joints[0]["rot"]["joint"]["q"], "q_flying_arm_3__j_base_link_link_1");
    assert!(v["columns"]["q_flying_arm_3__j_base_link_link_1"].as_array().unwrap().len() > 100);
    assert!(v["scene"]["plots"].as_array().unwrap().len() >= 4);
    // `aeroarm view` and `aeroarm plot` redraw them from the directory (the URDF from the summary)
    for f in ["view.html", "position.png", "thrusts.png"] {
        std::fs::remove_file(out.join(f)).unwrap();
    }
    let o = aeroarm(&["view", out.to_str().unwrap()]);
    ok(&o);
    let again = std::fs::read_to_string(out.join("view.html")).unwrap();
    assert_eq!(embedded(&again)["scene"]["bodies"], v["scene"]["bodies"], "the same bodies from the summary");
    ok(&aeroarm(&["plot", out.to_str().unwrap()]));
    assert!(out.join("position.png").exists() && out.join("thrusts.png").exists());
}

#[test]
fn the_gif_shows_the_arm_where_the_kinematics_puts_it() {
    let d = run("scenarios/multirotor/hover_arm_sweep_plain.toml");
    let out = d.path().join("out");
    let gif = d.path().join("hover.gif");
    let o = aeroarm(&["animate", out.to_str().unwrap(), "--gif", gif.to_str().unwrap(), "--speed", "8"]);
    ok(&o);
    let bytes = std::fs::read(&gif).unwrap();
    assert!(bytes.len() > 20_000 && bytes.len() < 20_000_000, "{} bytes", bytes.len());
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::io::Cursor::new(&bytes)).unwrap();
    let (w, h) = (dec.width() as usize, dec.height() as usize);
    let first = dec.read_next_frame().unwrap().unwrap().buffer.to_vec();
    let mut frames = 1;
    while dec.read_next_frame().unwrap().is_some() {
        frames += 1;
    }
    assert_eq!(frames, 21, "8 s at 8 s per GIF second, 20 fps: 21 frames");
    // frame 0 is the page's default view at t = 0: the arm's links project where the URDF's
    // forward kinematics puts them (the elbow joint, link_2's origin)
    let run = aeroarm_plot::data_mr::RunMr::load(&out, 100_000).unwrap();
    let urdf = aeroarm_sim::urdf::load(&repo("models/hexacopter370_flying_arm_3.urdf")).unwrap();
    let sc = run.scene(Some(&urdf), None, &mut Vec::new());
    let cam = sc.default_view(w as f64, h as f64 - 18.0);
    let ch = aeroarm_plot::data3d::row(&run.run, 0);
    let mb = &urdf.multibody;
    let q: Vec<f64> = urdf.joint_names.iter().map(|j| ch(&format!("q_{j}"))).collect();
    let state = aeroarm_core::multibody::State {
        base: aeroarm_core::multibody::Transform::from_xyz_rpy(
            nalgebra::Vector3::new(ch("x"), ch("y"), ch("z")),
            nalgebra::Vector3::new(ch("roll"), ch("pitch"), ch("yaw")),
        ),
        q: aeroarm_core::multibody::JointVector::from_iterator(q.iter().copied().chain(std::iter::repeat(0.0))),
        ..Default::default()
    };
    let kin = mb.kinematics(&state);
    let bg = [0xfb, 0xfb, 0xfd];
    let painted = |p: nalgebra::Vector3<f64>| {
        let px = cam.project([p.x, p.y, p.z]).unwrap();
        let (cx, cy) = (px[0].round() as i64, px[1].round() as i64);
        assert!(cx >= 3 && cy >= 3 && (cx as usize) < w - 3 && (cy as usize) < h - 21, "{p} projects to {px:?}");
        let mut n = 0;
        for dy in -3..=3 {
            for dx in -3..=3 {
                let (x, y) = ((cx + dx) as usize, (cy + dy) as usize);
                let k = 4 * (y * w + x);
                n += usize::from(first[k..k + 3] != bg);
            }
        }
        n
    };
    for link in ["flying_arm_3__link_2", "flying_arm_3__link_3", "flying_arm_3__gripper"] {
        let f = urdf.frame(link).unwrap();
        let p = mb.point_position(&kin, &f, &nalgebra::Vector3::zeros());
        assert!(painted(p) >= 10, "{link} at {p}: {} painted pixels of 49", painted(p));
    }
    // beside the vehicle, 0.6 m to its side and 0.3 m up, the scene is background
    let beside = kin.pose[0].translation + nalgebra::Vector3::new(0.0, 0.6, 0.3);
    assert!(painted(beside) <= 5, "nothing drawn beside the base: {}", painted(beside));
}

#[test]
fn the_feed_forward_figure_overlays_both_position_errors() {
    let ff = run("scenarios/multirotor/hover_arm_sweep_ff.toml");
    let plain = run("scenarios/multirotor/hover_arm_sweep_plain.toml");
    let (a, b) = (ff.path().join("out"), plain.path().join("out"));
    let o = aeroarm(&["plot", a.to_str().unwrap(), "--overlay", b.to_str().unwrap()]);
    ok(&o);
    let svg = std::fs::read_to_string(a.join("position_error.svg")).unwrap();
    assert!(svg.contains("hover_arm_sweep_ff") && svg.contains("hover_arm_sweep_plain"));
    assert!(std::fs::metadata(a.join("position_error.png")).unwrap().len() > 10_000);
}

/// FNV-1a (64 bits) of `bytes`.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3))
}

/// The 3-D ducted fan is one vehicle of bodies now, drawn as before: its GIF and figures are
/// byte for byte what the binary of main wrote before the vehicle became a list of bodies
/// (hashes taken from that binary's `aeroarm run scenarios/3d/hover_3d.toml` and `aeroarm
/// animate --speed 8`; docking_yawed_wall was compared the same way, and its view.html's scene).
#[test]
fn the_3d_ducted_fan_pictures_are_unchanged() {
    let d = run("scenarios/3d/hover_3d.toml");
    let out = d.path().join("out");
    let gif = d.path().join("h.gif");
    ok(&aeroarm(&["animate", out.to_str().unwrap(), "--gif", gif.to_str().unwrap(), "--speed", "8"]));
    for (f, want) in [
        ("h.gif", 0x9d8d_f84c_05ee_2739u64),
        ("out/position.png", 0x7c9c_20d4_bd81_e09f),
        ("out/attitude.png", 0xe3df_6032_cb96_a5e6),
        ("out/arm.png", 0x7812_d995_a863_b8d0),
        ("out/inputs.png", 0x4dac_4434_6174_ee30),
        ("out/contact.png", 0x5f08_9011_b991_90f2),
    ] {
        let got = fnv1a(&std::fs::read(d.path().join(f)).unwrap());
        assert_eq!(got, want, "{f}: {got:#x}");
    }
}

/// `aeroarm plot --from/--to` of a multirotor run draws the rows of the window, with the window's
/// checks of the other two families (it was refused before).
#[test]
fn plot_draws_a_time_window_of_a_multirotor_run() {
    let d = run("scenarios/multirotor/hover_arm_sweep_ff.toml");
    let out = d.path().join("out");
    let dir = out.to_str().unwrap();
    let whole = std::fs::read_to_string(out.join("position.svg")).unwrap();
    let o = aeroarm(&["plot", dir, "--from", "2", "--to", "4"]);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("6 figures of a multirotor run (PNG + SVG) of t = 2 to 4 s"), "{err}");
    let window = std::fs::read_to_string(out.join("position.svg")).unwrap();
    assert_ne!(window, whole, "the window's figure is not the whole run's");
    for f in FIGURES {
        assert!(out.join(format!("{f}.png")).is_file() && out.join(format!("{f}.svg")).is_file(), "{f}");
    }
    // the time axis of the window: its ticks run from 2 to 4 s, the whole run's from 0 to 8 s
    let ticks = |svg: &str| -> Vec<f64> {
        let first_axis = "y=\"360\" dy=\"0.76em\"";
        svg.match_indices(first_axis)
            .filter_map(|(i, _)| {
                let rest = &svg[i..];
                let text = &rest[rest.find('>')? + 1..rest.find("</text>")?];
                text.trim().parse().ok()
            })
            .collect()
    };
    let (tw, ta) = (ticks(&window), ticks(&whole));
    assert_eq!((tw.first(), tw.last()), (Some(&2.0), Some(&4.0)), "the window's axis: {tw:?}");
    assert_eq!((ta.first(), ta.last()), (Some(&0.0), Some(&8.0)), "the whole run's axis: {ta:?}");
    for (args, says) in [
        (vec!["--from", "4", "--to", "2"], "must be less than --to"),
        (vec!["--from", "9"], "must lie before the end of the run's time span [0, 8] s"),
        (vec!["--to", "9"], "--to 9: must lie in the run's time span [0, 8] s"),
        (vec!["--from", "-1"], "finite and >= 0"),
    ] {
        let mut a = vec!["plot", dir];
        a.extend(args);
        let o = aeroarm(&a);
        assert_eq!(o.status.code(), Some(2), "{a:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(says), "{a:?}: {}", String::from_utf8_lossy(&o.stderr));
    }
}
