//! The 3-D scene of a run (`[plant] model = "full-3d"` or `"multirotor"`), built once as a display list of a few
//! primitives posed by moving frames, like the planar [`crate::scene`]: the GIFs of
//! `aeroarm animate` draw it through [`crate::raster`] (after [`Scene3::display_list`] projects
//! it through an [`Orbit`] camera), and every 3-D run's `view.html` embeds its compact form
//! ([`Scene3::to_json`]) for `crates/cli/assets/viewer3d.js`, a generic renderer of the same
//! primitives with the same camera, depth order and frames — so the two cannot drift apart.
//!
//! What is drawn (contract `scenario-contract-3d.md`; world frame x forward, y left, z up):
//! - the ground z = 0 as a metre grid, the world axes at the origin;
//! - the wall: a finite quad of the plane through `wall_point` with normal n (frame
//!   [`frame::WALL`], posed by the `wall_point_*`/`wall_normal_*` columns when the run writes
//!   them, so a moving wall moves), hatched, with n drawn at the point;
//! - the vehicle ([`Vehicle3`], [`crate::vehicle3d`]): bodies of solids (boxes, cylinders,
//!   spheres, discs) each moving with a frame — the body frame [`frame::BODY`] (origin p = (x, y,
//!   z), R = Rz(yaw) Ry(pitch) Rx(roll)) or one the vehicle adds (a multirotor's links, chained
//!   joint by joint) — and its marks (forces, axes): the 3-D ducted fan with its duct, rotor,
//!   flap forces, thrust and prismatic arm, or a URDF multirotor with its links and rotors; the
//!   end effector (the origin of frame [`frame::EFFECTOR`]) where the vehicle puts it;
//! - the contact force f_c n at O_e while in contact (0.25 m = the run's largest f_c);
//! - the trace of p (so far, and the whole path faint), of O_e, their shadows on the ground, the
//!   set point (x*, y*, z*) with the heading yaw*.
//!
//! Depth: items of the `ground` layer are drawn first in list order; the `body` layer is sorted
//! far to near by the mean camera depth of each item's points (painter's algorithm); the `wall`
//! layer is drawn before the body layer when the camera is on the wall's free side (n·(eye −
//! point) ≥ 0) and after it otherwise (the wall, translucent, then covers what is behind it).
//! An item with a point closer than [`NEAR`] to the camera plane, or not finite, is skipped.

use crate::data3d::Run3;
use crate::items3d::{
    frame, pt, Body3, Bounds3, Chan, Frame3, Geometry3, Item3, Layer, Pt3, Rot, Shape3, Vehicle3, WallQuad,
};
use crate::orbit::{
    add, default_azimuth, dot, mul, mul_m, norm, rot_axis, rot_zyx, scale, sub, wall_basis, Orbit, DEFAULT_AZIMUTH,
    DEFAULT_ELEVATION, DEFAULT_FOV, IDENTITY, M3, NEAR, V3,
};
use crate::scene::{color, css, nice_step, Camera, Prim, Rgba, Style};
use serde_json::{json, Value};

pub use crate::scene::color3;
use crate::scene::with_alpha;

/// Opacity of the wall's fill (it covers what is behind it seen from behind, half-way).
pub const WALL_ALPHA: u8 = 150;

/// The 3-D scene of one run: its frames, static items and framing.
#[derive(Clone, Debug)]
pub struct Scene3 {
    /// Geometry and scales.
    pub geometry: Geometry3,
    /// The run's framing.
    pub bounds: Bounds3,
    /// Frames (index 0 is the world: `None`).
    pub frames: Vec<Option<Frame3>>,
    /// The static part, in list order.
    pub items: Vec<Item3>,
    /// Legend entries (colour, text).
    pub legend: Vec<(Rgba, String)>,
    /// The wall quad, when there is a wall.
    pub wall: Option<WallQuad>,
    /// The default view's azimuth \[rad\] ([`default_azimuth`]).
    pub azimuth: f64,
    /// The radius \[m\] of the sphere about the framing's centre the default view shows whole.
    pub radius: f64,
    /// The vehicle's bodies (their solids are among the items; view.html's data lists them).
    pub bodies: Vec<Body3>,
    /// What the page shows beside the scene when not the ducted fan's (`{plots, hud}`).
    pub page: Option<Value>,
}

fn fmt_num(v: f64, d: usize) -> String {
    format!("{v:.d$}")
}

impl Scene3 {
    /// The scene of the 3-D ducted-fan `run`: geometry from its summary facts (r, h, c, the
    /// thrust and flap limits), framing and wall quad from its rows.
    pub fn of_run(run: &Run3) -> Self {
        let lim = run.info.limits.map(|l| l.to_array());
        let thrust_max = lim.map_or(30.0, |l| l[0][1]).max(1e-9);
        let flap_max =
            lim.map_or(3.0, |l| l[1][0].abs().max(l[1][1].abs()).max(l[2][0].abs()).max(l[2][1].abs())).max(1e-9);
        let p = run.info.plant;
        let g = Geometry3 { r: p.r, h: p.h, c: p.c, thrust_max, flap_max, max_fc: max_fc(run) };
        Self::of_run_with(run, g, crate::vehicle3d::ducted_fan(&g))
    }

