//! The sensor error model against its definitions: deterministic terms exactly, random terms statistically
//! with tolerances from sampling theory (each says which).

mod common;

use nalgebra::{Matrix3, Vector3};
use sinsim::frames::BodyVec;
use sinsim::imu::units::*;
use sinsim::imu::{ErrorInjector, ImuErrorModel};
use sinsim::records::ImuIncrement;

fn zero_increment(k: usize, dt: f64) -> ImuIncrement {
    ImuIncrement {
        t: (k + 1) as f64 * dt,
        dt,
        dtheta: BodyVec::zeros(),
        dvel: BodyVec::zeros(),
    }
}

/// Outputs for zero true input: the error alone.
fn errors_alone(model: &ImuErrorModel, seed: u64, n: usize, dt: f64) -> Vec<ImuIncrement> {
    let mut inj = ErrorInjector::new(model, seed);
    (0..n).map(|k| inj.apply(&zero_increment(k, dt))).collect()
}

fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (
        m,
        x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0),
    )
}

/// y = (I + S + M)·x + b·Δt (+ G·Δv for gyros), exactly, on the increments of a manoeuvring flight
/// (paper eq. 16–17 without noise).
#[test]
fn bias_scale_misalignment_and_g_sensitivity_are_exact() {
    let (_, samples) = common::run(
        "[initial]\nlat_deg = 34\nlon_deg = 101\nspeed_mps = 120\n[[segment]]\nkind = \"turn\"\ndirection = \"left\"\n\
         angle_deg = 60\nduration_s = 10\nroll_s = 2\n[[segment]]\nkind = \"custom\"\nduration_s = 5\neuler_rate_dps = [3, -20, 5]\naccel_mps2 = 2\n",
    );
    let mut m = ImuErrorModel::default();
    m.gyro.bias = [1.0 * DEG_PER_HOUR, -2.0 * DEG_PER_HOUR, 0.5 * DEG_PER_HOUR];
    m.gyro.scale = [100.0 * PPM, -50.0 * PPM, 20.0 * PPM];
    m.gyro.misalign = [10.0, -20.0, 30.0, 5.0, -7.0, 11.0].map(|a| a * ARCSEC);
    m.accel.bias = [1.0 * MILLI_G, 0.8 * MILLI_G, -1.2 * MILLI_G];
    m.accel.scale = [300.0 * PPM, 0.0, -100.0 * PPM];
    m.accel.misalign = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0].map(|a| a * 1e-4);
    m.g_sensitivity = Matrix3::identity() * (DEG_PER_HOUR / G0);
    let mut inj = ErrorInjector::new(&m, 9);
    let sm = |s: [f64; 3], a: [f64; 6]| {
        Matrix3::new(
            1.0 + s[0],
            a[0],
            a[1],
            a[2],
            1.0 + s[1],
            a[3],
            a[4],
            a[5],
            1.0 + s[2],
        )
    };
    let (mg, ma) = (
        sm(m.gyro.scale, m.gyro.misalign),
        sm(m.accel.scale, m.accel.misalign),
    );
    for s in &samples {
        let out = inj.apply(&s.imu);
        let dt = s.imu.dt;
        let want_g = mg * s.imu.dtheta.vector()
            + Vector3::from(m.gyro.bias) * dt
            + m.g_sensitivity * s.imu.dvel.vector();
        let want_a = ma * s.imu.dvel.vector() + Vector3::from(m.accel.bias) * dt;
        assert!((out.dtheta.vector() - want_g).norm() <= 1e-15 * want_g.norm());
        assert!((out.dvel.vector() - want_a).norm() <= 1e-15 * want_a.norm());
        assert_eq!(out.t, s.imu.t);
    }
    // Index convention: "xy" is the part of the y input that the x axis senses.
    let mut only = ImuErrorModel::default();
    only.gyro.misalign = [10.0 * ARCSEC, 0.0, 0.0, 0.0, 0.0, 0.0];
    let y_only = ImuIncrement {
        t: 0.01,
        dt: 0.01,
        dtheta: BodyVec::new(0.0, 0.02, 0.0),
        dvel: BodyVec::zeros(),
    };
    let out = ErrorInjector::new(&only, 0).apply(&y_only);
    assert_eq!(out.dtheta.to_array(), [10.0 * ARCSEC * 0.02, 0.02, 0.0]);
}

