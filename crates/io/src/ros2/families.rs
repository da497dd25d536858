//! [`Ros2Family`] of the two families: the planar rows embedded in 3-D (`aeroarm_core::family`:
//! planar `(x, y)` is `(x, 0, z)`, `theta = -pitch`, the wall `x = x_bar` is the plane through
//! `[x_bar, 0, 0]` with normal `[-1, 0, 0]`, its friction along z), and the 3-D rows as they are.

use super::{Base, Joint, JointKind, Pose, Ros2Family, WallContact};
use crate::columns::{Col, Column, COLUMNS};
use crate::columns3::{Col3, COLUMNS3};
use aeroarm_sim::runner::Row;
use aeroarm_sim::spatial::Row3;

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

impl Ros2Family for Row {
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

impl Ros2Family for Row3 {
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
