//! `sinsim fuse`: the GNSS/INS filter (and smoother) on files — an IMU increment file and a GNSS fix
//! file of any supported format, optionally a reference to compare with — with the outputs of a
//! simulated run: `fused.csv`, `fused_errors.csv` (with a reference), `smoothed*.csv`, `summary.json`.

use super::files::{MemoryOutput, StagedDir, TableWriter};
use super::fusion::{draw, final_sensors, Curves};
use super::rows::{
    fused_columns, fused_error_row, fused_row, joined, ERROR_COLUMNS, SIGMA_COLUMNS,
};
use super::{Context, ReportError, Result};
use crate::fusion::{sigma_of, FusedSigma, Fusion, FusionStats, ReceiverModel};
use crate::io::ReadError;
use crate::names::Named;
use crate::records::{GnssFix, ImuIncrement, NavError, NavState, TruthState};
use crate::scenario::{OutputFile, Scenario};
use crate::sim::{FusionTally, Rms};
use serde_json::json;
use std::io::Write;
use std::iter::Peekable;
use std::path::{Path, PathBuf};

/// A stream of records read from a file.
pub type Stream<T> = Box<dyn Iterator<Item = std::result::Result<T, ReadError>>>;

/// What `sinsim fuse` works on.
pub struct FuseInputs {
    /// The IMU increments, in time order.
    pub imu: Stream<ImuIncrement>,
    /// The IMU file's name and format, for the summary.
    pub imu_file: (String, String),
    /// The fixes, in time order.
    pub fixes: Vec<GnssFix>,
    /// The GNSS file's name.
    pub gnss_file: String,
    /// A reference to compare with, in time order, and its name.
    pub truth: Option<(Stream<TruthState>, String)>,
    /// The state at the start of the first IMU interval.
    pub start: NavState,
    /// The settings: `[imu]` (the filter's sensor model), `[nav]`, `[gnss]` (lever arm, latency),
    /// `[fusion]` and `[output]` (thinning, format) of a scenario.
    pub model: Scenario,
    /// Draw `fusion.png`/`.svg` (with a reference).
    pub figures: bool,
}

/// What [`write_fuse`] did.
#[derive(Debug, Clone)]
pub struct FuseReport {
    /// Navigation updates.
    pub updates: u64,
    /// The filter's use of the fixes.
    pub stats: FusionStats,
    /// Fixes in the file within the IMU's time span.
    pub fixes_in_span: u64,
    /// RMS errors against the reference at the stored rows: the filter's, and the smoother's.
    pub rms: Option<(Rms, Option<Rms>)>,
    /// Files written.
    pub files: Vec<String>,
    /// Their directory.
    pub dir: PathBuf,
}

fn read_err(e: ReadError) -> ReportError {
    ReportError::Input(e.to_string())
}

/// Advances `truth` to the row at `t` (within 1 µs), if there is one.
fn truth_at(
    truth: &mut Option<Peekable<Stream<TruthState>>>,
    t: f64,
) -> Result<Option<TruthState>> {
    let Some(it) = truth.as_mut() else {
        return Ok(None);
    };
    loop {
        match it.peek() {
            None => return Ok(None),
            Some(Err(_)) => {
                let e = it.next().expect("peeked").expect_err("peeked an error");
                return Err(read_err(e));
            }
            Some(Ok(s)) if s.t < t - 1e-6 => {
                it.next();
            }
            Some(Ok(s)) if s.t <= t + 1e-6 => return Ok(Some(*s)),
            Some(Ok(_)) => return Ok(None),
        }
    }
}

/// Runs the filter over the inputs and writes the files into `out`; `progress(samples)` every few
/// thousand samples, returning false cancels (nothing is left behind).
pub fn write_fuse(
    inputs: FuseInputs,
    out: &Path,
    progress: &mut dyn FnMut(u64) -> bool,
) -> Result<FuseReport> {
    fuse_into(inputs, StagedDir::create(out)?, progress).map(|(r, _)| r)
}

/// Runs the filter as [`write_fuse`] does, keeping the files in memory (no figures): the tables under
/// their stems (`fused`, `fused_errors`, `smoothed`, …) and `summary.json` as bytes.
pub fn fuse_in_memory(
    inputs: FuseInputs,
    progress: &mut dyn FnMut(u64) -> bool,
) -> Result<(FuseReport, MemoryOutput)> {
    let inputs = FuseInputs {
        figures: false,
        ..inputs
    };
    fuse_into(inputs, StagedDir::memory(), progress)
}

