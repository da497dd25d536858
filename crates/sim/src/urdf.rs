//! URDF files to the core's kinematic tree ([`aeroarm_core::multibody`]), with errors that name
//! the element and its line (`scenario-contract-multirotor.md`, "The plant").
//!
//! ## What is read
//! `<robot>`'s `<link>` elements (`<inertial>`: `<origin xyz rpy>`, `<mass value>`, `<inertia
//! ixx ixy ixz iyy iyz izz>`; `<visual>`: `<origin>`, `<geometry>` box, cylinder, sphere or mesh,
//! kept for the viewers; `<collision>` likewise, the viewers' stand-in for a mesh they cannot
//! read) and `<joint>` elements (`type`, `<origin xyz rpy>`, `<parent link>`,
//! `<child link>`, `<axis xyz>` (default `1 0 0`), `<limit effort lower upper>`, `<dynamics
//! damping>`), with the defaults of the URDF specification (wiki.ros.org/urdf/XML). Everything
//! else (`<material>`, `<transmission>`, `<gazebo>`, friction, velocity limits,
//! `<mimic>`, `<calibration>`, `<safety_controller>`) is ignored. Mesh paths are kept as written;
//! [`UrdfModel::mesh_path`] resolves them next to the URDF file and [`stl_bounds`] reads an STL
//! file's bounding box (binary or ASCII), which is all a viewer draws of a mesh. A geometry with a
//! negative size, a non-positive radius or a zero mesh scale is an error naming its line.
//!
//! The **actuated joints** are the non-fixed joints in the order they appear in the file (the
//! contract's input and CSV order); a joint without `<limit>`, or a `continuous` one, has no end
//! stops and no effort bound.
//!
//! ## What is rejected, with the element and line
//! XML errors (line and column), a root other than `<robot>`, a link or joint without a name, a
//! link or joint named twice, an unknown joint type, a `floating` or `planar` joint (the root
//! link is the only floating body), a joint whose parent or child is not a link of the file, a
//! loop (a link with two parent joints, or a closed chain no path from the root reaches), two
//! root links, a moving link (child of a non-fixed joint, or the root) without `<inertial>`, a
//! non-positive mass or an inertia tensor that is not positive
//! definite (not positive semi-definite on a fixed link) or whose principal moments break the
//! triangle inequality, a zero axis, a negative damping or effort, a malformed number,
//! more than [`MAX_JOINTS`] non-fixed joints; and, from [`UrdfModel::frame`], an effector link
//! that does not exist.
//!
//! ## Why not the `urdf-rs` crate
//! `urdf-rs` 0.10 was checked first: it fills a missing `<inertial>` with zeros and a missing
//! `effort` with 0 (so "no inertial" and "mass 0", "no limit" and "effort 0" cannot be told
//! apart), it re-serializes the document (links first) before parsing it, so its errors carry no
//! position, and it pulls in three XML parsers and a regex engine. The subset above is a dozen
//! elements; reading them from `roxmltree` (a well-kept XML parser that keeps every node's
//! position) gives the contract's errors at a few hundred lines. Pinocchio and MuJoCo load the
//! same files in the Python tests, which checks this reader against two independent ones.

use aeroarm_core::multibody::{
    BuildError, Frame, Inertia, JointKind, JointSpec, Multibody, Transform, TreeBuilder, MAX_JOINTS,
};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use std::fmt;
use std::path::Path;

/// A URDF error: the file, the line (1-based, when the problem has one), the element and what is
/// wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfError {
    /// The file (as given to [`load`], or the `source` of [`parse`]).
    pub file: String,
    /// Line of the offending element (1-based).
    pub line: Option<usize>,
    /// The element, e.g. `<joint name="arm_j2">`.
    pub element: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for UrdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        if self.element.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": {}: {}", self.element, self.message)
        }
    }
}

impl std::error::Error for UrdfError {}

