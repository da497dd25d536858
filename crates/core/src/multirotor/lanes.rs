//! The multirotor plant on `L` lanes: [`PlantMr::derivative`] and [`PlantMr::guard`] of `L`
//! independent trajectories at once, each with its own numbers (joint origins and axes,
//! inertias, damping, gravity, rotor table, effector point, wall, inputs, loads and contact
//! mode), in structure-of-arrays form ([`crate::lanes::F64s`]).
//!
//! **The scalar plant's formulas, not a copy of them.** The derivative is
//! `super::model::derivative_of` and the forward dynamics [`crate::multibody::Tree`]'s (the
//! local pass, ABA's passes, the base's Cholesky solve), written once over the algorithms'
//! scalar and instantiated here for lanes; the wall's penetration and friction are the 3-D
//! lanes' plane (`spatial::model::PlaneOf`), the Kelvin-Voigt force and guard
//! [`crate::contact::WallLawLanes`]'s. What the lanes share is the tree's structure (size,
//! order, parents, joint kinds, the axis and origin shortcuts), the rotor count and the
//! effector's body: one URDF per batch; a plant of another structure is refused ([`PlantLanesMr::set`]
//! returns `false`) and runs on the scalar path. The scalar code's branches are lane masks: the
//! wall (in contact or not, friction), the loads, the contact force's zero shortcut, the motor
//! lag, the base solve's non-positive-definite NaN. So a lane's derivative and guard are the
//! scalar ones, bits included (tested on random states, trees, walls, loads and modes in
//! `tests`), which makes a batched RK4 step the scalar step.
//!
//! The lanes take the plants [`supports`] accepts: the shipped Kelvin-Voigt law or no wall.

#![allow(clippy::needless_range_loop)] // lanes and state rows are indexed in lockstep

use super::model::{body_state_of, derivative_of, select3, PlantMr, RotorsOf};
use super::{idx, INPUTS, MAX_ROTORS};
use crate::contact::{ContactLaw, WallLawLanes};
use crate::lanes::{m, F64s, LanePlant, Mask, RealMask, VMask, Vf64};
use crate::multibody::{Inertia, JointVector, Multibody, Transform, Tree, MAX_BODIES, MAX_JOINTS};
use crate::spatial::model::PlaneOf;
use nalgebra::{Matrix6, SMatrix, SVector, Vector3, Vector6};

type F<const L: usize> = F64s<L>;

/// The per-lane numbers of `L` multirotor plants of one tree structure.
#[derive(Clone, Copy, Debug)]
pub struct PlantLanesMr<const L: usize> {
    /// The batch's structure (the first plant's tree; its numbers are not read): `None` until
    /// a plant is set.
    mb: Option<Multibody>,
    origin: [Transform<F<L>>; MAX_JOINTS],
    axis: [Vector3<F<L>>; MAX_JOINTS],
    inertia: [Inertia<F<L>>; MAX_BODIES],
    inertia6: [Matrix6<F<L>>; MAX_BODIES],
    damping: JointVector<F<L>>,
    gravity: Vector3<F<L>>,
    rotors: RotorsOf<F<L>>,
    effector_body: usize,
    placement: Transform<F<L>>,
    offset: Vector3<F<L>>,
    point: [F<L>; 3],
    normal: [F<L>; 3],
    velocity: [F<L>; 3],
    /// the plane's contact law and friction
    law: WallLawLanes<L>,
}

