//! The 3-D plant on `L` lanes: [`Plant3::derivative`] and [`Plant3::guard`] of `L` independent
//! trajectories at once, each with its own parameters, plane, input, loads and contact mode, in
//! structure-of-arrays form ([`crate::lanes::F64s`], or a register type of `aeroarm_sim::batch`).
//!
//! **The scalar plant's formulas, not a copy of them.** The kinematics, the structured solve, the
//! plane's penetration and friction and the quaternion rate are the functions
//! [`Plant3::derivative`] runs (`spatial::model`'s `Kin`, `structured_accelerations`, `PlaneOf`,
//! `derivative_of`), written once over the scalar trait [`Real`] and instantiated here for lane
//! vectors; the Kelvin-Voigt force and indicator are [`crate::contact::kelvin_voigt_of`] and
//! [`crate::contact::kelvin_voigt_indicator_of`]. What is this module's own is the control flow:
//! the scalar code's branches (in contact, a missing wall, friction, unilateral) become lane
//! masks. So a lane's derivative and guard are the scalar ones, bits included (tested on random
//! states, attitudes, walls of any orientation, loads and modes in `tests`), which makes a
//! batched RK4 step the scalar step.
//!
//! The lanes take the plants [`supports`] accepts: the structured solve's parameters and the
//! shipped Kelvin-Voigt law or no wall. Others (Hunt-Crossley's `pow`, a law of your own, masses
//! outside the structured solve's range) stay on the scalar path.

use super::model::{add3, derivative_of, scale3, structured_accelerations, Consts3, Kin, PlaneOf, Plant3};
use crate::contact::ContactLaw;
use crate::contact::WallLawLanes;
use crate::lanes::{m, v, F64s, LanePlant, Mask, Real, RealMask, Vf64};

type F<const L: usize> = F64s<L>;

/// The per-lane constants of `L` 3-D plants: parameters (with the structured solve's
/// reciprocals) and the plane, one lane each.
#[derive(Clone, Copy, Debug)]
pub struct PlantLanes3<const L: usize> {
    consts: Consts3<F<L>>,
    point: [F<L>; 3],
    normal: [F<L>; 3],
    velocity: [F<L>; 3],
    /// the plane's contact law and friction
    law: WallLawLanes<L>,
}

/// The inputs of one evaluation on every lane, besides the state.
#[derive(Clone, Copy, Debug)]
pub struct HeldLanes3<const L: usize> {
    /// [`super::Input3::to_array`] `[T, F_x, F_y, tau_z, f_m, f_l, f_e]` held.
    pub u: [F<L>; 7],
    /// External force at p \[N\], inertial (zero without loads).
    pub uav: [F<L>; 3],
    /// External force at O_e \[N\], inertial (zero without loads).
    pub effector: [F<L>; 3],
    /// Contact mode of each lane.
    pub in_contact: Mask<L>,
}

impl<const L: usize> Default for HeldLanes3<L> {
    fn default() -> Self {
        let z = F::splat(0.0);
        Self { u: [z; 7], uav: [z; 3], effector: [z; 3], in_contact: Mask::splat(false) }
    }
}

impl<const L: usize> Default for PlantLanes3<L> {
    fn default() -> Self {
        let lanes = |c: &Consts3| Consts3 {
            r: F::splat(c.r),
            h: F::splat(c.h),
            c: F::splat(c.c),
            uav_mass: F::splat(c.uav_mass),
            link_mass: F::splat(c.link_mass),
            effector_mass: F::splat(c.effector_mass),
            gravity: F::splat(c.gravity),
            jr: c.jr.map(F::splat),
            damping: c.damping.map(F::splat),
            inv_e: F::splat(c.inv_e),
            inv_m: F::splat(c.inv_m),
            inv_me: F::splat(c.inv_me),
            inv_ma: F::splat(c.inv_ma),
            mu: F::splat(c.mu),
            nu: F::splat(c.nu),
        };
        let z = F::splat(0.0);
        Self {
            consts: lanes(&Consts3::of(&super::Params3::TABLE_I)),
            point: [F::splat(f64::INFINITY), z, z],
            normal: [F::splat(-1.0), z, z],
            velocity: [z; 3],
            law: WallLawLanes::ideal(),
        }
    }
}

