//! Spatial algebra (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 2) on plain
//! nalgebra types, in the ordering Pinocchio uses: a motion is `[v (linear); w (angular)]`, a
//! force `[f (force); n (torque)]`, both 6-vectors in the coordinates of one frame, the moment
//! and the linear velocity taken at that frame's origin.
//!
//! A [`Transform`] `(R, p)` is the pose of a frame B in a frame A: `x_A = R x_B + p` (Pinocchio's
//! `SE3`, the URDF `<origin>`). The helpers below move motions and forces between the two
//! frames without forming 6x6 matrices; [`Transform::motion_matrix`] gives the 6x6 form where
//! an algorithm needs it (articulated inertias).

use crate::lanes::Real;
use nalgebra::{
    ClosedAddAssign, ClosedDivAssign, ClosedMulAssign, ClosedSubAssign, Matrix3, Matrix6, Vector3, Vector6,
};

/// The scalar of the algorithms: `f64` (the scalar path) or lanes of `f64` side by side
/// ([`crate::lanes::F64s`], the batched multirotor), i.e. a [`Real`] that nalgebra's fixed-size
/// vectors and matrices take (nalgebra's `Scalar` with the closed arithmetic and `Zero`/`One`).
///
/// Why nalgebra's types and not plain arrays: the scalar path is written with nalgebra's
/// fixed-size products, and those are generic code (no `f64` specialisation: nalgebra hands only
/// dynamically sized products to `matrixmultiply`), so instantiating the same source for lanes
/// performs each lane's scalar operations in the scalar order, bit for bit, while the `f64`
/// instantiation stays the code it was. Plain arrays would have needed a copy of nalgebra's
/// summation orders (its dot products, `gemv`) to keep the scalar trajectories' bits.
pub trait Scalar:
    Real
    + nalgebra::Scalar
    + ClosedAddAssign
    + ClosedSubAssign
    + ClosedMulAssign
    + ClosedDivAssign
    + num_traits::Zero
    + num_traits::One
{
}

impl<T> Scalar for T where
    T: Real
        + nalgebra::Scalar
        + ClosedAddAssign
        + ClosedSubAssign
        + ClosedMulAssign
        + ClosedDivAssign
        + num_traits::Zero
        + num_traits::One
{
}

/// A spatial motion (twist or acceleration) `[linear; angular]` [m/s, rad/s] (or their rates).
pub type Motion<T = f64> = Vector6<T>;
/// A spatial force (wrench) `[force; torque about the frame origin]` [N, N m].
pub type Force<T = f64> = Vector6<T>;

/// The skew-symmetric matrix of `v`: `hat(v) x = v x x`.
#[inline(always)]
pub fn hat<T: Scalar>(v: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -v[2], v[1], v[2], z, -v[0], -v[1], v[0], z)
}

#[inline(always)]
pub(crate) fn lin<T: Scalar>(m: &Vector6<T>) -> Vector3<T> {
    Vector3::new(m[0], m[1], m[2])
}

#[inline(always)]
pub(crate) fn ang<T: Scalar>(m: &Vector6<T>) -> Vector3<T> {
    Vector3::new(m[3], m[4], m[5])
}

#[inline(always)]
pub(crate) fn join<T: Scalar>(l: &Vector3<T>, a: &Vector3<T>) -> Vector6<T> {
    Vector6::new(l[0], l[1], l[2], a[0], a[1], a[2])
}

/// Motion cross product `v x_m u` (Featherstone's `v x`): `[w x u_l + v_l x u_w; w x u_w]`.
#[inline(always)]
pub fn cross_motion<T: Scalar>(v: &Motion<T>, u: &Motion<T>) -> Motion<T> {
    let (vl, vw) = (lin(v), ang(v));
    let (ul, uw) = (lin(u), ang(u));
    join(&(vw.cross(&ul) + vl.cross(&uw)), &vw.cross(&uw))
}

/// Force cross product `v x_f f` (Featherstone's `v x*`): `[w x f; w x n + v_l x f]`.
#[inline(always)]
pub fn cross_force<T: Scalar>(v: &Motion<T>, f: &Force<T>) -> Force<T> {
    let (vl, vw) = (lin(v), ang(v));
    let (ff, fn_) = (lin(f), ang(f));
    join(&vw.cross(&ff), &(vw.cross(&fn_) + vl.cross(&ff)))
}

