//! `sinsim allan`'s outputs: the overlapping Allan deviation of all six channels (`allan.csv`), the noise
//! terms fitted to it (`allan.json`) and the log-log figure (`allan.png`). The command and the Python
//! package write through here.

use super::files::{CsvWriter, MemoryOutput, StagedDir};
use super::plot::{loglog_png, LogLogPanel};
use super::{Context, ReportError, Result};
use crate::analysis::allan::{at_rounding_level, cluster_sizes, fit, overlapping_adev, AllanFit};
use crate::imu::units::{DEG_PER_HOUR, DEG_PER_HOUR_PER_SQRT_HOUR, DEG_PER_SQRT_HOUR, MICRO_G};
use crate::records::ImuIncrement;
use serde::Serialize;
use std::io::Write;

pub const CHANNELS: [&str; 6] = [
    "gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z",
];

#[derive(Serialize)]
pub struct ChannelJson {
    /// Why the terms are missing when none can be read from the data.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub not_identifiable: Option<String>,
    /// Gyros: ARW [°/√h]; accelerometers: VRW [m/s/√h].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub random_walk_of_increments: Option<f64>,
    /// The same in a noise-density unit: gyros °/h/√Hz, accelerometers µg/√Hz.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_density: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub white_slope: Option<f64>,
    /// Gyros °/h, accelerometers µg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bias_instability: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bias_instability_tau_s: Option<f64>,
    /// Gyros °/h/√h, accelerometers µg/√s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rate_random_walk: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rrw_slope: Option<f64>,
    pub adev_at_1s: Option<f64>,
}

#[derive(Serialize)]
struct AllanJson {
    file: String,
    samples: usize,
    interval_s: f64,
    duration_s: f64,
    units: serde_json::Value,
    channels: serde_json::Map<String, serde_json::Value>,
}

/// Gyro rate unit for display: °/h.
const GYRO_DISPLAY: f64 = DEG_PER_HOUR;
/// Accelerometer rate unit for display: µg.
const ACCEL_DISPLAY: f64 = MICRO_G;

pub fn channel_json(fit: &AllanFit, gyro: bool, adev1: Option<f64>) -> ChannelJson {
    let (white_unit, density_unit, rate_unit, rw_unit) = if gyro {
        (
            DEG_PER_SQRT_HOUR,
            DEG_PER_HOUR,
            GYRO_DISPLAY,
            DEG_PER_HOUR_PER_SQRT_HOUR,
        )
    } else {
        (1.0 / 60.0, MICRO_G, ACCEL_DISPLAY, MICRO_G)
    };
    ChannelJson {
        not_identifiable: None,
        random_walk_of_increments: fit.white.map(|w| w.0 / white_unit),
        noise_density: fit.white.map(|w| w.0 / density_unit),
        white_slope: fit.white.map(|w| w.1),
        bias_instability: fit.bias_instability.map(|b| b.0 / rate_unit),
        bias_instability_tau_s: fit.bias_instability.map(|b| b.1),
        rate_random_walk: fit.random_walk.map(|k| k.0 / rw_unit),
        rrw_slope: fit.random_walk.map(|k| k.1),
        adev_at_1s: adev1.map(|a| a / rate_unit),
    }
}

/// What [`write_allan`] computed and wrote.
#[derive(Debug, Clone)]
pub struct AllanReport {
    /// Samples used.
    pub samples: usize,
    /// The sample interval [s].
    pub tau0: f64,
    /// The cluster times [s].
    pub taus: Vec<f64>,
    /// The fitted noise terms per channel (gyro x y z, accelerometer x y z).
    pub fits: Vec<AllanFit>,
    /// Channels at the rounding level of their mean rate (no noise to read).
    pub rounding: [bool; 6],
    /// The files written.
    pub files: Vec<String>,
    /// What a memory output received.
    pub memory: MemoryOutput,
}

/// The note on a channel whose deviation is at the rounding level of its mean rate.
pub const ROUNDING_NOTE: &str =
    "the deviation is at the rounding level of the mean rate (below 1e-9 \
                                 of it): the data carry no sensor noise (an ideal IMU?)";

