//! The full 3-D model (`scenario-contract-3d.md`, "Full model").
