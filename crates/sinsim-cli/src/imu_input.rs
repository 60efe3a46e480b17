//! The IMU file options every command shares (`--format`, `--imu-axes`, `--imu-time-offset-s`) and the
//! one way to open an IMU file with them.

use crate::Failure;
use sinsim::axes::SensorAxes;
use sinsim::io::imu_file::{self, Bridged, ImuFileFormat, ImuReader};
use sinsim::records::ImuIncrement;
use std::fs::File;
use std::io::BufReader;
use std::path::Path;

/// What `--format` says about an IMU file.
pub const FORMAT_HELP: &str = "csv (sinsim's increments), psins ([wm, vm, t] increment text), psins-log \
(the .imu count log), kfgins (t, Δθ, Δv; forward-right-down), navego (t, specific force, angular rate; \
forward-right-down). Detected from the content when absent; where two formats could read the file, it \
is refused with their names. Older spellings: `own` = csv, `auto` = absent; `psins` on a count log reads \
it as psins-log (with a note).";

/// The largest clock offset taken [s]: a day and a half covers any two clocks of a run that started the
/// same day; more is a typo or a time in other units.
const MAX_OFFSET_S: f64 = 1.3e5;

/// How to read an IMU file.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct ImuOptions {
    /// The IMU file's format.
    #[arg(long, long_help = FORMAT_HELP)]
    pub format: Option<String>,
    /// Where the file's x, y and z axes point on the vehicle: three of right, left, forward, backward,
    /// up, down (e.g. `right,backward,down`; `sinsim diagnose` finds them). Default: the format's own
    /// (right,forward,up; forward,right,down for kfgins and navego).
    #[arg(long, value_name = "X,Y,Z")]
    pub imu_axes: Option<String>,
    /// Seconds to add to every IMU time to get the time of the same instant on the reference's and the
    /// GNSS's clock (`sinsim diagnose` measures it).
    #[arg(long, allow_hyphen_values = true, value_name = "S")]
    pub imu_time_offset_s: Option<f64>,
}

impl ImuOptions {
    /// The axes `--imu-axes` gives, checked.
    pub fn axes(&self) -> Result<Option<SensorAxes>, Failure> {
        self.imu_axes
            .as_deref()
            .map(|s| SensorAxes::parse(s).map_err(|m| Failure::Input(format!("--imu-axes {m}"))))
            .transpose()
    }

    /// The offset `--imu-time-offset-s` gives, checked.
    pub fn time_offset(&self) -> Result<f64, Failure> {
        match self.imu_time_offset_s {
            None => Ok(0.0),
            Some(x) if x.is_finite() && x.abs() <= MAX_OFFSET_S => Ok(x),
            Some(x) => Err(Failure::Input(format!(
                "--imu-time-offset-s {x}: allowed: a finite number of seconds within ±{MAX_OFFSET_S}"
            ))),
        }
    }

    /// Opens `path` for streaming in the format `--format` names (or the detected one), with its axes
    /// and clock as the options say.
    pub fn open(&self, path: &Path) -> Result<ImuReader<BufReader<File>>, Failure> {
        let input = |e: sinsim::io::ReadError| Failure::Input(e.to_string());
        let axes = self.axes()?;
        let offset = self.time_offset()?;
        let asked = match self.format.as_deref() {
            None | Some("auto") => None,
            Some(f) => Some(
                ImuFileFormat::parse(f, false)
                    .map_err(|m| Failure::Input(format!("--format: {m}")))?,
            ),
        };
        let mut reader = None;
        if asked == Some(ImuFileFormat::Psins) {
            // `psins` meant the count log in `imu` and `allan` before the formats were unified.
            let detected = imu_file::open(path, None).ok().map(|r| r.format());
            if detected == Some(ImuFileFormat::PsinsLog) {
                eprintln!(
                    "note: {} is a PSINS count log; `--format psins` now means the [wm, vm, t] text, so it \
                     is read as `--format psins-log`",
                    path.display()
                );
                reader = Some(imu_file::open(path, Some(ImuFileFormat::PsinsLog)).map_err(input)?);
            }
        }
        let reader = match reader {
            Some(r) => r,
            None => imu_file::open(path, asked).map_err(input)?,
        };
        let reader = match axes {
            Some(a) => reader.with_axes(a),
            None => reader,
        };
        Ok(reader.with_time_offset(offset))
    }