    /// The scene of `run` with `vehicle` (geometry `g`: the scales, and `g.r` how far the vehicle
    /// reaches from p, for the framing): framing and wall quad from its rows.
    pub fn of_run_with(run: &Run3, g: Geometry3, vehicle: Vehicle3) -> Self {
        // the points to frame: p, O_e, the set point
        let mut pts: Vec<V3> = Vec::new();
        let col3 = |a: &str, b: &str, c: &str| match (run.get(a), run.get(b), run.get(c)) {
            (Some(x), Some(y), Some(z)) => (0..x.len()).map(|i| [x[i], y[i], z[i]]).collect::<Vec<_>>(),
            _ => Vec::new(),
        };
        let body = col3("x", "y", "z");
        let eff = col3("x_e", "y_e", "z_e");
        pts.extend(body.iter().copied());
        pts.extend(eff.iter().copied());
        pts.extend(col3("x_ref", "y_ref", "z_ref"));
        pts.retain(|p| p.iter().all(|v| v.is_finite()));
        // the wall quad: every p and O_e in the wall's frame of its row, and a margin
        let has_wall = run.has_wall();
        let mut wall = None;
        let mut wall_static = None;
        if has_wall {
            let (mut u, mut v) = ([f64::INFINITY, f64::NEG_INFINITY], [f64::INFINITY, f64::NEG_INFINITY]);
            // the quad covers where O_e comes near the wall (within 0.3 m), else its whole path
            let near: Vec<bool> = (0..run.rows())
                .map(|i| match (run.wall_at(i), eff.get(i)) {
                    (Some(w), Some(q)) => w.penetration(*q) > -0.3,
                    _ => false,
                })
                .collect();
            let any_near = near.iter().any(|&n| n);
            for (i, &close) in near.iter().enumerate() {
                if any_near && !close {
                    continue;
                }
                let Some(w) = run.wall_at(i) else { continue };
                let Some(b) = wall_basis(w.normal) else { continue };
                if let Some(q) = eff.get(i) {
                    let d = sub(*q, w.point);
                    let (a, c) = (
                        b[0][0] * d[0] + b[1][0] * d[1] + b[2][0] * d[2],
                        b[0][1] * d[0] + b[1][1] * d[1] + b[2][1] * d[2],
                    );
                    if a.is_finite() && c.is_finite() {
                        u = [u[0].min(a), u[1].max(a)];
                        v = [v[0].min(c), v[1].max(c)];
                    }
                }
            }
            if u[0].is_finite() {
                let m = 0.25;
                let grow = |r: [f64; 2]| {
                    let (c, h) = (0.5 * (r[0] + r[1]), (0.5 * (r[1] - r[0]) + m).max(0.3));
                    [c - h, c + h]
                };
                wall = Some(WallQuad { u: grow(u), v: grow(v) });
            }
            let moving = WALL_CHANNELS.iter().all(|c| run.get(c).is_some());
            if !moving {
                wall_static = run.info.wall;
            }
        }
        let bounds = bounds_of(&pts, &g);
        let mut sc = Self::build(g, bounds, wall, wall_static.map(|w| (w.point, w.normal)), vehicle);
        // the framing sphere: around the box's centre, through the farthest point shown, with
        // room for the vehicle (the box's own corners are mostly empty)
        let c = bounds.centre();
        let far = pts.iter().map(|p| norm(sub(*p, c))).fold(0.0, f64::max);
        if far.is_finite() && far > 0.0 {
            sc.radius = far + 0.5 * g.r.abs() + 0.2;
        }
        if let (Some(_), Some(w)) = (wall, (0..run.rows()).find_map(|i| run.wall_at(i))) {
            sc.azimuth = default_azimuth(w.normal);
        }
        sc
    }

    /// The scene with geometry `g` framed by `bounds`; `wall`: the quad when there is a wall,
    /// posed by the `wall_point_*`/`wall_normal_*` columns, or by `fixed` (point, normal) when
    /// given.
    pub fn new(g: Geometry3, bounds: Bounds3, wall: Option<WallQuad>, fixed: Option<(V3, V3)>) -> Self {
        Self::build(g, bounds, wall, fixed, crate::vehicle3d::ducted_fan(&g))
    }