/// Whether the lanes take `plant`: the structured solve applies (`M > 0`, `m_e > 0`, `m_m >= 0`,
/// finite) and the wall is Kelvin-Voigt or none.
pub fn supports(plant: &Plant3<ContactLaw>) -> bool {
    let p = &plant.params;
    let (big_m, mm, me) = (p.uav_mass, p.link_mass, p.effector_mass);
    big_m > 0.0
        && me > 0.0
        && mm >= 0.0
        && big_m.is_finite()
        && mm.is_finite()
        && me.is_finite()
        && matches!(plant.wall.law, ContactLaw::KelvinVoigt { .. } | ContactLaw::None)
}

impl<const L: usize> PlantLanes3<L> {
    /// Put `plant` on lane `i`; `false` (the lane unchanged) when the lanes do not take it
    /// ([`supports`]).
    pub fn set(&mut self, i: usize, plant: &Plant3<ContactLaw>) -> bool {
        if !supports(plant) {
            return false;
        }
        let lane = |f: &mut F<L>, x: f64| f.0[i] = x;
        let k = Consts3::of(&plant.params);
        let c = &mut self.consts;
        for (f, x) in [
            (&mut c.r, k.r),
            (&mut c.h, k.h),
            (&mut c.c, k.c),
            (&mut c.uav_mass, k.uav_mass),
            (&mut c.link_mass, k.link_mass),
            (&mut c.effector_mass, k.effector_mass),
            (&mut c.gravity, k.gravity),
            (&mut c.inv_e, k.inv_e),
            (&mut c.inv_m, k.inv_m),
            (&mut c.inv_me, k.inv_me),
            (&mut c.inv_ma, k.inv_ma),
            (&mut c.mu, k.mu),
            (&mut c.nu, k.nu),
        ] {
            lane(f, x);
        }
        for j in 0..3 {
            lane(&mut c.jr[j], k.jr[j]);
        }
        for j in 0..9 {
            lane(&mut c.damping[j], k.damping[j]);
        }
        let w = &plant.wall;
        for j in 0..3 {
            lane(&mut self.point[j], w.point[j]);
            lane(&mut self.normal[j], w.normal[j]);
            lane(&mut self.velocity[j], w.velocity[j]);
        }
        self.law.set(i, w.law, w.exists(), w.unilateral, &w.friction);
        true
    }

    /// The parameters as lane vectors of type `V`.
    #[inline(always)]
    fn consts<V: Vf64<L>>(&self) -> Consts3<V> {
        let c = &self.consts;
        let (j, d) = (&c.jr, &c.damping);
        Consts3 {
            r: v(c.r),
            h: v(c.h),
            c: v(c.c),
            uav_mass: v(c.uav_mass),
            link_mass: v(c.link_mass),
            effector_mass: v(c.effector_mass),
            gravity: v(c.gravity),
            jr: [v(j[0]), v(j[1]), v(j[2])],
            damping: [v(d[0]), v(d[1]), v(d[2]), v(d[3]), v(d[4]), v(d[5]), v(d[6]), v(d[7]), v(d[8])],
            inv_e: v(c.inv_e),
            inv_m: v(c.inv_m),
            inv_me: v(c.inv_me),
            inv_ma: v(c.inv_ma),
            mu: v(c.mu),
            nu: v(c.nu),
        }
    }

    /// The plane as lane vectors of type `V`.
    #[inline(always)]
    fn plane<V: Vf64<L>>(&self) -> PlaneOf<V> {
        let three = |a: &[F<L>; 3]| [v(a[0]), v(a[1]), v(a[2])];
        PlaneOf {
            point: three(&self.point),
            normal: three(&self.normal),
            velocity: three(&self.velocity),
            viscous: v(self.law.viscous),
            coulomb: v(self.law.coulomb),
            inv_scale: v(self.law.inv_velocity_scale),
            coulomb_on: m(self.law.coulomb_on),
        }
    }
}

#[inline(always)]
fn sel3<V: Real>(mask: V::Mask, a: [V; 3], b: [V; 3]) -> [V; 3] {
    [V::select(mask, a[0], b[0]), V::select(mask, a[1], b[1]), V::select(mask, a[2], b[2])]
}

/// [`HeldLanes3`] as lane vectors of type `V`, for one evaluation.
#[derive(Clone, Copy, Debug)]
pub struct HeldV3<V: Vf64<L>, const L: usize> {
    /// The inputs.
    pub u: [V; 7],
    /// Force at p \[N\].
    pub uav: [V; 3],
    /// Force at O_e \[N\].
    pub effector: [V; 3],
    /// Whether any lane is in contact.
    pub contact_any: bool,
    /// Contact modes.
    pub in_contact: V::Mask,
}