/// The Allan deviation of `samples` (evenly spaced increments of the file called `name` in messages)
/// into `dir`, committed; `figures` draws allan.png.
pub fn write_allan(
    samples: &[ImuIncrement],
    name: &str,
    mut dir: StagedDir,
    figures: bool,
) -> Result<AllanReport> {
    let n = samples.len();
    // The Allan deviation needs a constant interval; take the median spacing and check the spread.
    let mut dts: Vec<f64> = samples.iter().map(|s| s.dt).collect();
    dts.sort_by(f64::total_cmp);
    let tau0 = dts[n / 2];
    let irregular = samples
        .iter()
        .filter(|s| (s.dt / tau0 - 1.0).abs() > 0.01)
        .count();
    if irregular > n / 100 {
        return Err(ReportError::Input(format!(
            "{}: {irregular} of {n} intervals differ from the median {tau0} s by more than 1 %; the Allan \
             deviation needs evenly spaced samples",
            name
        )));
    }
    // The mean spacing is more exact than any single difference of rounded time stamps, but only when
    // every interval is regular: one jump would stretch it (a 1e6 s jump once made 0.01 s into 38.7 s).
    let tau0 = if irregular == 0 {
        (samples[n - 1].t - samples[0].t) / (n - 1) as f64
    } else {
        tau0
    };
    let ms = cluster_sizes(n, 10);
    if ms.len() < 3 {
        return Err(ReportError::Input(format!(
            "{}: {n} samples are too few for an Allan deviation (need at least 12)",
            name
        )));
    }
    let taus: Vec<f64> = ms.iter().map(|&m| m as f64 * tau0).collect();
    let mut adev: Vec<Vec<f64>> = Vec::with_capacity(6);
    for c in 0..6 {
        let x: Vec<f64> = samples
            .iter()
            .map(|s| {
                if c < 3 {
                    s.dtheta.to_array()[c]
                } else {
                    s.dvel.to_array()[c - 3]
                }
            })
            .collect();
        adev.push(overlapping_adev(&x, tau0, &ms));
    }
    let mut fits: Vec<AllanFit> = adev.iter().map(|a| fit(&taus, a)).collect();
    // A channel whose deviation is at the rounding level of its mean rate carries no sensor noise (ideal
    // data): no term is read from it, and the output says so.
    let mut rounding = [false; 6];
    for c in 0..6 {
        let mean = samples
            .iter()
            .map(|s| {
                let v = if c < 3 {
                    s.dtheta.to_array()[c]
                } else {
                    s.dvel.to_array()[c - 3]
                };
                v / s.dt
            })
            .sum::<f64>()
            / n as f64;
        if adev[c].first().is_none_or(|a| at_rounding_level(*a, mean)) {
            rounding[c] = true;
            fits[c] = AllanFit {
                white: None,
                bias_instability: None,
                random_walk: None,
            };
        }
    }

    let mut csv = CsvWriter::new(
        dir.file("allan.csv")?,
        &[
            "tau_s",
            "gyro_x_radps",
            "gyro_y_radps",
            "gyro_z_radps",
            "accel_x_mps2",
            "accel_y_mps2",
            "accel_z_mps2",
        ],
    )?;
    for (i, t) in taus.iter().enumerate() {
        let mut row = vec![*t];
        row.extend(adev.iter().map(|a| a[i]));
        csv.row(&row)?;
    }
    csv.finish()?;

    let at_1s = |a: &[f64]| {
        taus.iter()
            .position(|t| (t - 1.0).abs() < 1e-9 * t.max(1.0))
            .map(|i| a[i])
    };
    let mut channels = serde_json::Map::new();
    for c in 0..6 {
        let mut j = channel_json(&fits[c], c < 3, at_1s(&adev[c]));
        if rounding[c] {
            j.not_identifiable = Some(ROUNDING_NOTE.into());
        }
        channels.insert(
            CHANNELS[c].into(),
            serde_json::to_value(j).context("allan.json")?,
        );
    }
    let json = AllanJson {
        file: name.to_string(),
        samples: n,
        interval_s: tau0,
        duration_s: n as f64 * tau0,
        units: serde_json::json!({
            "gyro": {"random_walk_of_increments": "deg/sqrt(h) (ARW)", "noise_density": "deg/h/sqrt(Hz)",
                     "bias_instability": "deg/h", "rate_random_walk": "deg/h/sqrt(h)", "adev_at_1s": "deg/h"},
            "accel": {"random_walk_of_increments": "m/s/sqrt(h) (VRW)", "noise_density": "ug/sqrt(Hz)",
                      "bias_instability": "ug", "rate_random_walk": "ug/sqrt(s)", "adev_at_1s": "ug"},
            "allan.csv": "Allan deviation in rad/s (gyros) and m/s^2 (accelerometers)"
        }),
        channels,
    };
    let mut f = dir.file("allan.json")?;
    serde_json::to_writer_pretty(&mut f, &json).context("writing allan.json")?;
    writeln!(f).context("writing allan.json")?;
    f.flush().context("writing allan.json")?;
    drop(f);

    let series = |range: std::ops::Range<usize>, unit: f64| {
        range
            .map(|c| {
                (
                    ["x", "y", "z"][c % 3].to_string(),
                    taus.iter()
                        .zip(&adev[c])
                        .map(|(t, a)| (*t, a / unit))
                        .collect(),
                )
            })
            .collect::<Vec<_>>()
    };
    let mut files = vec!["allan.csv".to_string(), "allan.json".to_string()];
    if !figures || dir.is_memory() {
        let memory = dir.take_memory();
        dir.commit()?;
        return Ok(AllanReport {
            samples: n,
            tau0,
            taus,
            fits,
            rounding,
            files,
            memory,
        });
    }
    files.push("allan.png".into());
    let staged = dir.staged_path("allan.png")?;
    loglog_png(
        &staged,
        &[
            LogLogPanel {
                title: "Gyros: Allan deviation",
                x_label: "cluster time τ [s]",
                y_label: "σ(τ) [°/h]",
                series: series(0..3, GYRO_DISPLAY),
            },
            LogLogPanel {
                title: "Accelerometers: Allan deviation",
                x_label: "cluster time τ [s]",
                y_label: "σ(τ) [µg]",
                series: series(3..6, ACCEL_DISPLAY),
            },
        ],
        1400,
        560,
    )?;
    let memory = dir.take_memory();
    dir.commit()?;
    Ok(AllanReport {
        samples: n,
        tau0,
        taus,
        fits,
        rounding,
        files,
        memory,
    })
}