impl<const L: usize> Default for PlantLanesMr<L> {
    fn default() -> Self {
        let z = F::splat(0.0);
        let zero_inertia = Inertia { mass: z, com: Vector3::zeros(), inertia: SMatrix::zeros() };
        Self {
            mb: None,
            origin: [Transform::eye(); MAX_JOINTS],
            axis: [Vector3::zeros(); MAX_JOINTS],
            inertia: [zero_inertia; MAX_BODIES],
            inertia6: [Matrix6::zeros(); MAX_BODIES],
            damping: JointVector::zeros(),
            gravity: Vector3::zeros(),
            rotors: RotorsOf {
                unit: [Vector6::zeros(); MAX_ROTORS],
                time_constant: [z; MAX_ROTORS],
                lag: [Mask::splat(false); MAX_ROTORS],
                count: 0,
            },
            effector_body: 0,
            placement: Transform::eye(),
            offset: Vector3::zeros(),
            point: [F::splat(f64::INFINITY), z, z],
            normal: [F::splat(-1.0), z, z],
            velocity: [z; 3],
            law: WallLawLanes::ideal(),
        }
    }
}

/// Whether the lanes take `plant`: its wall is Kelvin-Voigt or none.
pub fn supports(plant: &PlantMr<ContactLaw>) -> bool {
    matches!(plant.wall.law, ContactLaw::KelvinVoigt { .. } | ContactLaw::None)
}

/// Lane `i` of `dst` takes `src`, entry by entry.
#[inline]
fn put<const L: usize, const R: usize, const C: usize>(
    dst: &mut SMatrix<F<L>, R, C>,
    i: usize,
    src: &SMatrix<f64, R, C>,
) {
    for (d, s) in dst.iter_mut().zip(src.iter()) {
        d.0[i] = *s;
    }
}

/// The inputs of one evaluation on every lane, besides the state.
#[derive(Clone, Copy, Debug)]
pub struct HeldLanesMr<const L: usize> {
    /// `[T_1 .. T_8, tau_1 .. tau_8]` held.
    pub u: [F<L>; INPUTS],
    /// External force on the base at its origin \[N\], inertial (zero without loads).
    pub base: [F<L>; 3],
    /// External force at the effector point \[N\], inertial (zero without loads).
    pub effector: [F<L>; 3],
    /// Lanes whose run has loads (the scalar path's `Some`).
    pub loaded: Mask<L>,
    /// Contact mode of each lane.
    pub in_contact: Mask<L>,
}

impl<const L: usize> Default for HeldLanesMr<L> {
    fn default() -> Self {
        let z = F::splat(0.0);
        Self {
            u: [z; INPUTS],
            base: [z; 3],
            effector: [z; 3],
            loaded: Mask::splat(false),
            in_contact: Mask::splat(false),
        }
    }
}

impl<const L: usize> PlantLanesMr<L> {
    /// Put `plant` on lane `i`; `false` (the lane unchanged) when the lanes do not take it
    /// ([`supports`]) or its tree, rotor count or effector body differ from the batch's (the
    /// first plant set).
    pub fn set(&mut self, i: usize, plant: &PlantMr<ContactLaw>) -> bool {
        if !supports(plant) {
            return false;
        }
        let p = &plant.params;
        match &self.mb {
            Some(mb) => {
                if !(mb.same_structure(&p.body)
                    && self.rotors.count == p.rotor_count
                    && self.effector_body == p.effector.body)
                {
                    return false;
                }
            }
            None => {
                self.mb = Some(p.body);
                self.rotors.count = p.rotor_count;
                self.effector_body = p.effector.body;
            }
        }
        let t = p.body.tree();
        for j in 0..MAX_JOINTS {
            put(&mut self.origin[j].rotation, i, &t.origin[j].rotation);
            put(&mut self.origin[j].translation, i, &t.origin[j].translation);
            put(&mut self.axis[j], i, &t.axis[j]);
        }
        for b in 0..MAX_BODIES {
            let (d, s) = (&mut self.inertia[b], &t.inertia[b]);
            d.mass.0[i] = s.mass;
            put(&mut d.com, i, &s.com);
            put(&mut d.inertia, i, &s.inertia);
            put(&mut self.inertia6[b], i, &t.inertia6[b]);
        }
        put(&mut self.damping, i, t.damping);
        put(&mut self.gravity, i, t.gravity);
        let r = RotorsOf::of(&p.rotors, p.rotor_count);
        for k in 0..MAX_ROTORS {
            put(&mut self.rotors.unit[k], i, &r.unit[k]);
            self.rotors.time_constant[k].0[i] = r.time_constant[k];
            self.rotors.lag[k].0[i] = r.lag[k];
        }
        put(&mut self.placement.rotation, i, &p.effector.placement.rotation);
        put(&mut self.placement.translation, i, &p.effector.placement.translation);
        put(&mut self.offset, i, &p.effector_offset);
        let w = &plant.wall;
        for j in 0..3 {
            self.point[j].0[i] = w.point[j];
            self.normal[j].0[i] = w.normal[j];
            self.velocity[j].0[i] = w.velocity[j];
        }
        self.law.set(i, w.law, w.exists(), w.unilateral, &w.friction);
        true
    }

