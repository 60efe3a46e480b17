//! Section 6 of the validation report: GNSS/INS. The filter's and the smoother's covariance checked by
//! NEES and NIS over Monte Carlo runs on a car and a flight, and the outage drift of a navigation-grade
//! IMU with RTK under the outage protocol of the KF-GINS paper.

use crate::Failure;
use rayon::prelude::*;
use sinsim::analysis::montecarlo::{monte_carlo, run_seed, Consistency};
use sinsim::fusion::{nees_of, sigma_of};
use sinsim::imu::units::{DEG_PER_HOUR, DEG_PER_SQRT_HOUR, MICRO_G, MPS_PER_SQRT_HOUR};
use sinsim::imu::{ImuErrorModel, TriadErrors};
use sinsim::report::plot::Panel;
use sinsim::scenario::Scenario;
use sinsim::sim::{FusionTally, OutageDrift};
use sinsim::{NavError, Simulation};
use std::fmt::Write as _;

/// A figure: stem, panels, title, rows, size.
pub type Figure = (String, Vec<Panel>, String, usize, (u32, u32));

/// A number in 3 significant digits.
fn n3(x: f64) -> String {
    if x == 0.0 || (1e-3..1e4).contains(&x.abs()) {
        format!("{:.3}", x)
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{x:.2e}")
    }
}

/// The car of the consistency check: turns, speed changes, a climb, 10 minutes, RTK with a lever arm
/// and two 40 s outages; the filter starts from a drawn error.
const CAR: &str = r#"name = "consistency-car"
seed = 71
[initial]
lat_deg = 34.0
lon_deg = 108.0
height_m = 400.0
speed_mps = 15.0
[motion]
smoothing_s = 0.5
[imu]
rate_hz = 100.0
[gnss]
preset = "rtk"
position_sigma_m = [0.05, 0.05, 0.1]
rate_hz = 1.0
lever_arm_m = [0.3, 1.2, 1.5]
outages = [[150.0, 190.0], [400.0, 440.0]]
[fusion]
draw_initial_error = true
[[segment]]
kind = "uniform"
duration_s = 40.0
[[segment]]
kind = "turn"
direction = "left"
angle_deg = 90.0
duration_s = 12.0
roll_s = 1.0
[[segment]]
kind = "accelerate"
accel_mps2 = 1.0
to_speed_mps = 22.0
[[segment]]
kind = "uniform"
duration_s = 100.0
[[segment]]
kind = "turn"
direction = "right"
angle_deg = 180.0
duration_s = 25.0
roll_s = 1.0
[[segment]]
kind = "climb"
angle_deg = 3.0
pitch_s = 2.0
duration_s = 20.0
[[segment]]
kind = "dive"
angle_deg = 3.0
pitch_s = 2.0
duration_s = 20.0
[[segment]]
kind = "uniform"
duration_s = 120.0
[[segment]]
kind = "decelerate"
accel_mps2 = 1.0
to_speed_mps = 12.0
[[segment]]
kind = "turn"
direction = "left"
angle_deg = 90.0
duration_s = 10.0
roll_s = 1.0
[[segment]]
kind = "uniform"
duration_s = 200.0
"#;

/// Four hours at rest with RTK: heading only through gyrocompassing, the biases large beside the Earth
/// rate (the known limit of the small-angle filter, shown in the report).
const STATIC: &str = r#"name = "static 4 h, modelled IMU"
seed = 3
[initial]
lat_deg = 30.0
lon_deg = 114.0
height_m = 10.0
[imu]
rate_hz = 50.0
[gnss]
preset = "rtk"
[fusion]
draw_initial_error = true
[[segment]]
kind = "static"
duration_s = 14400.0
"#;

