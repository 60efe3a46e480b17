//! The sensed rates checked against the truth by a route that shares no formula with the generator:
//! express the truth trajectory in an inertial frame and differentiate it numerically.
//!
//! - Specific force: f = r̈_i − G, with the gravitation G = g + Ω×(Ω×r) (normal gravity g is gravitation
//!   plus centrifugal), so fⁿ = Cⁿ_i·r̈_i − gⁿ − Cⁿ_e·(Ω×(Ω×r_e)). This exercises the Coriolis and
//!   transport-rate terms of f^b = C^b_n(v̇ + (2ω_ie + ω_en) × v − g), whose signs nothing else would catch.
//! - Angular rate: [ω^b_ib ×] = C^b_i·Ċ^i_b with C^i_b = R_z(Ω t)·C^e_n(φ, λ)·C^n_b.
//!
//! Derivatives are 4th-order central differences of the 10 Hz truth (h = 0.1 s; rounding of the ECEF coordinates limits fⁿ to ~3e-7 m/s²), far from phase boundaries.

mod common;

use nalgebra::{Matrix3, Vector3};
use sinsim::earth::{self, Local, OMEGA_IE};
use sinsim::records::TruthState;
use sinsim::trajectory::sensed;

fn ecef(s: &TruthState) -> Vector3<f64> {
    let rn = earth::prime_vertical_radius(s.lat);
    let (sl, cl) = s.lat.sin_cos();
    let (so, co) = s.lon.sin_cos();
    Vector3::new(
        (rn + s.height) * cl * co,
        (rn + s.height) * cl * so,
        (rn * (1.0 - earth::E2) + s.height) * sl,
    )
}

/// C^e_n: columns East, North, Up in ECEF.
fn c_en(lat: f64, lon: f64) -> Matrix3<f64> {
    let (sl, cl) = lat.sin_cos();
    let (so, co) = lon.sin_cos();
    Matrix3::new(-so, -sl * co, cl * co, co, -sl * so, cl * so, 0.0, cl, sl)
}

fn c_ie(t: f64) -> Matrix3<f64> {
    let (s, c) = (OMEGA_IE * t).sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

#[test]
fn sensed_rates_match_inertial_derivatives_of_truth() {
    let text = r#"
[initial]
lat_deg = 52.0
lon_deg = -1.5
height_m = 2000.0
speed_mps = 250.0
yaw_deg = 30.0
[imu]
rate_hz = 10
[[segment]]
kind = "uniform"
duration_s = 10
[[segment]]
kind = "turn"
direction = "right"
angle_deg = 90
duration_s = 30
roll_s = 3
[[segment]]
kind = "climb"
angle_deg = 15
pitch_s = 5
duration_s = 10
[[segment]]
kind = "custom"
duration_s = 10
euler_rate_dps = [0.5, 3.0, -2.0]
accel_mps2 = 1.5
"#;
    let (plan, samples) = common::run(text);
    let mut truth = vec![sinsim::trajectory::TruthGenerator::new(&plan, 10.0).initial()];
    truth.extend(samples.iter().map(|s| s.truth));
    let h = 0.1;
    let boundaries: Vec<f64> = plan.phases.iter().map(|p| p.t0).collect();
    let mut checked = 0;
    for k in 2..truth.len() - 2 {
        let t = truth[k].t;
        if boundaries.iter().any(|&b| (b - t).abs() < 2.5 * h) {
            continue;
        }
        // r_i relative to the centre point, to keep rounding small.
        let ri = |j: usize| c_ie(truth[j].t) * ecef(&truth[j]);
        let r0 = ri(k);
        let d = |j: usize| ri(j) - r0;
        let acc_i = (-d(k + 2) + 16.0 * d(k + 1) + 16.0 * d(k - 1) - d(k - 2)) / (12.0 * h * h);
        let s = &truth[k];
        let cne = c_en(s.lat, s.lon).transpose();
        let omega = Vector3::new(0.0, 0.0, OMEGA_IE);
        let re = ecef(s);
        let local = Local::new(s.lat, s.height);
        let centrifugal = omega.cross(&omega.cross(&re));
        let f_n_expect =
            cne * (c_ie(t).transpose() * acc_i - centrifugal) - local.gravity_n().vector();
        let m = plan.state_at(t);
        let (w_b, f_b) = sensed(&m, &local);
        let f_n = m.cnb * f_b;
        let err = (f_n.vector() - f_n_expect).norm();
        assert!(
            err < 1e-6,
            "t = {t}: f error {err} m/s², fⁿ {f_n:?} vs {f_n_expect}"
        );

        // Angular rate from the attitude's inertial derivative.
        let cib = |j: usize| {
            c_ie(truth[j].t)
                * c_en(truth[j].lat, truth[j].lon)
                * truth[j].attitude.to_dcm().matrix()
        };
        let cdot = (-cib(k + 2) + 8.0 * cib(k + 1) - 8.0 * cib(k - 1) + cib(k - 2)) / (12.0 * h);
        let skew = cib(k).transpose() * cdot;
        let w_fd = Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]);
        let werr = (w_fd - w_b.vector()).norm();
        // Truncation of the 4th-order difference for a rotation at rate ω is about h⁴ω⁵/30.
        let tol = 1e-10 + 2.0 * h.powi(4) * m.omega_nb.norm().powi(5) / 30.0;
        assert!(werr < tol, "t = {t}: ω error {werr} rad/s > {tol}");
        checked += 1;
    }
    assert!(checked > 500, "{checked}");
}
