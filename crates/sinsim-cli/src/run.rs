//! `sinsim run`: stream the truth, the IMU increments, the navigation solution and its errors into CSV or
//! Parquet files and write a JSON summary.

use crate::figures::Recorder;
use crate::output::{StagedDir, TableWriter};
use crate::{load_scenario, Failure};
use anyhow::Context;
use serde::Serialize;
use sinsim::analysis::errors::NavError;
use sinsim::analysis::table::{ErrorTable, ROWS};
use sinsim::attitude::wrap_pi;
use sinsim::imu::units::{DEG_PER_HOUR, MILLI_G};
use sinsim::motion::MotionPlan;
use sinsim::nav::{VelocityRotation, Vertical};
use sinsim::pipeline::Pipeline;
use sinsim::scenario::{OutputFile, OutputFormat, Scenario, OUTPUT_FILES};
use sinsim::trajectory::{ImuIncrement, TruthState};
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// Columns of `truth.csv` (the layout the reference reader accepts).
pub const TRUTH_COLUMNS: [&str; 10] = sinsim::io::reference::TRUTH_COLUMNS;
/// Columns of `imu_ideal.csv` and `imu.csv` (the layout the IMU CSV reader requires).
pub const IMU_COLUMNS: [&str; 7] = sinsim::io::imu_csv::COLUMNS;

/// One row of `truth.csv`: degrees, longitude, roll and yaw wrapped to (−180°, 180°].
pub fn truth_row(s: &TruthState) -> [f64; 10] {
    let [pitch, roll, yaw] = s.attitude.to_degrees_wrapped();
    // `+ 0.0` turns −0.0 (e.g. −v·sin ψ at rest) into 0.0 so files do not show "-0.0".
    [
        s.t,
        s.lat.to_degrees(),
        wrap_pi(s.lon).to_degrees(),
        s.height,
        s.vel.x() + 0.0,
        s.vel.y() + 0.0,
        s.vel.z() + 0.0,
        pitch + 0.0,
        roll + 0.0,
        yaw + 0.0,
    ]
}

/// Columns of `errors.csv` (navigation minus truth).
pub const ERROR_COLUMNS: [&str; 14] = [
    "t_s",
    "att_pitch_deg",
    "att_roll_deg",
    "att_yaw_deg",
    "vel_E_mps",
    "vel_N_mps",
    "vel_U_mps",
    "pos_E_m",
    "pos_N_m",
    "pos_U_m",
    "pos_horizontal_m",
    "phi_E_deg",
    "phi_N_deg",
    "phi_U_deg",
];

/// Increments summed over several samples (the exact increment over their union).
#[derive(Default)]
struct ImuSum {
    t: f64,
    dtheta: [f64; 3],
    dvel: [f64; 3],
}

impl ImuSum {
    fn add(&mut self, s: &ImuIncrement) {
        self.t = s.t;
        let (w, v) = (s.dtheta.to_array(), s.dvel.to_array());
        for a in 0..3 {
            self.dtheta[a] += w[a];
            self.dvel[a] += v[a];
        }
    }
    fn row(&self) -> [f64; 7] {
        imu_row(&ImuIncrement {
            t: self.t,
            dt: 0.0,
            dtheta: sinsim::BodyVec::from_array(self.dtheta),
            dvel: sinsim::BodyVec::from_array(self.dvel),
        })
    }
}

/// One row of an IMU file.
pub fn imu_row(s: &ImuIncrement) -> [f64; 7] {
    let (w, v) = (s.dtheta.to_array(), s.dvel.to_array());
    [s.t, w[0], w[1], w[2], v[0], v[1], v[2]]
}

/// One row of `errors.csv`.
pub fn error_row(e: &NavError) -> [f64; 14] {
    // `+ 0.0` turns −0.0 into 0.0 (as in truth rows).
    let d = |x: f64| x.to_degrees() + 0.0;
    [
        e.t,
        d(e.attitude[0]),
        d(e.attitude[1]),
        d(e.attitude[2]),
        e.velocity[0] + 0.0,
        e.velocity[1] + 0.0,
        e.velocity[2] + 0.0,
        e.position[0] + 0.0,
        e.position[1] + 0.0,
        e.position[2] + 0.0,
        e.horizontal,
        d(e.misalignment[0]),
        d(e.misalignment[1]),
        d(e.misalignment[2]),
    ]
}

/// The error columns of `errors.csv` as JSON (for `final` and `at_times`).
#[derive(Serialize)]
struct ErrorJson(serde_json::Map<String, serde_json::Value>);

impl From<&NavError> for ErrorJson {
    fn from(e: &NavError) -> Self {
        let row = error_row(e);
        ErrorJson(
            ERROR_COLUMNS
                .iter()
                .zip(row)
                .map(|(k, v)| (k.to_string(), serde_json::json!(v)))
                .collect(),
        )
    }
}

