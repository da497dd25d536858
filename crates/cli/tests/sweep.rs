//! `aeroarm sweep` / `--shard` / `aeroarm merge` end to end.

use std::process::Command;

fn aeroarm(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aeroarm")).args(args).output().unwrap()
}

#[test]
fn sharded_sweep_merges_into_the_unsharded_result() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("base.toml"), "duration = 0.3\n[sim]\noutput_rate = 50.0\n").unwrap();
    std::fs::write(
        d.join("s.toml"),
        "base = \"base.toml\"\nseed = 2\n[[grid]]\nkey = \"controller.epsilon\"\nvalues = [0.1, 0.3]\n\
         [monte_carlo]\nsamples = 3\n[[monte_carlo.parameters]]\nkey = \"sensors.noise.x\"\nuniform = [0.0, 0.01]\n",
    )
    .unwrap();
    let s = d.join("s.toml");
    let s = s.to_str().unwrap();
    let p = |n: &str| d.join(n).to_str().unwrap().to_string();
    assert!(aeroarm(&["sweep", s, "--out", &p("all"), "--threads", "2"]).status.success());
    assert!(aeroarm(&["sweep", s, "--out", &p("a"), "--shard", "1/2"]).status.success());
    assert!(aeroarm(&["sweep", s, "--out", &p("b"), "--shard", "2/2", "--threads", "1"]).status.success());
    let o = aeroarm(&["merge", &p("a"), &p("b"), "--out", &p("m")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let all = std::fs::read_to_string(d.join("all/runs.csv")).unwrap();
    assert_eq!(all, std::fs::read_to_string(d.join("m/runs.csv")).unwrap());
    assert_eq!(all.lines().count(), 7);
    let sum: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("m/summary.json")).unwrap()).unwrap();
    assert_eq!(sum["runs"], 6);
    // merging only one shard is refused
    let o = aeroarm(&["merge", &p("a"), "--out", &p("m2")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing"));
    // a bad shard spec is a clear error
    let o = aeroarm(&["sweep", s, "--out", &p("x"), "--shard", "3/2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("1 <= K <= N"));
}

fn png_size(path: &std::path::Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n");
    (u32::from_be_bytes(b[16..20].try_into().unwrap()), u32::from_be_bytes(b[20..24].try_into().unwrap()))
}

#[test]
fn sweeps_draw_the_figures_that_fit_them() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("base.toml"), "duration = 0.2\n[sim]\noutput_rate = 50.0\n").unwrap();
    let grid2 = "base = \"base.toml\"\n[[grid]]\nkey = \"controller.epsilon\"\nvalues = [0.1, 0.3]\n\
                 [[grid]]\nkey = \"controller.kp\"\nvalues = [40.0, 80.0, 120.0]\n";
    let grid1 = "base = \"base.toml\"\n[[grid]]\nkey = \"controller.kind\"\nvalues = [\"paper\", \"vtol-baseline\"]\n";
    let mc =
        "base = \"base.toml\"\n[monte_carlo]\nsamples = 6\n[[monte_carlo.parameters]]\nkey = \"sensors.noise.x\"\n\
              uniform = [0.0, 0.01]\n";
    for (name, text, files) in
        [("g2", grid2, &["success_map"][..]), ("g1", grid1, &["success_rate"]), ("mc", mc, &["scatter", "histogram"])]
    {
        let f = d.join(format!("{name}.toml"));
        std::fs::write(&f, text).unwrap();
        let out = d.join(name);
        let o = aeroarm(&["sweep", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        for stem in files {
            let (w, h) = png_size(&out.join(format!("{stem}.png")));
            assert!(w >= 1000 && h >= 400, "{stem}: {w}x{h}");
            assert!(std::fs::metadata(out.join(format!("{stem}.png"))).unwrap().len() > 10_000);
            let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
            assert!(svg.starts_with("<svg") && svg.contains(&format!("{name}:")), "{stem}: the title names the sweep");
        }
    }
}

#[test]
fn campaign_figures_draw_the_metric_the_criteria_bound_and_its_bound() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("base.toml"), "duration = 0.2\n[sim]\noutput_rate = 50.0\n").unwrap();
    let svg_texts = |path: std::path::PathBuf| -> Vec<String> {
        let s = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        s.split("<text")
            .skip(1)
            .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim().to_string()))
            .collect()
    };
    // the Prop. 1 study bounds only the arm force: its map gives the force of each cell
    let prop1 = "base = \"base.toml\"\n[[grid]]\nkey = \"contact.stiffness\"\nlogspace = [1e2, 1e5, 4]\n\
                 [[grid]]\nkey = \"contact.wall_x\"\nvalues = [1.0, 1.1]\n[criteria]\nmax_arm_force = 50.0\n";
    std::fs::write(d.join("p.toml"), prop1).unwrap();
    let out = d.join("p");
    let o = aeroarm(&["sweep", d.join("p.toml").to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = svg_texts(out.join("success_map.svg"));
    assert!(t[0].contains("max |[f_e, f_m]| [N]") && t[0].contains("criterion ≤ 50 N"), "{t:?}");
    let forces = t.iter().filter(|s| s.ends_with(" N") && s.split(' ').next().unwrap().parse::<f64>().is_ok()).count();
    assert_eq!(forces, 8, "one force per cell: {t:?}");
    for tick in ["1e2", "1e3", "1e4", "1e5", "1.0", "1.1", "contact.stiffness [N/m]", "contact.wall_x [m]"] {
        assert!(t.iter().any(|s| s == tick), "{tick} in {t:?}");
    }
    // a position bound: the histogram draws it
    let mc =
        "base = \"base.toml\"\n[monte_carlo]\nsamples = 6\n[[monte_carlo.parameters]]\nkey = \"sensors.noise.x\"\n\
              uniform = [0.0, 0.01]\n[criteria]\nafter = 0.1\nmax_position_error = 0.25\n";
    std::fs::write(d.join("m.toml"), mc).unwrap();
    let out = d.join("m");
    assert!(aeroarm(&["sweep", d.join("m.toml").to_str().unwrap(), "--out", out.to_str().unwrap()]).status.success());
    let t = svg_texts(out.join("histogram.svg"));
    assert!(t[0].contains("max position error after 0.1 s [m]") && t[0].contains("criterion ≤ 0.25 m"), "{t:?}");
}