    /// The lanes' trees: the batch's structure with the lanes' numbers.
    #[inline(always)]
    fn tree<'a>(&'a self, mb: &'a Multibody) -> Tree<'a, F<L>> {
        Tree {
            mb,
            origin: &self.origin,
            axis: &self.axis,
            inertia: &self.inertia,
            inertia6: &self.inertia6,
            damping: &self.damping,
            gravity: &self.gravity,
        }
    }

    /// The plane.
    #[inline(always)]
    fn plane(&self) -> PlaneOf<F<L>> {
        PlaneOf {
            point: self.point,
            normal: self.normal,
            velocity: self.velocity,
            viscous: self.law.viscous,
            coulomb: self.law.coulomb,
            inv_scale: self.law.inv_velocity_scale,
            coulomb_on: self.law.coulomb_on,
        }
    }

    /// The wall's force on the effector at `p` \[m\], `v` \[m/s\] (inertial) on the lanes that
    /// `touch` it: [`PlantMr`]'s `wall_force` (the Kelvin-Voigt branch along the normal, plus
    /// friction where the wall has it).
    #[inline(always)]
    fn wall_force(&self, p: &Vector3<F<L>>, v: &Vector3<F<L>>, touch: Mask<L>) -> Vector3<F<L>> {
        let plane = self.plane();
        let ve = [v[0], v[1], v[2]];
        let (d, dd) = plane.penetration([p[0], p[1], p[2]], ve);
        let f_c = self.law.normal_force::<F<L>>(d, dd);
        let n = &self.normal;
        let with_normal = Vector3::new(n[0] * f_c, n[1] * f_c, n[2] * f_c);
        let friction = self.law.friction;
        if friction.and(touch).any() {
            let f = plane.friction(f_c, ve);
            select3(friction, &(with_normal + Vector3::new(f[0], f[1], f[2])), &with_normal)
        } else {
            with_normal
        }
    }
}

#[inline(always)]
fn state_of<V: Vf64<L>, const L: usize>(x: &[V; idx::N]) -> SVector<F<L>, { idx::N }> {
    let mut s = SVector::<F<L>, { idx::N }>::zeros();
    for k in 0..idx::N {
        s[k] = F64s(x[k].to_array());
    }
    s
}

impl<const L: usize> LanePlant<L, { idx::N }> for PlantLanesMr<L> {
    type Held = HeldLanesMr<L>;
    type HeldV<V: Vf64<L>> = HeldLanesMr<L>;
    #[inline(always)]
    fn load<V: Vf64<L>>(held: &HeldLanesMr<L>) -> HeldLanesMr<L> {
        *held
    }
    #[inline(always)]
    fn in_contact<V: Vf64<L>>(held: &HeldLanesMr<L>) -> V::Mask {
        m(held.in_contact)
    }
    /// The state derivative of every lane: [`PlantMr::derivative`] with the lane's input, loads
    /// (zero for `None`) and contact mode, bit for bit.
    #[inline(always)]
    fn derivative<V: Vf64<L>>(&self, x: &[V; idx::N], held: &HeldLanesMr<L>) -> [V; idx::N] {
        let zero = V::splat(0.0);
        let Some(mb) = &self.mb else { return [zero; idx::N] };
        let xs = state_of(x);
        let touch = held.in_contact.and(self.law.wall);
        let loads = held.loaded.any().then_some((&held.base, &held.effector, held.loaded));
        let effector = (self.effector_body, &self.placement, &self.offset);
        let d = derivative_of(&self.tree(mb), &self.rotors, effector, &xs, &held.u, touch, loads, |p, v| {
            self.wall_force(p, v, touch)
        });
        let mut out = [zero; idx::N];
        for k in 0..idx::N {
            out[k] = V::from_array(d[k].0);
        }
        out
    }