#[derive(Serialize)]
struct NavJson {
    subsamples: usize,
    variant: &'static str,
    velocity_rotation: &'static str,
    vertical: String,
    update_rate_hz: f64,
}

impl NavJson {
    fn new(s: &Scenario, imu_rate_hz: f64) -> Self {
        let c = &s.nav.config;
        Self {
            subsamples: c.subsamples,
            variant: if c.one_plus_previous {
                "one-plus-previous"
            } else {
                "multi"
            },
            velocity_rotation: match c.velocity_rotation {
                VelocityRotation::Exact => "exact",
                VelocityRotation::SecondOrder => "second-order",
            },
            vertical: match s.nav.vertical {
                Vertical::Free => "free".into(),
                Vertical::Damped { time_constant_s } => {
                    format!("damped, time constant {time_constant_s} s")
                }
            },
            update_rate_hz: imu_rate_hz / c.subsamples as f64,
        }
    }
}

/// A position and attitude in the summary's units.
#[derive(Serialize)]
struct StateJson {
    t_s: f64,
    lat_deg: f64,
    lon_deg: f64,
    h_m: f64,
    vel_enu_mps: [f64; 3],
    pitch_deg: f64,
    roll_deg: f64,
    yaw_deg: f64,
}

impl From<&TruthState> for StateJson {
    fn from(s: &TruthState) -> Self {
        let r = truth_row(s);
        Self {
            t_s: r[0],
            lat_deg: r[1],
            lon_deg: r[2],
            h_m: r[3],
            vel_enu_mps: [r[4], r[5], r[6]],
            pitch_deg: r[7],
            roll_deg: r[8],
            yaw_deg: r[9],
        }
    }
}

#[derive(Serialize)]
struct SegmentJson {
    number: usize,
    kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    label: Option<String>,
    t_start_s: f64,
    t_end_s: f64,
    speed_start_mps: f64,
    speed_end_mps: f64,
    yaw_start_deg: f64,
    yaw_end_deg: f64,
    height_start_m: f64,
    height_end_m: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    bank_deg: Option<f64>,
    distance_m: f64,
}

#[derive(Serialize)]
struct Summary {
    name: String,
    scenario: String,
    seed: u64,
    duration_s: f64,
    samples: u64,
    segments: usize,
    phases: usize,
    imu_rate_hz: f64,
    distance_m: f64,
    max_speed_mps: f64,
    height_range_m: [f64; 2],
    initial: StateJson,
    final_state: StateJson,
    nav: NavJson,
    #[serde(rename = "final")]
    final_error: ErrorJson,
    at_times: Vec<ErrorJson>,
    imu_errors: ImuErrorsJson,
    files: Vec<String>,
    timeline: Vec<SegmentJson>,
    /// Wall time of the run [s] and the process's peak resident memory [bytes] (null where unknown).
    wall_s: f64,
    peak_rss_bytes: Option<u64>,
}

#[derive(Serialize)]
struct ImuErrorsJson {
    preset: &'static str,
    preset_source: &'static str,
    seed: u64,
    ideal: bool,
    turn_on_bias_gyro_dph: [f64; 3],
    turn_on_bias_accel_mg: [f64; 3],
}

/// Command-line settings that replace the scenario's own.
#[derive(Debug, Default, Clone, Copy)]
pub struct Overrides {
    /// IMU rate [Hz] (`--rate-hz`).
    pub rate_hz: Option<f64>,
    /// Noise seed (`--seed`).
    pub seed: Option<u64>,
    /// Series file format (`--format`).
    pub format: Option<OutputFormat>,
}

