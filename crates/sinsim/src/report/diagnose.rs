//! `sinsim diagnose`'s files: `diagnose.json` (the IMU's axes, mounting and clock offset, and with
//! GNSS the fixes' clock offset and lever arm, with the flags that apply them) and `diagnose.png`/`.svg`
//! (the heading rates of both clocks, and the search's cost over the offsets).

use super::files::StagedDir;
use super::plot::{figure, Panel};
use super::{Context, Result};
use crate::analysis::diagnose::{GnssDiagnosis, ImuDiagnosis};
use crate::names::shown_number;
use serde_json::json;
use std::io::Write;
use std::path::Path;

/// What was diagnosed, for the files.
pub struct DiagnoseInputs<'a> {
    /// The IMU file and its format.
    pub imu_file: (&'a str, &'a str),
    /// The reference file.
    pub reference: &'a str,
    /// The GNSS file, when given.
    pub gnss_file: Option<&'a str>,
    /// Draw the figure.
    pub figures: bool,
}

/// The command-line flags that apply a diagnosis: `--imu-axes`, `--imu-time-offset-s`, `--mount`,
/// `--gyro-bias`, `--accel-bias` (nav and fuse take them all; align, imu and allan the first two), with
/// GNSS `--gnss-time-offset-s` and `--lever-arm-m` (fuse).
pub fn flags(imu: &ImuDiagnosis, gnss: Option<&GnssDiagnosis>) -> String {
    let mut f = format!(
        "--imu-axes {} --imu-time-offset-s {:.4}",
        imu.axes, imu.time_offset_s
    );
    let m = imu.mounting_rad;
    f += &format!(" --mount {:.5},{:.5},{:.5}", m[0], m[1], m[2]);
    let (g, a) = (imu.gyro_bias_radps, imu.accel_bias_mps2);
    f += &format!(
        " --gyro-bias {:.3e},{:.3e},{:.3e} --accel-bias {:.4},{:.4},{:.4}",
        g[0], g[1], g[2], a[0], a[1], a[2]
    );
    if let Some(g) = gnss {
        let l = g.lever_arm_m;
        f += &format!(
            " --gnss-time-offset-s {:.4} --lever-arm-m {:.3},{:.3},{:.3}",
            g.time_offset_s, l[0], l[1], l[2]
        );
    }
    f
}

/// The `diagnose.json` object.
pub fn diagnose_json(
    imu: &ImuDiagnosis,
    gnss: Option<&GnssDiagnosis>,
    inputs: &DiagnoseInputs,
) -> serde_json::Value {
    json!({
        "imu": inputs.imu_file.0,
        "format": inputs.imu_file.1,
        "reference": inputs.reference,
        "imu_axes": imu.axes.to_string(),
        "axes_correlation": imu.rate_correlation,
        "force_correlation": imu.force_correlation,
        "mounting_deg": imu.mounting_rad.map(f64::to_degrees),
        "mounting_rad": imu.mounting_rad,
        "gyro_bias_radps": imu.gyro_bias_radps,
        "gyro_bias_dph": imu.gyro_bias_radps.map(|x| x.to_degrees() * 3600.0),
        "accel_bias_mps2": imu.accel_bias_mps2,
        "imu_time_offset_s": imu.time_offset_s,
        "imu_time_offset_sigma_s": imu.time_offset_sigma_s,
        "heading_residual_rms_deg": imu.residual_rms_rad.to_degrees(),
        "intervals": imu.intervals,
        "gnss": gnss.map(|g| json!({
            "file": inputs.gnss_file,
            "time_offset_s": g.time_offset_s,
            "time_offset_sigma_s": g.time_offset_sigma_s,
            "lever_arm_m": g.lever_arm_m,
            "lever_arm_sigma_m": g.lever_arm_sigma_m,
            "residual_rms_m": g.residual_rms_m,
            "fixes": g.fixes,
            "independent_fixes": g.independent_fixes,
            "offset_lever_arm_correlation": g.trade_off,
        })),
        "flags": flags(imu, gnss),
    })
}

/// Writes `diagnose.json` (and the figure) into `out`; returns the files written.
pub fn write_diagnose(
    imu: &ImuDiagnosis,
    gnss: Option<&GnssDiagnosis>,
    inputs: &DiagnoseInputs,
    out: &Path,
) -> Result<Vec<String>> {
    let mut dir = StagedDir::create(out)?;
    let mut files = vec!["diagnose.json".to_string()];
    if inputs.figures {
        let png = dir.staged_path("diagnose.png")?;
        let svg = dir.staged_path("diagnose.svg")?;
        let name = Path::new(inputs.imu_file.0)
            .file_name()
            .map_or(inputs.imu_file.0.to_string(), |n| {
                n.to_string_lossy().into_owned()
            });
        figure(
            &png,
            &svg,
            &format!(
                "{name}: axes {}, reference time = IMU time {} {} s",
                imu.axes,
                if imu.time_offset_s < 0.0 { "−" } else { "+" },
                shown_number((imu.time_offset_s.abs() * 1e4).round() / 1e4)
            ),
            &panels(imu, gnss),
            2,
            (1400, 1000),
        )?;
        files.extend(["diagnose.png".to_string(), "diagnose.svg".to_string()]);
    }
    let mut j = diagnose_json(imu, gnss, inputs);
    j["files"] = json!(files);
    let mut f = dir.file("diagnose.json")?;
    serde_json::to_writer_pretty(&mut f, &j).context("writing diagnose.json")?;
    writeln!(f).context("writing diagnose.json")?;
    f.flush().context("writing diagnose.json")?;
    drop(f);
    dir.commit()?;
    Ok(files)
}

fn panels(imu: &ImuDiagnosis, gnss: Option<&GnssDiagnosis>) -> Vec<Panel> {
    let panel = Panel::lines;
    let deg = |x: f64| x.to_degrees();
    let rates = panel(
        "heading rate about the vertical, on the reference's clock",
        "time [s]",
        "rate [°/s]",
        vec![
            (
                "reference".into(),
                imu.heading_rates.iter().map(|r| (r.0, deg(r.1))).collect(),
            ),
            (
                format!("IMU, its time {:+.3} s", imu.time_offset_s),
                imu.heading_rates.iter().map(|r| (r.0, deg(r.2))).collect(),
            ),
        ],
    );
    let unshifted = panel(
        "RMS heading-change difference over the clock offsets tried",
        "offset added to the IMU's times [s]",
        "RMS difference per interval [°]",
        vec![(
            "reference − IMU".into(),
            imu.cost.iter().map(|(t, c)| (*t, deg(c.sqrt()))).collect(),
        )],
    );
    let near: Vec<(f64, f64)> = imu
        .cost
        .iter()
        .filter(|(t, _)| (t - imu.time_offset_s).abs() <= 2.0)
        .map(|(t, c)| (*t, deg(c.sqrt())))
        .collect();
    let mut zoom = panel(
        "the same within 2 s of the offset found",
        "offset added to the IMU's times [s]",
        "RMS difference per interval [°]",
        vec![("reference − IMU".into(), near)],
    );
    zoom.markers = vec![imu.time_offset_s];
    let mut out = vec![rates, unshifted, zoom];
    if let Some(g) = gnss {
        let mut p = panel(
            "GNSS: RMS fix − reference (lever arm fitted) over the fixes' clock offsets",
            "offset added to the fixes' times [s]",
            "RMS residual [m]",
            vec![(
                "fix − reference − C·L".into(),
                g.cost.iter().map(|(t, c)| (*t, c.sqrt())).collect(),
            )],
        );
        p.markers = vec![g.time_offset_s];
        out.push(p);
    }
    out
}