/// The error model of the consistency runs: a tactical-grade IMU with exactly the terms the 15-state
/// filter models (turn-on and Gauss–Markov biases, white noise).
fn modelled_tactical() -> ImuErrorModel {
    ImuErrorModel {
        gyro: TriadErrors {
            turn_on_sigma: [4.0 * DEG_PER_HOUR; 3],
            gm_sigma: [0.5 * DEG_PER_HOUR; 3],
            gm_tau: [3600.0; 3],
            white: [0.15 * DEG_PER_SQRT_HOUR; 3],
            ..TriadErrors::default()
        },
        accel: TriadErrors {
            turn_on_sigma: [750.0 * MICRO_G; 3],
            gm_sigma: [50.0 * MICRO_G; 3],
            gm_tau: [3600.0; 3],
            white: [0.07 * MPS_PER_SQRT_HOUR; 3],
            ..TriadErrors::default()
        },
        ..ImuErrorModel::default()
    }
}

/// The flight: `examples/tactical-flight.toml` with 5 Hz fixes of position (0.3/0.3/0.6 m, white) and
/// velocity (0.05 m/s), an antenna 2 m forward and 1 m up, a 30 s outage, the filter from a drawn error.
fn flight(full_imu: bool) -> Result<Scenario, Failure> {
    let text = sinsim::examples::text("tactical-flight").expect("built in");
    let text = format!(
        "{text}\n[gnss]\nrate_hz = 5.0\nposition_sigma_m = [0.3, 0.3, 0.6]\nvelocity_sigma_mps = 0.05\n\
         lever_arm_m = [0.0, 2.0, 1.0]\noutages = [[200.0, 230.0]]\n[fusion]\ndraw_initial_error = true\n"
    );
    let mut s = Scenario::from_toml_str(&text, "<tactical-flight with GNSS>")?;
    if !full_imu {
        s.imu.errors = modelled_tactical();
    }
    Ok(s)
}

/// A report row, the fractions of times inside the band per block, the times and the mean NEES.
type ConsistencyRow = (String, [f64; 3], Vec<f64>, Vec<[f64; 3]>);

/// One Monte Carlo consistency row of the report and its NEES series.
fn consistency(s: &Scenario, runs: u64) -> Result<ConsistencyRow, Failure> {
    let rate = s.imu.rate_hz;
    let every = (rate / s.nav.config.subsamples as f64).round() as u64;
    let mc = monte_carlo(s, rate, runs, every, &|| {})?;
    let c = mc.fusion.as_ref().expect("a fusion scenario");
    let (lo, hi) = Consistency::band(mc.runs, 3, 0.95);
    let inside = |b: usize| {
        100.0 * c.nees.iter().filter(|x| (lo..=hi).contains(&x[b])).count() as f64
            / c.nees.len() as f64
    };
    let mean = |b: usize| c.nees.iter().map(|x| x[b]).sum::<f64>() / c.nees.len() as f64;
    let nis_in = c
        .nis
        .iter()
        .zip(c.nis_bands(0.95))
        .filter(|((_, m, _, _), (a, b))| (*a..=*b).contains(m))
        .count();
    let nis_mean = c.nis.iter().map(|x| x.1 / x.2 as f64).sum::<f64>() / c.nis.len() as f64;
    let row = format!(
        "| {} | {} | {:.1} / {:.1} / {:.1} % | {} / {} / {} | {:.1} % of {} | {} | {} of {} |",
        s.name,
        mc.runs,
        inside(0),
        inside(1),
        inside(2),
        n3(mean(0)),
        n3(mean(1)),
        n3(mean(2)),
        100.0 * nis_in as f64 / c.nis.len() as f64,
        c.nis.len(),
        n3(nis_mean),
        c.rejected,
        c.used + c.rejected
    );
    Ok((
        row,
        [inside(0), inside(1), inside(2)],
        mc.times.clone(),
        c.nees.clone(),
    ))
}

