//! The vehicles of the 3-D scene ([`crate::scene3d`]) as bodies of solids posed by frames
//! ([`Vehicle3`]): the paper's 3-D ducted fan ([`ducted_fan`]) and a multirotor read from URDF
//! ([`multirotor`]): each link's `<visual>` boxes, cylinders and spheres (a mesh as its bounding
//! box), the rotors of the scenario's table as discs with their thrust arrows, every link posed
//! per row by the tree's forward kinematics of the row's joint columns (frames chained joint by
//! joint, [`crate::items3d::Rot::Joint`], the same in view.html).

use crate::items3d::{
    frame, intern, pt, Body3, Chan, Frame3, Geometry3, Item3, Layer, Part, Pt3, Rot, Shape3, Solid, Vehicle3,
};
use crate::orbit::{add, norm, scale, sub, wall_basis, IDENTITY, M3, V3};
use crate::scene::{color, color3, with_alpha, Style};
use aeroarm_core::multibody::{JointKind, Transform};
use aeroarm_sim::urdf::{stl_bounds, Geometry, UrdfModel, Visual};

/// Duct radius and half height \[m\] of the drawn ducted fan (scaled to the arm).
pub(crate) fn duct(g: &Geometry3) -> (f64, f64) {
    ((0.72 * g.r.abs()).clamp(0.06, 0.1), 0.055)
}

fn seg(a: Pt3, b: Pt3) -> Shape3 {
    Shape3::Path { pts: vec![a, b], closed: false }
}

fn mark(shape: Shape3, style: Style, name: Option<&'static str>) -> Item3 {
    Item3 { shape, style, when: None, layer: Layer::Body, name }
}

/// The body axes x_b, y_b, z_b of length `al` (z: 0.9 al) with their labels.
fn body_axes(marks: &mut Vec<Item3>, al: f64) {
    use color3::{AXIS_X, AXIS_Y, AXIS_Z};
    use frame::BODY;
    for (d, col, name) in
        [([al, 0.0, 0.0], AXIS_X, "x_b"), ([0.0, al, 0.0], AXIS_Y, "y_b"), ([0.0, 0.0, 0.9 * al], AXIS_Z, "z_b")]
    {
        marks.push(mark(
            Shape3::Arrow { from: pt(BODY, 0.0, 0.0, 0.0), to: pt(BODY, d[0], d[1], d[2]), width: 2.0 },
            Style::fill(col),
            Some(name),
        ));
        marks.push(mark(
            Shape3::Text { at: pt(BODY, d[0], d[1], d[2]), offset: [4.0, -4.0], text: name.into(), size: 11.0 },
            Style::fill(col),
            None,
        ));
    }
}

/// O_e of the ducted fan as a point of the body frame: [r, 0, −h] + d_e e_x + d_l e_y + d_m e_z.
pub fn ducted_fan_effector(g: &Geometry3) -> Pt3 {
    pt(frame::BODY, g.r, 0.0, -g.h)
        .plus("d_e", [1.0, 0.0, 0.0])
        .plus("d_l", [0.0, 1.0, 0.0])
        .plus("d_m", [0.0, 0.0, 1.0])
}