    /// The contact guard of every lane: [`PlantMr::guard`] bit for bit (1 without a wall; the
    /// indicator in contact, minus it out of contact).
    #[inline(always)]
    fn guard<V: Vf64<L>>(&self, x: &[V; idx::N], in_contact: V::Mask) -> V {
        let Some(mb) = &self.mb else { return V::splat(1.0) };
        let s = body_state_of(&state_of(x));
        let (p, v) = self.tree(mb).point_state(&s, self.effector_body, &self.placement, &self.offset);
        let (d, dd) = self.plane().penetration([p[0], p[1], p[2]], [v[0], v[1], v[2]]);
        let g = self.law.guard::<F<L>>(Mask(in_contact.to_array()), d, dd);
        V::from_array(g.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::Friction;
    use crate::multibody::{Frame, JointKind, JointSpec, TreeBuilder};
    use crate::multirotor::model::ParamsMr;
    use crate::multirotor::rotors::Layout;
    use crate::multirotor::{state_from, LoadsMr, StateMr};
    use crate::params::Range;
    use crate::spatial::Plane;
    use nalgebra::Matrix3;
    use proptest::prelude::*;

    const L: usize = 4;

    /// A base and five links, one structure for every lane (a branch; revolute, continuous and
    /// prismatic joints; coordinate and skewed axes; origins with and without rotation), with
    /// the lane's masses, centres of mass, origins and skewed axis (`k` scales them).
    fn tree(k: [f64; 3]) -> Multibody {
        let inertia = |m: f64, c: [f64; 3]| Inertia {
            mass: m,
            com: Vector3::from(c),
            inertia: Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.015 + 0.01 * k[2])) * m,
        };
        let mut t = TreeBuilder::new();
        let base = t.add_link(Some(inertia(1.5 + k[0], [0.01 * k[1], 0.0, -0.02]))).unwrap();
        let mut links = [0; 5];
        for (i, l) in links.iter_mut().enumerate() {
            let m = 0.05 + 0.05 * i as f64 * (1.0 + k[1]);
            *l = t.add_link(Some(inertia(m, [0.03, -0.01 * k[2], 0.02 + 0.01 * k[0]]))).unwrap();
        }
        let turned = Transform::from_xyz_rpy(Vector3::new(0.0, 0.02, -0.1 * k[0]), Vector3::new(0.3, -0.2 * k[1], 0.1));
        let plain = Transform::from_translation(Vector3::new(0.1 + 0.05 * k[2], 0.0, -0.01));
        let joints = [
            (base, links[0], JointKind::Revolute, turned, Vector3::z()),
            (links[0], links[1], JointKind::Continuous, plain, Vector3::x()),
            (links[1], links[2], JointKind::Prismatic, turned, Vector3::y()),
            (links[0], links[3], JointKind::Revolute, plain, Vector3::y()),
            (links[3], links[4], JointKind::Revolute, turned, Vector3::new(0.2, -0.5 + k[1], 1.0)),
        ];
        for (i, (p, c, kind, o, axis)) in joints.into_iter().enumerate() {
            let spec = JointSpec { damping: 0.05 * i as f64 * k[2], ..JointSpec::new(kind, o, axis) };
            t.add_joint(p, c, spec).unwrap();
        }
        t.build().unwrap()
    }

