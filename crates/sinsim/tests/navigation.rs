//! The strapdown navigator on ideal IMU data (closure against the exact truth), its convergence order,
//! and the paper's experiment with the Table 1 errors.

use sinsim::nav::{NavConfig, VelocityRotation};
use sinsim::records::NavError;
use sinsim::scenario::Scenario;
use sinsim::sim::Simulation;

use sinsim::validation::closure::Closure;

fn closure(text: &str, ideal: bool, rate: Option<f64>, config: Option<NavConfig>) -> Closure {
    let mut s = Scenario::from_toml_str(text, "example").unwrap();
    if let Some(c) = config {
        s.nav.config = c;
    }
    let rate = rate.unwrap_or(s.imu.rate_hz);
    sinsim::validation::closure::closure(&s, rate, ideal).unwrap()
}

const PAPER: &str = include_str!("../../../examples/paper.toml");

/// The issue's accuracy target: ideal IMU, paper scenario, 200 Hz, 2 sub-samples: horizontal ≤ 1 mm,
/// velocity ≤ 1e-5 m/s, attitude ≤ 0.01 arcsec over the whole 780 s (measured: 0.07 mm, 3.6e-7 m/s,
/// 4.2e-5 arcsec; docs/validation.md).
#[test]
fn paper_ideal_closure_meets_the_targets() {
    let c = closure(PAPER, true, None, None);
    println!(
        "paper ideal: horizontal {:e} m, velocity {:e} m/s, attitude {:e} arcsec, vertical {:e} m",
        c.horizontal, c.velocity, c.attitude_arcsec, c.vertical
    );
    assert!(c.horizontal <= 1e-3, "{}", c.horizontal);
    assert!(c.velocity <= 1e-5, "{}", c.velocity);
    assert!(c.attitude_arcsec <= 0.01, "{}", c.attitude_arcsec);
    assert_eq!(c.last.t, 780.0);
}

/// The attitude quaternion stays normalized (Newton-step renormalization) over a day of updates.
#[test]
fn quaternion_norm_stays_one() {
    use sinsim::nav::Strapdown;
    use sinsim::records::NavState;
    let s = Scenario::from_toml_str(include_str!("../../../examples/ship.toml"), "ship").unwrap();
    let g = sinsim::trajectory::TruthGenerator::new(&s.plan().unwrap(), 50.0);
    let mut nav = Strapdown::new(NavState::from_truth(&g.initial()), NavConfig::default());
    let imu: Vec<_> = g.map(|x| x.unwrap().imu).collect();
    for c in imu.chunks_exact(2) {
        nav.update(c);
    }
    let q = nav.state().q.into_inner();
    assert!((q.norm() - 1.0).abs() < 1e-15, "{}", q.norm() - 1.0);
}

/// Ideal closure of every other example (bounds ~10× the measured values).
#[test]
fn every_example_closes_on_ideal_data() {
    for (name, text, h, v, a) in [
        (
            "car",
            include_str!("../../../examples/car.toml"),
            5e-5,
            1e-6,
            1e-4,
        ),
        (
            "ship",
            include_str!("../../../examples/ship.toml"),
            2e-4,
            1e-7,
            1e-5,
        ),
        (
            "aerobatic",
            include_str!("../../../examples/aerobatic.toml"),
            1e-3,
            1e-5,
            1e-3,
        ),
        (
            "tactical-flight",
            include_str!("../../../examples/tactical-flight.toml"),
            1e-3,
            1e-5,
            1e-3,
        ),
    ] {
        let c = closure(text, true, None, None);
        println!(
            "{name}: horizontal {:e} m, velocity {:e} m/s, attitude {:e} arcsec",
            c.horizontal, c.velocity, c.attitude_arcsec
        );
        assert!(c.horizontal <= h, "{name}: {}", c.horizontal);
        assert!(c.velocity <= v, "{name}: {}", c.velocity);
        assert!(c.attitude_arcsec <= a, "{name}: {}", c.attitude_arcsec);
    }
}

/// At rest the solution stays at the truth: 10 minutes (before the free vertical channel, which grows as
/// e^(t·√(2g/R)) ≈ e^(t/570 s), can amplify rounding) within 1e-9 in velocity [m/s] and attitude [rad];
/// the position, integrated with compensated summation, within ∫|δv| dt ≤ 600 s × max |δv|.
#[test]
fn static_solution_stays_at_the_truth() {
    let text = include_str!("../../../examples/static.toml").replace("3600.0", "600.0");
    let c = closure(&text, true, None, None);
    let bound = 600.0 * c.velocity;
    assert!(
        c.horizontal <= bound && c.vertical <= bound,
        "{} {} (bound {bound})",
        c.horizontal,
        c.vertical
    );
    assert!(c.velocity < 1e-9, "{}", c.velocity);
    assert!(
        c.attitude_arcsec / 206_264.8 < 1e-9,
        "{}",
        c.attitude_arcsec
    );
}

