//! GNSS/INS fusion: a loosely coupled, closed-loop error-state Kalman filter whose mechanization is the
//! library's own strapdown navigator (one navigator for pure inertial navigation and fusion).

mod filter;
pub mod model;
mod settings;
mod smoother;

pub use filter::{
    epoch_bytes_for, nees_of, sigma_of, FusedSigma, Fusion, FusionStats, SensorEstimates,
    GATE_LOCKOUT,
};
pub use settings::{FusionSettings, NoiseKey, NoiseOverrides, SensorModel, NOISE_KEYS};
pub use smoother::SmoothedRow;
