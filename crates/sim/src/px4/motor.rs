//! The motor model: PX4's normalised motor output `u` to a rotor thrust command \[N\]
//! (docs/px4.md, "Motor model").
//!
//! PX4's multicopter control allocation outputs one normalised command per motor in `[0, 1]`
//! (HIL_ACTUATOR_CONTROLS' `controls[i]`; 0 idle, 1 full) and linearises the thrust curve with
//! its parameter `THR_MDL_FAC` = f: it assumes the relative thrust
//! `t = (1 - f) u + f u^2` (PX4 docs, "Thrust curve"; the mixer inverts it). aeroarm uses the same
//! curve over the rotor's contract range `thrust = [T_lo, T_hi]`:
//!
//! `T = T_lo + (T_hi - T_lo) ((1 - f) u + f u^2)`, `u` clamped to `[0, 1]`.
//!
//! `f = 1` (the default) is the propeller's `T = k w^2` with the motor speed proportional to `u`
//! (Gazebo classic's motor model with no idle offset); `f = 0` is linear. Set PX4's
//! `THR_MDL_FAC` to the same `f` so that its allocation inverts the curve aeroarm applies. A
//! non-finite command (PX4 sends NaN for a disarmed output) or a disarmed vehicle gives `T_lo`.

/// The thrust curve (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorModel {
    /// PX4's `THR_MDL_FAC`, f in \[0, 1\].
    pub factor: f64,
}

impl Default for MotorModel {
    fn default() -> Self {
        MotorModel { factor: 1.0 }
    }
}

impl MotorModel {
    /// The relative thrust `t(u) = (1 - f) u + f u^2` in \[0, 1\] of a command `u` (clamped;
    /// non-finite gives 0).
    #[inline]
    pub fn relative(&self, u: f64) -> f64 {
        let u = if u.is_finite() { u.clamp(0.0, 1.0) } else { 0.0 };
        (1.0 - self.factor) * u + self.factor * u * u
    }

    /// The thrust \[N\] of a command `u` for a rotor whose range is `[lo, hi]` \[N\].
    #[inline]
    pub fn thrust(&self, u: f64, [lo, hi]: [f64; 2]) -> f64 {
        lo + (hi - lo) * self.relative(u)
    }

    /// The command that gives the thrust `t` \[N\] (clamped to the range): the inverse of
    /// [`Self::thrust`], the root in \[0, 1\] of `f u^2 + (1 - f) u - t_rel = 0`.
    pub fn command(&self, t: f64, [lo, hi]: [f64; 2]) -> f64 {
        let rel = ((t - lo) / (hi - lo)).clamp(0.0, 1.0);
        let f = self.factor;
        if f.abs() < 1e-12 || rel == 0.0 {
            return rel;
        }
        let b = 1.0 - f;
        // the stable root of f u^2 + b u - rel = 0
        2.0 * rel / (b + (b * b + 4.0 * f * rel).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_of_the_range_and_the_two_curves() {
        let range = [0.5, 10.0];
        for f in [0.0, 0.3, 1.0] {
            let m = MotorModel { factor: f };
            assert_eq!(m.thrust(0.0, range), 0.5);
            assert_eq!(m.thrust(1.0, range), 10.0);
            // clamped, and NaN (disarmed) is idle
            assert_eq!(m.thrust(-0.2, range), 0.5);
            assert_eq!(m.thrust(1.7, range), 10.0);
            assert_eq!(m.thrust(f64::NAN, range), 0.5);
        }
        // quadratic: half command, a quarter of the span
        assert_eq!(MotorModel { factor: 1.0 }.thrust(0.5, [0.0, 10.0]), 2.5);
        // linear: half command, half the span
        assert_eq!(MotorModel { factor: 0.0 }.thrust(0.5, [0.0, 10.0]), 5.0);
        // f = 0.3 at u = 0.5: 0.7 * 0.5 + 0.3 * 0.25 = 0.425, by hand
        assert!((MotorModel { factor: 0.3 }.thrust(0.5, [0.0, 10.0]) - 4.25).abs() < 1e-15);
    }

    #[test]
    fn monotonic_and_inverted_by_command() {
        let range = [0.0, 10.0];
        for f in [0.0, 0.25, 0.5, 1.0] {
            let m = MotorModel { factor: f };
            let mut last = -1.0;
            for i in 0..=1000 {
                let u = i as f64 / 1000.0;
                let t = m.thrust(u, range);
                assert!(t >= last, "f = {f}, u = {u}");
                last = t;
                assert!((m.command(t, range) - u).abs() < 1e-12, "f = {f}, u = {u}");
            }
        }
        // the hexacopter's hover: 4.2 N of 10 N under the quadratic curve is u = sqrt(0.42)
        let u = MotorModel::default().command(4.2, range);
        assert!((u - 0.42f64.sqrt()).abs() < 1e-15);
    }
}
