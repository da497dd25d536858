//! Rigid multibody dynamics of a floating base carrying a kinematic tree (the `multirotor`
//! family, `scenario-contract-multirotor.md`): the model a URDF describes, and Featherstone's
//! algorithms on it (R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer 2008; "RBDA"
//! below).
//!
//! ## The model
//! A [`TreeBuilder`] takes links (each with an optional [`Inertia`]) and joints between them
//! (revolute, continuous, prismatic, fixed: [`JointKind`]) exactly as a URDF lists them, and
//! [`TreeBuilder::build`] turns them into a [`Multibody`]: the root link is the floating base;
//! every fixed joint is merged into its parent (its link's inertia added to the parent body, its
//! frame kept as a [`Frame`] on that body); the non-fixed joints are the **actuated joints**, in
//! the order they were added (the URDF file's order, the contract's input and CSV order), each
//! moving one body. The builder rejects loops (a link with two parents, or links no path from
//! the root reaches), moving links without inertia, non-positive inertias, zero axes and more
//! than [`MAX_JOINTS`] actuated joints, naming the link or joint by its index
//! ([`BuildError`]); the URDF layer (`aeroarm_sim::urdf`) maps the index to the element's name
//! and line.
//!
//! ## Frames and conventions
//! - Inertial frame: x forward, y left, z up (the 3-D contract), gravity [`Multibody::gravity`]
//!   (default `[0, 0, -9.81]` m/s^2).
//! - Body frames are the URDF link frames: the base body's frame is the root link frame (the
//!   contract's base position `p` is its origin, not the centre of mass); a moving body's frame
//!   is its joint's frame, which URDF makes the child link's frame. The joint axis is in that
//!   frame; at `q = 0` the frame sits at the joint's `<origin>` in the parent.
//! - Spatial vectors are `[linear; angular]` ([`spatial`], Pinocchio's ordering), each in the
//!   coordinates of its body's frame.
//! - **Generalized velocity** `nu = [v_b, omega, qd]` ([`DofVector`], `6 + n` entries used): the
//!   base's *body-frame* twist (`v_b = R^T p_dot`, `omega` the body rates, `omega^ = R^T R_dot`)
//!   then the joint rates. Why the body frame: every recursion of the algorithms propagates
//!   twists in body coordinates, the base's included, so the base needs no special case; it is
//!   Pinocchio's `JointModelFreeFlyer` velocity, so the mass matrix, inverse and forward dynamics
//!   compare with Pinocchio's number for number (`crates/py/tests/test_multibody.py`); and the
//!   contract's state (inertial `p_dot`, body `omega`) is one rotation away
//!   ([`State::from_contract`], [`State::p_dot`], [`Multibody::p_ddot`]). The generalized
//!   accelerations are the time derivatives of those components: `[v_b_dot, omega_dot, qdd]`,
//!   with `p_ddot = R (v_b_dot + omega x v_b)`.
//! - Generalized forces in the same rows: the base rows are a wrench on the base `[force;
//!   torque about the base origin]` in base coordinates, then the joint efforts [N m or N].
//!
//! ## The algorithms and which is the oracle
//! [`Multibody::aba`] (the articulated-body algorithm, RBDA Table 9.6 with the floating base,
//! O(n)) is the forward dynamics the plant integrates. [`Multibody::crba`] (composite rigid
//! bodies, RBDA Table 6.2, the mass matrix M) and [`Multibody::rnea`] (recursive Newton-Euler,
//! RBDA Table 5.1, `tau = M a + h`) are its test oracles: they share no code path with ABA's
//! articulated inertias, and `M qdd + h = tau` checks ABA against them both ways (the tests
//! below); RNEA alone is exact by construction (Newton and Euler per body, no elimination), so
//! it is the reference for the others. All three are checked against Pinocchio in the Python
//! suite.
//!
//! Gravity enters as Featherstone's fictitious base acceleration `-g` (RBDA sec. 5.3), applied
//! to the base's body-frame acceleration and propagated, so it costs nothing per body.
//!
//! Joint damping (`<dynamics damping>`) is kept per joint; [`Multibody::forward_dynamics`] adds
//! `-damping qd_j` to the efforts before ABA. `aba`, `rnea`, `crba` are the pure rigid-body
//! algorithms (as Pinocchio's).
//!
//! Everything is allocation-free (fixed maximum sizes: [`MAX_JOINTS`] actuated joints,
//! [`MAX_LINKS`] links before merging); the loops run over the model's actual size only.

