//! What the vehicle does: the initial state and the motion segments, in the units people write them in
//! (degrees, seconds, m/s), with the description of every segment kind's parameters that the scenario
//! parser checks against and the GUI builds its editor from.

use crate::names::Named;

/// The vehicle's state at t = 0, in file units.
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

impl InitialState {
    /// At rest and level at a latitude and longitude [deg] and height [m], facing North.
    pub fn at(lat_deg: f64, lon_deg: f64, height_m: f64) -> Self {
        Self {
            lat_deg,
            lon_deg,
            height_m,
            speed_mps: 0.0,
            pitch_deg: 0.0,
            roll_deg: 0.0,
            yaw_deg: 0.0,
        }
    }

    /// The same state moving at `speed_mps` along the body's forward axis.
    pub fn with_speed(self, speed_mps: f64) -> Self {
        Self { speed_mps, ..self }
    }

    /// The same state with attitude pitch, roll, yaw [deg] (yaw counter-clockwise from North).
    pub fn with_attitude(self, pitch_deg: f64, roll_deg: f64, yaw_deg: f64) -> Self {
        Self {
            pitch_deg,
            roll_deg,
            yaw_deg,
            ..self
        }
    }
}

/// One motion segment, with its place in a file when it came from one.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// What the vehicle does.
    pub motion: SegmentMotion,
    /// Optional free-text label (`label`).
    pub label: Option<String>,
    /// 1-based line of the segment's `[[segment]]` header, when read from a file.
    pub line: Option<usize>,
}

impl From<SegmentMotion> for Segment {
    fn from(motion: SegmentMotion) -> Self {
        Self {
            motion,
            label: None,
            line: None,
        }
    }
}

/// Left or right turn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TurnDirection {
    /// Heading counter-clockwise seen from above (yaw increases), bank left wing down.
    Left,
    /// Heading clockwise (yaw decreases), bank right wing down.
    Right,
}

impl Named for TurnDirection {
    const ALL: &'static [(&'static str, Self)] = &[
        ("left", TurnDirection::Left),
        ("right", TurnDirection::Right),
    ];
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
    /// A swaying base at rest: each Euler angle oscillates about its value at the start,
    /// e(t) = e₀ + A·sin(2πt/T), with an optional heave h(t) = H·(1 − cos 2πt/T_h).
    Sway {
        /// Duration [s] > 0 (a whole number of heave periods with heave).
        duration_s: f64,
        /// Amplitudes [pitch, roll, yaw] [deg] ≥ 0.
        amplitude_deg: [f64; 3],
        /// Periods [pitch, roll, yaw] [s] > 0.
        period_s: [f64; 3],
        /// Heave amplitude H [m] ≥ 0 (the height swings between its start and 2H above).
        heave_m: f64,
        /// Heave period [s] > 0.
        heave_period_s: f64,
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

impl SegmentMotion {
    /// The kind of this segment.
    pub fn kind(&self) -> SegmentKind {
        match self {
            Self::Static { .. } => SegmentKind::Static,
            Self::Uniform { .. } => SegmentKind::Uniform,
            Self::Accelerate { .. } => SegmentKind::Accelerate,
            Self::Decelerate { .. } => SegmentKind::Decelerate,
            Self::Turn { .. } => SegmentKind::Turn,
            Self::Climb { .. } => SegmentKind::Climb,
            Self::Dive { .. } => SegmentKind::Dive,
            Self::Custom { .. } => SegmentKind::Custom,
            Self::Sway { .. } => SegmentKind::Sway,
        }
    }
}

/// The kind of a segment, as written in `kind = "..."`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SegmentKind {
    /// See [`SegmentMotion::Static`].
    Static,
    /// See [`SegmentMotion::Uniform`].
    Uniform,
    /// See [`SegmentMotion::Accelerate`].
    Accelerate,
    /// See [`SegmentMotion::Decelerate`].
    Decelerate,
    /// See [`SegmentMotion::Turn`].
    Turn,
    /// See [`SegmentMotion::Climb`].
    Climb,
    /// See [`SegmentMotion::Dive`].
    Dive,
    /// See [`SegmentMotion::Custom`].
    Custom,
    /// See [`SegmentMotion::Sway`].
    Sway,
}

impl Named for SegmentKind {
    const ALL: &'static [(&'static str, Self)] = &[
        ("static", SegmentKind::Static),
        ("uniform", SegmentKind::Uniform),
        ("accelerate", SegmentKind::Accelerate),
        ("decelerate", SegmentKind::Decelerate),
        ("turn", SegmentKind::Turn),
        ("climb", SegmentKind::Climb),
        ("dive", SegmentKind::Dive),
        ("custom", SegmentKind::Custom),
        ("sway", SegmentKind::Sway),
    ];
}

/// What a segment parameter holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamValue {
    /// One number.
    Number,
    /// Three numbers (pitch, roll, yaw).
    Triple,
    /// One of these words.
    Choice(&'static [&'static str]),
}

