//! `sinsim allan FILE --out DIR`: overlapping Allan deviation of all six channels, the fitted noise terms,
//! `allan.csv`, `allan.json` and the log-log figure `allan.png`.

use crate::Failure;
use anyhow::Context;
use serde::Serialize;
use sinsim::analysis::allan::{at_rounding_level, cluster_sizes, fit, overlapping_adev, AllanFit};
use sinsim::imu::units::{DEG_PER_HOUR, DEG_PER_HOUR_PER_SQRT_HOUR, DEG_PER_SQRT_HOUR, MICRO_G};
use sinsim::io::imu_file::{self, ImuFileFormat, ImuReader};
use sinsim::records::ImuIncrement;
use sinsim::report::files::{CsvWriter, StagedDir};
use sinsim::report::plot::{loglog_png, LogLogPanel};
use std::fs::File;
use std::io::{BufReader, Write};
use std::path::Path;

/// What `--format` of `nav`, `imu` and `allan` says about an IMU file.
pub const FORMAT_HELP: &str = "csv (sinsim's), psins ([wm, vm, t] text), psins-log (the .imu count log), \
kfgins; detected from the content when absent. Older spellings: `own` = csv, `auto` = absent; `psins` \
on a count log reads it as psins-log (with a note).";

/// Opens an IMU file for streaming in the format `--format` names, or the detected one.
pub fn open_imu(path: &Path, format: Option<&str>) -> Result<ImuReader<BufReader<File>>, Failure> {
    let input = |e: sinsim::io::ReadError| Failure::Input(e.to_string());
    let asked = match format {
        None | Some("auto") => None,
        Some(f) => Some(
            ImuFileFormat::parse(f, false).map_err(|m| Failure::Input(format!("--format: {m}")))?,
        ),
    };
    if asked == Some(ImuFileFormat::Psins) {
        // `psins` meant the count log in `imu` and `allan` before the formats were unified.
        let detected = imu_file::open(path, None).ok().map(|r| r.format());
        if detected == Some(ImuFileFormat::PsinsLog) {
            eprintln!(
                "note: {} is a PSINS count log; `--format psins` now means the [wm, vm, t] text, so it \
                 is read as `--format psins-log`",
                path.display()
            );
            return imu_file::open(path, Some(ImuFileFormat::PsinsLog)).map_err(input);
        }
    }
    imu_file::open(path, asked).map_err(input)
}

/// Reads a whole increment file (the Allan deviation needs every sample at once).
pub fn read_increments(path: &Path, format: Option<&str>) -> Result<Vec<ImuIncrement>, Failure> {
    open_imu(path, format)?
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| Failure::Input(e.to_string()))
}

const CHANNELS: [&str; 6] = [
    "gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z",
];

#[derive(Serialize)]
struct ChannelJson {
    /// Why the terms are missing when none can be read from the data.
    #[serde(skip_serializing_if = "Option::is_none")]
    not_identifiable: Option<String>,
    /// Gyros: ARW [°/√h]; accelerometers: VRW [m/s/√h].
    #[serde(skip_serializing_if = "Option::is_none")]
    random_walk_of_increments: Option<f64>,
    /// The same in a noise-density unit: gyros °/h/√Hz, accelerometers µg/√Hz.
    #[serde(skip_serializing_if = "Option::is_none")]
    noise_density: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    white_slope: Option<f64>,
    /// Gyros °/h, accelerometers µg.
    #[serde(skip_serializing_if = "Option::is_none")]
    bias_instability: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    bias_instability_tau_s: Option<f64>,
    /// Gyros °/h/√h, accelerometers µg/√s.
    #[serde(skip_serializing_if = "Option::is_none")]
    rate_random_walk: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rrw_slope: Option<f64>,
    adev_at_1s: Option<f64>,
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

fn channel_json(fit: &AllanFit, gyro: bool, adev1: Option<f64>) -> ChannelJson {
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

pub fn allan(path: &Path, out: &Path, format: Option<&str>) -> Result<(), Failure> {
    let samples = read_increments(path, format)?;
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
        return Err(Failure::Input(format!(
            "{}: {irregular} of {n} intervals differ from the median {tau0} s by more than 1 %; the Allan \
             deviation needs evenly spaced samples",
            path.display()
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
        return Err(Failure::Input(format!(
            "{}: {n} samples are too few for an Allan deviation (need at least 12)",
            path.display()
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
    const ROUNDING_NOTE: &str =
        "the deviation is at the rounding level of the mean rate (below 1e-9 of it): \
                                 the data carry no sensor noise (an ideal IMU?)";

    let mut dir = StagedDir::create(out)?;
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
        file: path.display().to_string(),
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
    let staged = dir.staged_path("allan.png");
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
    dir.commit()?;

    say!(
        "{}: {n} samples at {:.6} s ({:.1} s), {} cluster times from {:.4} s to {:.1} s",
        path.display(),
        tau0,
        n as f64 * tau0,
        taus.len(),
        taus[0],
        taus[taus.len() - 1]
    );
    say!(
        "{:8} {:>14} {:>16} {:>14} {:>10} {:>16}",
        "channel",
        "ARW/VRW",
        "noise density",
        "bias instab.",
        "at τ [s]",
        "rate rand. walk"
    );
    let fmt = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.4e}"));
    for c in 0..6 {
        let j = channel_json(&fits[c], c < 3, None);
        say!(
            "{:8} {:>14} {:>16} {:>14} {:>10} {:>16}",
            CHANNELS[c],
            fmt(j.random_walk_of_increments),
            fmt(j.noise_density),
            fmt(j.bias_instability),
            j.bias_instability_tau_s
                .map_or("—".into(), |t| format!("{t:.3}")),
            fmt(j.rate_random_walk)
        );
    }
    say!("  gyros: ARW °/√h, density °/h/√Hz, B °/h, K °/h/√h; accels: VRW m/s/√h, density µg/√Hz, B µg, K µg/√s");
    say!("  —: not identifiable (no region of the slope it needs; for B, a minimum inside the τ range)");
    for c in (0..6).filter(|c| rounding[*c]) {
        say!("  {}: not identifiable: {ROUNDING_NOTE}", CHANNELS[c]);
    }
    say!(
        "  wrote allan.csv, allan.json, allan.png in {}",
        out.display()
    );
    Ok(())
}