/// The smoother's NEES at 1 Hz averaged over `runs` runs of `s` (in parallel, in run order).
fn smoother_nees(s: &Scenario, runs: u64) -> Result<Vec<[f64; 3]>, Failure> {
    let mut s = s.clone();
    s.fusion.as_mut().expect("fusion").smoother = true;
    let per_run: Vec<Result<Vec<[f64; 3]>, Failure>> = (0..runs)
        .into_par_iter()
        .map(|i| {
            let mut run = Simulation::new(&s).seed(run_seed(s.seed, i)).run()?;
            let every = (run.update_rate_hz()).round() as u64;
            let mut k = 0u64;
            while let Some(step) = run.next() {
                let step = step?;
                if let Some(f) = step.fused() {
                    k += 1;
                    if k.is_multiple_of(every) {
                        run.fusion_mark_output(f.truth);
                    }
                }
            }
            Ok(run
                .fusion_smooth()
                .iter()
                .map(|r| nees_of(&r.p, &NavError::new(&r.nav, &r.truth)))
                .collect())
        })
        .collect();
    let mut sum: Vec<[f64; 3]> = Vec::new();
    for r in per_run {
        let r = r?;
        sum.resize(r.len(), [0.0; 3]);
        for (a, b) in sum.iter_mut().zip(&r) {
            for c in 0..3 {
                a[c] += b[c];
            }
        }
    }
    Ok(sum.iter().map(|x| x.map(|v| v / runs as f64)).collect())
}

/// The outage protocol's car: 30 minutes of driving, RTK at 1 Hz, 60 s outages every 180 s from 300 s.
fn protocol_car() -> Result<Scenario, Failure> {
    let mut text = String::from(
        "name = \"kfgins-protocol-car\"\nseed = 2025\n[initial]\nlat_deg = 30.5\nlon_deg = 114.3\n\
         height_m = 25.0\nspeed_mps = 12.0\n[motion]\nsmoothing_s = 0.5\n[imu]\nrate_hz = 200.0\n\
         [gnss]\npreset = \"rtk\"\nrate_hz = 1.0\nlever_arm_m = [0.2, 0.8, 1.5]\noutages = [",
    );
    let outages: Vec<String> = (0..9)
        .map(|k| format!("[{}.0, {}.0]", 300 + 180 * k, 360 + 180 * k))
        .collect();
    text += &outages.join(", ");
    text += "]\n[fusion]\ndraw_initial_error = true\n";
    // A block of city driving, repeated: straight, a turn, a speed change, a gentle hill.
    let block = [
        ("uniform", "duration_s = 50.0"),
        (
            "turn",
            "direction = \"right\"\nangle_deg = 90.0\nduration_s = 8.0\nroll_s = 0.0",
        ),
        ("accelerate", "accel_mps2 = 1.0\nto_speed_mps = 18.0"),
        ("uniform", "duration_s = 40.0"),
        (
            "turn",
            "direction = \"left\"\nangle_deg = 90.0\nduration_s = 10.0\nroll_s = 0.0",
        ),
        ("climb", "angle_deg = 2.0\npitch_s = 2.0\nduration_s = 10.0"),
        ("dive", "angle_deg = 2.0\npitch_s = 2.0\nduration_s = 10.0"),
        ("decelerate", "accel_mps2 = 1.0\nto_speed_mps = 12.0"),
        (
            "turn",
            "direction = \"left\"\nangle_deg = 90.0\nduration_s = 7.0\nroll_s = 0.0",
        ),
    ];
    for _ in 0..11 {
        for (kind, keys) in block {
            let _ = write!(text, "[[segment]]\nkind = \"{kind}\"\n{keys}\n");
        }
    }
    let mut s = Scenario::from_toml_str(&text, "<KF-GINS outage protocol car>")?;
    let f = s.fusion.as_mut().expect("fusion");
    f.smoother = true;
    f.states = 21;
    // The navigation-grade IMU of the KF-GINS paper: ARW 0.003 °/√h, gyro bias 0.027 °/h, VRW 0.03 m/s/√h,
    // accelerometer bias 15 mGal, Gauss–Markov with τ = 4 h (the bias drawn from its stationary σ), scale
    // factors 300 ppm (a turn-on draw per car), estimated by the 21-state filter as KF-GINS does.
    s.imu.errors = ImuErrorModel {
        gyro: TriadErrors {
            gm_sigma: [0.027 * DEG_PER_HOUR; 3],
            gm_tau: [4.0 * 3600.0; 3],
            white: [0.003 * DEG_PER_SQRT_HOUR; 3],
            turn_on_scale_sigma: [300e-6; 3],
            ..TriadErrors::default()
        },
        accel: TriadErrors {
            gm_sigma: [15e-5; 3],
            gm_tau: [4.0 * 3600.0; 3],
            white: [0.03 * MPS_PER_SQRT_HOUR; 3],
            turn_on_scale_sigma: [300e-6; 3],
            ..TriadErrors::default()
        },
        ..ImuErrorModel::default()
    };
    Ok(s)
}

