//! The full model's plant on `L` lanes: [`crate::plant::Plant::derivative`] and
//! [`crate::plant::Plant::guard`] of `L` independent trajectories at once, each with its own
//! parameters, wall, input, loads and contact mode, in structure-of-arrays form
//! ([`crate::lanes::F64s`]).
//!
//! **Bit for bit the scalar plant.** Each lane performs the floating-point operations of the
//! scalar path for its trajectory in the same order: the body-frame closed-form solve of
//! [`crate::full_model::BodyFrameSolver`] (pivots, Schur complement, elimination), the wall's
//! penetration, its Kelvin-Voigt branch force, the friction law, and libm's `sincos` and the
//! core's `tanh` ([`crate::lanes`]). The scalar code's branches become lane masks: the contact
//! mode (`in_contact` selects the wall's force or none), the two load forms (the normal force
//! alone when a run has neither disturbances nor wall friction, the general point loads
//! otherwise), the Coulomb part of the friction and its `max(f_c, 0)` clamp, the unilateral
//! indicator, a missing wall. So a lane's derivative is the scalar derivative, bits included
//! (tested on random states, parameters and modes in `tests`); which makes the batched RK4 step
//! the scalar step, and a batched trajectory the scalar trajectory.
//!
//! The lanes take the plants [`PlantLanes::set`] accepts: the full model with the closed-form
//! solver's parameters in range, and the shipped Kelvin-Voigt law or no wall. Others (the
//! reduced model, Hunt-Crossley's `pow`, a law of your own) stay on the scalar path.
//!
//! Any change to the scalar formulas (`full_model::body_frame_solve_sc`, `BodyFrameSolver::new`,
//! `kinematics::effector_x_and_*`, `contact::Friction::force`) must be made here too; the tests
//! compare the two bit for bit.

use crate::contact::ContactLaw;
use crate::lanes::{sincos, tanh, F64s, Mask, VMask, Vf64};
use crate::plant::{ModelKind, Plant};
use crate::{full_model, idx};

type F<const L: usize> = F64s<L>;