/// The pose of a frame B in a frame A: `x_A = rotation x_B + translation` [-, m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform<T = f64> {
    /// Rotation from B to A.
    pub rotation: Matrix3<T>,
    /// B's origin in A \[m\].
    pub translation: Vector3<T>,
}

impl Default for Transform<f64> {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform<f64> {
    /// The identity.
    pub fn identity() -> Self {
        Self { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }

    /// A pure translation.
    pub fn from_translation(p: Vector3<f64>) -> Self {
        Self { rotation: Matrix3::identity(), translation: p }
    }

    /// The URDF `<origin xyz rpy>`: `R = Rz(yaw) Ry(pitch) Rx(roll)` (fixed axes X, Y, Z), then
    /// the translation `xyz` \[m\].
    pub fn from_xyz_rpy(xyz: Vector3<f64>, rpy: Vector3<f64>) -> Self {
        Self { rotation: rot_rpy(rpy), translation: xyz }
    }

    /// The inverse pose (A in B).
    pub fn inverse(&self) -> Transform {
        let rt = self.rotation.transpose();
        Transform { rotation: rt, translation: -(rt * self.translation) }
    }

    /// The 6x6 matrix of [`Transform::motion_to_child`] (`B X_A`); its transpose is
    /// [`Transform::force_to_parent`].
    pub fn motion_matrix(&self) -> Matrix6<f64> {
        let rt = self.rotation.transpose();
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-(rt * hat(&self.translation))));
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&rt);
        x
    }
}

