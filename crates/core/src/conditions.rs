//! The paper's design conditions as pure functions: conditions (10) on the star gains, conditions
//! (23) of Prop. 3 (with the search of the interval of v_lower), the force bound of Prop. 1 and the
//! bound of Prop. 2 against the actuator ranges, and a priori guarantees of assumption (15).
//!
//! Everything here is `no_std` and allocation-free: inputs are a [`DesignInputs`], the answer a
//! [`DesignReport`] of plain numbers, and [`DesignReport::conditions`] lists every inequality as a
//! fixed array of [`Condition`]s with its margin (ratio and difference), for tables and JSON.
//!
//! These are *sufficient* conditions for the paper's propositions, not necessary ones: a gain set
//! that fails them may still work (the paper's own Table II fails (23); its experiment worked).
//!
//! ## What is exact and what is a bound
//! - `|[dd_e*, dd_m*]|_inf` is bounded by the hypot of the two joints' peak accelerations
//!   ([`crate::reference::Reference::arm_accel_bound`]); the true sup of the vector norm can be
//!   smaller when the two peaks happen at different instants, so the conditions that use it
//!   (Prop. 1's bound, the second inequality of (23)) are conservative, never optimistic.
//! - The peak accelerations and jerks of constants, sines and knot lists are exact
//!   ([`crate::reference::Signal::max_abs_d2`], [`crate::reference::Signal::max_abs_d3`]).
//! - M is the UAV mass (`uav_mass`) and m the end-effector mass (`effector_mass`), as in the
//!   paper's eqs. (4)-(7) and the scenario contract; the link mass m_m does not enter.

use crate::params::{ActuatorLimits, Range};
use crate::reference::Reference;
use core::f64::consts::SQRT_2;

/// The star gains `k_1*, k_2*, lambda_1*, lambda_2*` of eqs. (9)-(10) and (18).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StarGains {
    /// k_1* [1/s]
    pub k1: f64,
    /// k_2* [1/s per unit mass]
    pub k2: f64,
    /// lambda_1* [m/s]
    pub lambda1: f64,
    /// lambda_2* \[N\]
    pub lambda2: f64,
}

impl StarGains {
    /// Table II: `(k_1*, k_2*) = (1, 150)`, `(lambda_1*, lambda_2*) = (5, 150)`.
    pub const TABLE_II: Self = Self { k1: 1.0, k2: 150.0, lambda1: 5.0, lambda2: 150.0 };
}

/// How the two sides of an inequality compare.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Relation {
    /// `value < limit`
    Lt,
    /// `value <= limit`
    Le,
}

impl Relation {
    /// The symbol, in ASCII.
    pub fn symbol(self) -> &'static str {
        match self {
            Relation::Lt => "<",
            Relation::Le => "<=",
        }
    }
}

/// One inequality `value (< or <=) limit`, with its margins. Every condition is written so that
/// a larger limit or a smaller value is safer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inequality {
    /// Left-hand side (what the gains produce).
    pub value: f64,
    /// Right-hand side (what is allowed).
    pub limit: f64,
    /// Strict or not.
    pub relation: Relation,
}

impl Inequality {
    /// `value < limit`.
    pub const fn lt(value: f64, limit: f64) -> Self {
        Self { value, limit, relation: Relation::Lt }
    }
    /// `value <= limit`.
    pub const fn le(value: f64, limit: f64) -> Self {
        Self { value, limit, relation: Relation::Le }
    }
    /// Whether it holds (false if either side is NaN).
    pub fn holds(&self) -> bool {
        match self.relation {
            Relation::Lt => self.value < self.limit,
            Relation::Le => self.value <= self.limit,
        }
    }
    /// Margin as a ratio `limit / value` (> 1: holds with room; +inf when the value is 0 and the
    /// limit positive). NaN when a side is negative or the limit is 0: a ratio means nothing then
    /// (use [`Inequality::difference`]).
    pub fn ratio(&self) -> f64 {
        if self.value >= 0.0 && self.limit > 0.0 {
            self.limit / self.value
        } else {
            f64::NAN
        }
    }
    /// Margin as a difference `limit - value` (positive: holds with that much room; negative:
    /// fails by that much), in the unit of the two sides.
    pub fn difference(&self) -> f64 {
        self.limit - self.value
    }
}

