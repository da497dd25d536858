//! The 3-D geometry of the pictures: vectors, the ZYX rotation of the body, the basis of a wall
//! of any orientation, and the orbit camera that projects a 3-D scene onto a picture (the GIFs of
//! [`crate::scene3d`] and, with the same formulas, `crates/cli/assets/viewer3d.js`).

/// A point or vector in 3-D \[m\].
pub type V3 = [f64; 3];
/// A 3 x 3 matrix, rows.
pub type M3 = [[f64; 3]; 3];

/// Distance \[m\] in front of the camera below which a point is not drawn.
pub const NEAR: f64 = 0.02;

// -------------------------------------------------------------------------------------------------
// Rotations

/// `R = Rz(yaw) Ry(pitch) Rx(roll)` (ZYX, body to inertial), as rows:
/// ```text
/// [ cy cp   cy sp sr − sy cr   cy sp cr + sy sr ]
/// [ sy cp   sy sp sr + cy cr   sy sp cr − cy sr ]
/// [ −sp     cp sr              cp cr            ]
/// ```
pub fn rot_zyx(roll: f64, pitch: f64, yaw: f64) -> M3 {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// The wall's frame of its normal n (any length): columns t1, t2, n̂ with n̂ = n/|n|,
/// t1 = (a × n̂)/|a × n̂| for a = e_z (a = e_x when |n̂_z| > 0.9), t2 = n̂ × t1. For the planar
/// wall n = −e_x: t1 = −e_y, t2 = e_z (the quad stands upright). `None` when n is zero or not
/// finite.
pub fn wall_basis(n: V3) -> Option<M3> {
    let len = norm(n);
    if !(len.is_finite() && len > 0.0) {
        return None;
    }
    let n = n.map(|v| v / len);
    let a = if n[2].abs() > 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 0.0, 1.0] };
    let t1 = cross(a, n);
    let l1 = norm(t1);
    let t1 = t1.map(|v| v / l1);
    let t2 = cross(n, t1);
    Some([[t1[0], t2[0], n[0]], [t1[1], t2[1], n[1]], [t1[2], t2[2], n[2]]])
}

/// The rotation by `angle` \[rad\] about the unit `axis` (Rodrigues: `I + sin a K + (1 − cos a)
/// K²`, `K` the cross-product matrix of the axis), as rows: a revolute joint's rotation.
pub fn rot_axis(axis: V3, angle: f64) -> M3 {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let [x, y, z] = axis;
    [
        [c + t * x * x, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, c + t * y * y, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, c + t * z * z],
    ]
}

/// The product `a b` of two rotations.
pub fn mul_m(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j]))
}

pub(crate) fn cross(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
pub(crate) fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub(crate) fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}
pub(crate) fn mul(m: &M3, v: V3) -> V3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}
pub(crate) fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub(crate) fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(crate) fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
pub(crate) const IDENTITY: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

// -------------------------------------------------------------------------------------------------
// The camera

/// An orbit camera: it looks at `target` from `distance` along azimuth `azimuth` (from +x
/// towards +y) and elevation `elevation` (above the x–y plane), z up, with a perspective of
/// vertical field of view `fov`, onto a `width` x `height` px image.
///
/// Eye e = target + distance [cos el cos az, cos el sin az, sin el]; forward f = (target − e)/|.|,
/// right = (f × e_z)/|.|, up = right × f. A point P at camera coordinates (X, Y, Z) =
/// ((P − e)·right, (P − e)·up, (P − e)·f) goes to pixel (w/2 + k X/Z, h/2 − k Y/Z) with
/// k = (h/2)/tan(fov/2); Z is its depth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    /// The point looked at \[m\].
    pub target: V3,
    /// Distance from the target \[m\].
    pub distance: f64,
    /// Azimuth \[rad\].
    pub azimuth: f64,
    /// Elevation \[rad\], kept in [−1.55, 1.55].
    pub elevation: f64,
    /// Vertical field of view \[rad\].
    pub fov: f64,
    /// Image width \[px\].
    pub width: f64,
    /// Image height \[px\].
    pub height: f64,
}

/// The default view's azimuth \[rad\]: from the −y side and a little behind (−x), so x runs to
/// the right as in the planar viewer.
pub const DEFAULT_AZIMUTH: f64 = -2.0;
/// The default azimuth with a wall of normal `n`: [`DEFAULT_AZIMUTH`], unless that looks at the
/// wall from behind or edge-on (the horizontal view direction within about 80 degrees of the
/// wall plane: d·n_h < 0.2 |n_h|); then from 1 rad beside the normal's horizontal direction, on
/// the free side.
pub fn default_azimuth(n: V3) -> f64 {
    let nh = (n[0] * n[0] + n[1] * n[1]).sqrt();
    if nh < 0.2 * norm(n) {
        return DEFAULT_AZIMUTH;
    }
    let d = [DEFAULT_AZIMUTH.cos(), DEFAULT_AZIMUTH.sin()];
    if d[0] * n[0] + d[1] * n[1] >= 0.2 * nh {
        DEFAULT_AZIMUTH
    } else {
        n[1].atan2(n[0]) - 1.0
    }
}

