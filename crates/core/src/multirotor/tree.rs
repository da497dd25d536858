//! The multirotor's kinematic tree: a floating base (body 0) and up to [`MAX_JOINTS`] bodies, each
//! attached to an earlier one by a revolute or prismatic joint, with its forward dynamics
//! (Featherstone's articulated-body algorithm, [`Tree::aba`]) and its inverse dynamics (recursive
//! Newton-Euler, [`Tree::rnea`]); [`Tree::aba`] is what the plant integrates, [`Tree::rnea`] is
//! what the reaction feed-forward and the gravity compensation of [`super::control`] evaluate
//! and the oracle the tests hold the forward dynamics to (`rnea(aba(tau)) = tau`, with the base's
//! residual wrench zero), beside the energy and momentum balances.
//!
//! ## Conventions (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 2, 7, 9)
//! - Spatial vectors are `[angular; linear]` in a body's own frame at its origin: a motion
//!   `v = [omega; v_O]`, a force `f = [n_O; f]`.
//! - A body's frame is its URDF link frame. Joint `i` places the child frame in the parent's by
//!   the URDF `<origin>` (rotation `E_o`, translation `r_o`) followed by the joint's motion about
//!   or along its `<axis>` `a` (in the child frame): revolute `Rot(a, q)`, prismatic `a q`. Motion
//!   subspace `S = [a; 0]` (revolute) or `[0; a]` (prismatic).
//! - The Plücker transform from parent to child coordinates is
//!   `X = [[E, 0], [-E r^, E]]` with `E = (E_o Rot)^T` and `r` the child origin in parent
//!   coordinates; forces go back with `X^T`.
//! - Gravity acts on each body as the external force `I_i [0; R_i^T g0]` (its weight at its
//!   centre of mass).
//!
//! Written here rather than taken from a crate: the core is `no_std` without an allocator and
//! the plant must be `Copy` (the runner copies it for a moving wall), which the rigid-body
//! crates on crates.io (`k`, `rapier`) are not.

use super::MAX_JOINTS;
use crate::spatial::rotation::hat;
use nalgebra::{Matrix3, Matrix6, Rotation3, Unit, Vector3, Vector6};

/// The kind of a moving joint (fixed joints are merged into their parents when a tree is built).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis (URDF `revolute` and `continuous`) \[rad\].
    Revolute,
    /// Translation along the axis (URDF `prismatic`) \[m\].
    Prismatic,
}

/// The mass properties of a body in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass m \[kg\].
    pub mass: f64,
    /// Centre of mass c \[m\], in the body frame.
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, in the body frame's axes \[kg m^2\].
    pub inertia: Matrix3<f64>,
}

impl Inertia {
    /// No mass.
    pub const ZERO: Self = Self {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// The spatial inertia at the frame origin:
    /// `[[I_c + m c^ c^T, m c^], [m c^T, m 1]]` (Featherstone eq. 2.63).
    pub fn spatial(&self) -> Matrix6<f64> {
        let cx = hat(&self.com);
        let m = self.mass;
        let mut s = Matrix6::zeros();
        s.fixed_view_mut::<3, 3>(0, 0).copy_from(&(self.inertia - cx * cx * m));
        s.fixed_view_mut::<3, 3>(0, 3).copy_from(&(cx * m));
        s.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cx.transpose() * m));
        s.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Matrix3::identity() * m));
        s
    }

    /// The sum of `self` and `other`, `other` given in a frame at `(rot, pos)` of this one
    /// (columns of `rot` its axes, `pos` its origin): how a fixed joint's child is merged.
    pub fn merged(&self, other: &Inertia, rot: &Matrix3<f64>, pos: &Vector3<f64>) -> Inertia {
        let m = self.mass + other.mass;
        if m <= 0.0 {
            return Inertia::ZERO;
        }
        let c2 = pos + rot * other.com;
        let com = (self.com * self.mass + c2 * other.mass) / m;
        let shift = |mass: f64, c: &Vector3<f64>| {
            let d = c - com;
            (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * mass
        };
        let inertia =
            self.inertia + shift(self.mass, &self.com) + rot * other.inertia * rot.transpose() + shift(other.mass, &c2);
        Inertia { mass: m, com, inertia }
    }
}