/// A swaying base (the first segment, as before an alignment): five minutes of 3°/5°/1.5° sway at
/// 6–11 s periods with 0.3 m of heave, at 100 Hz. The navigator on the ideal increments closes onto the
/// truth: the increments are consistent with the closed-form attitude and heave (attitude within
/// 1e-4″, velocity 1e-7 m/s, position 1 mm).
#[test]
fn swaying_base_closes_on_ideal_data() {
    let text = "[initial]\nlat_deg = 30\nlon_deg = 114\nyaw_deg = 40\n[imu]\nrate_hz = 100\n\
                [[segment]]\nkind = \"sway\"\nduration_s = 300\namplitude_deg = [3, 5, 1.5]\n\
                period_s = [8, 11, 6]\nheave_m = 0.3\nheave_period_s = 5\n";
    let c = closure(text, true, None, None);
    println!(
        "sway ideal: horizontal {:e} m, vertical {:e} m, velocity {:e} m/s, attitude {:e} arcsec",
        c.horizontal, c.vertical, c.velocity, c.attitude_arcsec
    );
    assert!(c.attitude_arcsec < 1e-4, "{}", c.attitude_arcsec);
    assert!(c.velocity < 1e-7, "{}", c.velocity);
    assert!(
        c.horizontal < 1e-3 && c.vertical < 1e-3,
        "{} {}",
        c.horizontal,
        c.vertical
    );
}

/// The second-order velocity update misses (T³/6)·ω×(ω×f) per update, so its error falls as T²: four
/// times per halving of T. The exact form removes that term; what remains falls faster than T².
#[test]
fn errors_fall_at_the_promised_order() {
    let second = NavConfig {
        velocity_rotation: VelocityRotation::SecondOrder,
        ..NavConfig::default()
    };
    let e100 = closure(PAPER, true, Some(100.0), Some(second));
    let e200 = closure(PAPER, true, Some(200.0), Some(second));
    let e400 = closure(PAPER, true, Some(400.0), Some(second));
    for (a, b) in [(&e100, &e200), (&e200, &e400)] {
        let r = a.horizontal / b.horizontal;
        assert!((r - 4.0).abs() < 0.5, "second-order position ratio {r}");
        let rv = a.velocity / b.velocity;
        assert!((rv - 4.0).abs() < 0.5, "second-order velocity ratio {rv}");
    }
    let x100 = closure(PAPER, true, Some(100.0), None);
    let x400 = closure(PAPER, true, Some(400.0), None);
    assert!(
        x100.horizontal / x400.horizontal > 16.0,
        "{}",
        x100.horizontal / x400.horizontal
    );
    assert!(x100.velocity / x400.velocity > 10.0);
}

/// Aggressive manoeuvres (15 °/s at 70° bank, 48 °/s roll-ins): the second-order update misses
/// (T³/6)·ω×(ω×f) ≈ 3.3e-7 m/s per 100 Hz update in the steady turns (ω = 0.26 rad/s, f = g/cos 70°) and
/// more in the roll-ins; over the 225 s flight that is centimetres (the turns rotate the error, so it
/// partly averages out). The exact rotation term removes it: measured 17 mm against 0.25 mm.
#[test]
fn aggressive_manoeuvres_need_the_exact_rotation_term() {
    let text = include_str!("../../../examples/aerobatic.toml");
    let second = NavConfig {
        velocity_rotation: VelocityRotation::SecondOrder,
        ..NavConfig::default()
    };
    let s = closure(text, true, None, Some(second));
    let x = closure(text, true, None, None);
    println!(
        "aerobatic: second-order {:e} m, exact {:e} m",
        s.horizontal, x.horizontal
    );
    assert!(s.horizontal > 0.01, "{}", s.horizontal);
    assert!(
        x.horizontal < s.horizontal / 20.0,
        "{} vs {}",
        x.horizontal,
        s.horizontal
    );
}

