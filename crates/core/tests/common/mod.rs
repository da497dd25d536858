//! Helpers shared by the core's integration tests: a seeded generator, so every run draws the
//! same samples (and the residuals the tests print, docs/numbers.sh's `measure:` lines, are
//! reproducible).

// each test binary uses the helpers it needs
#![allow(dead_code)]

use aeroarm_core::reference::Sample;
use nalgebra::Vector3;

/// SplitMix64: a seeded generator, without a dependency.
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
    }
    /// Each component uniform in [-a, a).
    pub fn vec3(&mut self, a: f64) -> Vector3<f64> {
        Vector3::new(self.uniform(-a, a), self.uniform(-a, a), self.uniform(-a, a))
    }
    /// A reference sample: value, first and second derivatives uniform in `[-v, v)`, `[-d1, d1)`,
    /// `[-d2, d2)`; the third 0.
    pub fn sample(&mut self, v: f64, d1: f64, d2: f64) -> Sample {
        Sample { value: self.uniform(-v, v), d1: self.uniform(-d1, d1), d2: self.uniform(-d2, d2), d3: 0.0 }
    }
}