impl<T: Scalar> Transform<T> {
    /// The identity (of any scalar; [`Transform::identity`] for `f64`).
    #[inline(always)]
    pub fn eye() -> Self {
        Transform { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }

    /// `self * other`: the pose of C in A when `self` is B in A and `other` is C in B.
    #[inline(always)]
    pub fn compose(&self, other: &Transform<T>) -> Transform<T> {
        Transform {
            rotation: self.rotation * other.rotation,
            translation: self.translation + self.rotation * other.translation,
        }
    }

    /// A point of B in A's coordinates.
    #[inline(always)]
    pub fn act_point(&self, x: &Vector3<T>) -> Vector3<T> {
        self.rotation * x + self.translation
    }

    /// A motion in B's coordinates re-expressed in A's (`A X_B v`).
    #[inline(always)]
    pub fn motion_to_parent(&self, v: &Motion<T>) -> Motion<T> {
        let w = self.rotation * ang(v);
        join(&(self.rotation * lin(v) + self.translation.cross(&w)), &w)
    }

    /// A motion in A's coordinates re-expressed in B's (`B X_A v`).
    #[inline(always)]
    pub fn motion_to_child(&self, v: &Motion<T>) -> Motion<T> {
        let rt = self.rotation.transpose();
        let w = ang(v);
        join(&(rt * (lin(v) - self.translation.cross(&w))), &(rt * w))
    }

    /// A force in B's coordinates (moment about B's origin) re-expressed in A's.
    #[inline(always)]
    pub fn force_to_parent(&self, f: &Force<T>) -> Force<T> {
        let ff = self.rotation * lin(f);
        join(&ff, &(self.rotation * ang(f) + self.translation.cross(&ff)))
    }

    /// A force in A's coordinates re-expressed in B's.
    #[inline(always)]
    pub fn force_to_child(&self, f: &Force<T>) -> Force<T> {
        let rt = self.rotation.transpose();
        let ff = lin(f);
        join(&(rt * ff), &(rt * (ang(f) - self.translation.cross(&ff))))
    }
}

/// A symmetric 6x6 inertia-like matrix (a rigid or articulated inertia, `[lin; ang]` ordering)
/// given in B's coordinates, re-expressed in A's, `x` being B's pose in A: `A X*_B I B X_A`
/// ([`Transform::force_to_parent`] after `I` after [`Transform::motion_to_child`]), by 3x3
/// blocks (about a third of the multiplications of the two 6x6 products, and no 6x6
/// temporaries). With `I = [[A, B], [B^T, C]]` and the rotated blocks `A' = R A R^T` (likewise
/// B', C'): `[[A', B' - A' p^], [(B' - A' p^)^T, C' + p^ B' + (p^ B')^T - p^ A' p^]]`.
#[inline(always)]
pub fn inertia_to_parent<T: Scalar>(x: &Transform<T>, i: &Matrix6<T>) -> Matrix6<T> {
    let mut out = Matrix6::zeros();
    add_inertia_to_parent(x, i, &mut out);
    out
}

/// `out += A X*_B I B X_A` ([`inertia_to_parent`] added into `out`: what ABA and CRBA do with a
/// child's inertia, without a 6x6 temporary). `I` must be symmetric (every rigid, composite and
/// articulated inertia is): the symmetric blocks `A'`, `C'` and the result are computed on and
/// above the diagonal and mirrored, so the result is exactly symmetric, and the products by
/// `p^` are cross products (`A' p^` has the rows `a_k x p`, `p^ B'` the columns `p x b_k`).
#[inline(always)]
pub fn add_inertia_to_parent<T: Scalar>(x: &Transform<T>, i: &Matrix6<T>, out: &mut Matrix6<T>) {
    let r = &x.rotation;
    let a = sym_congruence(r, &i.fixed_view::<3, 3>(0, 0).into_owned());
    let b = r * i.fixed_view::<3, 3>(0, 3) * r.transpose();
    let c = sym_congruence(r, &i.fixed_view::<3, 3>(3, 3).into_owned());
    let p = &x.translation;
    // A' p^ (its rows a_k x p, A' symmetric), p^ B' and p^ (A' p^) (their columns p x ...)
    let mut ap = Matrix3::zeros();
    let mut pb = Matrix3::zeros();
    let mut pap = Matrix3::zeros();
    for k in 0..3 {
        let row = a.column(k).cross(p);
        ap[(k, 0)] = row[0];
        ap[(k, 1)] = row[1];
        ap[(k, 2)] = row[2];
    }
    for k in 0..3 {
        pb.set_column(k, &p.cross(&b.column(k)));
        pap.set_column(k, &p.cross(&ap.column(k)));
    }
    for col in 0..3 {
        for row in 0..3 {
            out[(row, col)] += a[(row, col)];
            let b2 = b[(row, col)] - ap[(row, col)];
            out[(row, col + 3)] += b2;
            out[(col + 3, row)] += b2;
        }
        for row in 0..=col {
            // C' + p^ B' + (p^ B')^T - p^ A' p^, symmetric
            let v = c[(row, col)] + pb[(row, col)] + pb[(col, row)] - pap[(row, col)];
            out[(row + 3, col + 3)] += v;
            if row != col {
                out[(col + 3, row + 3)] += v;
            }
        }
    }
}

/// `R S R^T` for a symmetric `S`, computed on and above the diagonal and mirrored.
#[inline(always)]
fn sym_congruence<T: Scalar>(r: &Matrix3<T>, s: &Matrix3<T>) -> Matrix3<T> {
    let m = r * s;
    let mut out = Matrix3::zeros();
    for col in 0..3 {
        for row in 0..=col {
            let v = m[(row, 0)] * r[(col, 0)] + m[(row, 1)] * r[(col, 1)] + m[(row, 2)] * r[(col, 2)];
            out[(row, col)] = v;
            out[(col, row)] = v;
        }
    }
    out
}

/// `Rz(rpy[2]) Ry(rpy[1]) Rx(rpy[0])`.
pub fn rot_rpy(rpy: Vector3<f64>) -> Matrix3<f64> {
    let (sr, cr) = libm::sincos(rpy[0]);
    let (sp, cp) = libm::sincos(rpy[1]);
    let (sy, cy) = libm::sincos(rpy[2]);
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// The rotation by `angle` \[rad\] about the coordinate axis `e_k` (`k` = 0, 1, 2): the entries
/// [`rot_axis`] gives for that axis (`1 - (1 - cos)` on the diagonal, as Rodrigues' formula
/// rounds it), without its products by zero.
#[inline(always)]
pub fn rot_unit<T: Scalar>(k: usize, angle: T) -> Matrix3<T> {
    let (s, c) = angle.sincos();
    let (one, z) = (T::one(), T::zero());
    let d = one - (one - c);
    match k {
        0 => Matrix3::new(one, z, z, z, d, -s, z, s, d),
        1 => Matrix3::new(d, z, s, z, one, z, -s, z, d),
        _ => Matrix3::new(d, -s, z, s, d, z, z, z, one),
    }
}

/// The rotation by `angle` \[rad\] about the unit `axis` (Rodrigues).
#[inline(always)]
pub fn rot_axis<T: Scalar>(axis: &Vector3<T>, angle: T) -> Matrix3<T> {
    let (s, c) = angle.sincos();
    let k = hat(axis);
    Matrix3::identity() + k * s + k * k * (T::one() - c)
}

/// The inertia of one rigid body: mass `m` \[kg\], centre of mass `com` \[m\] and the inertia
/// tensor about the centre of mass `inertia` [kg m^2], both in the coordinates of the frame the
/// value is attached to (a URDF link frame, or a body frame after merging).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia<T = f64> {
    /// m \[kg\]
    pub mass: T,
    /// Centre of mass \[m\].
    pub com: Vector3<T>,
    /// Inertia tensor about the centre of mass [kg m^2] (symmetric).
    pub inertia: Matrix3<T>,
}

impl Default for Inertia<f64> {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia<f64> {
    /// No mass.
    pub fn zero() -> Self {
        Self { mass: 0.0, com: Vector3::zeros(), inertia: Matrix3::zeros() }
    }

