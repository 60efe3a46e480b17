//! WGS-84 Earth model: constants, radii of curvature, normal gravity, Earth rate and transport rate.
//!
//! Formulas from `docs/conventions.md` ("Earth model (WGS-84)"). Gravity is Somigliana's closed
//! form for normal gravity on the ellipsoid with the second-order free-air height correction; it is the
//! plumb-line gravity (gravitation plus centrifugal), along −Up of the local ellipsoidal frame.

use crate::frames::NavVec;

/// Semi-major axis a [m].
pub const A: f64 = 6_378_137.0;
/// Flattening f.
pub const F: f64 = 1.0 / 298.257_223_563;
/// First eccentricity squared e² = f(2 − f).
pub const E2: f64 = F * (2.0 - F);
/// Semi-minor axis b = a(1 − f) [m].
pub const B: f64 = A * (1.0 - F);
/// Earth rotation rate ω_ie [rad/s].
pub const OMEGA_IE: f64 = 7.292_115e-5;
/// Geocentric gravitational constant GM [m³/s²].
pub const GM: f64 = 3.986_004_418e14;
/// Normal gravity at the equator γ_e [m/s²] (Somigliana).
pub const GAMMA_E: f64 = 9.780_325_335_9;
/// Somigliana's constant k = (b·γ_p)/(a·γ_e) − 1.
pub const SOMIGLIANA_K: f64 = 0.001_931_852_652_41;
/// m = ω²a²b/GM, used by the free-air correction.
pub const M_RATIO: f64 = OMEGA_IE * OMEGA_IE * A * A * B / GM;

/// Meridian radius of curvature R_M = a(1 − e²)/(1 − e² sin²φ)^{3/2} [m].
#[inline]
pub fn meridian_radius(lat: f64) -> f64 {
    let s = lat.sin();
    let w2 = 1.0 - E2 * s * s;
    A * (1.0 - E2) / (w2 * w2.sqrt())
}

/// Prime-vertical radius of curvature R_N = a/(1 − e² sin²φ)^{1/2} [m].
#[inline]
pub fn prime_vertical_radius(lat: f64) -> f64 {
    let s = lat.sin();
    A / (1.0 - E2 * s * s).sqrt()
}

/// Normal gravity magnitude γ(φ, h) [m/s²] (positive, pointing down).
///
/// γ₀(φ) = γ_e(1 + k sin²φ)/√(1 − e² sin²φ) (Somigliana), then
/// γ = γ₀·(1 − 2h/a·(1 + f + m − 2f sin²φ) + 3h²/a²).
#[inline]
pub fn gravity(lat: f64, height: f64) -> f64 {
    let s = lat.sin();
    gravity_from_sin2(s * s, height)
}

/// [`gravity`] from sin²φ, for callers that already have it.
#[inline]
pub fn gravity_from_sin2(sin2: f64, height: f64) -> f64 {
    let g0 = GAMMA_E * (1.0 + SOMIGLIANA_K * sin2) / (1.0 - E2 * sin2).sqrt();
    g0 * (1.0 - 2.0 * height / A * (1.0 + F + M_RATIO - 2.0 * F * sin2)
        + 3.0 * height * height / (A * A))
}

/// The local Earth quantities at one geodetic position, computed once and reused.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Local {
    /// sin φ.
    pub sin_lat: f64,
    /// cos φ.
    pub cos_lat: f64,
    /// Meridian radius R_M [m].
    pub rm: f64,
    /// Prime-vertical radius R_N [m].
    pub rn: f64,
    /// Ellipsoidal height h [m].
    pub height: f64,
    /// 1/√(1 − e² sin²φ), shared by the radii and normal gravity.
    pub w_inv: f64,
}

impl Local {
    /// Local quantities at latitude `lat` [rad] and height `height` [m].
    #[inline]
    pub fn new(lat: f64, height: f64) -> Self {
        let (s, c) = lat.sin_cos();
        Self::from_sin_cos(s, c, height)
    }

    /// Local quantities from sin φ and cos φ.
    #[inline]
    pub fn from_sin_cos(sin_lat: f64, cos_lat: f64, height: f64) -> Self {
        // One square root and one division for both radii and gravity.
        let w_inv = 1.0 / (1.0 - E2 * sin_lat * sin_lat).sqrt();
        Self {
            sin_lat,
            cos_lat,
            rm: A * (1.0 - E2) * w_inv * w_inv * w_inv,
            rn: A * w_inv,
            height,
            w_inv,
        }
    }

    /// Local quantities at latitude φ₀ + `dlat` and height `height`, from those at φ₀ by angle addition
    /// (sin and cos of a small `dlat` by their series: error below 1e-21 for |dlat| < 1e-3 rad).
    #[inline]
    pub fn offset(&self, dlat: f64, height: f64) -> Self {
        let (s, c) = offset_sin_cos(self.sin_lat, self.cos_lat, dlat);
        Self::from_sin_cos(s, c, height)
    }
}

/// sin and cos of φ₀ + `dlat` from those of φ₀ by angle addition, with the series of sin and cos of a small
/// `dlat` (error below 1e-21 for |dlat| < 1e-3 rad).
#[inline]
pub fn offset_sin_cos(sin0: f64, cos0: f64, dlat: f64) -> (f64, f64) {
    let (sd, cd) = if dlat.abs() < 1e-3 {
        let d2 = dlat * dlat;
        (
            dlat * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0)),
            1.0 - d2 / 2.0 * (1.0 - d2 / 12.0),
        )
    } else {
        dlat.sin_cos()
    };
    (sin0 * cd + cos0 * sd, cos0 * cd - sin0 * sd)
}

