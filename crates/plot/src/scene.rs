//! The animation's scene, drawn once: a display list of a few primitives in world coordinates
//! (metres, y up) that every renderer draws — the GIFs of `aeroarm animate` ([`crate::raster`],
//! tiny-skia), every run's `view.html` and the live page (`crates/cli/assets/viewer.js`, a generic
//! canvas renderer of the same primitives).
//!
//! The scene at one instant: the wall at x-bar (hatched, labelled), the ground (y = 0), the
//! ducted-fan body tilted by theta, the arm's two prismatic links with O_m = p_m^i and the end
//! effector O_e = p_e^i (from [`aeroarm_core::planar::kinematics`]), the thrust T along the body y axis
//! (0.45 m = the thrust limit), the flap force F at the vanes, the contact force f_c on the end
//! effector along -x (0.25 m = the run's largest f_c), the UAV's trace and its set point.
//!
//! Two forms of the same list:
//! - [`Scene::display_list`]: the primitives resolved at one [`State`], in world coordinates;
//! - [`Scene::to_json`]: the compact form embedded in view.html — the *static part* (every
//!   primitive once, its points given in one of a few moving frames: world, body, O_m, O_e, set
//!   point, contact point) plus, per row, the values of the *channels* that pose those frames and
//!   scale the arrows. Channels are trajectory columns (`x`, `y`, `theta`, `T`, `F`, `f_c`,
//!   `contact`, `x_ref`, `y_ref`) and the derived ones of [`DERIVED`] (p_m, p_e),
//!   computed here from the kinematics. [`Scene::display_list`] is exactly this form evaluated,
//!   so the two cannot drift apart.

use aeroarm_core::planar::{kinematics, Coords};
use serde_json::{json, Value};
use std::fmt::Write as _;

/// An sRGB colour with alpha.
pub type Rgba = [u8; 4];

const fn hex(v: u32) -> Rgba {
    [(v >> 16) as u8, (v >> 8) as u8, v as u8, 255]
}

const fn alpha(c: Rgba, a: u8) -> Rgba {
    [c[0], c[1], c[2], a]
}

/// The scene's colours.
pub mod color {
    use super::{hex, Rgba};
    /// Background.
    pub const BG: Rgba = hex(0xfbfbfd);
    /// Metre grid.
    pub const GRID: Rgba = hex(0xe6e8ee);
    /// Grid labels.
    pub const GRID_TEXT: Rgba = hex(0x8a90a0);
    /// Duct outline.
    pub const DUCT: Rgba = hex(0x3d4a5c);
    /// Duct walls.
    pub const DUCT_FILL: Rgba = hex(0x5b6b82);
    /// Rotor.
    pub const FAN: Rgba = hex(0x1f2733);
    /// Hub and struts.
    pub const HUB: Rgba = hex(0x8795a8);
    /// Control vanes and the flap force.
    pub const VANE: Rgba = hex(0xe08a1e);
    /// Arm housings.
    pub const ARM: Rgba = hex(0x6b7280);
    /// Arm rods.
    pub const ARM_ROD: Rgba = hex(0x9aa3af);
    /// End effector (free).
    pub const EFFECTOR: Rgba = hex(0x111827);
    /// Wall edge.
    pub const WALL: Rgba = hex(0xb08d6a);
    /// Wall.
    pub const WALL_FILL: Rgba = hex(0xefe3d3);
    /// Ground.
    pub const GROUND: Rgba = hex(0x7c8a6a);
    /// Ground fill.
    pub const GROUND_FILL: Rgba = hex(0xe3e8da);
    /// The trace so far.
    pub const TRACE: Rgba = hex(0x2563eb);
    /// The whole path.
    pub const GHOST: Rgba = hex(0xc7d2fe);
    /// Set point.
    pub const SETPOINT: Rgba = hex(0x16a34a);
    /// Thrust.
    pub const THRUST: Rgba = hex(0x7c3aed);
    /// Contact force, and the end effector in contact.
    pub const CONTACT: Rgba = hex(0xdc2626);
    /// Text.
    pub const TEXT: Rgba = hex(0x1f2937);
    /// White.
    pub const WHITE: Rgba = hex(0xffffff);
}
use color::*;

/// How a path or circle is painted. Line widths are in pixels, at least `width_m` metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// Fill colour (closed paths, circles).
    pub fill: Option<Rgba>,
    /// Stroke colour.
    pub stroke: Option<Rgba>,
    /// Stroke width \[px\].
    pub width: f64,
    /// Minimum stroke width \[m\] (0: none).
    pub width_m: f64,
    /// Dash length \[px\] (0: solid).
    pub dash: f64,
}

impl Style {
    /// Filled, no stroke.
    pub const fn fill(c: Rgba) -> Self {
        Self { fill: Some(c), stroke: None, width: 0.0, width_m: 0.0, dash: 0.0 }
    }
    /// Stroked, `w` px wide.
    pub const fn stroke(c: Rgba, w: f64) -> Self {
        Self { fill: None, stroke: Some(c), width: w, width_m: 0.0, dash: 0.0 }
    }
    /// Filled and outlined.
    pub const fn both(f: Rgba, s: Rgba, w: f64) -> Self {
        Self { fill: Some(f), stroke: Some(s), width: w, width_m: 0.0, dash: 0.0 }
    }
    const fn min_m(mut self, m: f64) -> Self {
        self.width_m = m;
        self
    }
    /// The style dashed `d` px on, `d` off.
    pub const fn dashed_px(mut self, d: f64) -> Self {
        self.dash = d;
        self
    }
    /// The stroke width in pixels at `k` px per metre.
    pub fn width_px(&self, k: f64) -> f64 {
        self.width.max(self.width_m * k)
    }
}