/// The 3-D ducted fan (`[plant] model = "full-3d"`, scenario-contract-3d.md) in the body frame:
/// the duct (a cylinder), the rotor (a disc), the struts down to the vanes at z = −c and the flap
/// forces F_x, F_y there, the body axes, the thrust T along z_b (0.45 m = the thrust limit), and
/// the arm's three prismatic stages: the base plate at [r, 0, −h], d_m along z_b to O_m, d_e
/// along x_b, d_l along y_b to O_e.
pub fn ducted_fan(g: &Geometry3) -> Vehicle3 {
    use color::{ARM, ARM_ROD, DUCT, DUCT_FILL, FAN, HUB, THRUST, VANE, WHITE};
    use frame::BODY;
    let (w, half) = duct(g);
    let duct_body = Body3 {
        name: "duct".into(),
        frame: BODY,
        parts: vec![
            Part {
                solid: Solid::Cylinder { radius: w, length: 2.0 * half, sides: 28, generators: 8 },
                at: [0.0; 3],
                rot: IDENTITY,
                face: Style::both(with_alpha(DUCT_FILL, 60), DUCT, 2.0),
                edge: Style::stroke(DUCT, 1.5),
                name: Some("duct"),
            },
            Part {
                solid: Solid::Disc { radius: w - 0.012, sides: 24 },
                at: [0.0, 0.0, 0.6 * half],
                rot: IDENTITY,
                face: Style::fill(with_alpha(FAN, 70)),
                edge: Style::fill(with_alpha(FAN, 70)),
                name: None,
            },
        ],
    };
    let mut m: Vec<Item3> = Vec::new();
    let mut put = |shape: Shape3, style: Style, name: Option<&'static str>| m.push(mark(shape, style, name));
    // struts down to the vanes at z = -c, the vanes (crossed) and the flap forces
    let cz = -g.c.abs();
    for (sx, sy) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
        put(
            seg(pt(BODY, sx * w, sy * w, -half), pt(BODY, sx * 0.45 * w, sy * 0.45 * w, cz)),
            Style::stroke(HUB, 1.5),
            None,
        );
    }
    put(seg(pt(BODY, -0.45 * w, 0.0, cz), pt(BODY, 0.45 * w, 0.0, cz)), Style::stroke(VANE, 3.0), None);
    put(seg(pt(BODY, 0.0, -0.45 * w, cz), pt(BODY, 0.0, 0.45 * w, cz)), Style::stroke(VANE, 3.0), None);
    let fk = 0.15 / g.flap_max.max(1e-9);
    for (ch, d) in [("F_x", [fk, 0.0, 0.0]), ("F_y", [0.0, fk, 0.0])] {
        put(
            Shape3::Arrow { from: pt(BODY, 0.0, 0.0, cz), to: pt(BODY, 0.0, 0.0, cz).plus(ch, d), width: 2.5 },
            Style::fill(VANE),
            Some(ch),
        );
    }
    body_axes(&mut m, 1.9 * w);
    let mut put = |shape: Shape3, style: Style, name: Option<&'static str>| m.push(mark(shape, style, name));
    put(Shape3::Dot { c: pt(BODY, 0.0, 0.0, 0.0), r: 4.0 }, Style::both(WHITE, FAN, 1.5), Some("cg"));
    // thrust along z_b from the inlet
    let tk = 0.45 / g.thrust_max.max(1e-9);
    let inlet = pt(BODY, 0.0, 0.0, half + 0.012);
    put(
        Shape3::Arrow { from: inlet.clone(), to: inlet.clone().plus("T", [0.0, 0.0, tk]), width: 3.5 },
        Style::fill(THRUST),
        Some("T"),
    );
    put(
        Shape3::Text { at: inlet.plus("T", [0.0, 0.0, tk]), offset: [6.0, 0.0], text: "T".into(), size: 12.0 },
        Style::fill(THRUST),
        None,
    );
    // the arm: base plate at [r, 0, -h] (normal x_b), d_m along z_b to O_m, d_e along x_b, d_l along y_b to O_e
    let (r, h) = (g.r, g.h);
    if r.abs() > w {
        put(seg(pt(BODY, r.signum() * w, 0.0, -h), pt(BODY, r, 0.0, -h)), Style::stroke(ARM, 4.0), None);
    }
    let pl = 0.022;
    put(
        Shape3::Path {
            pts: vec![
                pt(BODY, r, -pl, -h - pl),
                pt(BODY, r, pl, -h - pl),
                pt(BODY, r, pl, -h + pl),
                pt(BODY, r, -pl, -h + pl),
            ],
            closed: true,
        },
        Style::both(with_alpha(ARM, 200), ARM, 1.0),
        Some("base_plate"),
    );
    let om = pt(BODY, r, 0.0, -h).plus("d_m", [0.0, 0.0, 1.0]);
    let elbow = om.clone().plus("d_e", [1.0, 0.0, 0.0]);
    put(seg(pt(BODY, r, 0.0, -h), om.clone()), Style::stroke(ARM_ROD, 4.0), Some("stage_m"));
    put(seg(om.clone(), elbow.clone()), Style::stroke(ARM_ROD, 3.5), Some("stage_e"));
    put(seg(elbow, ducted_fan_effector(g)), Style::stroke(ARM, 3.0), Some("stage_l"));
    put(Shape3::Dot { c: om, r: 3.5 }, Style::both(WHITE, color::EFFECTOR, 1.2), Some("O_m"));
    Vehicle3 {
        frames: Vec::new(),
        bodies: vec![duct_body],
        marks: m,
        effector: ducted_fan_effector(g),
        legend: vec![
            (color3::AXIS_X, "body axes x_b, y_b, z_b".to_string()),
            (THRUST, format!("thrust T (0.45 m = {} N)", fmt0(g.thrust_max))),
            (VANE, "flap forces F_x, F_y".to_string()),
        ],
    }
}

