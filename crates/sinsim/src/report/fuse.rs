//! `sinsim fuse`: the GNSS/INS filter (and smoother) on files — an IMU file and a GNSS fix file of any
//! supported format, optionally a reference to compare with — with the outputs of a simulated run:
//! `fused.csv`, `fused_errors.csv` (with a reference), `smoothed*.csv`, `summary.json`.
//!
//! Real files disagree in ways a simulation never does, and each disagreement is said, not absorbed:
//! the reference is interpolated to every stored row inside its span (and compared nowhere else), the
//! start is where the data allow it (the first IMU sample inside the reference's span, or the end of an
//! in-motion alignment), outages apply to the fixes read, and the filter's own integrity figures go
//! into the summary with a warning where they show it lost track.

use super::files::{MemoryOutput, StagedDir, TableWriter};
use super::fuse_start::{find_start, Samples};
use super::fusion::{draw, final_sensors, Curves};
use super::rows::{
    fused_columns, fused_error_row, fused_row, joined, ERROR_COLUMNS, SIGMA_COLUMNS,
};
use super::{Context, ReportError, Result};
use crate::align::InMotionSettings;
use crate::fusion::{sigma_of, FusedSigma, Fusion, FusionStats, Integrity, ReceiverModel};
use crate::io::imu_file::{Bridged, ImuSource};
use crate::io::reference::{Parts, ReferenceTrack};
use crate::io::ReadError;
use crate::names::{shown_number, Named};
use crate::records::{GnssFix, NavError, NavState, TruthState};
use crate::scenario::{OutputFile, Scenario};
use crate::sim::{FusionTally, OutageDrift, Rms};
use serde_json::json;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A stream of records read from a file.
pub type Stream<T> = Box<dyn Iterator<Item = std::result::Result<T, ReadError>>>;

/// A reference trajectory to compare with: its rows in time order, which parts it gives, its name.
pub struct Reference {
    /// The rows.
    pub rows: Stream<TruthState>,
    /// What it gives besides the position.
    pub parts: Parts,
    /// Its name, for messages.
    pub name: String,
}

/// Where the filter starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FuseStart {
    /// This state (the vehicle's; the mounting rotation is applied) at its time: the samples that end
    /// after it are navigated.
    State(NavState),
    /// The reference, at the first IMU sample boundary inside its span.
    Reference,
    /// An in-motion alignment on the fixes ([`align::in_motion`]); navigation starts at its end.
    Align(InMotionSettings),
}

/// The IMU file's name and how it was read, for the summary.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuFileInfo {
    /// The file.
    pub name: String,
    /// The format actually used.
    pub format: String,
    /// The axes its x, y, z were read in (`right,forward,up` style).
    pub axes: String,
    /// The offset added to its times [s].
    pub time_offset_s: f64,
}

/// What `sinsim fuse` works on.
pub struct FuseInputs {
    /// The IMU increments, in time order.
    pub imu: Box<dyn ImuSource>,
    /// The IMU file, for the summary.
    pub imu_file: ImuFileInfo,
    /// The fixes, in time order.
    pub fixes: Vec<GnssFix>,
    /// The GNSS file's name.
    pub gnss_file: String,
    /// Outages to apply to the fixes besides the model's `[gnss] outages` ([start, end] [s]): fixes
    /// strictly inside are not used.
    pub outages: Vec<[f64; 2]>,
    /// A reference to compare with.
    pub truth: Option<Reference>,
    /// Where the filter starts.
    pub start: FuseStart,
    /// The IMU's mounting rotation in the reference's body, C^ref_imu = exp([μ×]), as the rotation
    /// vector μ [rad] (`None`: aligned).
    pub mount: Option<[f64; 3]>,
    /// Gyro [rad/s] and accelerometer [m/s²] biases to remove from every sample, body axes.
    pub remove_bias: ([f64; 3], [f64; 3]),
    /// The settings: `[imu]` (the filter's sensor model), `[nav]`, `[gnss]` (lever arm, latency,
    /// outages), `[fusion]` and `[output]` (thinning, format) of a scenario.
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
    /// Fixes in the file within the IMU's time span (after the start).
    pub fixes_in_span: u64,
    /// Of them, inside outages (not used).
    pub fixes_in_outages: u64,
    /// The outages applied.
    pub outages: Vec<[f64; 2]>,
    /// The filter's drift in each outage it reached (with a reference).
    pub drifts: Vec<OutageDrift>,
    /// Where navigation started [s], and how.
    pub start: (f64, String),
    /// Stored rows compared with the reference: the filter's and the smoother's.
    pub compared: (u64, u64),
    /// RMS errors against the reference at the compared rows (over at least 2 of them): the filter's,
    /// and the smoother's.
    pub rms: Option<(Rms, Option<Rms>)>,
    /// The filter's integrity figures.
    pub integrity: Integrity,
    /// Gaps bridged in the IMU file.
    pub bridged: Bridged,
    /// What the front end should print as `warning:` lines.
    pub warnings: Vec<String>,
    /// What it should print as notes.
    pub notes: Vec<String>,
    /// Files written.
    pub files: Vec<String>,
    /// Their directory.
    pub dir: PathBuf,
}

