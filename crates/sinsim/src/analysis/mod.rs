//! Analysis of IMU data and navigation errors.

pub mod allan;
pub mod covariance;
pub mod diagnose;
pub mod exact;
pub mod montecarlo;
