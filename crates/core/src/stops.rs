//! Physical end stops of the prismatic joints (`[plant] joint_stops = true`, an extension; the
//! multirotor contract has the same keys for its URDF joints).
//!
//! Joint j (d_m, d_e in the plane; d_m, d_l, d_e in 3-D) with a stroke `[lo_j, hi_j]` \[m\] meets
//! a unilateral stop at each end of it: the shipped wall law ([`ContactLaw`], Kelvin-Voigt with
//! `stop_stiffness` k [N/m] and `stop_damping` b [N s/m]) along the joint. Past the upper end the
//! penetration is `delta = d_j - hi_j`, `delta_dot = d_j_dot`, and the stop pushes back with the
//! generalized force `-f` on d_j; past the lower end `delta = lo_j - d_j`, `delta_dot = -d_j_dot`,
//! force `+f`; `f = max(k delta + b delta_dot, 0)` for `delta > 0`, else 0 (the wall's rules,
//! [`crate::contact::Wall::force`]).
//!
//! A stop is an internal force between the joint's two bodies along the joint axis, the same
//! direction as the joint's actuator force (f_m, f_l, f_e): in both models (full and reduced,
//! planar and 3-D) it enters exactly where the actuator's force does, as a generalized force on
//! the joint coordinate, so its reaction on the vehicle comes out of the model as the actuator's
//! does. With `b = 0` the stop stores the energy `k delta^2 / 2` and `T + U + sum k delta^2 / 2`
//! is conserved ([`JointStops::energy`]).
//!
//! As the wall, the stops are a hybrid system: each joint is free, against its lower or against
//! its upper end ([`StopMode`]); within a mode the force is the law's smooth branch, and the
//! mode's guard ([`JointStops::guard`]: the distance to the nearer end while free, the law's
//! indicator while against a stop, in metres as the wall's) is positive while the mode is valid,
//! so that the integrators locate an onset or a release inside a step and switch there.

use crate::contact::{ContactLaw, NormalForceLaw};

/// Which joints are against which end: two bits per joint j, bit `2 j` the lower end, bit
/// `2 j + 1` the upper end (at most one of them set), for up to 8 joints (the multirotor's
/// [`crate::multirotor::MAX_JOINTS`]). `StopMode(0)`: every joint free.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct StopMode(pub u16);

/// Which end of a stroke.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    /// `lo`: the joint is pushed towards +.
    Lower,
    /// `hi`: the joint is pushed towards -.
    Upper,
}

impl StopMode {
    /// Joint `j`'s stop, if it is against one.
    #[inline]
    pub fn end(self, j: usize) -> Option<End> {
        match (self.0 >> (2 * j)) & 3 {
            1 => Some(End::Lower),
            2 => Some(End::Upper),
            _ => None,
        }
    }

    /// The same mode with joint `j` against `end` (`None`: free).
    #[inline]
    pub fn with(self, j: usize, end: Option<End>) -> Self {
        let bits = match end {
            None => 0,
            Some(End::Lower) => 1,
            Some(End::Upper) => 2,
        };
        StopMode((self.0 & !(3 << (2 * j))) | (bits << (2 * j)))
    }

    /// Whether no joint is against a stop.
    #[inline]
    pub fn is_free(self) -> bool {
        self.0 == 0
    }
}

/// The end stops of `J` prismatic joints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointStops<const J: usize> {
    /// The stroke `[lo, hi]` of each joint \[m\] (`None`: that joint has no stops).
    pub stroke: [Option<[f64; 2]>; J],
    /// The stops' law: `ContactLaw::KelvinVoigt { stiffness: stop_stiffness [N/m], damping:
    /// stop_damping [N s/m] }`.
    pub law: ContactLaw,
}

impl<const J: usize> JointStops<J> {
    /// Kelvin-Voigt stops of stiffness k [N/m] and damping b [N s/m] at the ends of `stroke`.
    pub fn kelvin_voigt(stroke: [Option<[f64; 2]>; J], stiffness: f64, damping: f64) -> Self {
        Self { stroke, law: ContactLaw::KelvinVoigt { stiffness, damping } }
    }