impl<const L: usize> HeldLanes3<L> {
    /// As lane vectors of type `V`.
    #[inline(always)]
    pub fn load<V: Vf64<L>>(&self) -> HeldV3<V, L> {
        let u = &self.u;
        HeldV3 {
            u: [v(u[0]), v(u[1]), v(u[2]), v(u[3]), v(u[4]), v(u[5]), v(u[6])],
            uav: [v(self.uav[0]), v(self.uav[1]), v(self.uav[2])],
            effector: [v(self.effector[0]), v(self.effector[1]), v(self.effector[2])],
            contact_any: self.in_contact.any(),
            in_contact: m(self.in_contact),
        }
    }
}

impl<const L: usize> LanePlant<L, 19> for PlantLanes3<L> {
    type Held = HeldLanes3<L>;
    type HeldV<V: Vf64<L>> = HeldV3<V, L>;
    #[inline(always)]
    fn load<V: Vf64<L>>(held: &HeldLanes3<L>) -> HeldV3<V, L> {
        held.load()
    }
    #[inline(always)]
    fn in_contact<V: Vf64<L>>(held: &HeldV3<V, L>) -> V::Mask {
        held.in_contact
    }
    /// The state derivative of every lane: [`Plant3::derivative`] with the lane's input, loads
    /// (zero for `None`) and contact mode, bit for bit.
    #[inline(always)]
    fn derivative<V: Vf64<L>>(&self, x: &[V; 19], held: &HeldV3<V, L>) -> [V; 19] {
        let c = self.consts::<V>();
        let k = Kin::of(x, c.h, c.r);
        let mut fe = held.effector;
        if held.contact_any {
            let plane = self.plane::<V>();
            let (oe, ve) = k.point(k.a2(), k.a2_dot());
            let (d, dd) = plane.penetration(oe, ve);
            let f_c = self.law.normal_force(d, dd);
            let with_normal = add3(fe, scale3(plane.normal, f_c));
            let friction = m::<V::Mask, L>(self.law.friction);
            let with_wall = if friction.and(held.in_contact).any() {
                let with_friction = add3(with_normal, plane.friction(f_c, ve));
                sel3(friction, with_friction, with_normal)
            } else {
                with_normal
            };
            fe = sel3(held.in_contact.and(m(self.law.wall)), with_wall, fe);
        }
        let acc = structured_accelerations(&k, &held.u, fe, held.uav, &c);
        derivative_of(x, &k, acc)
    }

