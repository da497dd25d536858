//! The validator every family's loader shares.

use super::*;

/// Collects every problem of a scenario (shared with the 3-D loader, [`crate::spatial`]).
#[derive(Default)]
pub(crate) struct Validator {
    pub(crate) errors: Vec<KeyError>,
}

impl Validator {
    pub(crate) fn fail(&mut self, key: &str, value: impl fmt::Display, allowed: &str) {
        self.errors.push(KeyError {
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
            location: None,
        });
    }
    /// A sink for a core type's [`Problem`]s, keyed `prefix.key[index]`.
    pub(crate) fn core<'v>(&'v mut self, prefix: &'v str) -> impl FnMut(Problem) + 'v {
        move |p: Problem| {
            let key = match p.index {
                Some(i) => format!("{prefix}.{}[{i}]", p.key),
                None => format!("{prefix}.{}", p.key),
            };
            self.fail(&key, p.value, p.allowed);
        }
    }
    pub(crate) fn finite(&mut self, key: &str, x: f64) -> bool {
        if x.is_finite() {
            return true;
        }
        self.fail(key, x, aeroarm_core::params::FINITE);
        false
    }
    /// Every entry `key[i]` of an array finite.
    pub(crate) fn finite_all(&mut self, key: &str, xs: &[f64]) {
        for (i, x) in xs.iter().enumerate() {
            self.finite(&format!("{key}[{i}]"), *x);
        }
    }
    /// The entries of a section of signals that are set (`[reference]`), keyed `section.name`.
    pub(crate) fn signals<'s>(
        &mut self,
        section: &str,
        entries: impl IntoIterator<Item = (&'s str, &'s Option<SignalSpec>)>,
    ) {
        for (name, spec) in entries {
            if let Some(s) = spec {
                self.signal(&format!("{section}.{name}"), s);
            }
        }
    }
    pub(crate) fn positive(&mut self, key: &str, x: f64) {
        if self.finite(key, x) && x <= 0.0 {
            self.fail(key, x, aeroarm_core::params::POSITIVE);
        }
    }
    pub(crate) fn non_negative(&mut self, key: &str, x: f64) {
        if self.finite(key, x) && x < 0.0 {
            self.fail(key, x, aeroarm_core::params::NON_NEGATIVE);
        }
    }
    pub(crate) fn range(&mut self, key: &str, r: [f64; 2]) {
        if self.finite(&format!("{key}[0]"), r[0]) & self.finite(&format!("{key}[1]"), r[1]) && r[0] > r[1] {
            self.fail(key, format!("[{}, {}]", r[0], r[1]), aeroarm_core::params::ORDERED);
        }
    }
    pub(crate) fn signal(&mut self, key: &str, s: &SignalSpec) {
        match s {
            SignalSpec::Constant(v) => {
                self.finite(key, *v);
            }
            SignalSpec::Knots(k) => {
                if k.is_empty() {
                    self.fail(key, "[]", "a non-empty knot list [[t0, v0], [t1, v1], ...]");
                }
                for (i, kn) in k.iter().enumerate() {
                    let ok =
                        self.finite(&format!("{key}[{i}][0]"), kn[0]) & self.finite(&format!("{key}[{i}][1]"), kn[1]);
                    if ok && i > 0 && k[i - 1][0].is_finite() && kn[0] <= k[i - 1][0] {
                        self.fail(
                            &format!("{key}[{i}][0]"),
                            kn[0],
                            &format!("knot times strictly increasing (previous knot is at t = {})", k[i - 1][0]),
                        );
                    }
                }
            }
            SignalSpec::Sine(s) => s.problems(&mut self.core(key)),
        }
    }
    /// `span / step` must be a whole number >= 1 (within 1e-6 of one step).
    pub(crate) fn whole_steps(&mut self, key: &str, span: f64, step: f64, what: &str) -> Option<u64> {
        let n = span / step;
        let rounded = n.round();
        if rounded >= 1.0 && (n - rounded).abs() <= 1e-6 && rounded < 1e13 {
            Some(rounded as u64)
        } else {
            let value = if key == "controller.rate" || key == "sim.output_rate" { 1.0 / span } else { span };
            self.fail(
                key,
                value,
                &format!("the {what} ({span} s) must be a whole number of integration steps (sim.step = {step} s); it is {n} steps"),
            );
            None
        }
    }
}
