//! What the binary's tests share: running it, writing a scenario file, reading its stderr.
#![allow(dead_code)] // each test file uses some of these

use std::path::Path;
use std::process::{Command, Output};

/// Run the binary with `args`.
pub fn aeroarm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aeroarm")).args(args).output().expect("run aeroarm")
}

/// Write `text` to `dir/name`; its path.
pub fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// What the binary said on stderr.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