/// One parameter of a segment kind: its key, how people call it, its unit, what a new segment starts
/// with, and whether the kind needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// The key in a scenario file.
    pub key: &'static str,
    /// A short label for forms.
    pub label: &'static str,
    /// The unit as shown after a field ("" for words).
    pub unit: &'static str,
    /// The value a new segment starts with, as typed ("" = left out).
    pub default: &'static str,
    /// Whether every segment of the kind must give it. Keys of an either-or pair (`duration_s` or
    /// `to_speed_mps`) are not required one by one; [`SegmentKind::one_of`] names the pair.
    pub required: bool,
    /// What it holds.
    pub value: ParamValue,
}

const fn num(
    key: &'static str,
    label: &'static str,
    unit: &'static str,
    default: &'static str,
    required: bool,
) -> ParamSpec {
    ParamSpec {
        key,
        label,
        unit,
        default,
        required,
        value: ParamValue::Number,
    }
}

const DURATION: [ParamSpec; 1] = [num("duration_s", "Duration", "s", "10", true)];
const SPEED_CHANGE: [ParamSpec; 3] = [
    num("accel_mps2", "Acceleration", "m/s²", "1", true),
    num("duration_s", "Duration (or)", "s", "10", false),
    num("to_speed_mps", "To speed (or)", "m/s", "", false),
];
const TURN: [ParamSpec; 4] = [
    ParamSpec {
        key: "direction",
        label: "Direction",
        unit: "",
        default: "left",
        required: true,
        value: ParamValue::Choice(&["left", "right"]),
    },
    num("angle_deg", "Heading change", "°", "90", true),
    num("duration_s", "Steady turn", "s", "30", true),
    num("roll_s", "Roll-in / roll-out", "s", "3", false),
];
const CLIMB: [ParamSpec; 3] = [
    num("angle_deg", "Flight-path angle", "°", "10", true),
    num("pitch_s", "Pull-up / level-off", "s", "4", true),
    num("duration_s", "Straight part", "s", "20", true),
];
const CUSTOM: [ParamSpec; 3] = [
    num("duration_s", "Duration", "s", "10", true),
    ParamSpec {
        key: "euler_rate_dps",
        label: "Euler rates pitch, roll, yaw",
        unit: "°/s",
        default: "0, 0, 0",
        required: false,
        value: ParamValue::Triple,
    },
    num("accel_mps2", "Acceleration", "m/s²", "0", false),
];

const SWAY: [ParamSpec; 5] = [
    num("duration_s", "Duration", "s", "300", true),
    ParamSpec {
        key: "amplitude_deg",
        label: "Amplitude pitch, roll, yaw",
        unit: "°",
        default: "2, 3, 1",
        required: true,
        value: ParamValue::Triple,
    },
    ParamSpec {
        key: "period_s",
        label: "Period pitch, roll, yaw",
        unit: "s",
        default: "8, 10, 15",
        required: true,
        value: ParamValue::Triple,
    },
    num("heave_m", "Heave", "m", "", false),
    num("heave_period_s", "Heave period", "s", "", false),
];

impl SegmentKind {
    /// The label of the kind in menus.
    pub fn label(self) -> &'static str {
        match self {
            SegmentKind::Static => "Static",
            SegmentKind::Uniform => "Uniform",
            SegmentKind::Accelerate => "Accelerate",
            SegmentKind::Decelerate => "Decelerate",
            SegmentKind::Turn => "Turn",
            SegmentKind::Climb => "Climb",
            SegmentKind::Dive => "Dive",
            SegmentKind::Custom => "Custom",
            SegmentKind::Sway => "Sway",
        }
    }

    /// The parameters of the kind (besides `kind` and `label`), in the order forms show them.
    pub fn params(self) -> &'static [ParamSpec] {
        match self {
            SegmentKind::Static | SegmentKind::Uniform => &DURATION,
            SegmentKind::Accelerate | SegmentKind::Decelerate => &SPEED_CHANGE,
            SegmentKind::Turn => &TURN,
            SegmentKind::Climb | SegmentKind::Dive => &CLIMB,
            SegmentKind::Custom => &CUSTOM,
            SegmentKind::Sway => &SWAY,
        }
    }

    /// A pair of keys of which exactly one must be given, if the kind has one.
    pub fn one_of(self) -> Option<[&'static str; 2]> {
        matches!(self, SegmentKind::Accelerate | SegmentKind::Decelerate)
            .then_some(["duration_s", "to_speed_mps"])
    }
}

/// The bank angle [rad] of a coordinated turn at `speed` [m/s] and turn rate `rate` [rad/s], with the
/// normal gravity at latitude `lat` [rad] and height [m]: g·tan γ = v·ω (paper eq. 3). The planner banks
/// a turn's steady part by this, with the scenario's initial latitude and the turn's starting height.
pub fn coordinated_bank(speed: f64, rate: f64, lat: f64, height: f64) -> f64 {
    (speed * rate / crate::earth::gravity(lat, height)).atan()
}

/// The turn rate [rad/s] a coordinated turn at `speed` [m/s] > 0 has at bank `bank` [rad]: the inverse of
/// [`coordinated_bank`], for a turn given by its bank instead of its duration.
pub fn coordinated_rate(speed: f64, bank: f64, lat: f64, height: f64) -> f64 {
    crate::earth::gravity(lat, height) * bank.tan() / speed
}