    /// [`Scene3::new`] with `vehicle`: its frames after the scene's own, its bodies' solids and
    /// marks, its effector point.
    pub fn build(
        g: Geometry3,
        bounds: Bounds3,
        wall: Option<WallQuad>,
        fixed: Option<(V3, V3)>,
        vehicle: Vehicle3,
    ) -> Self {
        use frame::*;
        let Vehicle3 { frames: vehicle_frames, bodies, marks, effector, legend: vehicle_legend } = vehicle;
        let c = |s: &'static str| Chan::Col(s);
        let wall_frame = match fixed {
            _ if wall.is_none() => Frame3 { origin: pt(WORLD, 0.0, 0.0, 0.0), rot: Rot::Identity },
            Some((p, n)) => Frame3 { origin: pt(WORLD, p[0], p[1], p[2]), rot: Rot::Normal(n.map(Chan::Const)) },
            None => Frame3 {
                origin: pt(WORLD, 0.0, 0.0, 0.0)
                    .plus("wall_point_x", [1.0, 0.0, 0.0])
                    .plus("wall_point_y", [0.0, 1.0, 0.0])
                    .plus("wall_point_z", [0.0, 0.0, 1.0]),
                rot: Rot::Normal([c("wall_normal_x"), c("wall_normal_y"), c("wall_normal_z")]),
            },
        };
        let mut frames = vec![
            None,
            Some(Frame3 {
                origin: pt(WORLD, 0.0, 0.0, 0.0)
                    .plus("x", [1.0, 0.0, 0.0])
                    .plus("y", [0.0, 1.0, 0.0])
                    .plus("z", [0.0, 0.0, 1.0]),
                rot: Rot::Rpy([c("roll"), c("pitch"), c("yaw")]),
            }),
            Some(wall_frame),
            Some(Frame3 { origin: effector, rot: if wall.is_some() { Rot::Of(WALL) } else { Rot::Identity } }),
            Some(Frame3 {
                origin: pt(WORLD, 0.0, 0.0, 0.0)
                    .plus("x_ref", [1.0, 0.0, 0.0])
                    .plus("y_ref", [0.0, 1.0, 0.0])
                    .plus("z_ref", [0.0, 0.0, 1.0]),
                rot: Rot::Rpy([Chan::Const(0.0), Chan::Const(0.0), c("yaw_ref")]),
            }),
        ];
        frames.extend(vehicle_frames.into_iter().map(Some));
        let mut items: Vec<Item3> = Vec::new();
        let mut put = |layer: Layer, shape: Shape3, style: Style| {
            items.push(Item3 { shape, style, when: None, layer, name: None });
        };
        use color::{CONTACT, GHOST, GRID, GRID_TEXT, TRACE, WALL_FILL, WHITE};
        use color3::{AXIS_X, AXIS_Y, AXIS_Z, SHADOW};
        let seg = |a: Pt3, b: Pt3| Shape3::Path { pts: vec![a, b], closed: false };
        // ground grid over the framing (z = 0)
        let (lo, hi) = (bounds.lo, bounds.hi);
        let step = nice_step((hi[0] - lo[0]).max(hi[1] - lo[1]), 8.0);
        let (gx0, gx1) = ((lo[0] / step).floor() * step, (hi[0] / step).ceil() * step);
        let (gy0, gy1) = ((lo[1] / step).floor() * step, (hi[1] / step).ceil() * step);
        let mut x = gx0;
        while x <= gx1 + 1e-9 {
            put(Layer::Ground, seg(pt(WORLD, x, gy0, 0.0), pt(WORLD, x, gy1, 0.0)), Style::stroke(GRID, 1.0));
            x += step;
        }
        let mut y = gy0;
        while y <= gy1 + 1e-9 {
            put(Layer::Ground, seg(pt(WORLD, gx0, y, 0.0), pt(WORLD, gx1, y, 0.0)), Style::stroke(GRID, 1.0));
            y += step;
        }
        put(
            Layer::Ground,
            Shape3::Text {
                at: pt(WORLD, gx1, gy0, 0.0),
                offset: [4.0, 12.0],
                text: format!("grid {} m", fmt_num(step, if step < 1.0 { 2 } else { 0 })),
                size: 11.0,
            },
            Style::fill(GRID_TEXT),
        );
        // world axes at the origin
        let ax = 0.8 * step;
        for (d, col, name) in
            [([1.0, 0.0, 0.0], AXIS_X, "x"), ([0.0, 1.0, 0.0], AXIS_Y, "y"), ([0.0, 0.0, 1.0], AXIS_Z, "z")]
        {
            let tip = pt(WORLD, ax * d[0], ax * d[1], ax * d[2]);
            put(
                Layer::Ground,
                Shape3::Arrow { from: pt(WORLD, 0.0, 0.0, 0.0), to: tip.clone(), width: 1.5 },
                Style::fill(with_alpha(col, 150)),
            );
            put(
                Layer::Ground,
                Shape3::Text { at: tip, offset: [3.0, -3.0], text: name.into(), size: 11.0 },
                Style::fill(with_alpha(col, 200)),
            );
        }
        // shadows of the paths on the ground, the whole path faint, the effector's path
        let zero = Chan::Const(0.0);
        put(
            Layer::Ground,
            Shape3::Trace { xyz: [c("x"), c("y"), zero.clone()], upto: false },
            Style::stroke(with_alpha(SHADOW, 110), 1.0),
        );
        put(
            Layer::Ground,
            Shape3::Trace { xyz: [c("x"), c("y"), c("z")], upto: false },
            Style::stroke(GHOST, 1.5).dashed_px(4.0),
        );
        put(
            Layer::Ground,
            Shape3::Trace { xyz: [c("x_e"), c("y_e"), c("z_e")], upto: true },
            Style::stroke(with_alpha(color::EFFECTOR, 90), 1.0),
        );
        put(Layer::Ground, Shape3::Trace { xyz: [c("x"), c("y"), c("z")], upto: true }, Style::stroke(TRACE, 2.0));

        // the wall
        if let Some(q) = wall {
            let corners = vec![
                pt(WALL, q.u[0], q.v[0], 0.0),
                pt(WALL, q.u[1], q.v[0], 0.0),
                pt(WALL, q.u[1], q.v[1], 0.0),
                pt(WALL, q.u[0], q.v[1], 0.0),
            ];
            items.push(Item3 {
                shape: Shape3::Path { pts: corners, closed: true },
                style: Style::both(with_alpha(WALL_FILL, WALL_ALPHA), color::WALL, 2.0),
                when: None,
                layer: Layer::Wall,
                name: Some("wall"),
            });
            // hatch: lines u − v = k, about 14 across the quad
            let k0 = q.u[0] - q.v[1];
            let k1 = q.u[1] - q.v[0];
            let hs = nice_step((q.u[1] - q.u[0]).max(q.v[1] - q.v[0]), 14.0);
            let mut k = (k0 / hs).ceil() * hs;
            while k < k1 {
                // u = v + k inside the quad
                let va = q.v[0].max(q.u[0] - k);
                let vb = q.v[1].min(q.u[1] - k);
                if vb > va {
                    items.push(Item3 {
                        shape: seg(pt(WALL, va + k, va, 0.0), pt(WALL, vb + k, vb, 0.0)),
                        style: Style::stroke(with_alpha(color::WALL, 70), 1.0),
                        when: None,
                        layer: Layer::Wall,
                        name: None,
                    });
                }
                k += hs;
            }
            items.push(Item3 {
                shape: Shape3::Arrow { from: pt(WALL, 0.0, 0.0, 0.0), to: pt(WALL, 0.0, 0.0, 0.15), width: 2.0 },
                style: Style::fill(color::WALL),
                when: None,
                layer: Layer::Wall,
                name: Some("wall_normal"),
            });
            items.push(Item3 {
                shape: Shape3::Text { at: pt(WALL, 0.0, 0.0, 0.15), offset: [4.0, -4.0], text: "n".into(), size: 12.0 },
                style: Style::fill(color::WALL),
                when: None,
                layer: Layer::Wall,
                name: None,
            });
            items.push(Item3 {
                shape: Shape3::Text {
                    at: pt(WALL, q.u[0], q.v[1], 0.0),
                    offset: [4.0, 14.0],
                    text: "wall".into(),
                    size: 12.0,
                },
                style: Style::fill(color::WALL),
                when: None,
                layer: Layer::Wall,
                name: None,
            });
        }

        // the vehicle: the drop line to the ground, its bodies' solids, its marks
        items.push(Item3 {
            shape: seg(
                pt(BODY, 0.0, 0.0, 0.0),
                pt(WORLD, 0.0, 0.0, 0.0).plus("x", [1.0, 0.0, 0.0]).plus("y", [0.0, 1.0, 0.0]),
            ),
            style: Style::stroke(with_alpha(SHADOW, 160), 1.0).dashed_px(3.0),
            when: None,
            layer: Layer::Body,
            name: None,
        });
        for b in &bodies {
            items.extend(b.items());
        }
        items.extend(marks);
        let mut put = |shape: Shape3, style: Style, name: Option<&'static str>, when: Option<(&'static str, bool)>| {
            items.push(Item3 { shape, style, when, layer: Layer::Body, name });
        };
        put(
            Shape3::Dot { c: pt(EFFECTOR, 0.0, 0.0, 0.0), r: 6.0 },
            Style::fill(color::EFFECTOR),
            Some("effector"),
            Some(("contact", false)),
        );
        put(
            Shape3::Dot { c: pt(EFFECTOR, 0.0, 0.0, 0.0), r: 6.0 },
            Style::fill(CONTACT),
            Some("effector"),
            Some(("contact", true)),
        );
        // the contact force f_c n at O_e
        if g.max_fc > 0.0 && wall.is_some() {
            let k = 0.25 / g.max_fc;
            put(
                Shape3::Arrow {
                    from: pt(EFFECTOR, 0.0, 0.0, 0.0),
                    to: pt(EFFECTOR, 0.0, 0.0, 0.0).plus("f_c", [0.0, 0.0, k]),
                    width: 4.0,
                },
                Style::fill(CONTACT),
                Some("f_c"),
                Some(("contact", true)),
            );
            put(
                Shape3::Text {
                    at: pt(EFFECTOR, 0.0, 0.0, 0.0).plus("f_c", [0.0, 0.0, k]),
                    offset: [5.0, -5.0],
                    text: "f_c".into(),
                    size: 12.0,
                },
                Style::fill(CONTACT),
                None,
                Some(("contact", true)),
            );
        }
        // the set point and its heading yaw*
        let sr = 0.035;
        for st in [Style::stroke(with_alpha(WHITE, 230), 4.0), Style::stroke(color3::SETPOINT, 2.0)] {
            put(seg(pt(SETPOINT, -sr, 0.0, 0.0), pt(SETPOINT, 2.0 * sr, 0.0, 0.0)), st, Some("setpoint"), None);
            put(seg(pt(SETPOINT, 0.0, -sr, 0.0), pt(SETPOINT, 0.0, sr, 0.0)), st, None, None);
            put(seg(pt(SETPOINT, 0.0, 0.0, -sr), pt(SETPOINT, 0.0, 0.0, sr)), st, None, None);
        }
        let mut legend = vec![
            (TRACE, "UAV trace (grey: shadow on the ground)".to_string()),
            (color3::SETPOINT, "set point (x*, y*, z*) and heading yaw*".to_string()),
        ];
        legend.extend(vehicle_legend);
        if g.max_fc > 0.0 && wall.is_some() {
            legend.push((CONTACT, format!("contact force f_c n (0.25 m = {} N)", fmt_num(g.max_fc, 2))));
        }
        Self {
            geometry: g,
            bounds,
            frames,
            items,
            legend,
            wall,
            azimuth: DEFAULT_AZIMUTH,
            radius: bounds.radius(),
            bodies,
            page: None,
        }
    }

    /// The default view of the scene on a `w` x `h` px image (what view.html opens with).
    pub fn default_view(&self, w: f64, h: f64) -> Orbit {
        Orbit { azimuth: self.azimuth, ..Orbit::fit(self.bounds.centre(), self.radius, w, h) }
    }

    /// The frames' poses (origin, axes) at an instant whose channels `ch` gives (NaN: missing).
    pub fn poses(&self, ch: &dyn Fn(&str) -> f64) -> Vec<(V3, M3)> {
        let mut out: Vec<(V3, M3)> = Vec::with_capacity(self.frames.len());
        for f in &self.frames {
            let pose = match f {
                None => ([0.0; 3], IDENTITY),
                Some(f) => {
                    let o = eval_point(&f.origin, &out, ch);
                    let val = |c: &Chan| match c {
                        Chan::Col(n) => ch(n),
                        Chan::Const(v) => *v,
                    };
                    let m = match &f.rot {
                        Rot::Identity => IDENTITY,
                        Rot::Rpy(a) => rot_zyx(val(&a[0]), val(&a[1]), val(&a[2])),
                        Rot::Normal(n) => {
                            wall_basis([val(&n[0]), val(&n[1]), val(&n[2])]).unwrap_or([[f64::NAN; 3]; 3])
                        }
                        Rot::Of(k) => out.get(*k).map_or(IDENTITY, |p| p.1),
                        Rot::Joint { of, fixed, axis, angle } => {
                            let parent = out.get(*of).map_or(IDENTITY, |p| p.1);
                            mul_m(&parent, &mul_m(fixed, &rot_axis(*axis, val(angle))))
                        }
                    };
                    (o, m)
                }
            };
            out.push(pose);
        }
        out
    }

    /// The world position of a static point at the instant of `poses`.
    pub fn point(&self, p: &Pt3, poses: &[(V3, M3)], ch: &dyn Fn(&str) -> f64) -> V3 {
        eval_point(p, poses, ch)
    }

    /// The scene at one instant (channels `ch`: columns, interpolated), resolved to world
    /// coordinates, projected through `cam` and ordered for painting: 2-D primitives in pixels
    /// for [`crate::raster`] through [`PIXELS`]. `trace`: the whole run's rows (for the traces)
    /// and the row at or before the instant.
    pub fn display_list(&self, ch: &dyn Fn(&str) -> f64, trace: Option<&Trace3>, cam: &Orbit) -> Vec<Prim> {
        let poses = self.poses(ch);
        let eye = cam.eye();
        let basis = cam.basis();
        let k = cam.focal();
        let proj = |p: V3| cam.project_with(p, eye, basis, k);
        let mut ground: Vec<Prim> = Vec::new();
        let mut wall: Vec<Prim> = Vec::new();
        let mut body: Vec<(f64, usize, Prim)> = Vec::new();
        for (idx, it) in self.items.iter().enumerate() {
            if let Some((c, want)) = it.when {
                if (ch(c) > 0.5) != want {
                    continue;
                }
            }
            let world = |p: &Pt3| eval_point(p, &poses, ch);
            let colour = it.style.fill.or(it.style.stroke).unwrap_or(color::TEXT);
            let (prim, depth) = match &it.shape {
                Shape3::Path { pts, closed } => {
                    let Some(q) = pts.iter().map(|p| proj(world(p))).collect::<Option<Vec<_>>>() else { continue };
                    let d = q.iter().map(|v| v[2]).sum::<f64>() / q.len() as f64;
                    (Prim::Path { pts: q.iter().map(|v| [v[0], -v[1]]).collect(), closed: *closed, style: it.style }, d)
                }
                Shape3::Dot { c, r } => {
                    let Some(q) = proj(world(c)) else { continue };
                    (Prim::Circle { c: [q[0], -q[1]], r: *r, style: it.style }, q[2])
                }
                Shape3::Arrow { from, to, width } => {
                    let (Some(a), Some(b)) = (proj(world(from)), proj(world(to))) else { continue };
                    (
                        Prim::Arrow { from: [a[0], -a[1]], to: [b[0], -b[1]], width: *width, color: colour },
                        0.5 * (a[2] + b[2]),
                    )
                }
                Shape3::Text { at, offset, text, size } => {
                    let Some(q) = proj(world(at)) else { continue };
                    (
                        Prim::Text {
                            at: [q[0], -q[1]],
                            offset: *offset,
                            text: text.clone(),
                            size: *size,
                            color: colour,
                            right: false,
                        },
                        q[2],
                    )
                }
                Shape3::Trace { xyz, upto } => {
                    let Some(tr) = trace else { continue };
                    let pts = tr.points(xyz, *upto, ch);
                    let q: Vec<[f64; 2]> = pts.iter().filter_map(|p| proj(*p)).map(|v| [v[0], -v[1]]).collect();
                    if q.len() < 2 {
                        continue;
                    }
                    (Prim::Path { pts: q, closed: false, style: it.style }, 0.0)
                }
            };
            match it.layer {
                Layer::Ground => ground.push(prim),
                Layer::Wall => wall.push(prim),
                Layer::Body => body.push((depth, idx, prim)),
            }
        }
        // far to near; ties keep list order
        body.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let front = self.camera_on_free_side(&poses, eye);
        let mut out = ground;
        if front {
            out.append(&mut wall);
        }
        out.extend(body.into_iter().map(|(_, _, p)| p));
        out.extend(wall);
        out
    }

    /// Whether the eye is on the wall's free side (true without a wall).
    pub fn camera_on_free_side(&self, poses: &[(V3, M3)], eye: V3) -> bool {
        if self.wall.is_none() {
            return true;
        }
        let (o, m) = poses[frame::WALL];
        let n = [m[0][2], m[1][2], m[2][2]];
        let side = dot(n, sub(eye, o));
        side >= 0.0 || side.is_nan()
    }

    /// The compact form embedded in view.html: `{bounds, centre, radius, view, frames, items,
    /// legend}` — points `[f, x, y, z]` or `[f, x, y, z, [[channel, dx, dy, dz], ...]]`; frames
    /// `null` (world) or `{o: point, rot}` with rot `null` (identity), `{rpy: [c, c, c]}`,
    /// `{normal: [c, c, c]}` or `{of: frame}`, a channel `c` a column name or a number; items
    /// `{k: path | dot | arrow | text | trace, layer, name?, when?, fill?, stroke?, lw?, dash?}`.
    pub fn to_json(&self) -> Value {
        let frames: Vec<Value> = self
            .frames
            .iter()
            .map(|f| match f {
                None => Value::Null,
                Some(f) => {
                    let rot = match &f.rot {
                        Rot::Identity => Value::Null,
                        Rot::Rpy(a) => json!({"rpy": a.iter().map(Chan::json).collect::<Vec<_>>()}),
                        Rot::Normal(n) => json!({"normal": n.iter().map(Chan::json).collect::<Vec<_>>()}),
                        Rot::Of(k) => json!({"of": k}),
                        Rot::Joint { of, fixed, axis, angle } => {
                            json!({"joint": {"of": of, "m": fixed, "axis": axis, "q": angle.json()}})
                        }
                    };
                    json!({"o": f.origin.json(), "rot": rot})
                }
            })
            .collect();
        let items: Vec<Value> = self
            .items
            .iter()
            .map(|it| {
                let mut o = match &it.shape {
                    Shape3::Path { pts, closed } => {
                        json!({"k": "path", "p": pts.iter().map(Pt3::json).collect::<Vec<_>>(), "closed": closed})
                    }
                    Shape3::Dot { c, r } => json!({"k": "dot", "c": c.json(), "r": r}),
                    Shape3::Arrow { from, to, width } => {
                        json!({"k": "arrow", "a": from.json(), "b": to.json(), "w": width})
                    }
                    Shape3::Text { at, offset, text, size } => {
                        json!({"k": "text", "at": at.json(), "off": offset, "text": text, "size": size})
                    }
                    Shape3::Trace { xyz, upto } => {
                        json!({"k": "trace", "xyz": xyz.iter().map(Chan::json).collect::<Vec<_>>(), "upto": upto})
                    }
                };
                let m = o.as_object_mut().expect("object");
                m.insert("layer".into(), json!(it.layer.name()));
                let st = &it.style;
                if let Some(f) = st.fill {
                    m.insert("fill".into(), json!(css(f)));
                }
                if let Some(s) = st.stroke {
                    m.insert("stroke".into(), json!(css(s)));
                    m.insert("lw".into(), json!(st.width));
                }
                if st.dash > 0.0 {
                    m.insert("dash".into(), json!(st.dash));
                }
                if let Some((c, want)) = it.when {
                    m.insert("when".into(), json!([c, want]));
                }
                if let Some(n) = it.name {
                    m.insert("name".into(), json!(n));
                }
                o
            })
            .collect();
        let b = &self.bounds;
        let mut out = json!({
            "bounds": [b.lo[0], b.hi[0], b.lo[1], b.hi[1], b.lo[2], b.hi[2]],
            "centre": b.centre(),
            "radius": self.radius,
            "view": {"azimuth": self.azimuth, "elevation": DEFAULT_ELEVATION, "fov": DEFAULT_FOV},
            "near": NEAR,
            "frames": frames,
            "items": items,
            "legend": self.legend.iter().map(|(c, l)| json!([css(*c), l])).collect::<Vec<_>>(),
            "geometry": {"r": self.geometry.r, "h": self.geometry.h, "c": self.geometry.c,
                         "thrust_max": self.geometry.thrust_max, "flap_max": self.geometry.flap_max, "max_fc": self.geometry.max_fc},
        });
        // a vehicle drawn from geometry lists its bodies; the ducted fan's page stays as it was
        if self.page.is_some() {
            out["bodies"] = Value::Array(self.bodies.iter().map(Body3::json).collect());
        }
        if let Some(Value::Object(p)) = &self.page {
            for (k, v) in p {
                out[k.as_str()] = v.clone();
            }
        }
        out
    }

    /// The columns the scene's frames, items and traces read.
    pub fn channels(&self) -> Vec<&'static str> {
        let mut out: Vec<&'static str> = Vec::new();
        let mut add = |c: &'static str| {
            if !out.contains(&c) {
                out.push(c);
            }
        };
        let pt = |p: &Pt3, add: &mut dyn FnMut(&'static str)| p.along.iter().for_each(|(c, _)| add(c));
        for f in self.frames.iter().flatten() {
            pt(&f.origin, &mut add);
            if let Rot::Rpy(a) | Rot::Normal(a) = &f.rot {
                for c in a {
                    if let Chan::Col(n) = c {
                        add(n);
                    }
                }
            }
            if let Rot::Joint { angle: Chan::Col(n), .. } = &f.rot {
                add(n);
            }
        }
        for it in &self.items {
            if let Some((c, _)) = it.when {
                add(c);
            }
            match &it.shape {
                Shape3::Path { pts, .. } => pts.iter().for_each(|p| pt(p, &mut add)),
                Shape3::Dot { c, .. } => pt(c, &mut add),
                Shape3::Arrow { from, to, .. } => {
                    pt(from, &mut add);
                    pt(to, &mut add);
                }
                Shape3::Text { at, .. } => pt(at, &mut add),
                Shape3::Trace { xyz, .. } => xyz.iter().for_each(|c| {
                    if let Chan::Col(n) = c {
                        add(n)
                    }
                }),
            }
        }
        out
    }
}

