//! The scenario file model: parsing a TOML scenario, validating every key, and writing it back.
//!
//! A [`Scenario`] mirrors the file in the file's own units (degrees, seconds, m/s), so a scenario read and
//! written again is unchanged. Everything that can be checked without simulating is checked here: unknown
//! or missing keys, wrong types, non-finite numbers, ranges. Checks that need the vehicle's state (speed at a
//! segment start, bank angle of a coordinated turn) are made by [`crate::motion::MotionPlan::new`], with the
//! same error type. Every error names the origin (file), the line, the segment number where there is one,
//! and what is allowed. The keys are documented in `docs/scenario.md`.

use crate::imu::presets::{Preset, PRESETS};
use crate::imu::spec::{self, KeyTable, Sensor};
use crate::imu::ImuErrorModel;
use crate::nav::settings::RawNav;
use crate::nav::NavSettings;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use toml::{Spanned, Value};

/// A scenario that failed to parse or validate: where, and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError {
    /// Where the text came from (a file path, or a name such as `<built-in paper.toml>`).
    pub origin: String,
    /// 1-based line in the text, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
    /// 1-based segment number, when the error belongs to a segment.
    pub segment: Option<usize>,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.origin)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
            if let Some(c) = self.column {
                write!(f, ":{c}")?;
            }
        }
        if let Some(s) = self.segment {
            write!(f, ": segment {s}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ScenarioError {}

/// The scenario file as written (all keys optional so that missing keys get our own messages).
#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    #[serde(skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    description: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    seed: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    initial: Option<RawInitial>,
    #[serde(skip_serializing_if = "Option::is_none")]
    imu: Option<RawImu>,
    #[serde(skip_serializing_if = "Option::is_none")]
    nav: Option<RawNav>,
    #[serde(skip_serializing_if = "Option::is_none")]
    output: Option<RawOutput>,
    #[serde(default, rename = "segment", skip_serializing_if = "Vec::is_empty")]
    segments: Vec<Spanned<RawSegment>>,
}

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    #[serde(skip_serializing_if = "Option::is_none")]
    times_s: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    decimate: Option<i64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rate_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    files: Option<Vec<String>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    format: Option<String>,
}

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    #[serde(skip_serializing_if = "Option::is_none")]
    lat_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    lon_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    height_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    speed_mps: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pitch_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    roll_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    yaw_deg: Option<f64>,
}

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawImu {
    #[serde(skip_serializing_if = "Option::is_none")]
    rate_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    preset: Option<Spanned<String>>,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    gyro: KeyTable,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    accel: KeyTable,
}

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawSegment {
    #[serde(skip_serializing_if = "Option::is_none")]
    kind: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    label: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    duration_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    accel_mps2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    to_speed_mps: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    direction: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    angle_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    roll_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pitch_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    euler_rate_dps: Option<[f64; 3]>,
}

/// A validated scenario, in the file's units.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Scenario name (`name`; default "scenario").
    pub name: String,
    /// Free text (`description`), if any.
    pub description: Option<String>,
    /// Seed for the noise of later stages (`seed`; default 0).
    pub seed: u64,
    /// The initial state (`[initial]`).
    pub initial: InitialState,
    /// IMU settings (`[imu]`).
    pub imu: ImuSettings,
    /// Navigation settings (`[nav]`).
    pub nav: NavSettings,
    /// Output settings (`[output]`).
    pub output: OutputSettings,
    /// The motion segments in order (`[[segment]]`).
    pub segments: Vec<Segment>,
    /// Where the scenario came from, for messages.
    pub origin: String,
}

/// The vehicle's state at t = 0 (`[initial]`), in file units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState {
    /// Geodetic latitude [deg], |φ| < 90.
    pub lat_deg: f64,
    /// Longitude [deg].
    pub lon_deg: f64,
    /// Ellipsoidal height [m].
    pub height_m: f64,
    /// Along-track speed [m/s], ≥ 0.
    pub speed_mps: f64,
    /// Pitch [deg], |θ| < 90.
    pub pitch_deg: f64,
    /// Roll [deg].
    pub roll_deg: f64,
    /// Yaw [deg], counter-clockwise from North.
    pub yaw_deg: f64,
}

/// IMU settings (`[imu]`, `[imu.gyro]`, `[imu.accel]`).
#[derive(Debug, Clone, PartialEq)]
pub struct ImuSettings {
    /// Output rate [Hz] (`rate_hz`; default 200).
    pub rate_hz: f64,
    /// The preset the error keys start from (`preset`; default `ideal`).
    pub preset: Preset,
    /// The `[imu.gyro]` keys as written (they override the preset).
    pub gyro_keys: BTreeMap<String, Value>,
    /// The `[imu.accel]` keys as written.
    pub accel_keys: BTreeMap<String, Value>,
    /// The resolved error model: the preset with the keys applied, in SI units.
    pub errors: ImuErrorModel,
}

impl Default for ImuSettings {
    fn default() -> Self {
        Self {
            rate_hz: DEFAULT_RATE_HZ,
            preset: Preset::Ideal,
            gyro_keys: BTreeMap::new(),
            accel_keys: BTreeMap::new(),
            errors: ImuErrorModel::default(),
        }
    }
}