/// `sinsim run`: simulates the scenario and writes its files into `out`.
pub fn run(
    scenario: Option<&Path>,
    out: &Path,
    overrides: Overrides,
    plots: bool,
) -> Result<(), Failure> {
    let started = Instant::now();
    let Overrides {
        rate_hz,
        seed,
        format,
    } = overrides;
    let mut scenario = load_scenario(scenario)?;
    if let Some(f) = format {
        scenario.output.format = f;
    }
    let rate = match rate_hz {
        Some(r) if !(r.is_finite() && r > 0.0 && r <= 100_000.0) => {
            return Err(Failure::Input(format!(
                "--rate-hz {r}: allowed 0 < rate <= 100000"
            )))
        }
        Some(r) => r,
        None => scenario.imu.rate_hz,
    };
    let plan = MotionPlan::new(&scenario)?;
    let seed = seed.unwrap_or(scenario.seed);
    let mut pipeline = Pipeline::new(&scenario, &plan, rate, seed);
    let n = pipeline.sample_count();
    if n == 0 {
        return Err(Failure::Input(format!(
            "{}: the scenario lasts {} s, shorter than one IMU sample interval (1/{rate} s)",
            scenario.origin,
            plan.duration()
        )));
    }

    let mut dir = StagedDir::create(out)?;
    let o = &scenario.output;
    let open = |dir: &mut StagedDir, file: OutputFile, stem: &str, cols: &[&str]| {
        if o.writes(file) {
            Ok::<_, Failure>(Some(TableWriter::create(dir, stem, o.format, cols)?))
        } else {
            Ok(None)
        }
    };
    let mut truth_csv = open(&mut dir, OutputFile::Truth, "truth", &TRUTH_COLUMNS)?;
    let mut imu_csv = open(&mut dir, OutputFile::ImuIdeal, "imu_ideal", &IMU_COLUMNS)?;
    let mut err_csv = open(&mut dir, OutputFile::Imu, "imu", &IMU_COLUMNS)?;
    let mut nav_csv = open(&mut dir, OutputFile::Nav, "nav", &TRUTH_COLUMNS)?;
    let mut errors_csv = open(&mut dir, OutputFile::Errors, "errors", &ERROR_COLUMNS)?;
    // Thinning of the stored series: every `sample_every`-th sample (the IMU files sum the increments
    // over the skipped samples, so they stay exact increment files at the lower rate) and every
    // `update_every`-th update. Statistics (Table 2, final errors) use every sample.
    let sample_every = o.every(rate);
    let update_every = o.every(rate / scenario.nav.config.subsamples as f64);
    let mut sums = (ImuSum::default(), ImuSum::default());
    let (mut k_sample, mut k_update) = (0u64, 0u64);
    let initial = pipeline.initial_truth();
    let nav0 = pipeline.initial_nav();
    if let Some(w) = truth_csv.as_mut() {
        w.row(&truth_row(&initial))?;
    }
    if let Some(w) = nav_csv.as_mut() {
        w.row(&truth_row(&nav0.as_truth()))?;
    }
    if let Some(w) = errors_csv.as_mut() {
        w.row(&error_row(&NavError::new(&nav0, &initial)))?;
    }
    let mut last = initial;
    let mut max_speed = initial.vel.norm();
    let mut hrange = [initial.height, initial.height];
    let times = &scenario.output.times_s;
    let mut table = ErrorTable::new(times, NavError::new(&nav0, &initial));
    let mut last_update = None;
    let mut recorder =
        plots.then(|| Recorder::new(n, n / scenario.nav.config.subsamples as u64, &initial));
    for step in pipeline.by_ref() {
        let step = step.map_err(|e| Failure::Input(format!("{}: {e}", scenario.origin)))?;
        let s = &step.sample;
        k_sample += 1;
        sums.0.add(&s.imu);
        sums.1.add(&step.measured);
        if k_sample % sample_every == 0 {
            if let Some(w) = truth_csv.as_mut() {
                w.row(&truth_row(&s.truth))?;
            }
            if let Some(w) = imu_csv.as_mut() {
                w.row(&sums.0.row())?;
            }
            if let Some(w) = err_csv.as_mut() {
                w.row(&sums.1.row())?;
            }
            sums = (ImuSum::default(), ImuSum::default());
        }
        if let Some(r) = recorder.as_mut() {
            r.sample(&s.truth, &step.measured);
        }
        if let Some(u) = &step.update {
            k_update += 1;
            // The error against the truth only where something uses it.
            let mut error = None;
            let mut err = || *error.get_or_insert_with(|| u.error());
            if let Some(r) = recorder.as_mut() {
                if r.error_due() {
                    r.error(&err());
                }
            }
            if k_update % update_every == 0 {
                if let Some(w) = nav_csv.as_mut() {
                    w.row(&truth_row(&u.nav.as_truth()))?;
                }
                if let Some(w) = errors_csv.as_mut() {
                    w.row(&error_row(&err()))?;
                }
            }
            if table.due(u.nav.t) {
                table.record(u.nav.t, err());
            }
            last_update = Some(*u);
        }
        max_speed = max_speed.max(s.truth.vel.norm());
        hrange = [hrange[0].min(s.truth.height), hrange[1].max(s.truth.height)];
        last = s.truth;
    }
    if let Some(u) = last_update {
        table.last = u.error();
    }
    let (at_times, final_error) = (&table.at, table.last);
    for w in [truth_csv, imu_csv, err_csv, nav_csv, errors_csv]
        .into_iter()
        .flatten()
    {
        w.finish()?;
    }

    let mut files: Vec<String> = OUTPUT_FILES
        .iter()
        .filter(|(_, f)| o.writes(*f))
        .map(|(k, _)| format!("{k}.{}", o.format.name()))
        .chain(std::iter::once("summary.json".to_string()))
        .collect();
    if let Some(r) = recorder {
        files.extend(r.write(&mut dir, &plan, &scenario.name)?);
    }
    let summary = Summary {
        name: scenario.name.clone(),
        scenario: scenario.origin.clone(),
        seed: scenario.seed,
        duration_s: last.t,
        samples: n,
        segments: plan.segments.len(),
        phases: plan.phases.len(),
        imu_rate_hz: rate,
        distance_m: plan.distance(),
        max_speed_mps: max_speed,
        height_range_m: hrange,
        initial: (&initial).into(),
        final_state: (&last).into(),
        nav: NavJson::new(&scenario, rate),
        final_error: ErrorJson::from(&final_error),
        at_times: at_times.iter().map(ErrorJson::from).collect(),
        imu_errors: {
            let (g, a) = pipeline.turn_on_biases();
            ImuErrorsJson {
                preset: scenario.imu.preset.name(),
                preset_source: scenario.imu.preset.source(),
                seed,
                ideal: scenario.imu.errors.is_ideal(),
                turn_on_bias_gyro_dph: g.map(|x| x / DEG_PER_HOUR),
                turn_on_bias_accel_mg: a.map(|x| x / MILLI_G),
            }
        },
        files: files.clone(),
        timeline: plan
            .segments
            .iter()
            .map(|s| SegmentJson {
                number: s.number,
                kind: s.kind,
                label: s.label.clone(),
                t_start_s: s.t_start,
                t_end_s: s.t_end,
                speed_start_mps: s.speed.0,
                speed_end_mps: s.speed.1,
                yaw_start_deg: s.yaw_deg.0,
                yaw_end_deg: s.yaw_deg.1,
                height_start_m: s.height.0,
                height_end_m: s.height.1,
                bank_deg: s.bank_deg,
                distance_m: s.distance_m,
            })
            .collect(),
        wall_s: started.elapsed().as_secs_f64(),
        peak_rss_bytes: crate::resources::peak_rss_bytes(),
    };
    let mut f = dir.file("summary.json")?;
    serde_json::to_writer_pretty(&mut f, &summary).context("writing summary.json")?;
    writeln!(f).context("writing summary.json")?;
    f.flush().context("writing summary.json")?;
    drop(f);
    let shown = dir.path("");
    dir.commit()?;

    let fin = truth_row(&last);
    say!(
        "{} ({}): {} segments, {} s, {} samples at {} Hz, {:.3} km travelled",
        scenario.name,
        scenario.origin,
        plan.segments.len(),
        last.t,
        n,
        rate,
        plan.distance() / 1000.0
    );
    say!(
        "  start {:.6}° {:.6}° {:.2} m  →  end {:.6}° {:.6}° {:.2} m, speed {:.3} m/s, yaw {:.3}°",
        scenario.initial.lat_deg,
        scenario.initial.lon_deg,
        scenario.initial.height_m,
        fin[1],
        fin[2],
        fin[3],
        last.vel.norm(),
        fin[9]
    );
    print_table2(&scenario, at_times, &final_error)?;
    say!(
        "  IMU errors: preset {}{}, seed {seed}",
        scenario.imu.preset.name(),
        if scenario.imu.errors.is_ideal() {
            " (no errors: imu.csv = imu_ideal.csv)"
        } else {
            ""
        }
    );
    say!(
        "  wrote {} in {} ({:.2} s)",
        files.join(", "),
        shown.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Prints the navigation errors at the output times (the paper's Table 2) and at the end.
fn print_table2(scenario: &Scenario, at: &[NavError], last: &NavError) -> Result<(), Failure> {
    let mut cols: Vec<&NavError> = at.iter().collect();
    cols.push(last);
    let head: Vec<String> = at
        .iter()
        .map(|e| format!("{:>12}", format!("{} s", e.t)))
        .chain(std::iter::once(format!(
            "{:>14}",
            format!("end {} s", last.t)
        )))
        .collect();
    say!(
        "  navigation error (nav − truth), {} sub-samples, {} velocity rotation:",
        scenario.nav.config.subsamples,
        match scenario.nav.config.velocity_rotation {
            VelocityRotation::Exact => "exact",
            VelocityRotation::SecondOrder => "second-order",
        }
    );
    say!("  {:<24}{}", "time", head.join(""));
    for (label, f) in ROWS {
        let cells: Vec<String> = cols
            .iter()
            .enumerate()
            .map(|(i, e)| {
                let w = if i + 1 == cols.len() { 14 } else { 12 };
                format!("{:>w$.3e}", f(e))
            })
            .collect();
        say!("  {label:<24}{}", cells.join(""));
    }
    Ok(())
}
