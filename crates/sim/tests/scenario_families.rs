//! The loader of every plant family: every fixed-length array key of every family's contract
//! (docs/scenario-contract.md, docs/scenario-contract-3d.md, docs/scenario.md) rejects one entry
//! too many and one too few, naming the key, the length it takes and the line and column; a key
//! or a file of another family says which family and what to write; an unknown `[plant] model`
//! lists every family's models.

use aeroarm_sim::scenario::{Family, Scenario, ScenarioError};
use aeroarm_sim::spatial::Scenario3;
use aeroarm_sim::AnyScenario;

const PLANAR: &str = "duration = 1.0\n";
const SPATIAL: &str = "duration = 1.0\n[plant]\nmodel = \"full-3d\"\n";

/// (section, key, length, other keys the section needs): every fixed-length array of the
/// planar contract and its extensions.
const PLANAR_KEYS: &[(&str, &str, usize, &str)] = &[
    ("plant", "damping", 5, ""),
    ("plant", "stroke_d_m", 2, ""),
    ("plant", "stroke_d_e", 2, ""),
    ("actuators", "thrust", 2, ""),
    ("actuators", "flap", 2, ""),
    ("actuators", "f_m", 2, ""),
    ("actuators", "f_e", 2, ""),
    ("initial", "q", 5, ""),
    ("initial", "q_dot", 5, ""),
    ("controller", "input", 4, ""),
    ("limits", "d_m", 2, ""),
    ("limits", "d_e", 2, ""),
    ("disturbances", "wind", 2, ""),
    ("disturbances.gust", "intensity", 2, ""),
    ("disturbances.gust", "amplitude", 2, ""),
    ("disturbances.effector_pulse", "force", 2, "start = 0.0\nlength = 1.0\n"),
];

/// The same for the 3-D contract.
const SPATIAL_KEYS: &[(&str, &str, usize, &str)] = &[
    ("plant", "uav_inertia", 3, ""),
    ("plant", "link_inertia", 3, ""),
    ("plant", "effector_inertia", 3, ""),
    ("plant", "damping", 9, ""),
    ("plant", "stroke_d_m", 2, ""),
    ("plant", "stroke_d_l", 2, ""),
    ("plant", "stroke_d_e", 2, ""),
    ("actuators", "thrust", 2, ""),
    ("actuators", "flap", 2, ""),
    ("actuators", "yaw_torque", 2, ""),
    ("actuators", "f_m", 2, ""),
    ("actuators", "f_l", 2, ""),
    ("actuators", "f_e", 2, ""),
    ("initial", "q", 9, ""),
    ("initial", "q_dot", 9, ""),
    ("contact", "wall_point", 3, ""),
    ("contact", "wall_normal", 3, ""),
    ("controller", "input", 7, ""),
    ("controller.model", "uav_inertia", 3, ""),
    ("controller.model", "link_inertia", 3, ""),
    ("controller.model", "effector_inertia", 3, ""),
    ("limits", "d_m", 2, ""),
    ("limits", "d_l", 2, ""),
    ("limits", "d_e", 2, ""),
    ("disturbances", "wind", 3, ""),
    ("disturbances.gust", "intensity", 3, ""),
    ("disturbances.gust", "amplitude", 3, ""),
    ("disturbances.effector_pulse", "force", 3, "start = 0.0\nlength = 1.0\n"),
];

/// A scenario of the family of `base` with `section.key` an array of `n` increasing numbers, and
/// the line of the key.
fn with_array(base: &str, section: &str, key: &str, n: usize, extra: &str) -> (String, usize) {
    let values: Vec<String> = (0..n).map(|i| format!("{:.1}", 0.1 * (i + 1) as f64)).collect();
    let mut text = base.to_string();
    // the 3-D base ends in its [plant] table
    if !(section == "plant" && base.ends_with("\"full-3d\"\n")) {
        text.push_str(&format!("[{section}]\n"));
    }
    let line = text.lines().count() + 1;
    text.push_str(&format!("{key} = [{}]\n{extra}", values.join(", ")));
    (text, line)
}

fn parse_message(text: &str) -> String {
    match AnyScenario::parse(text, "s.toml", "s") {
        Err(ScenarioError::Parse { path, message }) => {
            assert_eq!(path, "s.toml");
            message
        }
        Err(other) => panic!("expected a parse error, got {other}\n{text}"),
        Ok(_) => panic!("expected a parse error, it loaded:\n{text}"),
    }
}

