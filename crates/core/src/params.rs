//! Physical parameters of the aerial manipulator (Table I) and actuator ranges.

/// Mechanical parameters, Sec. II and Table I. With the `serde` feature, the field names are the
/// `[plant]` keys of a scenario file (every key defaults to Table I).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct PlantParams {
    /// Gravity g [m/s^2].
    pub gravity: f64,
    /// UAV mass M \[kg\].
    pub uav_mass: f64,
    /// UAV pitch inertia J_uav [kg m^2].
    pub uav_inertia: f64,
    /// Link mass m_m \[kg\], a point mass at O_m (full model only).
    pub link_mass: f64,
    /// Link inertia J_m [kg m^2] (full model only).
    pub link_inertia: f64,
    /// End-effector mass m_e \[kg\], the `m` of eqs. (4)-(7), a point mass at O_e.
    pub effector_mass: f64,
    /// End-effector inertia J_e [kg m^2] (full model only).
    pub effector_inertia: f64,
    /// Lateral offset r of the arm base plate from the c.g. \[m\] (r_b = [r, 0]).
    pub r: f64,
    /// Vertical offset h of the arm base plate below the c.g. \[m\] (h_b = [0, -h]).
    pub h: f64,
    /// Distance c from the c.g. to the flap force application point \[m\] (c_b = [0, -c]).
    pub c: f64,
    /// Diagonal of the viscous friction matrix D, order of q [N s/m, N m s].
    pub damping: [f64; 5],
}

impl PlantParams {
    /// Table I of the paper, with the contract's defaults for the quantities it does not list.
    pub const TABLE_I: Self = Self {
        gravity: 9.81,
        uav_mass: 1.8,
        uav_inertia: 0.019,
        link_mass: 0.01,
        link_inertia: 1e-4,
        effector_mass: 0.1,
        effector_inertia: 1e-4,
        r: 0.15,
        h: 0.0,
        c: 0.2,
        damping: [0.0; 5],
    };

    /// Total mass M + m_m + m_e \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.uav_mass + self.link_mass + self.effector_mass
    }

    /// Every value outside its allowed range, in field order: masses and `c` > 0, `uav_inertia`
    /// > 0, the other inertias, `link_mass`, gravity and damping >= 0, offsets finite.
    pub fn problems(&self, report: &mut impl FnMut(Problem)) {
        non_negative("gravity", None, self.gravity, report);
        positive("uav_mass", None, self.uav_mass, report);
        positive("uav_inertia", None, self.uav_inertia, report);
        non_negative("link_mass", None, self.link_mass, report);
        non_negative("link_inertia", None, self.link_inertia, report);
        positive("effector_mass", None, self.effector_mass, report);
        non_negative("effector_inertia", None, self.effector_inertia, report);
        finite("r", None, self.r, report);
        finite("h", None, self.h, report);
        positive("c", None, self.c, report);
        for (i, d) in self.damping.iter().enumerate() {
            non_negative("damping", Some(i), *d, report);
        }
    }
}

macro_rules! builder {
    ($t:ty { $($with:ident => $field:ident: $ty:ty),* $(,)? }) => {
        impl $t {
            $(
                #[doc = concat!("This value with `", stringify!($field), "` replaced.")]
                #[must_use]
                pub const fn $with(mut self, $field: $ty) -> Self {
                    self.$field = $field;
                    self
                }
            )*
        }
    };
}

builder!(PlantParams {
    with_gravity => gravity: f64,
    with_uav_mass => uav_mass: f64,
    with_uav_inertia => uav_inertia: f64,
    with_link_mass => link_mass: f64,
    with_link_inertia => link_inertia: f64,
    with_effector_mass => effector_mass: f64,
    with_effector_inertia => effector_inertia: f64,
    with_r => r: f64,
    with_h => h: f64,
    with_c => c: f64,
    with_damping => damping: [f64; 5],
});

builder!(ActuatorLimits {
    with_thrust => thrust: Range,
    with_flap => flap: Range,
    with_f_m => f_m: Range,
    with_f_e => f_e: Range,
});

/// The offending value of a [`Problem`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ProblemValue {
    /// A number.
    Number(f64),
    /// A range `[lo, hi]`.
    Range(f64, f64),
}

impl core::fmt::Display for ProblemValue {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ProblemValue::Number(x) => write!(f, "{x}"),
            ProblemValue::Range(lo, hi) => write!(f, "[{lo}, {hi}]"),
        }
    }
}

/// One parameter outside its allowed range (no allocation: the caller adds its key prefix).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Problem {
    /// Field name, e.g. `uav_mass` (the scenario-file key).
    pub key: &'static str,
    /// Element of an array field, e.g. `Some(2)` for `damping[2]`.
    pub index: Option<usize>,
    /// The value.
    pub value: ProblemValue,
    /// What is allowed.
    pub allowed: &'static str,
}

/// What [`finite`] allows.
pub const FINITE: &str = "a finite number";
/// What [`positive`] allows.
pub const POSITIVE: &str = "a number > 0";
/// What [`non_negative`] allows.
pub const NON_NEGATIVE: &str = "a number >= 0";
/// What [`Range::problems`] allows of the bounds' order.
pub const ORDERED: &str = "a range [lo, hi] with lo <= hi (reversed?)";