pub mod dynamics;
mod lanes;
pub mod spatial;

pub use dynamics::{ArmReaction, ArmTerms, Energy, Kinematics, Loads, PointJacobian, Tree};
pub use spatial::{Force, Inertia, Motion, Scalar, Transform};

use nalgebra::{SMatrix, SVector, Vector3};

/// The most actuated (non-fixed) joints a tree may have.
pub const MAX_JOINTS: usize = 12;
/// The most bodies: the base and one per actuated joint.
pub const MAX_BODIES: usize = MAX_JOINTS + 1;
/// The most generalized velocities: 6 for the base, one per actuated joint.
pub const MAX_DOF: usize = 6 + MAX_JOINTS;
/// The most links (before fixed joints are merged) a [`TreeBuilder`] takes.
pub const MAX_LINKS: usize = 48;

/// Joint positions [rad or m] (or rates, efforts), actuated-joint order; `n` entries used.
pub type JointVector<T = f64> = SVector<T, MAX_JOINTS>;
/// Generalized velocities `[v_b, omega, qd]` (or accelerations, forces); `6 + n` entries used.
pub type DofVector<T = f64> = SVector<T, MAX_DOF>;
/// A matrix over the generalized velocities (the mass matrix); the top-left `6 + n` block used.
pub type DofMatrix = SMatrix<f64, MAX_DOF, MAX_DOF>;

/// The URDF joint types the tree takes (`floating` and `planar` are not: the base is the only
/// floating joint).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis, within limits \[rad\].
    Revolute,
    /// Rotation about the axis without limits \[rad\] (the same dynamics as revolute; the angle is
    /// not wrapped).
    Continuous,
    /// Translation along the axis \[m\].
    Prismatic,
    /// No motion: merged into the parent body.
    Fixed,
}

impl JointKind {
    /// True for the joints that rotate (revolute, continuous).
    pub fn is_rotational(self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Continuous)
    }
}

/// A joint as URDF gives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSpec {
    /// The type.
    pub kind: JointKind,
    /// The child link frame's pose in the parent link frame at `q = 0` (`<origin>`).
    pub origin: Transform,
    /// The axis in the child (joint) frame (`<axis xyz>`, default `[1, 0, 0]`); normalized by
    /// [`TreeBuilder::build`].
    pub axis: Vector3<f64>,
    /// Viscous damping `<dynamics damping>` [N m s/rad or N s/m] (>= 0).
    pub damping: f64,
    /// `<limit effort>` [N m or N]: the command's bound (`f64::INFINITY` when unset).
    pub effort: f64,
    /// `<limit lower>` [rad or m] (`-inf` when unset).
    pub lower: f64,
    /// `<limit upper>` [rad or m] (`+inf` when unset).
    pub upper: f64,
}

impl JointSpec {
    /// A joint of `kind` at `origin` about (or along) `axis`, no damping, no limits.
    pub fn new(kind: JointKind, origin: Transform, axis: Vector3<f64>) -> Self {
        Self { kind, origin, axis, damping: 0.0, effort: f64::INFINITY, lower: f64::NEG_INFINITY, upper: f64::INFINITY }
    }
}

/// Where a link sits once fixed joints are merged: the body it belongs to and its frame's pose
/// in that body's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// 0 the base, `j + 1` the body of actuated joint `j`.
    pub body: usize,
    /// The link frame's pose in the body frame.
    pub placement: Transform,
}