/// The per-lane constants of `L` plants: parameters, the closed-form solver's pivots and the
/// wall, one lane each.
#[derive(Clone, Copy, Debug)]
pub struct PlantLanes<const L: usize> {
    r: F<L>,
    h: F<L>,
    c: F<L>,
    uav_mass: F<L>,
    link_mass: F<L>,
    effector_mass: F<L>,
    gravity: F<L>,
    damping: [F<L>; 5],
    // BodyFrameSolver
    inv_m_plus_mm: F<L>,
    inv_m: F<L>,
    inv_ma: F<L>,
    inv_me: F<L>,
    schur_a2: F<L>,
    schur_de2: F<L>,
    pitch_inertia: F<L>,
    // the wall
    wall_x: F<L>,
    wall_velocity: F<L>,
    stiffness: F<L>,
    wall_damping: F<L>,
    /// the KV indicator's length scale (`stiffness`, or 1 for a non-positive stiffness)
    scale: F<L>,
    wall: Mask<L>,
    unilateral: Mask<L>,
    friction: Mask<L>,
    viscous: F<L>,
    coulomb: F<L>,
    coulomb_on: Mask<L>,
    inv_velocity_scale: F<L>,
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
        let no = Mask::splat(false);
        Self {
            r: z,
            h: z,
            c: z,
            uav_mass: one,
            link_mass: z,
            effector_mass: one,
            gravity: z,
            damping: [z; 5],
            inv_m_plus_mm: one,
            inv_m: one,
            inv_ma: one,
            inv_me: one,
            schur_a2: z,
            schur_de2: z,
            pitch_inertia: one,
            wall_x: F::splat(f64::INFINITY),
            wall_velocity: z,
            stiffness: z,
            wall_damping: z,
            scale: one,
            wall: no,
            unilateral: no,
            friction: no,
            viscous: z,
            coulomb: z,
            coulomb_on: no,
            inv_velocity_scale: one,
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
        if !supports(plant) {
            return false;
        }
        let p = &plant.params;
        let (big_m, mm, me) = (p.uav_mass, p.link_mass, p.effector_mass);
        // BodyFrameSolver::new's expressions
        let inv_m_plus_mm = 1.0 / (big_m + mm);
        let inv_ma = 1.0 / (mm + me);
        let lane = |v: &mut F<L>, x: f64| v.0[i] = x;
        lane(&mut self.r, p.r);
        lane(&mut self.h, p.h);
        lane(&mut self.c, p.c);
        lane(&mut self.uav_mass, big_m);
        lane(&mut self.link_mass, mm);
        lane(&mut self.effector_mass, me);
        lane(&mut self.gravity, p.gravity);
        for k in 0..5 {
            self.damping[k].0[i] = p.damping[k];
        }
        lane(&mut self.inv_m_plus_mm, inv_m_plus_mm);
        lane(&mut self.inv_m, 1.0 / big_m);
        lane(&mut self.inv_ma, inv_ma);
        lane(&mut self.inv_me, 1.0 / me);
        lane(&mut self.schur_a2, mm * big_m * inv_m_plus_mm);
        lane(&mut self.schur_de2, mm * me * inv_ma);
        lane(&mut self.pitch_inertia, full_model::pitch_inertia(p));
        let w = &plant.wall;
        let (k, b) = match w.law {
            ContactLaw::KelvinVoigt { stiffness, damping } => (stiffness, damping),
            _ => (0.0, 0.0),
        };
        lane(&mut self.wall_x, w.x);
        lane(&mut self.wall_velocity, w.velocity);
        lane(&mut self.stiffness, k);
        lane(&mut self.wall_damping, b);
        lane(&mut self.scale, if k > 0.0 { k } else { 1.0 });
        self.wall.0[i] = w.exists();
        self.unilateral.0[i] = w.unilateral;
        self.friction.0[i] = w.friction.exists();
        lane(&mut self.viscous, w.friction.viscous);
        lane(&mut self.coulomb, w.friction.coulomb);
        self.coulomb_on.0[i] = w.friction.coulomb > 0.0;
        lane(&mut self.inv_velocity_scale, 1.0 / w.friction.velocity_scale);
        true
    }

    /// Whether lane `i` has a wall that friction acts on (the general load form even without
    /// disturbances).
    pub fn has_friction(&self, i: usize) -> bool {
        self.friction.0[i]
    }

    /// `(x_e - x_bar, x_e_dot - x_bar_dot, y_e_dot)` per lane from `kinematics::effector_x_and_*`'s
    /// expressions, given `sincos(theta)`.
    #[inline(always)]
    fn penetration<V: Vf64<L>>(&self, sc: (V, V), x: &[V; 10]) -> (V, V, V) {
        let (s, c) = sc;
        let a = x[idx::D_M] - v::<V, L>(self.h);
        let b = v::<V, L>(self.r) + x[idx::D_E];
        let qd = |k: usize| x[idx::RATE + k];
        let xe = x[idx::X] + (c * b - s * a);
        let xe_dot = qd(idx::X) + (-s * b - c * a) * qd(idx::THETA) - s * qd(idx::D_M) + c * qd(idx::D_E);
        let ye_dot = qd(idx::Y) + (c * b - s * a) * qd(idx::THETA) + c * qd(idx::D_M) + s * qd(idx::D_E);
        (xe - v::<V, L>(self.wall_x), xe_dot - v::<V, L>(self.wall_velocity), ye_dot)
    }

