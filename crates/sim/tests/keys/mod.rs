//! Scenario text shared by the loaders' tests of the families whose contracts share keys
//! (tests/scenario.rs, planar; tests/spatial_scenario.rs, 3-D).

/// The `[controller]` keys of the paper's cascade (docs/scenario-contract.md, "controller"; the
/// 3-D contract reads them alike), each with a distinctive value, for the files that list every
/// key: `kind`, `rate`, the nested saturations' `k1`, `k2`, `lambda1`, `lambda2`, `epsilon`,
/// `epsilon_m`, the attitude loop's `kp`, `kd`.
macro_rules! cascade_keys {
    () => {
        r#"[controller]
kind = "vtol-baseline"
rate = 500.0
k1 = 1.1
k2 = 151.0
lambda1 = 5.1
lambda2 = 152.0
epsilon = 0.12
epsilon_m = 0.07
kp = 31.0
kd = 0.4
"#
    };
}
