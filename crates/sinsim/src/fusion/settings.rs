//! The `[fusion]` and `[fusion.noise]` settings: the filter's states, initial uncertainty, process
//! noise overrides, covariance step and innovation gate.

use crate::imu::units::{ARCSEC, DEG_PER_HOUR, DEG_PER_SQRT_HOUR, MICRO_G, MPS_PER_SQRT_HOUR, PPM};
use crate::imu::ImuErrorModel;

/// What `[fusion]` sets (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct FusionSettings {
    /// Error states: 15 (position, velocity, attitude, gyro and accelerometer biases) or 21 (and the
    /// gyro and accelerometer scale factors).
    pub states: usize,
    /// Initial 1σ of the position error, per axis [m].
    pub initial_sigma_position_m: f64,
    /// Initial 1σ of the velocity error, per axis [m/s].
    pub initial_sigma_velocity_mps: f64,
    /// Initial 1σ of the misalignment [E, N, U] [rad].
    pub initial_sigma_attitude: [f64; 3],
    /// Longest interval [s] over which the covariance is propagated in one step (with the navigator's
    /// mean specific force and attitude over it); fixes and output rows start new steps.
    pub covariance_step_s: f64,
    /// Probability of the χ² innovation gate: a fix whose normalized innovation squared exceeds the χ²
    /// quantile of this probability is rejected (1 = no gate).
    pub gate_probability: f64,
    /// Start the filter's navigator from an error drawn from the initial σ (on top of
    /// `[nav.initial_error]`), so that a Monte Carlo tests the covariance from the first epoch on.
    pub draw_initial_error: bool,
    /// Run the fixed-interval Rauch–Tung–Striebel smoother after the filter.
    pub smoother: bool,
    /// Zero-velocity updates while the vehicle is at rest (a simulation knows when).
    pub zupt: bool,
    /// Their σ [m/s].
    pub zupt_sigma_mps: f64,
    /// The non-holonomic constraint of a land vehicle: no lateral or vertical body velocity.
    pub nhc: bool,
    /// Its σ [m/s] (how far the vehicle breaks it: side slip, bumps).
    pub nhc_sigma_mps: f64,
    /// An odometer measuring the forward speed with this white noise σ [m/s], if any.
    pub odometer_sigma_mps: Option<f64>,
    /// Estimate the receiver's correlated (Gauss–Markov) position error as three more states, when
    /// `[gnss]` has one; off, the filter treats the fixes' whole σ as white noise (for studying what
    /// that costs).
    pub gnss_markov_states: bool,
    /// Process-noise and bias overrides; `None` takes the `[imu]` model's value.
    pub noise: NoiseOverrides,
}

/// `[fusion.noise]`: the filter's model of the sensors where it should differ from the simulated one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoiseOverrides {
    /// Gyro white noise (ARW) [rad/√s].
    pub gyro_white: Option<f64>,
    /// Accelerometer white noise (VRW) [m/s/√s].
    pub accel_white: Option<f64>,
    /// Gyro bias instability σ [rad/s].
    pub gyro_bias_instability: Option<f64>,
    /// Gyro bias correlation time [s].
    pub gyro_correlation_s: Option<f64>,
    /// Accelerometer bias instability σ [m/s²].
    pub accel_bias_instability: Option<f64>,
    /// Accelerometer bias correlation time [s].
    pub accel_correlation_s: Option<f64>,
    /// Initial 1σ of the gyro bias [rad/s].
    pub gyro_initial_bias: Option<f64>,
    /// Initial 1σ of the accelerometer bias [m/s²].
    pub accel_initial_bias: Option<f64>,
    /// Initial 1σ of the gyro scale-factor error [-] (21 states).
    pub gyro_scale: Option<f64>,
    /// Initial 1σ of the accelerometer scale-factor error [-] (21 states).
    pub accel_scale: Option<f64>,
}

/// A `[fusion.noise]` key: name, unit factor to SI, and the field it sets.
pub struct NoiseKey {
    /// The key.
    pub key: &'static str,
    /// SI per unit of the key.
    pub unit: f64,
    /// Whether 0 is allowed (noise densities and σ may be 0; correlation times may not).
    pub zero_ok: bool,
    /// The field.
    pub field: fn(&mut NoiseOverrides) -> &mut Option<f64>,
}

/// Every `[fusion.noise]` key.
pub const NOISE_KEYS: [NoiseKey; 10] = [
    NoiseKey {
        key: "arw_dpsh",
        unit: DEG_PER_SQRT_HOUR,
        zero_ok: true,
        field: |n| &mut n.gyro_white,
    },
    NoiseKey {
        key: "vrw_mps_psqrth",
        unit: MPS_PER_SQRT_HOUR,
        zero_ok: true,
        field: |n| &mut n.accel_white,
    },
    NoiseKey {
        key: "gyro_bias_instability_dph",
        unit: DEG_PER_HOUR,
        zero_ok: true,
        field: |n| &mut n.gyro_bias_instability,
    },
    NoiseKey {
        key: "gyro_correlation_s",
        unit: 1.0,
        zero_ok: false,
        field: |n| &mut n.gyro_correlation_s,
    },
    NoiseKey {
        key: "accel_bias_instability_ug",
        unit: MICRO_G,
        zero_ok: true,
        field: |n| &mut n.accel_bias_instability,
    },
    NoiseKey {
        key: "accel_correlation_s",
        unit: 1.0,
        zero_ok: false,
        field: |n| &mut n.accel_correlation_s,
    },
    NoiseKey {
        key: "gyro_initial_bias_dph",
        unit: DEG_PER_HOUR,
        zero_ok: true,
        field: |n| &mut n.gyro_initial_bias,
    },
    NoiseKey {
        key: "accel_initial_bias_ug",
        unit: MICRO_G,
        zero_ok: true,
        field: |n| &mut n.accel_initial_bias,
    },
    NoiseKey {
        key: "gyro_scale_ppm",
        unit: PPM,
        zero_ok: true,
        field: |n| &mut n.gyro_scale,
    },
    NoiseKey {
        key: "accel_scale_ppm",
        unit: PPM,
        zero_ok: true,
        field: |n| &mut n.accel_scale,
    },
];

