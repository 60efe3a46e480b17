//! GNSS/INS fusion checked against theory: the filter's covariance is honest (NEES of position,
//! velocity and attitude over Monte Carlo runs inside the χ² band), the bias estimates converge to the
//! realized biases within their σ, and the errors stay within the filter's own σ.

use sinsim::analysis::montecarlo::Consistency;
use sinsim::fusion::FusionSettings;
use sinsim::gnss::{GnssPreset, GnssSettings};
use sinsim::imu::units::{DEG_PER_HOUR, DEG_PER_SQRT_HOUR, MICRO_G, MPS_PER_SQRT_HOUR};
use sinsim::imu::{ImuErrorModel, TriadErrors};
use sinsim::{InitialState, NavError, Scenario, SegmentMotion, Simulation, TurnDirection};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// A tactical-grade IMU whose errors the 15-state filter models exactly: turn-on biases, Gauss–Markov
/// bias instability and white noise (no scale factors, misalignment or g-sensitivity).
fn tactical() -> ImuErrorModel {
    let gyro = TriadErrors {
        turn_on_sigma: [4.0 * DEG_PER_HOUR; 3],
        gm_sigma: [0.5 * DEG_PER_HOUR; 3],
        gm_tau: [3600.0; 3],
        white: [0.15 * DEG_PER_SQRT_HOUR; 3],
        ..TriadErrors::default()
    };
    let accel = TriadErrors {
        turn_on_sigma: [750.0 * MICRO_G; 3],
        gm_sigma: [50.0 * MICRO_G; 3],
        gm_tau: [3600.0; 3],
        white: [0.07 * MPS_PER_SQRT_HOUR; 3],
        ..TriadErrors::default()
    };
    ImuErrorModel {
        gyro,
        accel,
        ..ImuErrorModel::default()
    }
}

/// A car: 20 m/s north, turns, speed changes, 240 s.
fn car(gnss: GnssSettings, fusion: FusionSettings) -> Scenario {
    car_with(tactical(), gnss, fusion)
}

/// The car with the IMU `imu`.
fn car_with(imu: ImuErrorModel, gnss: GnssSettings, fusion: FusionSettings) -> Scenario {
    let start = InitialState::at(34.0, 108.0, 400.0).with_speed(20.0);
    let segs = [
        SegmentMotion::Uniform { duration_s: 40.0 }.into(),
        SegmentMotion::Turn {
            direction: TurnDirection::Left,
            angle_deg: 90.0,
            duration_s: 15.0,
            roll_s: 1.0,
        }
        .into(),
        SegmentMotion::Uniform { duration_s: 40.0 }.into(),
        SegmentMotion::Turn {
            direction: TurnDirection::Right,
            angle_deg: 180.0,
            duration_s: 20.0,
            roll_s: 1.0,
        }
        .into(),
        SegmentMotion::Uniform { duration_s: 60.0 }.into(),
        SegmentMotion::Turn {
            direction: TurnDirection::Left,
            angle_deg: 90.0,
            duration_s: 15.0,
            roll_s: 1.0,
        }
        .into(),
        SegmentMotion::Uniform { duration_s: 44.0 }.into(),
    ];
    Scenario::build("car", start, segs)
        .rate_hz(100.0)
        .errors(imu)
        .smoothing_s(0.5)
        .gnss(gnss)
        .fusion(fusion)
        .finish()
        .unwrap()
}

/// Per-second NEES (position, velocity, attitude) of one run, from its fused updates.
fn nees_series(s: &Scenario, seed: u64) -> Vec<[f64; 3]> {
    let mut run = Simulation::new(s).seed(seed).run().unwrap();
    let mut out = Vec::new();
    let mut next = 1.0;
    while let Some(step) = run.next() {
        let step = step.unwrap();
        if let Some(f) = step.fused() {
            if f.nav.t >= next - 1e-9 {
                next += 1.0;
                let e = NavError::new(&f.nav, &f.truth);
                out.push(run.fusion_nees(&e).unwrap());
            }
        }
    }
    out
}

