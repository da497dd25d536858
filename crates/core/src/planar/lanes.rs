//! The planar full model on `L` lanes: [`crate::planar::plant::Plant::derivative`] and
//! [`crate::planar::plant::Plant::guard`] of `L` independent trajectories at once, each with its own
//! parameters, wall, input, loads and contact mode, in structure-of-arrays form
//! ([`crate::lanes::F64s`], or a register type of `aeroarm_sim::batch`).
//!
//! **The scalar plant's formulas, not a copy of them.** The dynamics are
//! [`full_model::body_frame_solve_of`], the contact kinematics
//! [`kinematics::effector_x_and_velocity_of`], the wall [`contact::kelvin_voigt_of`] /
//! [`contact::kelvin_voigt_indicator_of`] and the friction [`contact::friction_of`]: the functions
//! the scalar plant runs, written once over the scalar trait [`Real`] and instantiated here for
//! lane vectors (libm's `sincos` and the core's `tanh` per lane, bit for bit, [`crate::lanes`]).
//! What is this module's own is the control flow: the scalar code's branches become lane masks,
//! the contact mode (`in_contact` selects the wall's force or none), the two load forms (the
//! normal force alone when a run has neither disturbances nor wall friction, the general point
//! loads otherwise), a missing wall, the unilateral indicator. So a lane's derivative is the
//! scalar derivative, bits included (tested on random states, parameters and modes in `tests`);
//! which makes the batched RK4 step the scalar step, and a batched trajectory the scalar
//! trajectory.
//!
//! The lanes take the plants [`PlantLanes::set`] accepts: the full model with the closed-form
//! solver's parameters in range, and the shipped Kelvin-Voigt law or no wall. Others (the
//! reduced model, Hunt-Crossley's `pow`, a law of your own) stay on the scalar path.

use crate::contact::WallLawLanes;
use crate::contact::{friction_of, ContactLaw};
use crate::lanes::{m, v, F64s, LanePlant, Mask, Real, RealMask, Vf64};
use crate::planar::full_model::{self, BodyConsts, BodyFrameSolver, LoadTerms, NormalForce, Pivots, PointLoads};
use crate::planar::idx;
use crate::planar::kinematics::effector_x_and_velocity_of;
use crate::planar::plant::{ModelKind, Plant};
#[cfg(doc)]
use crate::{contact, planar::kinematics};

type F<const L: usize> = F64s<L>;

/// The per-lane constants of `L` plants: parameters, the closed-form solver's pivots and the
/// wall, one lane each.
#[derive(Clone, Copy, Debug)]
pub struct PlantLanes<const L: usize> {
    consts: BodyConsts<F<L>>,
    solver: BodyFrameSolver<F<L>>,
    // the wall
    wall_x: F<L>,
    wall_velocity: F<L>,
    /// the wall's contact law and friction
    law: WallLawLanes<L>,
}

/// The inputs of one evaluation on every lane, besides the state.
#[derive(Clone, Copy, Debug)]
pub struct HeldLanes<const L: usize> {
    /// `[T, F, f_m, f_e]` held \[N\].
    pub u: [F<L>; 4],
    /// External force at the c.g. \[N\] (zero without loads).
    pub uav: [F<L>; 2],
    /// External force at the end effector \[N\] (zero without loads).
    pub effector: [F<L>; 2],
    /// Lanes that take the general point-load form (the run has disturbances, or the wall has
    /// friction); the others the normal-force form (`loads: None` without friction).
    pub general: Mask<L>,
    /// Contact mode of each lane.
    pub in_contact: Mask<L>,
}

impl<const L: usize> Default for HeldLanes<L> {
    fn default() -> Self {
        let z = F::splat(0.0);
        Self { u: [z; 4], uav: [z; 2], effector: [z; 2], general: Mask::splat(false), in_contact: Mask::splat(false) }
    }
}

impl<const L: usize> Default for PlantLanes<L> {
    fn default() -> Self {
        let z = F::splat(0.0);
        let one = F::splat(1.0);
        let pivots = Pivots { inv_m_plus_mm: one, inv_m: one, inv_ma: one, inv_me: one };
        Self {
            consts: BodyConsts {
                r: z,
                h: z,
                c: z,
                uav_mass: one,
                link_mass: z,
                effector_mass: one,
                gravity: z,
                damping: [z; 5],
            },
            solver: BodyFrameSolver { pivots, schur_a2: z, schur_de2: z, pitch_inertia: one },
            wall_x: F::splat(f64::INFINITY),
            wall_velocity: z,
            law: WallLawLanes::ideal(),
        }
    }
}