/// Per run of the protocol: the filter's and the smoother's outage drifts and the fixes' horizontal
/// errors (the GNSS-only baseline).
type ProtocolRun = (
    Vec<OutageDrift>,
    Vec<OutageDrift>,
    Vec<f64>,
    Vec<(f64, f64, f64)>,
);

fn protocol_run(s: &Scenario, seed: u64) -> Result<ProtocolRun, Failure> {
    let outages = s.gnss.as_ref().expect("gnss").outages.clone();
    let mut run = Simulation::new(s).seed(seed).run()?;
    let mut filter = FusionTally::new(&outages);
    let dt = 1.0 / run.update_rate_hz();
    let every = (0.1 / dt).round() as u64;
    let (mut k, mut fixes, mut curve) = (0u64, Vec::new(), Vec::new());
    while let Some(step) = run.next() {
        let step = step?;
        if let Some(fix) = step.fix() {
            // The fix against the antenna's truth is the receiver's own noise: its horizontal error.
            let s = fix.sigma_position;
            fixes.push(s[0].hypot(s[1]));
        }
        if let Some(f) = step.fused() {
            let e = NavError::new(&f.nav, &f.truth);
            let sigma = filter
                .wants_sigma(f.nav.t, dt)
                .then(|| run.fusion_sigma().map(|s| s.horizontal()))
                .flatten();
            filter.record(&e, sigma);
            k += 1;
            if k.is_multiple_of(every) {
                let sg = run.fusion_sigma().expect("fusion");
                curve.push((f.nav.t, e.horizontal, 3.0 * sg.horizontal()));
                run.fusion_mark_output(f.truth);
            }
        }
    }
    let mut smoother = FusionTally::new(&outages);
    for r in run.fusion_smooth() {
        let e = NavError::new(&r.nav, &r.truth);
        let sg = sigma_of(&r.p, &r.nav);
        smoother.record(&e, Some(sg.horizontal()));
    }
    Ok((filter.drifts, smoother.drifts, fixes, curve))
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0);
    for x in v {
        s += x * x;
        n += 1;
    }
    (s / n.max(1) as f64).sqrt()
}

/// The filter's model of NaveGo's synthetic ADIS16488 (its data set's README).
const NAVEGO_MODEL: &str =
    "[imu.gyro]\nturn_on_bias_dps = 0.2\narw_dpsh = 0.3\nbias_instability_dph = 6.5\n\
    correlation_s = 100.0\n[imu.accel]\nturn_on_bias_mg = 16.0\nvrw_mps_psqrth = 0.029\n\
    bias_instability_mg = 0.1\ncorrelation_s = 100.0\n[fusion]\nsmoother = true\n\
    initial_sigma_position_m = 5.0\ninitial_sigma_velocity_mps = 0.5\n\
    initial_sigma_attitude_arcsec = [3600, 3600, 7200]\n";