/// Asserts that the NEES of each block, averaged over the runs of `series` (one per run, the same
/// epochs), is inside the two-sided 95 % χ²(3N)/N band at ≥ 90 % of the epochs (Bar-Shalom, Li,
/// Kirubarajan, *Estimation with Applications to Tracking and Navigation*, §5.4.2).
fn assert_in_band(label: &str, series: &[Vec<[f64; 3]>]) {
    let runs = series.len() as u64;
    let n = series[0].len();
    let (lo, hi) = Consistency::band(runs, 3, 0.95);
    for (b, name) in ["position", "velocity", "attitude"].iter().enumerate() {
        let mean: Vec<f64> = (0..n)
            .map(|i| series.iter().map(|r| r[i][b]).sum::<f64>() / runs as f64)
            .collect();
        let inside = mean.iter().filter(|m| (lo..=hi).contains(*m)).count();
        eprintln!(
            "{label} {name}: mean NEES {:.3}, {inside}/{n} epochs inside [{lo:.3}, {hi:.3}]",
            mean.iter().sum::<f64>() / n as f64
        );
        assert!(
            inside as f64 >= 0.9 * n as f64,
            "{label} {name}: only {inside} of {n} epochs inside the band"
        );
    }
}

/// The epochs at which block `b`'s NEES averaged over the runs of `series` is above the two-sided 95 %
/// χ²(3N)/N band, and the number of epochs: how far a filter that leaves out an error is optimistic.
fn epochs_above_band(series: &[Vec<[f64; 3]>], b: usize) -> (usize, usize) {
    let runs = series.len() as u64;
    let (_, hi) = Consistency::band(runs, 3, 0.95);
    let n = series[0].len();
    let above = (0..n)
        .filter(|&i| series.iter().map(|r| r[i][b]).sum::<f64>() / runs as f64 > hi)
        .count();
    (above, n)
}

/// The NEES averaged over N runs is χ²(3N)/N distributed when the covariance is honest: at least 90 % of
/// the epochs must fall inside its two-sided 95 % band (Bar-Shalom, Li, Kirubarajan, *Estimation with
/// Applications to Tracking and Navigation*, §5.4.2).
#[test]
fn nees_is_inside_the_chi_square_band() {
    let mut gnss = GnssSettings::preset(GnssPreset::Rtk, 1.0);
    gnss.position_sigma_m = [0.05, 0.05, 0.1];
    gnss.lever_arm_m = [0.3, 1.2, 1.5];
    gnss.outages = vec![[100.0, 130.0]];
    // Fixes arrive 0.25 s late: the filter compares them with its solution at their measurement time.
    gnss.latency_s = 0.25;
    let fusion = FusionSettings {
        draw_initial_error: true,
        ..FusionSettings::default()
    };
    let s = car(gnss, fusion);
    let runs = 24;
    let series: Vec<Vec<[f64; 3]>> = (0..runs).map(|k| nees_series(&s, 100 + k)).collect();
    assert_in_band("filter", &series);
}

/// Filter and smoother over one run, sampled once per second: (t, filter horizontal error, filter σ_h,
/// smoother horizontal error, smoother σ_h, smoother NEES).
fn filter_and_smoother(s: &Scenario, seed: u64) -> Vec<(f64, f64, f64, f64, f64, [f64; 3])> {
    let mut run = Simulation::new(s).seed(seed).run().unwrap();
    let mut filtered = Vec::new();
    let mut next = 1.0;
    while let Some(step) = run.next() {
        let step = step.unwrap();
        if let Some(f) = step.fused() {
            if f.nav.t >= next - 1e-9 {
                next += 1.0;
                let e = NavError::new(&f.nav, &f.truth);
                let sg = run.fusion_sigma().unwrap();
                filtered.push((f.nav.t, e.horizontal, sg.horizontal()));
                run.fusion_mark_output(f.truth);
            }
        }
    }
    let smoothed = run.fusion_smooth();
    assert_eq!(smoothed.len(), filtered.len());
    filtered
        .iter()
        .zip(&smoothed)
        .map(|(f, r)| {
            assert!((r.nav.t - f.0).abs() < 1e-9);
            let e = NavError::new(&r.nav, &r.truth);
            let sg = sinsim::fusion::sigma_of(&r.p, &r.nav);
            let nees = sinsim::fusion::nees_of(&r.p, &e);
            (f.0, f.1, f.2, e.horizontal, sg.horizontal(), nees)
        })
        .collect()
}