impl Local {
    /// Normal gravity magnitude at this point [m/s²] ([`gravity`]'s formula, reusing 1/√(1 − e² sin²φ)).
    #[inline]
    pub fn gravity(&self) -> f64 {
        let sin2 = self.sin_lat * self.sin_lat;
        let h = self.height;
        GAMMA_E
            * (1.0 + SOMIGLIANA_K * sin2)
            * self.w_inv
            * (1.0 - 2.0 * h / A * (1.0 + F + M_RATIO - 2.0 * F * sin2) + 3.0 * h * h / (A * A))
    }

    /// Gravity vector gⁿ = [0, 0, −γ] [m/s²].
    #[inline]
    pub fn gravity_n(&self) -> NavVec {
        NavVec::new(0.0, 0.0, -self.gravity())
    }

    /// Earth rate in n: ω^n_ie = [0, ω_ie cos φ, ω_ie sin φ] [rad/s].
    #[inline]
    pub fn earth_rate_n(&self) -> NavVec {
        NavVec::new(0.0, OMEGA_IE * self.cos_lat, OMEGA_IE * self.sin_lat)
    }

    /// Transport rate ω^n_en = [−v_N/(R_M+h), v_E/(R_N+h), v_E tan φ/(R_N+h)] [rad/s].
    #[inline]
    pub fn transport_rate_n(&self, vel: &NavVec) -> NavVec {
        let rnh = self.rn + self.height;
        let ve_rnh = vel.x() / rnh;
        NavVec::new(
            -vel.y() / (self.rm + self.height),
            ve_rnh,
            ve_rnh * self.sin_lat / self.cos_lat,
        )
    }

    /// Geodetic position rates [φ̇, λ̇, ḣ] = [v_N/(R_M+h), v_E/((R_N+h) cos φ), v_U].
    #[inline]
    pub fn position_rate(&self, vel: &NavVec) -> [f64; 3] {
        [
            vel.y() / (self.rm + self.height),
            vel.x() / ((self.rn + self.height) * self.cos_lat),
            vel.z(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn radii_at_equator_and_pole() {
        // R_M(0) = a(1 − e²), R_N(0) = a; at the pole both equal a²/b.
        assert_relative_eq!(meridian_radius(0.0), A * (1.0 - E2), max_relative = 1e-15);
        assert_relative_eq!(prime_vertical_radius(0.0), A, max_relative = 1e-15);
        let pole = core::f64::consts::FRAC_PI_2;
        assert_relative_eq!(meridian_radius(pole), A * A / B, max_relative = 1e-12);
        assert_relative_eq!(prime_vertical_radius(pole), A * A / B, max_relative = 1e-12);
    }

    #[test]
    fn normal_gravity_reference_values() {
        // WGS-84 defining values (NIMA TR8350.2): γ_e = 9.7803253359, γ_p = 9.8321849378 m/s².
        assert_relative_eq!(gravity(0.0, 0.0), 9.780_325_335_9, max_relative = 1e-12);
        let pole = core::f64::consts::FRAC_PI_2;
        assert_relative_eq!(gravity(pole, 0.0), 9.832_184_937_8, max_relative = 1e-9);
        // Free-air gradient near the surface is about −3.086e-6 s⁻² (TR8350.2, eq. 4-3 at 45°).
        let grad = (gravity(0.785, 100.0) - gravity(0.785, 0.0)) / 100.0;
        assert!((grad + 3.086e-6).abs() < 0.01e-6, "gradient {grad}");
        // m from TR8350.2: 0.00344978650684.
        assert_relative_eq!(M_RATIO, 0.003_449_786_506_84, max_relative = 1e-9);
    }

    #[test]
    fn offset_matches_direct_evaluation() {
        let base = Local::new(0.6, 100.0);
        for d in [0.0, 1e-9, -3e-7, 9.9e-4, -2e-3, 0.3] {
            let a = base.offset(d, 250.0);
            let b = Local::new(0.6 + d, 250.0);
            assert_relative_eq!(a.sin_lat, b.sin_lat, max_relative = 2e-16);
            assert_relative_eq!(a.cos_lat, b.cos_lat, max_relative = 2e-16);
            assert_relative_eq!(a.rm, b.rm, max_relative = 4e-16);
        }
    }

    #[test]
    fn local_rates() {
        let l = Local::new(0.5, 1000.0);
        let w = l.earth_rate_n();
        assert_relative_eq!(w.norm(), OMEGA_IE, max_relative = 1e-15);
        let v = NavVec::new(100.0, 50.0, 0.0);
        let r = l.transport_rate_n(&v);
        assert_relative_eq!(r.x(), -50.0 / (l.rm + 1000.0), max_relative = 1e-15);
        assert_relative_eq!(r.z(), r.y() * 0.5f64.tan(), max_relative = 1e-14);
        let p = l.position_rate(&v);
        assert_relative_eq!(
            p[1] * 0.5f64.cos() * (l.rn + 1000.0),
            100.0,
            max_relative = 1e-14
        );
    }
}