/// A visual's shape (`<geometry>`), sizes in metres.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// `<box size>`: full edge lengths.
    Box {
        /// `[x, y, z]` \[m\].
        size: Vector3<f64>,
    },
    /// `<cylinder radius length>`, axis along the visual frame's z.
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Length \[m\].
        length: f64,
    },
    /// `<sphere radius>`.
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
    /// `<mesh filename scale>` (viewers draw its bounding box: [`stl_bounds`]).
    Mesh {
        /// As written in the file.
        filename: String,
        /// `scale` (default `1 1 1`).
        scale: Vector3<f64>,
    },
}

/// One `<visual>` (or `<collision>`) of a link.
#[derive(Clone, Debug, PartialEq)]
pub struct Visual {
    /// The link's name.
    pub link: String,
    /// The visual frame's pose in the link frame.
    pub origin: Transform,
    /// Its shape.
    pub geometry: Geometry,
}

/// A URDF turned into the core's tree, with the names the contract uses.
#[derive(Clone, Debug)]
pub struct UrdfModel {
    /// `<robot name>`.
    pub name: String,
    /// The tree (fixed joints merged).
    pub multibody: Multibody,
    /// The actuated joints' names, in file order (the `q_<joint>` CSV columns).
    pub joint_names: Vec<String>,
    /// Every link's name, in file order.
    pub link_names: Vec<String>,
    /// The root link's name (the floating base).
    pub root: String,
    /// Every `<visual>`, in file order.
    pub visuals: Vec<Visual>,
    /// Every `<collision>`, in file order (what a viewer draws for a mesh it cannot read).
    pub collisions: Vec<Visual>,
    /// The file, for messages.
    pub file: String,
}

impl UrdfModel {
    /// Where link `name` sits on the tree; an error naming the link and listing the file's links
    /// when it does not exist (e.g. a scenario's `effector`).
    pub fn frame(&self, name: &str) -> Result<Frame, UrdfError> {
        match self.link_names.iter().position(|l| l == name) {
            Some(i) => Ok(self.multibody.link_frame(i).expect("link index")),
            None => Err(UrdfError {
                file: self.file.clone(),
                line: None,
                element: String::new(),
                message: format!("link `{name}` does not exist; the links are: {}", self.link_names.join(", ")),
            }),
        }
    }

    /// The file a mesh's `filename` names: `file://` and plain paths (relative ones next to the
    /// URDF file), `package://NAME/REST` looked up as `REST` next to the URDF file and in its
    /// parent directory (the common package layouts); `None` when no such file exists.
    pub fn mesh_path(&self, filename: &str) -> Option<std::path::PathBuf> {
        let dir = Path::new(&self.file).parent().unwrap_or(Path::new(""));
        let candidates: Vec<std::path::PathBuf> = if let Some(rest) = filename.strip_prefix("package://") {
            let rest = rest.split_once('/').map_or(rest, |(_, r)| r);
            vec![dir.join(rest), dir.join("..").join(rest)]
        } else {
            let f = filename.strip_prefix("file://").unwrap_or(filename);
            vec![dir.join(f)]
        };
        candidates.into_iter().find(|p| p.is_file())
    }

    /// The actuated index of joint `name`, if it is one.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joint_names.iter().position(|j| j == name)
    }
}

/// Reads and converts a URDF file.
pub fn load(path: &Path) -> Result<UrdfModel, UrdfError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| UrdfError {
        file: file.clone(),
        line: None,
        element: String::new(),
        message: format!("cannot read the URDF file: {e}"),
    })?;
    parse(&text, &file)
}

struct Ctx<'a> {
    file: &'a str,
    doc: &'a roxmltree::Document<'a>,
}

impl Ctx<'_> {
    fn line(&self, n: roxmltree::Node) -> usize {
        self.doc.text_pos_at(n.range().start).row as usize
    }

    fn err(&self, n: roxmltree::Node, element: String, message: String) -> UrdfError {
        UrdfError { file: self.file.to_string(), line: Some(self.line(n)), element, message }
    }
}

