//! KF-GINS's text formats, for feeding a simulated run to KF-GINS (or any filter that reads them):
//!
//! - IMU: `t Δθx Δθy Δθz Δvx Δvy Δvz` [s, rad, m/s], increments over the interval ending at t, body
//!   forward-right-down (x_frd = y_rfu, y_frd = x_rfu, z_frd = −z_rfu);
//! - GNSS positions (`.pos`): `t lat lon h σN σE σU` [s, deg, deg, m, m, m, m];
//! - reference (`.nav`): `week t lat lon h vN vE vD roll pitch yaw` [-, s, deg, deg, m, m/s ×3, deg ×3],
//!   week 0, NED, body forward-right-down, yaw clockwise from north in [0, 360).
//!
//! Space-separated, one row per line, every number in its shortest round-trip form.

use crate::attitude::wrap_pi;
use crate::records::{GnssFix, ImuIncrement, TruthState};
use nalgebra::Matrix3;

/// One IMU row.
pub fn imu_row(s: &ImuIncrement) -> [f64; 7] {
    let (w, v) = (s.dtheta.to_array(), s.dvel.to_array());
    [s.t, w[1], w[0], -w[2], v[1], v[0], -v[2]]
}

/// One GNSS row (σ in north, east, up order).
pub fn gnss_row(f: &GnssFix) -> [f64; 7] {
    let p = &f.position;
    let s = f.sigma_position;
    [
        f.t,
        p.lat.to_degrees(),
        wrap_pi(p.lon).to_degrees(),
        p.height,
        s[1],
        s[0],
        s[2],
    ]
}

/// Roll, pitch and yaw [rad] in the NED / forward-right-down convention (C^ned_frd = R_z(ψ)·R_y(θ)·R_x(φ))
/// of a sinsim attitude: C^ned_frd = T·C^enu_rfu·T with T the axis swap [[0,1,0],[1,0,0],[0,0,−1]], which
/// maps ENU to NED and FRD to RFU alike.
pub fn ned_euler(s: &TruthState) -> [f64; 3] {
    let c = *s.attitude.to_dcm().matrix();
    let t = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
    let m = t * c * t;
    let pitch = (-m[(2, 0)]).clamp(-1.0, 1.0).asin();
    let roll = m[(2, 1)].atan2(m[(2, 2)]);
    let yaw = m[(1, 0)].atan2(m[(0, 0)]);
    [roll, pitch, yaw]
}

/// The sinsim attitude of roll, pitch and yaw [rad] in the NED / forward-right-down convention (the
/// inverse of [`ned_euler`]).
pub fn from_ned_euler(roll: f64, pitch: f64, yaw: f64) -> crate::attitude::Euler {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    // R_z(ψ)·R_y(θ)·R_x(φ).
    let m = Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    );
    let t = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
    crate::attitude::Euler::from_dcm(&crate::frames::Cnb::from_matrix_unchecked(t * m * t))
}

/// One reference row.
pub fn nav_row(s: &TruthState) -> [f64; 11] {
    let [roll, pitch, yaw] = ned_euler(s);
    let v = s.vel.to_array();
    let yaw_deg = yaw.to_degrees().rem_euclid(360.0);
    [
        0.0,
        s.t,
        s.lat.to_degrees(),
        wrap_pi(s.lon).to_degrees(),
        s.height,
        v[1] + 0.0,
        v[0] + 0.0,
        -v[2] + 0.0,
        roll.to_degrees() + 0.0,
        pitch.to_degrees() + 0.0,
        if yaw_deg >= 360.0 { 0.0 } else { yaw_deg },
    ]
}

/// A row as text: numbers separated by single spaces, a newline at the end.
pub fn line(values: &[f64]) -> String {
    let mut s = String::with_capacity(values.len() * 20);
    for (i, v) in values.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        s.push_str(&format!("{v}"));
    }
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::Euler;
    use crate::frames::NavVec;

    fn at(pitch: f64, roll: f64, yaw: f64) -> TruthState {
        TruthState {
            t: 1.0,
            lat: 0.5,
            lon: 1.0,
            height: 10.0,
            vel: NavVec::new(3.0, 4.0, 0.5),
            attitude: Euler::new(pitch.to_radians(), roll.to_radians(), yaw.to_radians()),
        }
    }

    #[test]
    fn ned_angles() {
        // Level, heading west (sinsim yaw 90° counter-clockwise) is a NED heading of 270°.
        let r = nav_row(&at(0.0, 0.0, 90.0));
        assert!((r[10] - 270.0).abs() < 1e-9, "{r:?}");
        assert!(r[8].abs() < 1e-9 && r[9].abs() < 1e-9);
        // Velocity: ENU [3, 4, 0.5] is NED [4, 3, −0.5].
        assert_eq!(&r[5..8], &[4.0, 3.0, -0.5]);
        // Nose up 10° heading north: pitch +10° in both conventions; right wing down 5°: roll +5° in both
        // (a rotation about the forward axis that lowers the right side).
        let r = nav_row(&at(10.0, 0.0, 0.0));
        assert!((r[9] - 10.0).abs() < 1e-9 && r[10].abs() < 1e-9, "{r:?}");
        let r = nav_row(&at(0.0, 5.0, 0.0));
        assert!((r[8] - 5.0).abs() < 1e-9, "{r:?}");
    }

    #[test]
    fn ned_angles_round_trip() {
        for (p, r, y) in [(10.0, 5.0, 30.0), (-20.0, 40.0, -100.0), (0.0, 0.0, 179.0)] {
            let s = at(p, r, y);
            let [roll, pitch, yaw] = ned_euler(&s);
            let e = from_ned_euler(roll, pitch, yaw);
            let a = s.attitude;
            assert!((e.pitch - a.pitch).abs() < 1e-12 && (e.roll - a.roll).abs() < 1e-12);
            assert!(
                crate::attitude::wrap_pi(e.yaw - a.yaw).abs() < 1e-12,
                "{e:?} {a:?}"
            );
        }
    }

    #[test]
    fn imu_rows_read_back_through_the_kfgins_reader() {
        use crate::frames::BodyVec;
        let incs: Vec<ImuIncrement> = (1..=3)
            .map(|k| ImuIncrement {
                t: k as f64 * 0.01,
                dt: 0.01,
                dtheta: BodyVec::new(1e-4 * k as f64, -2e-4, 3e-5),
                dvel: BodyVec::new(0.001, 0.002 * k as f64, 0.098),
            })
            .collect();
        let text: String = incs.iter().map(|s| line(&imu_row(s))).collect();
        let back =
            super::super::text_imu::parse(&text, "t", super::super::text_imu::Layout::KfGins)
                .unwrap();
        for (a, b) in incs.iter().zip(&back) {
            assert_eq!(a.dtheta, b.dtheta);
            assert_eq!(a.dvel, b.dvel);
            assert_eq!(a.t, b.t);
        }
    }
}