fn fmt0(v: f64) -> String {
    format!("{v:.0}")
}

/// A rotor as the scene draws it: where it sits on the base link, its thrust axis and the top
/// of its thrust range (the contract's `[[rotors]]` table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotorGeom {
    /// Position in the base link frame \[m\].
    pub position: V3,
    /// Unit thrust direction in the base link frame.
    pub axis: V3,
    /// +1 counter-clockwise about +axis, −1 clockwise.
    pub spin: f64,
    /// The thrust range's upper end \[N\].
    pub thrust_max: f64,
}

fn m3(r: &nalgebra::Matrix3<f64>) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)]))
}

fn v3(v: &nalgebra::Vector3<f64>) -> V3 {
    [v[0], v[1], v[2]]
}

/// The solid standing for `v` (posed in its link frame by `origin`) or `None`: a mesh is its
/// STL bounding box when the file can be read, else the link's first collision primitive, else
/// a 3 cm box; `notes` says which mesh was not read and what stands for it.
fn solid_of(urdf: &UrdfModel, v: &Visual, notes: &mut Vec<String>) -> Option<(Solid, Transform)> {
    let cyl = |radius: f64, length: f64| Solid::Cylinder { radius, length, sides: 20, generators: 6 };
    match &v.geometry {
        Geometry::Box { size } => Some((Solid::Box { size: v3(size) }, v.origin)),
        Geometry::Cylinder { radius, length } => Some((cyl(*radius, *length), v.origin)),
        Geometry::Sphere { radius } => Some((Solid::Sphere { radius: *radius }, v.origin)),
        Geometry::Mesh { filename, scale: s } => {
            let path = urdf.mesh_path(filename);
            let stl = path.as_ref().filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("stl")));
            let why = match (&path, stl.map(|p| stl_bounds(p))) {
                (_, Some(Ok((lo, hi)))) => {
                    let size: V3 = std::array::from_fn(|k| ((hi[k] - lo[k]) * s[k]).abs());
                    let centre =
                        nalgebra::Vector3::from(std::array::from_fn::<f64, 3, _>(|k| 0.5 * (lo[k] + hi[k]) * s[k]));
                    let origin = Transform {
                        rotation: v.origin.rotation,
                        translation: v.origin.translation + v.origin.rotation * centre,
                    };
                    return Some((Solid::Box { size }, origin));
                }
                (_, Some(Err(e))) => format!("cannot read it ({e})"),
                (Some(_), None) => "not an STL file".to_string(),
                (None, None) => "not found next to the URDF file".to_string(),
            };
            let stand_in =
                urdf.collisions.iter().find(|c| c.link == v.link && !matches!(c.geometry, Geometry::Mesh { .. }));
            let link = &v.link;
            match stand_in {
                Some(c) => {
                    notes.push(format!(
                        "URDF link `{link}`: mesh `{filename}` {why}: drawn as its <collision> geometry"
                    ));
                    solid_of(urdf, c, notes)
                }
                None => {
                    notes.push(format!("URDF link `{link}`: mesh `{filename}` {why}: drawn as a 3 cm box"));
                    Some((Solid::Box { size: [0.03; 3] }, v.origin))
                }
            }
        }
    }
}