fn outage_car(smoother: bool) -> Scenario {
    let mut gnss = GnssSettings::preset(GnssPreset::Rtk, 1.0);
    gnss.position_sigma_m = [0.05, 0.05, 0.1];
    gnss.lever_arm_m = [0.3, 1.2, 1.5];
    gnss.outages = vec![[100.0, 160.0]];
    car(
        gnss,
        FusionSettings {
            draw_initial_error: true,
            smoother,
            ..FusionSettings::default()
        },
    )
}

/// The smoother's σ is below the filter's everywhere and by a large factor mid-outage (it has the fixes
/// on both sides), and its errors follow: the largest smoothed horizontal error in the outage is a
/// fraction of the filter's drift.
#[test]
fn smoother_beats_the_filter_most_in_outages() {
    let s = outage_car(true);
    let rows = filter_and_smoother(&s, 7);
    for r in &rows {
        assert!(
            r.4 <= r.2 * (1.0 + 1e-9),
            "t = {}: smoother σ {} > filter σ {}",
            r.0,
            r.4,
            r.2
        );
    }
    let mid = rows.iter().find(|r| (r.0 - 130.0).abs() < 0.5).unwrap();
    eprintln!(
        "mid-outage σ_h filter {:.3} m, smoother {:.3} m",
        mid.2, mid.4
    );
    assert!(
        mid.2 > 5.0 * mid.4,
        "σ filter {} vs smoother {}",
        mid.2,
        mid.4
    );
    let in_outage = |r: &&(f64, f64, f64, f64, f64, [f64; 3])| r.0 > 100.0 && r.0 < 160.0;
    let max_f = rows
        .iter()
        .filter(in_outage)
        .map(|r| r.1)
        .fold(0.0, f64::max);
    let max_s = rows
        .iter()
        .filter(in_outage)
        .map(|r| r.3)
        .fold(0.0, f64::max);
    eprintln!("outage max horizontal: filter {max_f:.3} m, smoother {max_s:.3} m");
    assert!(max_s < 0.5 * max_f, "smoother {max_s} vs filter {max_f}");
}

/// The smoothed covariance is honest too: its NEES averaged over the runs inside the χ²(3N)/N band at
/// ≥ 90 % of the epochs.
#[test]
fn smoother_nees_is_inside_the_chi_square_band() {
    let s = outage_car(true);
    let runs = 16;
    let all: Vec<Vec<[f64; 3]>> = (0..runs)
        .map(|k| {
            filter_and_smoother(&s, 500 + k)
                .into_iter()
                .map(|r| r.5)
                .collect()
        })
        .collect();
    assert_in_band("smoothed", &all);
}

/// The bias estimates converge to the realized biases within their σ: over the runs, the squared
/// normalized bias errors ((b̂ − b)/σ)² of each of the six axes average to 1, inside the χ²(N)/N band
/// (99 %, six axes tested).
#[test]
fn bias_estimates_converge_within_their_sigma() {
    let s = outage_car(false);
    let runs = 24;
    let mut sums = [0.0; 6];
    for k in 0..runs {
        let mut run = Simulation::new(&s).seed(900 + k).run().unwrap();
        for step in run.by_ref() {
            step.unwrap();
        }
        let (eg, ea) = run.fusion_biases().unwrap();
        let (tg, ta) = run.true_biases();
        let p = run.fusion_covariance().unwrap();
        for i in 0..3 {
            let g = (eg[i] - tg[i]) / p[(9 + i, 9 + i)].sqrt();
            let a = (ea[i] - ta[i]) / p[(12 + i, 12 + i)].sqrt();
            sums[i] += g * g;
            sums[3 + i] += a * a;
        }
    }
    let chi = ChiSquared::new(runs as f64).unwrap();
    let (lo, hi) = (
        chi.inverse_cdf(0.005) / runs as f64,
        chi.inverse_cdf(0.995) / runs as f64,
    );
    for (i, s) in sums.iter().enumerate() {
        let m = s / runs as f64;
        eprintln!("bias axis {i}: mean normalized squared error {m:.3} in [{lo:.3}, {hi:.3}]");
        assert!((lo..=hi).contains(&m), "axis {i}: {m}");
    }
}

