//! PSINS's text IMU log (e.g. `lasergyro.imu`): `%` comment lines, then three header lines —
//! (1) pitch, roll, yaw [deg], VE, VN, VU [m/s]; (2) latitude, longitude [deg], height [m], t0 [s],
//! sampling interval [ms], g [m/s²]; (3) gyro scale [arcsec/count] ×3, accelerometer scale [µg·s/count] ×3 —
//! then one row per sample with integer gyro counts x y z and accelerometer counts x y z (a 7th column, if
//! present, is ignored). Body frame right-forward-up. µg here is PSINS's: 1e-6 × 9.7803267715 m/s².

use super::ReadError;
use crate::frames::BodyVec;
use crate::imu::units::ARCSEC;
use crate::records::ImuIncrement;

/// PSINS's g₀ (`glv.g0`), which its µg unit uses [m/s²].
pub const PSINS_G0: f64 = 9.780_326_771_5;

/// A parsed PSINS IMU log.
#[derive(Debug, Clone, PartialEq)]
pub struct PsinsLog {
    /// Initial [pitch, roll, yaw] [deg] from header line 1 (PSINS marks it "maybe inaccurate").
    pub attitude_deg: [f64; 3],
    /// Initial velocity [E, N, U] [m/s].
    pub velocity_mps: [f64; 3],
    /// Latitude, longitude [deg], height [m].
    pub position: [f64; 3],
    /// Sampling interval [s].
    pub interval_s: f64,
    /// Local gravity written in the header [m/s²].
    pub gravity_mps2: f64,
    /// The increments, converted to rad and m/s.
    pub samples: Vec<ImuIncrement>,
}

use super::finite_numbers as numbers;

/// Parses a PSINS IMU log.
pub fn parse(text: &str, origin: &str) -> Result<PsinsLog, ReadError> {
    let err = |line: Option<usize>, message: String| ReadError {
        origin: origin.to_string(),
        line,
        message,
    };
    if super::cr_only(text.split('\n').next().unwrap_or("")) {
        return Err(ReadError {
            origin: origin.to_string(),
            line: None,
            message: super::CR_ONLY.into(),
        });
    }
    let mut rows = super::strip_bom(text)
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim_start().starts_with('%') && !l.trim().is_empty());
    let mut header = |what: &str, len: usize| -> Result<Vec<f64>, ReadError> {
        let (n, l) = rows
            .next()
            .ok_or_else(|| err(None, format!("ends before the header line with {what}")))?;
        let v = numbers(l).map_err(|m| err(Some(n + 1), m))?;
        if v.len() < len {
            return Err(err(
                Some(n + 1),
                format!(
                    "header line with {what} has {} numbers; expected {len}",
                    v.len()
                ),
            ));
        }
        Ok(v)
    };
    let h1 = header("pitch, roll, yaw, VE, VN, VU", 6)?;
    let h2 = header("lat, lon, height, t0, interval [ms], g", 6)?;
    let h3 = header("the six scale factors", 6)?;
    let dt = h2[4] * 1e-3;
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(err(
            None,
            format!("sampling interval {} ms must be > 0", h2[4]),
        ));
    }
    let gyro_scale = [h3[0] * ARCSEC, h3[1] * ARCSEC, h3[2] * ARCSEC];
    let ug_s = 1e-6 * PSINS_G0;
    let acc_scale = [h3[3] * ug_s, h3[4] * ug_s, h3[5] * ug_s];
    let t0 = h2[3];
    let mut samples = Vec::new();
    for (n, l) in rows {
        let v = numbers(l).map_err(|m| err(Some(n + 1), m))?;
        if v.len() < 6 {
            return Err(err(
                Some(n + 1),
                format!(
                    "{} columns; a sample row has 6 counts (gyro x y z, accel x y z)",
                    v.len()
                ),
            ));
        }
        let k = samples.len() + 1;
        samples.push(ImuIncrement {
            t: t0 + k as f64 * dt,
            dt,
            dtheta: BodyVec::new(
                v[0] * gyro_scale[0],
                v[1] * gyro_scale[1],
                v[2] * gyro_scale[2],
            ),
            dvel: BodyVec::new(
                v[3] * acc_scale[0],
                v[4] * acc_scale[1],
                v[5] * acc_scale[2],
            ),
        });
    }
    if samples.is_empty() {
        return Err(err(None, "no sample rows after the header".into()));
    }
    Ok(PsinsLog {
        attitude_deg: [h1[0], h1[1], h1[2]],
        velocity_mps: [h1[3], h1[4], h1[5]],
        position: [h2[0], h2[1], h2[2]],
        interval_s: dt,
        gravity_mps2: h2[5],
        samples,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converts_counts_with_the_header_scales() {
        let text =
            "% comment\n0 0 -90.6 0 0 0\n34.2 108.9 380 0 10 9.780327\n0.1 0.1 0.1 125 125 125\n\
                    0 0 2 0 0 80\n1 -1 7 0 2 80 0\n";
        let log = parse(text, "x.imu").unwrap();
        assert_eq!(log.samples.len(), 2);
        assert_eq!(log.attitude_deg[2], -90.6);
        let s = &log.samples[1];
        assert!((s.t - 0.02).abs() < 1e-15 && (s.dt - 0.01).abs() < 1e-15);
        assert!((s.dtheta.z() - 0.7 * ARCSEC).abs() < 1e-20);
        // 80 counts × 125 µg·s = 0.01 g·s: one g over 10 ms, in PSINS's g.
        assert!((s.dvel.z() - 0.01 * PSINS_G0).abs() < 1e-15);
        let e = parse("0 0 0 0 0 0\n1 2 3 0 10 9.8\n", "y.imu").unwrap_err();
        assert!(e.message.contains("ends before"), "{e}");
    }
}
