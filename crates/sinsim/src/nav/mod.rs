//! Navigation solution (paper module 4): strapdown mechanization on WGS-84 with the equivalent rotation
//! vector (multi-sample coning and sculling compensation).

pub mod coefficients;
pub mod settings;
pub mod strapdown;

pub use settings::{InitialError, NavSettings, Variant, Vertical, VerticalKind};
pub use strapdown::{NavConfig, Strapdown, VelocityRotation};