/// What [`TreeBuilder`] rejects; indices are the builder's link and joint indices (the order of
/// [`TreeBuilder::add_link`] and [`TreeBuilder::add_joint`] calls).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BuildError {
    /// More than [`MAX_LINKS`] links.
    TooManyLinks,
    /// More than [`MAX_JOINTS`] actuated joints (the joint that is one too many).
    TooManyJoints {
        /// Joint index.
        joint: usize,
    },
    /// A joint names a link index that does not exist.
    NoSuchLink {
        /// Joint index.
        joint: usize,
    },
    /// A joint's child link already has a parent joint: a loop (URDF trees have none).
    SecondParent {
        /// The second joint.
        joint: usize,
        /// Its child link.
        link: usize,
    },
    /// A joint whose parent is its child.
    SelfLoop {
        /// Joint index.
        joint: usize,
    },
    /// No link without a parent (every link is some joint's child: a loop).
    NoRoot,
    /// More than one link without a parent (two trees).
    TwoRoots {
        /// The first root.
        first: usize,
        /// The second root.
        second: usize,
    },
    /// A link the root does not reach (it sits on a closed chain of joints).
    Unreachable {
        /// Link index.
        link: usize,
    },
    /// A link moved by a non-fixed joint (or the root) without an inertia.
    MissingInertia {
        /// Link index.
        link: usize,
    },
    /// A link whose inertia is not physical: on the root and a moving link the mass must be > 0
    /// and the tensor positive definite, or (not the root) both exactly zero with mass carried
    /// beyond the link (a massless stage); on a fixed link mass >= 0 and the tensor positive
    /// semi-definite; always symmetric with principal moments that satisfy the triangle
    /// inequality ([`Inertia::is_positive`]).
    BadInertia {
        /// Link index.
        link: usize,
    },
    /// A non-fixed joint whose axis is zero (or not finite).
    BadAxis {
        /// Joint index.
        joint: usize,
    },
    /// The mass matrix is singular at `q = 0` (massless links whose joints move the same way).
    SingularMassMatrix,
    /// A negative or non-finite damping.
    BadDamping {
        /// Joint index.
        joint: usize,
    },
}

impl core::fmt::Display for BuildError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            BuildError::TooManyLinks => write!(f, "more than {MAX_LINKS} links"),
            BuildError::TooManyJoints { joint } => {
                write!(f, "joint {joint}: more than {MAX_JOINTS} non-fixed joints")
            }
            BuildError::NoSuchLink { joint } => write!(f, "joint {joint} names a link that does not exist"),
            BuildError::SecondParent { joint, link } => {
                write!(f, "joint {joint}: link {link} already has a parent joint (a loop)")
            }
            BuildError::SelfLoop { joint } => write!(f, "joint {joint}: parent and child are the same link"),
            BuildError::NoRoot => write!(f, "every link has a parent joint (a loop): no root link"),
            BuildError::TwoRoots { first, second } => {
                write!(f, "links {first} and {second} both have no parent joint: two trees")
            }
            BuildError::Unreachable { link } => {
                write!(f, "link {link} is not reachable from the root (a closed chain)")
            }
            BuildError::MissingInertia { link } => write!(f, "link {link} moves but has no inertia"),
            BuildError::BadInertia { link } => {
                write!(f, "link {link}: the mass must be > 0 and the inertia positive definite, within the triangle inequality")
            }
            BuildError::BadAxis { joint } => write!(f, "joint {joint}: the axis is zero or not finite"),
            BuildError::SingularMassMatrix => {
                write!(f, "the mass matrix is singular at q = 0 (massless links whose joints move alike)")
            }
            BuildError::BadDamping { joint } => write!(f, "joint {joint}: damping must be finite and >= 0"),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct JointDecl {
    parent: usize,
    child: usize,
    spec: JointSpec,
}

/// Links and joints as a URDF lists them; [`TreeBuilder::build`] makes the [`Multibody`].
#[derive(Clone, Debug)]
pub struct TreeBuilder {
    links: [Option<Inertia>; MAX_LINKS],
    nlinks: usize,
    joints: [Option<JointDecl>; MAX_LINKS],
    njoints: usize,
}

impl Default for TreeBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl TreeBuilder {
    /// No links.
    pub fn new() -> Self {
        Self { links: [None; MAX_LINKS], nlinks: 0, joints: [None; MAX_LINKS], njoints: 0 }
    }

    /// Adds a link (its `<inertial>`, if any, in the link frame); returns its index.
    pub fn add_link(&mut self, inertia: Option<Inertia>) -> Result<usize, BuildError> {
        if self.nlinks == MAX_LINKS {
            return Err(BuildError::TooManyLinks);
        }
        self.links[self.nlinks] = inertia;
        self.nlinks += 1;
        Ok(self.nlinks - 1)
    }

    /// Adds a joint from link `parent` to link `child` (indices from [`TreeBuilder::add_link`]);
    /// returns the joint's index.
    pub fn add_joint(&mut self, parent: usize, child: usize, spec: JointSpec) -> Result<usize, BuildError> {
        if self.njoints == MAX_LINKS {
            return Err(BuildError::TooManyLinks);
        }
        self.joints[self.njoints] = Some(JointDecl { parent, child, spec });
        self.njoints += 1;
        Ok(self.njoints - 1)
    }