/// The filter and smoother on NaveGo's synthetic set, when `../shared/data/navego-synthetic` is there.
fn navego(d: &std::path::Path, md: &mut String) -> Result<(), Failure> {
    use sinsim::io::gnss_file::{self, SigmaOverride};
    use sinsim::io::imu_file::{self, ImuFileFormat};
    use sinsim::io::reference;
    use sinsim::report::{write_fuse, FuseInputs, FuseStart, ImuFileInfo, Reference};
    let input = |e: sinsim::io::ReadError| Failure::Input(e.to_string());
    let imu = imu_file::open(&d.join("imu2.csv"), Some(ImuFileFormat::Navego)).map_err(input)?;
    let fixes = gnss_file::read(
        &d.join("gnss.csv"),
        SigmaOverride {
            position: Some([5.0, 5.0, 10.0]),
            velocity: Some([0.05; 3]),
        },
    )
    .map_err(input)?;
    let truth = reference::open(&d.join("ref.csv")).map_err(input)?;
    let tmp = std::env::temp_dir().join(format!("sinsim-validate-navego-{}", std::process::id()));
    let r = write_fuse(
        FuseInputs {
            imu: Box::new(imu),
            imu_file: ImuFileInfo {
                name: "imu2.csv".into(),
                format: "navego".into(),
                axes: ImuFileFormat::Navego.default_axes().to_string(),
                time_offset_s: 0.0,
            },
            fixes,
            gnss_file: "gnss.csv".into(),
            outages: Vec::new(),
            truth: Some(Reference {
                parts: truth.parts(),
                rows: Box::new(truth),
                name: "ref.csv".into(),
            }),
            start: FuseStart::Reference,
            mount: None,
            remove_bias: ([0.0; 3], [0.0; 3]),
            model: Scenario::settings_from_toml_str(NAVEGO_MODEL, "<NaveGo model>")?,
            figures: false,
        },
        &tmp,
        &mut |_| true,
    )?;
    let _ = std::fs::remove_dir_all(&tmp);
    let (f, s) = r.rms.expect("a reference");
    let s = s.expect("a smoother");
    let row = |name: &str, x: &sinsim::sim::Rms| {
        format!(
            "| {name} | {} m | {} m | {} m/s | {} / {} / {}° |",
            n3(x.horizontal_m),
            n3(x.vertical_m),
            n3(x.velocity_mps.iter().map(|v| v * v).sum::<f64>().sqrt()),
            n3(x.attitude[0].to_degrees()),
            n3(x.attitude[1].to_degrees()),
            n3(x.attitude[2].to_degrees())
        )
    };
    let _ = writeln!(
        md,
        "`sinsim fuse` on NaveGo's synthetic car (437 s, a simulated ADIS16488 at 200 Hz with static biases \
         of 0.2 °/s and 16 mg, 5 Hz GNSS with σ 5/5/10 m and 0.05 m/s, per its README) against its \
         reference, the filter told the data set's error profile; {} fixes used, {} rejected. Test: \
         `fuse_on_navego_synthetic_data`.\n\n\
         | solution | RMS horizontal | RMS vertical | RMS velocity | RMS pitch / roll / yaw |\n\
         | --- | --- | --- | --- | --- |\n{}\n{}\n| GNSS alone (the fixes' σ) | 7.07 m | 10 m | 0.087 m/s | — |\n",
        r.stats.used,
        r.stats.rejected,
        row("filter", &f),
        row("smoother", &s)
    );
    Ok(())
}