    /// The contact guard of every lane: [`Plant3::guard`] bit for bit (1 without a wall; the
    /// indicator in contact, minus it out of contact).
    #[inline(always)]
    fn guard<V: Vf64<L>>(&self, x: &[V; 19], in_contact: V::Mask) -> V {
        let c = self.consts::<V>();
        let k = Kin::of(x, c.h, c.r);
        let (oe, ve) = k.point(k.a2(), k.a2_dot());
        let (d, dd) = self.plane::<V>().penetration(oe, ve);
        self.law.guard(in_contact, d, dd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::Friction;
    use crate::spatial::{idx3, Input3, Loads3, Params3, Plane, State3};
    use nalgebra::Vector3;
    use proptest::prelude::*;

    const L: usize = 4;

    fn lanes_of(xs: &[State3; L]) -> [F<L>; 19] {
        core::array::from_fn(|k| F64s(core::array::from_fn(|i| xs[i][k])))
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]
        /// Random states (attitudes of any size, a stored quaternion off unit norm), parameters,
        /// planes of any orientation with the effector in front of or inside them, Kelvin-Voigt
        /// or no wall, unilateral or adhesive, three friction laws, loads or none, either mode.
        #[test]
        fn every_lane_is_the_scalar_3d_plant_bit_for_bit(
            quat in proptest::array::uniform4(proptest::array::uniform4(-1.0f64..1.0)),
            pos in proptest::array::uniform4(proptest::array::uniform3(-1.0f64..1.0)),
            joints in proptest::array::uniform4(proptest::array::uniform3(-0.2f64..0.3)),
            rates in proptest::array::uniform4(proptest::array::uniform9(-2.0f64..2.0)),
            uin in proptest::array::uniform4(proptest::array::uniform7(-25.0f64..25.0)),
            wind in proptest::array::uniform4(proptest::array::uniform6(-10.0f64..10.0)),
            masses in proptest::array::uniform4(proptest::array::uniform3(0.01f64..3.0)),
            normal in proptest::array::uniform4(proptest::array::uniform3(-1.0f64..1.0)),
            flags in proptest::array::uniform4(0u8..64),
            depth in proptest::array::uniform4(-0.01f64..0.02),
        ) {
            let mut pl = PlantLanes3::<L>::default();
            let mut plants = [Plant3 { params: Params3::TABLE_I, wall: Plane::NONE }; L];
            let mut xs = [State3::zeros(); L];
            let mut held = HeldLanes3::<L>::default();
            let mut loads = [None; L];
            for i in 0..L {
                let f = flags[i];
                let params = Params3 {
                    uav_mass: masses[i][0],
                    link_mass: masses[i][1] * 0.1,
                    effector_mass: masses[i][2] * 0.2,
                    h: 0.03 * (masses[i][0] - 1.5),
                    damping: [0.05, 0.02, 0.0, 0.01, 0.03, 0.02, 0.2, 0.25, 0.3],
                    ..Params3::TABLE_I
                };
                let mut x = State3::zeros();
                x.fixed_rows_mut::<3>(idx3::P).copy_from(&Vector3::from(pos[i]));
                let q = quat[i];
                let q = if q.iter().map(|c| c * c).sum::<f64>() < 1e-3 { [1.0, 0.0, 0.0, 0.0] } else { q };
                for k in 0..4 {
                    x[idx3::QUAT + k] = q[k];
                }
                x.fixed_rows_mut::<3>(idx3::JOINTS).copy_from(&Vector3::from(joints[i]));
                for k in 0..9 {
                    x[idx3::V + k] = rates[i][k];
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
                let mut plant = Plant3 {
                    params,
                    wall: Plane { point: Vector3::zeros(), normal: n, velocity: Vector3::new(0.01, -0.02, 0.005), law, unilateral: f & 8 == 0, friction },
                };
                // the plane through the effector, moved so the effector is `depth` into it
                let (oe, _) = plant.effector(&x);
                plant.wall.point = oe + n * depth[i];
                plants[i] = plant;
                xs[i] = x;
                prop_assert!(pl.set(i, &plants[i]));
                let l = (f & 16 != 0).then_some(Loads3 {
                    uav: [wind[i][0], wind[i][1], wind[i][2]],
                    effector: [wind[i][3], wind[i][4], wind[i][5]],
                });
                loads[i] = l;
                let lo = l.unwrap_or_default();
                for j in 0..3 {
                    held.uav[j].0[i] = lo.uav[j];
                    held.effector[j].0[i] = lo.effector[j];
                }
                for (j, uj) in uin[i].iter().enumerate() {
                    held.u[j].0[i] = *uj;
                }
                held.in_contact.0[i] = f & 32 != 0 && k > 0.0;
            }
            let xl = lanes_of(&xs);
            let hv = held.load::<F64s<L>>();
            let d = pl.derivative(&xl, &hv);
            let g = pl.guard(&xl, hv.in_contact);
            for i in 0..L {
                let u = Input3::from_array(uin[i]);
                let want = plants[i].derivative(&xs[i], &u, held.in_contact.0[i], loads[i].as_ref());
                for k in 0..19 {
                    prop_assert_eq!(d[k].0[i].to_bits(), want[k].to_bits(), "lane {} row {}: {} vs {}", i, k, d[k].0[i], want[k]);
                }
                let gw = plants[i].guard(&xs[i], held.in_contact.0[i]);
                prop_assert_eq!(g.0[i].to_bits(), gw.to_bits(), "guard lane {}", i);
            }
        }
    }

    #[test]
    fn the_lanes_take_the_structured_solve_with_kelvin_voigt_or_no_wall() {
        let kv = Plane { law: ContactLaw::KelvinVoigt { stiffness: 1e3, damping: 10.0 }, ..Plane::NONE };
        let mut pl = PlantLanes3::<2>::default();
        assert!(pl.set(0, &Plant3 { params: Params3::TABLE_I, wall: kv }));
        assert!(pl.set(1, &Plant3 { params: Params3::TABLE_I, wall: Plane::NONE }));
        let hc = Plane { law: ContactLaw::HuntCrossley { stiffness: 1e3, damping: 1.0, exponent: 1.5 }, ..kv };
        assert!(!pl.set(0, &Plant3 { params: Params3::TABLE_I, wall: hc }));
        let massless = Params3 { effector_mass: 0.0, ..Params3::TABLE_I };
        assert!(!pl.set(0, &Plant3 { params: massless, wall: kv }));
    }
}