/// Propagating the covariance once per navigation update (every 20 ms) or in the default 0.1 s steps
/// gives the same solution to well below its σ and the same σ to 1 %: the step is a matter of speed.
#[test]
fn covariance_step_does_not_change_the_result() {
    let solve = |step: f64| {
        let mut s = outage_car(false);
        s.fusion.as_mut().unwrap().covariance_step_s = step;
        let mut run = Simulation::new(&s).seed(3).run().unwrap();
        let mut rows = Vec::new();
        let mut updates = 0u64;
        while let Some(step) = run.next() {
            let step = step.unwrap();
            if let Some(f) = step.fused() {
                updates += 1;
                // Every 5 s (250 updates of 20 ms).
                if updates.is_multiple_of(250) {
                    let e = NavError::new(&f.nav, &f.truth);
                    rows.push((e, run.fusion_sigma().unwrap()));
                }
            }
        }
        rows
    };
    let (fine, coarse) = (solve(0.01), solve(0.1));
    assert_eq!(fine.len(), coarse.len());
    for ((ef, sf), (ec, sc)) in fine.iter().zip(&coarse) {
        for a in 0..3 {
            assert!(
                (ef.position[a] - ec.position[a]).abs() < 0.1 * sf.position[a],
                "t = {}: {} vs {} (σ {})",
                ef.t,
                ef.position[a],
                ec.position[a],
                sf.position[a]
            );
            assert!(
                (sf.position[a] / sc.position[a] - 1.0).abs() < 0.01,
                "t = {}",
                ef.t
            );
            assert!(
                (sf.attitude[a] / sc.attitude[a] - 1.0).abs() < 0.01,
                "t = {}",
                ef.t
            );
        }
    }
}

/// A car that stops for a minute inside a 160 s GNSS outage.
fn stopping_car(aids: bool) -> Scenario {
    stopping_car_with(aids, 1.0, vec![[100.0, 260.0]])
}

/// The stopping car with GNSS at `rate_hz` and `outages`.
fn stopping_car_with(aids: bool, rate_hz: f64, outages: Vec<[f64; 2]>) -> Scenario {
    let start = InitialState::at(34.0, 108.0, 400.0).with_speed(20.0);
    use sinsim::motion::SpeedChangeEnd;
    let segs = [
        SegmentMotion::Uniform { duration_s: 60.0 }.into(),
        SegmentMotion::Decelerate {
            accel_mps2: 1.0,
            end: SpeedChangeEnd::ToSpeed(0.0),
        }
        .into(),
        SegmentMotion::Static { duration_s: 60.0 }.into(),
        SegmentMotion::Accelerate {
            accel_mps2: 1.0,
            end: SpeedChangeEnd::ToSpeed(20.0),
        }
        .into(),
        SegmentMotion::Uniform { duration_s: 40.0 }.into(),
        SegmentMotion::Turn {
            direction: TurnDirection::Left,
            angle_deg: 90.0,
            duration_s: 10.0,
            roll_s: 0.0,
        }
        .into(),
        SegmentMotion::Uniform { duration_s: 40.0 }.into(),
    ];
    let mut gnss = GnssSettings::preset(GnssPreset::Rtk, rate_hz);
    gnss.outages = outages;
    let fusion = FusionSettings {
        zupt: aids,
        nhc: aids,
        odometer_sigma_mps: aids.then_some(0.05),
        ..FusionSettings::default()
    };
    Scenario::build("stopping-car", start, segs)
        .rate_hz(100.0)
        .errors(tactical())
        .smoothing_s(0.5)
        .gnss(gnss)
        .fusion(fusion)
        .finish()
        .unwrap()
}

/// The largest horizontal error in the outage and the largest NEES-normalized one (error over σ).
fn outage_drift(s: &Scenario, seed: u64) -> (f64, f64) {
    let mut run = Simulation::new(s).seed(seed).run().unwrap();
    let (mut max, mut worst) = (0.0f64, 0.0f64);
    let mut k = 0u64;
    while let Some(step) = run.next() {
        let step = step.unwrap();
        if let Some(f) = step.fused() {
            k += 1;
            if f.nav.t > 100.0 && f.nav.t < 260.0 && k.is_multiple_of(50) {
                let e = NavError::new(&f.nav, &f.truth);
                let sg = run.fusion_sigma().unwrap();
                max = max.max(e.horizontal);
                worst = worst.max(e.horizontal / sg.horizontal());
            }
        }
    }
    (max, worst)
}

