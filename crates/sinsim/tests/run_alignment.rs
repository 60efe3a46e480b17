//! `[alignment]` in a scenario: the run aligns on the first seconds of its own erroneous IMU data and
//! navigates from the result. Its error against the truth is what the alignment's σ says, over many
//! runs (χ² band); an ideal IMU aligns exactly; the stream navigates only after the window; in motion
//! the GNSS track gives the start.

use rayon::prelude::*;
use sinsim::align::{AlignMethod, StaticLimits};
use sinsim::analysis::montecarlo::run_seed;
use sinsim::gnss::{GnssPreset, GnssSettings};
use sinsim::imu::units::{DEG_PER_HOUR, DEG_PER_SQRT_HOUR, MICRO_G, MPS_PER_SQRT_HOUR};
use sinsim::imu::{ImuErrorModel, TriadErrors};
use sinsim::motion::SpeedChangeEnd;
use sinsim::scenario::{AlignmentSettings, PAPER_TIMES_S};
use sinsim::{InitialState, Scenario, SegmentMotion, Simulation};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// A navigation-grade IMU whose biases are drawn afresh each run (turn-on), so that an ensemble of runs
/// samples the bias distribution the alignment's σ describes, plus white noise.
fn drawn_biases() -> ImuErrorModel {
    ImuErrorModel {
        gyro: TriadErrors {
            turn_on_sigma: [0.003 * DEG_PER_HOUR; 3],
            white: [0.002 * DEG_PER_SQRT_HOUR; 3],
            ..TriadErrors::default()
        },
        accel: TriadErrors {
            turn_on_sigma: [25.0 * MICRO_G; 3],
            white: [0.003 * MPS_PER_SQRT_HOUR; 3],
            ..TriadErrors::default()
        },
        ..ImuErrorModel::default()
    }
}

/// A swaying base (a moored ship's few tenths of a degree) for `window` seconds, then a short drive.
fn swaying_then_drive(imu: ImuErrorModel, method: AlignMethod, window: f64) -> Scenario {
    let start = InitialState::at(34.0, 108.9, 400.0).with_attitude(1.0, -0.5, -30.0);
    Scenario::build(
        "align-run",
        start,
        [
            SegmentMotion::Sway {
                duration_s: window,
                amplitude_deg: [0.2, 0.3, 0.1],
                period_s: [5.0, 7.0, 11.0],
                heave_m: 0.0,
                heave_period_s: 0.0,
            }
            .into(),
            SegmentMotion::Accelerate {
                accel_mps2: 1.0,
                end: SpeedChangeEnd::ToSpeed(10.0),
            }
            .into(),
        ],
    )
    .rate_hz(100.0)
    .errors(imu)
    .alignment(AlignmentSettings {
        method,
        duration_s: window,
        base_motion_m: 0.05,
    })
    .finish()
    .unwrap()
}

/// Over 60 runs (seeds as the Monte Carlo draws them) the Kalman alignment's pitch, roll and yaw errors
/// at the start of navigation, each divided by the σ the alignment reports, have a mean square inside
/// the two-sided 99.9 % band of χ²(60)/60: the σ is neither optimistic nor pessimistic. The mean σ is
/// the static limit's (σ_∇/g level; σ_ε/(ω_ie cos L) ⊕ ARW/(ω_ie cos L √T) heading) within 30 %.
#[test]
fn the_run_alignment_error_matches_its_sigma_over_runs() {
    let runs = 60;
    let s = swaying_then_drive(drawn_biases(), AlignMethod::Kalman, 200.0);
    let draws: Vec<([f64; 3], [f64; 3])> = (0..runs)
        .into_par_iter()
        .map(|i| {
            let run = Simulation::new(&s).seed(run_seed(7, i)).run().unwrap();
            let a = run.alignment().expect("the scenario aligns");
            (a.error.attitude, a.alignment.result.sigma)
        })
        .collect();
    let chi = ChiSquared::new(runs as f64).unwrap();
    let band = [
        chi.inverse_cdf(0.0005) / runs as f64,
        chi.inverse_cdf(0.9995) / runs as f64,
    ];
    let limit = StaticLimits::new(&s.imu.errors, 34f64.to_radians(), 400.0, 200.0).sigma();
    for (axis, name) in ["pitch", "roll", "yaw"].iter().enumerate() {
        let nees: f64 = draws
            .iter()
            .map(|(e, sg)| (e[axis] / sg[axis]).powi(2))
            .sum::<f64>()
            / runs as f64;
        let mean_sigma = draws.iter().map(|(_, sg)| sg[axis]).sum::<f64>() / runs as f64;
        eprintln!(
            "{name}: mean (e/σ)² {nees:.3} (band {:.3}–{:.3}), mean σ {:.5}°, limit {:.5}°",
            band[0],
            band[1],
            mean_sigma.to_degrees(),
            limit[axis].to_degrees()
        );
        assert!(
            nees > band[0] && nees < band[1],
            "{name}: mean (e/σ)² {nees} outside {band:?}"
        );
        let ratio = mean_sigma / limit[axis];
        assert!(
            (0.7..1.3).contains(&ratio),
            "{name}: σ {mean_sigma} vs the limit {}",
            limit[axis]
        );
    }
}

