//! The sensor models of `aeroarm px4` (docs/px4.md, "Sensor models"): what HIL_SENSOR, HIL_GPS
//! and HIL_STATE_QUATERNION carry, from the true state, in PX4's frames (NED, FRD;
//! [`super::frames`]). Every model is seeded (the same seed gives the same noise) and each draws
//! from its own stream (`seed ^` a constant per sensor), so changing one sensor's rate or noise
//! leaves the others' noise as it was. `noise = false` makes every reading the true value.
//!
//! - **IMU** (accelerometer, gyroscope; per axis, FRD): `y_k = x(t_k) + b_k + (N / sqrt(dt)) n_k`,
//!   `b_{k+1} = b_k + B sqrt(dt) m_k`, `b_0 = 0`, with `n_k`, `m_k` independent standard
//!   normals, `N` the noise density and `B` the bias random walk, `dt` the time since the last
//!   sample. The discretisation of white noise of density `N` and of a Wiener bias of intensity
//!   `B` (the model of the Kalibr/IMU-noise convention, which Gazebo classic's IMU plugin
//!   follows, without its bias correlation time). The accelerometer reads the **specific force**
//!   `R^T (p_ddot - g0)` at the base link's origin, the gyroscope the body rates.
//! - **Magnetometer**: a constant Earth field `B_ned` \[gauss\], read in FRD, `R_ned_frd^T B_ned`,
//!   plus white noise of standard deviation `mag_sigma`.
//! - **Barometer**: the ISA troposphere (ISO 2533): `T = T0 - L h`, `p = p0 (T / T0)^(g0 M / (R* L))`
//!   with `T0 = 288.15 K`, `L = 0.0065 K/m`, `p0 = 101325 Pa`, exponent 5.255877, `h` the
//!   altitude above mean sea level (home altitude + z); the pressure gets white noise of
//!   standard deviation `baro_sigma` \[Pa\]; `pressure_alt` is the ISA altitude of the noisy
//!   pressure, `temperature` the ISA temperature.
//! - **GPS**: latitude and longitude from the ENU position about the home point on a local
//!   tangent plane (the WGS-84 equatorial radius, `lat = lat0 + north / R`, `lon = lon0 + east /
//!   (R cos lat0)`: under 1 mm from the ellipsoid over the few hundred metres a scenario
//!   flies), altitude MSL; white noise `gps_sigma_h`, `gps_sigma_v` \[m\] on the position and
//!   `gps_sigma_vel` \[m/s\] on the NED velocity.

use nalgebra::Vector3;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64Mcg;

/// ISA sea-level temperature T0 \[K\].
pub const ISA_T0: f64 = 288.15;
/// ISA sea-level pressure p0 \[Pa\].
pub const ISA_P0: f64 = 101_325.0;
/// ISA troposphere lapse rate L \[K/m\].
pub const ISA_LAPSE: f64 = 0.0065;
/// ISA exponent `g0 M / (R* L)` (9.80665 * 0.0289644 / (8.3144598 * 0.0065)).
pub const ISA_EXPONENT: f64 = 5.255_877;
/// The WGS-84 equatorial radius \[m\].
pub const EARTH_RADIUS: f64 = 6_378_137.0;

/// ISA pressure \[Pa\] at altitude `h` \[m\] (troposphere).
#[inline]
pub fn isa_pressure(h: f64) -> f64 {
    ISA_P0 * ((ISA_T0 - ISA_LAPSE * h) / ISA_T0).powf(ISA_EXPONENT)
}

/// ISA temperature \[K\] at altitude `h` \[m\].
#[inline]
pub fn isa_temperature(h: f64) -> f64 {
    ISA_T0 - ISA_LAPSE * h
}

/// ISA altitude \[m\] of a pressure `p` \[Pa\] (the inverse of [`isa_pressure`]).
#[inline]
pub fn isa_altitude(p: f64) -> f64 {
    ISA_T0 / ISA_LAPSE * (1.0 - (p / ISA_P0).powf(1.0 / ISA_EXPONENT))
}

/// Where the local frame's origin is on the Earth, and the field there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Home {
    /// Latitude \[deg\].
    pub lat: f64,
    /// Longitude \[deg\].
    pub lon: f64,
    /// Altitude MSL of z = 0 \[m\].
    pub alt: f64,
    /// The Earth's magnetic field there, NED \[gauss\].
    pub field_ned: [f64; 3],
}