/// Output settings (`[output]`).
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSettings {
    /// Times [s] at which the errors are tabulated (Table 2 and `summary.json` `at_times`), ascending.
    pub times_s: Vec<f64>,
    /// How densely the stored series are written (statistics always use every sample).
    pub thinning: Thinning,
    /// Which series files are written (`summary.json` always is).
    pub files: Vec<OutputFile>,
    /// The format of the series files.
    pub format: OutputFormat,
}

/// The format of the series files (`[output] format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutputFormat {
    /// Comma-separated text with a header row, every value in its shortest round-trip form (`.csv`).
    #[default]
    Csv,
    /// Apache Parquet: one column of IEEE doubles per CSV column, same names (`.parquet`).
    Parquet,
}

impl OutputFormat {
    /// The formats by name, as `[output] format` and `--format` spell them.
    pub const ALL: [(&'static str, OutputFormat); 2] = [
        ("csv", OutputFormat::Csv),
        ("parquet", OutputFormat::Parquet),
    ];

    /// The format named `name`, or an error message listing the allowed names.
    pub fn from_name(name: &str) -> Result<Self, String> {
        Self::ALL
            .iter()
            .find(|(k, _)| *k == name)
            .map(|(_, f)| *f)
            .ok_or_else(|| {
                let allowed: Vec<&str> = Self::ALL.iter().map(|(k, _)| *k).collect();
                format!(
                    "format `{name}` is unknown; allowed: {}",
                    allowed.join(", ")
                )
            })
    }

    /// The name (`csv`, `parquet`), which is also the file extension.
    pub fn name(self) -> &'static str {
        match self {
            OutputFormat::Csv => "csv",
            OutputFormat::Parquet => "parquet",
        }
    }
}

/// How the stored series are thinned (`[output] decimate` or `rate_hz`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Thinning {
    /// Keep every n-th row (1 = all).
    Every(u64),
    /// Keep rows at about this rate [Hz] (every round(native rate / rate) rows, at least every row).
    Rate(f64),
}

/// The series files `sinsim run` can write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputFile {
    /// `truth.csv`.
    Truth,
    /// `imu_ideal.csv`.
    ImuIdeal,
    /// `imu.csv`.
    Imu,
    /// `nav.csv`.
    Nav,
    /// `errors.csv`.
    Errors,
}

/// The names of [`OutputFile`]s in `[output] files`.
pub const OUTPUT_FILES: [(&str, OutputFile); 5] = [
    ("truth", OutputFile::Truth),
    ("imu_ideal", OutputFile::ImuIdeal),
    ("imu", OutputFile::Imu),
    ("nav", OutputFile::Nav),
    ("errors", OutputFile::Errors),
];

impl OutputSettings {
    /// Rows kept of a series at `native_hz`: every n-th.
    pub fn every(&self, native_hz: f64) -> u64 {
        match self.thinning {
            Thinning::Every(n) => n,
            Thinning::Rate(r) => ((native_hz / r).round() as u64).max(1),
        }
    }

    /// Whether `file` is written.
    pub fn writes(&self, file: OutputFile) -> bool {
        self.files.contains(&file)
    }
}

/// The paper's Table 2 times [s], the default of `[output] times_s`.
pub const PAPER_TIMES_S: [f64; 8] = [1.0, 5.0, 10.0, 20.0, 50.0, 100.0, 300.0, 500.0];

impl Default for OutputSettings {
    fn default() -> Self {
        Self {
            times_s: PAPER_TIMES_S.to_vec(),
            thinning: Thinning::Every(1),
            files: OUTPUT_FILES.iter().map(|(_, f)| *f).collect(),
            format: OutputFormat::Csv,
        }
    }
}

/// Default IMU rate [Hz] when `[imu] rate_hz` is absent.
pub const DEFAULT_RATE_HZ: f64 = 200.0;

/// One motion segment with its place in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// What the vehicle does.
    pub motion: SegmentMotion,
    /// Optional free-text label (`label`).
    pub label: Option<String>,
    /// 1-based line of the segment's `[[segment]]` header, when read from a file.
    pub line: Option<usize>,
}

/// Left or right turn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TurnDirection {
    /// Heading counter-clockwise seen from above (yaw increases), bank left wing down.
    Left,
    /// Heading clockwise (yaw decreases), bank right wing down.
    Right,
}

/// How an acceleration or deceleration ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpeedChangeEnd {
    /// After this many seconds (`duration_s`).
    Duration(f64),
    /// On reaching this speed [m/s] (`to_speed_mps`).
    ToSpeed(f64),
}