/// Conditions (10) on the star gains (Sec. III-B; they involve neither epsilon nor the masses).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conditions10 {
    /// `lambda_2*/k_2* < lambda_1*/4`.
    pub first: Inequality,
    /// `4 k_1* lambda_1* < lambda_2*/4`.
    pub second: Inequality,
    /// `6 k_1*/k_2* < 1/24`.
    pub third: Inequality,
}

impl Conditions10 {
    /// Whether all three hold.
    pub fn holds(&self) -> bool {
        self.first.holds() && self.second.holds() && self.third.holds()
    }
}

/// Conditions (10) for a set of star gains.
pub fn conditions_10(g: &StarGains) -> Conditions10 {
    Conditions10 {
        first: Inequality::lt(g.lambda2 / g.k2, g.lambda1 / 4.0),
        second: Inequality::lt(4.0 * g.k1 * g.lambda1, g.lambda2 / 4.0),
        third: Inequality::lt(6.0 * g.k1 / g.k2, 1.0 / 24.0),
    }
}

/// Peak derivatives of the arm references, the quantities `D-bar*`, `D-bar_e*` of (23).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferenceBounds {
    /// `|dd_e*|_inf` [m/s^2]
    pub dd_e: f64,
    /// `|dd_m*|_inf` [m/s^2]
    pub dd_m: f64,
    /// `|d_e*^(3)|_inf` [m/s^3]
    pub ddd_e: f64,
    /// `|d_m*^(3)|_inf` [m/s^3] (not in (23), reported for completeness)
    pub ddd_m: f64,
    /// Whether x* and y* are constant (Prop. 3 regulates constant set points).
    pub position_constant: bool,
}

impl ReferenceBounds {
    /// Measured from the reference signals (exact peaks of each signal, see the module docs).
    pub fn of(r: &Reference<'_>) -> Self {
        Self {
            dd_e: r.d_e.max_abs_d2(),
            dd_m: r.d_m.max_abs_d2(),
            ddd_e: r.d_e.max_abs_d3(),
            ddd_m: r.d_m.max_abs_d3(),
            position_constant: r.x.is_constant() && r.y.is_constant(),
        }
    }
    /// Upper bound on `|[dd_e*, dd_m*]|_inf`: `hypot(|dd_e*|_inf, |dd_m*|_inf)` [m/s^2].
    pub fn accel_bound(&self) -> f64 {
        libm::hypot(self.dd_e, self.dd_m)
    }
}

/// Everything the design conditions depend on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignInputs {
    /// UAV mass M \[kg\] (`plant.uav_mass`).
    pub uav_mass: f64,
    /// End-effector mass m \[kg\] (`plant.effector_mass`).
    pub effector_mass: f64,
    /// Gravity g [m/s^2].
    pub gravity: f64,
    /// Star gains (shared by the arm and position loops, eqs. 9 and 18).
    pub gains: StarGains,
    /// Position-loop scaling epsilon, eq. (18).
    pub epsilon: f64,
    /// Arm-loop scaling epsilon_m, eq. (9).
    pub epsilon_m: f64,
    /// Actuator ranges.
    pub limits: ActuatorLimits,
    /// Peak derivatives of the arm references.
    pub references: ReferenceBounds,
}

/// Conditions (23) of Prop. 3: the search of `v_lower` in `(m g, M g)` with
/// `sqrt2 lambda2* eps <= M g - v_lower` and `m g + m |dd*|_inf + sqrt2 lambda2* eps_m <= v_lower`,
/// i.e. `v_lower` in `[lower, upper] ∩ (m g, M g)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conditions23 {
    /// `lower = m g + m |dd*|_inf + sqrt2 lambda2* eps_m` \[N\] (the second inequality).
    pub lower: f64,
    /// `upper = M g - sqrt2 lambda2* eps` \[N\] (the first inequality).
    pub upper: f64,
    /// `m g` \[N\], the open lower end.
    pub mg: f64,
    /// `M g` \[N\], the open upper end.
    pub big_mg: f64,
    /// Position-loop term `sqrt2 lambda2* eps` \[N\] (= Prop. 2's bound on |kappa|).
    pub position_term: f64,
    /// Arm-loop term `sqrt2 lambda2* eps_m` \[N\].
    pub arm_term: f64,
    /// `|[dd_e*, dd_m*]|_inf` used (an upper bound) [m/s^2].
    pub accel: f64,
    /// Both inequalities together (`lower <= upper`):
    /// `sqrt2 lambda2* (eps + eps_m) <= (M - m) g - m |dd*|_inf` \[N\].
    pub together: Inequality,
    /// The first alone inside the open interval (`upper > m g`): `sqrt2 lambda2* eps < (M - m) g` \[N\].
    pub position_alone: Inequality,
    /// The second alone inside the open interval (`lower < M g`):
    /// `m |dd*|_inf + sqrt2 lambda2* eps_m < (M - m) g` \[N\].
    pub arm_alone: Inequality,
    /// `m < M`: the interval `(m g, M g)` is not empty.
    pub masses: Inequality,
    /// Largest epsilon that satisfies (23) with the scenario's epsilon_m (<= 0: none does).
    pub max_epsilon: f64,
    /// Largest epsilon_m that satisfies (23) with the scenario's epsilon (<= 0: none does).
    pub max_epsilon_m: f64,
    /// Largest epsilon = epsilon_m that satisfies (23) (<= 0: none does).
    pub max_equal_epsilon: f64,
    /// Largest epsilon + epsilon_m that satisfies (23).
    pub max_sum: f64,
}