/// White noise: the increments' errors have σ = N·√Δt. With n = 360 000 samples the sample σ has
/// relative standard error 1/√(2n) = 0.12 %; the tolerance is 5 of those.
#[test]
fn white_noise_sigma() {
    let mut m = ImuErrorModel::default();
    m.gyro.white = [0.1 * DEG_PER_SQRT_HOUR; 3];
    m.accel.white = [0.1 * MILLI_G, 0.05 * MILLI_G, 0.2 * MILLI_G];
    let (n, dt) = (360_000, 0.01);
    let out = errors_alone(&m, 1, n, dt);
    let tol = 5.0 / (2.0 * n as f64).sqrt();
    for a in 0..3 {
        let g: Vec<f64> = out.iter().map(|s| s.dtheta.to_array()[a]).collect();
        let f: Vec<f64> = out.iter().map(|s| s.dvel.to_array()[a]).collect();
        let (mg, vg) = mean_var(&g);
        let (_, vf) = mean_var(&f);
        let want_g = m.gyro.white[a] * dt.sqrt();
        let want_f = m.accel.white[a] * dt.sqrt();
        assert!(
            (vg.sqrt() / want_g - 1.0).abs() < tol,
            "gyro {a}: {}",
            vg.sqrt() / want_g
        );
        assert!(
            (vf.sqrt() / want_f - 1.0).abs() < tol,
            "accel {a}: {}",
            vf.sqrt() / want_f
        );
        // Zero mean: standard error σ/√n.
        assert!(mg.abs() < 5.0 * want_g / (n as f64).sqrt());
    }
}

/// First-order Gauss–Markov bias: stationary variance σ² and autocorrelation e^(−lag/τ). With τ = 10 s over
/// 10⁶ s the estimate rests on ~T/(2τ) = 5·10⁴ independent stretches: relative standard error of the
/// variance √(2/5·10⁴) = 0.6 % (tolerance 3 %), of the lag-τ correlation ~0.005 (tolerance 0.02).
#[test]
fn gauss_markov_variance_and_correlation() {
    let mut m = ImuErrorModel::default();
    m.gyro.gm_sigma = [5.0 * DEG_PER_HOUR; 3];
    m.gyro.gm_tau = [10.0; 3];
    let (n, dt) = (1_000_000, 1.0);
    let out = errors_alone(&m, 3, n, dt);
    let b: Vec<f64> = out.iter().map(|s| s.dtheta.x() / dt).collect();
    let (mean, var) = mean_var(&b);
    let sigma2 = m.gyro.gm_sigma[0].powi(2);
    assert!(
        (var / sigma2 - 1.0).abs() < 0.03,
        "variance ratio {}",
        var / sigma2
    );
    let lag = 10;
    let cov: f64 = b[..n - lag]
        .iter()
        .zip(&b[lag..])
        .map(|(x, y)| (x - mean) * (y - mean))
        .sum::<f64>()
        / (n - lag) as f64;
    let rho = cov / var;
    assert!((rho - (-1.0f64).exp()).abs() < 0.02, "rho(τ) = {rho}");
}