/// The kinds of segment and their parameters, in file units. See `docs/scenario.md` for the motion model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SegmentMotion {
    /// Standing still (speed must be 0) for `duration_s`.
    Static {
        /// Duration [s] > 0.
        duration_s: f64,
    },
    /// Constant speed, constant attitude, for `duration_s`.
    Uniform {
        /// Duration [s] > 0.
        duration_s: f64,
    },
    /// Constant along-track acceleration.
    Accelerate {
        /// Acceleration [m/s²] > 0.
        accel_mps2: f64,
        /// When it ends.
        end: SpeedChangeEnd,
    },
    /// Constant along-track deceleration (speed may not fall below 0).
    Decelerate {
        /// Deceleration magnitude [m/s²] > 0.
        accel_mps2: f64,
        /// When it ends.
        end: SpeedChangeEnd,
    },
    /// Coordinated turn: roll-in, constant-rate heading change, roll-out.
    Turn {
        /// Left or right.
        direction: TurnDirection,
        /// Heading change [deg] > 0.
        angle_deg: f64,
        /// Time of the steady turn [s] > 0.
        duration_s: f64,
        /// Roll-in time = roll-out time [s] ≥ 0; 0 is a flat turn without bank.
        roll_s: f64,
    },
    /// Pull-up to a flight-path angle, straight climb, level-off.
    Climb {
        /// Flight-path angle [deg], 0 < angle < 90.
        angle_deg: f64,
        /// Pull-up time = level-off time [s] > 0.
        pitch_s: f64,
        /// Time at the constant angle [s] ≥ 0.
        duration_s: f64,
    },
    /// Push-over to a negative flight-path angle, straight dive, pull-out to level.
    Dive {
        /// Flight-path angle below the horizon [deg], 0 < angle < 90.
        angle_deg: f64,
        /// Push-over time = pull-out time [s] > 0.
        pitch_s: f64,
        /// Time at the constant angle [s] ≥ 0.
        duration_s: f64,
    },
    /// Constant Euler-angle rates and along-track acceleration.
    Custom {
        /// Duration [s] > 0.
        duration_s: f64,
        /// [pitch, roll, yaw] rates [deg/s].
        euler_rate_dps: [f64; 3],
        /// Along-track acceleration [m/s²] (either sign).
        accel_mps2: f64,
    },
}

/// The segment kinds as written in `kind = "..."`.
pub const SEGMENT_KINDS: [&str; 8] = [
    "static",
    "uniform",
    "accelerate",
    "decelerate",
    "turn",
    "climb",
    "dive",
    "custom",
];

impl SegmentMotion {
    /// The `kind` string of this segment.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Static { .. } => "static",
            Self::Uniform { .. } => "uniform",
            Self::Accelerate { .. } => "accelerate",
            Self::Decelerate { .. } => "decelerate",
            Self::Turn { .. } => "turn",
            Self::Climb { .. } => "climb",
            Self::Dive { .. } => "dive",
            Self::Custom { .. } => "custom",
        }
    }
}

/// Keys every segment may carry.
const COMMON_KEYS: [&str; 2] = ["kind", "label"];

/// The keys each kind uses (besides `kind` and `label`) and which of them are required.
fn kind_keys(kind: &str) -> (&'static [&'static str], &'static [&'static str]) {
    match kind {
        "static" | "uniform" => (&["duration_s"], &["duration_s"]),
        "accelerate" | "decelerate" => (
            &["accel_mps2", "duration_s", "to_speed_mps"],
            &["accel_mps2"],
        ),
        "turn" => (
            &["direction", "angle_deg", "duration_s", "roll_s"],
            &["direction", "angle_deg", "duration_s"],
        ),
        "climb" | "dive" => (
            &["angle_deg", "pitch_s", "duration_s"],
            &["angle_deg", "pitch_s", "duration_s"],
        ),
        "custom" => (
            &["duration_s", "euler_rate_dps", "accel_mps2"],
            &["duration_s"],
        ),
        _ => (&[], &[]),
    }
}

/// The 1-based line of the first header of table `name` (`[name]` or a sub-table `[name.x]`), if any.
/// (Tables are not deserialized with spans: the toml crate cannot give spans of tables that exist only
/// implicitly, like `[imu]` when the file has just `[imu.gyro]`.)
fn header_line(text: &str, name: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let t = l.trim_start();
            t.strip_prefix('[')
                .and_then(|r| r.trim_start().strip_prefix(name))
                .is_some_and(|r| r.trim_start().starts_with(']') || r.starts_with('.'))
        })
        .map(|i| i + 1)
}

/// Converts a byte offset into a 1-based (line, column).
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let col = before.rfind('\n').map_or(offset, |p| offset - p - 1) + 1;
    (line, col)
}

struct Ctx<'a> {
    origin: &'a str,
}

impl Ctx<'_> {
    fn err(&self, line: Option<usize>, segment: Option<usize>, message: String) -> ScenarioError {
        ScenarioError {
            origin: self.origin.to_string(),
            line,
            column: None,
            segment,
            message,
        }
    }
}

/// Checks that `v` is finite and satisfies `ok`; otherwise says what is allowed.
fn check(
    ctx: &Ctx,
    line: Option<usize>,
    segment: Option<usize>,
    key: &str,
    v: f64,
    ok: bool,
    allowed: &str,
) -> Result<f64, ScenarioError> {
    if !v.is_finite() {
        return Err(ctx.err(
            line,
            segment,
            format!("`{key}` = {v} is not a finite number; allowed: {allowed}"),
        ));
    }
    if !ok {
        return Err(ctx.err(
            line,
            segment,
            format!("`{key}` = {v} is out of range; allowed: {allowed}"),
        ));
    }
    Ok(v)
}

impl Scenario {
    /// Parses and validates a scenario from TOML text. `origin` names the text in messages (usually the
    /// file path).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        let ctx = Ctx { origin };
        let raw: RawScenario = toml::from_str(text).map_err(|e| {
            let (line, column) = match e.span() {
                Some(s) => {
                    let (l, c) = line_col(text, s.start);
                    (Some(l), Some(c))
                }
                None => (None, None),
            };
            ScenarioError {
                origin: origin.to_string(),
                line,
                column,
                segment: None,
                message: e.message().trim().replace('\n', "; "),
            }
        })?;
        let line_of = |start: usize| Some(line_col(text, start).0);