/// Land-vehicle aids in a long outage: zero-velocity updates while stopped, the non-holonomic
/// constraint and an odometer hold the drift to a fraction of the free filter's, and the errors stay
/// within the filter's own σ (3σ of the horizontal error, at every sampled epoch of the outage).
#[test]
fn land_vehicle_aids_bound_the_outage_drift() {
    let (mut free, mut aided, mut worst) = (0.0f64, 0.0f64, 0.0f64);
    for seed in 0..6 {
        let f = outage_drift(&stopping_car(false), seed);
        let a = outage_drift(&stopping_car(true), seed);
        free = free.max(f.0);
        aided = aided.max(a.0);
        worst = worst.max(a.1);
    }
    eprintln!("largest drift in the 160 s outage: free {free:.2} m, aided {aided:.2} m; aided error/σ ≤ {worst:.2}");
    assert!(aided < 0.25 * free, "aided {aided} vs free {free}");
    assert!(worst < 4.0, "aided errors up to {worst} σ");
}

/// With fixes at 10 Hz (which restart every covariance step) the aids still apply at their own 10 Hz
/// clock: at rest, zero-velocity updates of 1 mm/s take the velocity σ well below what 10 Hz of RTK
/// positions give.
#[test]
fn aids_apply_between_fast_fixes() {
    let sigma_at_rest = |aids: bool| {
        let mut s = stopping_car_with(aids, 10.0, Vec::new());
        s.fusion.as_mut().unwrap().zupt_sigma_mps = 0.001;
        let mut run = Simulation::new(&s).seed(1).run().unwrap();
        let mut sigma = f64::NAN;
        while let Some(step) = run.next() {
            let step = step.unwrap();
            if step.fused().is_some_and(|f| (f.nav.t - 140.0).abs() < 1e-9) {
                sigma = run.fusion_sigma().unwrap().velocity[0];
            }
        }
        sigma
    };
    let (with, without) = (sigma_at_rest(true), sigma_at_rest(false));
    eprintln!("σ_vE at rest: {with:.2e} with aids, {without:.2e} without");
    assert!(with < 0.5 * without, "{with} vs {without}");
}

/// The tactical IMU with turn-on scale-factor errors of 1000 ppm on every axis (a new draw per run):
/// what the 21-state filter models and the 15-state one does not.
fn tactical_with_scale_errors() -> ImuErrorModel {
    let mut m = tactical();
    m.gyro.turn_on_scale_sigma = [1000e-6; 3];
    m.accel.turn_on_scale_sigma = [1000e-6; 3];
    m
}

/// RTK fixes with velocity, a lever arm, a 30 s outage: the car of the NEES test.
fn scale_gnss() -> GnssSettings {
    let mut gnss = GnssSettings::preset(GnssPreset::Rtk, 1.0);
    gnss.position_sigma_m = [0.05, 0.05, 0.1];
    gnss.velocity_sigma_mps = Some([0.02, 0.02, 0.04]);
    gnss.lever_arm_m = [0.3, 1.2, 1.5];
    gnss.outages = vec![[100.0, 130.0]];
    gnss
}

/// With scale-factor errors in the IMU, the 21-state filter's NEES stays inside the χ² band (its
/// covariance is honest) and the 15-state filter's leaves it (the check has power: 1000 ppm of the z
/// gyro is 5′ of heading after a 90° turn, several times the filter's heading σ).
#[test]
fn scale_factor_states_keep_the_nees_inside_the_band() {
    let fusion = |states| FusionSettings {
        states,
        draw_initial_error: true,
        ..FusionSettings::default()
    };
    let runs = 24;
    let s21 = car_with(tactical_with_scale_errors(), scale_gnss(), fusion(21));
    let series: Vec<Vec<[f64; 3]>> = (0..runs).map(|k| nees_series(&s21, 300 + k)).collect();
    assert_in_band("21 states", &series);
    let s15 = car_with(tactical_with_scale_errors(), scale_gnss(), fusion(15));
    let series: Vec<Vec<[f64; 3]>> = (0..runs).map(|k| nees_series(&s15, 300 + k)).collect();
    let (above, n) = epochs_above_band(&series, 2);
    eprintln!("15 states: attitude NEES above the band at {above}/{n} epochs");
    assert!(
        above as f64 > 0.5 * n as f64,
        "15 states: the attitude NEES is above the band at only {above} of {n} epochs"
    );
}

