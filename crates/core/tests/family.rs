//! The plant-family seam (`aeroarm_core::family`) checked against the plants' own physics and
//! against the other family, never against a copy of its formulas:
//! - the effector velocity each family reports is the time derivative of the effector position
//!   along the plant's own state derivative (central differences, second order);
//! - the contact frame's penetration and rate are the plants' (planar: the scalar `x_e - x_bar`
//!   path; 3-D: the plane's);
//! - a planar state and its 3-D embedding (`spatial::from_planar`) have the same contact frame
//!   in the common embedding (planar (x, y) = 3-D (x, 0, z));
//! - the default `Family::clamp` agrees with each family's own clamping; names match dimensions.

use aeroarm_core::contact::{ContactLaw, Friction, Wall};
use aeroarm_core::family::{Family, Planar, Spatial};
use aeroarm_core::params::{ActuatorLimits, PlantParams};
use aeroarm_core::planar::plant::{ModelKind, Plant};
use aeroarm_core::planar::{idx, Input, State};
use aeroarm_core::spatial::model::Plant3;
use aeroarm_core::spatial::{from_planar, ActuatorLimits3, Input3, Params3, Plane, State3};
use nalgebra::Vector3;

fn wall_law() -> ContactLaw {
    ContactLaw::KelvinVoigt { stiffness: 2000.0, damping: 20.0 }
}

fn planar_plant() -> Plant {
    let wall = Wall { x: 1.1, velocity: 0.05, law: wall_law(), unilateral: true, friction: Friction::NONE };
    Plant { model: ModelKind::Full, params: PlantParams::TABLE_I, wall }
}

fn planar_state() -> State {
    let mut s = State::zeros();
    s[idx::X] = 0.7;
    s[idx::Y] = 1.2;
    s[idx::THETA] = 0.3;
    s[idx::D_M] = 0.04;
    s[idx::D_E] = 0.25;
    for (i, v) in [0.3, -0.2, 0.8, 0.15, -0.4].iter().enumerate() {
        s[idx::RATE + i] = *v;
    }
    s
}

fn spatial_plant() -> Plant3 {
    let n = Vector3::new(-0.9, 0.3, 0.2).normalize();
    let wall = Plane {
        point: Vector3::new(1.0, 0.1, 0.9),
        normal: n,
        velocity: Vector3::new(0.02, -0.01, 0.0),
        law: wall_law(),
        unilateral: true,
        friction: Friction::NONE,
    };
    Plant3 { params: Params3::TABLE_I, wall }
}

/// The effector velocity a family reports against the central difference of its position along
/// the plant's derivative: `(p(x + eps f) - p(x - eps f)) / (2 eps)`.
fn velocity_is_position_rate<F: Family>(plant: &F::Plant<ContactLaw>, x: &F::State, u: &F::Input)
where
    F::State:
        core::ops::Add<Output = F::State> + core::ops::Sub<Output = F::State> + core::ops::Mul<f64, Output = F::State>,
{
    let solver = F::solver(plant);
    let f = F::derivative(plant, &solver, x, u, false, None);
    let eps = 1e-6;
    let (p_plus, _) = F::effector(plant, &(*x + f * eps));
    let (p_minus, _) = F::effector(plant, &(*x - f * eps));
    let fd = (p_plus - p_minus) / (2.0 * eps);
    let (_, v) = F::effector(plant, x);
    assert!((fd - v).norm() < 1e-7 * (1.0 + v.norm()), "{}: finite difference {fd:?} vs velocity {v:?}", F::NAME);
}

#[test]
fn effector_velocity_is_the_rate_of_the_effector_position() {
    let u = Input { thrust: 20.0, flap: 0.4, f_m: 1.0, f_e: -0.5 };
    velocity_is_position_rate::<Planar>(&planar_plant(), &planar_state(), &u);
    let x3 = from_planar(&planar_state());
    let mut x3 = x3;
    x3[aeroarm_core::spatial::idx3::V + 1] = 0.25; // out of the plane
    x3[aeroarm_core::spatial::idx3::OMEGA] = 0.3;
    x3[aeroarm_core::spatial::idx3::JOINT_RATES + 1] = -0.2;
    let u3 = Input3::from_array([20.0, 0.4, -0.3, 0.05, 1.0, 0.2, -0.5]);
    velocity_is_position_rate::<Spatial>(&spatial_plant(), &x3, &u3);
}