/// The wall's per-row columns (a moving plane).
const WALL_CHANNELS: [&str; 6] =
    ["wall_point_x", "wall_point_y", "wall_point_z", "wall_normal_x", "wall_normal_y", "wall_normal_z"];

fn eval_point(p: &Pt3, poses: &[(V3, M3)], ch: &dyn Fn(&str) -> f64) -> V3 {
    let mut l = p.p;
    for (c, d) in &p.along {
        let v = ch(c);
        l = add(l, scale(*d, v));
    }
    let (o, m) = poses.get(p.f).copied().unwrap_or(([0.0; 3], IDENTITY));
    add(o, mul(&m, l))
}

/// The run's largest f_c \[N\] (0 without any).
pub fn max_fc(run: &Run3) -> f64 {
    run.get("f_c").map_or(0.0, |f| f.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max))
}

fn bounds_of(pts: &[V3], g: &Geometry3) -> Bounds3 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in pts {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if !lo[0].is_finite() {
        return Bounds3 { lo: [-0.5, -0.5, 0.0], hi: [0.5, 0.5, 1.5] };
    }
    let m = g.r.abs() + 0.15;
    for k in 0..3 {
        lo[k] -= m;
        hi[k] += m;
    }
    // room above for the thrust arrow
    hi[2] += 0.2;
    Bounds3 { lo, hi }
}