impl Conditions23 {
    /// Whether some `v_lower` satisfies both inequalities inside `(m g, M g)`.
    pub fn feasible(&self) -> bool {
        self.together.holds() && self.position_alone.holds() && self.arm_alone.holds() && self.masses.holds()
    }
    /// The admissible closed interval of `v_lower` (`[lower, upper]`; with positive eps, eps_m
    /// it lies inside the open `(m g, M g)`), or `None` when (23) is infeasible.
    pub fn interval(&self) -> Option<(f64, f64)> {
        self.feasible().then_some((self.lower.max(self.mg), self.upper.min(self.big_mg)))
    }
}

/// Conditions (23) for given masses, gains, scalings and reference acceleration bound.
pub fn conditions_23(i: &DesignInputs) -> Conditions23 {
    let (big_m, m, g) = (i.uav_mass, i.effector_mass, i.gravity);
    let s = SQRT_2 * i.gains.lambda2;
    let accel = i.references.accel_bound();
    let (mg, big_mg) = (m * g, big_m * g);
    let position_term = s * i.epsilon;
    let arm_term = s * i.epsilon_m;
    let lower = mg + m * accel + arm_term;
    let upper = big_mg - position_term;
    let budget = (big_m - m) * g - m * accel;
    Conditions23 {
        lower,
        upper,
        mg,
        big_mg,
        position_term,
        arm_term,
        accel,
        together: Inequality::le(position_term + arm_term, budget),
        position_alone: Inequality::lt(position_term, (big_m - m) * g),
        arm_alone: Inequality::lt(m * accel + arm_term, (big_m - m) * g),
        masses: Inequality::lt(m, big_m),
        max_epsilon: (budget - arm_term) / s,
        max_epsilon_m: (budget - position_term) / s,
        max_equal_epsilon: budget / (2.0 * s),
        max_sum: budget / s,
    }
}

/// Prop. 1's bound on the arm forces against the f_e, f_m actuator ranges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prop1Check {
    /// `B = m g + m |dd*|_inf + sqrt2 lambda2* eps_m` \[N\], the bound on `|[f_e, f_m]|_inf`
    /// commanded by eq. (7) (whatever f_c is).
    pub bound: f64,
    /// `B <= min(-lo, hi)` of the f_e range: the clamp of f_e never acts.
    pub within_f_e: Inequality,
    /// `B <= min(-lo, hi)` of the f_m range.
    pub within_f_m: Inequality,
    /// Sharper per-component bound `|f_e| <= m g + m |dd_e*|_inf + lambda2* eps_m` \[N\]
    /// (`R^T [0, m g]` has components of size at most m g; sigma is componentwise).
    pub component_f_e: f64,
    /// Per-component bound `|f_m| <= m g + m |dd_m*|_inf + lambda2* eps_m` \[N\].
    pub component_f_m: f64,
}

/// Largest symmetric magnitude a range holds: `min(-lo, hi)` (negative if 0 is outside it).
pub(crate) fn symmetric_room(r: Range) -> f64 {
    (-r.lo).min(r.hi)
}

/// Largest magnitude a range allows: `max(|lo|, |hi|)`.
pub(crate) fn largest_magnitude(r: Range) -> f64 {
    libm::fabs(r.lo).max(libm::fabs(r.hi))
}

