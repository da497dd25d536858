//! URDF reading (`aeroarm_sim::urdf`): the shipped models as published, and each bad URDF the
//! contract names gives an error naming the element and its line.

use aeroarm_core::multibody::{JointKind, State};
use aeroarm_sim::urdf::{load, parse, UrdfError};
use std::path::Path;

fn model(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models").join(name)
}

#[test]
fn hexacopter_as_published() {
    let m = load(&model("hexacopter370_flying_arm_3.urdf")).expect("shipped model loads");
    assert_eq!(m.root, "hexacopter370__base_link");
    assert_eq!(
        m.joint_names,
        ["flying_arm_3__j_base_link_link_1", "flying_arm_3__j_link_1_link_2", "flying_arm_3__j_link_2_link_3"]
    );
    let mb = &m.multibody;
    assert_eq!(mb.joints(), 3);
    for j in 0..3 {
        assert_eq!(mb.kind(j), JointKind::Revolute);
        assert_eq!(mb.damping()[j], 0.1);
    }
    assert_eq!([mb.effort()[0], mb.effort()[1], mb.effort()[2]], [1.0, 1.0, 0.3]);
    // base 1.9828 + 6 rotors 0.005 + arm base 0.27973 (merged into the base body)
    let base = mb.body_inertia(0).mass;
    assert!((base - (1.9828 + 6.0 * 0.005 + 0.27973)).abs() < 1e-12, "{base}");
    let total = mb.total_mass();
    assert!((total - (base + 0.12284 + 0.11474 + 0.030904)).abs() < 1e-12, "{total}");
    // link lengths: at q = 0 the gripper is 0.132 + 0.075 + 0.05 from joint 1 along link_1's x
    let s = State::default();
    let kin = mb.kinematics(&s);
    let g = m.frame("flying_arm_3__gripper").unwrap();
    let j1 = m.frame("flying_arm_3__link_1").unwrap();
    let p1 = mb.point_position(&kin, &j1, &nalgebra::Vector3::zeros());
    let pg = mb.point_position(&kin, &g, &nalgebra::Vector3::zeros());
    assert!((p1 - nalgebra::Vector3::new(0.0, 0.0, -0.10)).norm() < 1e-12);
    // link_1's frame: rpy (1.5708, 1.5708, 0): its x axis points (almost exactly) down
    let d = pg - p1;
    assert!((d.norm() - (0.257f64.powi(2) + 0.01f64.powi(2)).sqrt()).abs() < 1e-9, "{d}");
    assert!(d.z < -0.25, "the arm hangs below the base at q = 0: {d}");
    assert!(m.visuals.len() >= 11);
}

#[test]
fn quadrotor_as_composed() {
    let m = load(&model("iris_flying_arm_2.urdf")).expect("shipped model loads");
    assert_eq!(m.joint_names.len(), 2);
    assert!((m.multibody.total_mass() - (1.5 + 0.02 + 0.27973 + 0.12284 + 0.11474)).abs() < 1e-12);
    m.frame("flying_arm_2__gripper").unwrap();
}

const GOOD: &str = r#"<robot name="t">
  <link name="base">
    <inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <link name="a">
    <inertial><mass value="0.1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="a"/><axis xyz="0 1 0"/>
    <limit effort="1" lower="-1" upper="1" velocity="1"/>
  </joint>
</robot>
"#;

fn err(text: &str) -> UrdfError {
    parse(text, "test.urdf").expect_err("must be rejected")
}

fn check(e: &UrdfError, line: usize, element: &str, words: &[&str]) {
    let s = e.to_string();
    assert_eq!(e.line, Some(line), "{s}");
    assert!(s.starts_with(&format!("test.urdf:{line}: ")), "{s}");
    assert!(e.element.contains(element), "{s}");
    for w in words {
        assert!(s.contains(w), "`{w}` missing in: {s}");
    }
}

#[test]
fn the_good_one_loads() {
    let m = parse(GOOD, "test.urdf").unwrap();
    assert_eq!(m.joint_names, ["j1"]);
    assert_eq!(m.multibody.lower()[0], -1.0);
}

