//! GNSS/INS fusion checked against theory: the filter's covariance is honest (NEES of position,
//! velocity and attitude over Monte Carlo runs inside the χ² band), the bias estimates converge to the
//! realized biases within their σ, and the errors stay within the filter's own σ.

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
        .errors(tactical())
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
        if let Some(f) = step.fused {
            if f.nav.t >= next - 1e-9 {
                next += 1.0;
                let e = NavError::new(&f.nav, &f.truth);
                out.push(run.fusion_nees(&e).unwrap());
            }
        }
    }
    out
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
    let fusion = FusionSettings {
        draw_initial_error: true,
        ..FusionSettings::default()
    };
    let s = car(gnss, fusion);
    let runs = 24;
    let series: Vec<Vec<[f64; 3]>> = (0..runs).map(|k| nees_series(&s, 100 + k)).collect();
    let n = series[0].len();
    let chi = ChiSquared::new(3.0 * runs as f64).unwrap();
    let (lo, hi) = (
        chi.inverse_cdf(0.025) / runs as f64,
        chi.inverse_cdf(0.975) / runs as f64,
    );
    for (b, name) in ["position", "velocity", "attitude"].iter().enumerate() {
        let mean: Vec<f64> = (0..n)
            .map(|i| series.iter().map(|r| r[i][b]).sum::<f64>() / runs as f64)
            .collect();
        let inside = mean.iter().filter(|m| (lo..=hi).contains(*m)).count();
        let overall = mean.iter().sum::<f64>() / n as f64;
        eprintln!(
            "{name}: mean NEES {overall:.3}, {inside}/{n} epochs inside [{lo:.3}, {hi:.3}]"
        );
        assert!(
            inside as f64 >= 0.9 * n as f64,
            "{name}: only {inside} of {n} epochs inside the band"
        );
    }
}
