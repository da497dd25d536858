//! Physical parameters of the aerial manipulator (Table I) and actuator ranges.

/// Mechanical parameters, Sec. II and Table I.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantParams {
    /// Gravity g [m/s^2].
    pub gravity: f64,
    /// UAV mass M [kg].
    pub uav_mass: f64,
    /// UAV pitch inertia J_uav [kg m^2].
    pub uav_inertia: f64,
    /// Link mass m_m [kg], a point mass at O_m (full model only).
    pub link_mass: f64,
    /// Link inertia J_m [kg m^2] (full model only).
    pub link_inertia: f64,
    /// End-effector mass m_e [kg], the `m` of eqs. (4)-(7), a point mass at O_e.
    pub effector_mass: f64,
    /// End-effector inertia J_e [kg m^2] (full model only).
    pub effector_inertia: f64,
    /// Lateral offset r of the arm base plate from the c.g. [m] (r_b = [r, 0]).
    pub r: f64,
    /// Vertical offset h of the arm base plate below the c.g. [m] (h_b = [0, -h]).
    pub h: f64,
    /// Distance c from the c.g. to the flap force application point [m] (c_b = [0, -c]).
    pub c: f64,
    /// Diagonal of the viscous friction matrix D, order of q [N s/m, N m s].
    pub damping: [f64; 5],
}

impl PlantParams {
    /// Table I of the paper, with the contract's defaults for the quantities it does not list.
    pub const TABLE_I: Self = Self {
        gravity: 9.81,
        uav_mass: 1.8,
        uav_inertia: 0.019,
        link_mass: 0.01,
        link_inertia: 1e-4,
        effector_mass: 0.1,
        effector_inertia: 1e-4,
        r: 0.15,
        h: 0.0,
        c: 0.2,
        damping: [0.0; 5],
    };

    /// Total mass M + m_m + m_e [kg].
    pub fn total_mass(&self) -> f64 {
        self.uav_mass + self.link_mass + self.effector_mass
    }
}

impl Default for PlantParams {
    fn default() -> Self {
        Self::TABLE_I
    }
}

/// A closed actuator range `[lo, hi]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Range {
    /// A range `[lo, hi]`.
    pub const fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }
    /// Clamp `v` into the range; reports whether it was clamped.
    #[inline]
    pub fn clamp(&self, v: f64) -> (f64, bool) {
        if v < self.lo {
            (self.lo, true)
        } else if v > self.hi {
            (self.hi, true)
        } else {
            (v, false)
        }
    }
    /// Whether `v` lies inside the range.
    pub fn contains(&self, v: f64) -> bool {
        self.lo <= v && v <= self.hi
    }
}

/// Actuator ranges of Table I: every commanded input is clamped to these.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorLimits {
    /// Thrust range T_sat [N].
    pub thrust: Range,
    /// Flap force range F_sat [N].
    pub flap: Range,
    /// Joint force range f_m^sat [N].
    pub f_m: Range,
    /// Joint force range f_e^sat [N].
    pub f_e: Range,
}

impl ActuatorLimits {
    /// Table I: T in [0, 30] N, F in [-3, 3] N, f_m, f_e in [-7, 7] N.
    pub const TABLE_I: Self = Self {
        thrust: Range::new(0.0, 30.0),
        flap: Range::new(-3.0, 3.0),
        f_m: Range::new(-7.0, 7.0),
        f_e: Range::new(-7.0, 7.0),
    };
}

impl Default for ActuatorLimits {
    fn default() -> Self {
        Self::TABLE_I
    }
}