/// Whether the lanes take `plant` (see [`PlantLanes::set`]).
pub fn supports(plant: &Plant<ContactLaw>) -> bool {
    plant.model == ModelKind::Full
        && matches!(plant.wall.law, ContactLaw::KelvinVoigt { .. } | ContactLaw::None)
        && full_model::BodyFrameSolver::new(&plant.params).is_some()
}

impl<const L: usize> PlantLanes<L> {
    /// Put `plant` on lane `i`; `false` (the lane unchanged) when the lanes do not take it: the
    /// reduced model, a Hunt-Crossley wall, or parameters outside the closed-form solver's range
    /// (those run on the scalar path).
    pub fn set(&mut self, i: usize, plant: &Plant<ContactLaw>) -> bool {
        let Some(sv) = BodyFrameSolver::new(&plant.params).filter(|_| supports(plant)) else {
            return false;
        };
        let p = BodyConsts::of(&plant.params);
        let lane = |v: &mut F<L>, x: f64| v.0[i] = x;
        let c = &mut self.consts;
        lane(&mut c.r, p.r);
        lane(&mut c.h, p.h);
        lane(&mut c.c, p.c);
        lane(&mut c.uav_mass, p.uav_mass);
        lane(&mut c.link_mass, p.link_mass);
        lane(&mut c.effector_mass, p.effector_mass);
        lane(&mut c.gravity, p.gravity);
        for k in 0..5 {
            lane(&mut c.damping[k], p.damping[k]);
        }
        let s = &mut self.solver;
        lane(&mut s.pivots.inv_m_plus_mm, sv.pivots.inv_m_plus_mm);
        lane(&mut s.pivots.inv_m, sv.pivots.inv_m);
        lane(&mut s.pivots.inv_ma, sv.pivots.inv_ma);
        lane(&mut s.pivots.inv_me, sv.pivots.inv_me);
        lane(&mut s.schur_a2, sv.schur_a2);
        lane(&mut s.schur_de2, sv.schur_de2);
        lane(&mut s.pitch_inertia, sv.pitch_inertia);
        let w = &plant.wall;
        lane(&mut self.wall_x, w.x);
        lane(&mut self.wall_velocity, w.velocity);
        self.law.set(i, w.law, w.exists(), w.unilateral, &w.friction);
        true
    }

    /// Whether lane `i` has a wall that friction acts on (the general load form even without
    /// disturbances).
    pub fn has_friction(&self, i: usize) -> bool {
        self.law.friction.0[i]
    }

    /// The parameters as lane vectors of type `V`.
    #[inline(always)]
    fn consts<V: Vf64<L>>(&self) -> BodyConsts<V> {
        let c = &self.consts;
        let d = &c.damping;
        BodyConsts {
            r: v(c.r),
            h: v(c.h),
            c: v(c.c),
            uav_mass: v(c.uav_mass),
            link_mass: v(c.link_mass),
            effector_mass: v(c.effector_mass),
            gravity: v(c.gravity),
            damping: [v(d[0]), v(d[1]), v(d[2]), v(d[3]), v(d[4])],
        }
    }

    /// The solver's constants as lane vectors of type `V`.
    #[inline(always)]
    fn solver<V: Vf64<L>>(&self) -> BodyFrameSolver<V> {
        let s = &self.solver;
        let p = &s.pivots;
        BodyFrameSolver {
            pivots: Pivots {
                inv_m_plus_mm: v(p.inv_m_plus_mm),
                inv_m: v(p.inv_m),
                inv_ma: v(p.inv_ma),
                inv_me: v(p.inv_me),
            },
            schur_a2: v(s.schur_a2),
            schur_de2: v(s.schur_de2),
            pitch_inertia: v(s.pitch_inertia),
        }
    }