/// One body of the tree and the joint that attaches it to its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// The parent: 0 is the base, `k + 1` is body `k` (always an earlier body).
    pub parent: usize,
    /// The joint's kind.
    pub kind: JointKind,
    /// The joint's unit axis, in the child frame.
    pub axis: Vector3<f64>,
    /// The URDF `<origin>` rotation: the child frame's axes in the parent frame at q = 0.
    pub origin_rot: Matrix3<f64>,
    /// The URDF `<origin>` translation: the child frame's origin in the parent frame \[m\].
    pub origin_pos: Vector3<f64>,
    /// The body's mass properties (the link and every fixed child merged into it).
    pub inertia: Inertia,
    /// Viscous joint damping \[N m s/rad or N s/m\] (URDF `<dynamics damping>`).
    pub damping: f64,
}

impl Body {
    const NONE: Body = Body {
        parent: 0,
        kind: JointKind::Revolute,
        axis: Vector3::new(0.0, 0.0, 1.0),
        origin_rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        origin_pos: Vector3::new(0.0, 0.0, 0.0),
        inertia: Inertia::ZERO,
        damping: 0.0,
    };

    /// The child frame's rotation and origin in the parent frame at joint position `q`.
    #[inline]
    pub fn pose(&self, q: f64) -> (Matrix3<f64>, Vector3<f64>) {
        match self.kind {
            JointKind::Revolute => {
                let rot = Rotation3::from_axis_angle(&Unit::new_unchecked(self.axis), q);
                (self.origin_rot * rot.matrix(), self.origin_pos)
            }
            JointKind::Prismatic => (self.origin_rot, self.origin_pos + self.origin_rot * self.axis * q),
        }
    }

    /// The motion subspace S (6-vector).
    #[inline]
    pub fn subspace(&self) -> Vector6<f64> {
        let a = self.axis;
        match self.kind {
            JointKind::Revolute => Vector6::new(a[0], a[1], a[2], 0.0, 0.0, 0.0),
            JointKind::Prismatic => Vector6::new(0.0, 0.0, 0.0, a[0], a[1], a[2]),
        }
    }
}

/// A Plücker transform from frame A to frame B: B's coordinates are `E` times A's, B's origin is
/// at `r` (A coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Xform {
    /// Rotation A to B coordinates.
    pub e: Matrix3<f64>,
    /// B's origin in A \[m\].
    pub r: Vector3<f64>,
}

impl Xform {
    /// `X v` of a motion vector.
    #[inline]
    pub fn motion(&self, v: &Vector6<f64>) -> Vector6<f64> {
        let w = v.fixed_rows::<3>(0).into_owned();
        let lin = v.fixed_rows::<3>(3).into_owned();
        join(self.e * w, self.e * (lin - self.r.cross(&w)))
    }
    /// `X^T f` of a force vector (B to A).
    #[inline]
    pub fn force_back(&self, f: &Vector6<f64>) -> Vector6<f64> {
        let n = self.e.transpose() * f.fixed_rows::<3>(0);
        let lin = self.e.transpose() * f.fixed_rows::<3>(3);
        join(n + self.r.cross(&lin), lin)
    }
    /// The 6x6 matrix `[[E, 0], [-E r^, E]]`.
    pub fn matrix(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.e);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.e);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-self.e * hat(&self.r)));
        m
    }
}

/// `[a; b]`.
#[inline]
pub fn join(a: Vector3<f64>, b: Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a[0], a[1], a[2], b[0], b[1], b[2])
}

/// The motion cross product `v x m` (Featherstone's `crm(v) m`).
#[inline]
pub fn cross_motion(v: &Vector6<f64>, m: &Vector6<f64>) -> Vector6<f64> {
    let (w, vl) = (v.fixed_rows::<3>(0).into_owned(), v.fixed_rows::<3>(3).into_owned());
    let (mw, ml) = (m.fixed_rows::<3>(0).into_owned(), m.fixed_rows::<3>(3).into_owned());
    join(w.cross(&mw), w.cross(&ml) + vl.cross(&mw))
}

