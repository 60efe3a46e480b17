//! Units people write for inertial sensors, as factors to SI (docs/conventions.md, "Units people write").

use core::f64::consts::PI;

/// Standard gravity g₀ [m/s²] used for mg, µg and g (as in data sheets; not the local gravity).
pub const G0: f64 = 9.806_65;
/// 1 °/h in rad/s.
pub const DEG_PER_HOUR: f64 = PI / 180.0 / 3600.0;
/// 1 °/s in rad/s.
pub const DEG_PER_S: f64 = PI / 180.0;
/// 1 °/√h in rad/√s (angle random walk).
pub const DEG_PER_SQRT_HOUR: f64 = PI / 180.0 / 60.0;
/// 1 °/h/√Hz in rad/√s (rate noise density; = 1/60 °/√h).
pub const DEG_PER_HOUR_PER_SQRT_HZ: f64 = DEG_PER_HOUR;
/// 1 °/h/√h in rad/s/√s (rate random walk).
pub const DEG_PER_HOUR_PER_SQRT_HOUR: f64 = DEG_PER_HOUR / 60.0;
/// 1 arcsec in rad.
pub const ARCSEC: f64 = PI / 180.0 / 3600.0;
/// 1 mg in m/s².
pub const MILLI_G: f64 = 1e-3 * G0;
/// 1 µg in m/s².
pub const MICRO_G: f64 = 1e-6 * G0;
/// 1 m/s/√h in m/s/√s (velocity random walk).
pub const MPS_PER_SQRT_HOUR: f64 = 1.0 / 60.0;
/// 1 ppm.
pub const PPM: f64 = 1e-6;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_match_conventions() {
        // docs/conventions.md: 1 °/h = 4.8481368e-6 rad/s; 1 °/√h = 2.9088821e-4 rad/√s;
        // 1 µg/√Hz = 9.80665e-6 m/s/√s; 1 m/s/√h = 1/60 m/s/√s.
        assert!((DEG_PER_HOUR - 4.848_136_8e-6).abs() < 1e-13);
        assert!((DEG_PER_SQRT_HOUR - 2.908_882_1e-4).abs() < 1e-11);
        assert!((MICRO_G - 9.806_65e-6).abs() < 1e-18);
        assert!((MPS_PER_SQRT_HOUR * 60.0 - 1.0).abs() < 1e-15);
        assert!((DEG_PER_HOUR_PER_SQRT_HZ * 60.0 - DEG_PER_SQRT_HOUR).abs() < 1e-18);
    }
}
