//! The parts of a 3-D display list ([`crate::scene3d::Scene3`]): values posing frames
//! ([`Chan`]), points posed by moving frames ([`Pt3`], [`Frame3`]), the shapes and depth layers
//! of its items, the vehicle as bodies of solids ([`Vehicle3`], [`Body3`], [`Solid`]), and what
//! the scene needs of the run (geometry, wall quad, framing).

use crate::orbit::{add, mul, norm, scale, sub, M3, V3};
use crate::scene::{Rgba, Style};
use serde_json::{json, Value};

/// `name` as a `&'static str` (the display list names its channels by static strings; a
/// multirotor's columns, `q_<joint>`, `thrust_<i>`, are only known from its file). Each distinct
/// name is leaked once and reused after, so the memory is bounded by the distinct names a
/// process sees (a few per URDF).
pub fn intern(name: &str) -> &'static str {
    static NAMES: std::sync::Mutex<Vec<&'static str>> = std::sync::Mutex::new(Vec::new());
    let mut names = NAMES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(n) = names.iter().find(|n| **n == name) {
        return n;
    }
    let n: &'static str = Box::leak(name.to_string().into_boxed_str());
    names.push(n);
    n
}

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
    /// A joint's: `R_of · fixed · rot_axis(axis, angle)` (the parent frame `of`'s axes, the
    /// joint's `<origin rpy>`, then the rotation about the unit `axis` by the channel; a
    /// prismatic or fixed joint has the angle `Const(0)`).
    Joint {
        /// The parent frame.
        of: usize,
        /// The joint origin's rotation in the parent frame, rows.
        fixed: M3,
        /// The unit axis in the joint frame.
        axis: V3,
        /// The joint angle \[rad\].
        angle: Chan,
    },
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

// -------------------------------------------------------------------------------------------------
// The vehicle: bodies of solids

/// A solid's shape in its own frame \[m\] (a cylinder's and a disc's axis along its z).
#[derive(Clone, Debug, PartialEq)]
pub enum Solid {
    /// A box of edge lengths `size`, centred: its six faces.
    Box {
        /// Edge lengths \[m\].
        size: V3,
    },
    /// A cylinder, centred: its two end rings (`sides` points each) and `generators` lines
    /// between them.
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Length \[m\].
        length: f64,
        /// Points per ring.
        sides: usize,
        /// Lines along the side.
        generators: usize,
    },
    /// A sphere: its three great circles through the frame's axes.
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
    /// A disc in the frame's x-y plane (a rotor, a fan): one ring of `sides` points.
    Disc {
        /// Radius \[m\].
        radius: f64,
        /// Points of the ring.
        sides: usize,
    },
}

/// One solid of a body, posed in the body's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// The shape.
    pub solid: Solid,
    /// Its centre in the body frame \[m\].
    pub at: V3,
    /// Its axes in the body frame, rows.
    pub rot: M3,
    /// Faces and rings.
    pub face: Style,
    /// A cylinder's side lines.
    pub edge: Style,
    /// The name of its first item (the viewer's tests look items up by name).
    pub name: Option<&'static str>,
}

/// One rigid body of the vehicle: a frame of the scene (posed per row) and its solids.
#[derive(Clone, Debug, PartialEq)]
pub struct Body3 {
    /// The link's name.
    pub name: String,
    /// The frame (index into `Scene3::frames`) it moves with.
    pub frame: usize,
    /// Its solids.
    pub parts: Vec<Part>,
}

fn ring(f: usize, part: &Part, r: f64, z: f64, n: usize, plane: usize) -> Vec<Pt3> {
    (0..n)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            let (c, s) = (r * a.cos(), r * a.sin());
            let l = match plane {
                0 => [c, s, z],
                1 => [z, c, s],
                _ => [s, z, c],
            };
            Pt3 { f, p: add(part.at, mul(&part.rot, l)), along: Vec::new() }
        })
        .collect()
}

