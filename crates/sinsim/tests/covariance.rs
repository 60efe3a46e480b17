//! Linear covariance analysis against Monte Carlo: for a tactical-grade IMU over a manoeuvring flight,
//! the σ of every error component from 200 simulated noise draws agrees with the σ the linear error model
//! propagates (docs/validation.md), and the Monte Carlo mean with the model's mean (driven by the
//! deterministic sensor errors).

use sinsim::analysis::covariance::covariance;
use sinsim::analysis::montecarlo::monte_carlo;
use sinsim::scenario::Scenario;

/// Six minutes: level flight, a 90° banked turn, a climb, an acceleration, a turn the other way. The
/// tactical preset (STIM300: turn-on bias, bias instability, ARW/VRW, g-sensitivity) plus random walks
/// and scale-factor and misalignment errors, so that every term of the linear model is exercised.
const TACTICAL_FLIGHT: &str = include_str!("../../../examples/tactical-flight.toml");

/// The same flight with turn-on scale-factor errors on both triads (a new draw per run), so that the
/// model's scale-factor states are tested against the Monte Carlo too.
#[test]
fn monte_carlo_sigma_agrees_with_the_linear_covariance() {
    let text = TACTICAL_FLIGHT
        .replace("[imu.gyro]\n", "[imu.gyro]\nturn_on_scale_ppm = 3000\n")
        .replace(
            "[imu.accel]\n",
            "[imu.accel]\nturn_on_scale_ppm = [1000, 1000, 300]\n",
        );
    assert!(text.matches("turn_on_scale_ppm").count() == 2);
    let s = Scenario::from_toml_str(&text, "tactical-6min").unwrap();
    let plan = s.plan().unwrap();
    let rate = s.imu.rate_hz;
    assert!((plan.duration() - 360.0).abs() < 1.0, "{}", plan.duration());
    // Statistics every 10 s (every 500th update at 50 Hz).
    let every = 500;
    let runs = 200;
    let mc = monte_carlo(&s, rate, runs, every, &|| {}).unwrap();
    let cov = covariance(&s, rate, every, 0.05).unwrap();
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

/// The covariance tool's mean is the linear error model driven by the deterministic sensor errors; at rest
/// at 45° latitude (Foucault coupling on), with gyro biases on all three axes, an accelerometer bias and
/// initial misalignments, it must follow the full nonlinear simulation over 2 h. Measured: misfits of
/// 2.5e-4 to 1.1e-3 of each attitude and horizontal component's largest value, 4–5e-3 for the vertical
/// velocity and height (small, and driven by the Coriolis term of the East velocity error); the model is
/// first order in the errors and drops the radii's change with latitude. Asserted to 1 % and 2 %.
#[test]
fn covariance_mean_follows_the_nonlinear_simulation_at_rest() {
    use sinsim::sim::Simulation;
    let text = r#"
[initial]
lat_deg = 45.0
lon_deg = 10.0
height_m = 0.0
[imu]
rate_hz = 20.0
[imu.gyro]
bias_dph = [0.02, -0.01, 0.03]
[imu.accel]
bias_ug = [50, -30, 0]
[nav]
vertical = "damped"
[nav.initial_error]
attitude_arcsec = [10, -5, 60]
[[segment]]
kind = "static"
duration_s = 7200
"#;
    let s = Scenario::from_toml_str(text, "static45").unwrap();
    let every = 100; // 10 s at 10 Hz updates
    let cov = covariance(&s, 20.0, every, 1.0).unwrap();
    let mut sim = Vec::new();
    let mut k = 0u64;
    for step in Simulation::new(&s).rate_hz(20.0).run().unwrap() {
        if let Some(u) = step.unwrap().update {
            k += 1;
            if k.is_multiple_of(every) {
                sim.push(u.error());
            }
        }
    }
    assert_eq!(sim.len() + 1, cov.times.len());
    // The nine linear components (the Monte Carlo's first nine).
    let value = |e: &sinsim::records::NavError| sinsim::analysis::montecarlo::components(e);
    let mut largest = [0.0f64; 9];
    let mut misfit = [0.0f64; 9];
    for (e, m) in sim.iter().zip(&cov.mean[1..]) {
        let v = value(e);
        for c in 0..9 {
            largest[c] = largest[c].max(v[c].abs());
            misfit[c] = misfit[c].max((v[c] - m[c]).abs());
        }
    }
    let rel: Vec<f64> = (0..9).map(|c| misfit[c] / largest[c].max(1e-12)).collect();
    eprintln!(
        "largest {:?}\nrelative misfit {:?}",
        largest.map(|x| format!("{x:.2e}")),
        rel.iter().map(|x| format!("{x:.1e}")).collect::<Vec<_>>()
    );
    // Horizontal position errors reach kilometres; the vertical one is held by the damping loop.
    assert!(largest[6].max(largest[7]) > 100.0, "{largest:?}");
    for c in 0..9 {
        let tol = if c == 5 || c == 8 { 0.02 } else { 0.01 };
        assert!(
            rel[c] < tol,
            "component {c}: misfit {} of {}",
            misfit[c],
            largest[c]
        );
    }
}
