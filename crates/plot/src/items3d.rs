//! The parts of a 3-D display list ([`crate::scene3d::Scene3`]): values posing frames
//! ([`Chan`]), points posed by moving frames ([`Pt3`], [`Frame3`]), the shapes and depth layers
//! of its items, and what the scene needs of the run (geometry, wall quad, framing).

use crate::orbit::{add, norm, scale, sub, V3};
use crate::scene::Style;
use serde_json::{json, Value};

// -------------------------------------------------------------------------------------------------
// The static part

/// A value posing a frame: a trajectory column, or a constant.
#[derive(Clone, Debug, PartialEq)]
pub enum Chan {
    /// The column's value at the instant.
    Col(&'static str),
    /// A fixed value.
    Const(f64),
}

impl Chan {
    pub(crate) fn json(&self) -> Value {
        match self {
            Chan::Col(c) => json!(c),
            Chan::Const(v) => json!(v),
        }
    }
}

/// A point of the static part: `p + Σ value(channel) d` in frame `f`'s axes, then placed by the
/// frame (`origin + R (..)`).
#[derive(Clone, Debug, PartialEq)]
pub struct Pt3 {
    /// Frame index into `Scene3::frames` (0: world).
    pub f: usize,
    /// Local position \[m\].
    pub p: V3,
    /// `(channel, d)`: move by the channel's value times `d`.
    pub along: Vec<(&'static str, V3)>,
}

/// A fixed point of frame `f`.
pub fn pt(f: usize, x: f64, y: f64, z: f64) -> Pt3 {
    Pt3 { f, p: [x, y, z], along: Vec::new() }
}

impl Pt3 {
    pub(crate) fn plus(mut self, ch: &'static str, d: V3) -> Self {
        self.along.push((ch, d));
        self
    }
    pub(crate) fn json(&self) -> Value {
        let mut v = vec![json!(self.f), json!(self.p[0]), json!(self.p[1]), json!(self.p[2])];
        if !self.along.is_empty() {
            v.push(Value::Array(self.along.iter().map(|(c, d)| json!([c, d[0], d[1], d[2]])).collect()));
        }
        Value::Array(v)
    }
}

/// How a frame's axes are posed.
#[derive(Clone, Debug, PartialEq)]
pub enum Rot {
    /// The world's axes.
    Identity,
    /// `Rz(yaw) Ry(pitch) Rx(roll)` of three channels `[roll, pitch, yaw]` (`rot_zyx`).
    Rpy([Chan; 3]),
    /// The wall basis of a normal `[n_x, n_y, n_z]` (`wall_basis`).
    Normal([Chan; 3]),
    /// The axes of an earlier frame.
    Of(usize),
}

/// A moving frame: its origin (a point of an earlier frame) and its axes.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame3 {
    /// Origin.
    pub origin: Pt3,
    /// Axes.
    pub rot: Rot,
}

/// Frame indices of `Scene3::frames`.
pub mod frame {
    /// World.
    pub const WORLD: usize = 0;
    /// Body: origin p = (x, y, z), axes R(roll, pitch, yaw).
    pub const BODY: usize = 1;
    /// Wall: origin the wall point, axes `super::wall_basis` of its normal (local z = n).
    pub const WALL: usize = 2;
    /// End effector: origin O_e = p + R [r + d_e, d_l, d_m − h], the wall's axes.
    pub const EFFECTOR: usize = 3;
    /// Set point: origin (x*, y*, z*), axes Rz(yaw*).
    pub const SETPOINT: usize = 4;
}

/// What an item is.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape3 {
    /// Polyline, or polygon when `closed`.
    Path {
        /// Vertices.
        pts: Vec<Pt3>,
        /// Closed (and filled if the style has a fill).
        closed: bool,
    },
    /// A dot of radius `r` \[px\].
    Dot {
        /// Centre.
        c: Pt3,
        /// Radius \[px\].
        r: f64,
    },
    /// An arrow, shaft `width` px.
    Arrow {
        /// Tail.
        from: Pt3,
        /// Tip.
        to: Pt3,
        /// Shaft width \[px\].
        width: f64,
    },
    /// Text at a point, offset \[px\] (right, down), size \[px\].
    Text {
        /// Anchor.
        at: Pt3,
        /// Offset \[px\].
        offset: [f64; 2],
        /// The text.
        text: String,
        /// Size \[px\].
        size: f64,
    },
    /// The path of three channels over the rows (a constant: that value), the whole run or up to
    /// the instant.
    Trace {
        /// x, y, z channels.
        xyz: [Chan; 3],
        /// Only the rows up to the instant (and the instant itself).
        upto: bool,
    },
}

/// How an item is ordered (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layer {
    /// Drawn first, in list order.
    Ground,
    /// The wall: before or after the body layer by the camera's side.
    Wall,
    /// Sorted far to near.
    Body,
}

impl Layer {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Layer::Ground => "ground",
            Layer::Wall => "wall",
            Layer::Body => "body",
        }
    }
}

/// A static primitive.
#[derive(Clone, Debug, PartialEq)]
pub struct Item3 {
    /// Geometry.
    pub shape: Shape3,
    /// Paint (arrows, dots and text take `fill`, else `stroke`, as their colour).
    pub style: Style,
    /// Drawn only when (channel > 0.5) equals the flag.
    pub when: Option<(&'static str, bool)>,
    /// Depth order.
    pub layer: Layer,
    /// A name the viewer's tests look items up by (`effector`, `f_c`, `wall`, ...).
    pub name: Option<&'static str>,
}

/// What the scene needs of the run besides its rows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry3 {
    /// Arm base offset r along x_b \[m\].
    pub r: f64,
    /// Arm base offset h below the c.g. \[m\].
    pub h: f64,
    /// Flap lever arm c \[m\].
    pub c: f64,
    /// Thrust upper limit \[N\] (0.45 m of arrow).
    pub thrust_max: f64,
    /// Largest |F_x|, |F_y| allowed \[N\] (0.15 m of arrow).
    pub flap_max: f64,
    /// The run's largest f_c \[N\] (0.25 m of arrow; 0: no arrow).
    pub max_fc: f64,
}

/// The wall quad in its own frame: `[u0, u1] x [v0, v1]` \[m\] along t1, t2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallQuad {
    /// Along t1.
    pub u: [f64; 2],
    /// Along t2.
    pub v: [f64; 2],
}

/// The framing of a run: a box \[m\] and its bounding sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds3 {
    /// Smallest corner.
    pub lo: V3,
    /// Largest corner.
    pub hi: V3,
}

impl Bounds3 {
    /// Centre.
    pub fn centre(&self) -> V3 {
        scale(add(self.lo, self.hi), 0.5)
    }
    /// Half the diagonal.
    pub fn radius(&self) -> f64 {
        0.5 * norm(sub(self.hi, self.lo))
    }
}