/// One primitive of the resolved display list; points in world coordinates \[m\].
#[derive(Clone, Debug, PartialEq)]
pub enum Prim {
    /// A polyline, or a polygon when `closed`.
    Path {
        /// Vertices \[m\].
        pts: Vec<[f64; 2]>,
        /// Closed (and filled if the style has a fill).
        closed: bool,
        /// Paint.
        style: Style,
    },
    /// A circle of radius `r` \[m\].
    Circle {
        /// Centre \[m\].
        c: [f64; 2],
        /// Radius \[m\].
        r: f64,
        /// Paint.
        style: Style,
    },
    /// An arrow from `from` to `to` \[m\]: a shaft `width` px wide and a filled head.
    Arrow {
        /// Tail \[m\].
        from: [f64; 2],
        /// Tip \[m\].
        to: [f64; 2],
        /// Shaft width \[px\].
        width: f64,
        /// Colour.
        color: Rgba,
    },
    /// Text whose baseline starts (or, `right`, ends) at `at` \[m\] moved by `offset` px (right,
    /// down).
    Text {
        /// Anchor \[m\].
        at: [f64; 2],
        /// Offset \[px\], +x right, +y down.
        offset: [f64; 2],
        /// The text.
        text: String,
        /// Font size \[px\].
        size: f64,
        /// Colour.
        color: Rgba,
        /// Right-aligned at the anchor.
        right: bool,
    },
}

/// The world framing of a run \[m\]: `x0 < x1`, `y0 < y1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Left.
    pub x0: f64,
    /// Right.
    pub x1: f64,
    /// Bottom.
    pub y0: f64,
    /// Top.
    pub y1: f64,
}

/// World to pixels: `px = (ox + k x, oy - k y)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Pixels per metre.
    pub k: f64,
    /// Pixel column of x = 0.
    pub ox: f64,
    /// Pixel row of y = 0.
    pub oy: f64,
}

impl Camera {
    /// `b` to scale, centred in a `w` x `h` px viewport (the viewer's "fit").
    pub fn fit(b: &Bounds, w: f64, h: f64) -> Self {
        let k = (w / (b.x1 - b.x0)).min(h / (b.y1 - b.y0));
        Self { k, ox: w / 2.0 - (b.x0 + b.x1) / 2.0 * k, oy: h / 2.0 + (b.y0 + b.y1) / 2.0 * k }
    }
    /// Pixel position of world point `p`.
    pub fn px(&self, p: [f64; 2]) -> [f64; 2] {
        [self.ox + p[0] * self.k, self.oy - p[1] * self.k]
    }
}

/// What the scene needs of the run besides the state: geometry and scales.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    /// Arm offset r along the body x axis \[m\].
    pub r: f64,
    /// Arm offset h below the c.g. \[m\].
    pub h: f64,
    /// Distance c of the vanes below the c.g. \[m\].
    pub c: f64,
    /// Wall position x-bar \[m\], if there is a wall.
    pub wall_x: Option<f64>,
    /// Thrust upper limit \[N\] (the thrust arrow is 0.45 m long there).
    pub thrust_max: f64,
    /// Largest |F| \[N\] (the flap arrow is 0.15 m long there; the vanes turn 0.35 rad).
    pub flap_max: f64,
    /// The run's largest contact force \[N\] (the contact arrow is 0.25 m long there; 0: none).
    pub max_fc: f64,
}

impl Default for Geometry {
    fn default() -> Self {
        Self { r: 0.15, h: 0.0, c: 0.2, wall_x: None, thrust_max: 30.0, flap_max: 3.0, max_fc: 0.0 }
    }
}

/// The state the scene is drawn at (one trajectory row, or rows interpolated).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// UAV c.g. x \[m\].
    pub x: f64,
    /// UAV c.g. y \[m\].
    pub y: f64,
    /// Attitude \[rad\].
    pub theta: f64,
    /// First joint \[m\].
    pub d_m: f64,
    /// Second joint \[m\].
    pub d_e: f64,
    /// Set point x* \[m\] (NaN: none).
    pub x_ref: f64,
    /// Set point y* \[m\] (NaN: none).
    pub y_ref: f64,
    /// Thrust T \[N\] (NaN: not drawn).
    pub thrust: f64,
    /// Flap force F \[N\] (NaN: not drawn).
    pub flap: f64,
    /// Contact force f_c \[N\].
    pub f_c: f64,
    /// In contact.
    pub contact: bool,
}

impl State {
    /// A state from a row given by column name (`trajectory.csv`'s names); missing columns are
    /// NaN (contact: f_c > 0).
    pub fn from_row(get: impl Fn(&str) -> Option<f64>) -> Self {
        let v = |k: &str| get(k).unwrap_or(f64::NAN);
        let f_c = v("f_c");
        Self {
            x: v("x"),
            y: v("y"),
            theta: v("theta"),
            d_m: v("d_m"),
            d_e: v("d_e"),
            x_ref: v("x_ref"),
            y_ref: v("y_ref"),
            thrust: v("T"),
            flap: v("F"),
            f_c,
            contact: get("contact").map_or(f_c > 0.0, |c| c > 0.5),
        }
    }
    fn q(&self) -> Coords {
        Coords::new(self.x, self.y, self.theta, self.d_m, self.d_e)
    }
}

