//! `[controller]` of a planar scenario: the law's name, the gains, the nominal model and the
//! interaction laws' gains, and the one conversion into the core's shipped controller.

use super::*;

/// `controller.kind`
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum ControllerName {
    #[default]
    Paper,
    VtolBaseline,
    OpenLoop,
    PaperIntegral,
    Impedance,
    EnergyTank,
    Admittance,
    HybridForce,
    ObserverForce,
}

/// `controller.kappa_m_sign` (extension): which sign of kappa_m in eq. (7).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum KappaSign {
    /// `-kappa_m`: negative feedback (the physically correct law; default).
    #[default]
    Stabilizing,
    /// `+kappa_m` as printed in eq. (7): positive feedback, the arm diverges.
    Printed,
}

/// `[controller]`: the gains ([`Gains`], kept on [`Scenario::gains`]) plus the keys that choose
/// and build the law ([`ControllerSettings`]).
pub type ControllerSection = Keyed<Gains, ControllerSettings>;

/// The gains of `[controller]` as written: the star gains k1, k2, lambda1, lambda2 of the nested
/// saturations (eqs. 7, 8), their levels eps (position) and eps_m (arm), the attitude PD gains
/// k_P, k_D (eq. 22) and the sign of kappa_m in eq. (7).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct Gains {
    pub k1: f64,
    pub k2: f64,
    pub lambda1: f64,
    pub lambda2: f64,
    pub epsilon: f64,
    pub epsilon_m: f64,
    pub kp: f64,
    pub kd: f64,
    pub kappa_m_sign: KappaSign,
}

impl Default for Gains {
    fn default() -> Self {
        let g = defaults::GAINS;
        Self {
            k1: g[0],
            k2: g[1],
            lambda1: g[2],
            lambda2: g[3],
            epsilon: g[4],
            epsilon_m: g[5],
            kp: g[6],
            kd: g[7],
            kappa_m_sign: KappaSign::Stabilizing,
        }
    }
}

impl Gains {
    /// The star gains of the design conditions.
    pub fn star(&self) -> StarGains {
        StarGains { k1: self.k1, k2: self.k2, lambda1: self.lambda1, lambda2: self.lambda2 }
    }
}

impl GainKeys for Gains {
    fn validate(&self, v: &mut Validator) {
        validate_star(v, [self.k1, self.k2, self.lambda1, self.lambda2, self.epsilon, self.epsilon_m]);
        v.non_negative("controller.kp", self.kp);
        v.non_negative("controller.kd", self.kd);
    }
}

/// The gains of a family's `[controller]`, which check their own values.
pub(crate) trait GainKeys {
    /// Every problem of the gains (key, value, range).
    fn validate(&self, v: &mut Validator);
}

impl<G, const N: usize, I: InertiaValue> Keyed<G, ControllerSettings<N, I>> {
    /// Every family's `[controller]` checked: the rate, the gains, `[controller.model]`, the
    /// interaction laws' tables and the open-loop input.
    pub(crate) fn validate(&self, v: &mut Validator)
    where
        G: GainKeys,
    {
        let (gains, k) = (&self.core, &self.extra);
        v.positive("controller.rate", k.rate);
        gains.validate(v);
        k.model.validate(v);
        k.validate_laws(v);
        v.finite_all("controller.input", &k.input);
    }
}

/// The star gains and levels of every family's nested saturations `[k1, k2, lambda1, lambda2,
/// epsilon, epsilon_m]`: each > 0.
pub(crate) fn validate_star(v: &mut Validator, gains: [f64; 6]) {
    let keys = ["k1", "k2", "lambda1", "lambda2", "epsilon", "epsilon_m"];
    for (key, val) in keys.iter().zip(gains) {
        v.positive(&format!("controller.{key}"), val);
    }
}