fn describe(n: roxmltree::Node) -> String {
    match n.attribute("name") {
        Some(name) => format!("<{} name=\"{name}\">", n.tag_name().name()),
        None => format!("<{}>", n.tag_name().name()),
    }
}

fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children().find(|c| c.is_element() && c.tag_name().name() == tag)
}

/// `what` of element `owner` (a description for messages) read from attribute `attr` of `n`.
fn numbers<const N: usize>(
    cx: &Ctx,
    owner: &str,
    n: roxmltree::Node,
    attr: &str,
    default: Option<[f64; N]>,
) -> Result<[f64; N], UrdfError> {
    let Some(text) = n.attribute(attr) else {
        return default.ok_or_else(|| {
            cx.err(n, owner.to_string(), format!("<{}> needs the attribute `{attr}`", n.tag_name().name()))
        });
    };
    let bad = || {
        cx.err(
            n,
            owner.to_string(),
            format!("<{} {attr}=\"{text}\">: expected {N} finite number(s)", n.tag_name().name()),
        )
    };
    let mut out = [0.0; N];
    let mut it = text.split_whitespace();
    for o in out.iter_mut() {
        let v: f64 = it.next().ok_or_else(bad)?.parse().map_err(|_| bad())?;
        if !v.is_finite() {
            return Err(bad());
        }
        *o = v;
    }
    if it.next().is_some() {
        return Err(bad());
    }
    Ok(out)
}

fn number(cx: &Ctx, owner: &str, n: roxmltree::Node, attr: &str, default: Option<f64>) -> Result<f64, UrdfError> {
    Ok(numbers::<1>(cx, owner, n, attr, default.map(|d| [d]))?[0])
}

fn origin(cx: &Ctx, owner: &str, parent: roxmltree::Node) -> Result<Transform, UrdfError> {
    match child(parent, "origin") {
        None => Ok(Transform::identity()),
        Some(o) => {
            let xyz = numbers::<3>(cx, owner, o, "xyz", Some([0.0; 3]))?;
            let rpy = numbers::<3>(cx, owner, o, "rpy", Some([0.0; 3]))?;
            Ok(Transform::from_xyz_rpy(Vector3::from(xyz), Vector3::from(rpy)))
        }
    }
}