        let initial_sp = raw.initial.ok_or_else(|| {
            ctx.err(
                None,
                None,
                "missing table [initial]; it needs at least `lat_deg` and `lon_deg`".into(),
            )
        })?;
        let iline = header_line(text, "initial");
        let ri = initial_sp;
        let need = |v: Option<f64>, key: &str, what: &str| {
            v.ok_or_else(|| {
                ctx.err(
                    iline,
                    None,
                    format!("[initial] is missing `{key}` ({what})"),
                )
            })
        };
        let lat = need(
            ri.lat_deg,
            "lat_deg",
            "geodetic latitude in degrees, -90 < lat < 90",
        )?;
        let lon = need(ri.lon_deg, "lon_deg", "longitude in degrees")?;
        let initial = InitialState {
            lat_deg: check(
                &ctx,
                iline,
                None,
                "lat_deg",
                lat,
                lat.abs() < 90.0,
                "-90 < lat_deg < 90 (the poles are singular in the local-level frame)",
            )?,
            lon_deg: check(
                &ctx,
                iline,
                None,
                "lon_deg",
                lon,
                true,
                "any finite longitude",
            )?,
            height_m: {
                let h = ri.height_m.unwrap_or(0.0);
                check(
                    &ctx,
                    iline,
                    None,
                    "height_m",
                    h,
                    (-10_000.0..=100_000.0).contains(&h),
                    "-10000 <= height_m <= 100000 (normal gravity model range)",
                )?
            },
            speed_mps: {
                let v = ri.speed_mps.unwrap_or(0.0);
                check(
                    &ctx,
                    iline,
                    None,
                    "speed_mps",
                    v,
                    (0.0..=10_000.0).contains(&v),
                    "0 <= speed_mps <= 10000",
                )?
            },
            pitch_deg: {
                let p = ri.pitch_deg.unwrap_or(0.0);
                check(
                    &ctx,
                    iline,
                    None,
                    "pitch_deg",
                    p,
                    p.abs() < 90.0,
                    "-90 < pitch_deg < 90",
                )?
            },
            roll_deg: {
                let r = ri.roll_deg.unwrap_or(0.0);
                check(&ctx, iline, None, "roll_deg", r, true, "any finite angle")?
            },
            yaw_deg: {
                let y = ri.yaw_deg.unwrap_or(0.0);
                check(&ctx, iline, None, "yaw_deg", y, true, "any finite angle")?
            },
        };

        let imu = match raw.imu {
            None => ImuSettings::default(),
            Some(ri) => {
                let l = header_line(text, "imu");
                let r = ri.rate_hz.unwrap_or(DEFAULT_RATE_HZ);
                let rate_hz = check(
                    &ctx,
                    l,
                    None,
                    "rate_hz",
                    r,
                    r > 0.0 && r <= 100_000.0,
                    "0 < rate_hz <= 100000",
                )?;
                let preset = match &ri.preset {
                    None => Preset::Ideal,
                    Some(p) => Preset::from_name(p.get_ref()).ok_or_else(|| {
                        ctx.err(
                            line_of(p.span().start),
                            None,
                            format!(
                                "unknown IMU preset `{}`; allowed: {}",
                                p.get_ref(),
                                PRESETS.map(|(n, _)| n).join(", ")
                            ),
                        )
                    })?,
                };
                let mut errors = preset.model();
                for (sensor, table) in [(Sensor::Gyro, &ri.gyro), (Sensor::Accel, &ri.accel)] {
                    spec::apply(&mut errors, sensor, table)
                        .map_err(|e| ctx.err(e.offset.and_then(line_of), None, e.message))?;
                }
                let plain = |t: &KeyTable| {
                    t.iter()
                        .map(|(k, v)| (k.clone(), v.get_ref().clone()))
                        .collect::<BTreeMap<_, _>>()
                };
                ImuSettings {
                    rate_hz,
                    preset,
                    gyro_keys: plain(&ri.gyro),
                    accel_keys: plain(&ri.accel),
                    errors,
                }
            }
        };

        if raw.segments.is_empty() {
            return Err(ctx.err(
                None,
                None,
                format!(
                    "the scenario has no [[segment]]; add at least one (kinds: {})",
                    SEGMENT_KINDS.join(", ")
                ),
            ));
        }
        let segments = raw
            .segments
            .into_iter()
            .enumerate()
            .map(|(i, sp)| {
                let line = line_of(sp.span().start);
                parse_segment(&ctx, i + 1, line, sp.into_inner())
            })
            .collect::<Result<Vec<_>, _>>()?;