/// The keys of `[controller]` besides the gains, for every family: `N` the open-loop input's
/// length (4 planar, 7 in 3-D), `I` the nominal inertias (a number planar, a 3-vector in 3-D).
/// The interaction laws' tables are the same in every family.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerSettings<const N: usize = 4, I = f64> {
    /// `controller.kind`
    pub kind: ControllerName,
    /// `controller.rate` \[Hz\]
    pub rate: f64,
    /// `controller.input`: the constant input of `open-loop` \[N\] (`[T, F, f_m, f_e]` planar,
    /// `[T, F_x, F_y, tau_z, f_m, f_l, f_e]` in 3-D).
    pub input: [f64; N],
    /// `[controller.model]`: the plant parameters the controller believes (nominal model).
    pub model: NominalSection<I>,
    /// `[controller.integral]`: the gains of `paper-integral`.
    pub integral: aeroarm_core::interaction::IntegralGains,
    /// `[controller.impedance]`: the gains of `impedance`.
    pub impedance: aeroarm_core::interaction::ImpedanceGains,
    /// `[controller.energy_tank]`: the gains of `energy-tank`.
    pub energy_tank: aeroarm_core::interaction::EnergyTankGains,
    /// `[controller.admittance]`: the gains of `admittance`.
    pub admittance: aeroarm_core::interaction::AdmittanceGains,
    /// `[controller.hybrid]`: the gains of `hybrid-force`.
    pub hybrid: aeroarm_core::interaction::HybridForceGains,
    /// `[controller.observer]`: the gains of `observer-force` (in 3-D `wall_x` is the wall's
    /// offset along its inward normal).
    pub observer: aeroarm_core::interaction::ObserverForceGains,
}

impl<const N: usize, I: Default> Default for ControllerSettings<N, I> {
    fn default() -> Self {
        Self {
            kind: ControllerName::Paper,
            rate: defaults::RATE,
            input: [0.0; N],
            model: NominalSection::default(),
            integral: Default::default(),
            impedance: Default::default(),
            energy_tank: Default::default(),
            admittance: Default::default(),
            hybrid: Default::default(),
            observer: Default::default(),
        }
    }
}

impl<const N: usize, I: Default> ExtraKeys for ControllerSettings<N, I>
where
    [f64; N]: for<'a> Deserialize<'a>,
    NominalSection<I>: for<'a> Deserialize<'a>,
{
    const FIRST: bool = true;
    super::fields_as_keys!(kind, rate, input, model, integral, impedance, energy_tank, admittance, hybrid, observer);
}

impl<const N: usize, I> ControllerSettings<N, I> {
    /// The interaction laws' tables checked (`controller.<table>.<key>`, value, range).
    pub(crate) fn validate_laws(&self, v: &mut Validator) {
        self.integral.problems(&mut v.core("controller.integral"));
        self.impedance.problems(&mut v.core("controller.impedance"));
        self.energy_tank.problems(&mut v.core("controller.energy_tank"));
        self.admittance.problems(&mut v.core("controller.admittance"));
        self.hybrid.problems(&mut v.core("controller.hybrid"));
        self.observer.problems(&mut v.core("controller.observer"));
    }
}

/// `[controller.model]` (extension): the parameters the controller is built from, each defaulting
/// to the `[plant]` value, so that model uncertainty (true plant != nominal) can be studied. `I`:
/// the family's inertia (planar a number about z, 3-D the body diagonal).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct NominalSection<I = f64> {
    pub uav_mass: Option<f64>,
    pub uav_inertia: Option<I>,
    pub link_mass: Option<f64>,
    pub link_inertia: Option<I>,
    pub effector_mass: Option<f64>,
    pub effector_inertia: Option<I>,
    pub r: Option<f64>,
    pub h: Option<f64>,
    pub c: Option<f64>,
}

/// A family's inertia as written: a number or the components of a diagonal, checked alike.
pub trait InertiaValue: Copy {
    /// The dotted-key suffix (`""` or `"[i]"`) and value of each component.
    fn components(&self) -> Vec<(String, f64)>;
}

impl InertiaValue for f64 {
    fn components(&self) -> Vec<(String, f64)> {
        vec![(String::new(), *self)]
    }
}

impl<const N: usize> InertiaValue for [f64; N] {
    fn components(&self) -> Vec<(String, f64)> {
        self.iter().enumerate().map(|(i, x)| (format!("[{i}]"), *x)).collect()
    }
}

