//! The guarded approach the force laws (`admittance`, `hybrid-force`, `observer-force`) share:
//! how the arm moves toward a wall it does not know while a force set point `f_c* > 0` is asked
//! for and there is no contact yet.
//!
//! A force law that only integrates its force error extends the arm for as long as it reads no
//! force. With `f_c*` set from t = 0 and the wall still out of reach (the UAV on its approach
//! flight), that is an arm growing without limit (hybrid-force's velocity servo) or to its
//! offset limit at `f_c* / D_a` (admittance, 0.55 m on the docking task, whose weight torque the
//! flap cannot hold). The guard bounds both the speed and the stroke of that extension, so the
//! laws are safe for any set-point timing:
//!
//! ```text
//! stroke    d_e (hybrid, observer) or d_e*_cmd (admittance) within [d_lo, d_hi]   (approach_stroke)
//! speed     along the normal at most v_a                                           (approach_speed)
//! contact   entered when the force reading exceeds f_on, left below f_on / 2      (contact_threshold)
//! ```
//!
//! - **hybrid-force, observer-force** (a force-controlled arm): the approach is a velocity servo
//!   of the effector's inertial normal velocity to `v_a`. With `v_b = x_e_dot - C d_e_dot` (the
//!   effector's velocity with the d_e joint locked, C = cos(theta)), the joint speed that gives
//!   `x_e_dot = v_a` is `(v_a - v_b) / C`; the guard clamps it into the funnel
//!   `[lambda (d_lo - d_e), lambda (d_hi - d_e)]` ([`joint_speed`]) and the arm applies
//!   `F_x = D C (u - d_e_dot)`. Inside the stroke, away from its ends, this is the unguarded
//!   `F_x = D (v_a - x_e_dot)`; at an end the joint stops exponentially at rate `lambda`
//!   ([`FUNNEL_RATE`]) and holds there, against the UAV's motion, until the wall is in reach.
//! - **admittance** (a position-controlled arm): out of contact with `f_c* > 0` the virtual
//!   dynamics' extension rate is limited, `x_a' >= -v_a`, and the commanded set point
//!   `d_e*_cmd = d_e* - x_a` is kept in `[min(d_e*, d_lo), max(d_e*, d_hi)]` (the guard never
//!   moves the set point outside the stroke, nor pulls it off a reference that is outside it).
//!   In contact the virtual dynamics are free (the overlap a force needs on the paper's soft arm
//!   loop, `f_c* / 6 N/m`, may reach past `d_hi`: the wall stops the effector), and a loss of
//!   contact snaps the set point back into the stroke at once.
//!
//! Defaults ([`DEFAULT_STROKE`], [`DEFAULT_SPEED`], [`DEFAULT_THRESHOLD`]) on the Table I plant:
//! `[0, 0.25] m`, the docking geometry's 0.20 m plus 5 cm of search, where the effector's weight
//! torque `m g (r + d_hi)` still leaves the flap (`c |F| <= 0.6 N m`) a third of its range at
//! hover; `v_a = 0.05 m/s` (a peak impact of about `v_a sqrt(k m)` = 5 N on 1e5 N/m); `f_on =
//! 0.1 N`.
//!
//! "Contact imminent" is not guessed: the laws know neither `wall_x` nor the wall's stiffness
//! (the observer's RLS assumes `wall_x` but only for the stiffness), so the guard makes the
//! whole approach safe instead: slow, inside the stroke, and stopped by the first force reading.

/// Default guarded-approach stroke `[d_lo, d_hi]` \[m\].
pub const DEFAULT_STROKE: [f64; 2] = [0.0, 0.25];
/// Default approach speed v_a \[m/s\].
pub const DEFAULT_SPEED: f64 = 0.05;
/// Default contact threshold f_on \[N\].
pub const DEFAULT_THRESHOLD: f64 = 0.1;
/// The funnel's rate lambda \[1/s\]: the joint stops over the last `v_a / lambda` (1 cm at the
/// default speed) of the stroke, ten times slower than the approach servo's `D / m = 50 /s`.
pub const FUNNEL_RATE: f64 = 5.0;

/// The guarded approach's joint-speed target \[m/s\]: the speed `(v_a - v_b) / c` that moves the
/// effector along the normal at `v_a` (`v_b` the effector's normal velocity with the joint
/// locked, `c = cos(theta)`), clamped into the funnel
/// `[lambda (d_lo - d_e), lambda (d_hi - d_e)]` of the stroke `[d_lo, d_hi]`.
#[inline]
pub fn joint_speed(v_a: f64, v_b: f64, c: f64, d_e: f64, [lo, hi]: [f64; 2]) -> f64 {
    let want = (v_a - v_b) / c;
    want.clamp(FUNNEL_RATE * (lo - d_e), FUNNEL_RATE * (hi - d_e))
}

/// An `approach_stroke` that is not `[lo, hi]` with finite `lo < hi`.
pub fn stroke_problems(stroke: [f64; 2], report: &mut impl FnMut(crate::params::Problem)) {
    let [lo, hi] = stroke;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        report(crate::params::Problem {
            key: "approach_stroke",
            index: None,
            value: crate::params::ProblemValue::Number(if lo.is_finite() { hi } else { lo }),
            allowed: "[lo, hi] with finite lo < hi [m]",
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_the_stroke_the_target_moves_the_effector_at_v_a_and_the_funnel_stops_it_at_the_ends() {
        // away from the ends: the joint speed that makes x_e_dot = v_b + c u = v_a
        let u = joint_speed(0.05, -0.02, 0.9, 0.1, [0.0, 0.25]);
        assert!((-0.02 + 0.9 * u - 0.05).abs() < 1e-15);
        // 2 mm from the top: at most lambda * 2 mm, and 0 at the end, negative past it
        assert!((joint_speed(0.05, 0.0, 1.0, 0.248, [0.0, 0.25]) - FUNNEL_RATE * 0.002).abs() < 1e-15);
        assert_eq!(joint_speed(0.05, 0.0, 1.0, 0.25, [0.0, 0.25]), 0.0);
        assert!(joint_speed(0.05, 0.0, 1.0, 0.26, [0.0, 0.25]) < 0.0);
        // the UAV flying toward the wall faster than v_a retracts the joint, down to the bottom end
        assert!(joint_speed(0.05, 0.1, 1.0, 0.1, [0.0, 0.25]) < 0.0);
        assert_eq!(joint_speed(0.05, 0.1, 1.0, 0.0, [0.0, 0.25]), 0.0);
    }
}