/// Bias random walk: Var(b(t+T) − b(t)) = K²·T, linear in T. Non-overlapping differences over T = 100 s
/// (10⁴ of them: relative standard error 1.4 %, tolerance 6 %) and T = 1000 s (10³: 4.5 %, tolerance 16 %).
#[test]
fn random_walk_variance_grows_linearly() {
    let mut m = ImuErrorModel::default();
    m.accel.random_walk = [20.0 * MICRO_G; 3];
    let (n, dt) = (1_000_000, 1.0);
    let out = errors_alone(&m, 4, n, dt);
    let b: Vec<f64> = out.iter().map(|s| s.dvel.y() / dt).collect();
    for (steps, tol) in [(100usize, 0.06), (1000, 0.16)] {
        let d: Vec<f64> = b.chunks_exact(steps).map(|c| c[steps - 1] - c[0]).collect();
        let var = d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64;
        let want = m.accel.random_walk[1].powi(2) * (steps - 1) as f64 * dt;
        assert!(
            (var / want - 1.0).abs() < tol,
            "T = {steps}: ratio {}",
            var / want
        );
    }
}

/// Quantization: every output is a whole number of LSBs, and the carried remainder keeps the running sum
/// of the outputs within half an LSB of the running sum of the inputs, so the mean error goes to 0.
#[test]
fn quantization_is_exact_multiples_without_drift() {
    let mut m = ImuErrorModel::default();
    m.gyro.lsb = [0.1 * ARCSEC; 3];
    m.accel.lsb = [1e-3; 3];
    m.accel.bias = [0.37e-3, -0.2e-3, 9.80665]; // a true rate that is not a multiple of the LSB
    m.gyro.bias = [3.3 * DEG_PER_HOUR; 3];
    let (n, dt) = (200_000, 0.005);
    let out = errors_alone(&m, 5, n, dt);
    let (mut sum_out, mut sum_true) = ([0.0f64; 3], [0.0f64; 3]);
    for s in &out {
        for a in 0..3 {
            let q = s.dvel.to_array()[a] / m.accel.lsb[a];
            assert!((q - q.round()).abs() < 1e-6, "not a multiple: {q}");
            let qg = s.dtheta.to_array()[a] / m.gyro.lsb[a];
            assert!((qg - qg.round()).abs() < 1e-6);
            sum_out[a] += s.dvel.to_array()[a];
            sum_true[a] += m.accel.bias[a] * dt;
            // 1e-7 m/s of slack for the rounding of two running sums of 2·10⁵ terms up to 10⁴ m/s.
            assert!((sum_out[a] - sum_true[a]).abs() <= 0.5 * m.accel.lsb[a] + 1e-7);
        }
    }
    for a in 0..3 {
        let mean_err = (sum_out[a] - sum_true[a]) / n as f64;
        assert!(mean_err.abs() < m.accel.lsb[a] / n as f64);
    }
}

/// Saturation: a rate above the range comes out clipped at ±range.
#[test]
fn saturation_clips_at_range() {
    let mut m = ImuErrorModel::default();
    m.gyro.range = [400.0 * DEG_PER_S; 3];
    m.accel.range = [10.0 * G0; 3];
    let mut inj = ErrorInjector::new(&m, 0);
    let dt = 0.01;
    let ideal = ImuIncrement {
        t: dt,
        dt,
        dtheta: BodyVec::new(500.0 * DEG_PER_S * dt, -450.0 * DEG_PER_S * dt, 1.0 * dt),
        dvel: BodyVec::new(0.0, 12.0 * G0 * dt, -3.0 * dt),
    };
    let out = inj.apply(&ideal);
    let r = 400.0 * DEG_PER_S * dt;
    assert_eq!(out.dtheta.to_array(), [r, -r, 1.0 * dt]);
    assert_eq!(out.dvel.to_array(), [0.0, 10.0 * G0 * dt, -3.0 * dt]);
}