#[test]
fn every_fixed_length_array_of_every_family_takes_exactly_its_length() {
    for (base, keys) in [(PLANAR, PLANAR_KEYS), (SPATIAL, SPATIAL_KEYS)] {
        for &(section, key, len, extra) in keys {
            let full = format!("{section}.{key}");
            // the right length reads (the key is real): loaded or refused on its values only
            let (text, _) = with_array(base, section, key, len, extra);
            match AnyScenario::parse(&text, "s.toml", "s") {
                Ok(_) | Err(ScenarioError::Invalid { .. }) => {}
                Err(e) => panic!("{full} with {len} entries must read: {e}"),
            }
            for n in [len - 1, len + 1] {
                let (text, line) = with_array(base, section, key, n, extra);
                let m = parse_message(&text);
                let column = key.len() + 4;
                let entries = if n == 1 { "entry" } else { "entries" };
                assert!(
                    m.contains(&format!("`{full}` has {n} {entries}: expected an array of length {len}")),
                    "{full} with {n}: {m}"
                );
                assert!(m.contains(&format!("line {line}, column {column}")), "{full} with {n}: {m}");
            }
        }
    }
}

#[test]
fn the_issue_cases_are_refused() {
    // a 3-D q in a planar file, a 3-number thrust, a 6-number damping, a 10-number 3-D q
    for (text, key, n, len) in [
        ("duration = 1.0\n[initial]\nq = [0, 0, 1, 0, 0, 0, 0, 0, 0.05]\n", "initial.q", 9, 5),
        ("duration = 1.0\n[actuators]\nthrust = [0, 30, 50]\n", "actuators.thrust", 3, 2),
        ("duration = 1.0\n[plant]\ndamping = [0, 0, 0, 0, 0, 0]\n", "plant.damping", 6, 5),
        ("duration = 1.0\n[initial]\nq_dot = [0, 0, 0, 0, 0, 0]\n", "initial.q_dot", 6, 5),
        (&format!("{SPATIAL}[initial]\nq = [0, 0, 1, 0, 0, 0, 0, 0, 0.05, 0]\n"), "initial.q", 10, 9),
    ] {
        let m = parse_message(text);
        assert!(m.contains(&format!("`{key}` has {n} entries: expected an array of length {len}")), "{m}");
        // the family's own loader says the same
        let direct = if text.contains("full-3d") {
            Scenario3::parse(text, "s.toml", "s").err()
        } else {
            Scenario::parse(text, "s.toml", "s").err()
        };
        assert!(direct.unwrap().to_string().contains(&format!("`{key}` has {n} entries")));
    }
}

#[test]
fn the_lengths_inside_signals_are_checked_too() {
    // a knot is a pair [t, v]; a moving 3-D wall's point has three signals
    let m = parse_message("duration = 1.0\n[reference]\nd_e = [[0.0, 0.05, 1.0]]\n");
    assert!(m.contains("knot 0 of a knot list must be a pair") && m.contains("line 3"), "{m}");
    let m = parse_message(&format!("{SPATIAL}[contact]\nwall_point = [1.0, [[0.0, 0.0], [1.0, 0.1]]]\n"));
    assert!(m.contains("`contact.wall_point` has 2 entries: expected an array of length 3"), "{m}");
}

#[test]
fn a_key_of_another_family_names_it_and_what_to_write() {
    // `z` is a 3-D reference; the rest of the file does not read as 3-D (a planar q)
    let text = "duration = 1.0\n[initial]\nq = [0.0, 1.0, 0.0, 0.0, 0.05]\n[reference]\nz = 1.0\n";
    let m = parse_message(text);
    assert!(m.contains("unknown field `z`") && m.contains("line 5, column 1"), "{m}");
    assert!(
        m.contains("`reference.z` is a key of 3-D scenarios, not of planar ones")
            && m.contains("`[plant] model = \"full-3d\"`"),
        "{m}"
    );
    // a planar key in a 3-D file
    let m =
        parse_message(&format!("{SPATIAL}[initial]\nq = [0, 0, 1, 0, 0, 0, 0, 0, 0.05]\n[limits]\nground_y = 0.0\n"));
    assert!(m.contains("`limits.ground_y` is a key of planar scenarios, not of 3-D ones"), "{m}");
    assert!(m.contains("`[plant] model = \"full\"`"), "{m}");
    // a key of no family gets no family hint
    let m = parse_message("duration = 1.0\n[reference]\nw = 1.0\n");
    assert!(!m.contains("scenarios, not of"), "{m}");
}