/// The default view's elevation \[rad\] (about 23 degrees).
pub const DEFAULT_ELEVATION: f64 = 0.4;
/// The default vertical field of view \[rad\] (40 degrees).
pub const DEFAULT_FOV: f64 = 0.698_131_700_797_731_8;

impl Orbit {
    /// The eye \[m\].
    pub fn eye(&self) -> V3 {
        let el = self.elevation.clamp(-1.55, 1.55);
        let (se, ce) = el.sin_cos();
        let (sa, ca) = self.azimuth.sin_cos();
        add(self.target, scale([ce * ca, ce * sa, se], self.distance))
    }

    /// (right, up, forward) unit vectors.
    pub fn basis(&self) -> (V3, V3, V3) {
        let e = self.eye();
        let f = sub(self.target, e);
        let f = scale(f, 1.0 / norm(f));
        let r = cross(f, [0.0, 0.0, 1.0]);
        let r = scale(r, 1.0 / norm(r));
        (r, cross(r, f), f)
    }

    /// Pixels per unit of X/Z.
    pub fn focal(&self) -> f64 {
        0.5 * self.height / (0.5 * self.fov).tan()
    }

    /// Pixel position and depth `[px_x, px_y, depth]` of `p`; `None` closer than [`NEAR`] to the
    /// camera plane (or behind it) or not finite.
    pub fn project(&self, p: V3) -> Option<[f64; 3]> {
        let (r, u, f) = self.basis();
        self.project_with(p, self.eye(), (r, u, f), self.focal())
    }

    pub(crate) fn project_with(&self, p: V3, eye: V3, (r, u, f): (V3, V3, V3), k: f64) -> Option<[f64; 3]> {
        let v = sub(p, eye);
        let z = dot(v, f);
        if z.is_nan() || z < NEAR || !p.iter().all(|x| x.is_finite()) {
            return None;
        }
        Some([0.5 * self.width + k * dot(v, r) / z, 0.5 * self.height - k * dot(v, u) / z, z])
    }

    /// The default view of a scene on a `w` x `h` px image: the framing sphere (centre, radius)
    /// seen whole.
    pub fn fit(centre: V3, radius: f64, w: f64, h: f64) -> Self {
        let fov = DEFAULT_FOV;
        // the sphere fits the smaller of the two fields of view
        let half = (0.5 * fov).tan().atan().min(((0.5 * fov).tan() * w / h).atan());
        Self {
            target: centre,
            distance: radius / half.sin() * 1.02,
            azimuth: DEFAULT_AZIMUTH,
            elevation: DEFAULT_ELEVATION,
            fov,
            width: w,
            height: h,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aeroarm_core::nalgebra::Vector3;
    use aeroarm_core::spatial::rotation::quat_from_euler;

    #[test]
    fn the_zyx_matrix_is_nalgebras_quaternion_and_the_wall_basis_is_right_handed() {
        for (r, p, y) in [(0.3, -0.2, 2.9), (-1.2, 1.1, -0.4), (0.0, 0.0, 0.0), (3.0, -1.5, 3.1)] {
            let m = rot_zyx(r, p, y);
            let q = quat_from_euler(Vector3::new(r, p, y)).to_rotation_matrix();
            for i in 0..3 {
                for j in 0..3 {
                    assert!((m[i][j] - q[(i, j)]).abs() < 1e-15, "{r} {p} {y}: [{i}][{j}]");
                }
            }
        }
        for n in [[-1.0, 0.0, 0.0], [0.3, -0.8, 0.2], [0.0, 0.1, -3.0], [1e-3, 0.0, 1.0]] {
            let b = wall_basis(n).unwrap();
            let col = |j: usize| [b[0][j], b[1][j], b[2][j]];
            let (t1, t2, nn) = (col(0), col(1), col(2));
            let len = norm(n);
            assert!((0..3).all(|k| (nn[k] - n[k] / len).abs() < 1e-15));
            for (a, bb, want) in [(t1, t1, 1.0), (t2, t2, 1.0), (t1, t2, 0.0), (t1, nn, 0.0), (t2, nn, 0.0)] {
                assert!((dot(a, bb) - want).abs() < 1e-14);
            }
            let c = cross(t1, t2);
            assert!((0..3).all(|k| (c[k] - nn[k]).abs() < 1e-14), "t1 x t2 = n");
        }
        // the planar wall stands upright: t2 = e_z
        let b = wall_basis([-1.0, 0.0, 0.0]).unwrap();
        assert_eq!([b[0][1], b[1][1], b[2][1]], [0.0, 0.0, 1.0]);
        assert!(wall_basis([0.0, 0.0, 0.0]).is_none());
    }
}