/// Turn-on bias: a constant per run with σ as given; over 4 000 seeds the sample σ has relative standard
/// error 1/√8000 = 1.1 % (tolerance 5 %), and within a run it does not change.
#[test]
fn turn_on_bias_is_a_random_constant() {
    let mut m = ImuErrorModel::default();
    m.gyro.turn_on_sigma = [4.0 * DEG_PER_HOUR; 3];
    let draws: Vec<f64> = (0..4000u64)
        .map(|seed| ErrorInjector::new(&m, seed).turn_on_biases().0[2])
        .collect();
    let (_, v) = mean_var(&draws);
    assert!((v.sqrt() / m.gyro.turn_on_sigma[2] - 1.0).abs() < 0.05);
    let out = errors_alone(&m, 11, 1000, 0.01);
    assert!(out.iter().all(|s| s.dtheta.z() == out[0].dtheta.z()));
}

/// Turn-on scale factor: a random constant per run added to the fixed scale, σ as given (over 4 000
/// seeds the sample σ has relative standard error 1/√8000 = 1.1 %, tolerance 5 %, and the mean is the
/// fixed part within 4σ/√4000); an increment x comes out as (1 + s + s_on)·x exactly, and the other
/// streams (the white noise here) are unchanged by the new term.
#[test]
fn turn_on_scale_is_a_random_constant_on_top_of_the_fixed_scale() {
    let mut m = ImuErrorModel::default();
    m.accel.scale = [200e-6; 3];
    m.accel.turn_on_scale_sigma = [500e-6; 3];
    let draws: Vec<f64> = (0..4000u64)
        .map(|seed| ErrorInjector::new(&m, seed).scale_factors().1[1])
        .collect();
    let (mean, v) = mean_var(&draws);
    assert!((v.sqrt() / 500e-6 - 1.0).abs() < 0.05, "σ {}", v.sqrt());
    assert!(
        (mean - 200e-6).abs() < 4.0 * 500e-6 / 4000f64.sqrt(),
        "mean {mean}"
    );
    let mut inj = ErrorInjector::new(&m, 7);
    let s = inj.scale_factors().1;
    let dt = 0.01;
    let ideal = ImuIncrement {
        t: dt,
        dt,
        dtheta: BodyVec::new(0.0, 0.0, 0.0),
        dvel: BodyVec::new(1.0 * dt, 2.0 * dt, 9.8 * dt),
    };
    let out = inj.apply(&ideal).dvel.to_array();
    for (k, x) in [1.0 * dt, 2.0 * dt, 9.8 * dt].iter().enumerate() {
        assert!((out[k] - (1.0 + s[k]) * x).abs() < 1e-16, "axis {k}");
    }
    let mut noisy = ImuErrorModel::default();
    noisy.gyro.white = [1e-4; 3];
    let mut with_scale = noisy.clone();
    with_scale.gyro.turn_on_scale_sigma = [1e-3; 3];
    let a = errors_alone(&noisy, 3, 50, dt);
    let b = errors_alone(&with_scale, 3, 50, dt);
    assert_eq!(
        a, b,
        "zero rate: the scale adds nothing, and the noise streams are the same"
    );
}

/// The same seed gives identical output; another seed different output; and changing the gyro-x ARW does
/// not change the noise of any other channel (independent streams).
#[test]
fn reproducible_and_independent_streams() {
    let mut m = ImuErrorModel::default();
    m.gyro.white = [0.1 * DEG_PER_SQRT_HOUR; 3];
    m.accel.white = [0.1 * MILLI_G; 3];
    m.gyro.gm_sigma = [1.0 * DEG_PER_HOUR; 3];
    m.accel.random_walk = [5.0 * MICRO_G; 3];
    let a = errors_alone(&m, 7, 2000, 0.005);
    let b = errors_alone(&m, 7, 2000, 0.005);
    let c = errors_alone(&m, 8, 2000, 0.005);
    assert_eq!(a, b);
    assert!(a.iter().zip(&c).all(|(x, y)| x.dtheta.x() != y.dtheta.x()));
    let mut m2 = m.clone();
    m2.gyro.white[0] *= 3.0;
    m2.gyro.gm_sigma[0] = 0.0;
    let d = errors_alone(&m2, 7, 2000, 0.005);
    for (x, y) in a.iter().zip(&d) {
        assert_eq!(x.dtheta.y(), y.dtheta.y());
        assert_eq!(x.dtheta.z(), y.dtheta.z());
        assert_eq!(x.dvel.to_array(), y.dvel.to_array());
    }
}