impl<I: InertiaValue> NominalSection<I> {
    pub(crate) fn validate(&self, v: &mut Validator) {
        let nm = self;
        for (key, val) in [
            ("controller.model.uav_mass", nm.uav_mass),
            ("controller.model.effector_mass", nm.effector_mass),
            ("controller.model.c", nm.c),
        ] {
            if let Some(x) = val {
                v.positive(key, x);
            }
        }
        if let Some(x) = nm.link_mass {
            v.non_negative("controller.model.link_mass", x);
        }
        for (key, val, positive) in [
            ("controller.model.uav_inertia", nm.uav_inertia, true),
            ("controller.model.link_inertia", nm.link_inertia, false),
            ("controller.model.effector_inertia", nm.effector_inertia, false),
        ] {
            for (index, x) in val.iter().flat_map(InertiaValue::components) {
                let key = format!("{key}{index}");
                if positive {
                    v.positive(&key, x);
                } else {
                    v.non_negative(&key, x);
                }
            }
        }
        for (key, val) in [("controller.model.r", nm.r), ("controller.model.h", nm.h)] {
            if let Some(x) = val {
                v.finite(key, x);
            }
        }
    }
}

/// `NominalSection<$inertia>::apply` for a family's parameters `$params`, which have the paper's
/// nine mechanical fields (masses, inertias of type `$inertia`, r, h, c): written once for the
/// planar `PlantParams` and the 3-D `Params3`.
macro_rules! nominal_apply {
    ($inertia:ty, $params:ident) => {
        impl $crate::scenario::NominalSection<$inertia> {
            /// The nominal parameters: the plant's, overridden where the section sets a value.
            pub fn apply(&self, plant: &$params) -> $params {
                $params {
                    uav_mass: self.uav_mass.unwrap_or(plant.uav_mass),
                    uav_inertia: self.uav_inertia.unwrap_or(plant.uav_inertia),
                    link_mass: self.link_mass.unwrap_or(plant.link_mass),
                    link_inertia: self.link_inertia.unwrap_or(plant.link_inertia),
                    effector_mass: self.effector_mass.unwrap_or(plant.effector_mass),
                    effector_inertia: self.effector_inertia.unwrap_or(plant.effector_inertia),
                    r: self.r.unwrap_or(plant.r),
                    h: self.h.unwrap_or(plant.h),
                    c: self.c.unwrap_or(plant.c),
                    ..*plant
                }
            }
        }
    };
}
pub(crate) use nominal_apply;

nominal_apply!(f64, PlantParams);

impl ControllerSettings<4, f64> {
    /// The shipped controller. The one conversion of `[controller]`: the file names a law and
    /// gives one set of star gains, where the core has one [`NestedSaturation`] per loop (levels
    /// eps_m and eps), the nominal masses inside each law and the kappa_m sign as a number.
    pub fn controller(&self, k: &Gains, n: &PlantParams, limits: ActuatorLimits) -> ShippedController {
        ShippedController {
            kind: match self.kind {
                ControllerName::Paper => ControllerKind::Paper,
                ControllerName::VtolBaseline => ControllerKind::VtolBaseline,
                ControllerName::OpenLoop => ControllerKind::OpenLoop(Input::from_array(self.input)),
                ControllerName::PaperIntegral => ControllerKind::PaperIntegral(self.integral),
                ControllerName::Impedance => ControllerKind::Impedance(self.impedance),
                ControllerName::EnergyTank => ControllerKind::EnergyTank(self.energy_tank),
                ControllerName::Admittance => ControllerKind::Admittance(self.admittance),
                ControllerName::HybridForce => ControllerKind::HybridForce(self.hybrid),
                ControllerName::ObserverForce => ControllerKind::ObserverForce(self.observer),
            },
            arm: ArmLaw {
                gains: NestedSaturation::scheduled(k.k1, k.k2, k.lambda1, k.lambda2, k.epsilon_m),
                mass: n.effector_mass,
                gravity: n.gravity,
                kappa_sign: match k.kappa_m_sign {
                    KappaSign::Stabilizing => -1.0,
                    KappaSign::Printed => 1.0,
                },
            },
            position: PositionLaw {
                gains: NestedSaturation::scheduled(k.k1, k.k2, k.lambda1, k.lambda2, k.epsilon),
                mass: n.uav_mass,
                gravity: n.gravity,
            },
            attitude: AttitudeLaw { kp: k.kp, kd: k.kd, r: n.r, h: n.h, c: n.c },
            limits,
        }
    }
}