#[test]
fn contact_frame_reads_the_plants_penetration() {
    let (p, x) = (planar_plant(), planar_state());
    let frame = Planar::contact_frame(&p, &x);
    let (d, dd) = p.penetration(&x);
    assert!((frame.penetration() - d).abs() < 1e-14, "{} vs {d}", frame.penetration());
    assert!((frame.penetration_rate() - dd).abs() < 1e-13, "{} vs {dd}", frame.penetration_rate());
    assert_eq!(frame.normal, Vector3::new(-1.0, 0.0, 0.0));
    // planar motion has no out-of-plane component
    assert_eq!((frame.effector.y, frame.velocity.y), (0.0, 0.0));

    let p3 = spatial_plant();
    let mut x3 = from_planar(&x);
    x3[aeroarm_core::spatial::idx3::V + 1] = 0.25;
    let f3 = Spatial::contact_frame(&p3, &x3);
    let (d3, dd3) = p3.penetration(&x3);
    assert!((f3.penetration() - d3).abs() < 1e-14);
    assert!((f3.penetration_rate() - dd3).abs() < 1e-13);
    // the tangential velocity is orthogonal to the normal
    assert!(f3.tangential_velocity().dot(&f3.normal).abs() < 1e-14);
    assert!(f3.tangential_velocity().norm() > 0.1);
}

#[test]
fn a_planar_state_and_its_3d_embedding_share_their_contact_frame() {
    let (p, x) = (planar_plant(), planar_state());
    let p3 = Plant3 { params: Params3::from_planar(&p.params, [0.02, 0.03]), wall: Plane::from_planar(&p.wall) };
    let x3: State3 = from_planar(&x);
    let (a, b) = (Planar::contact_frame(&p, &x), Spatial::contact_frame(&p3, &x3));
    assert!((a.effector - b.effector).norm() < 1e-12, "{:?} vs {:?}", a.effector, b.effector);
    assert!((a.velocity - b.velocity).norm() < 1e-12, "{:?} vs {:?}", a.velocity, b.velocity);
    assert_eq!(a.normal, b.normal);
    assert!((a.penetration() - b.penetration()).abs() < 1e-12);
    assert!((a.penetration_rate() - b.penetration_rate()).abs() < 1e-12);
    assert_eq!(Planar::contact_mode(&p, &x), Spatial::contact_mode(&p3, &x3));
    // no wall: NaN normal, no contact
    let free = Plant { wall: Wall::NONE, ..p };
    assert!(Planar::wall(&free).is_none() && Planar::contact_frame(&free, &x).normal.x.is_nan());
    assert!(!Planar::contact_mode(&free, &x));
}

#[test]
fn default_clamp_agrees_with_each_familys_clamping() {
    let lim = ActuatorLimits::TABLE_I;
    let u = Input { thrust: 40.0, flap: -5.0, f_m: 2.0, f_e: -9.0 };
    let mut out = aeroarm_core::control::ControlOutput::from_command(u);
    out.clamp_to(&lim);
    assert_eq!(Planar::clamp(&lim, &u), (out.input, out.saturated));
    assert_eq!(out.saturated, [true, true, false, true]);

    let lim3 = ActuatorLimits3::TABLE_I;
    let u3 = Input3::from_array([-1.0, 0.5, 4.0, 0.9, -8.0, 1.0, 7.5]);
    let (c3, s3) = Spatial::clamp(&lim3, &u3);
    assert_eq!((c3, s3), lim3.clamp(&u3));
    assert_eq!(s3, [true, false, true, true, true, false, true]);
}

#[test]
fn names_list_one_entry_per_dimension() {
    assert_eq!(Planar::STATE_NAMES.len(), 10);
    assert_eq!(Planar::INPUT_NAMES.len(), Input::default().to_array().len());
    assert_eq!(Spatial::STATE_NAMES.len(), aeroarm_core::spatial::idx3::N);
    assert_eq!(Spatial::INPUT_NAMES.len(), Input3::default().to_array().len());
    // the names follow the index tables
    assert_eq!(Planar::STATE_NAMES[idx::RATE + idx::D_E], "d_e_dot");
    assert_eq!(Spatial::STATE_NAMES[aeroarm_core::spatial::idx3::D_L], "d_l");
    assert_eq!(Spatial::STATE_NAMES[aeroarm_core::spatial::idx3::OMEGA + 2], "omega_z");
}