/// With the paper's Table 1 errors the horizontal error at 5–500 s is of the paper's order (Table 2):
/// within a factor 3 of 0.101, 0.524, 2.27, 14.1, 52.6, 405, 884 m. The trajectories differ (the paper
/// does not list its 86 segments), so digits do not match; docs/paper-replication.md compares them.
#[test]
fn paper_preset_errors_are_of_the_papers_order() {
    let mut s = Scenario::from_toml_str(PAPER, "paper").unwrap();
    s.output.times_s = vec![5.0, 10.0, 20.0, 50.0, 100.0, 300.0, 500.0];
    let paper = [0.101, 0.524, 2.270, 14.105, 52.583, 405.051, 883.645];
    let mut k = 0;
    for step in Simulation::new(&s).rate_hz(200.0).run().unwrap() {
        if let Some(u) = step.unwrap().update {
            if k < paper.len() && u.nav.t >= s.output.times_s[k] - 1e-9 {
                let r = u.error().horizontal / paper[k];
                println!(
                    "t = {}: {} m (paper {}), ratio {r:.2}",
                    u.nav.t,
                    u.error().horizontal,
                    paper[k]
                );
                assert!((1.0 / 3.0..3.0).contains(&r), "t = {}: ratio {r}", u.nav.t);
                k += 1;
            }
        }
    }
    assert_eq!(k, paper.len());
}

/// Initial errors are applied as given: misalignment φ (arcsec), velocity and position (ENU) at t = 0.
#[test]
fn initial_errors_are_applied_exactly() {
    let text = format!(
        "{PAPER}\n[nav.initial_error]\nattitude_arcsec = [10, -20, 30]\nvelocity_mps = [0.1, -0.2, 0.05]\nposition_m = [5, -3, 2]\n"
    );
    let s = Scenario::from_toml_str(&text, "paper+errors").unwrap();
    let p = Simulation::new(&s).rate_hz(200.0).run().unwrap();
    let e = NavError::new(&p.initial_nav(), &p.initial_truth());
    let arcsec = |x: f64| x.to_degrees() * 3600.0;
    for (got, want) in e.misalignment.iter().zip([10.0, -20.0, 30.0]) {
        assert!((arcsec(*got) - want).abs() < 1e-9, "{}", arcsec(*got));
    }
    for (got, want) in e.velocity.iter().zip([0.1, -0.2, 0.05]) {
        assert!((got - want).abs() < 1e-15);
    }
    for (got, want) in e.position.iter().zip([5.0, -3.0, 2.0]) {
        assert!((got - want).abs() < 1e-8, "{got}");
    }
}

/// Near the pole, at steep pitch and any heading: the solution still closes (no NaN, no blow-up). At
/// 88° latitude the transport rate's tan φ term is 29 times its value at the equator.
#[test]
fn high_latitude_steep_pitch_any_heading() {
    let text = r#"
[initial]
lat_deg = 88.0
lon_deg = -45.0
height_m = 500.0
speed_mps = 150.0
yaw_deg = 135.0
[[segment]]
kind = "turn"
direction = "right"
angle_deg = 270
duration_s = 40
roll_s = 3
[[segment]]
kind = "climb"
angle_deg = 85
pitch_s = 10
duration_s = 5
[[segment]]
kind = "custom"
duration_s = 10
euler_rate_dps = [0, 0, 20]
"#;
    let c = closure(text, true, None, None);
    println!(
        "polar: horizontal {:e} m, velocity {:e} m/s, attitude {:e} arcsec",
        c.horizontal, c.velocity, c.attitude_arcsec
    );
    assert!(
        c.horizontal.is_finite() && c.horizontal < 1e-3,
        "{}",
        c.horizontal
    );
    assert!(c.velocity < 1e-5 && c.attitude_arcsec < 1e-3);
}