/// A multirotor from its URDF and rotor table: frame [`frame::BODY`] is the root link's
/// (posed by x, y, z, roll, pitch, yaw), one frame per actuated joint after the scene's own,
/// chained parent first (origin at the joint's `<origin>` in its parent, moved along the axis by
/// a prismatic joint's `q_<joint>`; axes `R_parent R_origin rot(axis, q_<joint>)` for a revolute
/// or continuous one: the forward kinematics of `aeroarm_core::multibody`), every link's visuals
/// as solids in its body's frame (fixed links at their placement), the rotors as discs (radius:
/// 0.45 of the closest two rotors' distance, within [0.03, 0.25] m) with their thrust arrows
/// (`thrust_<i>`, 0.25 m = the largest thrust limit), the body axes and the base origin. The
/// effector is the `x_e, y_e, z_e` columns' point. `notes`: what could not be drawn as written
/// (meshes).
pub fn multirotor(urdf: Option<&UrdfModel>, rotors: &[RotorGeom], notes: &mut Vec<String>) -> Vehicle3 {
    use color::{ARM_ROD, FAN, THRUST, WHITE};
    let mut frames = Vec::new();
    let mut bodies = Vec::new();
    if let Some(urdf) = urdf {
        links(urdf, &mut frames, &mut bodies, notes);
    }
    // the rotors
    let mut closest = f64::INFINITY;
    for (i, a) in rotors.iter().enumerate() {
        for b in &rotors[i + 1..] {
            closest = closest.min(norm(sub(a.position, b.position)));
        }
    }
    let rr = if closest.is_finite() { (0.45 * closest).clamp(0.03, 0.25) } else { 0.1 };
    let t_max = rotors.iter().map(|r| r.thrust_max).fold(0.0, f64::max).max(1e-9);
    let tk = 0.25 / t_max;
    let mut marks = Vec::new();
    let mut parts = Vec::new();
    for (i, r) in rotors.iter().enumerate() {
        let basis = wall_basis(r.axis).unwrap_or(IDENTITY);
        parts.push(Part {
            solid: Solid::Disc { radius: rr, sides: 24 },
            at: r.position,
            rot: basis,
            face: Style::both(with_alpha(FAN, 45), FAN, 1.2),
            edge: Style::stroke(FAN, 1.0),
            name: Some(intern(&format!("rotor_{}", i + 1))),
        });
        let a = norm(r.axis).max(1e-12);
        let u = scale(r.axis, 1.0 / a);
        let from = Pt3 { f: frame::BODY, p: add(r.position, scale(u, 0.01)), along: Vec::new() };
        let ch = intern(&format!("thrust_{}", i + 1));
        marks.push(mark(
            Shape3::Arrow { from: from.clone(), to: from.plus(ch, scale(u, tk)), width: 2.5 },
            Style::fill(THRUST),
            Some(ch),
        ));
    }
    if !parts.is_empty() {
        bodies.push(Body3 { name: "rotors".into(), frame: frame::BODY, parts });
    }
    let arm = rotors.iter().map(|r| norm(r.position)).fold(0.0, f64::max);
    body_axes(&mut marks, if arm > 0.0 { 0.8 * arm } else { 0.2 });
    marks.push(mark(
        Shape3::Dot { c: pt(frame::BODY, 0.0, 0.0, 0.0), r: 4.0 },
        Style::both(WHITE, FAN, 1.5),
        Some("cg"),
    ));
    // the effector's link: a short line from its link's origin would need its frame; the dot is
    // drawn by the scene at the x_e, y_e, z_e point
    let effector = pt(frame::WORLD, 0.0, 0.0, 0.0)
        .plus("x_e", [1.0, 0.0, 0.0])
        .plus("y_e", [0.0, 1.0, 0.0])
        .plus("z_e", [0.0, 0.0, 1.0]);
    Vehicle3 {
        frames,
        bodies,
        marks,
        effector,
        legend: vec![
            (color3::AXIS_X, "body axes x_b, y_b, z_b".to_string()),
            (THRUST, format!("rotor thrusts (0.25 m = {} N)", fmt0(t_max))),
            (ARM_ROD, "links: the URDF's <visual> geometry".to_string()),
        ],
    }
}