#[test]
fn a_3d_file_without_its_model_is_told_to_write_it() {
    for (body, key) in [
        ("[plant]\nuav_inertia = [0.019, 0.019, 0.03]\n", "plant.uav_inertia"),
        ("[initial]\nq = [0, 0, 1, 0, 0, 0, 0, 0, 0.05]\n", "initial.q"),
        ("[contact]\nmodel = \"kelvin-voigt\"\nwall_point = [1.1, 0.0, 0.0]\n", "contact.wall_point"),
        ("[plant]\nmodel = \"full\"\nuav_inertia = [0.019, 0.019, 0.03]\n", "plant.uav_inertia"),
    ] {
        let m = parse_message(&format!("duration = 1.0\n{body}"));
        assert!(!m.contains("invalid type"), "{m}");
        assert!(m.contains("this file reads as a 3-D scenario, not a planar one"), "{m}");
        assert!(m.contains(&format!("`{key}`")) && m.contains("write `[plant] model = \"full-3d\"`"), "{m}");
    }
}

#[test]
fn an_unknown_model_lists_every_familys_models() {
    let list = "`full`, `reduced` (planar), `full-3d` (3-D) or `multirotor` (multirotor)";
    assert_eq!(Family::model_list(), list);
    for (model, near) in [("fancy", None), ("full3d", Some("full-3d")), ("reduce", Some("reduced"))] {
        let text = format!("duration = 1.0\n[plant]\nmodel = \"{model}\"\n");
        for e in [
            AnyScenario::parse(&text, "s.toml", "s").err().unwrap(),
            Scenario::parse(&text, "s.toml", "s").err().unwrap(),
            Scenario3::parse(&text, "s.toml", "s").err().unwrap(),
        ] {
            let ScenarioError::Invalid { errors, .. } = &e else { panic!("{e}") };
            let e = &errors[0];
            assert_eq!((e.key.as_str(), e.location), ("plant.model", Some((3, 9))));
            assert_eq!(e.value, format!("\"{model}\""));
            assert!(e.allowed.contains(list), "{e}");
            if let Some(near) = near {
                assert!(e.allowed.contains(&format!("did you mean `{near}`?")), "{e}");
            }
        }
    }
    // not a string
    let e = AnyScenario::parse("duration = 1.0\n[plant]\nmodel = 3\n", "s.toml", "s").err().unwrap();
    assert!(e.to_string().contains("plant.model = 3: a plant family's model"), "{e}");
}

#[test]
fn the_registry_names_each_familys_models_once() {
    for f in Family::ALL {
        for m in f.models() {
            assert_eq!(Family::of_model(m), Some(f));
        }
    }
    // the planar names are the planar model's own
    for m in Family::Planar.models() {
        let s = Scenario::parse(&format!("duration = 1.0\n[plant]\nmodel = \"{m}\"\n"), "s", "s").unwrap();
        assert_eq!(s.plant.model.as_str(), *m);
    }
    assert_eq!(Family::of_text("duration = 1.0\n"), Ok(Family::Planar));
    assert_eq!(Family::of_text(SPATIAL), Ok(Family::Spatial));
    // each family's loader refuses the other's file and names the one that loads it
    let m = Scenario::parse(SPATIAL, "s.toml", "s").err().unwrap().to_string();
    assert!(m.contains("this is a 3-D scenario") && m.contains("AnyScenario"), "{m}");
    let m = Scenario3::parse(PLANAR, "s.toml", "s").err().unwrap().to_string();
    assert!(m.contains("this is a planar scenario") && m.contains("AnyScenario"), "{m}");
    assert!(matches!(AnyScenario::parse(SPATIAL, "s", "s"), Ok(AnyScenario::Spatial(_))));
    assert!(matches!(AnyScenario::parse(PLANAR, "s", "s"), Ok(AnyScenario::Planar(_))));
}
