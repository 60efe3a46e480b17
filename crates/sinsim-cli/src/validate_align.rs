//! Section 7 of the validation report: initial alignment. The static limit at several latitudes,
//! headings and grades; a swaying base, where the analytic method fails and the sway-robust ones do
//! not; PSINS's real laser-gyro log, whole and window by window.

use crate::validate_fusion::Figure;
use crate::Failure;
use sinsim::align::{align, bias_limit, misalignment, AlignMethod, AlignSettings, StaticLimits};
use sinsim::imu::units::{DEG_PER_HOUR, DEG_PER_SQRT_HOUR, MICRO_G, MPS_PER_SQRT_HOUR};
use sinsim::imu::{ImuErrorModel, TriadErrors};
use sinsim::io::imu_file;
use sinsim::names::Named;
use sinsim::records::{Geodetic, ImuIncrement, TruthState};
use sinsim::report::{align_panels, AlignInputs};
use sinsim::{InitialState, Scenario, SegmentMotion, Simulation};
use std::fmt::Write as _;

/// The navigation-grade IMU of the checks: constant biases (the limit's premise) and white noise.
fn imu() -> ImuErrorModel {
    ImuErrorModel {
        gyro: TriadErrors {
            bias: [
                0.01 * DEG_PER_HOUR,
                -0.008 * DEG_PER_HOUR,
                0.006 * DEG_PER_HOUR,
            ],
            white: [0.0005 * DEG_PER_SQRT_HOUR; 3],
            ..TriadErrors::default()
        },
        accel: TriadErrors {
            bias: [40.0 * MICRO_G, -30.0 * MICRO_G, 25.0 * MICRO_G],
            white: [0.003 * MPS_PER_SQRT_HOUR; 3],
            ..TriadErrors::default()
        },
        ..ImuErrorModel::default()
    }
}

/// The measured increments of one segment from `start`, and the truth at the end.
fn data(
    start: InitialState,
    motion: SegmentMotion,
    imu: &ImuErrorModel,
) -> Result<(Vec<ImuIncrement>, TruthState), Failure> {
    let s = Scenario::build("align", start, [motion.into()])
        .rate_hz(100.0)
        .errors(imu.clone())
        .finish()?;
    let mut out = Vec::new();
    let mut last = None;
    for step in Simulation::new(&s).seed(3).run()? {
        let step = step?;
        out.push(step.measured);
        last = Some(step.sample.truth);
    }
    Ok((out, last.expect("samples")))
}

fn arcsec(x: f64) -> String {
    format!("{:.1}", x.to_degrees() * 3600.0)
}