/// The scale-factor estimates converge to the realized scale errors within their σ: over the runs, the
/// squared normalized errors ((ŝ − s)/σ)² of each of the six axes average inside the χ²(N)/N band
/// (99 %). What the motion excites is learnt, and only that: the z gyro (360° of turns) and the z
/// accelerometer (the banked turns lift f_z above g, which separates its scale from its bias) end
/// below 55 % of the initial 1000 ppm; the forward accelerometer, which this constant-speed car never
/// excites, keeps more than 99 % of it.
#[test]
fn scale_factor_estimates_converge_within_their_sigma() {
    let fusion = FusionSettings {
        states: 21,
        ..FusionSettings::default()
    };
    let s = car_with(tactical_with_scale_errors(), scale_gnss(), fusion);
    let runs = 24;
    let mut sums = [0.0; 6];
    let mut sigma = [0.0; 6];
    for k in 0..runs {
        let mut run = Simulation::new(&s).seed(500 + k).run().unwrap();
        for step in run.by_ref() {
            step.unwrap();
        }
        let (eg, ea) = run.fusion_estimates().unwrap().scale_factors.unwrap();
        let (tg, ta) = run.true_scale_factors();
        let p = run.fusion_covariance().unwrap();
        assert_eq!(p.nrows(), 21);
        for i in 0..3 {
            sigma[i] = p[(15 + i, 15 + i)].sqrt();
            sigma[3 + i] = p[(18 + i, 18 + i)].sqrt();
            let g = (eg[i] - tg[i]) / sigma[i];
            let a = (ea[i] - ta[i]) / sigma[3 + i];
            sums[i] += g * g;
            sums[3 + i] += a * a;
        }
    }
    let chi = ChiSquared::new(runs as f64).unwrap();
    let (lo, hi) = (
        chi.inverse_cdf(0.005) / runs as f64,
        chi.inverse_cdf(0.995) / runs as f64,
    );
    let names = [
        "gyro x", "gyro y", "gyro z", "accel x", "accel y", "accel z",
    ];
    for (i, s) in sums.iter().enumerate() {
        let m = s / runs as f64;
        eprintln!(
            "{}: σ {:.0} ppm, mean normalized squared error {m:.3} in [{lo:.3}, {hi:.3}]",
            names[i],
            sigma[i] * 1e6
        );
        assert!((lo..=hi).contains(&m), "{}: {m}", names[i]);
    }
    assert!(sigma[2] < 550e-6 && sigma[5] < 550e-6, "{sigma:?}");
    assert!(sigma[4] > 990e-6, "{sigma:?}");
}

/// A single-point receiver's error is mostly correlated (1.5 m horizontal, 3 m vertical, τ = 300 s, over
/// 0.5/1 m white): with the receiver-error states the NEES stays inside the χ² band; treating the fixes
/// as white (`gnss_markov_states = false`) the filter trusts their average as if the errors averaged out,
/// and the position NEES leaves the band at most epochs.
#[test]
fn correlated_receiver_error_states_keep_the_nees_inside_the_band() {
    let fusion = |gnss_markov_states| FusionSettings {
        draw_initial_error: true,
        gnss_markov_states,
        ..FusionSettings::default()
    };
    let runs = 24;
    let spp = || GnssSettings::preset(GnssPreset::Spp, 1.0);
    let with = car(spp(), fusion(true));
    let series: Vec<Vec<[f64; 3]>> = (0..runs).map(|k| nees_series(&with, 700 + k)).collect();
    assert_in_band("SPP, receiver-error states", &series);
    let without = car(spp(), fusion(false));
    let series: Vec<Vec<[f64; 3]>> = (0..runs).map(|k| nees_series(&without, 700 + k)).collect();
    let (above, n) = epochs_above_band(&series, 0);
    eprintln!("SPP as white noise: position NEES above the band at {above}/{n} epochs");
    assert!(
        above as f64 > 0.8 * n as f64,
        "white SPP: the position NEES is above the band at only {above} of {n} epochs"
    );
}
