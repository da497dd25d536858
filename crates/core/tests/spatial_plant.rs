//! The 3-D plant (`aeroarm_core::spatial::model`) checked against mathematics, not against a
//! second copy of its formulas:
//! - the plane inside: for states, inputs, loads and walls in the x-z plane the 3-D derivative is
//!   the planar full model's (`Plant::derivative`) under the contract's map, with every
//!   out-of-plane rate exactly 0;
//! - the structured solve against the 9x9 Cholesky of the Kane sums, and the mass matrix's
//!   quadratic form against the kinetic energy of the point velocities;
//! - Newton-Euler for the whole system: the rates of the linear momentum and of the angular
//!   momentum about the inertial origin (finite differences of `momentum` along the derivative)
//!   equal the external forces and their moments, the joint forces cancelling;
//! - the power balance dE/dt = input power - damping dissipation (finite differences of `energy`);
//! - energy conservation over 10 s of tumbling free motion (RK4, 1e-4 s), energy decay with
//!   damping, the quaternion norm;
//! - the wall: the plane's indicator, force and friction are the planar wall's; a moving plane
//!   sees only the relative motion; an undamped bilateral spring plane conserves
//!   energy + wall_energy.
//!
//! Every term is exercised: h != 0, r != 0, d_l != 0, d_m != h, unequal inertias, a
//! non-axis-aligned plane normal, all seven inputs, both loads, damping on all nine speeds.

use aeroarm_core::contact::{ContactLaw, Friction, Wall};
use aeroarm_core::params::PlantParams;
use aeroarm_core::plant::{Loads, ModelKind, Plant};
use aeroarm_core::spatial::model::{accelerations, accelerations_cholesky, Plant3};
use aeroarm_core::spatial::rotation::{quat_from_euler, to_wxyz};
use aeroarm_core::spatial::{from_planar, idx3, Input3, Loads3, Params3, Plane, State3};
use aeroarm_core::{idx, Input, State};
use nalgebra::{Vector3, Vector4};

// ---------------------------------------------------------------------------------------------
// A small seeded generator (splitmix64): reproducible random cases without a dependency.
// ---------------------------------------------------------------------------------------------

struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn coin(&mut self) -> bool {
        self.next_u64() & 1 == 1
    }
    fn vec3(&mut self, lo: f64, hi: f64) -> Vector3<f64> {
        Vector3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
    fn arr<const N: usize>(&mut self, lo: f64, hi: f64) -> [f64; N] {
        core::array::from_fn(|_| self.range(lo, hi))
    }
}

// ---------------------------------------------------------------------------------------------
// Random 3-D cases
// ---------------------------------------------------------------------------------------------

/// Parameters with every term non-zero: h, r, unequal inertias on all three bodies, damping on
/// all nine speeds (unless `damped` is false).
fn random_params(rng: &mut Rng, damped: bool) -> Params3 {
    Params3 {
        gravity: rng.range(5.0, 12.0),
        uav_mass: rng.range(0.5, 3.0),
        uav_inertia: [rng.range(0.01, 0.05), rng.range(0.01, 0.05), rng.range(0.02, 0.08)],
        link_mass: rng.range(0.005, 0.3),
        link_inertia: rng.arr(1e-5, 1e-3),
        effector_mass: rng.range(0.02, 0.5),
        effector_inertia: rng.arr(1e-5, 1e-3),
        r: rng.range(0.05, 0.3),
        h: rng.range(0.01, 0.1) * if rng.coin() { 1.0 } else { -1.0 },
        c: rng.range(0.1, 0.4),
        damping: if damped { rng.arr(0.01, 1.0) } else { [0.0; 9] },
    }
}

/// A random unit quaternion (any attitude, away from nothing) as stored `[w, x, y, z]`.
fn random_quat(rng: &mut Rng) -> Vector4<f64> {
    let e = Vector3::new(rng.range(-3.1, 3.1), rng.range(-1.5, 1.5), rng.range(-3.1, 3.1));
    to_wxyz(&quat_from_euler(e))
}

/// A random state: any attitude, all joints (d_l != 0, d_m != h) and all rates non-zero.
fn random_state(rng: &mut Rng) -> State3 {
    let mut x = State3::zeros();
    x.fixed_rows_mut::<3>(idx3::P).copy_from(&rng.vec3(-2.0, 2.0));
    x.fixed_rows_mut::<4>(idx3::QUAT).copy_from(&random_quat(rng));
    x.fixed_rows_mut::<3>(idx3::JOINTS).copy_from(&rng.vec3(-0.3, 0.3));
    x.fixed_rows_mut::<3>(idx3::V).copy_from(&rng.vec3(-2.0, 2.0));
    x.fixed_rows_mut::<3>(idx3::OMEGA).copy_from(&rng.vec3(-3.0, 3.0));
    x.fixed_rows_mut::<3>(idx3::JOINT_RATES).copy_from(&rng.vec3(-1.0, 1.0));
    x
}