/// Writes section 7 into `md` and its figure into `figs`.
pub fn section(
    md: &mut String,
    figs: &mut Vec<Figure>,
    sets: &crate::validate::DataSets,
) -> Result<(), Failure> {
    say!("validate: initial alignment");
    let m = imu();
    let align_err = |e: sinsim::align::AlignError| Failure::Input(e.to_string());
    let mut rows = String::new();
    for (lat, yaw, pitch, roll) in [
        (34.0, -90.6, 0.0, 0.0),
        (-52.0, 30.0, 3.0, -2.0),
        (70.0, 160.0, -1.5, 4.0),
    ] {
        let start = InitialState::at(lat, 100.0, 50.0).with_attitude(pitch, roll, yaw);
        let (samples, truth) = data(start, SegmentMotion::Static { duration_s: 600.0 }, &m)?;
        let site = Geodetic::new(truth.lat, truth.lon, truth.height);
        let a = align(&samples, site, &m, &AlignSettings::default()).map_err(align_err)?;
        let phi = misalignment(&a.result.attitude, &truth);
        let want = bias_limit(&m, &truth.attitude, truth.lat, truth.height);
        let theory = StaticLimits::new(&m, truth.lat, truth.height, 600.0).sigma();
        let _ = writeln!(
            rows,
            "| {lat}°, yaw {yaw}°, pitch {pitch}°, roll {roll}° | {} / {} / {} | {} / {} / {} | {} / {} / {} | {} / {} / {} |",
            arcsec(phi[0]),
            arcsec(phi[1]),
            arcsec(phi[2]),
            arcsec(want[0]),
            arcsec(want[1]),
            arcsec(want[2]),
            arcsec(a.result.sigma[0]),
            arcsec(a.result.sigma[1]),
            arcsec(a.result.sigma[2]),
            arcsec(theory[0]),
            arcsec(theory[1]),
            arcsec(theory[2]),
        );
    }
    // The swaying base.
    let start = InitialState::at(30.0, 114.0, 10.0).with_attitude(0.0, 0.0, 40.0);
    let sway = SegmentMotion::Sway {
        duration_s: 600.0,
        amplitude_deg: [3.0, 5.0, 1.5],
        period_s: [8.0, 11.0, 6.0],
        heave_m: 0.3,
        heave_period_s: 5.0,
    };
    let (samples, truth) = data(start, sway, &m)?;
    let site = Geodetic::new(truth.lat, truth.lon, 10.0);
    let mut sway_rows = String::new();
    for method in [
        AlignMethod::Analytic,
        AlignMethod::Inertial,
        AlignMethod::Kalman,
    ] {
        let s = AlignSettings {
            method,
            base_motion_m: 0.5,
            ..AlignSettings::default()
        };
        let a = align(&samples, site, &m, &s).map_err(align_err)?;
        let phi = misalignment(&a.result.attitude, &truth);
        let _ = writeln!(
            sway_rows,
            "| {} | {} / {} / {} | {} / {} / {} |",
            method.name(),
            arcsec(phi[0]),
            arcsec(phi[1]),
            arcsec(phi[2]),
            arcsec(a.result.sigma[0]),
            arcsec(a.result.sigma[1]),
            arcsec(a.result.sigma[2]),
        );
    }
    let want = bias_limit(&m, &truth.attitude, truth.lat, truth.height);
    let _ = writeln!(
        md,
        "## 7. Initial alignment\n\n\
         At rest the horizontal accelerometer biases and the East gyro bias are unobservable: in \
         navigation axes the attitude settles at φ_E = −∇_N/g, φ_N = ∇_E/g, φ_U = −ε_E/(ω_ie cos L) \
         (Britting; Titterton & Weston §10.2), with a white-noise heading σ of ARW/(ω_ie cos L √T) on top. \
         `sinsim align` ([docs/alignment.md](alignment.md)) on 10 minutes at 100 Hz of a navigation-grade \
         IMU with constant biases (gyro [0.01, −0.008, 0.006] °/h, accelerometer [40, −30, 25] µg, ARW \
         0.0005 °/√h), the Kalman fine alignment from the inertial-frame one; misalignments in arcseconds \
         (E / N / U), the filter's σ and the theory's σ_∇/g, σ_ε/(ω_ie cos L) as [pitch / roll / yaw]. \
         The filter splits the tilt it sees between misalignment and bias by their priors, so it lands \
         near the limit, within its σ. Test: `static_kalman_alignment_settles_at_the_bias_limit`.\n\n\
         | site and attitude | misalignment φ | limit | filter σ | theory σ |\n\
         | --- | --- | --- | --- | --- |\n{rows}\n\
         **A swaying base**: the same IMU at 30°, 10 minutes of 3° / 5° / 1.5° sway (pitch / roll / yaw) \
         at 8 / 11 / 6 s and 0.3 m of heave at 5 s (the `sway` segment). The limit is {} / {} / {}″. \
         The analytic method takes the means of a turning body for one attitude's gravity and Earth \
         rate and fails by far more than its σ; the inertial-frame method, whose gyros track the sway, \
         and the Kalman alignment from it reach the limit. Test: \
         `swaying_base_defeats_the_analytic_method_not_the_inertial_frame_one`.\n\n\
         | method | misalignment φ E / N / U [″] | σ pitch / roll / yaw [″] |\n\
         | --- | --- | --- |\n{sway_rows}",
        arcsec(want[0]),
        arcsec(want[1]),
        arcsec(want[2]),
    );
    in_runs(md)?;
    sets.section(
        "psins-lasergyro",
        "psins-lasergyro/lasergyro.imu",
        md,
        |path, md| laser_gyro(path, md, figs),
    )
}

