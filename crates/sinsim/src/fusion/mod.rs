//! GNSS/INS fusion: a loosely coupled, closed-loop error-state Kalman filter whose mechanization is the
//! library's own strapdown navigator (one navigator for pure inertial navigation and fusion).

mod api;
mod filter;
mod integrity;
pub mod model;
mod settings;
mod smoother;

pub use api::{epoch_bytes_for, Fusion, ReceiverModel};
pub use filter::{nees_of, sigma_of, FusedSigma, FusionStats, SensorEstimates, GATE_LOCKOUT};
pub use integrity::{Integrity, MAX_REJECTED_SHARE, NIS_BAND_SLACK};
pub use settings::{FusionSettings, NoiseKey, NoiseOverrides, SensorModel, NOISE_KEYS};
pub use smoother::SmoothedRow;