    /// The floating-base tree: checks, merges fixed joints, orders the bodies.
    pub fn build(&self) -> Result<Multibody, BuildError> {
        let nl = self.nlinks;
        // parent joint of each link
        let mut parent_joint = [usize::MAX; MAX_LINKS];
        for (j, d) in self.joints[..self.njoints].iter().enumerate() {
            let d = d.as_ref().expect("joint slot");
            if d.parent >= nl || d.child >= nl {
                return Err(BuildError::NoSuchLink { joint: j });
            }
            if d.parent == d.child {
                return Err(BuildError::SelfLoop { joint: j });
            }
            if parent_joint[d.child] != usize::MAX {
                return Err(BuildError::SecondParent { joint: j, link: d.child });
            }
            parent_joint[d.child] = j;
        }
        let mut root = usize::MAX;
        for (l, &pj) in parent_joint[..nl].iter().enumerate() {
            if pj == usize::MAX {
                if root != usize::MAX {
                    return Err(BuildError::TwoRoots { first: root, second: l });
                }
                root = l;
            }
        }
        if root == usize::MAX {
            return Err(BuildError::NoRoot);
        }
        // actuated index of each joint (declaration order of the non-fixed ones)
        let mut actuated = [usize::MAX; MAX_LINKS];
        let mut n = 0;
        for (j, d) in self.joints[..self.njoints].iter().enumerate() {
            let d = d.as_ref().expect("joint slot");
            if d.spec.kind != JointKind::Fixed {
                if n == MAX_JOINTS {
                    return Err(BuildError::TooManyJoints { joint: j });
                }
                let a = d.spec.axis;
                if !(a.iter().all(|x| x.is_finite()) && a.norm() > 0.0) {
                    return Err(BuildError::BadAxis { joint: j });
                }
                if !(d.spec.damping.is_finite() && d.spec.damping >= 0.0) {
                    return Err(BuildError::BadDamping { joint: j });
                }
                actuated[j] = n;
                n += 1;
            }
        }
        // inertia checks
        for (l, (link, &pj)) in self.links[..nl].iter().zip(&parent_joint).enumerate() {
            let moving = l == root || self.joints[pj].as_ref().expect("joint slot").spec.kind != JointKind::Fixed;
            match (link, moving) {
                (None, true) => return Err(BuildError::MissingInertia { link: l }),
                // a massless stage (mass 0, tensor 0) between two joints: checked below, once
                // the mass it carries is known
                (Some(i), true) if l != root && i.mass == 0.0 && i.inertia == nalgebra::Matrix3::zeros() => {}
                (Some(i), true) if !i.is_positive() => return Err(BuildError::BadInertia { link: l }),
                (Some(i), false) if !i.is_nonnegative() => return Err(BuildError::BadInertia { link: l }),
                _ => {}
            }
        }
        let mut mb = Multibody {
            n,
            parent: [0; MAX_JOINTS],
            order: [0; MAX_JOINTS],
            origin: [Transform::identity(); MAX_JOINTS],
            kind: [JointKind::Revolute; MAX_JOINTS],
            axis: [Vector3::x(); MAX_JOINTS],
            unit_row: [GENERAL_AXIS; MAX_JOINTS],
            plain_origin: [false; MAX_JOINTS],
            damping: JointVector::zeros(),
            effort: JointVector::repeat(f64::INFINITY),
            lower: JointVector::repeat(f64::NEG_INFINITY),
            upper: JointVector::repeat(f64::INFINITY),
            inertia: [Inertia::zero(); MAX_BODIES],
            inertia6: [nalgebra::Matrix6::zeros(); MAX_BODIES],
            links: [Frame { body: 0, placement: Transform::identity() }; MAX_LINKS],
            nlinks: nl,
            root,
            gravity: Vector3::new(0.0, 0.0, -9.81),
        };
        // walk the tree from the root, parents before children (depth first, children in
        // declaration order); `reached` guards against links on a closed chain
        let mut reached = [false; MAX_LINKS];
        let mut stack = [0usize; MAX_LINKS];
        let mut top = 1;
        stack[0] = root;
        reached[root] = true;
        mb.links[root] = Frame { body: 0, placement: Transform::identity() };
        let mut k = 0; // position in the processing order
        while top > 0 {
            top -= 1;
            let l = stack[top];
            let frame = mb.links[l];
            if let Some(i) = &self.links[l] {
                let b = frame.body;
                mb.inertia[b] = mb.inertia[b].merged(&i.transformed(&frame.placement));
            }
            // children, pushed in reverse so the first declared is processed first
            for j in (0..self.njoints).rev() {
                let d = self.joints[j].as_ref().expect("joint slot");
                if d.parent != l {
                    continue;
                }
                let c = d.child;
                reached[c] = true;
                if d.spec.kind == JointKind::Fixed {
                    mb.links[c] = Frame { body: frame.body, placement: frame.placement.compose(&d.spec.origin) };
                } else {
                    let a = actuated[j];
                    mb.parent[a] = frame.body;
                    mb.origin[a] = frame.placement.compose(&d.spec.origin);
                    mb.kind[a] = d.spec.kind;
                    mb.axis[a] = d.spec.axis.normalize();
                    mb.unit_row[a] = unit_row(d.spec.kind, &mb.axis[a]);
                    mb.plain_origin[a] = mb.origin[a].rotation == nalgebra::Matrix3::identity();
                    mb.damping[a] = d.spec.damping;
                    mb.effort[a] = d.spec.effort;
                    mb.lower[a] = d.spec.lower;
                    mb.upper[a] = d.spec.upper;
                    mb.links[c] = Frame { body: a + 1, placement: Transform::identity() };
                }
                stack[top] = c;
                top += 1;
            }
            if l != root && self.joints[parent_joint[l]].as_ref().expect("joint slot").spec.kind != JointKind::Fixed {
                mb.order[k] = mb.links[l].body - 1;
                k += 1;
            }
        }
        if let Some(l) = (0..nl).find(|&l| !reached[l]) {
            return Err(BuildError::Unreachable { link: l });
        }
        debug_assert_eq!(k, n);
        for b in 0..=n {
            mb.inertia6[b] = mb.inertia[b].matrix();
        }
        // a massless moving link must carry mass (a massless stage of a multi-joint arm: the
        // 3-D ducted fan's lateral slide), and the joints must not be redundant (two parallel
        // slides on a massless stage): the mass matrix at q = 0 must be positive definite
        let mut carried = [0.0; MAX_BODIES];
        for (c, i) in carried.iter_mut().zip(&mb.inertia).take(n + 1) {
            *c = i.mass;
        }
        for &j in mb.order[..n].iter().rev() {
            carried[mb.parent[j]] += carried[j + 1];
        }
        for l in 0..nl {
            let b = mb.links[l].body;
            if b != 0 && mb.links[l].placement == Transform::identity() && carried[b] == 0.0 {
                return Err(BuildError::BadInertia { link: l });
            }
        }
        let mut m = mb.crba(&State::default());
        for i in mb.dofs()..MAX_DOF {
            m[(i, i)] = 1.0;
        }
        if m.cholesky().is_none() {
            return Err(BuildError::SingularMassMatrix);
        }
        Ok(mb)
    }
}