/// Report `x` unless it is finite; returns whether it is.
pub fn finite(key: &'static str, index: Option<usize>, x: f64, report: &mut impl FnMut(Problem)) -> bool {
    if x.is_finite() {
        return true;
    }
    report(Problem { key, index, value: ProblemValue::Number(x), allowed: FINITE });
    false
}

/// Report `x` unless it is finite and > 0.
pub fn positive(key: &'static str, index: Option<usize>, x: f64, report: &mut impl FnMut(Problem)) {
    if finite(key, index, x, report) && x <= 0.0 {
        report(Problem { key, index, value: ProblemValue::Number(x), allowed: POSITIVE });
    }
}

/// Report `x` unless it is finite and >= 0.
pub fn non_negative(key: &'static str, index: Option<usize>, x: f64, report: &mut impl FnMut(Problem)) {
    if finite(key, index, x, report) && x < 0.0 {
        report(Problem { key, index, value: ProblemValue::Number(x), allowed: NON_NEGATIVE });
    }
}

impl Default for PlantParams {
    fn default() -> Self {
        Self::TABLE_I
    }
}

/// A closed actuator range `[lo, hi]`; with the `serde` feature, written as the array `[lo, hi]`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(from = "[f64; 2]", into = "[f64; 2]"))]
pub struct Range {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Range {
    /// A range `[lo, hi]`.
    pub const fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }
    /// Clamp `v` into the range; reports whether it was clamped.
    #[inline]
    pub fn clamp(&self, v: f64) -> (f64, bool) {
        if v < self.lo {
            (self.lo, true)
        } else if v > self.hi {
            (self.hi, true)
        } else {
            (v, false)
        }
    }
    /// Whether `v` lies inside the range.
    pub fn contains(&self, v: f64) -> bool {
        self.lo <= v && v <= self.hi
    }
    /// Non-finite bounds (as `key[0]`, `key[1]`), then reversed bounds (as `key`).
    pub fn problems(&self, key: &'static str, report: &mut impl FnMut(Problem)) {
        if finite(key, Some(0), self.lo, report) & finite(key, Some(1), self.hi, report) && self.lo > self.hi {
            report(Problem { key, index: None, value: ProblemValue::Range(self.lo, self.hi), allowed: ORDERED });
        }
    }
}

impl From<[f64; 2]> for Range {
    fn from(r: [f64; 2]) -> Self {
        Self::new(r[0], r[1])
    }
}

impl From<Range> for [f64; 2] {
    fn from(r: Range) -> Self {
        [r.lo, r.hi]
    }
}

/// Actuator ranges of Table I: every commanded input is clamped to these. With the `serde`
/// feature, the field names are the range keys of `[actuators]` (each defaulting to Table I).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ActuatorLimits {
    /// Thrust range T_sat \[N\].
    pub thrust: Range,
    /// Flap force range F_sat \[N\].
    pub flap: Range,
    /// Joint force range f_m^sat \[N\].
    pub f_m: Range,
    /// Joint force range f_e^sat \[N\].
    pub f_e: Range,
}

impl ActuatorLimits {
    /// Table I: T in [0, 30] N, F in [-3, 3] N, f_m, f_e in [-7, 7] N.
    pub const TABLE_I: Self = Self {
        thrust: Range::new(0.0, 30.0),
        flap: Range::new(-3.0, 3.0),
        f_m: Range::new(-7.0, 7.0),
        f_e: Range::new(-7.0, 7.0),
    };

    /// Every range with a non-finite or reversed bound, in field order.
    pub fn problems(&self, report: &mut impl FnMut(Problem)) {
        self.thrust.problems("thrust", report);
        self.flap.problems("flap", report);
        self.f_m.problems("f_m", report);
        self.f_e.problems("f_e", report);
    }
}

impl Default for ActuatorLimits {
    fn default() -> Self {
        Self::TABLE_I
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builders_replace_one_field_and_problems_name_the_field() {
        let p = PlantParams::TABLE_I.with_effector_mass(0.2).with_damping([0.0, -1.0, 0.0, 0.0, 0.0]);
        assert_eq!(p, PlantParams { effector_mass: 0.2, damping: [0.0, -1.0, 0.0, 0.0, 0.0], ..PlantParams::TABLE_I });
        let mut found = None;
        p.problems(&mut |q| found = Some(q));
        assert_eq!(
            found,
            Some(Problem { key: "damping", index: Some(1), value: ProblemValue::Number(-1.0), allowed: NON_NEGATIVE })
        );
        let a = ActuatorLimits::TABLE_I.with_f_e(Range::new(7.0, -7.0));
        let mut all = [None; 2];
        let mut n = 0;
        a.problems(&mut |q| {
            all[n] = Some(q);
            n += 1;
        });
        assert_eq!(n, 1);
        assert_eq!(all[0].map(|q| (q.key, q.index, q.value)), Some(("f_e", None, ProblemValue::Range(7.0, -7.0))));
        let mut none = true;
        PlantParams::default().problems(&mut |_| none = false);
        ActuatorLimits::default().problems(&mut |_| none = false);
        assert!(none, "Table I is valid");
    }
}