        let nav = match raw.nav {
            None => NavSettings::default(),
            Some(r) => {
                let l = header_line(text, "nav");
                r.resolve().map_err(|m| ctx.err(l, None, m))?
            }
        };
        let output = match raw.output {
            None => OutputSettings::default(),
            Some(ro) => {
                let l = header_line(text, "output");
                let mut times = ro.times_s.unwrap_or_else(|| PAPER_TIMES_S.to_vec());
                if let Some(t) = times.iter().find(|t| !(t.is_finite() && **t >= 0.0)) {
                    return Err(ctx.err(
                        l,
                        None,
                        format!("[output] `times_s` holds {t}; allowed: finite times >= 0 s"),
                    ));
                }
                times.sort_by(f64::total_cmp);
                times.dedup();
                let thinning = match (ro.decimate, ro.rate_hz) {
                    (Some(_), Some(_)) => {
                        return Err(ctx.err(
                            l,
                            None,
                            "[output] `decimate` and `rate_hz` both thin the stored series; use one of them"
                                .into(),
                        ))
                    }
                    (Some(n), None) if n >= 1 => Thinning::Every(n as u64),
                    (Some(n), None) => {
                        return Err(ctx.err(
                            l,
                            None,
                            format!("[output] `decimate` = {n} is out of range; allowed: an integer >= 1"),
                        ))
                    }
                    (None, Some(r)) if r.is_finite() && r > 0.0 => Thinning::Rate(r),
                    (None, Some(r)) => {
                        return Err(ctx.err(
                            l,
                            None,
                            format!("[output] `rate_hz` = {r} is out of range; allowed: > 0"),
                        ))
                    }
                    (None, None) => Thinning::Every(1),
                };
                let files = match ro.files {
                    None => OutputSettings::default().files,
                    Some(names) => names
                        .iter()
                        .map(|n| {
                            OUTPUT_FILES
                                .iter()
                                .find(|(k, _)| k == n)
                                .map(|(_, f)| *f)
                                .ok_or_else(|| {
                                    ctx.err(
                                        l,
                                        None,
                                        format!(
                                            "[output] `files` names `{n}`; allowed: {}",
                                            OUTPUT_FILES.map(|(k, _)| k).join(", ")
                                        ),
                                    )
                                })
                        })
                        .collect::<Result<Vec<_>, _>>()?,
                };
                let format = match ro.format {
                    None => OutputFormat::Csv,
                    Some(f) => OutputFormat::from_name(&f)
                        .map_err(|m| ctx.err(l, None, format!("[output] {m}")))?,
                };
                OutputSettings {
                    times_s: times,
                    thinning,
                    files,
                    format,
                }
            }
        };

        Ok(Scenario {
            nav,
            output,
            name: raw.name.unwrap_or_else(|| "scenario".to_string()),
            description: raw.description,
            seed: raw.seed.unwrap_or(0),
            initial,
            imu,
            segments,
            origin: origin.to_string(),
        })
    }

    /// Writes the scenario as TOML in the format [`Scenario::from_toml_str`] reads.
    pub fn to_toml_string(&self) -> String {
        let i = &self.initial;
        let raw = RawScenario {
            name: Some(self.name.clone()),
            description: self.description.clone(),
            seed: Some(self.seed),
            initial: Some(RawInitial {
                lat_deg: Some(i.lat_deg),
                lon_deg: Some(i.lon_deg),
                height_m: Some(i.height_m),
                speed_mps: Some(i.speed_mps),
                pitch_deg: Some(i.pitch_deg),
                roll_deg: Some(i.roll_deg),
                yaw_deg: Some(i.yaw_deg),
            }),
            imu: Some(RawImu {
                rate_hz: Some(self.imu.rate_hz),
                preset: (self.imu.preset != Preset::Ideal)
                    .then(|| Spanned::new(0..0, self.imu.preset.name().to_string())),
                gyro: spanned(&self.imu.gyro_keys),
                accel: spanned(&self.imu.accel_keys),
            }),
            nav: Some(RawNav::from_settings(&self.nav)),
            output: (self.output != OutputSettings::default()).then(|| RawOutput {
                times_s: Some(self.output.times_s.clone()),
                decimate: match self.output.thinning {
                    Thinning::Every(n) => Some(n as i64),
                    Thinning::Rate(_) => None,
                },
                rate_hz: match self.output.thinning {
                    Thinning::Rate(r) => Some(r),
                    Thinning::Every(_) => None,
                },
                files: Some(
                    self.output
                        .files
                        .iter()
                        .filter_map(|f| {
                            OUTPUT_FILES
                                .iter()
                                .find(|(_, g)| g == f)
                                .map(|(k, _)| k.to_string())
                        })
                        .collect(),
                ),
                format: (self.output.format != OutputFormat::Csv)
                    .then(|| self.output.format.name().to_string()),
            }),
            segments: self
                .segments
                .iter()
                .map(|s| Spanned::new(0..0, raw_segment(s)))
                .collect(),
        };
        toml::to_string(&raw).expect("a scenario always serializes to TOML")
    }
}

fn spanned(t: &BTreeMap<String, Value>) -> KeyTable {
    t.iter()
        .map(|(k, v)| (k.clone(), Spanned::new(0..0, v.clone())))
        .collect()
}

fn raw_segment(s: &Segment) -> RawSegment {
    let mut r = RawSegment {
        kind: Some(s.motion.kind().to_string()),
        label: s.label.clone(),
        ..RawSegment::default()
    };
    match s.motion {
        SegmentMotion::Static { duration_s } | SegmentMotion::Uniform { duration_s } => {
            r.duration_s = Some(duration_s);
        }
        SegmentMotion::Accelerate { accel_mps2, end }
        | SegmentMotion::Decelerate { accel_mps2, end } => {
            r.accel_mps2 = Some(accel_mps2);
            match end {
                SpeedChangeEnd::Duration(d) => r.duration_s = Some(d),
                SpeedChangeEnd::ToSpeed(v) => r.to_speed_mps = Some(v),
            }
        }
        SegmentMotion::Turn {
            direction,
            angle_deg,
            duration_s,
            roll_s,
        } => {
            r.direction = Some(
                match direction {
                    TurnDirection::Left => "left",
                    TurnDirection::Right => "right",
                }
                .to_string(),
            );
            r.angle_deg = Some(angle_deg);
            r.duration_s = Some(duration_s);
            r.roll_s = Some(roll_s);
        }
        SegmentMotion::Climb {
            angle_deg,
            pitch_s,
            duration_s,
        }
        | SegmentMotion::Dive {
            angle_deg,
            pitch_s,
            duration_s,
        } => {
            r.angle_deg = Some(angle_deg);
            r.pitch_s = Some(pitch_s);
            r.duration_s = Some(duration_s);
        }
        SegmentMotion::Custom {
            duration_s,
            euler_rate_dps,
            accel_mps2,
        } => {
            r.duration_s = Some(duration_s);
            r.euler_rate_dps = Some(euler_rate_dps);
            r.accel_mps2 = Some(accel_mps2);
        }
    }
    r
}