/// Writes section 6 into `md` and its figures into `figs`.
pub fn section(
    runs: u64,
    md: &mut String,
    figs: &mut Vec<Figure>,
    data: &crate::validate::DataSets,
) -> Result<(), Failure> {
    say!("validate: GNSS/INS consistency and outage drift");
    let mut car = Scenario::from_toml_str(CAR, "<consistency car>")?;
    car.imu.errors = modelled_tactical();
    let (car_row, _, times, car_nees) = consistency(&car, runs)?;
    let mut flight_m = flight(false)?;
    flight_m.name = "tactical-flight, modelled IMU".into();
    let (flight_row, _, _, _) = consistency(&flight_m, runs)?;
    let mut flight_f = flight(true)?;
    flight_f.name = "tactical-flight, its full IMU".into();
    let (full_row, full_inside, _, _) = consistency(&flight_f, runs)?;
    let mut rest = Scenario::from_toml_str(STATIC, "<static 4 h>")?;
    rest.imu.errors = modelled_tactical();
    let static_runs = runs.min(32);
    let (static_row, static_inside, _, _) = consistency(&rest, static_runs)?;
    // The receiver's correlated error: the car with a single-point receiver, its error modelled as
    // states and (for contrast) as white noise.
    let spp = |markov_states: bool| -> Result<Scenario, Failure> {
        let mut c = car.clone();
        let rate_hz = c.gnss.as_ref().map_or(1.0, |g| g.rate_hz);
        let mut g = sinsim::gnss::GnssSettings::preset(sinsim::gnss::GnssPreset::Spp, rate_hz);
        g.lever_arm_m = c.gnss.as_ref().map_or([0.0; 3], |g| g.lever_arm_m);
        g.outages = c.gnss.as_ref().map_or(Vec::new(), |g| g.outages.clone());
        c.gnss = Some(g);
        c.fusion.as_mut().expect("fusion").gnss_markov_states = markov_states;
        c.name = if markov_states {
            "consistency-car, SPP, receiver-error states".into()
        } else {
            "consistency-car, SPP taken as white".into()
        };
        Ok(c)
    };
    let (spp_row, spp_inside, _, _) = consistency(&spp(true)?, runs)?;
    // The same with other seeds: an error correlated over 300 s makes the run average wander slowly.
    let mut spp_other = spp(true)?;
    spp_other.seed += 1000;
    let (_, spp_other_inside, _, _) = consistency(&spp_other, runs)?;
    let (white_row, white_inside, _, _) = consistency(&spp(false)?, runs)?;
    // Scale factors: the car with turn-on scale errors of 1000 ppm, with 21 and with 15 states.
    let scaled = |states: usize| {
        let mut c = car.clone();
        c.imu.errors.gyro.turn_on_scale_sigma = [1000e-6; 3];
        c.imu.errors.accel.turn_on_scale_sigma = [1000e-6; 3];
        c.fusion.as_mut().expect("fusion").states = states;
        c.name = format!("consistency-car, 1000 ppm scale errors, {states} states");
        c
    };
    let (scale21_row, _, _, _) = consistency(&scaled(21), runs)?;
    let (scale15_row, scale15_inside, _, _) = consistency(&scaled(15), runs)?;
    let sm = smoother_nees(&car, runs)?;
    let (lo, hi) = Consistency::band(runs, 3, 0.95);
    let sm_inside = |b: usize| {
        100.0 * sm.iter().filter(|x| (lo..=hi).contains(&x[b])).count() as f64 / sm.len() as f64
    };
    let _ = writeln!(
        md,
        "## 6. GNSS/INS: an honest covariance, and outage drift against a published anchor\n\n\
         A filter is only as good as its covariance. The normalized estimation error squared eᵀP⁻¹e of a \
         3-state block is χ²(3) distributed when the covariance is honest, so its average over N runs is \
         χ²(3N)/N; the two-sided 95 % band for N = {runs} is [{lo:.3}, {hi:.3}] (Bar-Shalom, Li, \
         Kirubarajan, *Estimation with Applications to Tracking and Navigation*, §5.4.2). The same holds \
         for the normalized innovation squared of each fix (3 degrees of freedom for position, 6 with \
         velocity). `sinsim montecarlo` on a scenario with `[fusion]` writes these series (`nees.csv`, \
         `nis.csv`); here they are for a car (10 min, turns, a hill, RTK at 1 Hz with a lever arm, two \
         40 s outages) and a flight (`examples/tactical-flight.toml` with 5 Hz position and velocity \
         fixes and a 30 s outage), each filter starting from an initial error drawn from its initial σ \
         (`draw_initial_error`). \"Modelled IMU\" is a tactical-grade IMU with exactly the terms the \
         15-state filter models (turn-on and Gauss–Markov biases, white noise); the last row keeps the \
         flight's own IMU, whose scale factors and misalignments the filter does not estimate. Tests: \
         `crates/sinsim/tests/fusion.rs` (filter and smoother NEES, bias convergence, covariance step), \
         `montecarlo_of_a_fusion_scenario_proves_the_covariance_honest` (through the command).\n\n\
         | scenario | runs | NEES inside the band, position / velocity / attitude | mean NEES (3 = honest) | NIS inside its band | mean NIS per dof (1 = honest) | fixes rejected |\n\
         | --- | --- | --- | --- | --- | --- | --- |\n\
         {car_row}\n{flight_row}\n{full_row}\n{static_row}\n{spp_row}\n{white_row}\n{scale21_row}\n\
         {scale15_row}\n\n\
         The smoother on the car: its NEES at 1 Hz inside the band at {:.1} / {:.1} / {:.1} % of the \
         times (position / velocity / attitude). Where the IMU has errors the filter does not model, the \
         NEES says so: with the flight's full IMU the velocity and attitude NEES are inside the band at \
         only {:.1} and {:.1} % of the times — the filter does not know the scale factors and \
         misalignments it meets in the turns. The check works both ways. **A known limit**: four hours \
         at rest (last row, {static_runs} runs), where the heading comes only from gyrocompassing and \
         the gyro biases (4 °/h) are large beside the Earth rate's horizontal part (13 °/h here), the \
         attitude NEES is inside the band at only {:.1} % of the times and grows with time: the \
         heading error reaches tens of degrees, where the small-angle error model (its products of \
         heading error and bias left out) no longer holds. Runs of hours without manoeuvres (a ship on \
         a straight course) show the same; a large-heading-error model is future work.\n\n\
         The last four rows test the two model extensions. A single-point receiver's error is mostly \
         correlated (1.5 m over 300 s); the filter estimates it as three more states, and its NIS sits \
         in its band and its mean NEES is that of an honest filter. Its position NEES wanders slowly: \
         the error it measures is correlated over 300 s, so the average of the runs stays on one side \
         for stretches of that length — inside the band at {:.1} % of the times with these seeds and \
         at {:.1} % with the next {runs} (scenario seed + 1000). Told the fixes are white, the same filter trusts their average as if \
         the errors averaged out (position NEES inside the band at {:.1} % of the times). With \
         scale-factor errors of 1000 ppm per axis, the 21-state filter stays honest and the 15-state \
         one does not (attitude inside the band at {:.1} % of the times). Tests: \
         `correlated_receiver_error_states_keep_the_nees_inside_the_band`, \
         `scale_factor_states_keep_the_nees_inside_the_band`, \
         `scale_factor_estimates_converge_within_their_sigma`.\n\n\
         ![NEES on the car](validation/fusion-nees.png)\n",
        sm_inside(0),
        sm_inside(1),
        sm_inside(2),
        full_inside[1],
        full_inside[2],
        static_inside[2],
        spp_inside[0],
        spp_other_inside[0],
        white_inside[0],
        scale15_inside[2],
    );
    let nees_panel = |title: &str, b: usize| Panel {
        title: title.into(),
        x_label: "time [s]".into(),
        y_label: "mean NEES".into(),
        series: vec![
            (
                format!("filter, {runs} runs"),
                times
                    .iter()
                    .zip(&car_nees)
                    .map(|(t, x)| (*t, x[b]))
                    .collect(),
            ),
            (
                "smoother".into(),
                sm.iter()
                    .enumerate()
                    .map(|(i, x)| ((i + 1) as f64, x[b]))
                    .collect(),
            ),
            (
                "95 % band".into(),
                vec![
                    (0.0, lo),
                    (times[times.len() - 1], lo),
                    (times[times.len() - 1], hi),
                    (0.0, hi),
                    (0.0, lo),
                ],
            ),
        ],
        markers: Vec::new(),
        dots: Vec::new(),
        equal_axes: false,
        shaded: vec![(150.0, 190.0), (400.0, 440.0)],
    };
    figs.push((
        "fusion-nees".into(),
        vec![
            nees_panel("Position (grey: GNSS outages)", 0),
            nees_panel("Velocity", 1),
            nees_panel("Attitude", 2),
        ],
        format!(
            "{}: NEES of the filter and the smoother over {runs} runs",
            car.name
        ),
        3,
        (1400, 1100),
    ));

    // The outage protocol.
    let protocol = protocol_car()?;
    let cars = 16u64;
    let results: Vec<Result<ProtocolRun, Failure>> = (0..cars)
        .into_par_iter()
        .map(|i| protocol_run(&protocol, run_seed(protocol.seed, i)))
        .collect();
    let mut filter = Vec::new();
    let mut smoother = Vec::new();
    let mut fixes = Vec::new();
    let mut curve = Vec::new();
    for (i, r) in results.into_iter().enumerate() {
        let (f, s, x, c) = r?;
        filter.extend(f);
        smoother.extend(s);
        fixes.extend(x);
        if i == 0 {
            curve = c;
        }
    }
    let h = rms(filter.iter().map(|d| d.max_horizontal_m));
    let v = rms(filter.iter().map(|d| d.max_vertical_m));
    let hs = rms(smoother.iter().map(|d| d.max_horizontal_m));
    let vs = rms(smoother.iter().map(|d| d.max_vertical_m));
    let within = filter
        .iter()
        .filter(|d| d.max_horizontal_m <= 3.0 * d.end_sigma_horizontal_m)
        .count();
    let ratio = filter
        .iter()
        .map(|d| d.max_horizontal_m / d.end_sigma_horizontal_m)
        .fold(0.0, f64::max);
    let duration = protocol.plan()?.duration();
    let _ = writeln!(
        md,
        "### The outage protocol of KF-GINS\n\n\
         KF-GINS (Tang, Niu et al., GPS Solutions 2025) reports, for a navigation-grade IMU (ARW \
         0.003 °/√h, gyro bias 0.027 °/h, VRW 0.03 m/s/√h, accelerometer bias 15 mGal, τ = 4 h, scale \
         factors 300 ppm) with RTK and 60 s outages every 180 s, an RMS over the outages of the largest \
         horizontal drift of **0.647 m** (height 0.587 m) on real data. The same protocol here: {cars} \
         simulated cars ({:.0} s each of city driving — turns, speed changes, hills — at 200 Hz), RTK \
         at 1 Hz with a lever arm, 60 s outages every 180 s from 300 s ({} per car), that IMU simulated with \
         Gauss–Markov biases of those σ and τ and turn-on scale-factor errors of 300 ppm, and our \
         filter with 21 states as KF-GINS's (biases and scale factors).\n\n\
         | statistic over {} outages | filter | smoother |\n\
         | --- | --- | --- |\n\
         | RMS of the largest horizontal drift | **{} m** (KF-GINS, real data: 0.647 m) | {} m |\n\
         | RMS of the largest height error | {} m (KF-GINS: 0.587 m) | {} m |\n\
         | outages whose largest drift is within 3σ of the filter at the outage's end | {within} of {} | — |\n\
         | largest drift / σ at the end | {} | — |\n\
         | GNSS-only baseline: RMS horizontal σ of the fixes (none inside outages) | {} m | |\n\n\
         The drift is of the published order — the real data carry errors a simulation of the data \
         sheet leaves out — and {}. The smoother, with the fixes after each outage as well, bridges it \
         to a fraction of the filter's drift.\n\n\
         ![Outage drift](validation/fusion-outages.png)\n",
        duration,
        filter.len() as u64 / cars,
        filter.len(),
        n3(h),
        n3(hs),
        n3(v),
        n3(vs),
        filter.len(),
        n3(ratio),
        n3(rms(fixes.iter().copied())),
        if within == filter.len() {
            "every outage's drift stays inside the filter's own 3σ".to_string()
        } else {
            format!(
                "**{} of {} outages drift beyond the filter's 3σ**",
                filter.len() - within,
                filter.len()
            )
        },
    );
    let outages: Vec<(f64, f64)> = protocol
        .gnss
        .as_ref()
        .expect("gnss")
        .outages
        .iter()
        .map(|[a, b]| (*a, *b))
        .collect();
    figs.push((
        "fusion-outages".into(),
        vec![Panel {
            title: "Horizontal error of the filter and its 3σ (grey: GNSS outages)".into(),
            x_label: "time [s]".into(),
            y_label: "[m]".into(),
            series: vec![
                ("error".into(), curve.iter().map(|c| (c.0, c.1)).collect()),
                ("3σ".into(), curve.iter().map(|c| (c.0, c.2)).collect()),
            ],
            markers: Vec::new(),
            dots: Vec::new(),
            equal_axes: false,
            shaded: outages,
        }],
        format!(
            "{}: navigation-grade IMU, RTK, 60 s outages every 180 s",
            protocol.name
        ),
        1,
        (1400, 600),
    ));
    let _ = writeln!(md, "### NaveGo's synthetic data set\n");
    data.section("navego-synthetic", "navego-synthetic", md, |d, md| {
        navego(d, md)
    })
}
