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
