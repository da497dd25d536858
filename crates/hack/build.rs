// Empty: a build script makes cargo resolve this crate's build-dependencies (the host-side
// features it unifies, Cargo.toml).
fn main() {}
