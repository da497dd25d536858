//! Contact with the vertical compliant wall at x = x_bar (Sec. II-B and the paper's ref. 17).
//!
//! Penetration `delta = x_e - x_bar` \[m\] with x_e the inertial x of the end effector (p_e^i) and
//! x_bar the wall's position; its rate `delta_dot = x_e_dot - x_bar_dot` \[m/s\] is the effector's
//! velocity *relative to the wall* (`x_bar_dot` = [`Wall::velocity`], 0 for a fixed wall). The
//! force f_c >= 0 acts on the end effector along -x.
//! - Kelvin-Voigt: `f_c = k delta + b delta_dot`
//! - Hunt-Crossley: `f_c = k delta^n + lambda delta^n delta_dot`
//!
//! `f_c = 0` for `delta <= 0`; a unilateral wall (the default) never pulls: `f_c = max(f_c, 0)`.
//!
//! ## A moving wall
//! A wall may move along x (`contact.wall_x` as a signal of time). The laws above only see the
//! relative motion: the damping term of KV is `b (x_e_dot - x_bar_dot)`, and the laws, the
//! indicator and the guard are Galilean invariant (translating the effector and the wall by the
//! same `v t` changes nothing). The wall's own motion is prescribed: nothing pushes it back. The
//! [`crate::planar::plant::Plant`] stays a pure function of its arguments: whoever steps it (the runner)
//! hands it the wall at the current time with [`Wall::at`] / [`crate::planar::plant::Plant::with_wall_at`].
//! Friction acts on the sliding velocity along the surface, `y_e_dot`, which a wall moving along x
//! does not change.
//!
//! ## Contact as a hybrid system
//! The force law is not smooth where contact starts (KV jumps by `b delta_dot`) or ends (the
//! `max(., 0)` kink), so integrating straight across a switch costs accuracy. The plant therefore
//! carries a discrete mode (in contact or not) and a guard function that is positive while the
//! mode is valid; integrators locate the guard's zero inside a step and switch there. Within a mode
//! the force law is the smooth continuation of the active branch.

use crate::lanes::{m, v, F64s, Mask, Real, RealMask, Vf64};

/// A compliant normal-force law of a wall: the force `f_c` \[N\] pushing the end effector out of the
/// wall as a function of the penetration `delta` \[m\] and its rate [m/s]. The shipped
/// [`ContactLaw`] (Kelvin-Voigt, Hunt-Crossley) implements it; a law of your own (Hertz, a
/// stiffening or a measured law) can too and then runs through the same plant, event location
/// and runner ([`crate::planar::plant::Plant`] is generic over it).
///
/// Only [`NormalForceLaw::branch_force`] is required. A [`Wall`] applies the contract's rules
/// around it: no force for `delta <= 0`, and a unilateral wall never pulls.
pub trait NormalForceLaw: Copy + core::fmt::Debug + PartialEq {
    /// The smooth force branch used while in contact \[N\]: the law's formula continued to any
    /// `delta`, `delta_dot` (it may be negative near a release; the guard then ends contact).
    fn branch_force(&self, delta: f64, delta_dot: f64) -> f64;

    /// Contact indicator of a unilateral wall: in contact iff positive, continuous in the state
    /// (a sign change inside a step brackets a switch). Default: `min(delta, f_branch)`, positive
    /// exactly when the effector is in the wall and the force pushes. Override it to scale the
    /// force to a length (the shipped laws divide by the stiffness) for better-conditioned roots.
    fn indicator(&self, delta: f64, delta_dot: f64) -> f64 {
        delta.min(self.branch_force(delta, delta_dot))
    }

    /// Whether there is a wall at all (the shipped [`ContactLaw::None`] says no).
    fn exists(&self) -> bool {
        true
    }
}

