//! No code: this crate only unifies the features of third-party crates across the workspace's
//! builds (see its Cargo.toml).
#![no_std]