fn parse_segment(
    ctx: &Ctx,
    n: usize,
    line: Option<usize>,
    r: RawSegment,
) -> Result<Segment, ScenarioError> {
    let seg = Some(n);
    let kind = r.kind.clone().ok_or_else(|| {
        ctx.err(
            line,
            seg,
            format!(
                "missing `kind`; allowed kinds: {}",
                SEGMENT_KINDS.join(", ")
            ),
        )
    })?;
    if !SEGMENT_KINDS.contains(&kind.as_str()) {
        return Err(ctx.err(
            line,
            seg,
            format!(
                "unknown kind `{kind}`; allowed kinds: {}",
                SEGMENT_KINDS.join(", ")
            ),
        ));
    }
    let (allowed, required) = kind_keys(&kind);
    let present: Vec<(&str, bool)> = vec![
        ("duration_s", r.duration_s.is_some()),
        ("accel_mps2", r.accel_mps2.is_some()),
        ("to_speed_mps", r.to_speed_mps.is_some()),
        ("direction", r.direction.is_some()),
        ("angle_deg", r.angle_deg.is_some()),
        ("roll_s", r.roll_s.is_some()),
        ("pitch_s", r.pitch_s.is_some()),
        ("euler_rate_dps", r.euler_rate_dps.is_some()),
    ];
    let keys_list = || {
        COMMON_KEYS
            .iter()
            .chain(allowed.iter())
            .copied()
            .collect::<Vec<_>>()
            .join(", ")
    };
    for (key, is) in &present {
        if *is && !allowed.contains(key) {
            return Err(ctx.err(
                line,
                seg,
                format!(
                    "key `{key}` does not apply to a `{kind}` segment; its keys are: {}",
                    keys_list()
                ),
            ));
        }
    }
    for key in required {
        if !present.iter().any(|(k, is)| k == key && *is) {
            return Err(ctx.err(
                line,
                seg,
                format!(
                    "a `{kind}` segment needs `{key}`; its keys are: {}",
                    keys_list()
                ),
            ));
        }
    }
    let ck = |key: &str, v: f64, ok: fn(f64) -> bool, allowed: &str| {
        check(ctx, line, seg, key, v, ok(v), allowed)
    };
    let positive = |v: f64| v > 0.0;
    let duration = |v: Option<f64>| {
        ck(
            "duration_s",
            v.unwrap_or(f64::NAN),
            positive,
            "duration_s > 0",
        )
    };
    let motion = match kind.as_str() {
        "static" => SegmentMotion::Static {
            duration_s: duration(r.duration_s)?,
        },
        "uniform" => SegmentMotion::Uniform {
            duration_s: duration(r.duration_s)?,
        },
        "accelerate" | "decelerate" => {
            let accel_mps2 = ck(
                "accel_mps2",
                r.accel_mps2.unwrap_or(f64::NAN),
                positive,
                "accel_mps2 > 0 (the direction is given by the kind)",
            )?;
            let end = match (r.duration_s, r.to_speed_mps) {
                (Some(_), Some(_)) | (None, None) => {
                    return Err(ctx.err(
                        line,
                        seg,
                        format!(
                        "a `{kind}` segment needs exactly one of `duration_s` and `to_speed_mps`"
                    ),
                    ))
                }
                (Some(d), None) => SpeedChangeEnd::Duration(duration(Some(d))?),
                (None, Some(v)) => SpeedChangeEnd::ToSpeed(ck(
                    "to_speed_mps",
                    v,
                    |v| v >= 0.0,
                    "to_speed_mps >= 0",
                )?),
            };
            if kind == "accelerate" {
                SegmentMotion::Accelerate { accel_mps2, end }
            } else {
                SegmentMotion::Decelerate { accel_mps2, end }
            }
        }
        "turn" => {
            let direction = match r.direction.as_deref() {
                Some("left") => TurnDirection::Left,
                Some("right") => TurnDirection::Right,
                Some(other) => {
                    return Err(ctx.err(
                        line,
                        seg,
                        format!(
                            "`direction` = \"{other}\" is not allowed; use \"left\" or \"right\""
                        ),
                    ))
                }
                None => unreachable!("checked as required"),
            };
            SegmentMotion::Turn {
                direction,
                angle_deg: ck(
                    "angle_deg",
                    r.angle_deg.unwrap_or(f64::NAN),
                    positive,
                    "angle_deg > 0 (heading change in degrees; the side is given by `direction`)",
                )?,
                duration_s: duration(r.duration_s)?,
                roll_s: ck(
                    "roll_s",
                    r.roll_s.unwrap_or(0.0),
                    |v| v >= 0.0,
                    "roll_s >= 0 (0 = flat turn without bank)",
                )?,
            }
        }
        "climb" | "dive" => {
            let angle_deg = ck(
                "angle_deg",
                r.angle_deg.unwrap_or(f64::NAN),
                |v| v > 0.0 && v < 90.0,
                "0 < angle_deg < 90 (flight-path angle; `dive` goes down)",
            )?;
            let pitch_s = ck(
                "pitch_s",
                r.pitch_s.unwrap_or(f64::NAN),
                positive,
                "pitch_s > 0 (pull-up time; the pitch cannot jump)",
            )?;
            let duration_s = ck(
                "duration_s",
                r.duration_s.unwrap_or(f64::NAN),
                |v| v >= 0.0,
                "duration_s >= 0 (time at the constant angle)",
            )?;
            if kind == "climb" {
                SegmentMotion::Climb {
                    angle_deg,
                    pitch_s,
                    duration_s,
                }
            } else {
                SegmentMotion::Dive {
                    angle_deg,
                    pitch_s,
                    duration_s,
                }
            }
        }
        "custom" => {
            let rates = r.euler_rate_dps.unwrap_or([0.0; 3]);
            for (name, v) in ["pitch", "roll", "yaw"].iter().zip(rates) {
                if !v.is_finite() {
                    return Err(ctx.err(
                        line,
                        seg,
                        format!("`euler_rate_dps` {name} rate = {v} is not a finite number; allowed: finite deg/s"),
                    ));
                }
            }
            SegmentMotion::Custom {
                duration_s: duration(r.duration_s)?,
                euler_rate_dps: rates,
                accel_mps2: ck(
                    "accel_mps2",
                    r.accel_mps2.unwrap_or(0.0),
                    |_| true,
                    "any finite along-track acceleration in m/s²",
                )?,
            }
        }
        _ => unreachable!("kind checked above"),
    };
    Ok(Segment {
        motion,
        label: r.label,
        line,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
name = "t"
seed = 3
[initial]
lat_deg = 34.0
lon_deg = 101.0
height_m = 100.0
[imu]
rate_hz = 100
[[segment]]
kind = "static"
duration_s = 5
[[segment]]
kind = "accelerate"
accel_mps2 = 2.0
to_speed_mps = 50
[[segment]]
kind = "turn"
direction = "right"
angle_deg = 90
duration_s = 30
roll_s = 3
[[segment]]
kind = "custom"
duration_s = 2.5
euler_rate_dps = [1, 0, -2]
"#;

    #[test]
    fn parses_and_round_trips() {
        let s = Scenario::from_toml_str(GOOD, "good.toml").unwrap();
        assert_eq!(s.seed, 3);
        assert_eq!(s.imu.rate_hz, 100.0);
        assert_eq!(s.segments.len(), 4);
        assert_eq!(s.segments[2].line, Some(17));
        assert_eq!(
            s.segments[1].motion,
            SegmentMotion::Accelerate {
                accel_mps2: 2.0,
                end: SpeedChangeEnd::ToSpeed(50.0)
            }
        );
        let text = s.to_toml_string();
        let mut back = Scenario::from_toml_str(&text, "good.toml").unwrap();
        for seg in &mut back.segments {
            seg.line = None;
        }
        let mut orig = s.clone();
        for seg in &mut orig.segments {
            seg.line = None;
        }
        assert_eq!(back, orig);
    }

    #[test]
    fn output_settings_round_trip() {
        let text = format!(
            "{GOOD}[output]\nrate_hz = 10\nfiles = [\"nav\", \"errors\"]\nformat = \"parquet\"\ntimes_s = [60, 5]\n"
        );
        let s = Scenario::from_toml_str(&text, "out.toml").unwrap();
        assert_eq!(s.output.format, OutputFormat::Parquet);
        assert_eq!(s.output.thinning, Thinning::Rate(10.0));
        assert_eq!(s.output.files, [OutputFile::Nav, OutputFile::Errors]);
        assert_eq!(s.output.times_s, [5.0, 60.0]);
        let back = Scenario::from_toml_str(&s.to_toml_string(), "out.toml").unwrap();
        assert_eq!(back.output, s.output);
    }

    fn err(text: &str) -> ScenarioError {
        Scenario::from_toml_str(text, "bad.toml").unwrap_err()
    }

    #[test]
    fn errors_name_line_segment_and_rule() {
        let e = err(&GOOD.replace("kind = \"custom\"", "kind = \"loop\""));
        assert_eq!(e.segment, Some(4));
        assert_eq!(e.line, Some(23));
        assert!(e.message.contains("unknown kind `loop`") && e.message.contains("climb"));

        let e = err(&GOOD.replace("roll_s = 3", "roll_s = 3\nbank = 4"));
        assert_eq!(e.line, Some(23));
        assert!(e.message.contains("unknown field `bank`"), "{e}");

        let e = err(&GOOD.replace("angle_deg = 90", "angle_deg = \"90\""));
        assert!(e.message.contains("invalid type"), "{e}");
        assert_eq!(e.line, Some(20));

        let e = err(&GOOD.replace("lat_deg = 34.0", "lat_deg = 90.0"));
        assert!(e.message.contains("-90 < lat_deg < 90"), "{e}");

        let e = err(&GOOD.replace("duration_s = 5", "duration_s = -5"));
        assert_eq!(e.segment, Some(1));
        assert!(e.message.contains("duration_s > 0"), "{e}");

        let e = err(&GOOD.replace("duration_s = 2.5", "duration_s = nan"));
        assert!(e.message.contains("not a finite number"), "{e}");

        let e = err(&GOOD.replace("angle_deg = 90\n", ""));
        assert!(e.message.contains("needs `angle_deg`"), "{e}");

        let e = err(&GOOD.replace("to_speed_mps = 50", "to_speed_mps = 50\nduration_s = 3"));
        assert!(e.message.contains("exactly one of"), "{e}");

        let e = err(&GOOD.replace("roll_s = 3", "roll_s = 3\npitch_s = 1"));
        assert!(e.message.contains("does not apply to a `turn`"), "{e}");

        let e = err("[initial]\nlon_deg = 3\n[[segment]]\nkind='static'\nduration_s=1\n");
        assert!(e.message.contains("missing `lat_deg`"), "{e}");
        assert_eq!(e.to_string(), "bad.toml:1: [initial] is missing `lat_deg` (geodetic latitude in degrees, -90 < lat < 90)");
    }

    const IMU: &str = r#"
[initial]
lat_deg = 34.0
lon_deg = 101.0
[imu]
rate_hz = 200.0
preset = "paper"
[imu.gyro]
bias_dph = [0.85, -0.5, 0.75]
arw_dpsh = 0.2
misalign_arcsec = [1, 2, 3, 4, 5, 6]
[imu.accel]
bias_ug = 500
[[segment]]
kind = "static"
duration_s = 1
"#;

    #[test]
    fn imu_keys_override_the_preset_and_round_trip() {
        use crate::imu::units::*;
        let s = Scenario::from_toml_str(IMU, "imu.toml").unwrap();
        let e = &s.imu.errors;
        assert_eq!(s.imu.preset, Preset::Paper);
        assert!((e.gyro.bias[1] + 0.5 * DEG_PER_HOUR).abs() < 1e-20);
        // Overridden: 0.2 °/√h instead of the paper's 0.1.
        assert!((e.gyro.white[2] - 0.2 * DEG_PER_SQRT_HOUR).abs() < 1e-20);
        assert!((e.gyro.misalign[5] - 6.0 * ARCSEC).abs() < 1e-20);
        // A scalar means all three axes; the preset's accel VRW (0.1 mg/√Hz) stays.
        assert_eq!(e.accel.bias, [500.0 * MICRO_G; 3]);
        assert!((e.accel.white[0] - 0.1 * MILLI_G).abs() < 1e-20);
        let back = Scenario::from_toml_str(&s.to_toml_string(), "imu.toml").unwrap();
        assert_eq!(back.imu, s.imu);
    }

    #[test]
    fn imu_key_errors_name_the_key() {
        let cases = [
            (
                IMU.replace("\"paper\"", "\"military\""),
                "unknown IMU preset `military`; allowed: ideal, consumer",
                7,
            ),
            (
                IMU.replace("arw_dpsh = 0.2", "arw_dpsh = -0.2"),
                "[imu.gyro] `arw_dpsh` = -0.2 is out of range; allowed: >= 0",
                10,
            ),
            (
                IMU.replace("bias_ug = 500", "bias_ug = 500\nbias_mg = 0.5"),
                "[imu.accel] `bias_mg` and `bias_ug` both give the constant bias; use one",
                13,
            ),
            (
                IMU.replace("arw_dpsh = 0.2", "arw_dpsh = 0.2\ncorrelation_s = 0"),
                "[imu.gyro] `correlation_s` = 0 is out of range; allowed: > 0 seconds",
                11,
            ),
            (
                IMU.replace("[0.85, -0.5, 0.75]", "[0.85, -0.5]"),
                "[imu.gyro] `bias_dph` has 2 values; allowed: a number or an array of 3 numbers",
                9,
            ),
            (
                IMU.replace("arw_dpsh", "arw_dps"),
                "unknown key `arw_dps` in [imu.gyro]; allowed: bias_dph",
                10,
            ),
            (
                IMU.replace("bias_ug = 500", "bias_ug = \"high\""),
                "[imu.accel] `bias_ug` must be a number or an array of 3 numbers",
                13,
            ),
        ];
        for (text, msg, line) in cases {
            let e = Scenario::from_toml_str(&text, "imu.toml").unwrap_err();
            assert!(e.message.contains(msg), "{e}");
            assert_eq!(e.line, Some(line), "{e}");
        }
    }

    #[test]
    fn sub_tables_without_their_parent_table() {
        // `[imu.gyro]` and `[nav.initial_error]` alone create `[imu]` and `[nav]` implicitly.
        let text = "[initial]\nlat_deg = 1\nlon_deg = 2\n[imu.gyro]\narw_dpsh = 0.1\n\
                    [nav.initial_error]\nvelocity_mps = [0.1, 0, 0]\n[[segment]]\nkind = 'static'\nduration_s = 1\n";
        let s = Scenario::from_toml_str(text, "x.toml").unwrap();
        assert_eq!(s.imu.rate_hz, DEFAULT_RATE_HZ);
        assert!(s.imu.errors.gyro.white[0] > 0.0);
        assert_eq!(s.nav.initial_error.velocity_mps, [0.1, 0.0, 0.0]);
        let e = Scenario::from_toml_str(
            &text.replace("velocity_mps = [0.1, 0, 0]", "speed = 1"),
            "x.toml",
        )
        .unwrap_err();
        assert!(e.message.contains("unknown field `speed`"), "{e}");
        assert_eq!(header_line(text, "nav"), Some(6));
        assert_eq!(header_line(text, "imu"), Some(4));
    }
}