/// Channels the scene derives from the state (the rest are trajectory columns): O_m = p_m^i and
/// O_e = p_e^i (kinematics, Sec. II-A).
pub const DERIVED: [&str; 4] = ["pm_x", "pm_y", "pe_x", "pe_y"];

/// The trajectory columns the scene's frames and arrows read.
pub const COLUMNS: [&str; 9] = ["x", "y", "theta", "T", "F", "f_c", "contact", "x_ref", "y_ref"];

/// A point of the static part: `(x, y) + v (dx, dy)` in frame `f`, `v` the value of channel
/// `along` (when given).
#[derive(Clone, Debug, PartialEq)]
pub struct Pt {
    /// Frame index into [`Scene::frames`] (0: world).
    pub f: usize,
    /// Local x \[m\].
    pub x: f64,
    /// Local y \[m\].
    pub y: f64,
    /// `(channel, dx, dy)`: move by the channel's value times (dx, dy).
    pub along: Option<(&'static str, f64, f64)>,
}

const fn at(f: usize, x: f64, y: f64) -> Pt {
    Pt { f, x, y, along: None }
}

/// A frame posed by channels: origin (`x`, `y`) and angle `th` (none: 0).
#[derive(Clone, Debug, PartialEq)]
pub struct FrameDef {
    /// Channel of the origin's x \[m\].
    pub x: &'static str,
    /// Channel of the origin's y \[m\].
    pub y: &'static str,
    /// Channel of the angle \[rad\].
    pub th: Option<&'static str>,
}

/// The geometry of one static primitive.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Polyline or polygon.
    Path {
        /// Vertices.
        pts: Vec<Pt>,
        /// Closed.
        closed: bool,
    },
    /// Circle, radius \[m\].
    Circle {
        /// Centre.
        c: Pt,
        /// Radius \[m\].
        r: f64,
    },
    /// Arrow, shaft width \[px\].
    Arrow {
        /// Tail.
        from: Pt,
        /// Tip.
        to: Pt,
        /// Shaft width \[px\].
        width: f64,
    },
    /// Text at a point, offset \[px\], size \[px\].
    Text {
        /// Anchor.
        at: Pt,
        /// Offset \[px\].
        offset: [f64; 2],
        /// Text.
        text: String,
        /// Size \[px\].
        size: f64,
        /// Right-aligned.
        right: bool,
    },
    /// The path of channels (`x`, `y`) over the rows: the whole run, or up to now.
    Series {
        /// Channel of x.
        x: &'static str,
        /// Channel of y.
        y: &'static str,
        /// Only the rows up to the current instant (and the current point).
        upto: bool,
    },
}

/// A static primitive: shape, paint, and when it is drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct Item {
    /// Geometry.
    pub shape: Shape,
    /// Paint (arrows and text use `stroke` or `fill` as their colour).
    pub style: Style,
    /// Drawn only when (channel > 0.5) equals the flag.
    pub when: Option<(&'static str, bool)>,
    /// Local points turned by the channel's value times the gain \[rad\] (0 when not finite) about
    /// the pivot, before the frame applies.
    pub turn: Option<(&'static str, f64, [f64; 2])>,
}

/// Frame indices of [`Scene::frames`].
pub mod frame {
    /// World.
    pub const WORLD: usize = 0;
    /// Body: origin at the c.g., x along t, y along n.
    pub const BODY: usize = 1;
    /// O_m (p_m^i), body axes.
    pub const OM: usize = 2;
    /// O_e (p_e^i), body axes.
    pub const OE: usize = 3;
    /// The set point, world axes.
    pub const SETPOINT: usize = 4;
    /// O_e, world axes (the contact force).
    pub const FORCE: usize = 5;
}

/// The whole path of a run (for the trace) and the current row.
#[derive(Clone, Copy, Debug)]
pub struct Trace<'a> {
    /// x of every row \[m\].
    pub x: &'a [f64],
    /// y of every row \[m\].
    pub y: &'a [f64],
    /// The row at or before the current instant.
    pub now: usize,
}

/// The scene of one run: its static part and how the state poses it.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Geometry and scales.
    pub geometry: Geometry,
    /// The run's framing.
    pub bounds: Bounds,
    /// Frames (index 0 is the world and has no definition: `None`).
    pub frames: Vec<Option<FrameDef>>,
    /// The static part, back to front.
    pub items: Vec<Item>,
    /// Legend entries (colour, text).
    pub legend: Vec<(Rgba, String)>,
}

/// Body-frame dimensions of the drawn ducted fan \[m\], scaled to the arm geometry.
struct BodyShape {
    w: f64,
    wall: f64,
    top: f64,
    bottom: f64,
    c: f64,
}

impl BodyShape {
    fn new(g: &Geometry) -> Self {
        let c = g.c.abs();
        Self { w: (0.72 * g.r.abs()).clamp(0.04, 0.1), wall: 0.02, top: 0.07, bottom: -(c - 0.03).clamp(0.06, 0.17), c }
    }
}

fn rounded_rect(f: usize, x0: f64, y0: f64, x1: f64, y1: f64, r: f64) -> Vec<Pt> {
    use std::f64::consts::PI;
    let r = r.min((x1 - x0).abs() / 2.0).min((y1 - y0).abs() / 2.0);
    let mut v = Vec::with_capacity(16);
    for (cx, cy, a0) in
        [(x1 - r, y0 + r, -PI / 2.0), (x1 - r, y1 - r, 0.0), (x0 + r, y1 - r, PI / 2.0), (x0 + r, y0 + r, PI)]
    {
        for k in 0..=3 {
            let a = a0 + PI / 2.0 * k as f64 / 3.0;
            v.push(at(f, cx + r * a.cos(), cy + r * a.sin()));
        }
    }
    v
}