/// `[alignment]` inside runs: over 60 runs the errors at the start of navigation divided by the
/// reported σ, for biases drawn per run (the filter's own model) and for the navigation preset's
/// Gauss–Markov biases (which the filter carries as a random walk).
fn in_runs(md: &mut String) -> Result<(), Failure> {
    use rayon::prelude::*;
    use sinsim::analysis::montecarlo::run_seed;
    use sinsim::scenario::AlignmentSettings;
    let runs = 60u64;
    let drawn = ImuErrorModel {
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
    };
    let mut rows = String::new();
    for (name, model) in [
        ("turn-on biases drawn per run", drawn),
        (
            "navigation preset (Gauss–Markov biases, τ 100 s)",
            sinsim::imu::Preset::Navigation.model(),
        ),
    ] {
        let start = InitialState::at(34.0, 108.9, 400.0).with_attitude(1.0, -0.5, -30.0);
        let s = Scenario::build(
            "align-runs",
            start,
            [
                SegmentMotion::Sway {
                    duration_s: 300.0,
                    amplitude_deg: [0.2, 0.3, 0.1],
                    period_s: [5.0, 7.0, 11.0],
                    heave_m: 0.0,
                    heave_period_s: 0.0,
                }
                .into(),
                SegmentMotion::Uniform { duration_s: 1.0 }.into(),
            ],
        )
        .rate_hz(100.0)
        .errors(model)
        .alignment(AlignmentSettings {
            method: AlignMethod::Kalman,
            duration_s: 300.0,
            base_motion_m: 0.05,
        })
        .finish()?;
        let draws = (0..runs)
            .into_par_iter()
            .map(|i| {
                let run = Simulation::new(&s).seed(run_seed(7, i)).run()?;
                let a = run.alignment().expect("the scenario aligns");
                Ok((a.error.attitude, a.alignment.result.sigma))
            })
            .collect::<Result<Vec<_>, sinsim::SimError>>()?;
        let n = runs as f64;
        let stat = |axis: usize| {
            let nees = draws
                .iter()
                .map(|(e, sg)| (e[axis] / sg[axis]).powi(2))
                .sum::<f64>()
                / n;
            let sigma = draws.iter().map(|(_, sg)| sg[axis]).sum::<f64>() / n;
            let spread = (draws.iter().map(|(e, _)| e[axis].powi(2)).sum::<f64>() / n).sqrt();
            (nees, sigma, spread)
        };
        let [p, r, y] = [stat(0), stat(1), stat(2)];
        let _ = writeln!(
            rows,
            "| {name} | {:.2} / {:.2} / {:.2} | {} / {} | {} / {} |",
            p.0,
            r.0,
            y.0,
            arcsec(p.1),
            arcsec(p.2),
            arcsec(y.1),
            arcsec(y.2),
        );
    }
    let (lo, hi) = sinsim::analysis::montecarlo::Consistency::band(runs, 1, 0.999);
    let _ = writeln!(
        md,
        "\n**An alignment inside a run** (`[alignment]` in the scenario): {runs} runs of 5 minutes on a \
         gently swaying base (0.2° / 0.3° / 0.1° at 5 / 7 / 11 s), Kalman alignment on each run's own \
         erroneous data; the errors where navigation starts divided by the σ the alignment reports have \
         a mean square that should lie in the 99.9 % band of χ²({runs})/{runs}, {:.2} … {:.2}. With the \
         biases drawn per run (the filter's model) they do; the navigation preset's Gauss–Markov biases, \
         which the filter carries as a random walk, leave the yaw σ optimistic and the level σ \
         pessimistic. Test: `the_run_alignment_error_matches_its_sigma_over_runs`.\n\n\
         | sensor biases | mean (e/σ)² pitch / roll / yaw | pitch σ / RMS error [″] | yaw σ / RMS error [″] |\n\
         | --- | --- | --- | --- |\n{rows}",
        lo,
        hi,
    );
    Ok(())
}