    /// `(x_e - x_bar, x_e_dot - x_bar_dot, y_e_dot)` per lane (the plant's
    /// `effector_x_and_velocity_sc` and `Wall::penetration`), given `sincos(theta)`.
    #[inline(always)]
    fn penetration<V: Vf64<L>>(&self, sc: (V, V), q: &[V; 5], qd: &[V; 5], p: &BodyConsts<V>) -> (V, V, V) {
        let (xe, xe_dot, ye_dot) = effector_x_and_velocity_of(sc.0, sc.1, q, qd, p.r, p.h);
        (xe - v::<V, L>(self.wall_x), xe_dot - v::<V, L>(self.wall_velocity), ye_dot)
    }
}

/// The load terms of a batch: each lane's form (the general point loads where `general`, the
/// normal force alone elsewhere), computed only where a lane takes it.
struct LaneLoads<V: Real> {
    point: PointLoads<V>,
    normal: NormalForce<V>,
    general: V::Mask,
    any: bool,
    all: bool,
}

impl<V: Real> LoadTerms<V> for LaneLoads<V> {
    #[inline(always)]
    fn terms(&self, s: V, c: V, a: V, b: V) -> [V; 5] {
        if !self.any {
            return self.normal.terms(s, c, a, b);
        }
        let p = self.point.terms(s, c, a, b);
        if self.all {
            return p;
        }
        let n = self.normal.terms(s, c, a, b);
        let g = self.general;
        [
            V::select(g, p[0], n[0]),
            V::select(g, p[1], n[1]),
            V::select(g, p[2], n[2]),
            V::select(g, p[3], n[3]),
            V::select(g, p[4], n[4]),
        ]
    }
}

/// [`HeldLanes`] as lane vectors of type `V`, for one evaluation.
#[derive(Clone, Copy, Debug)]
pub struct HeldV<V: Vf64<L>, const L: usize> {
    /// `[T, F, f_m, f_e]` \[N\].
    pub u: [V; 4],
    /// Force at the c.g. \[N\].
    pub uav: [V; 2],
    /// Force at the end effector \[N\].
    pub effector: [V; 2],
    /// The general load form.
    pub general: V::Mask,
    /// Whether any lane is in contact.
    pub contact_any: bool,
    /// Whether any lane / every lane takes the general form.
    pub general_any: bool,
    /// See `general_any`.
    pub general_all: bool,
    /// Contact modes.
    pub in_contact: V::Mask,
}

impl<const L: usize> HeldLanes<L> {
    /// As lane vectors of type `V`.
    #[inline(always)]
    pub fn load<V: Vf64<L>>(&self) -> HeldV<V, L> {
        HeldV {
            u: [v(self.u[0]), v(self.u[1]), v(self.u[2]), v(self.u[3])],
            uav: [v(self.uav[0]), v(self.uav[1])],
            effector: [v(self.effector[0]), v(self.effector[1])],
            general: m(self.general),
            contact_any: self.in_contact.any(),
            general_any: self.general.any(),
            general_all: self.general.all(),
            in_contact: m(self.in_contact),
        }
    }
}

