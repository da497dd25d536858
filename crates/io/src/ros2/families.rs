//! [`Ros2Family`] of the families: the planar rows embedded in 3-D (`aeroarm_core::family`:
//! planar `(x, y)` is `(x, 0, z)`, `theta = -pitch`, the wall `x = x_bar` is the plane through
//! `[x_bar, 0, 0]` with normal `[-1, 0, 0]`, its friction along z) and the 3-D rows as they are,
//! both chains of prismatic joints ([`ChainFamily`]); the multirotor's rows with the tree of its
//! URDF ([`MultirotorLayout`]).

use super::{Base, Chain, ChainFamily, Joint, JointKind, Pose, Ros2Family, WallContact, BASE, EFFECTOR};
use crate::columns::Table;
use crate::columns::{Col, Column, COLUMNS};
use crate::columns3::{Col3, COLUMNS3};
use crate::columns_multirotor::ColMr;
use aeroarm_core::multirotor::{idx, MAX_ROTORS};
use aeroarm_sim::multirotor::{RowMr, ScenarioMr};
use aeroarm_sim::runner::Row;
use aeroarm_sim::spatial::Row3;

/// The [`Ros2Family`] methods of a [`ChainFamily`]: its layout is its [`Chain`].
macro_rules! chain_layout {
    ($row:ty) => {
        type Layout = Chain<$row>;
        fn joint_names(layout: &Chain<$row>) -> Vec<String> {
            layout.joint_names()
        }
        fn joint_values(layout: &Chain<$row>, row: &$row, j: usize) -> [f64; 3] {
            layout.joint_values(row, j)
        }
        fn arm_transforms<'a>(layout: &'a Chain<$row>, row: &$row, tf: &mut Vec<(&'a str, &'a str, Pose)>) {
            layout.arm_transforms(row, tf)
        }
        fn reference(layout: &Chain<$row>) -> &Table<$row> {
            layout.reference()
        }
        fn input(layout: &Chain<$row>) -> &Table<$row> {
            layout.input()
        }
    };
}

const fn col(c: Col) -> Column<Row> {
    COLUMNS[c as usize]
}

const fn col3(c: Col3) -> Column<Row3> {
    COLUMNS3[c as usize]
}

/// Body axes: d_m along z_b (planar body y), d_l along y_b, d_e along x_b.
const X: [f64; 3] = [1.0, 0.0, 0.0];
const Y: [f64; 3] = [0.0, 1.0, 0.0];
const Z: [f64; 3] = [0.0, 0.0, 1.0];

impl ChainFamily for Row {
    const JOINTS: &'static [Joint<Row>] = &[
        Joint {
            kind: JointKind::Prismatic,
            axis: Z,
            position: col(Col::Dm),
            velocity: col(Col::DmDot),
            effort: col(Col::Fm),
        },
        Joint {
            kind: JointKind::Prismatic,
            axis: X,
            position: col(Col::De),
            velocity: col(Col::DeDot),
            effort: col(Col::Fe),
        },
    ];
    const REFERENCE: &'static [Column<Row>] =
        &[col(Col::XRef), col(Col::YRef), col(Col::DmRef), col(Col::DeRef), col(Col::FcRef)];
    const INPUT: &'static [Column<Row>] = &[col(Col::Thrust), col(Col::Flap), col(Col::Fm), col(Col::Fe)];
}

impl Ros2Family for Row {
    chain_layout!(Row);

    fn time(row: &Row) -> f64 {
        Col::Time.get(row)
    }

    /// Pitch = -theta about y: `q = [0, sin(-theta/2), 0, cos(-theta/2)]`.
    fn base(row: &Row) -> Base {
        let (s, c) = (-0.5 * Col::Theta.get(row)).sin_cos();
        Base {
            pose: Pose { position: [Col::X.get(row), 0.0, Col::Y.get(row)], orientation: [0.0, s, 0.0, c] },
            velocity: [Col::XDot.get(row), 0.0, Col::YDot.get(row)],
            rates: [0.0, -Col::ThetaDot.get(row), 0.0],
        }
    }