/// A floating base and its tree of actuated joints (fixed joints merged), built by
/// [`TreeBuilder::build`]. Body 0 is the base; body `j + 1` moves with actuated joint `j`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Multibody {
    n: usize,
    /// Parent body of each joint's body.
    parent: [usize; MAX_JOINTS],
    /// Joints in processing order (every parent before its children).
    order: [usize; MAX_JOINTS],
    /// Joint frame in the parent body frame at q = 0.
    origin: [Transform; MAX_JOINTS],
    kind: [JointKind; MAX_JOINTS],
    /// Unit axis in the joint frame.
    axis: [Vector3<f64>; MAX_JOINTS],
    /// The row (0..6) of the motion subspace's one non-zero entry, 1, when the axis is a
    /// coordinate axis (`<axis xyz="0 0 1">`, the usual URDF case), else [`GENERAL_AXIS`]: the
    /// algorithms then read `S^T f` as one entry and `I S` as one column (the same numbers as
    /// the products by zeros and one, without them).
    unit_row: [u8; MAX_JOINTS],
    /// Whether the joint's `<origin>` has no rotation (exactly the identity): the joint's
    /// rotation is then the body's, without the product by the identity.
    plain_origin: [bool; MAX_JOINTS],
    damping: JointVector,
    effort: JointVector,
    lower: JointVector,
    upper: JointVector,
    /// Each body's inertia in its frame (fixed children merged).
    inertia: [Inertia; MAX_BODIES],
    /// The same as 6x6 spatial inertias ([`Inertia::matrix`]), cached for ABA and CRBA.
    inertia6: [nalgebra::Matrix6<f64>; MAX_BODIES],
    links: [Frame; MAX_LINKS],
    nlinks: usize,
    root: usize,
    /// Gravity g0 in the inertial frame [m/s^2] (default `[0, 0, -9.81]`).
    pub gravity: Vector3<f64>,
}

