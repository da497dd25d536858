//! Rotors (`[[rotors]]`, the contract's "Rotors"): each applies the force `T_i a_i` at `r_i`
//! and the reaction torque `-s_i k_m,i T_i a_i` to the base link (`a_i` the unit thrust axis,
//! `s_i` = +1 for a rotor turning counter-clockwise about `+a_i`, `k_m,i` the drag torque per
//! unit thrust \[m\]), with a first-order lag `T_dot = (T_cmd - T) / tau_i` when `tau_i > 0`.
//!
//! The rotors' wrench on the base is linear in the thrusts: `w = A T`, `A`'s column i
//! `[a_i; r_i x a_i - s_i k_m,i a_i]` (force, then torque about the base origin: the ordering of
//! [`crate::multibody::spatial::Force`]; base frame).
//! [`Allocation`] inverts it for the controllers.

use super::MAX_ROTORS;
use crate::params::Range;
use nalgebra::{SMatrix, SVector, Vector3, Vector6};

/// One rotor (the contract's `[[rotors]]` table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rotor {
    /// Position r_i in the base link frame \[m\].
    pub position: Vector3<f64>,
    /// Unit thrust axis a_i in the base link frame.
    pub axis: Vector3<f64>,
    /// +1 counter-clockwise about +axis, -1 clockwise.
    pub spin: f64,
    /// Drag torque per unit thrust k_m \[m\].
    pub drag: f64,
    /// The thrust's actuator range \[N\].
    pub thrust: Range,
    /// The motor lag's time constant \[s\] (0: ideal).
    pub time_constant: f64,
}

impl Rotor {
    /// The unused slot: no thrust at all.
    pub const NONE: Rotor = Rotor {
        position: Vector3::new(0.0, 0.0, 0.0),
        axis: Vector3::new(0.0, 0.0, 1.0),
        spin: 1.0,
        drag: 0.0,
        thrust: Range::new(0.0, 0.0),
        time_constant: 0.0,
    };

    /// The wrench per unit thrust `[a; r x a - s k_m a]` on the base (base frame, about its
    /// origin): column i of `A`.
    #[inline]
    pub fn unit_wrench(&self) -> Vector6<f64> {
        let t = self.position.cross(&self.axis) - self.axis * (self.spin * self.drag);
        Vector6::new(self.axis[0], self.axis[1], self.axis[2], t[0], t[1], t[2])
    }
}

/// The layouts `layout = "quad-x" | "hex-x"` generates: `n` rotors at `arm_length` from the base
/// origin in its x-y plane, axes +z, the first at `first_angle` from +x and the others
/// counter-clockwise every `2 pi / n`, spins alternating from +1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Four rotors, rotor 1 between +x and +y (45 degrees).
    QuadX,
    /// Six rotors, rotor 1 on +x.
    HexX,
}

impl Layout {
    /// `"quad-x"`, `"hex-x"`.
    pub fn name(self) -> &'static str {
        match self {
            Layout::QuadX => "quad-x",
            Layout::HexX => "hex-x",
        }
    }
    /// Number of rotors.
    pub fn count(self) -> usize {
        match self {
            Layout::QuadX => 4,
            Layout::HexX => 6,
        }
    }
    /// The angle of rotor 1 from +x \[rad\].
    pub fn first_angle(self) -> f64 {
        match self {
            Layout::QuadX => core::f64::consts::FRAC_PI_4,
            Layout::HexX => 0.0,
        }
    }
    /// The rotor table it generates (the first [`Layout::count`] entries; the rest unused).
    pub fn rotors(self, arm_length: f64, drag: f64, thrust: Range, time_constant: f64) -> [Rotor; MAX_ROTORS] {
        let n = self.count();
        let mut out = [Rotor::NONE; MAX_ROTORS];
        for (i, r) in out.iter_mut().enumerate().take(n) {
            let angle = self.first_angle() + 2.0 * core::f64::consts::PI * i as f64 / n as f64;
            let (s, c) = libm::sincos(angle);
            *r = Rotor {
                position: Vector3::new(arm_length * c, arm_length * s, 0.0),
                axis: Vector3::new(0.0, 0.0, 1.0),
                spin: if i % 2 == 0 { 1.0 } else { -1.0 },
                drag,
                thrust,
                time_constant,
            };
        }
        out
    }
}