impl Default for Home {
    /// PX4 SITL's default home (Zurich: `PX4_HOME_LAT` 47.397742, `PX4_HOME_LON` 8.545594,
    /// `PX4_HOME_ALT` 488 m) and a field of 0.48 gauss, inclination 63.5 deg, declination
    /// 3.0 deg east there (rounded World Magnetic Model values; PX4's checks compare with its own
    /// table with tolerances far wider than the rounding).
    fn default() -> Self {
        let (b, inc, dec) = (0.48f64, 63.5f64.to_radians(), 3.0f64.to_radians());
        Home {
            lat: 47.397742,
            lon: 8.545594,
            alt: 488.0,
            field_ned: [b * inc.cos() * dec.cos(), b * inc.cos() * dec.sin(), b * inc.sin()],
        }
    }
}

impl Home {
    /// `(lat, lon)` \[deg\] of the point `east`, `north` \[m\] from home (module docs).
    pub fn lat_lon(&self, east: f64, north: f64) -> (f64, f64) {
        let lat = self.lat + (north / EARTH_RADIUS).to_degrees();
        let lon = self.lon + (east / (EARTH_RADIUS * self.lat.to_radians().cos())).to_degrees();
        (lat, lon)
    }
}

/// Noise levels (docs/px4.md gives the defaults' source).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoiseConfig {
    /// Draw noise at all (false: every reading is the true value).
    pub noise: bool,
    /// Seed of every stream.
    pub seed: u64,
    /// Gyroscope noise density \[rad/s/sqrt(Hz)\].
    pub gyro_density: f64,
    /// Gyroscope bias random walk \[rad/s^2/sqrt(Hz)\].
    pub gyro_bias_walk: f64,
    /// Accelerometer noise density \[m/s^2/sqrt(Hz)\].
    pub accel_density: f64,
    /// Accelerometer bias random walk \[m/s^3/sqrt(Hz)\].
    pub accel_bias_walk: f64,
    /// Magnetometer noise, standard deviation \[gauss\].
    pub mag_sigma: f64,
    /// Barometer noise, standard deviation \[Pa\].
    pub baro_sigma: f64,
    /// GPS horizontal position noise, standard deviation \[m\].
    pub gps_sigma_h: f64,
    /// GPS vertical position noise, standard deviation \[m\].
    pub gps_sigma_v: f64,
    /// GPS velocity noise, standard deviation \[m/s\].
    pub gps_sigma_vel: f64,
}

impl Default for NoiseConfig {
    /// The IMU's densities and walks are those of the Gazebo classic IMU plugin's configuration
    /// of PX4's Iris in PX4-SITL_gazebo-classic (gyro 0.0003394 rad/s/sqrt(Hz) and 3.8785e-5 rad/s^2/sqrt(Hz), accelerometer
    /// 0.004 m/s^2/sqrt(Hz) and 0.006 m/s^3/sqrt(Hz)); the others are aeroarm's choices of the
    /// order of a hobby-grade unit (docs/px4.md).
    fn default() -> Self {
        NoiseConfig {
            noise: true,
            seed: 0,
            gyro_density: 0.0003394,
            gyro_bias_walk: 3.8785e-5,
            accel_density: 0.004,
            accel_bias_walk: 0.006,
            mag_sigma: 0.005,
            baro_sigma: 1.2,
            gps_sigma_h: 0.3,
            gps_sigma_v: 0.5,
            gps_sigma_vel: 0.05,
        }
    }
}

/// The streams (`seed ^` these).
const GYRO_STREAM: u64 = 0x6779_726f;
const ACCEL_STREAM: u64 = 0x6163_6365_6c00;
const MAG_STREAM: u64 = 0x6d61_6700;
const BARO_STREAM: u64 = 0x6261_726f;
const GPS_STREAM: u64 = 0x6770_7300;

/// White noise plus a random-walk bias on three axes (module docs).
#[derive(Clone, Debug)]
pub struct NoisyAxes {
    /// Noise density \[unit/sqrt(Hz)\].
    pub density: f64,
    /// Bias random walk \[unit/s/sqrt(Hz)\].
    pub bias_walk: f64,
    /// The bias now.
    pub bias: Vector3<f64>,
    rng: Pcg64Mcg,
}