/// The force cross product `v x* f` (Featherstone's `crf(v) f`).
#[inline]
pub fn cross_force(v: &Vector6<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let (w, vl) = (v.fixed_rows::<3>(0).into_owned(), v.fixed_rows::<3>(3).into_owned());
    let (n, fl) = (f.fixed_rows::<3>(0).into_owned(), f.fixed_rows::<3>(3).into_owned());
    join(w.cross(&n) + vl.cross(&fl), w.cross(&fl))
}

/// The kinematic tree (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tree {
    /// The base's mass properties (the root link and its fixed children).
    pub base: Inertia,
    /// The bodies; the first `joints` are used.
    pub bodies: [Body; MAX_JOINTS],
    /// Number of moving joints (bodies).
    pub joints: usize,
}

/// The base's motion in the tree's terms: attitude, velocity and the joints.
#[derive(Clone, Copy, Debug)]
pub struct Configuration<'a> {
    /// Base rotation body to inertial.
    pub rot: Matrix3<f64>,
    /// Base origin, inertial \[m\].
    pub pos: Vector3<f64>,
    /// Base spatial velocity `[omega; R^T p_dot]`, base coordinates.
    pub velocity: Vector6<f64>,
    /// Joint positions (at least `joints`).
    pub q: &'a [f64],
    /// Joint rates.
    pub qd: &'a [f64],
}

/// Every body's pose and velocity at a configuration (index 0 the base, `k + 1` body `k`).
#[derive(Clone, Copy, Debug)]
pub struct Kinematics {
    /// Rotation body to inertial.
    pub rot: [Matrix3<f64>; MAX_JOINTS + 1],
    /// Origin, inertial \[m\].
    pub pos: [Vector3<f64>; MAX_JOINTS + 1],
    /// Parent-to-body transform (entry 0 unused).
    pub xform: [Xform; MAX_JOINTS + 1],
    /// Spatial velocity, body coordinates.
    pub vel: [Vector6<f64>; MAX_JOINTS + 1],
}

impl Kinematics {
    /// The inertial position and velocity of a point at `offset` in body `b`'s frame.
    #[inline]
    pub fn point(&self, b: usize, offset: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let v = &self.vel[b];
        let w = v.fixed_rows::<3>(0).into_owned();
        let lin = v.fixed_rows::<3>(3).into_owned();
        (self.pos[b] + self.rot[b] * offset, self.rot[b] * (lin + w.cross(offset)))
    }
}

/// What forward dynamics returns: the base's spatial acceleration (base coordinates) and the
/// joints' accelerations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Accelerations {
    /// `[omega_dot; a]`: the base's spatial acceleration; the classical acceleration of its origin
    /// is `a + omega x v_b` (base coordinates).
    pub base: Vector6<f64>,
    /// Joint accelerations.
    pub qdd: [f64; MAX_JOINTS],
}

impl Tree {
    /// A tree of the base alone.
    pub const fn rigid(base: Inertia) -> Self {
        Tree { base, bodies: [Body::NONE; MAX_JOINTS], joints: 0 }
    }

    /// The tree with one more body (`None` when it is full or the parent does not exist yet).
    pub fn with_body(mut self, body: Body) -> Option<Self> {
        if self.joints == MAX_JOINTS || body.parent > self.joints {
            return None;
        }
        self.bodies[self.joints] = body;
        self.joints += 1;
        Some(self)
    }