/// The URDF's joint frames (parents first) and its links' solids.
fn links(urdf: &UrdfModel, frames: &mut Vec<Frame3>, bodies: &mut Vec<Body3>, notes: &mut Vec<String>) {
    use color::{ARM, ARM_ROD, DUCT, DUCT_FILL};
    let mb = &urdf.multibody;
    let n = mb.joints();
    // one frame per actuated joint, parents first
    let mut body_frame: Vec<Option<usize>> = vec![None; n + 1];
    body_frame[0] = Some(frame::BODY);
    while frames.len() < n {
        let before = frames.len();
        for j in 0..n {
            let (Some(pf), None) = (body_frame[mb.parent(j)], body_frame[j + 1]) else { continue };
            let o = mb.origin(j);
            let axis = v3(&mb.axis(j));
            let q = intern(&format!("q_{}", urdf.joint_names[j]));
            let prismatic = mb.kind(j) == JointKind::Prismatic;
            let mut origin = Pt3 { f: pf, p: v3(&o.translation), along: Vec::new() };
            if prismatic {
                origin.along.push((q, v3(&(o.rotation * mb.axis(j)))));
            }
            let angle = if prismatic { Chan::Const(0.0) } else { Chan::Col(q) };
            frames.push(Frame3 { origin, rot: Rot::Joint { of: pf, fixed: m3(&o.rotation), axis, angle } });
            body_frame[j + 1] = Some(frame::SETPOINT + frames.len());
        }
        assert!(frames.len() > before, "the tree's parents come first");
    }
    // the links' visuals
    for (li, link) in urdf.link_names.iter().enumerate() {
        let Some(lf) = mb.link_frame(li) else { continue };
        let Some(f) = body_frame.get(lf.body).copied().flatten() else { continue };
        let (face, edge) = if lf.body == 0 {
            (Style::both(with_alpha(DUCT_FILL, 35), with_alpha(DUCT, 200), 1.0), Style::stroke(DUCT, 1.0))
        } else {
            (Style::both(with_alpha(ARM_ROD, 230), ARM, 1.5), Style::stroke(ARM, 1.2))
        };
        let mut parts = Vec::new();
        for v in urdf.visuals.iter().filter(|v| &v.link == link) {
            let Some((solid, origin)) = solid_of(urdf, v, notes) else { continue };
            let t = lf.placement.compose(&origin);
            let name = parts.is_empty().then(|| intern(link));
            parts.push(Part { solid, at: v3(&t.translation), rot: m3(&t.rotation), face, edge, name });
        }
        if !parts.is_empty() {
            bodies.push(Body3 { name: link.clone(), frame: f, parts });
        }
    }
}