fn ellipse(f: usize, cx: f64, cy: f64, rx: f64, ry: f64, n: usize) -> Vec<Pt> {
    (0..n)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            at(f, cx + rx * a.cos(), cy + ry * a.sin())
        })
        .collect()
}

fn quad(p0: [f64; 2], p1: [f64; 2], p2: [f64; 2], out: &mut Vec<Pt>, f: usize) {
    for k in 1..=5 {
        let u = k as f64 / 5.0;
        let (a, b, c) = ((1.0 - u) * (1.0 - u), 2.0 * u * (1.0 - u), u * u);
        out.push(at(f, a * p0[0] + b * p1[0] + c * p2[0], a * p0[1] + b * p1[1] + c * p2[1]));
    }
}

fn fmt_num(v: f64, d: usize) -> String {
    format!("{v:.d$}")
}

impl Scene {
    /// The scene of a run with geometry `g`, framed by `bounds` (see [`Scene::bounds_of`]).
    pub fn new(g: Geometry, bounds: Bounds) -> Self {
        use frame::*;
        let frames = vec![
            None,
            Some(FrameDef { x: "x", y: "y", th: Some("theta") }),
            Some(FrameDef { x: "pm_x", y: "pm_y", th: Some("theta") }),
            Some(FrameDef { x: "pe_x", y: "pe_y", th: Some("theta") }),
            Some(FrameDef { x: "x_ref", y: "y_ref", th: None }),
            Some(FrameDef { x: "pe_x", y: "pe_y", th: None }),
        ];
        let mut items = Vec::new();
        let mut add = |shape: Shape, style: Style| items.push(Item { shape, style, when: None, turn: None });
        let path = |pts: Vec<Pt>, closed: bool| Shape::Path { pts, closed };
        let seg = |a: Pt, b: Pt| Shape::Path { pts: vec![a, b], closed: false };
        let b = &bounds;
        let far = 50.0;
        // ground (y = 0) and the wall, hatched over the run's framing (and a metre around it)
        add(
            path(
                vec![
                    at(WORLD, b.x0 - far, 0.0),
                    at(WORLD, b.x1 + far, 0.0),
                    at(WORLD, b.x1 + far, -far),
                    at(WORLD, b.x0 - far, -far),
                ],
                true,
            ),
            Style::fill(GROUND_FILL),
        );
        add(seg(at(WORLD, b.x0 - far, 0.0), at(WORLD, b.x1 + far, 0.0)), Style::stroke(GROUND, 2.0));
        if let Some(wx) = g.wall_x {
            let (ya, yb) = (b.y0 - far, b.y1 + far);
            add(
                path(
                    vec![at(WORLD, wx, ya), at(WORLD, wx + far, ya), at(WORLD, wx + far, yb), at(WORLD, wx, yb)],
                    true,
                ),
                Style::fill(WALL_FILL),
            );
            // 45-degree hatch every 4 cm (the lines y = x - k), clipped to the wall near the framing
            let (h0, h1, hx1) = (b.y0 - 1.0, b.y1 + 1.0, b.x1 + 1.0);
            let mut k = wx - h1;
            while k < hx1 - h0 {
                let (xa, xb) = (wx.max(h0 + k), hx1.min(h1 + k));
                if xb > xa {
                    add(seg(at(WORLD, xa, xa - k), at(WORLD, xb, xb - k)), Style::stroke(alpha(WALL, 90), 1.0));
                }
                k += 0.04;
            }
            add(seg(at(WORLD, wx, ya), at(WORLD, wx, yb)), Style::stroke(WALL, 2.5));
            add(
                Shape::Text {
                    at: at(WORLD, wx, b.y1),
                    offset: [-8.0, 16.0],
                    text: format!("wall  x\u{304} = {} m", fmt_num(wx, 3)),
                    size: 12.0,
                    right: true,
                },
                Style::fill(WALL),
            );
        }
        // the whole path (faint, dashed), the trace so far
        add(Shape::Series { x: "x", y: "y", upto: false }, Style::stroke(GHOST, 1.5).dashed_px(4.0));
        add(Shape::Series { x: "x", y: "y", upto: true }, Style::stroke(TRACE, 2.0));

        // the ducted fan, in the body frame (origin at the c.g., +x = t, +y = n)
        let s = BodyShape::new(&g);
        let (w, ww, top, bottom) = (s.w, s.wall, s.top, s.bottom);
        let vx = 0.55 * w;
        for yy in [top - 0.055, bottom + 0.035] {
            add(seg(at(BODY, -w, yy), at(BODY, w, yy)), Style::stroke(HUB, 2.5));
        }
        for xx in [-vx, vx] {
            add(seg(at(BODY, xx, bottom), at(BODY, xx, -s.c)), Style::stroke(HUB, 2.5));
        }
        add(
            path(rounded_rect(BODY, -0.022, bottom + 0.015, 0.022, top - 0.02, 0.012), true),
            Style::both(HUB, DUCT, 1.5),
        );
        add(path(ellipse(BODY, 0.0, top - 0.022, w - 0.004, 0.006, 24), true), Style::fill(FAN));
        add(path(rounded_rect(BODY, -0.012, top - 0.032, 0.012, top - 0.008, 0.004), true), Style::fill(DUCT_FILL));
        for side in [-1.0, 1.0] {
            let (xi, xo) = (side * w, side * (w + ww));
            let mut pts = vec![at(BODY, xi, bottom), at(BODY, xi, top - 0.012)];
            quad([xi, top - 0.012], [xi, top + 0.004], [(xi + xo) / 2.0, top + 0.006], &mut pts, BODY);
            quad([(xi + xo) / 2.0, top + 0.006], [xo, top + 0.004], [xo, top - 0.012], &mut pts, BODY);
            pts.push(at(BODY, xo, bottom + 0.01));
            add(path(pts, true), Style::both(DUCT_FILL, DUCT, 1.5));
        }
        // c.g. marker
        add(Shape::Circle { c: at(BODY, 0.0, 0.0), r: 0.011 }, Style::fill(WHITE));
        for q in [0.0, std::f64::consts::PI] {
            let mut pie = vec![at(BODY, 0.0, 0.0)];
            for k in 0..=6 {
                let a = q + std::f64::consts::FRAC_PI_2 * k as f64 / 6.0;
                pie.push(at(BODY, 0.011 * a.cos(), 0.011 * a.sin()));
            }
            add(path(pie, true), Style::fill(FAN));
        }
        add(Shape::Circle { c: at(BODY, 0.0, 0.0), r: 0.011 }, Style::stroke(FAN, 1.0));
        // the arm: base plate at r t - h n, first link along n to O_m, second along t to O_e
        let (r, h) = (g.r, g.h);
        let side = if r >= 0.0 { 1.0 } else { -1.0 };
        add(seg(at(BODY, side * (w + ww), -h), at(BODY, r, -h)), Style::stroke(ARM, 5.0));
        add(path(rounded_rect(BODY, r - 0.009, -h - 0.035, r + 0.009, -h + 0.035, 0.003), true), Style::fill(ARM));
        add(seg(at(BODY, r, -h), at(OM, 0.0, 0.0)), Style::stroke(ARM_ROD, 3.0).min_m(0.007));
        add(path(rounded_rect(OM, -0.012, -0.011, 0.045, 0.011, 0.004), true), Style::fill(ARM));
        add(seg(at(OM, 0.04, 0.0), at(OE, -0.008, 0.0)), Style::stroke(ARM_ROD, 3.0).min_m(0.008));
        add(seg(at(OM, 0.045, -0.004), at(OE, -0.008, -0.004)), Style::stroke(EFFECTOR, 1.0));
        add(Shape::Circle { c: at(OM, 0.0, 0.0), r: 0.006 }, Style::both(WHITE, EFFECTOR, 1.0));
        let pad = rounded_rect(OE, -0.012, -0.03, 0.0, 0.03, 0.003);
        items.push(Item {
            shape: path(pad.clone(), true),
            style: Style::fill(EFFECTOR),
            when: Some(("contact", false)),
            turn: None,
        });
        items.push(Item {
            shape: path(pad, true),
            style: Style::fill(CONTACT),
            when: Some(("contact", true)),
            turn: None,
        });
        // control vanes at c below the c.g., turned with F
        for xx in [-vx, 0.0, vx] {
            items.push(Item {
                shape: path(ellipse(BODY, xx, -s.c, 0.006, 0.022, 16), true),
                style: Style::fill(VANE),
                when: None,
                turn: Some(("F", 0.35 / g.flap_max.max(1e-9), [xx, -s.c])),
            });
        }
        let mut add = |shape: Shape, style: Style| items.push(Item { shape, style, when: None, turn: None });
        // thrust along n from the inlet, flap force along t at the vanes
        let tip =
            |f: usize, x: f64, y: f64, ch: &'static str, dx: f64, dy: f64| Pt { f, x, y, along: Some((ch, dx, dy)) };
        let tmax = g.thrust_max.max(1e-9);
        let fmax = g.flap_max.max(1e-9);
        add(
            Shape::Arrow {
                from: at(BODY, 0.0, top + 0.012),
                to: tip(BODY, 0.0, top + 0.012, "T", 0.0, 0.45 / tmax),
                width: 3.5,
            },
            Style::fill(THRUST),
        );
        add(
            Shape::Text {
                at: tip(BODY, 0.0, top + 0.012, "T", 0.0, 0.45 / tmax),
                offset: [6.0, 4.0],
                text: "T".into(),
                size: 12.0,
                right: false,
            },
            Style::fill(THRUST),
        );
        add(
            Shape::Arrow {
                from: at(BODY, 0.0, -s.c - 0.035),
                to: tip(BODY, 0.0, -s.c - 0.035, "F", 0.15 / fmax, 0.0),
                width: 2.5,
            },
            Style::fill(VANE),
        );
        // set point, on top of the body (with a white halo)
        let rr = 0.03;
        for st in [Style::stroke(alpha(WHITE, 230), 4.5), Style::stroke(color::SETPOINT, 2.0)] {
            add(seg(at(SETPOINT, -rr, 0.0), at(SETPOINT, rr, 0.0)), st);
            add(seg(at(SETPOINT, 0.0, -rr), at(SETPOINT, 0.0, rr)), st);
            add(Shape::Circle { c: at(SETPOINT, 0.0, 0.0), r: rr * 0.6 }, st);
        }
        // contact force on the end effector, along -x
        if g.max_fc > 0.0 {
            let l = -0.25 / g.max_fc;
            items.push(Item {
                shape: Shape::Arrow { from: at(FORCE, 0.0, 0.0), to: tip(FORCE, 0.0, 0.0, "f_c", l, 0.0), width: 4.0 },
                style: Style::fill(CONTACT),
                when: Some(("contact", true)),
                turn: None,
            });
            items.push(Item {
                shape: Shape::Text {
                    at: at(FORCE, 0.0, 0.0),
                    offset: [-30.0, -10.0],
                    text: "f_c".into(),
                    size: 12.0,
                    right: false,
                },
                style: Style::fill(CONTACT),
                when: Some(("contact", true)),
                turn: None,
            });
        }
        let mut legend = vec![
            (TRACE, "UAV trace".to_string()),
            (color::SETPOINT, "set point (x*, y*)".to_string()),
            (THRUST, format!("thrust T (0.45 m = {} N)", fmt_num(tmax, 0))),
            (VANE, "flap force F".to_string()),
        ];
        if g.max_fc > 0.0 {
            legend.push((CONTACT, format!("contact force f_c (0.25 m = {} N)", fmt_num(g.max_fc, 2))));
        }
        Self { geometry: g, bounds, frames, items, legend }
    }