/// The allocation matrix `A` of the first `count` rotors (6 x [`MAX_ROTORS`]; unused columns 0).
pub fn allocation_matrix(rotors: &[Rotor; MAX_ROTORS], count: usize) -> SMatrix<f64, 6, MAX_ROTORS> {
    let mut a = SMatrix::<f64, 6, MAX_ROTORS>::zeros();
    for (i, r) in rotors.iter().enumerate().take(count) {
        a.set_column(i, &r.unit_wrench());
    }
    a
}

/// The rotors' wrench `A T` on the base (base frame, `[force; torque]`).
pub fn wrench(rotors: &[Rotor; MAX_ROTORS], thrust: &[f64]) -> Vector6<f64> {
    let mut w = Vector6::zeros();
    for (r, t) in rotors.iter().zip(thrust) {
        w += r.unit_wrench() * *t;
    }
    w
}

/// Control allocation: thrusts for a commanded base wrench.
///
/// 1. `T = A^+ w` (Moore-Penrose pseudo-inverse, from the SVD): the least-squares thrusts, exact
///    when `w` is in A's range (for coplanar rotors with parallel axes: any `[0, 0, F_z; M]`)
///    and inside every rotor's range.
/// 2. If a rotor leaves its range, the moments keep priority over the collective thrust: the
///    thrusts are shifted along the collective direction `c = A^+ [e_z; 0]` by the smallest
///    amount that brings every rotor into range.
/// 3. If no shift does, the moment part `A^+ [0; M]` is scaled by the largest factor in
///    [0, 1] for which a shift exists (bisection), keeping the moments' direction.
/// 4. The result is clamped to the ranges (a no-op unless even zero moments do not fit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Allocation {
    /// A^+ ([`MAX_ROTORS`] x 6).
    pub pinv: SMatrix<f64, MAX_ROTORS, 6>,
    /// The ranges.
    pub ranges: [Range; MAX_ROTORS],
    /// Number of rotors.
    pub count: usize,
}

impl Allocation {
    /// The allocation of a rotor table with `count` rotors.
    pub fn new(rotors: &[Rotor; MAX_ROTORS], count: usize) -> Self {
        let a = allocation_matrix(rotors, count);
        let pinv = a.pseudo_inverse(1e-9).unwrap_or_else(|_| SMatrix::zeros());
        Allocation { pinv, ranges: rotors.map(|r| r.thrust), count }
    }

    /// The thrusts for the wrench `w = [F; M]` (base frame) and whether any step past 1 was
    /// needed (saturation).
    pub fn allocate(&self, w: &Vector6<f64>) -> (SVector<f64, MAX_ROTORS>, bool) {
        let t = self.pinv * w;
        if self.fits(&t) {
            return (t, false);
        }
        let c = self.pinv * Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
        let force = self.pinv * Vector6::new(w[0], w[1], w[2], 0.0, 0.0, 0.0);
        let moment = t - force;
        let shifted = |s: f64| self.shift(&(force + moment * s), &c);
        if let Some(t) = shifted(1.0) {
            return (t, true);
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        if shifted(0.0).is_none() {
            return (self.clamp(&t), true);
        }
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if shifted(mid).is_some() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        (self.clamp(&shifted(lo).unwrap_or(t)), true)
    }

    fn fits(&self, t: &SVector<f64, MAX_ROTORS>) -> bool {
        (0..self.count).all(|i| self.ranges[i].contains(t[i]))
    }

    fn clamp(&self, t: &SVector<f64, MAX_ROTORS>) -> SVector<f64, MAX_ROTORS> {
        let mut out = *t;
        for i in 0..self.count {
            out[i] = self.ranges[i].clamp(t[i]).0;
        }
        out
    }

    /// `t + k c` with the `k` of smallest magnitude that puts every rotor in range, if any.
    fn shift(&self, t: &SVector<f64, MAX_ROTORS>, c: &SVector<f64, MAX_ROTORS>) -> Option<SVector<f64, MAX_ROTORS>> {
        let (mut kmin, mut kmax) = (f64::NEG_INFINITY, f64::INFINITY);
        for i in 0..self.count {
            let r = self.ranges[i];
            if c[i].abs() < 1e-12 {
                if !r.contains(t[i]) {
                    return None;
                }
                continue;
            }
            let (a, b) = ((r.lo - t[i]) / c[i], (r.hi - t[i]) / c[i]);
            kmin = kmin.max(a.min(b));
            kmax = kmax.min(a.max(b));
        }
        if kmin > kmax {
            return None;
        }
        let k = 0.0f64.clamp(kmin, kmax);
        Some(t + c * k)
    }
}