/// The free vertical channel diverges as e^(t·√(2g/R)) under a vertical accelerometer bias; the damped one
/// (time constant τ = 100 s, a perfect height reference) settles. Its steady state from δḣ = δv − k₁δh = 0
/// and δv̇ = b + (2g/R − k₂)·δh = 0 with k₂ = 1/τ² + 2g/R is δh = b·τ² = 9.81 m for b = 100 µg; a critically
/// damped loop does not overshoot it.
#[test]
fn damped_vertical_channel_stays_bounded() {
    // The static example without its tactical IMU: the one deliberate bias alone.
    let base = include_str!("../../../examples/static.toml")
        .replace("3600.0", "3000.0")
        .replace("preset = \"tactical\"", "preset = \"ideal\"");
    let with_bias = format!("{base}\n[imu.accel]\nbias_ug = [0, 0, 100]\n");
    let free = closure(&with_bias, false, None, None);
    let damped_text =
        format!("{with_bias}\n[nav]\nvertical = \"damped\"\nvertical_time_constant_s = 100\n");
    let damped = closure(&damped_text, false, None, None);
    println!(
        "vertical: free {} m, damped {} m",
        free.vertical, damped.vertical
    );
    // Free: ½·b·t²·(growth) ≥ ½ · 9.8e-4 · 3000² ≈ 4.4 km.
    assert!(free.vertical > 4000.0, "{}", free.vertical);
    let b_tau2 = 100e-6 * 9.806_65 * 100.0 * 100.0;
    assert!(
        (damped.last.position[2] - b_tau2).abs() < 0.01 * b_tau2,
        "{}",
        damped.last.position[2]
    );
    assert!(damped.vertical < 1.01 * b_tau2);
}

/// The pipeline streams: an hour at 200 Hz (720 000 samples) through truth, errors and navigation raises
/// the process's peak resident memory by far less than storing the samples would (720 000 samples of
/// truth + two IMU records + updates ≈ 200 MB). Linux only (reads VmHWM from /proc/self/status).
#[test]
fn an_hour_at_200_hz_runs_in_bounded_memory() {
    let peak_kb = || -> Option<u64> {
        let s = std::fs::read_to_string("/proc/self/status").ok()?;
        let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
        line.split_whitespace().nth(1)?.parse().ok()
    };
    let Some(before) = peak_kb() else {
        eprintln!("skipped: no /proc/self/status");
        return;
    };
    // The static example carries a tactical IMU already; the run here is at 200 Hz.
    let text =
        include_str!("../../../examples/static.toml").replace("rate_hz = 100.0", "rate_hz = 200.0");
    let s = Scenario::from_toml_str(&text, "hour").unwrap();
    let mut count = 0u64;
    for step in Simulation::new(&s).rate_hz(200.0).run().unwrap() {
        let step = step.unwrap();
        count += step.update.is_some() as u64;
    }
    assert_eq!(count, 360_000);
    let after = peak_kb().unwrap();
    assert!(
        after - before < 20_000,
        "peak RSS grew by {} kB",
        after - before
    );
}

/// Monte Carlo against a closed form: at rest with velocity random walk N only, each horizontal velocity
/// error is a random walk with σ(t) = N·√t for t ≪ the Schuler period. With 200 runs the sample σ has a
/// relative standard error of 1/√398 = 5 %; the tolerance is 15 %. The statistics do not depend on the
/// number of threads (fixed blocks merged in order).
#[test]
fn monte_carlo_sigma_matches_random_walk_and_is_thread_independent() {
    use sinsim::analysis::montecarlo::monte_carlo;
    let text = r#"
seed = 5
[initial]
lat_deg = 34.0
lon_deg = 101.0
[imu]
rate_hz = 20.0
[imu.accel]
vrw_mps_psqrth = 0.6
[nav]
vertical = "damped"
[[segment]]
kind = "static"
duration_s = 60
"#;
    let s = Scenario::from_toml_str(text, "mc").unwrap();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| monte_carlo(&s, 20.0, 200, 10, &|| {}).unwrap())
    };
    let a = run(1);
    let b = run(2);
    assert_eq!(a, b);
    let n = 0.6 / 60.0; // m/s/√s
    let k = a
        .times
        .iter()
        .position(|t| (t - 60.0).abs() < 1e-9)
        .unwrap();
    for c in [3, 4] {
        let ratio = a.std[k][c] / (n * 60f64.sqrt());
        assert!((ratio - 1.0).abs() < 0.15, "component {c}: σ ratio {ratio}");
        // Zero mean within 4 standard errors.
        assert!(a.mean[k][c].abs() < 4.0 * a.std[k][c] / (200f64).sqrt());
    }
}

/// Checks one closed-form series (`sinsim::validation::inertial`, where each formula is derived) to
/// `tol` of its amplitude, printing the misfit.
fn assert_closed_form(c: &sinsim::validation::inertial::SeriesCheck, tol: f64) {
    println!(
        "{}: amplitude {:.4e} {}, worst misfit {:.3e} ({:.2e} of the amplitude)",
        c.name,
        c.amplitude(),
        c.unit,
        c.worst_misfit(),
        c.relative_misfit()
    );
    assert!(c.t.len() >= 100, "{}: {} points", c.name, c.t.len());
    assert!(
        c.relative_misfit() < tol,
        "{}: {:.3e} of the amplitude",
        c.name,
        c.relative_misfit()
    );
}