impl Default for FusionSettings {
    /// Initial σ of 1 m, 0.1 m/s and 60″/60″/600″ (level/heading): what a vehicle that starts at a
    /// surveyed point after a coarse alignment knows; the covariance step of 0.1 s; a gate at 99.99 %.
    fn default() -> Self {
        Self {
            states: 15,
            initial_sigma_position_m: 1.0,
            initial_sigma_velocity_mps: 0.1,
            initial_sigma_attitude: [60.0 * ARCSEC, 60.0 * ARCSEC, 600.0 * ARCSEC],
            covariance_step_s: 0.1,
            gate_probability: 0.9999,
            draw_initial_error: false,
            smoother: false,
            zupt: false,
            zupt_sigma_mps: 0.01,
            nhc: false,
            nhc_sigma_mps: 0.1,
            odometer_sigma_mps: None,
            gnss_markov_states: true,
            noise: NoiseOverrides::default(),
        }
    }
}

/// The filter's sensor model per axis (SI): white noise densities, bias instability, correlation time
/// and initial bias σ of the gyros and the accelerometers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorModel {
    /// Gyro white noise [rad/√s].
    pub gyro_white: [f64; 3],
    /// Accelerometer white noise [m/s/√s].
    pub accel_white: [f64; 3],
    /// Spectral density of the gyro bias's change [rad²/s³]: 2σ²/τ of the Gauss–Markov part plus the
    /// rate random walk's density squared.
    pub gyro_bias_walk: [f64; 3],
    /// The same for the accelerometer bias [m²/s⁵].
    pub accel_bias_walk: [f64; 3],
    /// Initial gyro bias σ [rad/s].
    pub gyro_bias0: [f64; 3],
    /// Initial accelerometer bias σ [m/s²].
    pub accel_bias0: [f64; 3],
    /// Initial gyro scale-factor σ [-].
    pub gyro_scale0: [f64; 3],
    /// Initial accelerometer scale-factor σ [-].
    pub accel_scale0: [f64; 3],
}

impl FusionSettings {
    /// The filter's sensor model: the `[imu]` model's terms unless overridden.
    ///
    /// The bias error is modelled as a random walk whose density is that of the Gauss–Markov bias's
    /// change, 2σ²/τ (plus the random walk's): the filter holds its bias estimate between updates, so the
    /// error of a bias made of a constant and a Gauss–Markov part grows like the Gauss–Markov part's
    /// change, whose variance is 2σ²·t/τ for t ≪ τ. The initial bias σ is the root sum square of the
    /// constant bias, the turn-on σ and the instability σ; of the scale factors, that of the fixed and the
    /// turn-on scale error.
    pub fn sensor_model(&self, imu: &ImuErrorModel) -> SensorModel {
        let n = &self.noise;
        let axes = |f: &dyn Fn(usize) -> f64| -> [f64; 3] { std::array::from_fn(f) };
        let (g, a) = (&imu.gyro, &imu.accel);
        let walk = |sigma: Option<f64>, tau: Option<f64>, t: &crate::imu::model::TriadErrors| {
            axes(&|i| {
                let s = sigma.unwrap_or(t.gm_sigma[i]);
                let tau = tau.unwrap_or(t.gm_tau[i]);
                2.0 * s * s / tau + t.random_walk[i].powi(2)
            })
        };
        let bias0 = |over: Option<f64>, sigma: Option<f64>, t: &crate::imu::model::TriadErrors| {
            axes(&|i| {
                over.unwrap_or_else(|| {
                    let s = sigma.unwrap_or(t.gm_sigma[i]);
                    (t.bias[i].powi(2) + t.turn_on_sigma[i].powi(2) + s * s).sqrt()
                })
            })
        };
        let scale0 = |over: Option<f64>, t: &crate::imu::model::TriadErrors| {
            axes(&|i| over.unwrap_or_else(|| t.scale[i].hypot(t.turn_on_scale_sigma[i])))
        };
        SensorModel {
            gyro_white: axes(&|i| n.gyro_white.unwrap_or(g.white[i])),
            accel_white: axes(&|i| n.accel_white.unwrap_or(a.white[i])),
            gyro_bias_walk: walk(n.gyro_bias_instability, n.gyro_correlation_s, g),
            accel_bias_walk: walk(n.accel_bias_instability, n.accel_correlation_s, a),
            gyro_bias0: bias0(n.gyro_initial_bias, n.gyro_bias_instability, g),
            accel_bias0: bias0(n.accel_initial_bias, n.accel_bias_instability, a),
            gyro_scale0: scale0(n.gyro_scale, g),
            accel_scale0: scale0(n.accel_scale, a),
        }
    }
}