/// The shipped contact laws of the wall (`contact.model` in a scenario).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactLaw {
    /// No wall.
    None,
    /// Kelvin-Voigt spring-damper: stiffness k [N/m], damping b [N s/m].
    KelvinVoigt {
        /// k [N/m]
        stiffness: f64,
        /// b [N s/m]
        damping: f64,
    },
    /// Hunt-Crossley: stiffness k [N/m^n], damping lambda [N s/m^(n+1)], exponent n.
    HuntCrossley {
        /// k [N/m^n]
        stiffness: f64,
        /// lambda [N s/m^(n+1)]
        damping: f64,
        /// n [-]
        exponent: f64,
    },
}

impl NormalForceLaw for ContactLaw {
    #[inline]
    fn branch_force(&self, delta: f64, delta_dot: f64) -> f64 {
        match *self {
            ContactLaw::None => 0.0,
            ContactLaw::KelvinVoigt { stiffness, damping } => kelvin_voigt_of(stiffness, damping, delta, delta_dot),
            ContactLaw::HuntCrossley { stiffness, damping, exponent } => {
                let dn = libm::copysign(libm::pow(libm::fabs(delta), exponent), delta);
                dn * (stiffness + damping * delta_dot)
            }
        }
    }

    #[inline]
    fn indicator(&self, delta: f64, delta_dot: f64) -> f64 {
        match *self {
            ContactLaw::None => -1.0,
            // the force's sign for delta > 0, scaled to a length so both arguments share units
            ContactLaw::KelvinVoigt { stiffness, damping } => {
                let scale = if stiffness > 0.0 { stiffness } else { 1.0 };
                kelvin_voigt_indicator_of(stiffness, damping, scale, delta, delta_dot)
            }
            ContactLaw::HuntCrossley { stiffness, damping, .. } => {
                let scale = if stiffness > 0.0 { stiffness } else { 1.0 };
                delta.min((stiffness + damping * delta_dot) / scale)
            }
        }
    }

    fn exists(&self) -> bool {
        !matches!(self, ContactLaw::None)
    }
}

/// The wall: where it is, its law, and whether it may pull.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall<L = ContactLaw> {
    /// Position of the vertical surface x_bar \[m\] (at the current time, for a moving wall).
    pub x: f64,
    /// Velocity of the surface x_bar_dot \[m/s\] along x (0 for a fixed wall). The penetration rate
    /// every law reads is `x_e_dot - x_bar_dot`.
    pub velocity: f64,
    /// Force law.
    pub law: L,
    /// A unilateral wall never pulls (`f_c = max(f_c, 0)`); `false` makes it adhesive while
    /// `delta > 0` (for studies only; the paper's wall is unilateral).
    pub unilateral: bool,
    /// Friction along the surface (the paper's wall is frictionless).
    pub friction: Friction,
}

/// Friction of the wall's surface on the end effector, tangential (along y):
/// `f_t = -(mu_v y_e_dot + mu f_c tanh(y_e_dot / v_s))` while in contact.
/// The Coulomb part is regularized over the velocity scale `v_s` (a true sign() makes the contact
/// stick-slip a discontinuous ODE); `v_s -> 0` approaches the ideal law.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Friction {
    /// Viscous coefficient mu_v [N s/m].
    pub viscous: f64,
    /// Coulomb coefficient mu [-].
    pub coulomb: f64,
    /// Regularization velocity v_s [m/s] (> 0 when `coulomb > 0`).
    pub velocity_scale: f64,
}

impl Friction {
    /// No friction.
    pub const NONE: Self = Self { viscous: 0.0, coulomb: 0.0, velocity_scale: 1e-3 };

    /// Tangential force f_t \[N\] on the end effector for a normal force `f_c >= 0` and sliding
    /// velocity `v` [m/s] along the wall. Always opposes the sliding: `f_t v <= 0`.
    #[inline]
    pub fn force(&self, f_c: f64, v: f64) -> f64 {
        // The reciprocal depends on the parameter only: off the evaluation's dependency chain.
        friction_of(self.viscous, self.coulomb, 1.0 / self.velocity_scale, self.coulomb > 0.0, f_c, v)
    }

    /// Whether there is any friction.
    pub fn exists(&self) -> bool {
        self.viscous != 0.0 || self.coulomb != 0.0
    }
}