impl<const L: usize> LanePlant<L, 10> for PlantLanes<L> {
    type Held = HeldLanes<L>;
    type HeldV<V: Vf64<L>> = HeldV<V, L>;
    #[inline(always)]
    fn load<V: Vf64<L>>(held: &HeldLanes<L>) -> HeldV<V, L> {
        held.load()
    }
    #[inline(always)]
    fn in_contact<V: Vf64<L>>(held: &HeldV<V, L>) -> V::Mask {
        held.in_contact
    }
    /// The state derivative `[q_dot, q_ddot]` of every lane: [`Plant::derivative`] with the lane's
    /// input, loads (`general`: `Some(loads)` or friction; else `None`), contact mode and the
    /// prebuilt solver, bit for bit. `V` is any lane vector ([`F64s`] or a register type).
    #[inline(always)]
    fn derivative<V: Vf64<L>>(&self, x: &[V; 10], held: &HeldV<V, L>) -> [V; 10] {
        let zero = V::splat(0.0);
        let (s, c) = x[idx::THETA].sincos();
        let q = [x[0], x[1], x[2], x[3], x[4]];
        let qd = [x[5], x[6], x[7], x[8], x[9]];
        let p = self.consts::<V>();
        let contact = held.in_contact;
        // the wall's forces: none when no lane is in contact (then f_c = 0 on every lane, and the
        // effector force is the external one, as in the scalar path out of contact)
        let (f_c, fex, fey) = if held.contact_any {
            let (d, dd, ye_dot) = self.penetration((s, c), &q, &qd, &p);
            // the Kelvin-Voigt branch (0 without a wall, where no lane is ever in contact)
            let branch = self.law.normal_force(d, dd);
            let f_c = V::select(contact, V::select(m(self.law.wall), branch, zero), zero);
            let f_t = friction_of(
                v::<V, L>(self.law.viscous),
                v(self.law.coulomb),
                v(self.law.inv_velocity_scale),
                m(self.law.coulomb_on),
                f_c,
                ye_dot,
            );
            let fex = V::select(contact, held.effector[0] - f_c, held.effector[0]);
            let fey = V::select(contact.and(m(self.law.friction)), held.effector[1] + f_t, held.effector[1]);
            (f_c, fex, fey)
        } else {
            (zero, held.effector[0], held.effector[1])
        };
        let loads = LaneLoads {
            point: PointLoads { effector: [fex, fey], uav: held.uav },
            normal: NormalForce(f_c),
            general: held.general,
            any: held.general_any,
            all: held.general_all,
        };
        let sv = self.solver::<V>();
        let inv_schur = sv.inv_schur(q[idx::D_M] - p.h, q[idx::D_E]);
        let qdd = full_model::body_frame_solve_of(s, c, &q, &qd, &held.u, &loads, &p, &sv.pivots, inv_schur);
        [qd[0], qd[1], qd[2], qd[3], qd[4], qdd[0], qdd[1], qdd[2], qdd[3], qdd[4]]
    }

