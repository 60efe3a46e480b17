//! Linear covariance analysis against Monte Carlo: for a tactical-grade IMU over a manoeuvring flight,
//! the σ of every error component from 200 simulated noise draws agrees with the σ the linear error model
//! propagates (docs/validation.md), and the Monte Carlo mean with the model's mean (driven by the
//! deterministic sensor errors).

use sinsim::analysis::covariance::covariance;
use sinsim::analysis::montecarlo::monte_carlo;
use sinsim::motion::MotionPlan;
use sinsim::scenario::Scenario;

/// Six minutes: level flight, a 90° banked turn, a climb, an acceleration, a turn the other way. The
/// tactical preset (STIM300: turn-on bias, bias instability, ARW/VRW, g-sensitivity) plus random walks
/// and scale-factor and misalignment errors, so that every term of the linear model is exercised.
pub const TACTICAL_FLIGHT: &str = r#"
name = "tactical-6min"
seed = 11
[initial]
lat_deg = 45.0
lon_deg = 7.0
height_m = 1000.0
speed_mps = 80.0
yaw_deg = 30.0
[imu]
rate_hz = 100.0
preset = "tactical"
[imu.gyro]
rrw_dphpsh = 2.0
scale_ppm = [300, -200, 150]
misalign_arcsec = [20, -10, 15, 5, -25, 10]
[imu.accel]
rrw_ug_psqrts = 2.0
scale_ppm = [500, 300, -400]
[nav]
subsamples = 2
[[segment]]
kind = "uniform"
duration_s = 40
[[segment]]
kind = "turn"
direction = "right"
angle_deg = 90
duration_s = 30
roll_s = 4
[[segment]]
kind = "climb"
angle_deg = 5
pitch_s = 5
duration_s = 40
[[segment]]
kind = "accelerate"
accel_mps2 = 1.0
to_speed_mps = 120
[[segment]]
kind = "turn"
direction = "left"
angle_deg = 180
duration_s = 60
roll_s = 5
[[segment]]
kind = "uniform"
duration_s = 122
"#;

#[test]
fn monte_carlo_sigma_agrees_with_the_linear_covariance() {
    let s = Scenario::from_toml_str(TACTICAL_FLIGHT, "tactical-6min").unwrap();
    let plan = MotionPlan::new(&s).unwrap();
    let rate = s.imu.rate_hz;
    assert!((plan.duration() - 360.0).abs() < 1.0, "{}", plan.duration());
    // Statistics every 10 s (every 500th update at 50 Hz).
    let every = 500;
    let runs = 200;
    let mc = monte_carlo(&s, &plan, rate, runs, every, &|| {}).unwrap();
    let cov = covariance(&s, &plan, rate, every, 0.05).unwrap();
    assert_eq!(mc.times.len(), cov.times.len());
    // σ from N runs has a relative standard error 1/√(2(N−1)) = 5 % for N = 200 (Gaussian errors):
    // 4 standard errors.
    let tol = 4.0 / (2.0 * (runs as f64 - 1.0)).sqrt();
    let names = [
        "pitch", "roll", "yaw", "v_E", "v_N", "v_U", "p_E", "p_N", "p_U",
    ];
    let mut worst = [0.0f64; 9];
    for (k, t) in cov.times.iter().enumerate() {
        assert!((mc.times[k] - t).abs() < 1e-9);
        if *t < 30.0 {
            continue;
        }
        for c in 0..9 {
            let (m, sc) = (mc.std[k][c], cov.std[k][c]);
            let r = m / sc - 1.0;
            worst[c] = worst[c].max(r.abs());
            assert!(
                r.abs() < tol,
                "{} at {t} s: Monte Carlo σ {m:.4e}, covariance σ {sc:.4e} ({:+.1} %)",
                names[c],
                100.0 * r
            );
            // The mean: within 4 standard errors of the Monte Carlo mean (σ/√N), plus 2 % of the mean
            // for the model's linearization.
            let (mm, cm) = (mc.mean[k][c], cov.mean[k][c]);
            assert!(
                (mm - cm).abs() < 4.0 * sc / (runs as f64).sqrt() + 0.02 * cm.abs(),
                "{} mean at {t} s: Monte Carlo {mm:.4e}, covariance {cm:.4e} (σ {sc:.3e})",
                names[c]
            );
        }
    }
    eprintln!("largest |σ_MC/σ_cov − 1| per component: {worst:.3?}");
    // The analysis is not trivially zero: the errors grow.
    let last = cov.std.last().unwrap();
    assert!(last[6] > 10.0 && last[0] > 1e-5, "{last:?}");
}