/// PSINS's laser-gyro log, when it is here: each method on the whole log, and each on consecutive
/// five-minute windows.
fn laser_gyro(
    path: &std::path::Path,
    md: &mut String,
    figs: &mut Vec<Figure>,
) -> Result<(), Failure> {
    let input = |e: sinsim::io::ReadError| Failure::Input(e.to_string());
    let reader = imu_file::open(path, None).map_err(input)?;
    let p = reader
        .psins_header()
        .map(|h| h.position)
        .ok_or_else(|| Failure::Input("lasergyro.imu: no PSINS header".into()))?;
    let site = Geodetic::new(p[0].to_radians(), p[1].to_radians(), p[2]);
    let samples: Vec<ImuIncrement> = reader.collect::<Result<_, _>>().map_err(input)?;
    let model =
        Scenario::settings_from_toml_str("[imu]\npreset = \"navigation\"\n", "<navigation>")?;
    let m = &model.imu.errors;
    let align_err = |e: sinsim::align::AlignError| Failure::Input(e.to_string());
    let mut whole = String::new();
    let mut kalman = None;
    for method in [
        AlignMethod::Analytic,
        AlignMethod::Inertial,
        AlignMethod::Kalman,
    ] {
        let s = AlignSettings {
            method,
            ..AlignSettings::default()
        };
        let a = align(&samples, site, m, &s).map_err(align_err)?;
        let [pi, ro, y] = a.result.attitude.to_degrees_wrapped();
        let _ = writeln!(
            whole,
            "| {} | {pi:.3}° | {ro:.3}° | {y:.3}° | {:.3}° |",
            method.name(),
            a.result.sigma[2].to_degrees()
        );
        if method == AlignMethod::Kalman {
            kalman = Some(a);
        }
    }
    // Window by window: 300 s each.
    let t0 = samples[0].t - samples[0].dt;
    let mut windows = String::new();
    let mut spread = [(f64::INFINITY, f64::NEG_INFINITY); 3];
    let mut k = 0;
    loop {
        let (a0, a1) = (t0 + 300.0 * k as f64, t0 + 300.0 * (k + 1) as f64);
        let w: Vec<ImuIncrement> = samples
            .iter()
            .filter(|s| s.t - s.dt >= a0 - 1e-9 && s.t <= a1 + 1e-9)
            .copied()
            .collect();
        if w.last().is_none_or(|s| s.t < a1 - 1e-6) {
            break;
        }
        let mut cells = Vec::new();
        for (i, method) in [
            AlignMethod::Analytic,
            AlignMethod::Inertial,
            AlignMethod::Kalman,
        ]
        .into_iter()
        .enumerate()
        {
            let s = AlignSettings {
                method,
                ..AlignSettings::default()
            };
            let y = align(&w, site, m, &s)
                .map_err(align_err)?
                .result
                .attitude
                .to_degrees_wrapped()[2];
            spread[i] = (spread[i].0.min(y), spread[i].1.max(y));
            cells.push(format!("{y:.3}°"));
        }
        let _ = writeln!(
            windows,
            "| {:.0}–{:.0} s | {} |",
            a0 - t0,
            a1 - t0,
            cells.join(" | ")
        );
        k += 1;
    }
    let _ = writeln!(
        md,
        "**Real data**: PSINS's laser-gyro log (`psins-lasergyro/lasergyro.imu` of the shared data sets: a \
         parked vehicle with disturbances, 1847 s at 100 Hz; its header's yaw −90.6°, \"maybe \
         inaccurate\"), the navigation preset as the sensor model. Tests: \
         `the_laser_gyro_log_aligns_to_its_header_yaw`.\n\n\
         | method, whole log | pitch | roll | yaw | σ yaw |\n| --- | --- | --- | --- | --- |\n{whole}\n\
         The yaw of each method on consecutive five-minute windows: the analytic result moves with the \
         disturbances (spread {:.3}°), the sway-robust ones hardly (inertial {:.3}°, Kalman {:.3}°).\n\n\
         | window | analytic | inertial | kalman |\n| --- | --- | --- | --- |\n{windows}\n\
         ![Kalman alignment of the laser-gyro log](validation/align-lasergyro.png)\n",
        spread[0].1 - spread[0].0,
        spread[1].1 - spread[1].0,
        spread[2].1 - spread[2].0,
    );
    if let Some(a) = kalman {
        let inputs = AlignInputs {
            imu_file: ("lasergyro.imu".into(), "psins-log".into()),
            site,
            site_from: "the PSINS header".into(),
            model: (m.clone(), "navigation preset".into()),
            figures: true,
        };
        figs.push((
            "align-lasergyro".into(),
            align_panels(&a, &inputs),
            "lasergyro.imu: Kalman alignment".into(),
            2,
            (1400, 1000),
        ));
    }
    Ok(())
}