/// Parses URDF text; `source` names it in errors.
pub fn parse(text: &str, source: &str) -> Result<UrdfModel, UrdfError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let p = e.pos();
        UrdfError {
            file: source.to_string(),
            line: Some(p.row as usize),
            element: String::new(),
            message: format!("not well-formed XML: {e}"),
        }
    })?;
    let cx = Ctx { file: source, doc: &doc };
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(cx.err(robot, describe(robot), "the root element must be <robot>".into()));
    }
    let name = robot.attribute("name").unwrap_or("").to_string();

    // links
    let mut link_names = Vec::new();
    let mut link_nodes = Vec::new();
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    let mut visuals = Vec::new();
    let mut collisions = Vec::new();
    let mut builder = TreeBuilder::new();
    for l in robot.children().filter(|c| c.is_element() && c.tag_name().name() == "link") {
        let d = describe(l);
        let Some(lname) = l.attribute("name") else {
            return Err(cx.err(l, d, "a link needs a `name`".into()));
        };
        if let Some(&first) = link_index.get(lname) {
            return Err(cx.err(
                l,
                d,
                format!("link `{lname}` is defined twice (first at line {})", cx.line(link_nodes[first])),
            ));
        }
        let inertia = match child(l, "inertial") {
            None => None,
            Some(i) => {
                let o = origin(&cx, &d, i)?;
                let m = child(i, "mass").ok_or_else(|| cx.err(i, d.clone(), "<inertial> needs a <mass>".into()))?;
                let mass = number(&cx, &d, m, "value", None)?;
                let t =
                    child(i, "inertia").ok_or_else(|| cx.err(i, d.clone(), "<inertial> needs an <inertia>".into()))?;
                let mut v = [0.0; 6];
                for (k, a) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].iter().enumerate() {
                    v[k] = number(&cx, &d, t, a, None)?;
                }
                let tensor = Matrix3::new(v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5]);
                Some(Inertia::from_urdf(mass, &o, &tensor))
            }
        };
        for v in l.children().filter(|c| c.is_element()) {
            let list = match v.tag_name().name() {
                "visual" => &mut visuals,
                "collision" => &mut collisions,
                _ => continue,
            };
            if let Some(geometry) = geometry(&cx, &d, v)? {
                list.push(Visual { link: lname.to_string(), origin: origin(&cx, &d, v)?, geometry });
            }
        }
        let idx = builder.add_link(inertia).map_err(|e| cx.err(l, d.clone(), e.to_string()))?;
        link_index.insert(lname, idx);
        link_names.push(lname.to_string());
        link_nodes.push(l);
    }

    // joints
    let mut joint_nodes = Vec::new();
    let mut joint_by_name: HashMap<&str, usize> = HashMap::new();
    let mut joint_names = Vec::new();
    for j in robot.children().filter(|c| c.is_element() && c.tag_name().name() == "joint") {
        let d = describe(j);
        let Some(jname) = j.attribute("name") else {
            return Err(cx.err(j, d, "a joint needs a `name`".into()));
        };
        if let Some(&first) = joint_by_name.get(jname) {
            return Err(cx.err(
                j,
                d,
                format!("joint `{jname}` is defined twice (first at line {})", cx.line(joint_nodes[first])),
            ));
        }
        let ty = j.attribute("type").unwrap_or("");
        let kind = match ty {
            "revolute" => JointKind::Revolute,
            "continuous" => JointKind::Continuous,
            "prismatic" => JointKind::Prismatic,
            "fixed" => JointKind::Fixed,
            "floating" | "planar" => {
                return Err(cx.err(
                    j,
                    d,
                    format!(
                        "a `{ty}` joint inside the tree is not supported: the root link is the only floating \
                         body (allowed: revolute, continuous, prismatic, fixed)"
                    ),
                ))
            }
            _ => {
                return Err(cx.err(
                    j,
                    d,
                    format!("unknown joint type `{ty}` (allowed: revolute, continuous, prismatic, fixed)"),
                ))
            }
        };
        let link_of = |tag: &str| -> Result<usize, UrdfError> {
            let n =
                child(j, tag).ok_or_else(|| cx.err(j, d.clone(), format!("a joint needs a <{tag} link=\"...\">")))?;
            let l = n
                .attribute("link")
                .ok_or_else(|| cx.err(n, d.clone(), format!("<{tag}> needs the attribute `link`")))?;
            link_index
                .get(l)
                .copied()
                .ok_or_else(|| cx.err(n, d.clone(), format!("<{tag} link=\"{l}\">: no link of that name in the file")))
        };
        let parent = link_of("parent")?;
        let childl = link_of("child")?;
        let mut spec = JointSpec::new(kind, origin(&cx, &d, j)?, Vector3::x());
        if let Some(a) = child(j, "axis") {
            spec.axis = Vector3::from(numbers::<3>(&cx, &d, a, "xyz", Some([1.0, 0.0, 0.0]))?);
        }
        if let Some(dy) = child(j, "dynamics") {
            spec.damping = number(&cx, &d, dy, "damping", Some(0.0))?;
        }
        if let Some(lim) = child(j, "limit") {
            if kind != JointKind::Fixed {
                spec.effort = number(&cx, &d, lim, "effort", Some(f64::INFINITY))?;
                if spec.effort < 0.0 {
                    return Err(cx.err(lim, d, format!("<limit effort=\"{}\">: must be >= 0", spec.effort)));
                }
            }
            if kind == JointKind::Revolute || kind == JointKind::Prismatic {
                spec.lower = number(&cx, &d, lim, "lower", Some(0.0))?;
                spec.upper = number(&cx, &d, lim, "upper", Some(0.0))?;
                if spec.lower > spec.upper {
                    return Err(cx.err(
                        lim,
                        d,
                        format!("<limit lower=\"{}\" upper=\"{}\">: lower > upper", spec.lower, spec.upper),
                    ));
                }
            }
        }
        let idx = builder.add_joint(parent, childl, spec).map_err(|e| cx.err(j, d.clone(), e.to_string()))?;
        joint_by_name.insert(jname, idx);
        joint_nodes.push(j);
        if kind != JointKind::Fixed {
            joint_names.push(jname.to_string());
        }
    }

    let multibody = builder.build().map_err(|e| {
        let jn = |k: usize| (joint_nodes[k], describe(joint_nodes[k]));
        let ln = |k: usize| (link_nodes[k], describe(link_nodes[k]));
        let (node, element, message) = match e {
            BuildError::TooManyLinks => (robot, describe(robot), e.to_string()),
            BuildError::TooManyJoints { joint } => {
                let (n, d) = jn(joint);
                (n, d, format!("more than {MAX_JOINTS} non-fixed joints (the most a tree may have)"))
            }
            BuildError::NoSuchLink { joint } => {
                let (n, d) = jn(joint);
                (n, d, "names a link that does not exist".into())
            }
            BuildError::SecondParent { joint, link } => {
                let (n, d) = jn(joint);
                let other = joint_nodes
                    .iter()
                    .take(joint)
                    .find(|k| child(**k, "child").and_then(|c| c.attribute("link")) == Some(link_names[link].as_str()))
                    .map(|k| format!(" ({} at line {})", describe(*k), cx.line(*k)))
                    .unwrap_or_default();
                (
                    n,
                    d,
                    format!("link `{}` already has a parent joint{other}: a loop (a URDF is a tree)", link_names[link]),
                )
            }
            BuildError::SelfLoop { joint } => {
                let (n, d) = jn(joint);
                (n, d, "parent and child are the same link: a loop".into())
            }
            BuildError::NoRoot => {
                (robot, describe(robot), "every link is some joint's child: a loop, no root link".into())
            }
            BuildError::TwoRoots { first, second } => {
                let (n, d) = ln(second);
                (
                    n,
                    d,
                    format!(
                        "links `{}` and `{}` both have no parent joint: the file holds two trees",
                        link_names[first], link_names[second]
                    ),
                )
            }
            BuildError::Unreachable { link } => {
                let (n, d) = ln(link);
                (n, d, "not reachable from the root link: it sits on a closed chain of joints (a loop)".into())
            }
            BuildError::MissingInertia { link } => {
                let (n, d) = ln(link);
                (n, d, "a moving link (the root, or the child of a non-fixed joint) needs an <inertial>".into())
            }
            BuildError::BadInertia { link } => {
                let (n, d) = ln(link);
                let n = child(n, "inertial").unwrap_or(n);
                (
                    n,
                    d,
                    "non-positive inertia: the mass must be > 0 and the tensor (ixx ixy ixz iyy iyz izz) positive \
                     definite with principal moments I1 + I2 >= I3 (or, on a moving link that carries other links, \
                     both exactly 0: a massless stage; on a fixed link: mass >= 0, tensor positive semi-definite)"
                        .into(),
                )
            }
            BuildError::BadAxis { joint } => {
                let (n, d) = jn(joint);
                (child(n, "axis").unwrap_or(n), d, "<axis xyz>: must be a non-zero vector".into())
            }
            BuildError::SingularMassMatrix => (
                robot,
                describe(robot),
                "the mass matrix is singular at q = 0: massless links whose joints move alike".into(),
            ),
            BuildError::BadDamping { joint } => {
                let (n, d) = jn(joint);
                (child(n, "dynamics").unwrap_or(n), d, "<dynamics damping>: must be >= 0".into())
            }
        };
        cx.err(node, element, message)
    })?;
    let root = link_names[multibody.root_link()].clone();
    Ok(UrdfModel { name, multibody, joint_names, link_names, root, visuals, collisions, file: source.to_string() })
}