    /// The contact guard of every lane: [`Plant::guard`] bit for bit (1 without a wall; the
    /// indicator in contact, minus it out of contact).
    #[inline(always)]
    fn guard<V: Vf64<L>>(&self, x: &[V; 10], in_contact: V::Mask) -> V {
        let sc = x[idx::THETA].sincos();
        let q = [x[0], x[1], x[2], x[3], x[4]];
        let qd = [x[5], x[6], x[7], x[8], x[9]];
        let (d, dd, _) = self.penetration(sc, &q, &qd, &self.consts::<V>());
        self.law.guard(in_contact, d, dd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{Friction, Wall};
    use crate::params::PlantParams;
    use crate::planar::plant::Loads;
    use crate::planar::{Input, State};
    use proptest::prelude::*;

    const L: usize = 4;

    fn plant(k: f64, b: f64, wall_x: f64, friction: Friction, unilateral: bool, p: PlantParams) -> Plant {
        let law = if k > 0.0 { ContactLaw::KelvinVoigt { stiffness: k, damping: b } } else { ContactLaw::None };
        Plant { model: ModelKind::Full, params: p, wall: Wall { x: wall_x, velocity: 0.02, law, unilateral, friction } }
    }

    fn lanes_of(xs: &[State; L]) -> [F<L>; 10] {
        core::array::from_fn(|k| F64s(core::array::from_fn(|i| xs[i][k])))
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]
        #[test]
        fn every_lane_is_the_scalar_plant_bit_for_bit(
            q in proptest::array::uniform4(proptest::array::uniform5(-0.9f64..0.9)),
            v in proptest::array::uniform4(proptest::array::uniform5(-2.0f64..2.0)),
            uin in proptest::array::uniform4(proptest::array::uniform4(-25.0f64..25.0)),
            wind in proptest::array::uniform4(proptest::array::uniform4(-10.0f64..10.0)),
            masses in proptest::array::uniform4(proptest::array::uniform3(0.01f64..3.0)),
            h in proptest::array::uniform4(-0.05f64..0.05),
            flags in proptest::array::uniform4(0u8..64),
            depth in proptest::array::uniform4(-0.01f64..0.02),
            big_theta in proptest::bool::ANY,
            all_normal in proptest::bool::ANY,
        ) {
            let mut pl = PlantLanes::<L>::default();
            let mut plants = [Plant { model: ModelKind::Full, params: PlantParams::TABLE_I, wall: Wall::NONE }; L];
            let mut xs = [State::zeros(); L];
            let mut held = HeldLanes::<L>::default();
            let mut loads = [None; L];
            for i in 0..L {
                let f = flags[i];
                let p = PlantParams {
                    uav_mass: masses[i][0], link_mass: masses[i][1] * 0.1, effector_mass: masses[i][2] * 0.2,
                    h: h[i], damping: [0.05, 0.0, 0.01, 0.2, 0.3], ..PlantParams::TABLE_I
                };
                let friction = match if all_normal { 0 } else { f & 3 } {
                    0 => Friction::NONE,
                    1 => Friction { viscous: 0.7, coulomb: 0.0, velocity_scale: 0.05 },
                    _ => Friction { viscous: 0.3, coulomb: 0.4, velocity_scale: 0.02 },
                };
                let k = if f & 4 == 0 { 800.0 + 100.0 * i as f64 } else { 0.0 };
                let mut qi = crate::planar::Coords::from_row_slice(&q[i]);
                if big_theta && i == 2 {
                    qi[idx::THETA] *= 4.0; // beyond pi/4 on one lane: libm's reduction, per lane
                }
                let x = crate::planar::state_from(&qi, &crate::planar::Coords::from_row_slice(&v[i]));
                // put the effector `depth` into the wall
                let pe = crate::planar::kinematics::p_e(&qi, p.r, p.h);
                let wall_x = pe.x - depth[i];
                plants[i] = plant(k, 10.0, wall_x, friction, f & 8 == 0, p);
                xs[i] = x;
                prop_assert!(pl.set(i, &plants[i]));
                let l = (f & 16 != 0 && !all_normal).then_some(Loads { uav: [wind[i][0], wind[i][1]], effector: [wind[i][2], wind[i][3]] });
                loads[i] = l;
                let lo = l.unwrap_or(Loads::ZERO);
                held.uav[0].0[i] = lo.uav[0];
                held.uav[1].0[i] = lo.uav[1];
                held.effector[0].0[i] = lo.effector[0];
                held.effector[1].0[i] = lo.effector[1];
                for (j, uj) in uin[i].iter().enumerate() {
                    held.u[j].0[i] = *uj;
                }
                held.general.0[i] = l.is_some() || friction.exists();
                held.in_contact.0[i] = f & 32 != 0 && k > 0.0;
            }
            let xl = lanes_of(&xs);
            let hv = held.load::<F64s<L>>();
            let d = pl.derivative(&xl, &hv);
            let g = pl.guard(&xl, hv.in_contact);
            for i in 0..L {
                let u = Input::from_array(uin[i]);
                let sv = plants[i].solver();
                let want = plants[i].derivative(&xs[i], &u, held.in_contact.0[i], loads[i].as_ref(), sv.as_ref());
                for k in 0..10 {
                    prop_assert_eq!(d[k].0[i].to_bits(), want[k].to_bits(), "lane {} row {}: {} vs {}", i, k, d[k].0[i], want[k]);
                }
                let gw = plants[i].guard(&xs[i], held.in_contact.0[i]);
                prop_assert_eq!(g.0[i].to_bits(), gw.to_bits(), "guard lane {}", i);
            }
        }
    }

    #[test]
    fn the_lanes_take_the_full_model_with_kelvin_voigt_or_no_wall() {
        let p = PlantParams::TABLE_I;
        let mut pl = PlantLanes::<2>::default();
        assert!(pl.set(0, &plant(1000.0, 10.0, 1.1, Friction::NONE, true, p)));
        assert!(pl.set(1, &plant(0.0, 0.0, 1.1, Friction::NONE, true, p)));
        let reduced = Plant { model: ModelKind::Reduced, ..plant(1000.0, 10.0, 1.1, Friction::NONE, true, p) };
        assert!(!pl.set(0, &reduced));
        let hc = Plant {
            wall: Wall { law: ContactLaw::HuntCrossley { stiffness: 1e3, damping: 1.0, exponent: 1.5 }, ..Wall::NONE },
            ..reduced
        };
        assert!(!pl.set(0, &Plant { model: ModelKind::Full, ..hc }));
        let massless = PlantParams { effector_mass: 0.0, ..p };
        assert!(!pl.set(0, &plant(1000.0, 10.0, 1.1, Friction::NONE, true, massless)));
    }
}