    fn contact(row: &Row) -> WallContact {
        let wall_x = Col::WallX.get(row);
        let normal = if wall_x.is_nan() { [f64::NAN; 3] } else { [-1.0, 0.0, 0.0] };
        WallContact {
            point: [wall_x, 0.0, 0.0],
            normal,
            normal_force: Col::Fc.get(row),
            friction: [0.0, 0.0, Col::Friction.get(row)],
        }
    }
}

impl ChainFamily for Row3 {
    const JOINTS: &'static [Joint<Row3>] = &[
        Joint {
            kind: JointKind::Prismatic,
            axis: Z,
            position: col3(Col3::Dm),
            velocity: col3(Col3::DmDot),
            effort: col3(Col3::Fm),
        },
        Joint {
            kind: JointKind::Prismatic,
            axis: Y,
            position: col3(Col3::Dl),
            velocity: col3(Col3::DlDot),
            effort: col3(Col3::Fl),
        },
        Joint {
            kind: JointKind::Prismatic,
            axis: X,
            position: col3(Col3::De),
            velocity: col3(Col3::DeDot),
            effort: col3(Col3::Fe),
        },
    ];
    const REFERENCE: &'static [Column<Row3>] = &[
        col3(Col3::XRef),
        col3(Col3::YRef),
        col3(Col3::ZRef),
        col3(Col3::YawRef),
        col3(Col3::DmRef),
        col3(Col3::DlRef),
        col3(Col3::DeRef),
        col3(Col3::FcRef),
    ];
    const INPUT: &'static [Column<Row3>] = &[
        col3(Col3::Thrust),
        col3(Col3::FlapX),
        col3(Col3::FlapY),
        col3(Col3::TauZ),
        col3(Col3::Fm),
        col3(Col3::Fl),
        col3(Col3::Fe),
    ];
}

impl Ros2Family for Row3 {
    chain_layout!(Row3);

    fn time(row: &Row3) -> f64 {
        Col3::Time.get(row)
    }

    fn base(row: &Row3) -> Base {
        let g = |c: Col3| c.get(row);
        Base {
            pose: Pose {
                position: [g(Col3::X), g(Col3::Y), g(Col3::Z)],
                orientation: [g(Col3::Qx), g(Col3::Qy), g(Col3::Qz), g(Col3::Qw)],
            },
            velocity: [g(Col3::XDot), g(Col3::YDot), g(Col3::ZDot)],
            rates: [g(Col3::OmegaX), g(Col3::OmegaY), g(Col3::OmegaZ)],
        }
    }

    fn contact(row: &Row3) -> WallContact {
        let g = |c: Col3| c.get(row);
        WallContact {
            point: [g(Col3::WallPointX), g(Col3::WallPointY), g(Col3::WallPointZ)],
            normal: [g(Col3::WallNormalX), g(Col3::WallNormalY), g(Col3::WallNormalZ)],
            normal_force: g(Col3::Fc),
            friction: [g(Col3::FrictionX), g(Col3::FrictionY), g(Col3::FrictionZ)],
        }
    }
}

/// The layout of a multirotor run's messages: its tree (for the links' poses), the URDF's joint
/// and link names, the effector point, and the named references and inputs of its table.
///
/// `/joint_states` has the URDF's actuated joints; `/tf` has `world -> base_link` (the root
/// link's frame), `base_link -> <link>` for every other link of the URDF (its pose in the base
/// from the multibody kinematics, fixed links included) and `<effector link> -> effector` (the
/// `effector_offset`).
pub struct MultirotorLayout {
    body: aeroarm_core::multibody::Multibody,
    joints: Vec<String>,
    links: Vec<(String, aeroarm_core::multibody::Frame)>,
    effector: (String, [f64; 3]),
    reference: Table<RowMr>,
    input: Table<RowMr>,
}