    /// The state derivative `[q_dot, q_ddot]` of every lane: [`Plant::derivative`] with the lane's
    /// input, loads (`general`: `Some(loads)` or friction; else `None`), contact mode and the
    /// prebuilt solver, bit for bit. `V` is any lane vector ([`F64s`] or a register type).
    #[inline(always)]
    pub fn derivative<V: Vf64<L>>(&self, x: &[V; 10], held: &HeldV<V, L>) -> [V; 10] {
        let k = V::splat;
        let sc = sincos(x[idx::THETA]);
        let (s, c) = sc;
        let zero = k(0.0);
        let contact = held.in_contact;
        // the wall's forces: none when no lane is in contact (then f_c = 0 on every lane, and the
        // effector force is the external one, as in the scalar path out of contact)
        let (f_c, fex, fey) = if held.contact_any {
            let (d, dd, ye_dot) = self.penetration(sc, x);
            // the Kelvin-Voigt branch (0 without a wall, where no lane is ever in contact)
            let branch = v::<V, L>(self.stiffness) * d + v::<V, L>(self.wall_damping) * dd;
            let f_c = V::select(contact, V::select(m(self.wall), branch, zero), zero);
            // Friction::force(f_c, ye_dot): -(mu_v v) - mu max(f_c, 0) tanh(v / v_s); the Coulomb
            // part (its tanh) only when a lane has one (a branch on the lanes' constants)
            let viscous = -v::<V, L>(self.viscous) * ye_dot;
            let f_t = if self.coulomb_on.0.iter().any(|&b| b) {
                let coulomb = viscous
                    - v::<V, L>(self.coulomb) * f_c.max(zero) * tanh(ye_dot * v::<V, L>(self.inv_velocity_scale));
                V::select(m(self.coulomb_on), coulomb, viscous)
            } else {
                viscous
            };
            let fex = V::select(contact, held.effector[0] - f_c, held.effector[0]);
            let fey = V::select(contact.and(m(self.friction)), held.effector[1] + f_t, held.effector[1]);
            (f_c, fex, fey)
        } else {
            (zero, held.effector[0], held.effector[1])
        };

        let (mm, me): (V, V) = (v::<V, L>(self.link_mass), v::<V, L>(self.effector_mass));
        let a = x[idx::D_M] - v::<V, L>(self.h);
        let de = x[idx::D_E];
        let schur =
            v::<V, L>(self.pitch_inertia) + v::<V, L>(self.schur_a2) * (a * a) + v::<V, L>(self.schur_de2) * (de * de);
        let inv_schur = k(1.0) / schur;
        let r: V = v::<V, L>(self.r);
        let b = r + x[idx::D_E];

        // the loads' body-frame terms: PointLoads (general) or NormalForce, each only when a lane
        // takes it
        let normal = |f_c: V| {
            let (nt, nn) = (-(c * f_c), s * f_c);
            [nt, nn, nt, nn, f_c * (s * b + c * a)]
        };
        let [w_t, w_n, fe_t, fe_n, fe_th] = if held.general_any {
            let (wx, wy) = (fex + held.uav[0], fey + held.uav[1]);
            let p_terms = [
                c * wx + s * wy,
                c * wy - s * wx,
                c * fex + s * fey,
                c * fey - s * fex,
                (-s * b - c * a) * fex + (c * b - s * a) * fey,
            ];
            if held.general_all {
                p_terms
            } else {
                let n_terms = normal(f_c);
                let g = held.general;
                [
                    V::select(g, p_terms[0], n_terms[0]),
                    V::select(g, p_terms[1], n_terms[1]),
                    V::select(g, p_terms[2], n_terms[2]),
                    V::select(g, p_terms[3], n_terms[3]),
                    V::select(g, p_terms[4], n_terms[4]),
                ]
            }
        } else {
            normal(f_c)
        };

        // body_frame_solve_sc
        let ma = mm + me;
        let mt = v::<V, L>(self.uav_mass) + ma;
        let bn = mm * r + me * b;
        let qd = |i: usize| x[idx::RATE + i];
        let (xd, yd, thd, ad, ld) = (qd(0), qd(1), qd(idx::THETA), qd(idx::D_M), qd(idx::D_E));
        let gr: V = v::<V, L>(self.gravity);
        let dmp = |i: usize| v::<V, L>(self.damping[i]);
        let u = &held.u;
        let two = k(2.0);

        let thd2 = thd * thd;
        let gm_t = -thd2 * r - two * thd * ad;
        let gm_n = -thd2 * a;
        let ge_t = -thd2 * b - two * thd * ad;
        let ge_n = -thd2 * a + two * thd * ld;

        let (dx, dy) = (dmp(idx::X) * xd, dmp(idx::Y) * yd);
        let r_t = u[1] - (c * dx + s * dy) + w_t - (mm * gm_t + me * ge_t) - gr * mt * s;
        let r_n = u[0] - (c * dy - s * dx) + w_n - (mm * gm_n + me * ge_n) - gr * mt * c;
        let r_th = v::<V, L>(self.c) * u[1] - dmp(idx::THETA) * thd + fe_th
            - (mm * (r * gm_n - a * gm_t) + me * (b * ge_n - a * ge_t))
            - gr * (c * bn - ma * a * s);
        let r_dm = u[2] - dmp(idx::D_M) * ad + fe_n - (mm * gm_n + me * ge_n) - gr * ma * c;
        let r_de = u[3] - dmp(idx::D_E) * ld + fe_t - me * ge_t - gr * me * s;

        let inv_m_plus_mm: V = v::<V, L>(self.inv_m_plus_mm);
        let inv_ma: V = v::<V, L>(self.inv_ma);
        let z_t = (r_t - r_de) * inv_m_plus_mm;
        let z_de = r_de * v::<V, L>(self.inv_me) - z_t;
        let z_n = (r_n - r_dm) * v::<V, L>(self.inv_m);
        let z_dm = r_dm * inv_ma - z_n;
        let y_t = -mm * a * inv_m_plus_mm;
        let y_de = -a - y_t;
        let y_dm = bn * inv_ma;
        let bz = -ma * a * z_t + bn * (z_n + z_dm) - me * a * z_de;
        let thdd = (r_th - bz) * inv_schur;
        let a_t = z_t - y_t * thdd;
        let a_n = z_n;
        [xd, yd, thd, ad, ld, c * a_t - s * a_n, s * a_t + c * a_n, thdd, z_dm - y_dm * thdd, z_de - y_de * thdd]
    }