    /// The URDF `<inertial>`: mass, the inertial frame's pose `origin` in the link frame and the
    /// tensor `inertia` (ixx ixy ixz / iyy iyz / izz) in the inertial frame's axes.
    pub fn from_urdf(mass: f64, origin: &Transform, inertia: &Matrix3<f64>) -> Self {
        Self { mass, com: origin.translation, inertia: origin.rotation * inertia * origin.rotation.transpose() }
    }

    /// The same body seen from a frame A, when `self` is given in B and `x` is B in A.
    pub fn transformed(&self, x: &Transform) -> Self {
        Self {
            mass: self.mass,
            com: x.act_point(&self.com),
            inertia: x.rotation * self.inertia * x.rotation.transpose(),
        }
    }

    /// The rigid union of two bodies given in the same frame (parallel-axis theorem).
    pub fn merged(&self, other: &Inertia) -> Self {
        let m = self.mass + other.mass;
        if m == 0.0 {
            return Self { inertia: self.inertia + other.inertia, ..Self::zero() };
        }
        let c = (self.com * self.mass + other.com * other.mass) / m;
        let shift = |i: &Inertia| {
            let d = i.com - c;
            i.inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * i.mass
        };
        Self { mass: m, com: c, inertia: shift(self) + shift(other) }
    }

    /// The 6x6 spatial inertia about the frame origin, `[lin; ang]` ordering:
    /// `[[m I, -m c^], [m c^, I_c - m c^ c^]]`.
    pub fn matrix(&self) -> Matrix6<f64> {
        let m = self.mass;
        let ch = hat(&self.com);
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * m));
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-ch * m));
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(ch * m));
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&(self.inertia - ch * ch * m));
        x
    }

    /// True when the mass is positive and the tensor about the centre of mass is that of a real
    /// body: symmetric, positive definite, and its principal moments satisfy the triangle
    /// inequality `I_1 + I_2 >= I_3` (every mass distribution does: `I_1 + I_2 - I_3 = 2 sum m
    /// x_3^2`; MuJoCo rejects tensors that break it).
    pub fn is_positive(&self) -> bool {
        self.mass > 0.0 && self.tensor_ok(true)
    }

    /// True when the mass is non-negative and the tensor symmetric, positive semi-definite and
    /// within the triangle inequality (a massless or point-mass body), which a fixed link may
    /// carry.
    pub fn is_nonnegative(&self) -> bool {
        self.mass >= 0.0 && self.tensor_ok(false)
    }

    fn tensor_ok(&self, definite: bool) -> bool {
        let i = &self.inertia;
        let scale = i.abs().max();
        if !(scale.is_finite() && i.iter().all(|x| x.is_finite())) {
            return false;
        }
        if (i - i.transpose()).abs().max() > 1e-12 * scale {
            return false;
        }
        if scale == 0.0 {
            return !definite;
        }
        let e = i.symmetric_eigenvalues();
        let tol = 1e-9 * scale;
        let min = e.min();
        let ok_sign = if definite { min > 0.0 } else { min >= -tol };
        ok_sign && e[0] + e[1] >= e[2] - tol && e[1] + e[2] >= e[0] - tol && e[0] + e[2] >= e[1] - tol
    }
}

impl<T: Scalar> Inertia<T> {
    /// The momentum `I v` of the body moving with the twist `v` (same frame): `h_l = m (v_l +
    /// w x c)`, `h_w = I_c w + c x h_l`.
    #[inline(always)]
    pub fn apply(&self, v: &Motion<T>) -> Force<T> {
        let w = ang(v);
        let hl = (lin(v) + w.cross(&self.com)) * self.mass;
        join(&hl, &(self.inertia * w + self.com.cross(&hl)))
    }
}