impl Multibody {
    /// Number of actuated joints `n`.
    pub fn joints(&self) -> usize {
        self.n
    }

    /// Number of generalized velocities, `6 + n`.
    pub fn dofs(&self) -> usize {
        6 + self.n
    }

    /// The kind of actuated joint `j` (never [`JointKind::Fixed`]).
    pub fn kind(&self, j: usize) -> JointKind {
        self.kind[j]
    }

    /// The parent body of actuated joint `j` (0 the base, `k + 1` joint k's body).
    pub fn parent(&self, j: usize) -> usize {
        self.parent[j]
    }

    /// The unit axis of actuated joint `j`, in its frame.
    pub fn axis(&self, j: usize) -> Vector3<f64> {
        self.axis[j]
    }

    /// Joint `j`'s frame in its parent body frame at `q = 0`.
    pub fn origin(&self, j: usize) -> Transform {
        self.origin[j]
    }

    /// Joint damping coefficients (URDF `<dynamics damping>`), actuated order.
    pub fn damping(&self) -> &JointVector {
        &self.damping
    }

    /// Sets joint damping (e.g. 0 for the energy tests).
    pub fn set_damping(&mut self, damping: &JointVector) {
        self.damping = *damping;
    }

    /// Effort bounds `<limit effort>` (`inf` when unset), actuated order.
    pub fn effort(&self) -> &JointVector {
        &self.effort
    }

    /// Lower position limits (`-inf` when unset), actuated order.
    pub fn lower(&self) -> &JointVector {
        &self.lower
    }

    /// Upper position limits (`+inf` when unset), actuated order.
    pub fn upper(&self) -> &JointVector {
        &self.upper
    }

    /// Body `b`'s inertia in its frame (fixed links merged).
    pub fn body_inertia(&self, b: usize) -> &Inertia {
        &self.inertia[b]
    }

    /// The total mass \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.inertia[..=self.n].iter().map(|i| i.mass).sum()
    }

    /// Where builder link `l` sits (body and placement).
    pub fn link_frame(&self, l: usize) -> Option<Frame> {
        (l < self.nlinks).then(|| self.links[l])
    }

    /// The root link's builder index.
    pub fn root_link(&self) -> usize {
        self.root
    }

    /// The base's frame (the root link's).
    pub fn base_frame(&self) -> Frame {
        Frame { body: 0, placement: Transform::identity() }
    }

    /// The tree's structure with its own numbers: the algorithms' scalar path ([`Tree`]).
    #[inline(always)]
    pub fn tree(&self) -> Tree<'_, f64> {
        Tree {
            mb: self,
            origin: &self.origin,
            axis: &self.axis,
            inertia: &self.inertia,
            inertia6: &self.inertia6,
            damping: &self.damping,
            gravity: &self.gravity,
        }
    }

    /// Whether `other` has this tree's structure (size, order, parents, joint kinds, axis and
    /// origin shortcuts, rotors aside): the trees one batch of lanes shares ([`Tree`]).
    pub fn same_structure(&self, other: &Multibody) -> bool {
        self.n == other.n
            && self.parent == other.parent
            && self.order == other.order
            && self.kind == other.kind
            && self.unit_row == other.unit_row
            && self.plain_origin == other.plain_origin
    }

    /// The joint's motion subspace `S_j` in its body frame: `[0; axis]` rotational, `[axis; 0]`
    /// prismatic.
    #[inline(always)]
    pub fn subspace(&self, j: usize) -> Motion {
        self.tree().subspace(j)
    }

    /// Body `j + 1`'s pose in its parent body at joint position `q_j`: the origin, then the
    /// joint's rotation about (or translation along) its axis. About a coordinate axis the
    /// rotation is [`spatial::rot_unit`] (Rodrigues' numbers without the products by zero), and
    /// an origin without rotation is not multiplied in: the same numbers either way.
    #[inline(always)]
    pub fn joint_transform(&self, j: usize, q: f64) -> Transform {
        self.tree().joint_transform(j, q)
    }

    /// `S_j^T f`: the component of a force along joint `j`'s motion subspace.
    #[inline(always)]
    pub(crate) fn s_dot(&self, j: usize, f: &Force) -> f64 {
        self.tree().s_dot(j, f)
    }

    /// `I S_j` for a 6x6 (rigid or articulated) inertia `I`.
    #[inline(always)]
    pub(crate) fn times_s(&self, j: usize, i: &nalgebra::Matrix6<f64>) -> Force {
        self.tree().times_s(j, i)
    }

    /// The same tree with the coordinate-axis and plain-origin shortcuts off (every joint taken
    /// as general): the tests compare the two paths.
    #[cfg(test)]
    pub(crate) fn without_shortcuts(&self) -> Self {
        Self { unit_row: [GENERAL_AXIS; MAX_JOINTS], plain_origin: [false; MAX_JOINTS], ..*self }
    }

    /// The damping efforts `-damping_j qd_j`.
    pub fn damping_efforts(&self, qd: &JointVector) -> JointVector {
        self.tree().damping_efforts(qd)
    }
}