impl NoisyAxes {
    /// Axes with zero initial bias on the stream `seed`.
    pub fn new(density: f64, bias_walk: f64, seed: u64) -> Self {
        NoisyAxes { density, bias_walk, bias: Vector3::zeros(), rng: Pcg64Mcg::seed_from_u64(seed) }
    }

    /// The reading of `x` a time `dt` \[s\] after the previous one: `x + b + N / sqrt(dt) n`,
    /// then the bias walks on by `B sqrt(dt) m`.
    pub fn read(&mut self, x: &Vector3<f64>, dt: f64) -> Vector3<f64> {
        let mut y = *x + self.bias;
        for i in 0..3 {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            y[i] += self.density / dt.sqrt() * n;
        }
        for i in 0..3 {
            let m: f64 = StandardNormal.sample(&mut self.rng);
            self.bias[i] += self.bias_walk * dt.sqrt() * m;
        }
        y
    }
}

/// White noise of one standard deviation per component.
#[derive(Clone, Debug)]
struct White {
    rng: Pcg64Mcg,
}

impl White {
    fn new(seed: u64) -> Self {
        White { rng: Pcg64Mcg::seed_from_u64(seed) }
    }
    fn draw(&mut self, sigma: f64) -> f64 {
        let n: f64 = StandardNormal.sample(&mut self.rng);
        sigma * n
    }
}

/// What the true state gives the sensors at a sample, in aeroarm's frames (ENU, FLU).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Truth {
    /// Base position, ENU \[m\].
    pub position: Vector3<f64>,
    /// Base velocity, ENU \[m/s\].
    pub velocity: Vector3<f64>,
    /// Base acceleration p_ddot, ENU \[m/s^2\].
    pub acceleration: Vector3<f64>,
    /// Rotation body (FLU) to inertial (ENU).
    pub rotation: nalgebra::Matrix3<f64>,
    /// Body rates, FLU \[rad/s\].
    pub body_rates: Vector3<f64>,
    /// Gravity g0, ENU \[m/s^2\] (`[0, 0, -g]`).
    pub gravity: Vector3<f64>,
}

impl Truth {
    /// The specific force at the base origin, FLU \[m/s^2\]: `R^T (p_ddot - g0)`.
    pub fn specific_force_flu(&self) -> Vector3<f64> {
        self.rotation.transpose() * (self.acceleration - self.gravity)
    }
}

/// The IMU's reading, FRD.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuReading {
    /// Specific force \[m/s^2\].
    pub accel: Vector3<f64>,
    /// Body rates \[rad/s\].
    pub gyro: Vector3<f64>,
}

/// The barometer's reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaroReading {
    /// Static pressure \[Pa\].
    pub pressure: f64,
    /// ISA altitude of that pressure \[m\].
    pub pressure_alt: f64,
    /// Temperature \[degC\].
    pub temperature: f64,
}

/// The GPS's reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GpsReading {
    /// Latitude \[deg\].
    pub lat: f64,
    /// Longitude \[deg\].
    pub lon: f64,
    /// Altitude MSL \[m\].
    pub alt: f64,
    /// Velocity, NED \[m/s\].
    pub vel_ned: Vector3<f64>,
}

/// Every sensor of the vehicle (module docs).
#[derive(Clone, Debug)]
pub struct Sensors {
    /// Noise levels and seed.
    pub config: NoiseConfig,
    /// The home point and its field.
    pub home: Home,
    gyro: NoisyAxes,
    accel: NoisyAxes,
    mag: White,
    baro: White,
    gps: White,
}

impl Sensors {
    /// The sensors of `config` at `home`.
    pub fn new(config: NoiseConfig, home: Home) -> Self {
        let s = config.seed;
        let on = if config.noise { 1.0 } else { 0.0 };
        Sensors {
            config,
            home,
            gyro: NoisyAxes::new(on * config.gyro_density, on * config.gyro_bias_walk, s ^ GYRO_STREAM),
            accel: NoisyAxes::new(on * config.accel_density, on * config.accel_bias_walk, s ^ ACCEL_STREAM),
            mag: White::new(s ^ MAG_STREAM),
            baro: White::new(s ^ BARO_STREAM),
            gps: White::new(s ^ GPS_STREAM),
        }
    }