fn read_err(e: ReadError) -> ReportError {
    ReportError::Input(e.to_string())
}

/// The union of two outage lists, merged where they overlap, in time order.
fn merged_outages(a: &[[f64; 2]], b: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut all: Vec<[f64; 2]> = a.iter().chain(b).copied().collect();
    all.sort_by(|x, y| x[0].total_cmp(&y[0]));
    let mut out: Vec<[f64; 2]> = Vec::new();
    for o in all {
        match out.last_mut() {
            Some(last) if o[0] <= last[1] => last[1] = last[1].max(o[1]),
            _ => out.push(o),
        }
    }
    out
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

/// The error columns of a reference that gives `parts` (and the σ columns), with a mask over
/// [`ERROR_COLUMNS`] + [`SIGMA_COLUMNS`].
fn error_columns(parts: Parts) -> (Vec<&'static str>, Vec<bool>) {
    let keep = |c: &str| {
        (parts.attitude || !(c.starts_with("att_") || c.starts_with("phi_")))
            && (parts.velocity || !c.starts_with("vel_"))
    };
    let all = joined(&ERROR_COLUMNS, &SIGMA_COLUMNS);
    let mask: Vec<bool> = all
        .iter()
        .map(|c| c.starts_with("sigma_") || keep(c))
        .collect();
    let cols = all
        .iter()
        .zip(&mask)
        .filter(|(_, k)| **k)
        .map(|(c, _)| *c)
        .collect();
    (cols, mask)
}

fn masked(row: Vec<f64>, mask: &[bool]) -> Vec<f64> {
    row.into_iter()
        .zip(mask)
        .filter(|(_, k)| **k)
        .map(|(v, _)| v)
        .collect()
}

fn fuse_into(
    inputs: FuseInputs,
    mut dir: StagedDir,
    progress: &mut dyn FnMut(u64) -> bool,
) -> Result<(FuseReport, MemoryOutput)> {
    let m = &inputs.model;
    let mount = inputs
        .mount
        .map(|v| crate::attitude::rotation_vector_to_quaternion(&nalgebra::Vector3::from(v)));
    let settings = m.fusion.clone().unwrap_or_default();
    let receiver = m
        .gnss
        .as_ref()
        .map_or(ReceiverModel::white([0.0; 3], 0.0), ReceiverModel::from);
    let (lever, latency) = (receiver.lever_arm_m, receiver.latency_s);
    let mut warnings = Vec::new();
    let mut notes = Vec::new();
    for (i, [a, b]) in inputs.outages.iter().enumerate() {
        if !(a.is_finite() && b.is_finite() && a < b) {
            return Err(ReportError::Input(format!(
                "outage {} = [{a}, {b}]; allowed: finite times, start before end",
                i + 1
            )));
        }
    }
    let model_outages = m.gnss.as_ref().map_or(Vec::new(), |g| g.outages.clone());
    let outages = merged_outages(&model_outages, &inputs.outages);
    let mut samples = Samples {
        source: inputs.imu,
        next: None,
    };
    let (reference_name, parts) = inputs
        .truth
        .as_ref()
        .map_or((String::new(), None), |r| (r.name.clone(), Some(r.parts)));
    let mut track = inputs.truth.map(|r| ReferenceTrack::new(r.rows, r.parts));
    let start = find_start(
        inputs.start,
        &mut samples,
        &mut track,
        &reference_name,
        &inputs.fixes,
        m,
        mount,
        &mut notes,
    )?;
    let t0 = start.nav.t;
    let mut filter = match start.aligned_sigma {
        None => Fusion::new(
            start.nav,
            m.nav.config,
            &settings,
            &m.imu.errors,
            &receiver,
            m.seed,
        ),
        Some(sigma) => Fusion::aligned(
            start.nav,
            sigma,
            m.nav.config,
            &settings,
            &m.imu.errors,
            &receiver,
            m.seed,
        ),
    };
    let unmount = |mut n: NavState| {
        if let Some(q) = mount {
            n.q *= q.inverse();
        }
        n
    };
    let format = m.output.format;
    let mut fused_w = TableWriter::create(
        &mut dir,
        OutputFile::Fused.name(),
        format,
        &fused_columns(filter.scale_factors().is_some()),
    )?;
    let (error_cols, mask) = error_columns(parts.unwrap_or(Parts {
        velocity: true,
        attitude: true,
    }));
    let with_attitude = parts.is_some_and(|p| p.attitude);
    let mut errors_w = parts
        .map(|_| {
            TableWriter::create(
                &mut dir,
                OutputFile::FusedErrors.name(),
                format,
                &error_cols,
            )
        })
        .transpose()?;
    let mut tally = FusionTally::new(&[]);
    let mut outage_tally = FusionTally::new(&outages);
    let mut curves = (inputs.figures && parts.is_some()).then(|| (Curves::default(), 1u64, 0u64));
    let mut stored = 0u64;
    // Whether each stored row (each smoother epoch marked) had a reference.
    let mut had_reference: Vec<bool> = Vec::new();
    let mut compared = 0u64;
    let mut row = |filter: &mut Fusion,
                   nav: &NavState,
                   track: &mut Option<ReferenceTrack<Stream<TruthState>>>|
     -> Result<()> {
        fused_w.row(&fused_row(&nav.as_truth(), &filter.estimates()))?;
        let truth_row = match track.as_mut() {
            Some(t) => t.at(nav.t).map_err(read_err)?,
            None => None,
        };
        if let (Some(tr), Some(w)) = (truth_row, errors_w.as_mut()) {
            let e = NavError::new(&unmount(*nav), &tr);
            let s: FusedSigma = filter.sigma();
            w.row(&masked(fused_error_row(&e, &s), &mask))?;
            tally.record(&e, None);
            outage_tally.record(&e, Some(s.horizontal()));
            compared += 1;
            // 3000 to 6000 points per curve for a file of unknown length: every row until 6000 points,
            // then every other point kept and rows taken at twice the stride, and so on.
            if let Some((c, stride, kept)) = curves.as_mut() {
                if stored.is_multiple_of(*stride) {
                    c.add_parts(&e, &s, with_attitude);
                    *kept += 1;
                    if *kept == 6000 {
                        c.thin();
                        *kept = 3000;
                        *stride *= 2;
                    }
                }
                stored += 1;
            }
        }
        had_reference.push(truth_row.is_some());
        filter.mark_output(truth_row.unwrap_or_else(|| nav.as_truth()));
        Ok(())
    };
    // The filter's own start: with `draw_initial_error` it is off the given state by its drawn error.
    let first = *filter.state();
    row(&mut filter, &first, &mut track)?;
    let in_outage = |t: f64| outages.iter().any(|[a, b]| t > *a && t < *b);
    let mut fix = inputs.fixes.iter().filter(|f| f.t > t0 - 1e-9).peekable();
    let (mut count, mut updates, mut fixes_in_span, mut fixes_in_outages) =
        (0u64, 0u64, 0u64, 0u64);
    let mut every: Option<u64> = None;
    let mut last_t = t0;
    let (bg, ba) = inputs.remove_bias;
    let (bg, ba) = (
        crate::frames::BodyVec::from_array(bg),
        crate::frames::BodyVec::from_array(ba),
    );
    while let Some(mut s) = samples.take()? {
        count += 1;
        last_t = s.t;
        s.dtheta -= bg * s.dt;
        s.dvel -= ba * s.dt;
        while let Some(f) = fix.next_if(|f| f.t <= s.t + 1e-9) {
            fixes_in_span += 1;
            if in_outage(f.t) {
                fixes_in_outages += 1;
            } else {
                filter.add_fix(*f);
            }
        }
        if let Some(nav) = filter.push(&s) {
            updates += 1;
            let n = *every.get_or_insert_with(|| {
                m.output
                    .every(1.0 / (s.dt * m.nav.config.subsamples as f64))
            });
            if updates.is_multiple_of(n) {
                row(&mut filter, &nav, &mut track)?;
            }
        }
        if count.is_multiple_of(4096) && !progress(count) {
            return Err(ReportError::Cancelled);
        }
    }
    // Once more at the end: a cancel that came while the last read waited.
    if !progress(count) {
        return Err(ReportError::Cancelled);
    }
    if updates == 0 {
        return Err(ReportError::Input(format!(
            "{}: fewer IMU samples after the start ({} s) than one navigation update ({} sub-samples)",
            inputs.imu_file.name,
            shown_number(t0),
            m.nav.config.subsamples
        )));
    }
    let bridged = samples.source.bridged();
    if let Some(w) = bridged.warning(&inputs.imu_file.name) {
        warnings.push(w);
    }
    for [a, b] in &outages {
        if *a >= last_t || *b <= t0 {
            warnings.push(format!(
                "the outage [{}, {}] s lies outside the run ({} to {} s): it removes no fix",
                shown_number(*a),
                shown_number(*b),
                shown_number(t0),
                shown_number(last_t)
            ));
        }
    }
    fused_w.finish()?;
    let mut files = vec![format!("fused.{}", format.name())];
    if let Some(w) = errors_w {
        w.finish()?;
        files.push(format!("fused_errors.{}", format.name()));
    }
    let stats = filter.stats();
    let integrity = Integrity::of(&stats);
    warnings.extend(integrity.warnings.iter().cloned());
    let estimates = filter.estimates();
    let p = filter.covariance();
    let smoothed = filter.smooth();
    let mut smoothed_tally = FusionTally::new(&[]);
    let mut smoothed_compared = 0u64;
    let mut smoother_curves = curves.as_ref().map(|_| Curves::default());
    if settings.smoother {
        debug_assert_eq!(smoothed.len(), had_reference.len());
        let mut sw = TableWriter::create(
            &mut dir,
            OutputFile::Smoothed.name(),
            format,
            &fused_columns(estimates.scale_factors.is_some()),
        )?;
        let mut sew = parts
            .map(|_| {
                TableWriter::create(
                    &mut dir,
                    OutputFile::SmoothedErrors.name(),
                    format,
                    &error_cols,
                )
            })
            .transpose()?;
        let compared_rows = had_reference.iter().filter(|h| **h).count() as u64;
        let stride = (compared_rows / 6000).max(1);
        for (r, has) in smoothed.iter().zip(&had_reference) {
            sw.row(&fused_row(&r.nav.as_truth(), &r.sensors))?;
            if let (Some(w), true) = (sew.as_mut(), *has) {
                let e = NavError::new(&unmount(r.nav), &r.truth);
                let s = sigma_of(&r.p, &r.nav);
                w.row(&masked(fused_error_row(&e, &s), &mask))?;
                smoothed_tally.record(&e, None);
                if let Some(c) = smoother_curves.as_mut() {
                    if smoothed_compared.is_multiple_of(stride) {
                        c.add_parts(&e, &s, with_attitude);
                    }
                }
                smoothed_compared += 1;
            }
        }
        sw.finish()?;
        files.push(format!("smoothed.{}", format.name()));
        if let Some(w) = sew {
            w.finish()?;
            files.push(format!("smoothed_errors.{}", format.name()));
        }
    }
    if let Some(p) = parts {
        if compared < 2 {
            warnings.push(format!(
                "the reference {reference_name} overlaps the solution ({} to {} s) at {compared} stored row{}: \
                 no errors computed (a clock offset between the files? --imu-time-offset-s)",
                shown_number(t0),
                shown_number(last_t),
                if compared == 1 { "" } else { "s" }
            ));
        }
        if !(p.velocity && p.attitude) {
            notes.push(format!(
                "the reference gives no {}: those errors are not computed",
                match (p.velocity, p.attitude) {
                    (false, false) => "velocity and attitude",
                    (true, false) => "attitude",
                    _ => "velocity",
                }
            ));
        }
    }
    if let Some((c, _, _)) = curves.as_ref().filter(|_| compared >= 2) {
        let name = Path::new(&inputs.imu_file.name)
            .file_name()
            .map_or(inputs.imu_file.name.clone(), |n| {
                n.to_string_lossy().into_owned()
            });
        let s = smoother_curves.as_ref().filter(|_| smoothed_compared >= 2);
        files.extend(draw(&mut dir, &name, c, s, &outages)?);
    }
    let rms = (compared >= 2)
        .then(|| tally.with_gnss.rms())
        .flatten()
        .map(|f| {
            (
                f,
                (smoothed_compared >= 2)
                    .then(|| smoothed_tally.with_gnss.rms())
                    .flatten(),
            )
        });
    let rms_json = |r: Option<Rms>| {
        r.map(|r| {
            json!({
                "rows": r.epochs,
                "horizontal_m": r.horizontal_m,
                "vertical_m": r.vertical_m,
                "velocity_mps": parts.is_some_and(|p| p.velocity).then_some(r.velocity_mps),
                "attitude_deg": with_attitude.then(|| r.attitude.map(f64::to_degrees)),
            })
        })
    };
    files.push("summary.json".into());
    let (biases, scales) = final_sensors(&estimates, &p, None);
    let drifts = outage_tally.drifts.clone();
    let summary = json!({
        "imu": inputs.imu_file.name,
        "format": inputs.imu_file.format,
        "imu_axes": inputs.imu_file.axes,
        "imu_time_offset_s": inputs.imu_file.time_offset_s,
        "imu_gaps_bridged": bridged.gaps,
        "imu_samples_bridged": bridged.samples,
        "gnss": inputs.gnss_file,
        "reference": (!reference_name.is_empty()).then_some(&reference_name),
        "start": start.how,
        "alignment": start.alignment,
        "start_s": t0,
        "end_s": last_t,
        "samples": count,
        "updates": updates,
        "fixes_in_span": fixes_in_span,
        "fixes_in_outages": fixes_in_outages,
        "outages": outages,
        "fixes_used": stats.used,
        "fixes_rejected": stats.rejected,
        "gate_overrides": stats.gate_overrides,
        "nis_mean_per_dof": integrity.nis_per_dof,
        "integrity": integrity.json(),
        "lever_arm_m": lever,
        "latency_s": latency,
        "gyro_bias_removed_radps": inputs.remove_bias.0,
        "accel_bias_removed_mps2": inputs.remove_bias.1,
        "smoother": settings.smoother,
        "rows_compared": parts.map(|_| compared),
        "rows_compared_smoother": (parts.is_some() && settings.smoother).then_some(smoothed_compared),
        "rms_filter": rms_json(rms.map(|r| r.0)),
        "rms_smoother": rms_json(rms.and_then(|r| r.1)),
        "outage_drift": drifts.iter().map(|d| json!({
            "start_s": d.start_s,
            "end_s": d.end_s,
            "max_horizontal_m": d.max_horizontal_m,
            "end_horizontal_m": d.end_horizontal_m,
            "end_sigma_horizontal_m": d.end_sigma_horizontal_m,
        })).collect::<Vec<_>>(),
        "final_biases": biases,
        "final_scale_factors": scales,
        "warnings": warnings,
        "notes": notes,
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
        fixes_in_outages,
        outages,
        drifts,
        start: (t0, start.how),
        compared: (compared, smoothed_compared),
        rms,
        integrity,
        bridged,
        warnings,
        notes,
        files,
        dir: shown,
    };
    Ok((report, memory))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outages_merge() {
        assert_eq!(
            merged_outages(&[[10.0, 20.0], [50.0, 60.0]], &[[15.0, 30.0], [40.0, 45.0]]),
            vec![[10.0, 30.0], [40.0, 45.0], [50.0, 60.0]]
        );
    }

    #[test]
    fn columns_of_a_partial_reference() {
        let (c, mask) = error_columns(Parts {
            velocity: false,
            attitude: false,
        });
        assert!(c.contains(&"pos_E_m") && c.contains(&"sigma_att_yaw_deg"));
        assert!(!c
            .iter()
            .any(|c| c.starts_with("att_") || c.starts_with("vel_")));
        assert_eq!(mask.iter().filter(|k| **k).count(), c.len());
    }
}