    /// The framing of a run: its c.g., effector and set-point ranges, with room for the body,
    /// the arrows and the wall (`xs`, `ys`: the columns to cover).
    pub fn bounds_of(g: &Geometry, xs: &[&[f64]], ys: &[&[f64]]) -> Bounds {
        let range = |cols: &[&[f64]]| {
            cols.iter()
                .flat_map(|c| c.iter())
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)))
        };
        let (mut x0, mut x1) = range(xs);
        let (mut y0, mut y1) = range(ys);
        if !x0.is_finite() || !y0.is_finite() {
            return Bounds { x0: -0.5, x1: 0.5, y0: 0.5, y1: 1.5 };
        }
        x0 -= g.r.abs() + 0.3;
        x1 += 0.25;
        if let Some(w) = g.wall_x {
            x1 = x1.max(w + 0.25);
        }
        y0 -= (g.c.abs() + 0.15).max(0.3);
        y1 += 0.55;
        Bounds { x0, x1, y0, y1 }
    }

    /// The derived channels ([`DERIVED`]) at `s`: p_m^i, p_e^i from the kinematics.
    pub fn derived(&self, s: &State) -> [f64; 4] {
        let q = s.q();
        let pm = kinematics::p_m(&q, self.geometry.r, self.geometry.h);
        let pe = kinematics::p_e(&q, self.geometry.r, self.geometry.h);
        [pm.x, pm.y, pe.x, pe.y]
    }

    /// The value of every channel at `s`.
    pub fn channels(&self, s: &State) -> impl Fn(&str) -> f64 {
        let d = self.derived(s);
        let s = *s;
        move |name: &str| match name {
            "x" => s.x,
            "y" => s.y,
            "theta" => s.theta,
            "T" => s.thrust,
            "F" => s.flap,
            "f_c" => s.f_c,
            "contact" => f64::from(u8::from(s.contact)),
            "x_ref" => s.x_ref,
            "y_ref" => s.y_ref,
            other => DERIVED.iter().position(|k| *k == other).map_or(f64::NAN, |i| d[i]),
        }
    }

    /// The display list at state `s`, in world coordinates, back to front; `trace` gives the
    /// rows for the trace (none: no trace).
    pub fn display_list(&self, s: &State, trace: Option<Trace>) -> Vec<Prim> {
        let ch = self.channels(s);
        let poses: Vec<[f64; 3]> = self
            .frames
            .iter()
            .map(|f| match f {
                None => [0.0, 0.0, 0.0],
                Some(f) => [ch(f.x), ch(f.y), f.th.map_or(0.0, &ch)],
            })
            .collect();
        let mut out = Vec::with_capacity(self.items.len());
        for it in &self.items {
            if let Some((c, want)) = it.when {
                if (ch(c) > 0.5) != want {
                    continue;
                }
            }
            let turn = it.turn.map(|(c, gain, p)| {
                let a = ch(c) * gain;
                (if a.is_finite() { a } else { 0.0 }, p)
            });
            let pt = |p: &Pt| {
                let (mut lx, mut ly) = (p.x, p.y);
                if let Some((c, dx, dy)) = p.along {
                    let v = ch(c);
                    lx += v * dx;
                    ly += v * dy;
                }
                if let Some((a, pv)) = turn {
                    let (sn, cs) = a.sin_cos();
                    let (ux, uy) = (lx - pv[0], ly - pv[1]);
                    lx = pv[0] + cs * ux - sn * uy;
                    ly = pv[1] + sn * ux + cs * uy;
                }
                let [fx, fy, th] = poses[p.f];
                let (sn, cs) = th.sin_cos();
                [fx + cs * lx - sn * ly, fy + sn * lx + cs * ly]
            };
            let finite = |q: &[f64; 2]| q[0].is_finite() && q[1].is_finite();
            let prim = match &it.shape {
                Shape::Path { pts, closed } => {
                    let pts: Vec<[f64; 2]> = pts.iter().map(pt).collect();
                    if !pts.iter().all(finite) {
                        continue;
                    }
                    Prim::Path { pts, closed: *closed, style: it.style }
                }
                Shape::Circle { c, r } => {
                    let c = pt(c);
                    if !finite(&c) {
                        continue;
                    }
                    Prim::Circle { c, r: *r, style: it.style }
                }
                Shape::Arrow { from, to, width } => {
                    let (from, to) = (pt(from), pt(to));
                    if !(finite(&from) && finite(&to)) {
                        continue;
                    }
                    Prim::Arrow { from, to, width: *width, color: it.style.fill.or(it.style.stroke).unwrap_or(TEXT) }
                }
                Shape::Text { at, offset, text, size, right } => {
                    let a = pt(at);
                    if !finite(&a) {
                        continue;
                    }
                    Prim::Text {
                        at: a,
                        offset: *offset,
                        text: text.clone(),
                        size: *size,
                        color: it.style.fill.unwrap_or(TEXT),
                        right: *right,
                    }
                }
                Shape::Series { x, y, upto } => {
                    let Some(tr) = trace else { continue };
                    if *x != "x" || *y != "y" {
                        continue;
                    }
                    let n = tr.x.len().min(tr.y.len());
                    let end = if *upto { (tr.now + 1).min(n) } else { n };
                    let mut pts: Vec<[f64; 2]> =
                        (0..end).map(|i| [tr.x[i], tr.y[i]]).filter(|p| p[0].is_finite() && p[1].is_finite()).collect();
                    if *upto && s.x.is_finite() && s.y.is_finite() {
                        pts.push([s.x, s.y]);
                    }
                    Prim::Path { pts, closed: false, style: it.style }
                }
            };
            out.push(prim);
        }
        out
    }

    /// The compact form for the page: the static part (frames, items, legend, bounds) and, for
    /// each of `states` (one per embedded row), the derived channels ([`DERIVED`], to 1e-5 m). The page
    /// takes the other channels from the columns it embeds ([`COLUMNS`]).
    pub fn to_json(&self, states: &[State]) -> Value {
        let pt = |p: &Pt| match p.along {
            None => json!([p.f, r5(p.x), r5(p.y)]),
            Some((c, dx, dy)) => json!([p.f, r5(p.x), r5(p.y), c, r5(dx), r5(dy)]),
        };
        let col = |c: Rgba| css(c);
        let items: Vec<Value> = self
            .items
            .iter()
            .map(|it| {
                let mut o = match &it.shape {
                    Shape::Path { pts, closed } => {
                        json!({"k": "path", "p": pts.iter().map(pt).collect::<Vec<_>>(), "closed": closed})
                    }
                    Shape::Circle { c, r } => json!({"k": "circle", "c": pt(c), "r": r5(*r)}),
                    Shape::Arrow { from, to, width } => json!({"k": "arrow", "a": pt(from), "b": pt(to), "w": width}),
                    Shape::Text { at, offset, text, size, right } => {
                        json!({"k": "text", "at": pt(at), "off": offset, "text": text, "size": size, "right": right})
                    }
                    Shape::Series { x, y, upto } => json!({"k": "series", "x": x, "y": y, "upto": upto}),
                };
                let m = o.as_object_mut().expect("object");
                let st = &it.style;
                if let Some(f) = st.fill {
                    m.insert("fill".into(), json!(col(f)));
                }
                if let Some(s) = st.stroke {
                    m.insert("stroke".into(), json!(col(s)));
                    m.insert("lw".into(), json!(st.width));
                }
                if st.width_m > 0.0 {
                    m.insert("lwm".into(), json!(st.width_m));
                }
                if st.dash > 0.0 {
                    m.insert("dash".into(), json!(st.dash));
                }
                if let Some((c, want)) = it.when {
                    m.insert("when".into(), json!([c, want]));
                }
                if let Some((c, gain, p)) = it.turn {
                    m.insert("turn".into(), json!([c, gain, r5(p[0]), r5(p[1])]));
                }
                o
            })
            .collect();
        let frames: Vec<Value> = self
            .frames
            .iter()
            .map(|f| f.as_ref().map_or(Value::Null, |f| json!({"x": f.x, "y": f.y, "th": f.th})))
            .collect();
        let b = &self.bounds;
        let mut channels = serde_json::Map::new();
        let derived: Vec<[f64; 4]> = states.iter().map(|s| self.derived(s)).collect();
        for (j, name) in DERIVED.iter().enumerate() {
            // 10 um: far below a pixel
            let d: i32 = 5;
            let mut text = String::with_capacity(derived.len() * 9 + 2);
            text.push('[');
            for (i, v) in derived.iter().enumerate() {
                if i > 0 {
                    text.push(',');
                }
                push_number(&mut text, v[j], d);
            }
            text.push(']');
            channels.insert((*name).into(), serde_json::from_str(&text).expect("numbers"));
        }
        json!({
            "bounds": [b.x0, b.x1, b.y0, b.y1],
            "frames": frames,
            "items": items,
            "legend": self.legend.iter().map(|(c, l)| json!([col(*c), l])).collect::<Vec<_>>(),
            "channels": channels,
        })
    }
}