    fn sigma(&self, s: f64) -> f64 {
        if self.config.noise {
            s
        } else {
            0.0
        }
    }

    /// The IMU a time `dt` \[s\] after its previous sample.
    pub fn imu(&mut self, truth: &Truth, dt: f64) -> ImuReading {
        let f = super::frames::flu_to_frd(&truth.specific_force_flu());
        let w = super::frames::flu_to_frd(&truth.body_rates);
        ImuReading { accel: self.accel.read(&f, dt), gyro: self.gyro.read(&w, dt) }
    }

    /// The magnetometer, FRD \[gauss\].
    pub fn mag(&mut self, truth: &Truth) -> Vector3<f64> {
        let r = super::frames::rotation_ned_frd(&truth.rotation);
        let b = r.transpose() * Vector3::from(self.home.field_ned);
        let s = self.sigma(self.config.mag_sigma);
        b + Vector3::new(self.mag.draw(s), self.mag.draw(s), self.mag.draw(s))
    }

    /// The barometer.
    pub fn baro(&mut self, truth: &Truth) -> BaroReading {
        let h = self.home.alt + truth.position[2];
        let s = self.sigma(self.config.baro_sigma);
        let p = isa_pressure(h) + self.baro.draw(s);
        BaroReading { pressure: p, pressure_alt: isa_altitude(p), temperature: isa_temperature(h) - 273.15 }
    }