    /// Penetration `delta` \[m\] and its rate \[m/s\] of joint `j` (position `d`, rate `d_dot`)
    /// into its `end`, and the sign of the stop's generalized force on the joint.
    #[inline]
    fn penetration(&self, j: usize, end: End, d: f64, d_dot: f64) -> (f64, f64, f64) {
        let [lo, hi] = self.stroke[j].unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
        match end {
            End::Upper => (d - hi, d_dot, -1.0),
            End::Lower => (lo - d, -d_dot, 1.0),
        }
    }

    /// The stops' generalized forces on the joints \[N\] in `mode`: the law's smooth branch for a
    /// joint against a stop, 0 for a free one (what the runner adds to the joints' actuator
    /// forces while integrating in that mode).
    #[inline]
    pub fn forces(&self, d: &[f64; J], d_dot: &[f64; J], mode: StopMode) -> [f64; J] {
        let mut f = [0.0; J];
        if mode.is_free() {
            return f;
        }
        for (j, fj) in f.iter_mut().enumerate() {
            if let Some(end) = mode.end(j) {
                let (delta, delta_dot, sign) = self.penetration(j, end, d[j], d_dot[j]);
                *fj = sign * self.law.branch_force(delta, delta_dot);
            }
        }
        f
    }

    /// The stops' generalized forces by the contract's rules at a state (no mode: 0 unless the
    /// joint is past an end, never pulling): what a row reports.
    pub fn forces_at(&self, d: &[f64; J], d_dot: &[f64; J]) -> [f64; J] {
        let mut f = [0.0; J];
        for (j, fj) in f.iter_mut().enumerate() {
            if self.stroke[j].is_none() {
                continue;
            }
            for end in [End::Lower, End::Upper] {
                let (delta, delta_dot, sign) = self.penetration(j, end, d[j], d_dot[j]);
                if delta > 0.0 {
                    *fj += sign * self.law.branch_force(delta, delta_dot).max(0.0);
                }
            }
        }
        f
    }

    /// The guard of `mode`: positive while it is the right mode. Per joint with a stroke, the
    /// distance to the nearer end while free, the law's indicator (a length) while against a
    /// stop; the smallest of them (`+inf` without strokes).
    #[inline]
    pub fn guard(&self, d: &[f64; J], d_dot: &[f64; J], mode: StopMode) -> f64 {
        let mut g = f64::INFINITY;
        for j in 0..J {
            g = g.min(self.joint_guard(j, d[j], d_dot[j], mode));
        }
        g
    }

    #[inline]
    fn joint_guard(&self, j: usize, d: f64, d_dot: f64, mode: StopMode) -> f64 {
        let Some([lo, hi]) = self.stroke[j] else { return f64::INFINITY };
        match mode.end(j) {
            None => (d - lo).min(hi - d),
            Some(end) => {
                let (delta, delta_dot, _) = self.penetration(j, end, d, d_dot);
                self.law.indicator(delta, delta_dot)
            }
        }
    }

    /// The mode after [`JointStops::guard`] of `mode` reached zero at a state: the joint whose
    /// guard is the smallest switches (a free joint to the end it reached, a stopped one free).
    pub fn switch(&self, d: &[f64; J], d_dot: &[f64; J], mode: StopMode) -> StopMode {
        let mut jmin = 0;
        let mut gmin = f64::INFINITY;
        for j in 0..J {
            let g = self.joint_guard(j, d[j], d_dot[j], mode);
            if g < gmin {
                (jmin, gmin) = (j, g);
            }
        }
        let next = match (mode.end(jmin), self.stroke[jmin]) {
            (Some(_), _) | (None, None) => None,
            (None, Some([lo, hi])) => Some(if d[jmin] - lo < hi - d[jmin] { End::Lower } else { End::Upper }),
        };
        mode.with(jmin, next)
    }

    /// The mode a state is in when nothing else is known (the start of a run): each joint against
    /// the end whose indicator is positive there.
    pub fn mode_at(&self, d: &[f64; J], d_dot: &[f64; J]) -> StopMode {
        let mut m = StopMode::default();
        for j in 0..J {
            if self.stroke[j].is_none() {
                continue;
            }
            for end in [End::Lower, End::Upper] {
                let (delta, delta_dot, _) = self.penetration(j, end, d[j], d_dot[j]);
                if self.law.indicator(delta, delta_dot) > 0.0 {
                    m = m.with(j, Some(end));
                }
            }
        }
        m
    }