/// Prop. 1's force bound against the actuator ranges of f_e, f_m.
pub fn prop1_check(i: &DesignInputs) -> Prop1Check {
    let m = i.effector_mass;
    let lambda2_m = i.epsilon_m * i.gains.lambda2;
    let bound = m * i.gravity + m * i.references.accel_bound() + SQRT_2 * lambda2_m;
    Prop1Check {
        bound,
        within_f_e: Inequality::le(bound, symmetric_room(i.limits.f_e)),
        within_f_m: Inequality::le(bound, symmetric_room(i.limits.f_m)),
        component_f_e: m * i.gravity + m * i.references.dd_e + lambda2_m,
        component_f_m: m * i.gravity + m * i.references.dd_m + lambda2_m,
    }
}

/// Prop. 2's bound `|kappa| <= sqrt2 lambda2* eps` against the thrust range: `M g +- that` (the
/// thrust a hovering UAV needs plus or minus the largest position correction) inside `[T_lo, T_hi]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prop2Check {
    /// `sqrt2 lambda2* eps` \[N\].
    pub kappa_bound: f64,
    /// `M g + sqrt2 lambda2* eps <= T_hi` \[N\].
    pub upper: Inequality,
    /// `T_lo <= M g - sqrt2 lambda2* eps` \[N\].
    pub lower: Inequality,
}

/// Prop. 2's bound against the thrust range.
pub fn prop2_check(i: &DesignInputs) -> Prop2Check {
    let kappa_bound = SQRT_2 * i.gains.lambda2 * i.epsilon;
    let big_mg = i.uav_mass * i.gravity;
    Prop2Check {
        kappa_bound,
        upper: Inequality::le(big_mg + kappa_bound, i.limits.thrust.hi),
        lower: Inequality::le(i.limits.thrust.lo, big_mg - kappa_bound),
    }
}

/// Whether the gains guarantee assumption (15) a priori (before any run).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Assumption15Check {
    /// `lambda_2 = eps lambda2* < M g`: then `v_c,y = M g - kappa_y >= M g - lambda_2 > 0`
    /// (sigma is componentwise), so `|v_c| > 0`. (Sharper than `sqrt2 lambda2* eps < M g`.)
    pub vc_nonzero: Inequality,
    /// `|f_e|max < M g - lambda_2`: then `|v_c| > |f_e|`, so `|T_c - f_m| = sqrt(|v_c|^2 - f_e^2) > 0`
    /// and eq. (16)'s root is never clipped. `|f_e|max` is the smaller of the f_e actuator
    /// range's largest magnitude and the per-component bound of Prop. 1 \[N\].
    pub vc_above_fe: Inequality,
    /// `M g - lambda_2` \[N\], the smallest |v_c| the position law can produce (when positive).
    pub min_vc: f64,
    /// `|f_e|max` \[N\].
    pub max_f_e: f64,
}

/// A priori guarantees of assumption (15).
pub fn assumption_15_check(i: &DesignInputs) -> Assumption15Check {
    let lambda2 = i.epsilon * i.gains.lambda2;
    let big_mg = i.uav_mass * i.gravity;
    let min_vc = big_mg - lambda2;
    let max_f_e = largest_magnitude(i.limits.f_e).min(prop1_check(i).component_f_e);
    Assumption15Check {
        vc_nonzero: Inequality::lt(lambda2, big_mg),
        vc_above_fe: Inequality::lt(max_f_e, min_vc),
        min_vc,
        max_f_e,
    }
}

/// Which group of the report a condition belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// Conditions (10) on the star gains.
    Eq10,
    /// Conditions (23) of Prop. 3.
    Eq23,
    /// Prop. 1's force bound against the arm actuators.
    Prop1,
    /// Prop. 2's bound against the thrust range.
    Prop2,
    /// Assumption (15), a priori.
    Eq15,
}

impl Group {
    /// Short label as in the paper.
    pub fn label(self) -> &'static str {
        match self {
            Group::Eq10 => "(10)",
            Group::Eq23 => "(23)",
            Group::Prop1 => "Prop. 1",
            Group::Prop2 => "Prop. 2",
            Group::Eq15 => "(15)",
        }
    }
}