    fn params(k: [f64; 3], lag: bool) -> ParamsMr {
        let mut body = tree(k);
        body.gravity = Vector3::new(0.1 * k[0], -0.2 * k[1], -9.81);
        let thrust = Range::new(0.0, 12.0);
        ParamsMr {
            body,
            rotors: Layout::HexX.rotors(0.2 + 0.05 * k[2], 0.016, thrust, if lag { 0.02 + 0.01 * k[0] } else { 0.0 }),
            rotor_count: 6,
            effector: Frame { body: 5, placement: Transform::from_translation(Vector3::new(0.05, 0.0, -0.02)) },
            effector_offset: Vector3::new(0.0, 0.01 * k[1], 0.1),
            efforts: [Range::new(-1.0, 1.0); super::super::MAX_JOINTS],
        }
    }

    fn lanes_of(xs: &[StateMr; L]) -> [F<L>; idx::N] {
        core::array::from_fn(|k| F64s(core::array::from_fn(|i| xs[i][k])))
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]
        /// Random states (attitudes of any size, a stored quaternion off unit norm), lanes'
        /// numbers, planes of any orientation with the effector in front of or inside them,
        /// Kelvin-Voigt or no wall, unilateral or adhesive, three friction laws, loads or none,
        /// the motor lag or not, either mode.
        #[test]
        fn every_lane_is_the_scalar_multirotor_bit_for_bit(
            quat in proptest::array::uniform4(proptest::array::uniform4(-1.0f64..1.0)),
            pos in proptest::array::uniform4(proptest::array::uniform3(-1.0f64..1.0)),
            joints in proptest::array::uniform4(proptest::array::uniform5(-1.5f64..1.5)),
            rates in proptest::array::uniform4(proptest::array::uniform11(-2.0f64..2.0)),
            thrusts in proptest::array::uniform4(proptest::array::uniform6(0.0f64..10.0)),
            efforts in proptest::array::uniform4(proptest::array::uniform5(-1.0f64..1.0)),
            wind in proptest::array::uniform4(proptest::array::uniform6(-10.0f64..10.0)),
            ks in proptest::array::uniform4(proptest::array::uniform3(0.0f64..1.0)),
            normal in proptest::array::uniform4(proptest::array::uniform3(-1.0f64..1.0)),
            flags in proptest::array::uniform4(0u8..128),
            depth in proptest::array::uniform4(-0.01f64..0.02),
        ) {
            let mut pl = PlantLanesMr::<L>::default();
            let mut plants = [PlantMr { params: params([0.0; 3], false), wall: Plane::NONE }; L];
            let mut xs = [StateMr::zeros(); L];
            let mut held = HeldLanesMr::<L>::default();
            let mut loads = [None; L];
            for i in 0..L {
                let f = flags[i];
                let q = quat[i];
                let q = if q.iter().map(|c| c * c).sum::<f64>() < 1e-3 { [1.0, 0.0, 0.0, 0.0] } else { q };
                let r = &rates[i];
                let mut x = state_from(pos[i], [0.0; 3], &joints[i], [r[0], r[1], r[2]], [r[3], r[4], r[5]], &r[6..]);
                for k in 0..4 {
                    x[idx::QUAT + k] = q[k];
                }
                for k in 0..6 {
                    x[idx::THRUST + k] = thrusts[i][k] * 0.9 + 0.3;
                }
                let friction = match f & 3 {
                    0 => Friction::NONE,
                    1 => Friction { viscous: 0.7, coulomb: 0.0, velocity_scale: 0.05 },
                    _ => Friction { viscous: 0.3, coulomb: 0.4, velocity_scale: 0.02 },
                };
                let k = if f & 4 == 0 { 800.0 + 100.0 * i as f64 } else { 0.0 };
                let law = if k > 0.0 { ContactLaw::KelvinVoigt { stiffness: k, damping: 10.0 } } else { ContactLaw::None };
                let n = Vector3::from(normal[i]);
                let n = if n.norm() < 1e-3 { Vector3::new(-1.0, 0.0, 0.0) } else { n.normalize() };
                let mut plant = PlantMr {
                    params: params(ks[i], f & 64 != 0),
                    wall: Plane { point: Vector3::zeros(), normal: n, velocity: Vector3::new(0.01, -0.02, 0.005), law, unilateral: f & 8 == 0, friction },
                };
                // the plane through the effector, moved so the effector is `depth` into it
                let (oe, _) = plant.effector(&x);
                plant.wall.point = oe + n * depth[i];
                plants[i] = plant;
                xs[i] = x;
                prop_assert!(pl.set(i, &plants[i]));
                let l = (f & 16 != 0).then_some(LoadsMr {
                    base: [wind[i][0], wind[i][1], wind[i][2]],
                    effector: [wind[i][3], wind[i][4], wind[i][5]],
                });
                loads[i] = l;
                let lo = l.unwrap_or_default();
                for j in 0..3 {
                    held.base[j].0[i] = lo.base[j];
                    held.effector[j].0[i] = lo.effector[j];
                }
                held.loaded.0[i] = l.is_some();
                for j in 0..6 {
                    held.u[j].0[i] = thrusts[i][j];
                }
                for j in 0..5 {
                    held.u[MAX_ROTORS + j].0[i] = efforts[i][j];
                }
                held.in_contact.0[i] = f & 32 != 0 && k > 0.0;
            }
            let xl = lanes_of(&xs);
            let d = pl.derivative::<F64s<L>>(&xl, &held);
            let g = pl.guard::<F64s<L>>(&xl, held.in_contact);
            for i in 0..L {
                let u: [f64; INPUTS] = core::array::from_fn(|k| held.u[k].0[i]);
                let want = plants[i].derivative(&xs[i], &u, held.in_contact.0[i], loads[i].as_ref());
                for k in 0..idx::N {
                    prop_assert_eq!(d[k].0[i].to_bits(), want[k].to_bits(), "lane {} row {}: {} vs {}", i, k, d[k].0[i], want[k]);
                }
                let gw = plants[i].guard(&xs[i], held.in_contact.0[i]);
                prop_assert_eq!(g.0[i].to_bits(), gw.to_bits(), "guard lane {}", i);
            }
        }
    }

    #[test]
    fn the_lanes_take_one_structure_and_kelvin_voigt_or_no_wall() {
        let kv = Plane { law: ContactLaw::KelvinVoigt { stiffness: 1e3, damping: 10.0 }, ..Plane::NONE };
        let p = params([0.2; 3], true);
        let mut pl = PlantLanesMr::<2>::default();
        assert!(pl.set(0, &PlantMr { params: p, wall: kv }));
        assert!(pl.set(1, &PlantMr { params: params([0.7; 3], false), wall: Plane::NONE }));
        let hc = Plane { law: ContactLaw::HuntCrossley { stiffness: 1e3, damping: 1.0, exponent: 1.5 }, ..kv };
        assert!(!pl.set(1, &PlantMr { params: p, wall: hc }));
        // another structure (a quadrotor's rotor count; a tree without its branch) is refused
        assert!(!pl.set(1, &PlantMr { params: ParamsMr { rotor_count: 4, ..p }, wall: kv }));
        let mut t = TreeBuilder::new();
        let b = t.add_link(Some(*p.body.body_inertia(0))).unwrap();
        let c = t.add_link(Some(*p.body.body_inertia(1))).unwrap();
        t.add_joint(b, c, JointSpec::new(JointKind::Revolute, Transform::identity(), Vector3::z())).unwrap();
        let small = ParamsMr { body: t.build().unwrap(), effector: Frame { body: 1, ..p.effector }, ..p };
        assert!(!pl.set(1, &PlantMr { params: small, wall: kv }));
    }
}