#[test]
fn missing_inertial_on_a_moving_link() {
    let t = GOOD.replace(
        r#"<inertial><mass value="0.1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#,
        "",
    );
    check(&err(&t), 5, r#"<link name="a">"#, &["needs an <inertial>"]);
}

#[test]
fn a_loop() {
    let t = GOOD.replace(
        "</robot>",
        r#"  <joint name="j2" type="fixed"><parent link="a"/><child link="base"/></joint>
</robot>"#,
    );
    // base gets a parent: no root left
    let e = err(&t);
    assert!(e.to_string().contains("loop"), "{e}");
    // a link with two parents
    let t = GOOD.replace(
        "</robot>",
        r#"  <link name="b"><inertial><mass value="0.1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="base"/><child link="b"/></joint>
  <joint name="j3" type="revolute"><parent link="a"/><child link="b"/></joint>
</robot>"#,
    );
    check(
        &err(&t),
        14,
        r#"<joint name="j3">"#,
        &["link `b` already has a parent joint", "<joint name=\"j2\"> at line 13", "loop"],
    );
}

#[test]
fn unknown_joint_type() {
    let t = GOOD.replace(r#"type="revolute""#, r#"type="ball""#);
    check(
        &err(&t),
        8,
        r#"<joint name="j1">"#,
        &["unknown joint type `ball`", "allowed: revolute, continuous, prismatic, fixed"],
    );
}

#[test]
fn floating_or_planar_inside_the_tree() {
    for ty in ["floating", "planar"] {
        let t = GOOD.replace(r#"type="revolute""#, &format!(r#"type="{ty}""#));
        check(&err(&t), 8, r#"<joint name="j1">"#, &[&format!("a `{ty}` joint inside the tree"), "only floating"]);
    }
}

#[test]
fn non_positive_inertia() {
    let t = GOOD.replace(r#"<mass value="0.1"/>"#, r#"<mass value="0"/>"#);
    check(&err(&t), 6, r#"<link name="a">"#, &["non-positive inertia", "mass must be > 0"]);
    let t = GOOD.replace(r#"ixx="0.01" ixy="0" ixz="0" iyy="0.01""#, r#"ixx="0.01" ixy="0.02" ixz="0" iyy="0.01""#);
    check(&err(&t), 6, r#"<link name="a">"#, &["positive definite"]);
    // positive definite, but no body has these moments (0.01 + 0.01 < 0.03)
    let t = GOOD.replace(r#"iyy="0.01" iyz="0" izz="0.01""#, r#"iyy="0.01" iyz="0" izz="0.03""#);
    check(&err(&t), 6, r#"<link name="a">"#, &["I1 + I2 >= I3"]);
    let t = GOOD.replace(r#"<mass value="1"/>"#, r#"<mass value="-1"/>"#);
    check(&err(&t), 3, r#"<link name="base">"#, &["non-positive inertia"]);
}

#[test]
fn a_joint_named_twice() {
    let t = GOOD.replace(
        "</robot>",
        r#"  <link name="b"><inertial><mass value="0.1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/></joint>
</robot>"#,
    );
    check(&err(&t), 13, r#"<joint name="j1">"#, &["joint `j1` is defined twice (first at line 8)"]);
}

#[test]
fn a_link_named_twice_and_a_missing_link() {
    let t = GOOD.replace("</robot>", "  <link name=\"a\"/>\n</robot>");
    check(&err(&t), 12, r#"<link name="a">"#, &["link `a` is defined twice (first at line 5)"]);
    let t = GOOD.replace(r#"<child link="a"/>"#, r#"<child link="nope"/>"#);
    check(&err(&t), 9, r#"<joint name="j1">"#, &["<child link=\"nope\">: no link of that name"]);
}

#[test]
fn an_effector_link_that_does_not_exist() {
    let m = parse(GOOD, "test.urdf").unwrap();
    let e = m.frame("gripper").unwrap_err();
    let s = e.to_string();
    assert!(s.contains("link `gripper` does not exist; the links are: base, a"), "{s}");
}

#[test]
fn malformed_numbers_and_xml() {
    let t = GOOD.replace(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 1"/>"#);
    check(&err(&t), 9, r#"<joint name="j1">"#, &["<axis xyz=\"0 1\">: expected 3 finite number(s)"]);
    let t = GOOD.replace(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#);
    check(&err(&t), 9, r#"<joint name="j1">"#, &["non-zero"]);
    let t = GOOD.replace("</robot>", "<oops></robot>");
    let e = err(&t);
    assert!(e.to_string().contains("not well-formed XML"), "{e}");
    assert_eq!(e.line, Some(12));
    let t = GOOD.replace(r#"<mass value="0.1"/>"#, r#"<mass value="heavy"/>"#);
    check(&err(&t), 6, r#"<link name="a">"#, &["<mass value=\"heavy\">"]);
}

#[test]
fn two_roots() {
    let t = GOOD.replace("</robot>", "  <link name=\"c\"/>\n</robot>");
    check(&err(&t), 12, r#"<link name="c">"#, &["two trees"]);
}

#[test]
fn file_order_is_the_actuated_order_even_when_children_come_first() {
    // j_tip (child of a) is listed before j1 (which creates a): the actuated order stays the
    // file's, and the tree still processes parents first
    let t = GOOD.replace(
        "  <joint name=\"j1\"",
        r#"  <link name="tip"><inertial><mass value="0.05"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="j_tip" type="prismatic"><origin xyz="0.1 0 0"/><parent link="a"/><child link="tip"/><axis xyz="1 0 0"/></joint>
  <joint name="j1""#,
    );
    let m = parse(&t, "test.urdf").unwrap();
    assert_eq!(m.joint_names, ["j_tip", "j1"]);
    assert_eq!(m.multibody.kind(0), JointKind::Prismatic);
    assert_eq!(m.multibody.parent(0), 2, "j_tip's body hangs on j1's body");
    assert_eq!(m.multibody.parent(1), 0);
}

/// `GOOD` with link `a`'s `<inertial>` followed by `extra` (on line 7).
fn with_geometry(extra: &str) -> String {
    GOOD.replacen(
        r#"iyy="0.01" iyz="0" izz="0.01"/></inertial>"#,
        &format!("iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial>\n{extra}"),
        1,
    )
}

#[test]
fn visual_and_collision_geometry_each_primitive_and_a_mesh() {
    use aeroarm_sim::urdf::Geometry;
    let t = with_geometry(
        r#"<visual><origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/><geometry><box size="0.2 0.03 0.01"/></geometry></visual>
<visual><geometry><cylinder radius="0.02" length="0.1"/></geometry></visual>
<visual><geometry><sphere radius="0.015"/></geometry></visual>
<visual><geometry><mesh filename="package://robot/meshes/link.stl" scale="0.001 0.001 0.001"/></geometry></visual>
<collision><geometry><box size="0.2 0.04 0.02"/></geometry></collision>"#,
    );
    let m = parse(&t, "test.urdf").unwrap();
    assert_eq!(m.visuals.len(), 4);
    assert!(m.visuals.iter().all(|v| v.link == "a"));
    assert_eq!(m.visuals[0].geometry, Geometry::Box { size: nalgebra::Vector3::new(0.2, 0.03, 0.01) });
    assert_eq!(m.visuals[0].origin.translation, nalgebra::Vector3::new(0.1, 0.0, 0.0));
    // rpy (0, pi/2, 0): the visual's x axis is the link's -z
    assert!((m.visuals[0].origin.rotation * nalgebra::Vector3::x() + nalgebra::Vector3::z()).norm() < 1e-12);
    assert_eq!(m.visuals[1].geometry, Geometry::Cylinder { radius: 0.02, length: 0.1 });
    assert_eq!(m.visuals[2].geometry, Geometry::Sphere { radius: 0.015 });
    assert_eq!(
        m.visuals[3].geometry,
        Geometry::Mesh { filename: "package://robot/meshes/link.stl".into(), scale: nalgebra::Vector3::repeat(0.001) }
    );
    assert_eq!(m.collisions.len(), 1);
    assert_eq!(m.collisions[0].geometry, Geometry::Box { size: nalgebra::Vector3::new(0.2, 0.04, 0.02) });
    // the mesh is not next to "test.urdf": unresolved
    assert_eq!(m.mesh_path("package://robot/meshes/link.stl"), None);
}

#[test]
fn bad_geometry_values_name_line_and_element() {
    for (g, words) in [
        (r#"<box size="0.1 -0.2 0.1"/>"#, &["<box size=\"0.1 -0.2 0.1\">", ">= 0"][..]),
        (r#"<box size="0.1 0.2"/>"#, &["expected 3 finite number(s)"][..]),
        (r#"<cylinder radius="0" length="0.1"/>"#, &["<cylinder", "radius must be > 0"][..]),
        (r#"<cylinder radius="0.1"/>"#, &["needs the attribute `length`"][..]),
        (r#"<sphere radius="-1"/>"#, &["<sphere radius=\"-1\">", "> 0"][..]),
        (r#"<sphere radius="nan"/>"#, &["finite"][..]),
        (r#"<mesh/>"#, &["<mesh>", "`filename`"][..]),
        (r#"<mesh filename="m.stl" scale="1 0 1"/>"#, &["scale must be non-zero"][..]),
        (r#"<capsule radius="1" length="1"/>"#, &["unknown geometry <capsule>"][..]),
    ] {
        for tag in ["visual", "collision"] {
            let t = with_geometry(&format!("<{tag}><geometry>{g}</geometry></{tag}>"));
            check(&err(&t), 7, r#"<link name="a">"#, words);
        }
    }
}

#[test]
fn stl_bounds_binary_and_ascii_and_a_mesh_next_to_the_urdf() {
    use aeroarm_sim::urdf::stl_bounds;
    let dir = TempDir(std::env::temp_dir().join(format!("aeroarm-urdf-stl-{}", std::process::id())));
    std::fs::create_dir_all(dir.path()).unwrap();
    let tris: [[[f32; 3]; 3]; 2] =
        [[[0.0, -1.0, 0.5], [2.0, 0.0, 0.5], [0.0, 3.0, -0.25]], [[-1.5, 0.0, 0.0], [0.0, 0.0, 1.0], [0.1, 0.2, 0.3]]];
    // binary: 80-byte header starting with "solid" (as some exporters write), count, 50 bytes each
    let mut bin = b"solid but binary".to_vec();
    bin.resize(80, b' ');
    bin.extend(2u32.to_le_bytes());
    for t in &tris {
        bin.extend([0u8; 12]);
        for v in t {
            for x in v {
                bin.extend(x.to_le_bytes());
            }
        }
        bin.extend([0u8; 2]);
    }
    std::fs::write(dir.path().join("b.stl"), &bin).unwrap();
    let want = ([-1.5, -1.0, -0.25], [2.0, 3.0, 1.0]);
    assert_eq!(stl_bounds(&dir.path().join("b.stl")).unwrap(), want);
    let mut ascii = String::from("solid t\n");
    for t in &tris {
        ascii.push_str("facet normal 0 0 1\n outer loop\n");
        for v in t {
            ascii.push_str(&format!("  vertex {} {} {}\n", v[0], v[1], v[2]));
        }
        ascii.push_str(" endloop\nendfacet\n");
    }
    ascii.push_str("endsolid t\n");
    std::fs::write(dir.path().join("a.stl"), &ascii).unwrap();
    assert_eq!(stl_bounds(&dir.path().join("a.stl")).unwrap(), want);
    std::fs::write(dir.path().join("bad.stl"), "solid t\n vertex 1 2\n").unwrap();
    let e = stl_bounds(&dir.path().join("bad.stl")).unwrap_err();
    assert!(e.contains("bad.stl:2") && e.contains("three finite numbers"), "{e}");
    let e = stl_bounds(&dir.path().join("empty.stl")).unwrap_err();
    assert!(e.contains("empty.stl"), "{e}");
    // a URDF beside a meshes/ directory finds its package:// and relative meshes
    std::fs::create_dir(dir.path().join("meshes")).unwrap();
    std::fs::copy(dir.path().join("b.stl"), dir.path().join("meshes/b.stl")).unwrap();
    let urdf = dir.path().join("r.urdf");
    std::fs::write(
        &urdf,
        with_geometry(r#"<visual><geometry><mesh filename="package://r/meshes/b.stl"/></geometry></visual>"#),
    )
    .unwrap();
    let m = load(&urdf).unwrap();
    assert_eq!(m.mesh_path("package://r/meshes/b.stl").unwrap(), dir.path().join("meshes/b.stl"));
    assert_eq!(m.mesh_path("meshes/b.stl").unwrap(), dir.path().join("meshes/b.stl"));
    assert_eq!(m.mesh_path("meshes/none.stl"), None);
}

/// A directory removed when dropped.
struct TempDir(std::path::PathBuf);
impl TempDir {
    fn path(&self) -> &Path {
        &self.0
    }
}
impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