/// One named condition with its inequality.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Condition {
    /// Stable identifier (for JSON and tests), e.g. `"eq10_1"`, `"eq23_together"`.
    pub id: &'static str,
    /// Group.
    pub group: Group,
    /// What it is about, in words.
    pub name: &'static str,
    /// The inequality, in ASCII.
    pub equation: &'static str,
    /// Unit of both sides (`""` when dimensionless).
    pub unit: &'static str,
    /// The numbers.
    pub inequality: Inequality,
}

/// Number of conditions in [`DesignReport::conditions`].
pub const CONDITION_COUNT: usize = 12;

/// Every design condition for one scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignReport {
    /// The inputs.
    pub inputs: DesignInputs,
    /// Conditions (10).
    pub eq10: Conditions10,
    /// Conditions (23).
    pub eq23: Conditions23,
    /// Prop. 1 against the arm actuators.
    pub prop1: Prop1Check,
    /// Prop. 2 against the thrust range.
    pub prop2: Prop2Check,
    /// Assumption (15), a priori.
    pub eq15: Assumption15Check,
}

/// Evaluate every design condition.
pub fn check_design(inputs: &DesignInputs) -> DesignReport {
    DesignReport {
        inputs: *inputs,
        eq10: conditions_10(&inputs.gains),
        eq23: conditions_23(inputs),
        prop1: prop1_check(inputs),
        prop2: prop2_check(inputs),
        eq15: assumption_15_check(inputs),
    }
}