impl Body3 {
    /// The body's items (layer `body`), in part order: a box's six faces, a cylinder's two rings
    /// then its side lines, a sphere's three circles, a disc's ring.
    pub fn items(&self) -> Vec<Item3> {
        let f = self.frame;
        let mut out = Vec::new();
        for part in &self.parts {
            let first = out.len();
            let put = |out: &mut Vec<Item3>, pts: Vec<Pt3>, closed: bool, style: Style| {
                out.push(Item3 {
                    shape: Shape3::Path { pts, closed },
                    style,
                    when: None,
                    layer: Layer::Body,
                    name: None,
                });
            };
            let at = |l: V3| Pt3 { f, p: add(part.at, mul(&part.rot, l)), along: Vec::new() };
            match part.solid {
                Solid::Box { size } => {
                    let h = size.map(|v| 0.5 * v);
                    // faces of constant coordinate k = ±h_k, corners counter-clockwise
                    for k in 0..3 {
                        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
                        for side in [-1.0, 1.0] {
                            let corner = |u: f64, v: f64| {
                                let mut l = [0.0; 3];
                                l[k] = side * h[k];
                                l[a] = u * h[a];
                                l[b] = v * h[b];
                                at(l)
                            };
                            let pts = vec![corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)];
                            put(&mut out, pts, true, part.face);
                        }
                    }
                }
                Solid::Cylinder { radius, length, sides, generators } => {
                    let half = 0.5 * length;
                    for z in [-half, half] {
                        put(&mut out, ring(f, part, radius, z, sides, 0), true, part.face);
                    }
                    for k in 0..generators {
                        let a = 2.0 * std::f64::consts::PI * k as f64 / generators as f64;
                        let (x, y) = (radius * a.cos(), radius * a.sin());
                        put(&mut out, vec![at([x, y, -half]), at([x, y, half])], false, part.edge);
                    }
                }
                Solid::Sphere { radius } => {
                    for plane in 0..3 {
                        put(&mut out, ring(f, part, radius, 0.0, 24, plane), true, part.face);
                    }
                }
                Solid::Disc { radius, sides } => put(&mut out, ring(f, part, radius, 0.0, sides, 0), true, part.face),
            }
            if let Some(it) = out.get_mut(first) {
                it.name = part.name;
            }
            // every ring of a named cylinder carries the name (the duct's two rings)
            if let (Solid::Cylinder { .. }, Some(n)) = (&part.solid, part.name) {
                if let Some(it) = out.get_mut(first + 1) {
                    it.name = Some(n);
                }
            }
        }
        out
    }

    /// The solids as view.html's data carries them: `{name, frame, parts: [{k: box | cylinder |
    /// sphere | disc, at, rot, size | radius, length}]}`.
    pub fn json(&self) -> Value {
        let parts: Vec<Value> = self
            .parts
            .iter()
            .map(|p| {
                let mut o = match p.solid {
                    Solid::Box { size } => json!({"k": "box", "size": size}),
                    Solid::Cylinder { radius, length, .. } => {
                        json!({"k": "cylinder", "radius": radius, "length": length})
                    }
                    Solid::Sphere { radius } => json!({"k": "sphere", "radius": radius}),
                    Solid::Disc { radius, .. } => json!({"k": "disc", "radius": radius}),
                };
                o["at"] = json!(p.at);
                o["rot"] = json!(p.rot);
                o
            })
            .collect();
        json!({"name": self.name, "frame": self.frame, "parts": parts})
    }
}

/// A vehicle as the scene draws it: the frames it adds (after the scene's own five, each posed
/// from earlier frames and the row's columns), its bodies of solids, its marks (forces, axes,
/// labels: layer `body`), the point the effector frame sits at, and its legend entries. The
/// 3-D ducted fan and every URDF multirotor are one of these ([`crate::vehicle3d`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Vehicle3 {
    /// Frames appended after [`frame::SETPOINT`], in order.
    pub frames: Vec<Frame3>,
    /// The bodies.
    pub bodies: Vec<Body3>,
    /// Forces, axes and labels, drawn after the bodies' solids in list order.
    pub marks: Vec<Item3>,
    /// The end effector's point (the origin of [`frame::EFFECTOR`]).
    pub effector: Pt3,
    /// Legend entries (between the trace's and the contact force's).
    pub legend: Vec<(Rgba, String)>,
}