    /// The energy stored in the stops' springs \[J\]: `k delta^2 / 2` per joint past an end
    /// (Kelvin-Voigt; Hunt-Crossley `k delta^(n+1) / (n + 1)`). With zero damping `T + U` plus
    /// this is conserved.
    pub fn energy(&self, d: &[f64; J]) -> f64 {
        let mut e = 0.0;
        for (j, dj) in d.iter().enumerate() {
            if self.stroke[j].is_none() {
                continue;
            }
            for end in [End::Lower, End::Upper] {
                let (delta, _, _) = self.penetration(j, end, *dj, 0.0);
                if delta > 0.0 {
                    e += match self.law {
                        ContactLaw::None => 0.0,
                        ContactLaw::KelvinVoigt { stiffness, .. } => 0.5 * stiffness * delta * delta,
                        ContactLaw::HuntCrossley { stiffness, exponent, .. } => {
                            stiffness * libm::pow(delta, exponent + 1.0) / (exponent + 1.0)
                        }
                    };
                }
            }
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: JointStops<2> = JointStops {
        stroke: [Some([-0.1, 0.1]), Some([0.0, 0.3])],
        law: ContactLaw::KelvinVoigt { stiffness: 1000.0, damping: 10.0 },
    };

    #[test]
    fn the_force_is_the_kelvin_voigt_law_along_the_joint_and_never_pulls() {
        // d_e 1 cm past hi moving out at 0.2 m/s: f = k delta + b delta_dot = 10 + 2 N, pushing -
        let f = S.forces_at(&[0.0, 0.31], &[0.0, 0.2]);
        assert!((f[1] + 12.0).abs() < 1e-12 && f[0] == 0.0, "{f:?}");
        // d_m 2 cm below lo moving further down: +(20 + 1) N
        let f = S.forces_at(&[-0.12, 0.1], &[-0.1, 0.0]);
        assert!((f[0] - 21.0).abs() < 1e-12 && f[1] == 0.0, "{f:?}");
        // leaving fast: the branch would pull, the contract's law does not
        let f = S.forces_at(&[0.0, 0.301], &[0.0, -1.0]);
        assert_eq!(f, [0.0, 0.0]);
        // inside the stroke: nothing
        assert_eq!(S.forces_at(&[0.05, 0.2], &[1.0, 1.0]), [0.0, 0.0]);
    }

    #[test]
    fn guards_switches_and_the_initial_mode() {
        let free = StopMode::default();
        // free: the distance to the nearer end
        assert!((S.guard(&[0.0, 0.28], &[0.0, 0.0], free) - 0.02).abs() < 1e-15);
        // d_e reached hi: the switch puts joint 1 against its upper end
        let m = S.switch(&[0.0, 0.3], &[0.0, 0.1], free);
        assert_eq!(m.end(1), Some(End::Upper));
        assert_eq!(m.end(0), None);
        // against it: the indicator min(delta, f / k)
        assert!((S.guard(&[0.0, 0.305], &[0.0, 0.0], m) - 0.005).abs() < 1e-15);
        assert!(S.guard(&[0.0, 0.305], &[0.0, -1.0], m) < 0.0, "released: the force would pull");
        assert_eq!(S.switch(&[0.0, 0.305], &[0.0, -1.0], m), free);
        // a joint with no stroke never switches
        let none = JointStops::<2> { stroke: [None, None], ..S };
        assert_eq!(none.guard(&[5.0, -5.0], &[1.0, 1.0], free), f64::INFINITY);
        assert_eq!(S.mode_at(&[-0.11, 0.31], &[0.0, 0.0]), free.with(0, Some(End::Lower)).with(1, Some(End::Upper)));
        assert_eq!(S.mode_at(&[0.0, 0.2], &[0.0, 0.0]), free);
    }

    #[test]
    fn the_stored_energy_is_the_integral_of_the_force() {
        // without damping -dE/dd = the stop's force, by central differences
        let s = JointStops::kelvin_voigt([None, Some([0.0, 0.3])], 2000.0, 0.0);
        for d in [0.301, 0.31, 0.35, -0.02] {
            let h = 1e-7;
            let de = (s.energy(&[0.0, d + h]) - s.energy(&[0.0, d - h])) / (2.0 * h);
            let f = s.forces_at(&[0.0, d], &[0.0, 0.0])[1];
            assert!((de + f).abs() < 1e-6 * f.abs().max(1.0), "{d}: {de} vs {f}");
        }
    }
}