/// [`Friction::force`] over a scalar `V` (`f64` or lanes, [`crate::lanes::Real`]):
/// `-(mu_v v) - mu max(f_c, 0) tanh(v / v_s)`, the Coulomb part only where `coulomb_on`
/// (`mu > 0`), with `inv_scale = 1 / v_s`. The one source of the friction law for the scalar
/// and the batched plants.
#[inline(always)]
pub fn friction_of<V: Real>(viscous: V, coulomb: V, inv_scale: V, coulomb_on: V::Mask, f_c: V, v: V) -> V {
    let f = -viscous * v;
    if !coulomb_on.any() {
        return f;
    }
    let with_coulomb = f - coulomb * f_c.max(V::splat(0.0)) * (v * inv_scale).tanh();
    V::select(coulomb_on, with_coulomb, f)
}

/// The Kelvin-Voigt branch force `k delta + b delta_dot` \[N\] over a scalar `V`.
#[inline(always)]
pub fn kelvin_voigt_of<V: Real>(stiffness: V, damping: V, delta: V, delta_dot: V) -> V {
    stiffness * delta + damping * delta_dot
}

/// The Kelvin-Voigt indicator `min(delta, (k delta + b delta_dot) / scale)` \[m\] over a scalar
/// `V` (`scale = k`, or 1 for `k <= 0`: the force's sign as a length).
#[inline(always)]
pub fn kelvin_voigt_indicator_of<V: Real>(stiffness: V, damping: V, scale: V, delta: V, delta_dot: V) -> V {
    delta.min(kelvin_voigt_of(stiffness, damping, delta, delta_dot) / scale)
}

/// The contact guard of a mode over a scalar `V` (the plants' `guard`): 1 without a wall
/// (`exists` unset), else the indicator in contact and minus it out of contact, the indicator
/// being the law's `law_indicator` on a unilateral wall and the penetration `delta` on an
/// adhesive one ([`Wall::indicator`]).
#[inline(always)]
pub fn mode_guard_of<V: Real>(
    exists: V::Mask,
    unilateral: V::Mask,
    in_contact: V::Mask,
    law_indicator: V,
    delta: V,
) -> V {
    let phi = V::select(unilateral, law_indicator, delta);
    V::select(exists, V::select(in_contact, phi, -phi), V::splat(1.0))
}

/// Contact quantities at one instant (for output and monitors).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactState {
    /// Penetration delta = x_e - x_bar \[m\] (negative: clear of the wall).
    pub penetration: f64,
    /// Penetration rate delta_dot = x_e_dot - x_bar_dot [m/s] (relative to the wall).
    pub penetration_rate: f64,
    /// Contact force f_c >= 0 \[N\], pushing the end effector in -x.
    pub force: f64,
    /// Whether the wall is in contact (pushing) at this instant.
    pub active: bool,
}

impl Wall {
    /// No wall at all.
    pub const NONE: Self =
        Self { x: f64::INFINITY, velocity: 0.0, law: ContactLaw::None, unilateral: true, friction: Friction::NONE };
}

impl<L> Wall<L> {
    /// The same wall with its surface at `x` \[m\] moving at `velocity` \[m/s\] (x_bar and
    /// x_bar_dot of a moving wall at one instant); law, unilaterality and friction stay.
    #[inline]
    pub fn at(self, x: f64, velocity: f64) -> Self {
        Wall { x, velocity, ..self }
    }

    /// The same wall (surface, motion, unilaterality, friction) with the normal-force law `law`.
    #[inline]
    pub fn with_law<M>(self, law: M) -> Wall<M> {
        Wall { x: self.x, velocity: self.velocity, law, unilateral: self.unilateral, friction: self.friction }
    }

    /// Penetration `delta = x_e - x_bar` \[m\] and its rate `delta_dot = x_e_dot - x_bar_dot`
    /// \[m/s\] for an end effector at inertial `x_e` \[m\] moving at `x_e_dot` \[m/s\].
    #[inline]
    pub fn penetration(&self, x_e: f64, x_e_dot: f64) -> (f64, f64) {
        (x_e - self.x, x_e_dot - self.velocity)
    }
}