    /// The contact guard of every lane: [`Plant::guard`] bit for bit (1 without a wall; the
    /// indicator in contact, minus it out of contact).
    #[inline(always)]
    pub fn guard<V: Vf64<L>>(&self, x: &[V; 10], in_contact: V::Mask) -> V {
        let sc = sincos(x[idx::THETA]);
        let (d, dd, _) = self.penetration(sc, x);
        let kv = d.min((v::<V, L>(self.stiffness) * d + v::<V, L>(self.wall_damping) * dd) / v::<V, L>(self.scale));
        let phi = V::select(m(self.unilateral), kv, d);
        let g = V::select(in_contact, phi, -phi);
        V::select(m(self.wall), g, V::splat(1.0))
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
            contact_any: self.in_contact.0.iter().any(|&c| c),
            general_any: self.general.0.iter().any(|&g| g),
            general_all: self.general.0.iter().all(|&g| g),
            in_contact: m(self.in_contact),
        }
    }
}

#[inline(always)]
fn v<V: Vf64<L>, const L: usize>(f: F<L>) -> V {
    V::from_array(f.0)
}

#[inline(always)]
fn m<V: VMask<L>, const L: usize>(b: Mask<L>) -> V {
    V::from_array(b.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{Friction, Wall};
    use crate::params::PlantParams;
    use crate::plant::Loads;
    use crate::{Input, State};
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
                let mut qi = crate::Coords::from_row_slice(&q[i]);
                if big_theta && i == 2 {
                    qi[idx::THETA] *= 4.0; // beyond pi/4 on one lane: libm's reduction, per lane
                }
                let x = crate::state_from(&qi, &crate::Coords::from_row_slice(&v[i]));
                // put the effector `depth` into the wall
                let pe = crate::kinematics::p_e(&qi, p.r, p.h);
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
