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
    sensed_against_derivatives(TURNS, 10.0, 0.0);
}

/// The same motion with every change smoothed over 2 s, at 50 Hz: inside the windows the rates vary, so
/// the 4th-order differences need a finer step (their truncation grows with the rates' 4th derivative,
/// up to 360·Δr/w⁴ for the quintic smoothstep); points near a window's edge, where the motion is only C²,
/// are skipped like those near a phase boundary.
#[test]
fn smoothed_sensed_rates_match_inertial_derivatives_of_truth() {
    sensed_against_derivatives(TURNS, 50.0, 2.0);
}

const TURNS: &str = r#"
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

fn sensed_against_derivatives(text: &str, rate: f64, smoothing_s: f64) {
    let mut s = sinsim::scenario::Scenario::from_toml_str(text, "turns").unwrap();
    s.motion.smoothing_s = smoothing_s;
    let plan = s.plan().unwrap();
    let gen = sinsim::trajectory::TruthGenerator::new(&plan, rate);
    let mut truth = vec![gen.initial()];
    truth.extend(gen.map(|s| s.unwrap().truth));
    let h = 1.0 / rate;
    // A bound on the rates' 4th time derivative inside the smoothing windows: 360·|Δr|/w⁴, |Δr| at most
    // twice the largest rate.
    let max_rate = plan.phases.iter().map(|p| p.max_rate()).fold(0.0, f64::max);
    let d4_rate = if smoothing_s > 0.0 {
        360.0 * 2.0 * max_rate / smoothing_s.powi(4)
    } else {
        0.0
    };
    let boundaries: Vec<f64> = plan
        .phases
        .iter()
        .flat_map(|p| std::iter::once(p.t0).chain(p.breaks()))
        .collect();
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
        // Rounding of the ~6.4e6 m positions (2e-9 m) over the 2nd difference (×3/h²), and the smoothing's
        // truncation h⁴/90 · v · d⁴ω/dt⁴; at 10 Hz without smoothing that is 1e-6 m/s² in all.
        let tol_f = 1e-6 + 3.0 * 2e-9 / (h * h) + h.powi(4) / 90.0 * m.speed * d4_rate;
        assert!(
            err < tol_f,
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
        let tol = 1e-10 + 2.0 * h.powi(4) * (m.omega_nb.norm().powi(5) + d4_rate) / 30.0;
        assert!(werr < tol, "t = {t}: ω error {werr} rad/s > {tol}");
        checked += 1;
    }
    assert!(checked > 500, "{checked}");
    if smoothing_s > 0.0 {
        assert!(plan.phases.iter().all(|p| p.t0 == 0.0 || p.is_blended()));
    }
}