impl<L: NormalForceLaw> Wall<L> {
    /// Whether there is a wall.
    #[inline]
    pub fn exists(&self) -> bool {
        self.law.exists()
    }

    /// The smooth force branch used while in contact (may be slightly negative near a switch).
    #[inline]
    pub fn branch_force(&self, delta: f64, delta_dot: f64) -> f64 {
        self.law.branch_force(delta, delta_dot)
    }

    /// The contract's force law: 0 for delta <= 0, else the law, clipped at 0 if unilateral.
    #[inline]
    pub fn force(&self, delta: f64, delta_dot: f64) -> f64 {
        if !self.exists() || delta <= 0.0 {
            return 0.0;
        }
        let f = self.branch_force(delta, delta_dot);
        if self.unilateral {
            f.max(0.0)
        } else {
            f
        }
    }

    /// Contact indicator phi: the wall is in contact iff phi > 0. Continuous in the state, so a
    /// sign change of phi within a step brackets a switch. An adhesive (not unilateral) wall is
    /// in contact wherever `delta > 0`.
    #[inline]
    pub fn indicator(&self, delta: f64, delta_dot: f64) -> f64 {
        if !self.exists() {
            -1.0
        } else if !self.unilateral {
            delta
        } else {
            self.law.indicator(delta, delta_dot)
        }
    }

    /// Guard of the contact mode for an effector at inertial `x_e` \[m\] moving at `x_e_dot`
    /// \[m/s\]: `phi` in contact, `-phi` out of it ([`Wall::indicator`]), 1 without a wall;
    /// positive while `in_contact` is the right mode (the shipped families' convention).
    #[inline]
    pub fn guard(&self, x_e: f64, x_e_dot: f64, in_contact: bool) -> f64 {
        if !self.exists() {
            return 1.0;
        }
        let (d, dd) = self.penetration(x_e, x_e_dot);
        let phi = self.indicator(d, dd);
        if in_contact {
            phi
        } else {
            -phi
        }
    }

