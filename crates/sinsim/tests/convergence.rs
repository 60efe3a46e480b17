//! Rate independence of the exact truth: the paper scenario generated at 200 Hz and at 1 kHz.
//!
//! The truth at a given time does not depend on the sample rate, and the integrals are additive: the sum of
//! five 1 kHz increments is the 200 Hz increment over the same interval (∫_a^c = ∫_a^b + ∫_b^c). Any
//! truncation error of the integrators would show as a rate dependence; the bounds below are the measured
//! residuals reported in docs/truth.md, with margin.

use sinsim::scenario::Scenario;
use sinsim::trajectory::TruthGenerator;

#[test]
fn paper_truth_and_increments_do_not_depend_on_rate() {
    rate_independence(0.0);
}

/// The same with every change of rate and acceleration smoothed over 0.5 s (the windows' edges split the
/// quadrature steps, as phase boundaries do).
#[test]
fn smoothed_truth_and_increments_do_not_depend_on_rate() {
    rate_independence(0.5);
}

fn rate_independence(smoothing_s: f64) {
    let text = include_str!("../../../examples/paper.toml");
    let mut s = Scenario::from_toml_str(text, "paper.toml").unwrap();
    s.motion.smoothing_s = smoothing_s;
    let plan = s.plan().unwrap();
    let coarse: Vec<_> = TruthGenerator::new(&plan, 200.0)
        .map(Result::unwrap)
        .collect();
    let mut fine = TruthGenerator::new(&plan, 1000.0).map(Result::unwrap);
    let (mut dpos, mut dvel, mut datt, mut dth, mut dv) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for c in &coarse {
        let mut sum_th = sinsim::BodyVec::zeros();
        let mut sum_v = sinsim::BodyVec::zeros();
        let mut last = None;
        for _ in 0..5 {
            let f = fine.next().unwrap();
            sum_th += f.imu.dtheta;
            sum_v += f.imu.dvel;
            last = Some(f);
        }
        let f = last.unwrap();
        assert!((f.truth.t - c.truth.t).abs() < 1e-12);
        let r = 6.4e6;
        dpos = dpos
            .max((f.truth.lat - c.truth.lat).abs() * r)
            .max((f.truth.lon - c.truth.lon).abs() * r * c.truth.lat.cos())
            .max((f.truth.height - c.truth.height).abs());
        dvel = dvel.max((f.truth.vel - c.truth.vel).norm());
        datt = datt
            .max((f.truth.attitude.pitch - c.truth.attitude.pitch).abs())
            .max((f.truth.attitude.roll - c.truth.attitude.roll).abs())
            .max((f.truth.attitude.yaw - c.truth.attitude.yaw).abs());
        dth = dth.max((sum_th - c.imu.dtheta).norm());
        dv = dv.max((sum_v - c.imu.dvel).norm());
    }
    println!("smoothing {smoothing_s} s, max differences 200 Hz vs 1 kHz: position {dpos:e} m, velocity {dvel:e} m/s, attitude {datt:e} rad, dtheta {dth:e} rad, dv {dv:e} m/s");
    // Measured: 1.2e-9 m; velocity and attitude are closed-form (0); increments agree to rounding.
    assert!(dpos < 1e-8, "position {dpos} m");
    assert!(dvel < 1e-12, "velocity {dvel} m/s");
    assert!(datt < 1e-14, "attitude {datt} rad");
    assert!(dth < 1e-16, "dtheta {dth} rad");
    assert!(dv < 1e-14, "dv {dv} m/s");
}