/// [`Multibody`]'s marker of a joint whose axis is not a coordinate axis.
const GENERAL_AXIS: u8 = u8::MAX;

/// The row of `S`'s one non-zero entry when `axis` is exactly a coordinate axis `e_k`: `k`
/// (prismatic, `S = [e_k; 0]`) or `3 + k` (rotational, `S = [0; e_k]`); else [`GENERAL_AXIS`].
fn unit_row(kind: JointKind, axis: &Vector3<f64>) -> u8 {
    let k = match (0..3).find(|&k| axis[k] == 1.0) {
        Some(k) if (0..3).all(|i| i == k || axis[i] == 0.0) => k as u8,
        _ => return GENERAL_AXIS,
    };
    if kind == JointKind::Prismatic {
        k
    } else {
        3 + k
    }
}

/// The configuration and velocity of a [`Multibody`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<T = f64> {
    /// The base's pose in the inertial frame: `R` (body to inertial) and the root link frame's
    /// origin `p` \[m\].
    pub base: Transform<T>,
    /// Joint positions (actuated order) [rad or m].
    pub q: JointVector<T>,
    /// Generalized velocity `[v_b, omega, qd]` (base twist in base coordinates).
    pub v: DofVector<T>,
}

impl Default for State<f64> {
    fn default() -> Self {
        Self { base: Transform::identity(), q: JointVector::zeros(), v: DofVector::zeros() }
    }
}

impl<T: Scalar> State<T> {
    /// From the contract's state: `p` \[m\], `R` (body to inertial), joints, inertial `p_dot`
    /// [m/s], body rates `omega` [rad/s], joint rates.
    pub fn from_contract(
        p: Vector3<T>,
        r: nalgebra::Matrix3<T>,
        q: &JointVector<T>,
        p_dot: Vector3<T>,
        omega: Vector3<T>,
        qd: &JointVector<T>,
    ) -> Self {
        let vb = r.transpose() * p_dot;
        let mut v = DofVector::zeros();
        v.fixed_rows_mut::<3>(0).copy_from(&vb);
        v.fixed_rows_mut::<3>(3).copy_from(&omega);
        v.fixed_rows_mut::<MAX_JOINTS>(6).copy_from(qd);
        Self { base: Transform { rotation: r, translation: p }, q: *q, v }
    }

    /// The inertial velocity of the base origin `p_dot = R v_b` [m/s].
    pub fn p_dot(&self) -> Vector3<T> {
        self.base.rotation * self.v.fixed_rows::<3>(0)
    }

    /// The body rates omega [rad/s].
    pub fn omega(&self) -> Vector3<T> {
        self.v.fixed_rows::<3>(3).into_owned()
    }

    /// The joint rates.
    pub fn qd(&self) -> JointVector<T> {
        self.v.fixed_rows::<MAX_JOINTS>(6).into_owned()
    }
}

#[cfg(test)]
mod tests;