    /// All contact quantities from the penetration and its rate.
    pub fn state(&self, delta: f64, delta_dot: f64) -> ContactState {
        let force = self.force(delta, delta_dot);
        ContactState {
            penetration: delta,
            penetration_rate: delta_dot,
            force,
            active: self.exists() && self.indicator(delta, delta_dot) > 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const KV: Wall = Wall {
        x: 1.0,
        velocity: 0.0,
        law: ContactLaw::KelvinVoigt { stiffness: 1000.0, damping: 10.0 },
        unilateral: true,
        friction: Friction::NONE,
    };
    const HC: Wall = Wall {
        x: 1.0,
        velocity: 0.0,
        law: ContactLaw::HuntCrossley { stiffness: 1000.0, damping: 10.0, exponent: 1.5 },
        unilateral: true,
        friction: Friction::NONE,
    };

    #[test]
    fn kelvin_voigt_follows_the_contract() {
        assert_eq!(KV.force(-0.01, 5.0), 0.0);
        assert_eq!(KV.force(0.0, 5.0), 0.0);
        assert!((KV.force(0.01, 0.2) - 12.0).abs() < 1e-12);
        // never pulls: a fast withdrawal would make k d + b d_dot negative
        assert_eq!(KV.force(0.01, -2.0), 0.0);
        let sticky = Wall { unilateral: false, ..KV };
        assert!((sticky.force(0.01, -2.0) + 10.0).abs() < 1e-12);
    }

    #[test]
    fn hunt_crossley_follows_the_contract() {
        let d: f64 = 0.01;
        let want = 1000.0 * d.powf(1.5) + 10.0 * d.powf(1.5) * 0.3;
        assert!((HC.force(d, 0.3) - want).abs() < 1e-12);
        assert_eq!(HC.force(-d, 0.3), 0.0);
        assert_eq!(HC.force(d, -200.0), 0.0);
        // HC is continuous at first touch: the force vanishes with delta whatever the rate
        assert!(HC.force(1e-12, 100.0) < 1e-12);
    }

    #[test]
    fn indicator_sign_agrees_with_the_force() {
        for &w in &[KV, HC] {
            for &d in &[-0.02, -1e-6, 1e-6, 0.01, 0.05] {
                for &v in &[-300.0, -1.0, 0.0, 1.0] {
                    let st = w.state(d, v);
                    assert_eq!(st.active, st.force > 0.0 || (st.force == 0.0 && w.indicator(d, v) > 0.0));
                    if st.force > 0.0 {
                        assert!(w.indicator(d, v) > 0.0);
                    }
                    if d <= 0.0 {
                        assert!(!st.active);
                    }
                }
            }
        }
    }

    #[test]
    fn hunt_crossley_edge_cases_are_finite_and_never_pull() {
        for &d in &[-1.0, -1e-300, 0.0, 1e-300, 1e-12, 1e-3, 0.5] {
            for &v in &[-1e12, -1e3, -100.0, 0.0, 1e3, 1e12] {
                let f = HC.force(d, v);
                assert!(f.is_finite() && f >= 0.0, "f({d}, {v}) = {f}");
                if d <= 0.0 {
                    assert_eq!(f, 0.0);
                }
                assert!(HC.indicator(d, v).is_finite());
                assert!(HC.branch_force(d, v).is_finite());
            }
        }
        // at a fast withdrawal lambda delta_dot < -k the law would pull: clipped to zero
        assert_eq!(HC.force(0.01, -101.0), 0.0);
        assert!(HC.force(0.01, -99.0) > 0.0);
    }

    #[test]
    fn a_moving_wall_sees_only_the_relative_motion() {
        // Galilean invariance of the laws: shift the effector and the wall by s and add v to
        // both velocities; penetration, rate, force and indicator stay (with the wall's velocity
        // in the rate, the damping acts on x_e_dot - x_bar_dot).
        for &w in &[KV, HC] {
            for &(xe, xe_dot) in &[(1.003, 0.2), (1.01, -0.1), (0.99, 0.5), (1.002, -3.0)] {
                let (d, dd) = w.penetration(xe, xe_dot);
                let still = w.state(d, dd);
                for &(s, v) in &[(0.25, 0.4), (-1.5, -2.0)] {
                    let moving = w.at(w.x + s, v);
                    let (dm, ddm) = moving.penetration(xe + s, xe_dot + v);
                    assert!((dm - d).abs() < 1e-12 && (ddm - dd).abs() < 1e-12);
                    let st = moving.state(dm, ddm);
                    assert!((st.force - still.force).abs() < 1e-9 && st.active == still.active);
                    // the same effector against a wall moving at v: KV's force changes by -b v
                    if let (ContactLaw::KelvinVoigt { damping, .. }, true) = (w.law, d > 0.0) {
                        let (d2, dd2) = w.at(w.x, v).penetration(xe, xe_dot);
                        let want = w.branch_force(d, dd) - damping * v;
                        assert!((w.branch_force(d2, dd2) - want).abs() < 1e-9);
                    }
                }
            }
        }
    }

    #[test]
    fn friction_opposes_sliding() {
        let f = Friction { viscous: 2.0, coulomb: 0.5, velocity_scale: 1e-3 };
        for &v in &[-1.0, -1e-2, -1e-5, 0.0, 1e-5, 1e-2, 1.0] {
            for &fc in &[0.0, 1.0, 10.0] {
                assert!(f.force(fc, v) * v <= 0.0, "f_t({fc}, {v}) = {}", f.force(fc, v));
            }
        }
        // well beyond v_s the Coulomb part is mu f_c
        assert!((f.force(10.0, 0.1) - (-0.2 - 5.0)).abs() < 1e-9);
        assert_eq!(f.force(10.0, 0.0), 0.0);
    }
}

/// A wall's contact-law and friction constants for `L` plants, one lane each: the part of the
/// batched plants' wall that every family shares (the geometry, a line or a plane, is each
/// family's own: `planar::lanes`, `spatial::lanes`). A lane without a wall, or with a law the
/// lanes do not take, has zero stiffness and damping and no friction.
#[derive(Clone, Copy, Debug)]
pub struct WallLawLanes<const L: usize> {
    /// Kelvin-Voigt stiffness k \[N/m\].
    pub(crate) stiffness: F64s<L>,
    /// Kelvin-Voigt damping b \[N s/m\].
    pub(crate) damping: F64s<L>,
    /// The KV indicator's length scale ([`ContactLaw::indicator`]'s: `stiffness`, or 1 for a
    /// non-positive stiffness).
    pub(crate) scale: F64s<L>,
    /// Lanes with a wall.
    pub(crate) wall: Mask<L>,
    /// Lanes whose wall only pushes.
    pub(crate) unilateral: Mask<L>,
    /// Lanes whose wall has friction.
    pub(crate) friction: Mask<L>,
    /// [`Friction::viscous`] \[N s/m\].
    pub(crate) viscous: F64s<L>,
    /// [`Friction::coulomb`] (coefficient).
    pub(crate) coulomb: F64s<L>,
    /// [`Friction::force`]'s Coulomb test (`coulomb > 0`).
    pub(crate) coulomb_on: Mask<L>,
    /// 1 / [`Friction::velocity_scale`] \[s/m\].
    pub(crate) inv_velocity_scale: F64s<L>,
}

impl<const L: usize> WallLawLanes<L> {
    /// Every lane without a wall.
    pub(crate) fn ideal() -> Self {
        let (z, one, no) = (F64s::splat(0.0), F64s::splat(1.0), Mask([false; L]));
        Self {
            stiffness: z,
            damping: z,
            scale: one,
            wall: no,
            unilateral: no,
            friction: no,
            viscous: z,
            coulomb: z,
            coulomb_on: no,
            inv_velocity_scale: one,
        }
    }

    /// Lane `i` takes a wall with contact law `law` (Kelvin-Voigt; any other law gives zero
    /// stiffness and damping), whether it `exists`, is `unilateral`, and its `friction`.
    pub(crate) fn set(&mut self, i: usize, law: ContactLaw, exists: bool, unilateral: bool, friction: &Friction) {
        let (k, b) = match law {
            ContactLaw::KelvinVoigt { stiffness, damping } => (stiffness, damping),
            _ => (0.0, 0.0),
        };
        self.stiffness.0[i] = k;
        self.damping.0[i] = b;
        self.scale.0[i] = if k > 0.0 { k } else { 1.0 };
        self.wall.0[i] = exists;
        self.unilateral.0[i] = unilateral;
        self.friction.0[i] = friction.exists();
        self.viscous.0[i] = friction.viscous;
        self.coulomb.0[i] = friction.coulomb;
        self.coulomb_on.0[i] = friction.coulomb > 0.0;
        self.inv_velocity_scale.0[i] = 1.0 / friction.velocity_scale;
    }

    /// The Kelvin-Voigt normal force ([`kelvin_voigt_of`]) at penetration `d` \[m\] and its rate
    /// `dd` \[m/s\].
    #[inline(always)]
    pub(crate) fn normal_force<V: Vf64<L>>(&self, d: V, dd: V) -> V {
        kelvin_voigt_of(v::<V, L>(self.stiffness), v(self.damping), d, dd)
    }

    /// The contact mode's guard ([`mode_guard_of`]) at penetration `d` \[m\] and its rate `dd`
    /// \[m/s\].
    #[inline(always)]
    pub(crate) fn guard<V: Vf64<L>>(&self, in_contact: V::Mask, d: V, dd: V) -> V {
        let kv = kelvin_voigt_indicator_of(v::<V, L>(self.stiffness), v(self.damping), v(self.scale), d, dd);
        mode_guard_of(m(self.wall), m(self.unilateral), in_contact, kv, d)
    }
}