impl MultirotorLayout {
    /// The layout of a run of `scn`.
    pub fn new(scn: &ScenarioMr) -> Self {
        let u = &scn.urdf;
        let links = u
            .link_names
            .iter()
            .enumerate()
            .filter(|(_, n)| **n != u.root && n.as_str() != BASE)
            .filter_map(|(l, n)| u.multibody.link_frame(l).map(|f| (n.clone(), f)))
            .collect();
        let p = &scn.params;
        let effector_link = u
            .link_names
            .iter()
            .enumerate()
            .find(|(l, _)| u.multibody.link_frame(*l) == Some(p.effector))
            .map_or(BASE.to_string(), |(_, n)| if *n == u.root { BASE.to_string() } else { n.clone() });
        let table = crate::columns_multirotor::table(&u.joint_names, p.rotor_count);
        let pick = |keep: fn(ColMr) -> bool| -> Table<RowMr> {
            table
                .names()
                .zip(table.columns())
                .filter(|(_, c)| ColMr::from_name(c.name).is_some_and(keep))
                .map(|(n, c)| (std::borrow::Cow::Owned(n.to_string()), *c))
                .collect()
        };
        let reference = pick(|c| {
            matches!(c, ColMr::XRef | ColMr::YRef | ColMr::ZRef | ColMr::YawRef)
                || c.repeat().is_some_and(|(first, _)| first == ColMr::QRef1)
        });
        let input = pick(|c| c.repeat().is_some_and(|(first, _)| first == ColMr::Thrust1 || first == ColMr::Tau1));
        Self {
            body: p.body,
            joints: u.joint_names.clone(),
            links,
            effector: (effector_link, p.effector_offset.into()),
            reference,
            input,
        }
    }
}

/// A pose's rotation as the quaternion `[x, y, z, w]`.
fn quaternion(t: &aeroarm_core::multibody::Transform) -> [f64; 4] {
    let r = &t.rotation;
    let c = |j: usize| [r[(0, j)], r[(1, j)], r[(2, j)]];
    super::quaternion_of_axes([c(0), c(1), c(2)])
}

impl Ros2Family for RowMr {
    type Layout = MultirotorLayout;

    fn joint_names(layout: &MultirotorLayout) -> Vec<String> {
        layout.joints.clone()
    }

    fn joint_values(_: &MultirotorLayout, row: &RowMr, j: usize) -> [f64; 3] {
        [row.state[idx::JOINTS + j], row.state[idx::JOINT_RATES + j], row.applied[MAX_ROTORS + j]]
    }

    fn arm_transforms<'a>(layout: &'a MultirotorLayout, row: &RowMr, tf: &mut Vec<(&'a str, &'a str, Pose)>) {
        let k = layout.body.kinematics(&aeroarm_core::multirotor::model::body_state(&row.state));
        let base = k.pose[0].inverse();
        for (name, frame) in &layout.links {
            let t = base.compose(&k.pose[frame.body].compose(&frame.placement));
            tf.push((BASE, name, Pose { position: t.translation.into(), orientation: quaternion(&t) }));
        }
        let (link, offset) = &layout.effector;
        tf.push((link, EFFECTOR, Pose { position: *offset, ..Pose::IDENTITY }));
    }

    fn reference(layout: &MultirotorLayout) -> &Table<RowMr> {
        &layout.reference
    }

    fn input(layout: &MultirotorLayout) -> &Table<RowMr> {
        &layout.input
    }

    fn time(row: &RowMr) -> f64 {
        row.t
    }

    fn base(row: &RowMr) -> Base {
        let x = &row.state;
        let q = x.fixed_rows::<4>(idx::QUAT);
        let q = q / q.norm();
        Base {
            pose: Pose { position: [x[idx::P], x[idx::P + 1], x[idx::P + 2]], orientation: [q[1], q[2], q[3], q[0]] },
            velocity: [x[idx::V], x[idx::V + 1], x[idx::V + 2]],
            rates: [x[idx::OMEGA], x[idx::OMEGA + 1], x[idx::OMEGA + 2]],
        }
    }

    fn contact(row: &RowMr) -> WallContact {
        WallContact {
            point: row.wall_point.into(),
            normal: row.wall_normal.into(),
            normal_force: row.contact.force,
            friction: row.friction.into(),
        }
    }
}
