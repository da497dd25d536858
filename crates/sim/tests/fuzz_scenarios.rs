//! Property tests: random mutations of the shipped scenarios (wrong types, missing tables,
//! huge/negative/NaN numbers, unicode keys, wrong array lengths) never panic: each is either a
//! valid run or a clear error naming the file.

use aeroarm_sim::runner::{run, NullRecorder};
use aeroarm_sim::scenario::Scenario;
use proptest::prelude::*;
use toml::{Table, Value};

fn shipped() -> Vec<(String, Table)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut v: Vec<(String, Table)> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            (p.extension()? == "toml").then(|| {
                let mut t: Table = std::fs::read_to_string(&p).unwrap().parse().unwrap();
                // keep the valid runs short
                t.insert("duration".into(), Value::Float(0.05));
                (p.display().to_string(), t)
            })
        })
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

/// Every (table path, key) leaf of a document.
fn leaves(t: &Table, prefix: &[String], out: &mut Vec<Vec<String>>) {
    for (k, v) in t {
        let mut p = prefix.to_vec();
        p.push(k.clone());
        if let Value::Table(sub) = v {
            out.push(p.clone());
            leaves(sub, &p, out);
        } else {
            out.push(p);
        }
    }
}

fn get_mut<'a>(t: &'a mut Table, path: &[String]) -> Option<&'a mut Table> {
    let mut cur = t;
    for k in path {
        cur = cur.get_mut(k)?.as_table_mut()?;
    }
    Some(cur)
}

fn replacement(choice: u8, x: f64) -> Value {
    match choice % 16 {
        0 => Value::String("x".into()),
        1 => Value::Float(f64::NAN),
        2 => Value::Float(f64::INFINITY),
        3 => Value::Float(-f64::INFINITY),
        4 => Value::Float(1e308),
        5 => Value::Float(-1e308),
        6 => Value::Float(-x.abs()),
        7 => Value::Float(0.0),
        8 => Value::Integer(i64::MAX),
        9 => Value::Boolean(true),
        10 => Value::Array(vec![]),
        11 => Value::Array(vec![Value::Float(x); 3]),
        12 => Value::Array(vec![Value::Array(vec![Value::Float(x), Value::Float(1.0)]); 2]),
        13 => Value::Table(Table::new()),
        14 => Value::Float(x),
        _ => Value::Float(1e-300),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenarios_never_panic(
        file in 0usize..64,
        leaf in 0usize..512,
        op in 0u8..4,
        choice in any::<u8>(),
        x in -1e6f64..1e6,
        key in "[a-zé漢\u{1F600}_]{1,8}",
    ) {
        let files = shipped();
        let (name, mut doc) = files[file % files.len()].clone();
        let mut paths = Vec::new();
        leaves(&doc, &[], &mut paths);
        let path = paths[leaf % paths.len()].clone();
        let (parent, last) = path.split_at(path.len() - 1);
        match op {
            // replace a value (or a whole table) by something of another type or size
            0 | 1 => { get_mut(&mut doc, parent).unwrap().insert(last[0].clone(), replacement(choice, x)); }
            // remove a key or a table
            2 => { get_mut(&mut doc, parent).unwrap().remove(&last[0]); }
            // add an unknown (unicode) key next to it
            _ => { get_mut(&mut doc, parent).unwrap().insert(key.clone(), Value::Float(x)); }
        }
        let text = toml::to_string(&doc).unwrap();
        match Scenario::parse(&text, "mutant.toml", "mutant") {
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.starts_with("mutant.toml: ") && msg.len() > 20, "unclear error: {msg}");
            }
            Ok(s) => {
                // a valid scenario runs (to completion or a reported stop), unless it is huge
                if s.sim.steps <= 50_000 {
                    let rep = run(&s, &mut NullRecorder, &mut |_| {}).unwrap();
                    prop_assert!(rep.t_end <= s.duration);
                }
                let _ = name;
            }
        }
    }
}

#[test]
fn mutation_harness_sees_every_shipped_scenario() {
    let files = shipped();
    assert!(files.len() >= 4);
    for (name, doc) in files {
        let s = Scenario::parse(&toml::to_string(&doc).unwrap(), &name, "x").unwrap();
        assert_eq!(s.duration, 0.05);
    }
}