/// The unit of each actuated joint's position: `m` for a prismatic joint, else `rad`.
pub fn joint_units(urdf: &UrdfModel) -> Vec<&'static str> {
    let mb = &urdf.multibody;
    (0..mb.joints()).map(|j| if mb.kind(j) == JointKind::Prismatic { "m" } else { "rad" }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::items3d::{Bounds3, Geometry3};
    use crate::scene3d::Scene3;
    use aeroarm_core::multibody::State;
    use std::path::Path;

    fn model(name: &str) -> UrdfModel {
        aeroarm_sim::urdf::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models").join(name)).unwrap()
    }

    fn scene(v: Vehicle3) -> Scene3 {
        let g = Geometry3 { r: 0.3, h: 0.0, c: 0.0, thrust_max: 10.0, flap_max: 1.0, max_fc: 0.0 };
        Scene3::build(g, Bounds3 { lo: [-1.0; 3], hi: [1.0; 3] }, None, None, v)
    }

    /// A deterministic sequence in [-1, 1).
    fn rnd(k: &mut u64) -> f64 {
        *k = k.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*k >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// Every visual's pose in the scene (frames chained on the q_ columns, as view.html poses
    /// them) is the multibody's forward kinematics of the same state (`Multibody::kinematics`,
    /// an independent implementation): the hexacopter (revolute) and the ducted-fan URDF
    /// (prismatic, a massless stage), 50 random states each.
    #[test]
    fn the_links_are_posed_by_the_multibodys_forward_kinematics() {
        for name in ["hexacopter370_flying_arm_3.urdf", "ducted_fan_3d.urdf", "iris_flying_arm_2.urdf"] {
            let urdf = model(name);
            let sc = scene(multirotor(Some(&urdf), &[], &mut Vec::new()));
            let mb = &urdf.multibody;
            assert_eq!(sc.frames.len(), 5 + mb.joints(), "{name}");
            let mut k = 7u64;
            let mut worst: f64 = 0.0;
            for _ in 0..50 {
                let xyz = [rnd(&mut k), rnd(&mut k), 1.0 + rnd(&mut k)];
                let rpy = [rnd(&mut k), 0.5 * rnd(&mut k), 3.0 * rnd(&mut k)];
                let q: Vec<f64> = (0..mb.joints()).map(|_| 2.0 * rnd(&mut k)).collect();
                let ch = |c: &str| -> f64 {
                    match c {
                        "x" => xyz[0],
                        "y" => xyz[1],
                        "z" => xyz[2],
                        "roll" => rpy[0],
                        "pitch" => rpy[1],
                        "yaw" => rpy[2],
                        _ => urdf.joint_names.iter().position(|j| c == format!("q_{j}")).map_or(f64::NAN, |j| q[j]),
                    }
                };
                let poses = sc.poses(&ch);
                let mut s = State {
                    base: Transform::from_xyz_rpy(nalgebra::Vector3::from(xyz), nalgebra::Vector3::from(rpy)),
                    ..State::default()
                };
                for (j, v) in q.iter().enumerate() {
                    s.q[j] = *v;
                }
                let kin = mb.kinematics(&s);
                for v in &urdf.visuals {
                    let Some(b) = sc.bodies.iter().find(|b| b.name == v.link) else { continue };
                    let lf = urdf.frame(&v.link).unwrap();
                    let want = kin.pose[lf.body].compose(&lf.placement.compose(&v.origin));
                    let part = b.parts.iter().find(|p| {
                        let t = lf.placement.compose(&v.origin);
                        norm(sub(p.at, v3(&t.translation))) < 1e-15
                    });
                    let Some(part) = part else { continue };
                    let (o, m) = poses[b.frame];
                    let got = add(o, crate::orbit::mul(&m, part.at));
                    worst = worst.max(norm(sub(got, v3(&want.translation))));
                    let r = crate::orbit::mul_m(&m, &part.rot);
                    for (i, row) in r.iter().enumerate() {
                        for (jj, v) in row.iter().enumerate() {
                            worst = worst.max((v - want.rotation[(i, jj)]).abs());
                        }
                    }
                }
            }
            assert!(worst < 1e-12, "{name}: scene vs multibody kinematics {worst}");
        }
    }

    #[test]
    fn each_primitive_becomes_its_outline_and_the_rotors_their_discs() {
        let urdf = model("hexacopter370_flying_arm_3.urdf");
        let rotors: Vec<RotorGeom> = (0..6)
            .map(|i| {
                let a = std::f64::consts::PI / 3.0 * i as f64 + 0.5;
                RotorGeom {
                    position: [0.185 * a.cos(), 0.185 * a.sin(), 0.05],
                    axis: [0.0, 0.0, 1.0],
                    spin: 1.0,
                    thrust_max: 10.0,
                }
            })
            .collect();
        let v = multirotor(Some(&urdf), &rotors, &mut Vec::new());
        let discs = v.bodies.iter().find(|b| b.name == "rotors").unwrap();
        assert_eq!(discs.parts.len(), 6);
        // the discs' radius: 0.45 of the closest rotors' distance (0.185 m apart on a hexagon)
        assert!(matches!(discs.parts[0].solid, Solid::Disc { radius, .. } if (radius - 0.45 * 0.185).abs() < 1e-12));
        assert_eq!(v.marks.iter().filter(|m| m.name.is_some_and(|n| n.starts_with("thrust_"))).count(), 6);
        let items = |solid: Solid| {
            Body3 {
                name: "b".into(),
                frame: frame::BODY,
                parts: vec![Part {
                    solid,
                    at: [0.0; 3],
                    rot: IDENTITY,
                    face: Style::fill([0; 4]),
                    edge: Style::fill([0; 4]),
                    name: None,
                }],
            }
            .items()
        };
        let bx = items(Solid::Box { size: [0.2, 0.1, 0.04] });
        assert_eq!(bx.len(), 6, "six faces");
        for it in &bx {
            let Shape3::Path { pts, closed: true } = &it.shape else { panic!("a face") };
            assert_eq!(pts.len(), 4);
            assert!(pts.iter().all(|p| (p.p[0].abs() - 0.1).abs() < 1e-15
                || (p.p[1].abs() - 0.05).abs() < 1e-15
                || (p.p[2].abs() - 0.02).abs() < 1e-15));
        }
        let cy = items(Solid::Cylinder { radius: 0.05, length: 0.2, sides: 20, generators: 6 });
        assert_eq!(cy.len(), 2 + 6);
        let sp = items(Solid::Sphere { radius: 0.1 });
        assert_eq!(sp.len(), 3);
        for it in &sp {
            let Shape3::Path { pts, .. } = &it.shape else { panic!() };
            assert!(pts.iter().all(|p| (norm(p.p) - 0.1).abs() < 1e-15), "on the sphere");
        }
    }

    #[test]
    fn a_mesh_is_its_stl_box_else_its_collision_else_a_small_box_and_says_so() {
        let dir = std::env::temp_dir().join(format!("aeroarm-mesh-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut stl = String::from("solid m\nfacet normal 0 0 1\n outer loop\n");
        for v in ["0 0 0", "100 40 0", "20 0 10"] {
            stl.push_str(&format!("  vertex {v}\n"));
        }
        stl.push_str(" endloop\nendfacet\nendsolid m\n");
        std::fs::write(dir.join("m.stl"), stl).unwrap();
        let link = |name: &str, geometry: &str| {
            format!(
                r#"<link name="{name}"><inertial><mass value="0.1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>{geometry}</link>"#
            )
        };
        let text = format!(
            r#"<robot name="r">{}{}{}{}
            <joint name="j1" type="fixed"><parent link="base"/><child link="a"/></joint>
            <joint name="j2" type="fixed"><parent link="base"/><child link="b"/></joint>
            <joint name="j3" type="fixed"><parent link="base"/><child link="c"/></joint></robot>"#,
            link("base", ""),
            link("a", r#"<visual><geometry><mesh filename="m.stl" scale="0.001 0.001 0.001"/></geometry></visual>"#),
            link(
                "b",
                r#"<visual><geometry><mesh filename="package://r/none.dae"/></geometry></visual><collision><geometry><sphere radius="0.04"/></geometry></collision>"#
            ),
            link("c", r#"<visual><geometry><mesh filename="none.stl"/></geometry></visual>"#),
        );
        std::fs::write(dir.join("r.urdf"), text).unwrap();
        let urdf = aeroarm_sim::urdf::load(&dir.join("r.urdf")).unwrap();
        let mut notes = Vec::new();
        let v = multirotor(Some(&urdf), &[], &mut notes);
        let solid = |n: &str| v.bodies.iter().find(|b| b.name == n).unwrap().parts[0].clone();
        let a = solid("a");
        let Solid::Box { size } = a.solid else { panic!("{a:?}") };
        assert!(norm(sub(size, [0.1, 0.04, 0.01])) < 1e-12, "{size:?}");
        assert!(norm(sub(a.at, [0.05, 0.02, 0.005])) < 1e-12, "the box sits where the mesh is: {:?}", a.at);
        assert_eq!(solid("b").solid, Solid::Sphere { radius: 0.04 });
        assert_eq!(solid("c").solid, Solid::Box { size: [0.03; 3] });
        assert_eq!(notes.len(), 2, "{notes:?}");
        assert!(
            notes[0].contains("`b`") && notes[0].contains("none.dae") && notes[0].contains("<collision>"),
            "{}",
            notes[0]
        );
        assert!(notes[1].contains("`c`") && notes[1].contains("3 cm box"), "{}", notes[1]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