    /// The GPS.
    pub fn gps(&mut self, truth: &Truth) -> GpsReading {
        let (sh, sv, svel) = (
            self.sigma(self.config.gps_sigma_h),
            self.sigma(self.config.gps_sigma_v),
            self.sigma(self.config.gps_sigma_vel),
        );
        let east = truth.position[0] + self.gps.draw(sh);
        let north = truth.position[1] + self.gps.draw(sh);
        let up = truth.position[2] + self.gps.draw(sv);
        let (lat, lon) = self.home.lat_lon(east, north);
        let v = super::frames::enu_to_ned(&truth.velocity);
        let vel_ned = Vector3::new(v[0] + self.gps.draw(svel), v[1] + self.gps.draw(svel), v[2] + self.gps.draw(svel));
        GpsReading { lat, lon, alt: self.home.alt + up, vel_ned }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isa_against_the_standard_table() {
        // ISO 2533 / the U.S. Standard Atmosphere 1976: 101325 Pa at 0 m, 89874.6 Pa and 281.65 K
        // at 1000 m, 54019.9 Pa at 5000 m
        assert_eq!(isa_pressure(0.0), ISA_P0);
        assert!((isa_pressure(1000.0) - 89_874.6).abs() < 0.5, "{}", isa_pressure(1000.0));
        assert!((isa_temperature(1000.0) - 281.65).abs() < 1e-12);
        assert!((isa_pressure(5000.0) - 54_019.9).abs() < 2.0, "{}", isa_pressure(5000.0));
        for h in [-100.0, 0.0, 488.0, 1234.5, 8000.0] {
            assert!((isa_altitude(isa_pressure(h)) - h).abs() < 1e-8);
        }
        // near the ground, about 12 Pa per metre
        let dp = isa_pressure(488.0) - isa_pressure(489.0);
        assert!((11.0..12.5).contains(&dp), "{dp}");
    }

    #[test]
    fn gps_tangent_plane_by_hand() {
        let home = Home::default();
        // one degree of latitude is R pi / 180 = 111319.49 m on the sphere of radius R
        let (lat, lon) = home.lat_lon(0.0, EARTH_RADIUS * core::f64::consts::PI / 180.0);
        assert!((lat - (home.lat + 1.0)).abs() < 1e-12 && lon == home.lon);
        let (lat, lon) = home.lat_lon(1000.0, 0.0);
        let want = home.lon + (1000.0 / (EARTH_RADIUS * 47.397742f64.to_radians().cos())).to_degrees();
        assert!(lat == home.lat && (lon - want).abs() < 1e-15);
        // the field's strength and inclination are the ones documented
        let b = Vector3::from(home.field_ned);
        assert!((b.norm() - 0.48).abs() < 1e-15);
        assert!(((b[2] / b.xy().norm()).atan().to_degrees() - 63.5).abs() < 1e-12);
    }

    /// White noise of density N sampled every dt has the standard deviation N / sqrt(dt), and
    /// the bias random walk's variance grows as B^2 t (independent increments).
    #[test]
    fn imu_noise_statistics_and_bias_walk() {
        let (density, walk, dt) = (0.004, 0.006, 0.004);
        let n = 200_000;
        let mut axes = NoisyAxes::new(density, 0.0, 7);
        let (mut sum, mut sq) = (0.0, 0.0);
        for _ in 0..n {
            let y = axes.read(&Vector3::new(1.0, 0.0, 0.0), dt);
            sum += y[0] - 1.0;
            sq += (y[0] - 1.0) * (y[0] - 1.0);
        }
        let mean = sum / n as f64;
        let sd = (sq / n as f64 - mean * mean).sqrt();
        let want = density / dt.sqrt();
        // the sample sd of n normals is within 1 % of sigma with probability > 0.99 for n = 2e5
        assert!((sd / want - 1.0).abs() < 0.01, "sd {sd} vs {want}");
        assert!(mean.abs() < 4.0 * want / (n as f64).sqrt(), "mean {mean}");

        // the bias after T = steps dt over many independent walks (3 axes x runs)
        let (runs, steps) = (2000, 250);
        let mut finals = Vec::new();
        for r in 0..runs {
            let mut a = NoisyAxes::new(0.0, walk, 1000 + r);
            for _ in 0..steps {
                a.read(&Vector3::zeros(), dt);
            }
            finals.extend(a.bias.iter().copied());
        }
        let t = steps as f64 * dt;
        let var = finals.iter().map(|b| b * b).sum::<f64>() / finals.len() as f64;
        // var's relative standard error is sqrt(2 / 6000) = 1.8 %: 4 sigma is 7.3 %
        assert!((var / (walk * walk * t) - 1.0).abs() < 0.075, "var {var} vs {}", walk * walk * t);
        // with no bias walk and no density the reading is exact
        let mut exact = NoisyAxes::new(0.0, 0.0, 1);
        assert_eq!(exact.read(&Vector3::new(0.1, 0.2, 0.3), dt), Vector3::new(0.1, 0.2, 0.3));
    }

    #[test]
    fn seeded_and_switchable() {
        let truth = Truth {
            position: Vector3::new(1.0, 2.0, 3.0),
            velocity: Vector3::new(0.1, 0.2, 0.3),
            acceleration: Vector3::zeros(),
            rotation: nalgebra::Matrix3::identity(),
            body_rates: Vector3::new(0.01, 0.02, 0.03),
            gravity: Vector3::new(0.0, 0.0, -9.81),
        };
        let mut a = Sensors::new(NoiseConfig::default(), Home::default());
        let mut b = Sensors::new(NoiseConfig::default(), Home::default());
        let mut c = Sensors::new(NoiseConfig { seed: 1, ..NoiseConfig::default() }, Home::default());
        let (ra, rb, rc) = (a.imu(&truth, 0.004), b.imu(&truth, 0.004), c.imu(&truth, 0.004));
        assert_eq!(ra, rb);
        assert_ne!(ra, rc);
        // noise off: the true values, in FRD (level at rest: z_acc = -g)
        let mut off = Sensors::new(NoiseConfig { noise: false, ..NoiseConfig::default() }, Home::default());
        let imu = off.imu(&truth, 0.004);
        assert_eq!(imu.accel, Vector3::new(0.0, 0.0, -9.81));
        assert_eq!(imu.gyro, Vector3::new(0.01, -0.02, -0.03));
        let g = off.gps(&truth);
        assert_eq!(g.alt, 491.0);
        assert_eq!(g.vel_ned, Vector3::new(0.2, 0.1, -0.3));
        assert_eq!(off.baro(&truth).pressure, isa_pressure(491.0));
        // level, nose east: the field's north component is along the body's -y (FRD right is south)
        let m = off.mag(&truth);
        let f = Home::default().field_ned;
        assert!((m - Vector3::new(f[1], -f[0], f[2])).norm() < 1e-15, "{m:?}");
    }
}