/// The whole run's rows for the traces, and the row at or before the instant.
pub struct Trace3<'a> {
    /// Columns by name.
    pub get: &'a dyn Fn(&str) -> Option<&'a [f64]>,
    /// The row at or before the instant.
    pub now: usize,
}

impl Trace3<'_> {
    fn points(&self, xyz: &[Chan; 3], upto: bool, ch: &dyn Fn(&str) -> f64) -> Vec<V3> {
        let cols: Vec<Result<&[f64], f64>> = xyz
            .iter()
            .map(|c| match c {
                Chan::Col(n) => (self.get)(n).ok_or(f64::NAN),
                Chan::Const(v) => Err(*v),
            })
            .collect();
        let n = cols.iter().filter_map(|c| c.as_ref().ok().map(|c| c.len())).min().unwrap_or(0);
        let end = if upto { (self.now + 1).min(n) } else { n };
        let at = |i: usize| -> V3 { std::array::from_fn(|k| cols[k].as_ref().map_or_else(|v| *v, |c| c[i])) };
        let mut out: Vec<V3> = (0..end).map(at).filter(|p| p.iter().all(|v| v.is_finite())).collect();
        if upto {
            let now: V3 = std::array::from_fn(|k| match &xyz[k] {
                Chan::Col(n) => ch(n),
                Chan::Const(v) => *v,
            });
            if now.iter().all(|v| v.is_finite()) {
                out.push(now);
            }
        }
        out
    }
}