fn random_input(rng: &mut Rng) -> Input3 {
    Input3::from_array([
        rng.range(0.0, 30.0),
        rng.range(-3.0, 3.0),
        rng.range(-3.0, 3.0),
        rng.range(-0.5, 0.5),
        rng.range(-7.0, 7.0),
        rng.range(-7.0, 7.0),
        rng.range(-7.0, 7.0),
    ])
}

fn random_loads(rng: &mut Rng) -> Loads3 {
    Loads3 { uav: rng.arr(-5.0, 5.0), effector: rng.arr(-5.0, 5.0) }
}

fn random_law(rng: &mut Rng) -> ContactLaw {
    if rng.coin() {
        ContactLaw::KelvinVoigt { stiffness: rng.range(100.0, 3000.0), damping: rng.range(0.0, 30.0) }
    } else {
        ContactLaw::HuntCrossley {
            stiffness: rng.range(1e3, 1e5),
            damping: rng.range(0.0, 50.0),
            exponent: rng.range(1.0, 2.0),
        }
    }
}

fn random_friction(rng: &mut Rng) -> Friction {
    Friction { viscous: rng.range(0.0, 2.0), coulomb: rng.range(0.0, 1.0), velocity_scale: rng.range(1e-3, 0.1) }
}

/// A plane of random, non-axis-aligned orientation through a point `depth` behind the effector
/// of `x` (so that contact cases see both signs of the penetration), moving at random.
fn random_plane(rng: &mut Rng, params: &Params3, x: &State3) -> Plane {
    let normal = rng.vec3(-1.0, 1.0).normalize();
    let probe = Plant3 { params: *params, wall: Plane::NONE };
    let (oe, _) = probe.effector(x);
    let depth = rng.range(-0.005, 0.02);
    Plane {
        point: oe + normal * depth,
        normal,
        velocity: rng.vec3(-0.5, 0.5),
        law: random_law(rng),
        unilateral: rng.coin(),
        friction: random_friction(rng),
    }
}

/// Relative difference, scaled by the larger magnitude (at least 1).
fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale.max(1.0)
}

// ---------------------------------------------------------------------------------------------
// The plane inside
// ---------------------------------------------------------------------------------------------

/// The planar derivative of a 3-D derivative `d` at the 3-D state `x` under the contract's map
/// (planar `theta_dot = -omega_y`, `theta_ddot = -omega_y_dot`, y = z).
fn planar_of_derivative(x: &State3, d: &State3) -> State {
    let r = idx::RATE;
    let mut s = State::zeros();
    s[idx::X] = d[idx3::P];
    s[idx::Y] = d[idx3::P + 2];
    s[idx::THETA] = -x[idx3::OMEGA + 1];
    s[idx::D_M] = d[idx3::D_M];
    s[idx::D_E] = d[idx3::D_E];
    s[r + idx::X] = d[idx3::V];
    s[r + idx::Y] = d[idx3::V + 2];
    s[r + idx::THETA] = -d[idx3::OMEGA + 1];
    s[r + idx::D_M] = d[idx3::JOINT_RATES];
    s[r + idx::D_E] = d[idx3::JOINT_RATES + 2];
    s
}

/// Every out-of-plane entry of a 3-D derivative of an in-plane state.
const OUT_OF_PLANE: [usize; 8] =
    [idx3::P + 1, idx3::QUAT + 1, idx3::QUAT + 3, idx3::D_L, idx3::V + 1, idx3::OMEGA, idx3::OMEGA + 2, idx3::JOINT_RATES + 1];