fn geometry(cx: &Ctx, owner: &str, visual: roxmltree::Node) -> Result<Option<Geometry>, UrdfError> {
    let Some(g) = child(visual, "geometry") else { return Ok(None) };
    let Some(s) = g.children().find(|c| c.is_element()) else { return Ok(None) };
    let bad = |what: &str| {
        let attrs: Vec<String> = s.attributes().map(|a| format!(" {}=\"{}\"", a.name(), a.value())).collect();
        Err(cx.err(s, owner.to_string(), format!("<{}{}>: {what}", s.tag_name().name(), attrs.concat())))
    };
    Ok(Some(match s.tag_name().name() {
        "box" => {
            let size = numbers::<3>(cx, owner, s, "size", None)?;
            if size.iter().any(|v| *v < 0.0) {
                return bad("the sizes must be >= 0 m");
            }
            Geometry::Box { size: Vector3::from(size) }
        }
        "cylinder" => {
            let (radius, length) = (number(cx, owner, s, "radius", None)?, number(cx, owner, s, "length", None)?);
            if radius <= 0.0 || length < 0.0 {
                return bad("the radius must be > 0 m and the length >= 0 m");
            }
            Geometry::Cylinder { radius, length }
        }
        "sphere" => {
            let radius = number(cx, owner, s, "radius", None)?;
            if radius <= 0.0 {
                return bad("the radius must be > 0 m");
            }
            Geometry::Sphere { radius }
        }
        "mesh" => {
            let Some(filename) = s.attribute("filename").filter(|f| !f.is_empty()) else {
                return bad("needs the attribute `filename`");
            };
            let scale = numbers::<3>(cx, owner, s, "scale", Some([1.0; 3]))?;
            if scale.contains(&0.0) {
                return bad("the scale must be non-zero");
            }
            Geometry::Mesh { filename: filename.to_string(), scale: Vector3::from(scale) }
        }
        other => {
            return Err(cx.err(
                s,
                owner.to_string(),
                format!("unknown geometry <{other}> (allowed: box, cylinder, sphere, mesh)"),
            ))
        }
    }))
}