/// The raster camera for [`Scene3::display_list`]'s primitives, whose points are already pixels
/// (with y negated: [`Camera`] maps (x, y) to (x, −y) at this camera).
pub const PIXELS: Camera = Camera { k: 1.0, ox: 0.0, oy: 0.0 };

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data3d::row;
    use crate::fixture3d;

    #[test]
    fn the_effector_frame_is_the_csv_effector_at_every_row() {
        let run = fixture3d::run();
        let sc = Scene3::of_run(&run);
        let mut worst: f64 = 0.0;
        for i in 0..run.rows() {
            let ch = row(&run, i);
            let poses = sc.poses(&ch);
            let oe = poses[frame::EFFECTOR].0;
            let csv = [run.get("x_e").unwrap()[i], run.get("y_e").unwrap()[i], run.get("z_e").unwrap()[i]];
            worst = worst.max(norm(sub(oe, csv)));
        }
        assert!(worst < 1e-12, "|O_e - (x_e, y_e, z_e)| up to {worst}");
        // the wall frame is the row's plane
        let ch = row(&run, 100);
        let (o, m) = sc.poses(&ch)[frame::WALL];
        assert_eq!(o, [ch("wall_point_x"), ch("wall_point_y"), ch("wall_point_z")]);
        let n = [ch("wall_normal_x"), ch("wall_normal_y"), ch("wall_normal_z")];
        assert!((0..3).all(|k| (m[k][2] - n[k] / norm(n)).abs() < 1e-15));
    }

    #[test]
    fn projection_is_a_pinhole_and_the_default_view_frames_the_run() {
        let cam = Orbit {
            target: [1.0, 2.0, 0.5],
            distance: 3.0,
            azimuth: 0.7,
            elevation: 0.3,
            fov: 0.8,
            width: 640.0,
            height: 360.0,
        };
        // the target is at the centre, at depth = distance
        let c = cam.project(cam.target).unwrap();
        assert!((c[0] - 320.0).abs() < 1e-9 && (c[1] - 180.0).abs() < 1e-9 && (c[2] - 3.0).abs() < 1e-12);
        // a point along `up` at the target's depth: tan(fov/2) * distance up is the image's top
        let (_, up, _) = cam.basis();
        let top = cam.project(add(cam.target, scale(up, 3.0 * (0.4f64).tan()))).unwrap();
        assert!((top[1] - 0.0).abs() < 1e-9, "top edge: {top:?}");
        // behind the eye: not drawn
        let e = cam.eye();
        assert!(cam.project(add(e, sub(e, cam.target))).is_none());
        // the default camera of the fixture sees every row's p and O_e inside the image
        let run = fixture3d::run();
        let sc = Scene3::of_run(&run);
        let cam = sc.default_view(640.0, 360.0);
        for i in 0..run.rows() {
            let ch = row(&run, i);
            for p in [[ch("x"), ch("y"), ch("z")], [ch("x_e"), ch("y_e"), ch("z_e")]] {
                let q = cam.project(p).unwrap();
                assert!(q[0] > 0.0 && q[0] < 640.0 && q[1] > 0.0 && q[1] < 360.0, "row {i}: {q:?}");
            }
        }
    }

    #[test]
    fn the_display_list_orders_the_wall_by_the_cameras_side_and_shows_f_c_in_contact() {
        let run = fixture3d::run();
        let sc = Scene3::of_run(&run);
        let contact = run.in_contact();
        let i_in = contact.iter().position(|&c| c).unwrap();
        let get = |n: &str| run.get(n);
        let cam = sc.default_view(640.0, 360.0);
        let arrows = |i: usize, cam: &Orbit| {
            let ch = row(&run, i);
            let tr = Trace3 { get: &get, now: i };
            sc.display_list(&ch, Some(&tr), cam)
        };
        let red = |l: &[Prim]| {
            l.iter().filter(|p| matches!(p, Prim::Arrow { color, .. } if *color == color::CONTACT)).count()
        };
        assert_eq!(red(&arrows(i_in, &cam)), 1, "the f_c arrow in contact");
        assert_eq!(red(&arrows(0, &cam)), 0, "none out of contact");
        // the wall's fill: before the vehicle seen from the free side, after it from behind
        let wall_fill = with_alpha(color::WALL_FILL, WALL_ALPHA);
        let pos = |l: &[Prim]| {
            l.iter()
                .position(|p| matches!(p, Prim::Path { style, closed: true, .. } if style.fill == Some(wall_fill)))
                .unwrap()
        };
        let cg = |l: &[Prim]| {
            l.iter().position(|p| matches!(p, Prim::Circle { style, .. } if style.fill == Some(color::WHITE) && style.stroke == Some(color::FAN))).unwrap()
        };
        let ch = row(&run, i_in);
        let poses = sc.poses(&ch);
        let (o, m) = poses[frame::WALL];
        let n = [m[0][2], m[1][2], m[2][2]];
        for side in [1.0, -1.0] {
            // put the eye 3 m from the wall point along ±n
            let eye = add(o, scale(n, 3.0 * side));
            let d = sub(eye, o);
            let cam = Orbit {
                target: o,
                distance: norm(d),
                azimuth: d[1].atan2(d[0]),
                elevation: (d[2] / norm(d)).asin(),
                ..cam
            };
            assert_eq!(sc.camera_on_free_side(&poses, cam.eye()), side > 0.0);
            let l = arrows(i_in, &cam);
            assert_eq!(pos(&l) < cg(&l), side > 0.0, "side {side}");
        }
    }

    #[test]
    fn a_wall_known_only_from_the_summary_is_fixed_and_no_wall_draws_none() {
        let mut run = fixture3d::run();
        let names: Vec<String> = run.trajectory.names().iter().filter(|n| !n.starts_with("wall_")).cloned().collect();
        let cols = names.iter().map(|n| run.get(n).unwrap().to_vec()).collect();
        run.trajectory = aeroarm_io::Trajectory::from_columns(names, cols);
        let sc = Scene3::of_run(&run);
        let w = run.info.wall.unwrap();
        assert_eq!(sc.frames[frame::WALL].as_ref().unwrap().rot, Rot::Normal(w.normal.map(Chan::Const)));
        {
            let ch = row(&run, 50);
            let (o, m) = sc.poses(&ch)[frame::WALL];
            assert_eq!(o, w.point);
            assert!((0..3).all(|k| (m[k][2] - w.normal[k]).abs() < 1e-15));
            assert!(!sc.channels().iter().any(|c| c.starts_with("wall_")));
        }
        // no wall: no wall items, no f_c arrow, the effector frame has the world's axes
        run.info.contact_model = "none".into();
        let sc = Scene3::of_run(&run);
        assert!(sc.wall.is_none());
        assert!(sc.items.iter().all(|i| i.layer != Layer::Wall && i.name != Some("f_c")));
        assert_eq!(sc.frames[frame::EFFECTOR].as_ref().unwrap().rot, Rot::Identity);
        assert_eq!(sc.azimuth, DEFAULT_AZIMUTH);
        // the effector is still O_e
        let ch = row(&run, 50);
        let oe = sc.poses(&ch)[frame::EFFECTOR].0;
        assert!((oe[0] - ch("x_e")).abs() < 1e-12 && (oe[2] - ch("z_e")).abs() < 1e-12);
    }

    #[test]
    fn the_default_view_sees_the_wall_from_its_free_side() {
        // the planar wall (n = -x) is seen from the default side; a wall facing +x+y turns the view
        assert_eq!(default_azimuth([-1.0, 0.0, 0.0]), DEFAULT_AZIMUTH);
        for n in [[0.667, 0.667, 0.33], [1.0, 0.0, 0.0], [0.0, 1.0, -0.2]] {
            let az = default_azimuth(n);
            let d = [az.cos(), az.sin()];
            assert!(d[0] * n[0] + d[1] * n[1] > 0.0, "{n:?}: azimuth {az} looks from behind");
        }
        assert_eq!(default_azimuth([0.0, 0.0, 1.0]), DEFAULT_AZIMUTH, "a floor: any side");
    }

    #[test]
    fn the_json_lists_the_channels_and_names_the_effector() {
        let run = fixture3d::run();
        let sc = Scene3::of_run(&run);
        let v = sc.to_json();
        let items = v["items"].as_array().unwrap();
        assert_eq!(items.iter().filter(|i| i["name"] == "effector").count(), 2, "free and in contact");
        assert_eq!(v["frames"][frame::BODY]["rot"]["rpy"], json!(["roll", "pitch", "yaw"]));
        assert_eq!(
            v["frames"][frame::WALL]["rot"]["normal"],
            json!(["wall_normal_x", "wall_normal_y", "wall_normal_z"]),
            "the fixture's wall moves"
        );
        let ch = sc.channels();
        for c in [
            "x",
            "y",
            "z",
            "roll",
            "pitch",
            "yaw",
            "d_m",
            "d_l",
            "d_e",
            "x_e",
            "T",
            "F_x",
            "F_y",
            "f_c",
            "contact",
            "x_ref",
            "yaw_ref",
            "wall_point_x",
            "wall_normal_z",
        ] {
            assert!(ch.contains(&c), "{c} in {ch:?}");
        }
    }
}