fn r5(v: f64) -> f64 {
    (v * 1e5).round() / 1e5
}

/// `#rrggbb` or `#rrggbbaa`.
pub fn css(c: Rgba) -> String {
    if c[3] == 255 {
        format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
    } else {
        format!("#{:02x}{:02x}{:02x}{:02x}", c[0], c[1], c[2], c[3])
    }
}

/// A JSON number rounded to `d` decimals (`null` for NaN and infinities).
pub fn push_number(out: &mut String, v: f64, d: i32) {
    if !v.is_finite() {
        out.push_str("null");
        return;
    }
    let p = 10f64.powi(d);
    let r = if v.abs() < 1e9 { (v * p).round() / p } else { v };
    if r == 0.0 {
        out.push('0');
    } else {
        let _ = write!(out, "{r}");
    }
}

/// Append the numbers of `values` as a JSON array to `out` with `decimals` decimals.
pub fn push_array(out: &mut String, values: impl Iterator<Item = f64>, decimals: i32) {
    out.push('[');
    for (k, v) in values.enumerate() {
        if k > 0 {
            out.push(',');
        }
        push_number(out, v, decimals);
    }
    out.push(']');
}

/// 1, 2 or 5 x 10^k, about `span / count` (at least 1e-6): the grid steps of both families'
/// scenes.
pub fn nice_step(span: f64, count: f64) -> f64 {
    let raw = (span / count.max(1.0)).max(1e-6);
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

/// Extra colours of the 3-D scene (the rest are [`crate::scene::color`]'s).
pub mod color3 {
    use crate::scene::Rgba;
    /// x axes (body x_b, world x).
    pub const AXIS_X: Rgba = [0xd9, 0x3b, 0x3b, 255];
    /// y axes.
    pub const AXIS_Y: Rgba = [0x2f, 0x9e, 0x44, 255];
    /// z axes.
    pub const AXIS_Z: Rgba = [0x1c, 0x6f, 0xd1, 255];
    /// The ground's shadow traces and the drop line.
    pub const SHADOW: Rgba = [0x9c, 0xa3, 0xaf, 255];
    /// The set point (teal: green is the y axis here).
    pub const SETPOINT: Rgba = [0x0d, 0x94, 0x88, 255];
}

/// `c` with opacity `a`.
pub(crate) const fn with_alpha(c: Rgba, a: u8) -> Rgba {
    [c[0], c[1], c[2], a]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geometry() -> Geometry {
        Geometry { r: 0.15, h: 0.02, c: 0.2, wall_x: Some(1.1), thrust_max: 30.0, flap_max: 3.0, max_fc: 0.6 }
    }

    fn state() -> State {
        State {
            x: 0.8,
            y: 1.0,
            theta: 0.1,
            d_m: 0.03,
            d_e: 0.12,
            x_ref: 0.75,
            y_ref: 1.0,
            thrust: 20.0,
            flap: 1.0,
            f_c: 0.5,
            contact: true,
        }
    }

    #[test]
    fn the_effector_sits_at_p_e_and_the_wall_at_wall_x() {
        let g = geometry();
        let b = Bounds { x0: 0.0, x1: 1.5, y0: 0.5, y1: 1.8 };
        let sc = Scene::new(g, b);
        let s = state();
        let list = sc.display_list(&s, None);
        let pe = kinematics::p_e(&Coords::new(s.x, s.y, s.theta, s.d_m, s.d_e), g.r, g.h);
        // the pad (red: in contact) has its face on O_e: p_e lies on its edge, midway
        let pad = list
            .iter()
            .find_map(|p| match p {
                Prim::Path { pts, closed: true, style } if style.fill == Some(CONTACT) => Some(pts.clone()),
                _ => None,
            })
            .expect("a red pad in contact");
        let (t, n) = ([s.theta.cos(), s.theta.sin()], [-s.theta.sin(), s.theta.cos()]);
        let local: Vec<[f64; 2]> = pad
            .iter()
            .map(|q| {
                let d = [q[0] - pe.x, q[1] - pe.y];
                [d[0] * t[0] + d[1] * t[1], d[0] * n[0] + d[1] * n[1]]
            })
            .collect();
        let max_t = local.iter().map(|q| q[0]).fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = local.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| (a.min(q[1]), b.max(q[1])));
        assert!(max_t.abs() < 1e-12, "pad face at O_e along t: {max_t}");
        assert!((lo + hi).abs() < 1e-12 && hi > 0.02, "pad centred on O_e along n: {lo}..{hi}");
        // the contact arrow starts at p_e and points along -x, 0.25 m at max f_c
        let arrow = list
            .iter()
            .find_map(|p| match p {
                Prim::Arrow { from, to, color, .. } if *color == CONTACT => Some((*from, *to)),
                _ => None,
            })
            .expect("contact arrow");
        assert!((arrow.0[0] - pe.x).abs() < 1e-12 && (arrow.0[1] - pe.y).abs() < 1e-12);
        assert!((arrow.1[0] - (pe.x - 0.25 * 0.5 / 0.6)).abs() < 1e-12 && (arrow.1[1] - pe.y).abs() < 1e-12);
        // the wall's face is the vertical x = wall_x
        let wall = list
            .iter()
            .find_map(|p| match p {
                Prim::Path { pts, closed: false, style } if style.stroke == Some(WALL) => Some(pts.clone()),
                _ => None,
            })
            .expect("wall edge");
        assert!(wall.iter().all(|q| q[0] == 1.1) && wall[0][1] < b.y0 && wall[1][1] > b.y1);
        // free flight: black pad, no contact arrow
        let free = sc.display_list(&State { contact: false, f_c: 0.0, ..s }, None);
        assert!(!free.iter().any(|p| matches!(p, Prim::Arrow { color, .. } if *color == CONTACT)));
        assert!(free
            .iter()
            .any(|p| matches!(p, Prim::Path { style, closed: true, .. } if style.fill == Some(EFFECTOR))));
    }

    #[test]
    fn the_compact_form_carries_every_item_and_the_derived_channels() {
        let sc = Scene::new(geometry(), Bounds { x0: 0.0, x1: 1.5, y0: 0.5, y1: 1.8 });
        let s = state();
        let v = sc.to_json(&[s, s]);
        assert_eq!(v["items"].as_array().unwrap().len(), sc.items.len());
        let pe = kinematics::p_e(&s.q(), 0.15, 0.02);
        assert!((v["channels"]["pe_x"][1].as_f64().unwrap() - pe.x).abs() <= 5e-6);
        assert_eq!(v["frames"][0], Value::Null);
        assert_eq!(v["frames"][frame::OE]["x"], "pe_x");
    }
}
