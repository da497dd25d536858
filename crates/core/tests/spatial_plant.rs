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
use aeroarm_core::planar::plant::{Loads, ModelKind, Plant};
use aeroarm_core::planar::{idx, Input, State};
use aeroarm_core::spatial::model::{accelerations, accelerations_cholesky, Plant3};
use aeroarm_core::spatial::rotation::{quat_from_euler, to_wxyz};
use aeroarm_core::spatial::{from_planar, idx3, Input3, Loads3, Params3, Plane, State3};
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

/// One measured value in the fixed format `docs/numbers.sh` collects (`measure: NAME = VALUE`,
/// three significant digits; docs/3d.md's Physics table quotes them).
fn measure(name: &str, value: f64) {
    eprintln!("measure: spatial.{name} = {value:.2e}");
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
const OUT_OF_PLANE: [usize; 8] = [
    idx3::P + 1,
    idx3::QUAT + 1,
    idx3::QUAT + 3,
    idx3::D_L,
    idx3::V + 1,
    idx3::OMEGA,
    idx3::OMEGA + 2,
    idx3::JOINT_RATES + 1,
];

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
        let (xe, _, _) = aeroarm_core::planar::kinematics::effector_x_and_rate(
            &aeroarm_core::planar::coords(&planar_state),
            &aeroarm_core::planar::rates(&planar_state),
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
        let u =
            Input::from_array([rng.range(0.0, 30.0), rng.range(-3.0, 3.0), rng.range(-7.0, 7.0), rng.range(-7.0, 7.0)]);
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
                    assert!(
                        e < 1e-12,
                        "case {case}, contact {in_contact}, loads {with_loads}, entry {k}: {} vs {} ({e:e})",
                        got[k],
                        want[k]
                    );
                    worst = worst.max(e);
                }
                // the friction force is the planar one along z
                let ft = spatial.friction_force(&x3, in_contact);
                assert_eq!((ft[0], ft[1]), (0.0, 0.0));
                if in_contact && wall.friction.exists() {
                    let (_, _, ye_dot) = aeroarm_core::planar::kinematics::effector_x_and_velocity(
                        &aeroarm_core::planar::coords(&planar_state),
                        &aeroarm_core::planar::rates(&planar_state),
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
    measure("plane_inside_rel", worst);
}

// ---------------------------------------------------------------------------------------------
// Kinematics, mass matrix, the structured solve
// ---------------------------------------------------------------------------------------------

/// Sixth-order central difference of `f` along the state direction `dx` at `x` (step `h`):
/// `d/de f(x + e dx)` at e = 0, truncation O(h^6).
fn directional<const N: usize>(f: impl Fn(&State3) -> [f64; N], x: &State3, dx: &State3, h: f64) -> [f64; N] {
    let at = |e: f64| f(&(x + dx * e));
    let (m3, m2, m1, p1, p2, p3) = (at(-3.0 * h), at(-2.0 * h), at(-h), at(h), at(2.0 * h), at(3.0 * h));
    core::array::from_fn(|i| (-m3[i] + 9.0 * m2[i] - 45.0 * m1[i] + 45.0 * p1[i] - 9.0 * p2[i] + p3[i]) / (60.0 * h))
}

fn arr3(v: Vector3<f64>) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

#[test]
fn rotation_is_the_normalized_quaternions_and_the_points_move_with_their_velocities() {
    let mut rng = Rng(0x15_3d_02);
    for _ in 0..500 {
        let p = random_params(&mut rng, true);
        let plant = Plant3 { params: p, wall: Plane::NONE };
        let mut x = random_state(&mut rng);
        // a stored quaternion off the unit sphere reads as its normalized attitude
        let q = x.fixed_rows::<4>(idx3::QUAT).into_owned();
        let want = aeroarm_core::spatial::rotation::from_wxyz(&q).to_rotation_matrix().into_inner();
        x.fixed_rows_mut::<4>(idx3::QUAT).copy_from(&(q * rng.range(0.7, 1.3)));
        let r = plant.rotation(&x);
        assert!((r - want).amax() < 1e-14, "{r} vs {want}");
        // the contract's O_m, O_e
        let (pos, d) = (x.fixed_rows::<3>(idx3::P).into_owned(), x.fixed_rows::<3>(idx3::JOINTS).into_owned());
        let om = pos + want * Vector3::new(p.r, 0.0, d[0] - p.h);
        let oe = pos + want * Vector3::new(p.r + d[2], d[1], d[0] - p.h);
        assert!((plant.link_point(&x).0 - om).amax() < 1e-14);
        assert!((plant.effector(&x).0 - oe).amax() < 1e-14);
        // velocities: the time derivative of the positions along the motion
        let dx = plant.derivative(&x, &random_input(&mut rng), false, None);
        let vm = directional(|s| arr3(plant.link_point(s).0), &x, &dx, 1e-3);
        let ve = directional(|s| arr3(plant.effector(s).0), &x, &dx, 1e-3);
        for i in 0..3 {
            assert!((vm[i] - plant.link_point(&x).1[i]).abs() < 1e-10, "O_m velocity {i}");
            assert!((ve[i] - plant.effector(&x).1[i]).abs() < 1e-10, "O_e velocity {i}");
        }
    }
}

#[test]
fn kinetic_energy_is_the_mass_matrix_quadratic_form() {
    let mut rng = Rng(0x15_3d_03);
    for _ in 0..500 {
        let p = random_params(&mut rng, false);
        let plant = Plant3 { params: p, wall: Plane::NONE };
        let x = random_state(&mut rng);
        let m = plant.mass_matrix(&x);
        assert!((m - m.transpose()).amax() < 1e-14);
        assert!(m.symmetric_eigenvalues().min() > 0.0);
        let mut nu = aeroarm_core::spatial::model::Speeds3::zeros();
        nu.fixed_rows_mut::<3>(0).copy_from(&x.fixed_rows::<3>(idx3::V));
        nu.fixed_rows_mut::<3>(3).copy_from(&x.fixed_rows::<3>(idx3::OMEGA));
        nu.fixed_rows_mut::<3>(6).copy_from(&x.fixed_rows::<3>(idx3::JOINT_RATES));
        let t = plant.kinetic_energy(&x);
        let quad = 0.5 * (nu.transpose() * m * nu)[0];
        assert!((t - quad).abs() < 1e-13 * t.max(1.0), "{t} vs {quad}");
    }
}

#[test]
fn structured_solve_agrees_with_the_cholesky_of_the_kane_sums() {
    let mut rng = Rng(0x15_3d_04);
    let mut worst: f64 = 0.0;
    for case in 0..4000 {
        let mut p = random_params(&mut rng, case % 2 == 0);
        if case % 5 == 0 {
            p.link_mass = 0.0; // the structured solve's edge: m_m = 0
        }
        let x = random_state(&mut rng);
        let u = random_input(&mut rng);
        let (fe, fu) = (rng.vec3(-20.0, 20.0), rng.vec3(-20.0, 20.0));
        let fast = accelerations(&x, &u, fe, fu, &p).to_speeds();
        let reference = accelerations_cholesky(&x, &u, fe, fu, &p).to_speeds();
        let err = (fast - reference).amax() / reference.amax().max(1.0);
        assert!(err < 1e-12, "case {case}: {err:e}\n{fast}\n{reference}");
        worst = worst.max(err);
    }
    eprintln!("structured vs Cholesky: worst relative difference {worst:e}");
    // outside the structured solve's assumptions (m_e = 0: M singular) both report NaN
    let p = Params3 { effector_mass: 0.0, ..Params3::TABLE_I };
    let mut x = State3::zeros();
    x[idx3::QUAT] = 1.0;
    let a = accelerations(&x, &Input3::default(), Vector3::zeros(), Vector3::zeros(), &p).to_speeds();
    assert!(a.iter().any(|v| v.is_nan()), "{a}");
}

// ---------------------------------------------------------------------------------------------
// Newton-Euler for the whole system, and the power balance
// ---------------------------------------------------------------------------------------------

/// One random case with everything on: damping, all inputs, both loads, a tilted moving plane
/// with friction (in contact or not).
struct Case {
    plant: Plant3,
    x: State3,
    u: Input3,
    loads: Loads3,
    in_contact: bool,
}

fn random_case(rng: &mut Rng) -> Case {
    let params = random_params(rng, true);
    let x = random_state(rng);
    let wall = random_plane(rng, &params, &x);
    Case { plant: Plant3 { params, wall }, x, u: random_input(rng), loads: random_loads(rng), in_contact: rng.coin() }
}

/// External forces (inertial) and their points of application, written from the contract's list
/// of applied forces: `(force, point)` pairs plus free moments (couples).
/// Point forces `(force, point)` and couples, inertial.
type Applied = (Vec<(Vector3<f64>, Vector3<f64>)>, Vec<Vector3<f64>>);

fn external_forces(c: &Case) -> Applied {
    let (pl, x, u) = (&c.plant, &c.x, &c.u);
    let p = &pl.params;
    let r = pl.rotation(x);
    let pos = x.fixed_rows::<3>(idx3::P).into_owned();
    let v = x.fixed_rows::<3>(idx3::V).into_owned();
    let w = x.fixed_rows::<3>(idx3::OMEGA).into_owned();
    let (om, _) = pl.link_point(x);
    let (oe, _) = pl.effector(x);
    let down = Vector3::new(0.0, 0.0, -p.gravity);
    let wall = pl.wall.normal * pl.mode_force(x, c.in_contact) + pl.friction_force(x, c.in_contact);
    let dmp = p.damping;
    let forces = vec![
        (r * Vector3::new(0.0, 0.0, u.thrust), pos),
        (r * Vector3::new(u.flap_x, u.flap_y, 0.0), pos + r * Vector3::new(0.0, 0.0, -p.c)),
        (down * p.uav_mass, pos),
        (down * p.link_mass, om),
        (down * p.effector_mass, oe),
        (wall, oe),
        (Vector3::from(c.loads.uav), pos),
        (Vector3::from(c.loads.effector), oe),
        (-Vector3::new(dmp[0] * v[0], dmp[1] * v[1], dmp[2] * v[2]), pos),
    ];
    let couples = vec![
        r * Vector3::new(0.0, 0.0, u.yaw_torque),
        -(r * Vector3::new(dmp[3] * w[0], dmp[4] * w[1], dmp[5] * w[2])),
    ];
    (forces, couples)
}

#[test]
fn momentum_rates_are_the_external_forces_and_moments() {
    let mut rng = Rng(0x15_3d_05);
    let (mut worst_lin, mut worst_ang): (f64, f64) = (0.0, 0.0);
    for case in 0..2000 {
        let c = random_case(&mut rng);
        let dx = c.plant.derivative(&c.x, &c.u, c.in_contact, Some(&c.loads));
        let rate = directional(
            |s| {
                let (l, h) = c.plant.momentum(s);
                [l[0], l[1], l[2], h[0], h[1], h[2]]
            },
            &c.x,
            &dx,
            1e-3,
        );
        let (forces, couples) = external_forces(&c);
        let f: Vector3<f64> = forces.iter().map(|(f, _)| f).sum();
        let m: Vector3<f64> =
            forces.iter().map(|(f, at)| at.cross(f)).sum::<Vector3<f64>>() + couples.iter().sum::<Vector3<f64>>();
        let scale_f = forces.iter().map(|(f, _)| f.norm()).sum::<f64>().max(1.0);
        let scale_m = forces.iter().map(|(f, at)| at.cross(f).norm()).sum::<f64>().max(1.0);
        let el = (Vector3::new(rate[0], rate[1], rate[2]) - f).amax() / scale_f;
        let ea = (Vector3::new(rate[3], rate[4], rate[5]) - m).amax() / scale_m;
        assert!(el < 1e-9, "case {case}: linear momentum rate off by {el:e}");
        assert!(ea < 1e-9, "case {case}: angular momentum rate off by {ea:e}");
        worst_lin = worst_lin.max(el);
        worst_ang = worst_ang.max(ea);
    }
    eprintln!("momentum balance: worst relative error linear {worst_lin:e}, angular {worst_ang:e}");
    measure("momentum_linear_rel", worst_lin);
    measure("momentum_angular_rel", worst_ang);
}

#[test]
fn joint_forces_are_internal() {
    // Only joint forces, no gravity, no wall: the momenta stay constant while the arm moves.
    let mut rng = Rng(0x15_3d_06);
    let mut worst: f64 = 0.0;
    for _ in 0..500 {
        let p = Params3 { gravity: 0.0, ..random_params(&mut rng, false) };
        let plant = Plant3 { params: p, wall: Plane::NONE };
        let x = random_state(&mut rng);
        let u = Input3 {
            f_m: rng.range(-7.0, 7.0),
            f_l: rng.range(-7.0, 7.0),
            f_e: rng.range(-7.0, 7.0),
            ..Default::default()
        };
        let dx = plant.derivative(&x, &u, false, None);
        assert!(dx.fixed_rows::<3>(idx3::JOINT_RATES).amax() > 1.0, "the arm accelerates");
        let rate = directional(
            |s| {
                let (l, h) = plant.momentum(s);
                [l[0], l[1], l[2], h[0], h[1], h[2]]
            },
            &x,
            &dx,
            1e-3,
        );
        assert!(rate.iter().all(|r| r.abs() < 1e-10), "{rate:?}");
        worst = rate.iter().fold(worst, |w, r| w.max(r.abs()));
    }
    measure("joint_forces_momentum_rate_max", worst);
}

#[test]
fn power_balance_input_power_minus_dissipation() {
    let mut rng = Rng(0x15_3d_07);
    let mut worst: f64 = 0.0;
    for case in 0..2000 {
        let c = random_case(&mut rng);
        let (pl, x, u) = (&c.plant, &c.x, &c.u);
        let p = &pl.params;
        let dx = pl.derivative(x, u, c.in_contact, Some(&c.loads));
        let [de_dt] = directional(|s| [pl.energy(s)], x, &dx, 1e-3);
        let r = pl.rotation(x);
        let v = x.fixed_rows::<3>(idx3::V).into_owned();
        let w = x.fixed_rows::<3>(idx3::OMEGA).into_owned();
        let dd = x.fixed_rows::<3>(idx3::JOINT_RATES).into_owned();
        let (_, ve) = pl.effector(x);
        let v_flap = v + r * w.cross(&Vector3::new(0.0, 0.0, -p.c));
        let wall = pl.wall.normal * pl.mode_force(x, c.in_contact) + pl.friction_force(x, c.in_contact);
        let terms = [
            u.thrust * (r * Vector3::z()).dot(&v),
            (r * Vector3::new(u.flap_x, u.flap_y, 0.0)).dot(&v_flap),
            u.yaw_torque * w[2],
            u.f_m * dd[0] + u.f_l * dd[1] + u.f_e * dd[2],
            (wall + Vector3::from(c.loads.effector)).dot(&ve),
            Vector3::from(c.loads.uav).dot(&v),
            -(0..3)
                .map(|i| p.damping[i] * v[i] * v[i] + p.damping[3 + i] * w[i] * w[i] + p.damping[6 + i] * dd[i] * dd[i])
                .sum::<f64>(),
        ];
        let want: f64 = terms.iter().sum();
        let scale = terms.iter().map(|t| t.abs()).sum::<f64>().max(1.0);
        let e = (de_dt - want).abs() / scale;
        assert!(e < 1e-9, "case {case}: dE/dt {de_dt} vs {want} ({e:e}), terms {terms:?}");
        worst = worst.max(e);
    }
    eprintln!("power balance: worst relative error {worst:e}");
    measure("power_balance_rel", worst);
}

// ---------------------------------------------------------------------------------------------
// Symmetries of the wall and of space
// ---------------------------------------------------------------------------------------------

#[test]
fn a_moving_plane_sees_only_the_relative_motion() {
    // Galilean invariance: translate the vehicle and the plane by s and add w to both
    // velocities; penetration, its rate, the normal force, friction, indicator and every
    // acceleration stay (translational damping off: it acts on the absolute velocity).
    let mut rng = Rng(0x15_3d_08);
    for case in 0..1000 {
        let mut c = random_case(&mut rng);
        c.plant.params.damping[..3].copy_from_slice(&[0.0; 3]);
        let (s, w) = (rng.vec3(-3.0, 3.0), rng.vec3(-2.0, 2.0));
        let mut x2 = c.x;
        for i in 0..3 {
            x2[idx3::P + i] += s[i];
            x2[idx3::V + i] += w[i];
        }
        let moved = c.plant.with_plane_at(c.plant.wall.point + s, c.plant.wall.velocity + w);
        let (d1, dd1) = c.plant.penetration(&c.x);
        let (d2, dd2) = moved.penetration(&x2);
        assert!((d1 - d2).abs() < 1e-12 && (dd1 - dd2).abs() < 1e-12, "case {case}");
        assert_eq!(c.plant.contact_mode(&c.x), moved.contact_mode(&x2));
        let f1 = c.plant.friction_force(&c.x, c.in_contact);
        let f2 = moved.friction_force(&x2, c.in_contact);
        assert!((f1 - f2).amax() < 1e-9 * (1.0 + f1.amax()), "case {case}: friction {f1} vs {f2}");
        let a1 = c.plant.derivative(&c.x, &c.u, c.in_contact, Some(&c.loads));
        let a2 = moved.derivative(&x2, &c.u, c.in_contact, Some(&c.loads));
        let acc = |d: &State3| d.fixed_rows::<9>(idx3::V).into_owned();
        assert!((acc(&a1) - acc(&a2)).amax() < 1e-9 * (1.0 + acc(&a1).amax()), "case {case}");
    }
}

#[test]
fn rotating_the_world_rotates_the_motion() {
    // Without gravity, rotate everything by Q (positions, attitude, velocities, the plane, the
    // loads): the body rates and joint accelerations stay and v_dot turns with Q. With gravity
    // the same holds for rotations about the vertical. A frame slip anywhere (thrust, flaps, the
    // wall's normal, friction, loads, damping) breaks this.
    use nalgebra::UnitQuaternion;
    let mut rng = Rng(0x15_3d_09);
    for case in 0..1000 {
        let mut c = random_case(&mut rng);
        let with_gravity = case % 2 == 0;
        if !with_gravity {
            c.plant.params.gravity = 0.0;
        }
        // isotropic translational damping commutes with rotations
        let dxy = c.plant.params.damping[0];
        c.plant.params.damping[1] = dxy;
        c.plant.params.damping[2] = if with_gravity { rng.range(0.0, 1.0) } else { dxy };
        let q_rot = if with_gravity {
            UnitQuaternion::from_euler_angles(0.0, 0.0, rng.range(-3.1, 3.1))
        } else {
            aeroarm_core::spatial::rotation::from_wxyz(&random_quat(&mut rng))
        };
        let qm = q_rot.to_rotation_matrix().into_inner();
        let mut x2 = c.x;
        let rot3 = |x2: &mut State3, at: usize| {
            let v = qm * x2.fixed_rows::<3>(at).into_owned();
            x2.fixed_rows_mut::<3>(at).copy_from(&v);
        };
        rot3(&mut x2, idx3::P);
        rot3(&mut x2, idx3::V);
        let att = q_rot * aeroarm_core::spatial::rotation::from_wxyz(&c.x.fixed_rows::<4>(idx3::QUAT).into_owned());
        x2.fixed_rows_mut::<4>(idx3::QUAT).copy_from(&to_wxyz(&att));
        let w = c.plant.wall;
        let plant2 = Plant3 {
            params: c.plant.params,
            wall: Plane { point: qm * w.point, normal: qm * w.normal, velocity: qm * w.velocity, ..w },
        };
        let loads2 = Loads3 {
            uav: (qm * Vector3::from(c.loads.uav)).into(),
            effector: (qm * Vector3::from(c.loads.effector)).into(),
        };
        let d1 = c.plant.derivative(&c.x, &c.u, c.in_contact, Some(&c.loads));
        let d2 = plant2.derivative(&x2, &c.u, c.in_contact, Some(&loads2));
        let scale = 1.0 + d1.amax();
        let v1 = qm * d1.fixed_rows::<3>(idx3::V).into_owned();
        assert!((v1 - d2.fixed_rows::<3>(idx3::V)).amax() < 1e-11 * scale, "case {case}: v_dot");
        for k in idx3::OMEGA..idx3::N {
            assert!((d1[k] - d2[k]).abs() < 1e-11 * scale, "case {case}: entry {k}");
        }
        assert_eq!(c.plant.contact_mode(&c.x), plant2.contact_mode(&x2));
    }
}

#[test]
fn friction_opposes_sliding_in_the_tangent_plane() {
    let mut rng = Rng(0x15_3d_0a);
    let mut checked = 0;
    for case in 0..2000 {
        let c = random_case(&mut rng);
        let (pl, x) = (&c.plant, &c.x);
        let ft = pl.friction_force(x, true);
        let n = pl.wall.normal;
        let (_, ve) = pl.effector(x);
        let rel_v = ve - pl.wall.velocity;
        let vt = rel_v - n * n.dot(&rel_v);
        let f_c = pl.mode_force(x, true);
        // in the tangent plane, against the sliding, with the planar law's magnitude
        assert!(ft.dot(&n).abs() < 1e-12 * (1.0 + ft.norm()), "case {case}");
        assert!(ft.dot(&vt) <= 0.0, "case {case}");
        let want = pl.wall.friction.force(f_c, vt.norm()).abs();
        assert!((ft.norm() - want).abs() < 1e-12 * (1.0 + want), "case {case}: {} vs {want}", ft.norm());
        // parallel to v_t
        assert!(ft.cross(&vt).norm() < 1e-12 * (1.0 + ft.norm()) * vt.norm());
        checked += (ft.norm() > 0.0) as usize;
        // not sliding relative to the plane: none (the plane moving with the effector)
        let with = pl.with_plane_at(pl.wall.point, ve);
        assert_eq!(with.friction_force(x, true), Vector3::zeros());
        // out of contact: none
        assert_eq!(pl.friction_force(x, false), Vector3::zeros());
    }
    assert!(checked > 1000);
}

#[test]
fn the_plane_is_a_signed_distance_and_the_guard_follows_the_indicator() {
    let mut rng = Rng(0x15_3d_0b);
    for case in 0..1000 {
        let c = random_case(&mut rng);
        let (pl, x) = (&c.plant, &c.x);
        let (oe, _) = pl.effector(x);
        // delta is the depth of O_e behind the plane: moving O_e by t n changes delta by -t
        let (d, _) = pl.penetration(x);
        let t = rng.range(-0.01, 0.01);
        let moved = pl.with_plane_at(pl.wall.point - pl.wall.normal * t, pl.wall.velocity);
        assert!((moved.penetration(x).0 - (d - t)).abs() < 1e-14, "case {case}");
        assert!((d - (-(oe - pl.wall.point).dot(&pl.wall.normal))).abs() < 1e-15);
        let phi = pl.indicator(x);
        assert_eq!(pl.guard(x, true), phi);
        assert_eq!(pl.guard(x, false), -phi);
        assert_eq!(pl.contact_mode(x), phi > 0.0);
        let st = pl.contact_state(x);
        assert_eq!(st.active, phi > 0.0);
        assert!(st.force >= 0.0 || !pl.wall.unilateral);
        if d <= 0.0 {
            assert_eq!(st.force, 0.0);
            assert!(!st.active || !pl.wall.unilateral || phi <= 0.0);
        }
    }
    // no wall: always out of contact, no force
    let plant = Plant3 { params: Params3::TABLE_I, wall: Plane::NONE };
    let x = random_state(&mut rng);
    assert_eq!(plant.guard(&x, false), 1.0);
    assert!(!plant.contact_mode(&x));
    assert!(plant.contact_state(&x).penetration.is_nan());
    assert_eq!(plant.mode_force(&x, true), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Integration: conservation and dissipation
// ---------------------------------------------------------------------------------------------

fn rk4(pl: &Plant3, x: &State3, u: &Input3, in_contact: bool, h: f64) -> State3 {
    let f = |s: &State3| pl.derivative(s, u, in_contact, None);
    let k1 = f(x);
    let k2 = f(&(x + k1 * (0.5 * h)));
    let k3 = f(&(x + k2 * (0.5 * h)));
    let k4 = f(&(x + k3 * h));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// A tumbling start: attitude off every axis, omega on all three axes, all joints moving.
fn tumbling_state() -> State3 {
    let mut x = State3::zeros();
    x.fixed_rows_mut::<3>(idx3::P).copy_from(&Vector3::new(0.3, -0.2, 1.0));
    x.fixed_rows_mut::<4>(idx3::QUAT).copy_from(&to_wxyz(&quat_from_euler(Vector3::new(0.4, -0.3, 1.2))));
    x.fixed_rows_mut::<3>(idx3::JOINTS).copy_from(&Vector3::new(0.05, -0.04, 0.1));
    x.fixed_rows_mut::<3>(idx3::V).copy_from(&Vector3::new(0.2, 0.1, -0.3));
    x.fixed_rows_mut::<3>(idx3::OMEGA).copy_from(&Vector3::new(1.5, -2.0, 2.5));
    x.fixed_rows_mut::<3>(idx3::JOINT_RATES).copy_from(&Vector3::new(0.05, -0.1, 0.08));
    x
}

/// Parameters with every geometric term on and inertias all different.
fn tumbling_params(gravity: f64) -> Params3 {
    Params3 {
        gravity,
        uav_inertia: [0.019, 0.025, 0.034],
        link_mass: 0.05,
        link_inertia: [2e-4, 3e-4, 1e-4],
        effector_mass: 0.15,
        effector_inertia: [1e-4, 2.5e-4, 4e-4],
        h: 0.04,
        ..Params3::TABLE_I
    }
}

#[test]
fn energy_is_conserved_over_ten_seconds_of_tumbling() {
    // u = 0, no damping, no wall, RK4 at 1e-4 s for 10 s. In free space (g = 0: E = T) and in
    // free fall (g = 9.81, where T and U each grow by ~1e4 J: the drift is given relative to
    // E(0) and to the largest |T|, |U| of the run). With u = 0 nothing holds the joints: the
    // effector slides out along its rails (centrifugal), about 10 m in 10 s, and the body's
    // roll and pitch rates fall as the inertia grows; the energy must stay all the same.
    let mut qdrift_all: f64 = 0.0;
    for gravity in [0.0, 9.81] {
        let plant = Plant3 { params: tumbling_params(gravity), wall: Plane::NONE };
        let mut x = tumbling_state();
        let e0 = plant.energy(&x);
        let (mut drift, mut scale, mut qdrift, mut dmax): (f64, f64, f64, f64) = (0.0, e0.abs(), 0.0, 0.0);
        let (h, u) = (1e-4, Input3::default());
        for _ in 0..100_000 {
            x = rk4(&plant, &x, &u, false, h);
            drift = drift.max((plant.energy(&x) - e0).abs());
            scale = scale.max(plant.kinetic_energy(&x)).max(plant.potential_energy(&x).abs());
            qdrift = qdrift.max((x.fixed_rows::<4>(idx3::QUAT).norm() - 1.0).abs());
            dmax = dmax.max(x.fixed_rows::<3>(idx3::JOINTS).amax());
        }
        let w_end = x.fixed_rows::<3>(idx3::OMEGA).into_owned();
        eprintln!(
            "tumbling, g = {gravity}: |E - E0| max {drift:e} J (E0 = {e0:.6} J, relative {:e}; largest |T|, |U| {scale:.1} J, relative {:e}); \
             | |q| - 1 | max {qdrift:e}; joints up to {dmax:.3} m; omega at 10 s {w_end:?}",
            drift / e0.abs(),
            drift / scale
        );
        qdrift_all = qdrift_all.max(qdrift);
        if gravity == 0.0 {
            measure("tumbling_energy_rel_g0", drift / e0.abs());
            assert!(drift / e0 < 1e-9, "relative drift {:e}", drift / e0);
        } else {
            measure("tumbling_energy_rel_g9_81", drift / scale);
            assert!(drift / scale < 1e-9, "relative drift {:e}", drift / scale);
        }
        assert!(qdrift < 1e-9, "quaternion norm drift {qdrift:e}");
    }
    measure("tumbling_quat_norm_drift", qdrift_all);
}

#[test]
fn with_damping_energy_never_rises() {
    // Damping on all nine speeds, u = 0 (no joint forces either), gravity on: E = T + U must
    // not rise over any RK4 step (the power balance says dE/dt = -dissipation <= 0). Also with
    // damping on one group of speeds only.
    let full = Params3 { damping: [0.3, 0.2, 0.4, 0.01, 0.02, 0.015, 0.5, 0.3, 0.4], ..tumbling_params(9.81) };
    let groups: [[f64; 9]; 3] = [
        [0.3, 0.2, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.01, 0.02, 0.015, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.3, 0.4],
    ];
    let mut worst_all = f64::NEG_INFINITY;
    for damping in core::iter::once(full.damping).chain(groups) {
        let plant = Plant3 { params: Params3 { damping, ..full }, wall: Plane::NONE };
        let mut x = tumbling_state();
        let e0 = plant.energy(&x);
        let mut e = e0;
        let mut worst_rise = f64::NEG_INFINITY;
        for _ in 0..30_000 {
            x = rk4(&plant, &x, &Input3::default(), false, 1e-4);
            let en = plant.energy(&x);
            worst_rise = worst_rise.max(en - e);
            e = en;
        }
        eprintln!("damping {damping:?}: largest step change of E {worst_rise:e} J, E {e0:.6} -> {e:.6} J");
        assert!(worst_rise <= 0.0, "energy rose by {worst_rise:e} J");
        assert!(e < e0);
        worst_all = worst_all.max(worst_rise);
    }
    // the largest (closest to 0) per-step change of E over the four runs, J
    measure("damping_largest_step_change_J", worst_all);
}

#[test]
fn an_undamped_spring_plane_conserves_energy_plus_wall_energy() {
    // A bilateral (adhesive) tilted plane, Kelvin-Voigt and Hunt-Crossley with no damping and no
    // friction, in contact throughout: the wall's force has the potential wall_energy, so
    // energy + wall_energy is conserved (RK4 at 1e-4 s for 2 s, the vehicle tumbling).
    let params = tumbling_params(9.81);
    let x0 = tumbling_state();
    let normal = Vector3::new(-0.8, 0.3, 0.52).normalize();
    for law in [
        ContactLaw::KelvinVoigt { stiffness: 400.0, damping: 0.0 },
        ContactLaw::HuntCrossley { stiffness: 2e4, damping: 0.0, exponent: 1.5 },
    ] {
        let probe = Plant3 { params, wall: Plane::NONE };
        let (oe, _) = probe.effector(&x0);
        let wall = Plane {
            point: oe + normal * 0.005,
            normal,
            velocity: Vector3::zeros(),
            law,
            unilateral: false,
            friction: Friction::NONE,
        };
        let plant = Plant3 { params, wall };
        assert!(plant.contact_mode(&x0));
        let total = |x: &State3| plant.energy(x) + plant.wall_energy(x, true);
        let e0 = total(&x0);
        let mut x = x0;
        let (mut drift, mut wmax): (f64, f64) = (0.0, 0.0);
        for _ in 0..20_000 {
            x = rk4(&plant, &x, &Input3::default(), true, 1e-4);
            drift = drift.max((total(&x) - e0).abs());
            wmax = wmax.max(plant.wall_energy(&x, true));
        }
        eprintln!("{law:?}: |E + E_wall - E0| max {drift:e} J (E0 = {e0:.6} J, wall energy up to {wmax:.4} J)");
        let name = match law {
            ContactLaw::KelvinVoigt { .. } => "spring_plane_drift_J.kelvin_voigt",
            ContactLaw::HuntCrossley { .. } => "spring_plane_drift_J.hunt_crossley",
            ContactLaw::None => unreachable!(),
        };
        measure(name, drift);
        assert!(wmax > 1e-3, "the wall must store energy in this test");
        assert!(drift < 1e-9 * e0.abs(), "drift {drift:e}");
        assert_eq!(plant.wall_energy(&x, false), 0.0);
    }
}
