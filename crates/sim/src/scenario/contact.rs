//! `[contact]` of a planar scenario: the wall x_bar(t) and its contact law.

use super::*;

/// `contact.model`
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum ContactName {
    #[default]
    None,
    KelvinVoigt,
    HuntCrossley,
}

/// `[contact]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ContactSection {
    pub model: ContactName,
    /// x_bar(t) \[m\]: a number (a fixed wall), or a knot list or a sine (a moving wall, see
    /// [`ContactSection::wall_motion`]).
    pub wall_x: SignalSpec,
    pub stiffness: f64,
    pub damping: f64,
    pub exponent: f64,
    /// Extension: `false` lets the wall pull while penetrated (default `true`, never pulls).
    pub unilateral: bool,
    /// Extension: viscous friction along the wall mu_v [N s/m] (default 0).
    pub friction_viscous: f64,
    /// Extension: Coulomb friction coefficient mu [-] (default 0).
    pub friction_coulomb: f64,
    /// Extension: Coulomb regularization velocity v_s [m/s] (default 1e-3).
    pub friction_velocity: f64,
}

impl ContactSection {
    /// The core's wall (at t = 0 for a moving wall: position x_bar(0), velocity x_bar_dot(0)). The
    /// one conversion of `[contact]`: the file has flat keys (`model`, `wall_x`, `stiffness`,
    /// `damping`, `exponent`, `friction_*`) where the core has the [`ContactLaw`] enum, whose
    /// variants carry only the parameters their law uses, and a
    /// [`Friction`](aeroarm_core::contact::Friction) struct; without a law there is no wall.
    pub fn wall(&self) -> Wall {
        let c = self;
        let law = match c.model {
            ContactName::None => return Wall::NONE,
            ContactName::KelvinVoigt => ContactLaw::KelvinVoigt { stiffness: c.stiffness, damping: c.damping },
            ContactName::HuntCrossley => {
                ContactLaw::HuntCrossley { stiffness: c.stiffness, damping: c.damping, exponent: c.exponent }
            }
        };
        let friction = aeroarm_core::contact::Friction {
            viscous: c.friction_viscous,
            coulomb: c.friction_coulomb,
            velocity_scale: c.friction_velocity,
        };
        let at0 = c.wall_x.signal().sample(0.0);
        Wall { x: at0.value, velocity: at0.d1, law, unilateral: c.unilateral, friction }
    }

    /// The wall position x-bar \[m\] (at t = 0 for a moving wall), `None` without a wall.
    pub fn wall_x(&self) -> Option<f64> {
        (self.model != ContactName::None).then(|| self.wall_x_at(0.0))
    }

    /// The written `wall_x` at time `t` \[s\] (x_bar(t) \[m\], whether or not there is a wall).
    pub fn wall_x_at(&self, t: f64) -> f64 {
        self.wall_x.signal().sample(t).value
    }

    /// The wall's motion x_bar(t) for the runner ([`crate::runner::Model::wall_motion`]): `None`
    /// for a fixed wall (`wall_x` a number) or no wall, so that a fixed wall takes the plant's
    /// path untouched; the knot list or sine otherwise (even one that never moves).
    pub fn wall_motion(&self) -> Option<SignalSpec> {
        match self.wall_x {
            _ if self.model == ContactName::None => None,
            SignalSpec::Constant(_) => None,
            ref moving => Some(moving.clone()),
        }
    }

    pub(crate) fn validate(&self, v: &mut Validator) {
        let c = self;
        v.signal("contact.wall_x", &c.wall_x);
        v.non_negative("contact.stiffness", c.stiffness);
        v.non_negative("contact.damping", c.damping);
        if !(c.exponent.is_finite() && c.exponent > 0.0 && c.exponent <= 10.0) {
            v.fail("contact.exponent", c.exponent, "a number in (0, 10]");
        }
        v.non_negative("contact.friction_viscous", c.friction_viscous);
        v.non_negative("contact.friction_coulomb", c.friction_coulomb);
        v.positive("contact.friction_velocity", c.friction_velocity);
    }
}

impl Default for ContactSection {
    fn default() -> Self {
        Self {
            model: ContactName::None,
            wall_x: SignalSpec::Constant(1.0),
            stiffness: 1000.0,
            damping: 10.0,
            exponent: 1.5,
            unilateral: true,
            friction_viscous: 0.0,
            friction_coulomb: 0.0,
            friction_velocity: 1e-3,
        }
    }
}
