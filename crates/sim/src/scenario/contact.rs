//! `[contact]` of every family: the contact law's keys, written once ([`ContactOf`]), over the
//! family's wall geometry: the planar wall x_bar(t) ([`WallX`], `wall_x`), the 3-D plane
//! ([`crate::spatial::scenario::WallPlane`], `wall_point`, `wall_normal`).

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

/// A family's wall geometry in `[contact]` (its keys read as [`ExtraKeys`], listed after
/// `model` in messages) checks its own values.
pub(crate) trait WallCheck {
    /// Every problem of the geometry's values (`contact.<key>`, value, range).
    fn validate(&self, v: &mut Validator);
}

/// `[contact]` of any family: the law (`model`, `stiffness`, `damping`, `exponent`), whether the
/// wall may pull, its friction, and the wall's geometry `W` (the family's keys).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(remote = "Self", default, deny_unknown_fields, bound(deserialize = "ContactOf<W>: Default"))]
pub struct ContactOf<W> {
    /// `"none"`, `"kelvin-voigt"`, `"hunt-crossley"`.
    pub model: ContactName,
    /// The wall's geometry (the planar `wall_x`, the 3-D `wall_point` and `wall_normal`).
    #[serde(skip)]
    pub geometry: W,
    /// k [N/m] (HC: N/m^n).
    pub stiffness: f64,
    /// b [N s/m] (HC: lambda).
    pub damping: f64,
    /// n, Hunt-Crossley only.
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

impl<'de, W: ExtraKeys> Deserialize<'de> for ContactOf<W> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut geometry = W::default();
        let c = ContactOf::<W>::deserialize(keyed::intercept(d, &mut geometry))?;
        Ok(Self { geometry, ..c })
    }
}

impl<W: Default> Default for ContactOf<W> {
    fn default() -> Self {
        Self {
            model: ContactName::None,
            geometry: W::default(),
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

impl<W> ContactOf<W> {
    /// The core's law (the one conversion of the law's keys: the file has flat keys where the
    /// core has the [`ContactLaw`] enum, whose variants carry only the parameters their law uses);
    /// `None` without a law (no wall).
    pub fn law(&self) -> Option<ContactLaw> {
        let c = self;
        match c.model {
            ContactName::None => None,
            ContactName::KelvinVoigt => Some(ContactLaw::KelvinVoigt { stiffness: c.stiffness, damping: c.damping }),
            ContactName::HuntCrossley => {
                Some(ContactLaw::HuntCrossley { stiffness: c.stiffness, damping: c.damping, exponent: c.exponent })
            }
        }
    }

    /// The wall's friction (the `friction_*` keys as the core's struct).
    pub fn friction(&self) -> aeroarm_core::contact::Friction {
        aeroarm_core::contact::Friction {
            viscous: self.friction_viscous,
            coulomb: self.friction_coulomb,
            velocity_scale: self.friction_velocity,
        }
    }

    pub(crate) fn validate(&self, v: &mut Validator)
    where
        W: WallCheck,
    {
        let c = self;
        c.geometry.validate(v);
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

/// The planar wall's geometry: `wall_x`, x_bar(t) \[m\].
#[derive(Clone, Debug, PartialEq)]
pub struct WallX {
    /// x_bar(t) \[m\]: a number (a fixed wall), or a knot list or a sine (a moving wall, see
    /// [`ContactSection::wall_motion`]).
    pub wall_x: SignalSpec,
}

impl Default for WallX {
    fn default() -> Self {
        Self { wall_x: SignalSpec::Constant(1.0) }
    }
}

impl ExtraKeys for WallX {
    const KEYS: &'static [&'static str] = &["wall_x"];
    const FIRST: bool = true;
    const AFTER: usize = 1;
    fn read<'de, A: serde::de::MapAccess<'de>>(&mut self, _key: &str, map: &mut A) -> Result<(), A::Error> {
        self.wall_x = map.next_value()?;
        Ok(())
    }
}

impl WallCheck for WallX {
    fn validate(&self, v: &mut Validator) {
        v.signal("contact.wall_x", &self.wall_x);
    }
}

/// `[contact]` of a planar scenario: the wall x_bar(t) and its contact law.
pub type ContactSection = ContactOf<WallX>;

impl ContactSection {
    /// The core's wall (at t = 0 for a moving wall: position x_bar(0), velocity x_bar_dot(0));
    /// without a law there is no wall.
    pub fn wall(&self) -> Wall {
        let Some(law) = self.law() else { return Wall::NONE };
        let at0 = self.geometry.wall_x.signal().sample(0.0);
        Wall { x: at0.value, velocity: at0.d1, law, unilateral: self.unilateral, friction: self.friction() }
    }

    /// The wall position x-bar \[m\] (at t = 0 for a moving wall), `None` without a wall.
    pub fn wall_x(&self) -> Option<f64> {
        (self.model != ContactName::None).then(|| self.wall_x_at(0.0))
    }

    /// The written `wall_x` at time `t` \[s\] (x_bar(t) \[m\], whether or not there is a wall).
    pub fn wall_x_at(&self, t: f64) -> f64 {
        self.geometry.wall_x.signal().sample(t).value
    }

    /// The wall's motion x_bar(t) for the runner ([`crate::runner::Model::wall_motion`]): `None`
    /// for a fixed wall (`wall_x` a number) or no wall, so that a fixed wall takes the plant's
    /// path untouched; the knot list or sine otherwise (even one that never moves).
    pub fn wall_motion(&self) -> Option<SignalSpec> {
        match self.geometry.wall_x {
            _ if self.model == ContactName::None => None,
            SignalSpec::Constant(_) => None,
            ref moving => Some(moving.clone()),
        }
    }
}
