//! The `[nav]` and `[nav.initial_error]` scenario keys.

use super::strapdown::NavConfig;
use crate::attitude::rotation_vector_to_quaternion;
use crate::frames::NavVec;
use crate::imu::units::ARCSEC;
use crate::names::Named;
use crate::records::{NavState, TruthState};
use nalgebra::Vector3;

/// The vertical channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Vertical {
    /// Free (pure inertial): diverges as e^(t·√(2g/R)).
    Free,
    /// Damped by a reference height (barometer-like, the true height here) with a critically damped
    /// second-order loop of time constant `time_constant_s`.
    Damped {
        /// Loop time constant τ [s]: gains k₁ = 2/τ on height, k₂ = 1/τ² + 2g/R on vertical velocity.
        time_constant_s: f64,
    },
}

/// The kind of vertical channel, as `[nav] vertical` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VerticalKind {
    /// [`Vertical::Free`].
    Free,
    /// [`Vertical::Damped`].
    Damped,
}

impl Named for VerticalKind {
    const ALL: &'static [(&'static str, Self)] = &[
        ("free", VerticalKind::Free),
        ("damped", VerticalKind::Damped),
    ];
}

impl Vertical {
    /// Its kind.
    pub fn kind(&self) -> VerticalKind {
        match self {
            Vertical::Free => VerticalKind::Free,
            Vertical::Damped { .. } => VerticalKind::Damped,
        }
    }
}

/// The coning and sculling variant, as `[nav] variant` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// The N-sample cross-product coefficients.
    Multi,
    /// One sample per update plus the previous sample's cross products (1/12).
    OnePlusPrevious,
    /// The rate and force through the update's samples as polynomials, integrated along them: exact for
    /// polynomial rates and forces of degree N − 1, however they turn (for manoeuvres; slower).
    Polynomial,
}

impl Named for Variant {
    const ALL: &'static [(&'static str, Self)] = &[
        ("multi", Variant::Multi),
        ("one-plus-previous", Variant::OnePlusPrevious),
        ("polynomial", Variant::Polynomial),
    ];
}

/// Initial errors of the navigation solution (navigation minus truth at t = 0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InitialError {
    /// Misalignment angles φ [E, N, U] [arcsec]: C^n_b(nav) = exp(−[φ×])·C^n_b(truth).
    pub attitude_arcsec: [f64; 3],
    /// Velocity [E, N, U] [m/s].
    pub velocity_mps: [f64; 3],
    /// Position [E, N, U] [m].
    pub position_m: [f64; 3],
}

/// Everything `[nav]` sets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavSettings {
    /// The mechanization's settings.
    pub config: NavConfig,
    /// The vertical channel.
    pub vertical: Vertical,
    /// Initial errors.
    pub initial_error: InitialError,
}

impl Default for NavSettings {
    fn default() -> Self {
        Self {
            config: NavConfig::default(),
            vertical: Vertical::Free,
            initial_error: InitialError::default(),
        }
    }
}

impl InitialError {
    /// The navigation solution at the start: `truth` plus these errors (misalignment φ, velocity and
    /// position errors in ENU).
    pub fn apply(&self, truth: &TruthState) -> NavState {
        let mut n = NavState::from_truth(truth);
        let phi = Vector3::from(self.attitude_arcsec) * ARCSEC;
        // C^n_b(nav) = exp(−[φ×])·C^n_b(truth).
        n.q = rotation_vector_to_quaternion(&(-phi)) * n.q;
        n.vel += NavVec::from_array(self.velocity_mps);
        let p = truth.position().offset_enu(self.position_m);
        (n.lat, n.lon, n.height) = (p.lat, p.lon, p.height);
        n
    }
}