    /// The total mass \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.base.mass + self.bodies[..self.joints].iter().map(|b| b.inertia.mass).sum::<f64>()
    }

    /// The inertia of body `b` (0 the base).
    #[inline]
    pub fn inertia(&self, b: usize) -> &Inertia {
        if b == 0 {
            &self.base
        } else {
            &self.bodies[b - 1].inertia
        }
    }

    /// Poses and velocities of every body.
    pub fn kinematics(&self, c: &Configuration<'_>) -> Kinematics {
        let id = Xform { e: Matrix3::identity(), r: Vector3::zeros() };
        let mut k = Kinematics {
            rot: [c.rot; MAX_JOINTS + 1],
            pos: [c.pos; MAX_JOINTS + 1],
            xform: [id; MAX_JOINTS + 1],
            vel: [c.velocity; MAX_JOINTS + 1],
        };
        for (j, b) in self.bodies[..self.joints].iter().enumerate() {
            let i = j + 1;
            let (rot, pos) = b.pose(c.q[j]);
            let x = Xform { e: rot.transpose(), r: pos };
            k.rot[i] = k.rot[b.parent] * rot;
            k.pos[i] = k.pos[b.parent] + k.rot[b.parent] * pos;
            k.vel[i] = x.motion(&k.vel[b.parent]) + b.subspace() * c.qd[j];
            k.xform[i] = x;
        }
        k
    }

    /// The external force on each body from gravity `g0` (inertial) plus `ext[b]` (body
    /// coordinates, at its origin).
    fn loads(
        &self,
        k: &Kinematics,
        g0: &Vector3<f64>,
        ext: &[Vector6<f64>; MAX_JOINTS + 1],
    ) -> [Vector6<f64>; MAX_JOINTS + 1] {
        let mut f = *ext;
        for (b, fb) in f.iter_mut().enumerate().take(self.joints + 1) {
            let inr = self.inertia(b);
            let g = k.rot[b].transpose() * g0 * inr.mass;
            *fb += join(inr.com.cross(&g), g);
        }
        f
    }

    /// Forward dynamics by the articulated-body algorithm (floating base; Featherstone,
    /// Table 9.6): the accelerations under joint efforts `tau` (damping is the caller's), gravity
    /// `g0` \[m/s^2\] (inertial) and external forces `ext[b]` (body coordinates, at the body's
    /// origin; entry 0 the base).
    pub fn aba(
        &self,
        c: &Configuration<'_>,
        k: &Kinematics,
        tau: &[f64],
        g0: &Vector3<f64>,
        ext: &[Vector6<f64>; MAX_JOINTS + 1],
    ) -> Accelerations {
        let n = self.joints;
        let fx = self.loads(k, g0, ext);
        let mut ia = [Matrix6::zeros(); MAX_JOINTS + 1];
        let mut pa = [Vector6::zeros(); MAX_JOINTS + 1];
        let mut cc = [Vector6::zeros(); MAX_JOINTS + 1];
        for b in 0..=n {
            let i_b = self.inertia(b).spatial();
            pa[b] = cross_force(&k.vel[b], &(i_b * k.vel[b])) - fx[b];
            ia[b] = i_b;
        }
        for (j, b) in self.bodies[..n].iter().enumerate() {
            cc[j + 1] = cross_motion(&k.vel[j + 1], &(b.subspace() * c.qd[j]));
        }
        let mut u_vec = [Vector6::zeros(); MAX_JOINTS + 1];
        let mut d = [0.0; MAX_JOINTS + 1];
        let mut u = [0.0; MAX_JOINTS + 1];
        for j in (0..n).rev() {
            let (i, b) = (j + 1, &self.bodies[j]);
            let s = b.subspace();
            u_vec[i] = ia[i] * s;
            d[i] = s.dot(&u_vec[i]);
            u[i] = tau[j] - s.dot(&pa[i]);
            let ia_a = ia[i] - u_vec[i] * u_vec[i].transpose() / d[i];
            let pa_a = pa[i] + ia_a * cc[i] + u_vec[i] * (u[i] / d[i]);
            let xm = k.xform[i].matrix();
            ia[b.parent] += xm.transpose() * ia_a * xm;
            pa[b.parent] += k.xform[i].force_back(&pa_a);
        }
        let a0 = -(ia[0].cholesky().map(|ch| ch.solve(&pa[0])).unwrap_or_else(|| Vector6::repeat(f64::NAN)));
        let mut acc = [a0; MAX_JOINTS + 1];
        let mut qdd = [0.0; MAX_JOINTS];
        for (j, b) in self.bodies[..n].iter().enumerate() {
            let i = j + 1;
            let a = k.xform[i].motion(&acc[b.parent]) + cc[i];
            qdd[j] = (u[i] - u_vec[i].dot(&a)) / d[i];
            acc[i] = a + b.subspace() * qdd[j];
        }
        Accelerations { base: a0, qdd }
    }

    /// Inverse dynamics by recursive Newton-Euler with the base's motion given: with the base's
    /// spatial acceleration `a0` (base coordinates) and joint accelerations `qdd`, the joint
    /// efforts that produce them and the wrench the base exerts on the arm (base coordinates, at
    /// its origin) — minus the arm's reaction on the base. Gravity and `ext` as in
    /// [`Tree::aba`]; the base's own inertia and loads are not in it ([`Tree::base_residual`]).
    pub fn rnea(
        &self,
        c: &Configuration<'_>,
        k: &Kinematics,
        a0: &Vector6<f64>,
        qdd: &[f64],
        g0: &Vector3<f64>,
        ext: &[Vector6<f64>; MAX_JOINTS + 1],
    ) -> ([f64; MAX_JOINTS], Vector6<f64>) {
        let n = self.joints;
        let fx = self.loads(k, g0, ext);
        let mut acc = [*a0; MAX_JOINTS + 1];
        let mut f = [Vector6::zeros(); MAX_JOINTS + 1];
        for (j, b) in self.bodies[..n].iter().enumerate() {
            let i = j + 1;
            let s = b.subspace();
            acc[i] = k.xform[i].motion(&acc[b.parent]) + s * qdd[j] + cross_motion(&k.vel[i], &(s * c.qd[j]));
            let ib = b.inertia.spatial();
            f[i] = ib * acc[i] + cross_force(&k.vel[i], &(ib * k.vel[i])) - fx[i];
        }
        let mut tau = [0.0; MAX_JOINTS];
        for j in (0..n).rev() {
            let (i, b) = (j + 1, &self.bodies[j]);
            tau[j] = b.subspace().dot(&f[i]);
            let back = k.xform[i].force_back(&f[i]);
            f[b.parent] += back;
        }
        (tau, f[0])
    }

    /// The base's Newton-Euler residual `I_0 a0 + v0 x* I_0 v0 - f_ext,0 + f_arm` (zero when
    /// `a0` is the base's true acceleration): the wrench the base still lacks.
    pub fn base_residual(
        &self,
        k: &Kinematics,
        a0: &Vector6<f64>,
        f_arm: &Vector6<f64>,
        g0: &Vector3<f64>,
        ext: &[Vector6<f64>; MAX_JOINTS + 1],
    ) -> Vector6<f64> {
        let fx = self.loads(k, g0, ext);
        let i0 = self.base.spatial();
        i0 * a0 + cross_force(&k.vel[0], &(i0 * k.vel[0])) - fx[0] + f_arm
    }

    /// Kinetic energy `sum 1/2 v_b . I_b v_b` \[J\].
    pub fn kinetic_energy(&self, k: &Kinematics) -> f64 {
        (0..=self.joints).map(|b| 0.5 * k.vel[b].dot(&(self.inertia(b).spatial() * k.vel[b]))).sum()
    }

    /// Gravitational potential energy `-sum m_b g0 . c_b` \[J\] (inertial centres of mass).
    pub fn potential_energy(&self, k: &Kinematics, g0: &Vector3<f64>) -> f64 {
        (0..=self.joints)
            .map(|b| {
                let inr = self.inertia(b);
                -inr.mass * g0.dot(&(k.pos[b] + k.rot[b] * inr.com))
            })
            .sum()
    }

    /// Linear momentum \[kg m/s\] and angular momentum about the inertial origin \[kg m^2/s\],
    /// inertial.
    pub fn momentum(&self, k: &Kinematics) -> (Vector3<f64>, Vector3<f64>) {
        let (mut lin, mut ang) = (Vector3::zeros(), Vector3::zeros());
        for b in 0..=self.joints {
            let h = self.inertia(b).spatial() * k.vel[b];
            let l = k.rot[b] * h.fixed_rows::<3>(3);
            lin += l;
            ang += k.rot[b] * h.fixed_rows::<3>(0) + k.pos[b].cross(&l);
        }
        (lin, ang)
    }

    /// The centre of mass of the whole tree, inertial \[m\].
    pub fn center_of_mass(&self, k: &Kinematics) -> Vector3<f64> {
        let mut s = Vector3::zeros();
        for b in 0..=self.joints {
            let inr = self.inertia(b);
            s += (k.pos[b] + k.rot[b] * inr.com) * inr.mass;
        }
        s / self.total_mass()
    }
}