fn fuse_into(
    inputs: FuseInputs,
    mut dir: StagedDir,
    progress: &mut dyn FnMut(u64) -> bool,
) -> Result<(FuseReport, MemoryOutput)> {
    let m = &inputs.model;
    let settings = m.fusion.clone().unwrap_or_default();
    let receiver = m
        .gnss
        .as_ref()
        .map_or(ReceiverModel::white([0.0; 3], 0.0), ReceiverModel::from);
    let (lever, latency) = (receiver.lever_arm_m, receiver.latency_s);
    let mut filter = Fusion::new(
        inputs.start,
        m.nav.config,
        &settings,
        &m.imu.errors,
        &receiver,
        m.seed,
    );
    let mut truth = inputs.truth.map(|(t, _)| t.peekable());
    let has_truth = truth.is_some();
    let format = m.output.format;
    let mut fused_w = TableWriter::create(
        &mut dir,
        OutputFile::Fused.name(),
        format,
        &fused_columns(filter.scale_factors().is_some()),
    )?;
    let error_columns = joined(&ERROR_COLUMNS, &SIGMA_COLUMNS);
    let mut errors_w = has_truth
        .then(|| {
            TableWriter::create(
                &mut dir,
                OutputFile::FusedErrors.name(),
                format,
                &error_columns,
            )
        })
        .transpose()?;
    let mut tally = FusionTally::new(&[]);
    let mut curves = (inputs.figures && has_truth).then(|| (Curves::default(), 1u64, 0u64));
    let mut stored = 0u64;
    let row = |filter: &mut Fusion,
               nav: &NavState,
               truth_row: Option<TruthState>,
               fused_w: &mut TableWriter,
               errors_w: &mut Option<TableWriter>,
               tally: &mut FusionTally,
               curves: &mut Option<(Curves, u64, u64)>,
               stored: &mut u64|
     -> Result<()> {
        fused_w.row(&fused_row(&nav.as_truth(), &filter.estimates()))?;
        if let (Some(tr), Some(w)) = (truth_row, errors_w.as_mut()) {
            let e = NavError::new(nav, &tr);
            let s: FusedSigma = filter.sigma();
            w.row(&fused_error_row(&e, &s))?;
            tally.record(&e, None);
            // 3000 to 6000 points per curve for a file of unknown length: every row until 6000 points,
            // then every other point kept and rows taken at twice the stride, and so on.
            if let Some((c, stride, kept)) = curves.as_mut() {
                if stored.is_multiple_of(*stride) {
                    c.add(&e, &s);
                    *kept += 1;
                    if *kept == 6000 {
                        c.thin();
                        *kept = 3000;
                        *stride *= 2;
                    }
                }
                *stored += 1;
            }
        }
        filter.mark_output(truth_row.unwrap_or_else(|| nav.as_truth()));
        Ok(())
    };
    let t0 = inputs.start.t;
    let first_truth = truth_at(&mut truth, t0)?;
    row(
        &mut filter,
        &inputs.start,
        first_truth,
        &mut fused_w,
        &mut errors_w,
        &mut tally,
        &mut curves,
        &mut stored,
    )?;
    let mut fix = inputs.fixes.iter().filter(|f| f.t > t0 - 1e-9).peekable();
    let (mut samples, mut updates, mut fixes_in_span) = (0u64, 0u64, 0u64);
    let mut every: Option<u64> = None;
    let mut last_t = t0;
    for s in inputs.imu {
        let s = s.map_err(read_err)?;
        samples += 1;
        last_t = s.t;
        while let Some(f) = fix.next_if(|f| f.t <= s.t + 1e-9) {
            filter.add_fix(*f);
            fixes_in_span += 1;
        }
        if let Some(nav) = filter.push(&s) {
            updates += 1;
            let n = *every.get_or_insert_with(|| {
                m.output
                    .every(1.0 / (s.dt * m.nav.config.subsamples as f64))
            });
            if updates.is_multiple_of(n) {
                let tr = truth_at(&mut truth, nav.t)?;
                row(
                    &mut filter,
                    &nav,
                    tr,
                    &mut fused_w,
                    &mut errors_w,
                    &mut tally,
                    &mut curves,
                    &mut stored,
                )?;
            }
        }
        if samples.is_multiple_of(4096) && !progress(samples) {
            return Err(ReportError::Cancelled);
        }
    }
    if updates == 0 {
        return Err(ReportError::Input(format!(
            "{}: fewer IMU samples than one navigation update ({} sub-samples)",
            inputs.imu_file.0, m.nav.config.subsamples
        )));
    }
    fused_w.finish()?;
    let mut files = vec![format!("fused.{}", format.name())];
    if let Some(w) = errors_w {
        w.finish()?;
        files.push(format!("fused_errors.{}", format.name()));
    }
    let stats = filter.stats();
    let estimates = filter.estimates();
    let p = filter.covariance();
    let smoothed = filter.smooth();
    let mut smoothed_tally = FusionTally::new(&[]);
    if settings.smoother {
        let mut sw = TableWriter::create(
            &mut dir,
            OutputFile::Smoothed.name(),
            format,
            &fused_columns(estimates.scale_factors.is_some()),
        )?;
        let mut sew = has_truth
            .then(|| {
                TableWriter::create(
                    &mut dir,
                    OutputFile::SmoothedErrors.name(),
                    format,
                    &error_columns,
                )
            })
            .transpose()?;
        for r in &smoothed {
            sw.row(&fused_row(&r.nav.as_truth(), &r.sensors))?;
            if let Some(w) = sew.as_mut() {
                let e = NavError::new(&r.nav, &r.truth);
                w.row(&fused_error_row(&e, &sigma_of(&r.p, &r.nav)))?;
                smoothed_tally.record(&e, None);
            }
        }
        sw.finish()?;
        files.push(format!("smoothed.{}", format.name()));
        if let Some(w) = sew {
            w.finish()?;
            files.push(format!("smoothed_errors.{}", format.name()));
        }
    }
    if let Some((c, _, _)) = &curves {
        let name = Path::new(&inputs.imu_file.0)
            .file_name()
            .map_or(inputs.imu_file.0.clone(), |n| {
                n.to_string_lossy().into_owned()
            });
        files.extend(draw(&mut dir, &name, c, None, &[])?);
    }
    let rms = tally
        .with_gnss
        .rms()
        .map(|f| (f, smoothed_tally.with_gnss.rms()));
    let rms_json = |r: Option<Rms>| {
        r.map(|r| {
            json!({
                "rows": r.epochs,
                "horizontal_m": r.horizontal_m,
                "vertical_m": r.vertical_m,
                "velocity_mps": r.velocity_mps,
                "attitude_deg": r.attitude.map(f64::to_degrees),
            })
        })
    };
    files.push("summary.json".into());
    let (biases, scales) = final_sensors(&estimates, &p, None);
    let summary = json!({
        "imu": inputs.imu_file.0,
        "format": inputs.imu_file.1,
        "gnss": inputs.gnss_file,
        "start_s": t0,
        "end_s": last_t,
        "samples": samples,
        "updates": updates,
        "fixes_in_span": fixes_in_span,
        "fixes_used": stats.used,
        "fixes_rejected": stats.rejected,
        "gate_overrides": stats.gate_overrides,
        "nis_mean_per_dof": (stats.nis_dof > 0).then(|| stats.nis_sum / stats.nis_dof as f64),
        "lever_arm_m": lever,
        "latency_s": latency,
        "smoother": settings.smoother,
        "rms_filter": rms_json(rms.map(|r| r.0)),
        "rms_smoother": rms_json(rms.and_then(|r| r.1)),
        "final_biases": biases,
        "final_scale_factors": scales,
        "files": files,
    });
    let mut f = dir.file("summary.json")?;
    serde_json::to_writer_pretty(&mut f, &summary).context("writing summary.json")?;
    writeln!(f).context("writing summary.json")?;
    f.flush().context("writing summary.json")?;
    drop(f);
    let shown = dir.path("");
    let memory = dir.take_memory();
    dir.commit()?;
    let report = FuseReport {
        updates,
        stats,
        fixes_in_span,
        rms,
        files,
        dir: shown,
    };
    Ok((report, memory))
}