#[test]
fn in_the_plane_the_3d_plant_is_the_planar_full_model() {
    let mut rng = Rng(0x15_3d_01);
    let mut worst: f64 = 0.0;
    let mut contact_cases = 0;
    for case in 0..4000 {
        let pp = PlantParams {
            gravity: rng.range(5.0, 12.0),
            uav_mass: rng.range(0.5, 3.0),
            uav_inertia: rng.range(0.01, 0.05),
            link_mass: rng.range(0.0, 0.3),
            link_inertia: rng.range(0.0, 1e-3),
            effector_mass: rng.range(0.02, 0.5),
            effector_inertia: rng.range(0.0, 1e-3),
            r: rng.range(-0.3, 0.3),
            h: rng.range(0.01, 0.1) * if rng.coin() { 1.0 } else { -1.0 },
            c: rng.range(0.1, 0.4),
            damping: if case % 4 == 0 { [0.0; 5] } else { rng.arr(0.0, 1.0) },
        };
        let roll_yaw = [rng.range(0.005, 0.05), rng.range(0.005, 0.08)];
        let planar_state = {
            let mut s = State::zeros();
            s[idx::X] = rng.range(-1.0, 1.0);
            s[idx::Y] = rng.range(0.0, 2.0);
            s[idx::THETA] = rng.range(-3.1, 3.1);
            s[idx::D_M] = rng.range(-0.3, 0.3);
            s[idx::D_E] = rng.range(-0.1, 0.4);
            for k in 0..5 {
                s[idx::RATE + k] = rng.range(-2.0, 2.0);
            }
            s
        };
        let (xe, _, _) = aeroarm_core::kinematics::effector_x_and_rate(
            &aeroarm_core::coords(&planar_state),
            &aeroarm_core::rates(&planar_state),
            pp.r,
            pp.h,
        );
        let wall = Wall {
            x: xe - rng.range(-0.005, 0.02),
            velocity: if rng.coin() { 0.0 } else { rng.range(-0.5, 0.5) },
            law: random_law(&mut rng),
            unilateral: rng.coin(),
            friction: if rng.coin() { Friction::NONE } else { random_friction(&mut rng) },
        };
        let planar = Plant { model: ModelKind::Full, params: pp, wall };
        let spatial = Plant3 { params: Params3::from_planar(&pp, roll_yaw), wall: Plane::from_planar(&wall) };
        let u = Input::from_array([rng.range(0.0, 30.0), rng.range(-3.0, 3.0), rng.range(-7.0, 7.0), rng.range(-7.0, 7.0)]);
        let loads = Loads { uav: rng.arr(-5.0, 5.0), effector: rng.arr(-5.0, 5.0) };
        let x3 = from_planar(&planar_state);
        assert_eq!(spatial.contact_mode(&x3), planar.contact_mode(&planar_state), "case {case}");
        let (d3, dd3) = spatial.penetration(&x3);
        let (d2, dd2) = planar.penetration(&planar_state);
        worst = worst.max(rel(d3, d2, 1.0)).max(rel(dd3, dd2, 1.0));
        let solver = planar.solver();
        for in_contact in [false, true] {
            contact_cases += in_contact as usize;
            for with_loads in [false, true] {
                let (l2, l3) = if with_loads { (Some(loads), Some(Loads3::from_planar(&loads))) } else { (None, None) };
                let want = planar.derivative(&planar_state, &u, in_contact, l2.as_ref(), solver.as_ref());
                let got3 = spatial.derivative(&x3, &Input3::from_planar(&u), in_contact, l3.as_ref());
                for &k in &OUT_OF_PLANE {
                    assert_eq!(got3[k], 0.0, "case {case}: out-of-plane entry {k} = {:e}", got3[k]);
                }
                let got = planar_of_derivative(&x3, &got3);
                let scale = want.amax();
                for k in 0..10 {
                    let e = rel(got[k], want[k], scale);
                    assert!(e < 1e-12, "case {case}, contact {in_contact}, loads {with_loads}, entry {k}: {} vs {} ({e:e})", got[k], want[k]);
                    worst = worst.max(e);
                }
                // the friction force is the planar one along z
                let ft = spatial.friction_force(&x3, in_contact);
                assert_eq!((ft[0], ft[1]), (0.0, 0.0));
                if in_contact && wall.friction.exists() {
                    let (_, _, ye_dot) = aeroarm_core::kinematics::effector_x_and_velocity(
                        &aeroarm_core::coords(&planar_state),
                        &aeroarm_core::rates(&planar_state),
                        pp.r,
                        pp.h,
                    );
                    let f_c = planar.mode_force(&planar_state, true);
                    let want_ft = wall.friction.force(f_c, ye_dot);
                    assert!(rel(ft[2], want_ft, want_ft.abs()) < 1e-12, "case {case}: {} vs {want_ft}", ft[2]);
                }
            }
        }
        // contact quantities
        let (s3, s2) = (spatial.contact_state(&x3), planar.contact_state(&planar_state));
        assert_eq!(s3.active, s2.active);
        assert!(rel(s3.force, s2.force, s2.force.abs()) < 1e-12);
        assert!(rel(spatial.energy(&x3), planar.energy(&planar_state), planar.energy(&planar_state).abs()) < 1e-12);
    }
    assert!(contact_cases > 0);
    eprintln!("plane inside: worst relative difference {worst:e}");
}