/// An ideal IMU at rest: gravity and the Earth rate are sensed exactly, so every static method finds
/// the attitude to rounding (below a milli-arcsecond), and navigation then starts from the truth.
#[test]
fn an_ideal_imu_aligns_exactly() {
    for method in [
        AlignMethod::Analytic,
        AlignMethod::Inertial,
        AlignMethod::Kalman,
    ] {
        let start = InitialState::at(-23.0, 10.0, 50.0).with_attitude(2.0, -1.0, 123.0);
        let s = Scenario::build(
            "ideal-align",
            start,
            [
                SegmentMotion::Static { duration_s: 60.0 }.into(),
                SegmentMotion::Uniform { duration_s: 5.0 }.into(),
            ],
        )
        .rate_hz(100.0)
        .alignment(AlignmentSettings {
            method,
            duration_s: 60.0,
            base_motion_m: 0.05,
        })
        .finish()
        .unwrap();
        let run = Simulation::new(&s).run().unwrap();
        let e = run.alignment().unwrap().error.misalignment;
        let arcsec = e.map(|x| x.to_degrees() * 3600.0);
        assert!(
            arcsec.iter().all(|x| x.abs() < 1e-3),
            "{method:?}: {arcsec:?} arcsec"
        );
    }
}

/// The stream of a run that aligns: every sample is there from t = 0 (the truth and IMU files cover the
/// window), but the first navigation update comes one update interval after the window, from the
/// aligned attitude; the update count leaves the window out, and the default error-table times are the
/// paper's counted from the start of navigation.
#[test]
fn navigation_starts_where_the_alignment_ends() {
    let s = swaying_then_drive(drawn_biases(), AlignMethod::Auto, 100.0);
    assert_eq!(
        s.output.times_s,
        PAPER_TIMES_S.map(|t| t + 100.0).to_vec(),
        "default times after the window"
    );
    let mut run = Simulation::new(&s).seed(3).run().unwrap();
    let a = run.alignment().unwrap().clone();
    assert_eq!(a.alignment.method, AlignMethod::Kalman, "auto at ≥ 60 s");
    assert_eq!(a.samples, 10_000);
    assert_eq!(run.initial_nav().t, 100.0);
    assert_eq!(run.nav_start_truth().t, 100.0);
    assert_eq!(run.initial_error(), a.error);
    let expected_updates = (run.sample_count() - 10_000) / 2;
    assert_eq!(run.update_count(), expected_updates);
    let (mut first_sample, mut first_update, mut updates) = (None, None, 0);
    for step in run.by_ref() {
        let step = step.unwrap();
        first_sample.get_or_insert(step.sample.truth.t);
        if let Some(u) = step.update {
            first_update.get_or_insert(u);
            updates += 1;
        }
    }
    assert_eq!(first_sample, Some(0.01));
    assert_eq!(updates, expected_updates);
    let u = first_update.unwrap();
    assert!((u.nav.t - 100.02).abs() < 1e-9, "{}", u.nav.t);
    // One update from the aligned attitude: its error is still the alignment's (the navigator follows
    // the sway's rotation over the update; the error changes by far less than a microradian).
    let e = u.error().misalignment;
    for (i, (now, start)) in e.iter().zip(a.error.misalignment).enumerate() {
        assert!((now - start).abs() < 1e-6, "axis {i}: {now} vs {start}");
    }
}

/// In motion with GNSS: a car passes its start at 10 m/s with an unknown heading; the run aligns on
/// the first 60 s of its IMU data and RTK fixes (heading from the track, then the filter through a
/// turn), and starts navigating with a heading error within 3σ and below 0.5°.
#[test]
fn a_moving_car_aligns_on_its_gnss_track() {
    let start = InitialState::at(30.5, 114.3, 25.0)
        .with_speed(10.0)
        .with_attitude(0.0, 0.0, 75.0);
    let turn = SegmentMotion::Turn {
        direction: sinsim::TurnDirection::Left,
        angle_deg: 90.0,
        duration_s: 10.0,
        roll_s: 1.0,
    };
    let mut gnss = GnssSettings::preset(GnssPreset::Rtk, 5.0);
    gnss.velocity_sigma_mps = Some([0.03, 0.03, 0.05]);
    let s = Scenario::build(
        "align-gnss",
        start,
        [
            SegmentMotion::Uniform { duration_s: 10.0 }.into(),
            SegmentMotion::Accelerate {
                accel_mps2: 1.0,
                end: SpeedChangeEnd::ToSpeed(15.0),
            }
            .into(),
            turn.into(),
            SegmentMotion::Uniform { duration_s: 60.0 }.into(),
        ],
    )
    .rate_hz(100.0)
    .preset(sinsim::imu::Preset::Tactical)
    .gnss(gnss)
    .alignment(AlignmentSettings {
        method: AlignMethod::Gnss,
        duration_s: 60.0,
        base_motion_m: 0.05,
    })
    .finish()
    .unwrap();
    let run = Simulation::new(&s).seed(4).run().unwrap();
    let a = run.alignment().unwrap();
    assert_eq!(a.truth.t, 60.0);
    let (err, sigma) = (a.error.attitude[2], a.alignment.result.sigma[2]);
    eprintln!(
        "yaw error {:.4}°, σ {:.4}°",
        err.to_degrees(),
        sigma.to_degrees()
    );
    assert!(err.abs() < 3.0 * sigma, "{err} vs σ {sigma}");
    assert!(err.abs() < 0.5f64.to_radians(), "{}", err.to_degrees());
}