/// Schuler oscillation under a North accelerometer bias at the equator, over 2 h:
/// δv_N = (b/ω_s)·sin ω_s t, δp_N = (b/ω_s²)·(1 − cos ω_s t). Measured 2e-8 and 7e-9 of the amplitudes
/// (the closed form is the linearized error model, exact to first order in the errors); asserted to 1e-5.
#[test]
fn accelerometer_bias_gives_the_schuler_oscillation() {
    for c in sinsim::validation::inertial::schuler_accelerometer_bias() {
        assert_closed_form(&c, 1e-5);
    }
}

/// Schuler oscillation under a North gyro bias at the equator, over 2 h: δv_E = R·ε·(1 − cos ω_s t),
/// φ_N = −(ε/ω_s)·sin ω_s t. Measured 0.6 % and 1.2 % of the amplitudes, the remainder being the East
/// velocity error's coupling into the damped vertical channel through 2Ω × δv, which the single-channel
/// form leaves out; asserted to 1 % and 2 %.
#[test]
fn gyro_bias_gives_the_schuler_oscillation() {
    let c = sinsim::validation::inertial::schuler_gyro_bias();
    assert_closed_form(&c[0], 0.01);
    assert_closed_form(&c[1], 0.02);
}

/// Gyro bias with Earth-rate coupling (Up gyro at the equator, 2 h):
/// δL = (ε/Ω)·[1 − (ω_s² cos Ωt − Ω² cos ω_s t)/(ω_s² − Ω²)], φ_U = −(ε/Ω)·sin Ωt. Measured 542 m and
/// 3.3e-4 rad at most, misfits 8e-9 and 2e-9 of them (second order in the errors); asserted to 1e-5.
#[test]
fn up_gyro_bias_couples_through_the_earth_rate() {
    let c = sinsim::validation::inertial::earth_rate_gyro_bias();
    assert!(c[0].amplitude() > 500.0);
    for c in &c {
        assert_closed_form(c, 1e-5);
    }
}

/// The free vertical channel diverges: δh = (b/k²)(cosh kt − 1), δv_U = (b/k)·sinh kt, k² = −∂g/∂h of
/// the gravity model, at 89.5° latitude over 1000 s (630 m). Asserted to 1e-4 of the amplitudes.
#[test]
fn free_vertical_channel_diverges_as_cosh() {
    let c = sinsim::validation::inertial::free_vertical_channel();
    assert!(c[0].amplitude() > 600.0);
    for c in &c {
        assert_closed_form(c, 1e-4);
    }
}

/// The damped vertical channel is critically damped: δh = b·τ²·[1 − (1 + t/τ)·e^(−t/τ)], which settles at
/// b·τ² = 9.81 m instead of diverging. Measured 7e-4 of b·τ² (the loop is applied once per update, an
/// Euler step of 40 ms on τ = 100 s); asserted to 2e-3.
#[test]
fn damped_vertical_channel_follows_its_closed_form() {
    for c in sinsim::validation::inertial::damped_vertical_channel() {
        assert_closed_form(&c, 2e-3);
    }
}

/// The signs of `[nav.initial_error]` as docs/scenario.md works them through: navigation minus truth,
/// φ_U = +60″ makes the navigator's (counter-clockwise) yaw 60″ smaller.
#[test]
fn initial_error_signs_as_documented() {
    let text = "[initial]\nlat_deg = 34\nlon_deg = 108\nspeed_mps = 10\n[nav.initial_error]\n\
                attitude_arcsec = [0, 0, 60]\nposition_m = [0, 10, 0]\nvelocity_mps = [0.1, 0, 0]\n\
                [[segment]]\nkind = \"uniform\"\nduration_s = 1\n";
    let s = Scenario::from_toml_str(text, "signs").unwrap();
    let e = Simulation::new(&s).run().unwrap().initial_error();
    let arcsec = std::f64::consts::PI / 648_000.0;
    assert!(
        (e.attitude[2] + 60.0 * arcsec).abs() < 1e-12,
        "{:?}",
        e.attitude
    );
    assert!(
        (e.misalignment[2] - 60.0 * arcsec).abs() < 1e-12,
        "{:?}",
        e.misalignment
    );
    assert!((e.position[1] - 10.0).abs() < 1e-6 && e.position[0].abs() < 1e-9);
    assert!((e.velocity[0] - 0.1).abs() < 1e-12);
}