/// Allan deviation of a simulated static hour at 100 Hz with ARW N = 0.1 °/√h: σ(τ) = N/√τ (IEEE Std 952,
/// white rate noise), so σ(1 s) = N within 3 %: the overlapping estimator at τ = 1 s over 3600 s has about
/// 1.5·T/τ = 5400 equivalent degrees of freedom, a relative uncertainty of 1/√(2·5400) ≈ 1 %, so 3 % is
/// 3σ. The fitted N agrees as well.
#[test]
fn allan_deviation_of_white_noise_is_arw_over_sqrt_tau() {
    use sinsim::analysis::allan::{cluster_sizes, fit, overlapping_adev};
    let mut m = ImuErrorModel::default();
    m.gyro.white = [0.1 * DEG_PER_SQRT_HOUR; 3];
    m.gyro.bias = [15.0 * DEG_PER_HOUR; 3]; // a constant (Earth rate) does not change σ(τ)
    let (n, dt) = (360_000, 0.01);
    let out = errors_alone(&m, 21, n, dt);
    let ms = cluster_sizes(n, 10);
    let taus: Vec<f64> = ms.iter().map(|&k| k as f64 * dt).collect();
    let i1 = taus.iter().position(|t| (t - 1.0).abs() < 1e-9).unwrap();
    for a in 0..3 {
        let x: Vec<f64> = out.iter().map(|s| s.dtheta.to_array()[a]).collect();
        let adev = overlapping_adev(&x, dt, &ms);
        let n_true = m.gyro.white[a];
        assert!(
            (adev[i1] / n_true - 1.0).abs() < 0.03,
            "σ(1 s)/N = {}",
            adev[i1] / n_true
        );
        let f = fit(&taus, &adev);
        let (n_fit, slope) = f.white.expect("a −1/2 slope");
        assert!(
            (n_fit / n_true - 1.0).abs() < 0.03,
            "fitted N ratio {}",
            n_fit / n_true
        );
        assert!((slope + 0.5).abs() < 0.05);
    }
}

/// A bias random walk of density K has σ(τ) = K·√(τ/3) (IEEE Std 952); the fit reads K back within 15 %
/// (the fit takes the point whose slope is closest to +1/2, where ~10³ independent clusters remain).
#[test]
fn allan_deviation_of_random_walk_gives_k() {
    use sinsim::analysis::allan::{cluster_sizes, fit, overlapping_adev};
    let mut m = ImuErrorModel::default();
    m.gyro.random_walk = [0.05 * DEG_PER_HOUR_PER_SQRT_HOUR; 3];
    m.gyro.white = [0.001 * DEG_PER_SQRT_HOUR; 3];
    let (n, dt) = (400_000, 0.1);
    let out = errors_alone(&m, 22, n, dt);
    let ms = cluster_sizes(n, 10);
    let taus: Vec<f64> = ms.iter().map(|&k| k as f64 * dt).collect();
    let x: Vec<f64> = out.iter().map(|s| s.dtheta.x()).collect();
    let adev = overlapping_adev(&x, dt, &ms);
    let f = fit(&taus, &adev);
    let (k, slope) = f.random_walk.expect("a +1/2 slope");
    assert!(
        (k / m.gyro.random_walk[0] - 1.0).abs() < 0.15,
        "K ratio {}",
        k / m.gyro.random_walk[0]
    );
    assert!((slope - 0.5).abs() < 0.15);
    // White noise is also seen at short τ.
    let (nw, _) = f.white.expect("white noise at short τ");
    assert!(
        (nw / m.gyro.white[0] - 1.0).abs() < 0.1,
        "N ratio {}",
        nw / m.gyro.white[0]
    );
}