/// The bounding box `(lo, hi)` \[file units\] of the STL file at `path`, binary or ASCII (a file
/// whose size is `84 + 50 n` for the count `n` in its header is binary, whatever its first
/// bytes; otherwise the `vertex x y z` lines of the ASCII form). The error says what is wrong.
pub fn stl_bounds(path: &Path) -> Result<([f64; 3], [f64; 3]), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut add = |p: [f64; 3]| {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    };
    let count = (bytes.len() >= 84).then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize);
    if let Some(n) = count.filter(|n| n.checked_mul(50).and_then(|b| b.checked_add(84)) == Some(bytes.len())) {
        for t in 0..n {
            for v in 0..3 {
                let o = 84 + 50 * t + 12 + 12 * v;
                let f =
                    |k: usize| f32::from_le_bytes(bytes[o + 4 * k..o + 4 * k + 4].try_into().expect("4 bytes")) as f64;
                add([f(0), f(1), f(2)]);
            }
        }
    } else {
        let text = std::str::from_utf8(&bytes)
            .map_err(|_| format!("{}: neither a binary STL (size 84 + 50 n) nor ASCII text", path.display()))?;
        for (k, line) in text.lines().enumerate() {
            let mut w = line.split_whitespace();
            if w.next() != Some("vertex") {
                continue;
            }
            let v: Vec<f64> = w.filter_map(|x| x.parse().ok()).collect();
            if v.len() != 3 || !v.iter().all(|x| x.is_finite()) {
                return Err(format!("{}:{}: `vertex` needs three finite numbers", path.display(), k + 1));
            }
            add([v[0], v[1], v[2]]);
        }
    }
    if !lo[0].is_finite() || !(0..3).all(|k| lo[k].is_finite() && hi[k].is_finite()) {
        return Err(format!("{}: no finite vertex (an empty or unreadable STL file)", path.display()));
    }
    Ok((lo, hi))
}