/// The thrust's rows of every family's report, `[prop2_upper, prop2_lower, eq15_vc]`: Prop. 2's
/// headroom and floor and (15)'s `|v_c| > 0`, with the family's inequalities and their equations
/// in the same order (the planar `sqrt2`, the 3-D `sqrt3` and `lambda2*_z`).
pub(crate) fn thrust_conditions(inequalities: [Inequality; 3], equations: [&'static str; 3]) -> [Condition; 3] {
    const ROWS: [(&str, Group, &str); 3] = [
        ("prop2_upper", Group::Prop2, "thrust headroom"),
        ("prop2_lower", Group::Prop2, "thrust floor"),
        ("eq15_vc", Group::Eq15, "|v_c| > 0"),
    ];
    core::array::from_fn(|i| {
        let (id, group, name) = ROWS[i];
        Condition { id, group, name, equation: equations[i], unit: "N", inequality: inequalities[i] }
    })
}

impl DesignReport {
    /// Every condition, in the order of the report.
    pub fn conditions(&self) -> [Condition; CONDITION_COUNT] {
        let c = |id, group, name, equation, unit, inequality| Condition { id, group, name, equation, unit, inequality };
        let [upper, lower, vc] = thrust_conditions(
            [self.prop2.upper, self.prop2.lower, self.eq15.vc_nonzero],
            ["M g + sqrt2 lambda2* eps <= T max", "T min <= M g - sqrt2 lambda2* eps", "eps lambda2* < M g"],
        );
        [
            c("eq10_1", Group::Eq10, "outer vs inner level", "lambda2*/k2* < lambda1*/4", "", self.eq10.first),
            c("eq10_2", Group::Eq10, "inner gain", "4 k1* lambda1* < lambda2*/4", "", self.eq10.second),
            c("eq10_3", Group::Eq10, "gain ratio", "6 k1*/k2* < 1/24", "", self.eq10.third),
            c(
                "eq23_together",
                Group::Eq23,
                "v_lower exists",
                "sqrt2 lambda2* (eps + eps_m) <= (M - m) g - m |dd*|",
                "N",
                self.eq23.together,
            ),
            c(
                "eq23_position",
                Group::Eq23,
                "1st alone: v_lower > m g",
                "sqrt2 lambda2* eps < (M - m) g",
                "N",
                self.eq23.position_alone,
            ),
            c(
                "eq23_arm",
                Group::Eq23,
                "2nd alone: v_lower < M g",
                "m |dd*| + sqrt2 lambda2* eps_m < (M - m) g",
                "N",
                self.eq23.arm_alone,
            ),
            c(
                "prop1_f_e",
                Group::Prop1,
                "force bound in f_e range",
                "m g + m |dd*| + sqrt2 lambda2* eps_m <= f_e max",
                "N",
                self.prop1.within_f_e,
            ),
            c(
                "prop1_f_m",
                Group::Prop1,
                "force bound in f_m range",
                "m g + m |dd*| + sqrt2 lambda2* eps_m <= f_m max",
                "N",
                self.prop1.within_f_m,
            ),
            upper,
            lower,
            vc,
            c(
                "eq15_fe",
                Group::Eq15,
                "|T_c - f_m| > 0 (|v_c| > |f_e|)",
                "|f_e| max < M g - eps lambda2*",
                "N",
                self.eq15.vc_above_fe,
            ),
        ]
    }

    /// Whether every condition holds.
    pub fn all_hold(&self) -> bool {
        self.conditions().iter().all(|c| c.inequality.holds()) && self.eq23.masses.holds()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::PlantParams;
    use approx::assert_relative_eq;

    fn table_ii(eps: f64, eps_m: f64, accel: (f64, f64)) -> DesignInputs {
        let p = PlantParams::TABLE_I;
        DesignInputs {
            uav_mass: p.uav_mass,
            effector_mass: p.effector_mass,
            gravity: p.gravity,
            gains: StarGains::TABLE_II,
            epsilon: eps,
            epsilon_m: eps_m,
            limits: ActuatorLimits::TABLE_I,
            references: ReferenceBounds { dd_e: accel.0, dd_m: accel.1, ..ReferenceBounds::default() },
        }
    }

    #[test]
    fn table_ii_satisfies_conditions_10_with_the_notes_margins() {
        let c = conditions_10(&StarGains::TABLE_II);
        assert!(c.holds());
        // docs/paper-notes.md: margins 1.25x, 1.875x, 1.04x
        assert_relative_eq!(c.first.ratio(), 1.25, epsilon = 1e-12); // 1 < 1.25
        assert_relative_eq!(c.second.ratio(), 1.875, epsilon = 1e-12); // 20 < 37.5
        assert_relative_eq!(c.third.ratio(), 25.0 / 24.0, epsilon = 1e-12); // 0.04 < 0.041667
        assert_relative_eq!(c.first.difference(), 0.25, epsilon = 1e-12);
        assert_relative_eq!(c.second.difference(), 17.5, epsilon = 1e-12);
        // a violating set fails the right inequality
        let bad = conditions_10(&StarGains { k1: 2.0, ..StarGains::TABLE_II });
        assert!(bad.first.holds() && !bad.second.holds() && !bad.third.holds());
    }

    #[test]
    fn table_ii_cannot_satisfy_conditions_23() {
        let c = conditions_23(&table_ii(0.1, 0.05, (0.0, 0.0)));
        assert!(!c.feasible());
        assert_eq!(c.interval(), None);
        // docs/paper-notes.md: 31.8 N against 16.7 N; eps + eps_m <= 0.0786 for the Table I masses
        assert_relative_eq!(c.together.value, 2f64.sqrt() * 150.0 * 0.15, epsilon = 1e-12);
        assert!((c.together.value - 31.8).abs() < 0.05, "{}", c.together.value);
        assert_relative_eq!(c.together.limit, 1.7 * 9.81, epsilon = 1e-12);
        assert!((c.together.limit - 16.7).abs() < 0.05);
        assert!((c.max_sum - 0.0786).abs() < 5e-5, "{}", c.max_sum);
        assert_relative_eq!(c.max_equal_epsilon, c.max_sum / 2.0, epsilon = 1e-15);
        // the position term alone (21.2 N) already exceeds (M - m) g: v_lower would be below m g
        assert!(!c.position_alone.holds());
        assert!(c.arm_alone.holds());
        assert_relative_eq!(c.upper, 1.8 * 9.81 - 2f64.sqrt() * 15.0, epsilon = 1e-12);
        assert_relative_eq!(c.lower, 0.1 * 9.81 + 2f64.sqrt() * 7.5, epsilon = 1e-12);
        // the largest eps for eps_m = 0.05, and the largest eps_m for eps = 0.1 (none)
        assert_relative_eq!(c.max_epsilon, c.max_sum - 0.05, epsilon = 1e-12);
        assert!(c.max_epsilon_m < 0.0);
    }

    #[test]
    fn small_scalings_make_23_feasible_and_the_edges_are_exact() {
        let c = conditions_23(&table_ii(0.04, 0.025, (0.0, 0.0)));
        assert!(c.feasible());
        let (lo, hi) = c.interval().unwrap();
        assert_relative_eq!(lo, 0.981 + 2f64.sqrt() * 150.0 * 0.025, epsilon = 1e-12);
        assert_relative_eq!(hi, 17.658 - 2f64.sqrt() * 150.0 * 0.04, epsilon = 1e-12);
        assert!(c.mg < lo && hi < c.big_mg);
        // at the largest eps the interval closes to one point, just beyond it is empty
        let at = conditions_23(&table_ii(c.max_epsilon, 0.025, (0.0, 0.0)));
        assert_relative_eq!(at.lower, at.upper, epsilon = 1e-12);
        assert!(!conditions_23(&table_ii(c.max_epsilon * (1.0 + 1e-9), 0.025, (0.0, 0.0))).feasible());
        assert!(conditions_23(&table_ii(c.max_epsilon * (1.0 - 1e-9), 0.025, (0.0, 0.0))).feasible());
        let e = c.max_equal_epsilon;
        assert!(conditions_23(&table_ii(e * (1.0 - 1e-9), e * (1.0 - 1e-9), (0.0, 0.0))).feasible());
        assert!(!conditions_23(&table_ii(e * (1.0 + 1e-9), e * (1.0 + 1e-9), (0.0, 0.0))).feasible());
    }

    #[test]
    fn reference_accelerations_shrink_the_budget_through_the_hypot_bound() {
        // dd_e 3, dd_m 4 m/s^2: |dd*| <= 5, m |dd*| = 0.5 N off the budget
        let c = conditions_23(&table_ii(0.02, 0.02, (3.0, 4.0)));
        assert_relative_eq!(c.accel, 5.0, epsilon = 1e-15);
        assert_relative_eq!(c.together.limit, 1.7 * 9.81 - 0.5, epsilon = 1e-12);
        assert_relative_eq!(c.lower, 0.981 + 0.5 + 2f64.sqrt() * 3.0, epsilon = 1e-12);
        let p = prop1_check(&table_ii(0.02, 0.02, (3.0, 4.0)));
        assert_relative_eq!(p.bound, 0.981 + 0.5 + 2f64.sqrt() * 3.0, epsilon = 1e-12);
        assert_relative_eq!(p.component_f_e, 0.981 + 0.3 + 3.0, epsilon = 1e-12);
        assert_relative_eq!(p.component_f_m, 0.981 + 0.4 + 3.0, epsilon = 1e-12);
    }

    #[test]
    fn prop1_prop2_and_15_for_table_ii_and_a_small_set() {
        let r = check_design(&table_ii(0.1, 0.05, (0.0, 0.0)));
        // B = 0.981 + 10.61 = 11.59 N > 7 N: the clamps bound the arm forces
        assert_relative_eq!(r.prop1.bound, 0.981 + 2f64.sqrt() * 7.5, epsilon = 1e-12);
        assert!(!r.prop1.within_f_e.holds() && !r.prop1.within_f_m.holds());
        // M g +- 21.2 N = [-3.55, 38.87] N is not inside [0, 30] N
        assert!(!r.prop2.upper.holds() && !r.prop2.lower.holds());
        // lambda_2 = 15 < 17.66: |v_c| >= 2.66 N > 0, but |f_e| may reach 7 N
        assert!(r.eq15.vc_nonzero.holds());
        assert_relative_eq!(r.eq15.min_vc, 1.8 * 9.81 - 15.0, epsilon = 1e-12);
        assert_relative_eq!(r.eq15.max_f_e, 7.0, epsilon = 1e-12);
        assert!(!r.eq15.vc_above_fe.holds());
        assert!(r.eq10.holds() && !r.all_hold());

        let r = check_design(&table_ii(0.04, 0.025, (0.0, 0.0)));
        for c in r.conditions() {
            assert!(c.inequality.holds(), "{} fails: {:?}", c.id, c.inequality);
        }
        assert!(r.all_hold());
        assert_relative_eq!(r.eq15.max_f_e, 0.981 + 3.75, epsilon = 1e-12);
    }

    #[test]
    fn conditions_list_covers_every_check() {
        let r = check_design(&table_ii(0.1, 0.05, (0.0, 0.0)));
        let list = r.conditions();
        let failing = list.iter().filter(|c| !c.inequality.holds()).count();
        // (23) x2, Prop. 1 x2, Prop. 2 x2, (15) |v_c| > |f_e|
        assert_eq!(failing, 7);
        for (i, a) in list.iter().enumerate() {
            assert!(list[i + 1..].iter().all(|b| b.id != a.id), "duplicate id {}", a.id);
        }
    }
}

/// The attitude loop (20)-(22) as it is implemented: sampled with period T and zero-order hold on
/// the design model's pitch dynamics `J theta'' = tau` (eq. 6 with the feed-forward cancelling the
/// arm torque). Not one of the paper's conditions, which are for the continuous-time law; this
/// is the one Table II's printed gains fail (docs/paper-notes.md: k_P k_D = 270 N m s on J ~ 0.02 needs a
/// rate above ~7 kHz).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledAttitude {
    /// Spectral radius of the sampled closed loop at the scenario's rate (< 1: stable).
    pub spectral_radius: f64,
    /// The lowest controller rate \[Hz\] at which the sampled loop is stable (NaN if none <= 1 MHz).
    pub min_rate: f64,
}

impl SampledAttitude {
    /// Whether the sampled loop is stable at the scenario's rate.
    pub fn stable(&self) -> bool {
        self.spectral_radius < 1.0
    }
}

/// Spectral radius of `A - B K` for `theta'' = tau / J`, ZOH period `t`, `tau = -k_P(theta + k_D theta')`:
/// `A = [[1, t], [0, 1]]`, `B = [t^2/(2J), t/J]`, `K = k_P [1, k_D]`.
pub fn sampled_attitude_radius(kp: f64, kd: f64, inertia: f64, t: f64) -> f64 {
    let (b1, b2) = (t * t / (2.0 * inertia), t / inertia);
    let (k1, k2) = (kp, kp * kd);
    let (a11, a12, a21, a22) = (1.0 - b1 * k1, t - b1 * k2, -b2 * k1, 1.0 - b2 * k2);
    let tr = a11 + a22;
    let det = a11 * a22 - a12 * a21;
    let disc = tr * tr - 4.0 * det;
    if disc >= 0.0 {
        let r = libm::sqrt(disc);
        libm::fabs(0.5 * (tr + r)).max(libm::fabs(0.5 * (tr - r)))
    } else {
        // complex pair: |lambda|^2 = det
        libm::sqrt(det.max(0.0))
    }
}

/// The sampled attitude loop at `rate` \[Hz\], and the lowest stable rate (bisection in log rate).
pub fn sampled_attitude(kp: f64, kd: f64, inertia: f64, rate: f64) -> SampledAttitude {
    let radius = |r: f64| sampled_attitude_radius(kp, kd, inertia, 1.0 / r);
    let spectral_radius = radius(rate);
    let (mut lo, mut hi) = (1e-3f64, 1e6f64);
    let min_rate = if radius(hi) >= 1.0 {
        f64::NAN
    } else if radius(lo) < 1.0 {
        lo
    } else {
        for _ in 0..100 {
            let mid = libm::sqrt(lo * hi);
            if radius(mid) < 1.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    };
    SampledAttitude { spectral_radius, min_rate }
}

#[cfg(test)]
mod sampled_tests {
    use super::*;

    #[test]
    fn table_ii_printed_attitude_gains_need_about_7_khz() {
        // docs/paper-notes.md: k_P = 30, k_D = 9 on J ~ 0.019: unstable at 1 kHz, needs > ~7 kHz.
        let a = sampled_attitude(30.0, 9.0, 0.019, 1000.0);
        assert!(!a.stable(), "radius {}", a.spectral_radius);
        // the derivative term alone: |1 - T k_P k_D / J| < 1 <=> rate > k_P k_D / (2 J) = 7.1 kHz
        assert!((a.min_rate - 270.0 / (2.0 * 0.019)).abs() / a.min_rate < 0.02, "{}", a.min_rate);
        // the PD reading (k_D = 0.3) and the docking gains are stable at 1 kHz
        assert!(sampled_attitude(30.0, 0.3, 0.019, 1000.0).stable());
        assert!(sampled_attitude(80.0, 0.35, 0.019, 1000.0).stable());
    }

    #[test]
    fn sampled_radius_tends_to_the_continuous_loop() {
        // for small T the discrete poles are exp(s T) of the continuous poles of J s^2 + kp kd s + kp
        let (kp, kd, j, t) = (80.0, 0.35, 0.019, 1e-6);
        let (a, b) = (kp * kd / j, kp / j);
        let disc: f64 = a * a - 4.0 * b;
        let s_slow = if disc >= 0.0 { (-a + disc.sqrt()) / 2.0 } else { -a / 2.0 };
        let want = (s_slow * t).exp();
        assert!((sampled_attitude_radius(kp, kd, j, t) - want).abs() < 1e-9);
    }
}