    /// Reads a whole file (the Allan deviation needs every sample at once), printing a warning for the
    /// gaps bridged.
    pub fn read_all(&self, path: &Path) -> Result<Vec<ImuIncrement>, Failure> {
        let mut reader = self.open(path)?;
        let samples = reader
            .by_ref()
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| Failure::Input(e.to_string()))?;
        warn_gaps(&reader.bridged(), path);
        Ok(samples)
    }
}

/// The `warning:` line for the gaps a reader bridged, if any.
pub fn warn_gaps(b: &Bridged, path: &Path) {
    if let Some(w) = b.warning(&path.display().to_string()) {
        eprintln!("warning: {w}");
    }
}

/// The corrections `nav` and `fuse` apply to a file's increments: biases to remove and the IMU's
/// mounting in the reference's body.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct Corrections {
    /// Gyro bias to remove, x,y,z [rad/s] (in the axes after --imu-axes).
    #[arg(long, allow_hyphen_values = true)]
    pub gyro_bias: Option<String>,
    /// Accelerometer bias to remove, x,y,z [m/s²].
    #[arg(long, allow_hyphen_values = true)]
    pub accel_bias: Option<String>,
    /// Mounting rotation vector of the IMU in the reference's body frame, x,y,z [rad]
    /// (C^ref_imu = exp([μ×])): applied to the initial state, taken out before comparing.
    #[arg(long, allow_hyphen_values = true)]
    pub mount: Option<String>,
}

/// A triple `x,y,z` of a flag, each within ±`limit`.
pub fn vector(flag: &str, s: &str, limit: f64, unit: &str) -> Result<[f64; 3], Failure> {
    let v = crate::nav::numbers(flag, s, &["x", "y", "z"])?;
    if let Some(x) = v.iter().find(|x| x.abs() > limit) {
        return Err(Failure::Input(format!(
            "{flag}: {} {unit} out of range; allowed: each within ±{limit} {unit}",
            sinsim::names::shown_number(*x)
        )));
    }
    Ok([v[0], v[1], v[2]])
}

impl Corrections {
    /// The gyro [rad/s] and accelerometer [m/s²] biases, zero where not given. Biases far beyond any
    /// real sensor's are typos or unit mix-ups: 10 rad/s, 1000 m/s².
    pub fn biases(&self) -> Result<([f64; 3], [f64; 3]), Failure> {
        let get = |flag: &str, s: &Option<String>, limit: f64, unit: &str| {
            s.as_deref()
                .map(|s| vector(flag, s, limit, unit))
                .transpose()
                .map(|v| v.unwrap_or([0.0; 3]))
        };
        Ok((
            get("--gyro-bias", &self.gyro_bias, 10.0, "rad/s")?,
            get("--accel-bias", &self.accel_bias, 1000.0, "m/s²")?,
        ))
    }

    /// The mounting rotation vector [rad], each within ±π.
    pub fn mount(&self) -> Result<Option<[f64; 3]>, Failure> {
        self.mount
            .as_deref()
            .map(|m| {
                let v = crate::nav::numbers("--mount", m, &["x", "y", "z"])?;
                if let Some(x) = v.iter().find(|x| x.abs() > std::f64::consts::PI) {
                    return Err(Failure::Input(format!(
                        "--mount: {} rad out of range; allowed: each within ±π rad",
                        sinsim::names::shown_number(*x)
                    )));
                }
                Ok([v[0], v[1], v[2]])
            })
            .transpose()
    }
}
