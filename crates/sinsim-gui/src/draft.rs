//! The scenario as the editor holds it: every field as the text the user typed, so that a half-typed or
//! wrong value can be shown with its message instead of being lost. A draft becomes a scenario by writing
//! the CLI's TOML and parsing it with the library, so the GUI applies exactly the CLI's rules and messages,
//! and a file saved by the GUI runs unchanged in `sinsim run`.

use sinsim::motion::ParamSpec;
use sinsim::scenario::{Scenario, ScenarioError};
use sinsim::{Named, SegmentKind};
use std::collections::BTreeMap;
use toml::{Table, Value};

/// The parameters of the segment kind named `kind`, from the library's description of the kinds (none
/// for an unknown name, which the library's parser then reports).
pub fn params(kind: &str) -> &'static [ParamSpec] {
    SegmentKind::from_name(kind).map_or(&[], SegmentKind::params)
}

/// The initial-state fields: key, label, unit.
pub const INITIAL: [(&str, &str, &str); 7] = [
    ("lat_deg", "Latitude", "°"),
    ("lon_deg", "Longitude", "°"),
    ("height_m", "Height", "m"),
    ("speed_mps", "Speed", "m/s"),
    ("pitch_deg", "Pitch", "°"),
    ("roll_deg", "Roll", "°"),
    ("yaw_deg", "Yaw (ccw from north)", "°"),
];

/// One segment as typed.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentDraft {
    /// TOML kind name.
    pub kind: String,
    /// Free label.
    pub label: String,
    /// Parameter text by key (keys of [`params`]).
    pub values: BTreeMap<String, String>,
}

impl SegmentDraft {
    /// A new segment of `kind` with the default parameters.
    pub fn new(kind: &str) -> Self {
        Self {
            kind: kind.to_string(),
            label: String::new(),
            values: params(kind)
                .iter()
                .map(|p| (p.key.to_string(), p.default.to_string()))
                .collect(),
        }
    }

    /// A one-line description for the segment list ("turn left 90°, 30 s").
    pub fn summary(&self) -> String {
        let v = |k: &str| self.values.get(k).map(String::as_str).unwrap_or("");
        let unit = |k: &str, u: &str| {
            let s = v(k);
            if s.is_empty() {
                String::new()
            } else {
                format!(" {s}{u}")
            }
        };
        match self.kind.as_str() {
            "turn" => format!(
                "turn {}{}, {} s",
                v("direction"),
                unit("angle_deg", "°"),
                v("duration_s")
            ),
            "climb" | "dive" => format!(
                "{}{}, {} s",
                self.kind,
                unit("angle_deg", "°"),
                v("duration_s")
            ),
            "accelerate" | "decelerate" => {
                let end = if v("to_speed_mps").is_empty() {
                    format!("{} s", v("duration_s"))
                } else {
                    format!("to {} m/s", v("to_speed_mps"))
                };
                format!("{}{}, {end}", self.kind, unit("accel_mps2", " m/s²"))
            }
            _ => format!("{} {} s", self.kind, v("duration_s")),
        }
    }
}

/// The whole scenario as typed.
#[derive(Debug, Clone, PartialEq)]
pub struct Draft {
    /// `name`.
    pub name: String,
    /// `seed`.
    pub seed: String,
    /// `[initial]` fields by key.
    pub initial: BTreeMap<String, String>,
    /// `[imu] rate_hz`.
    pub rate_hz: String,
    /// `[imu] preset`.
    pub preset: String,
    /// Every `[imu.gyro]` / `[imu.accel]` term; empty terms take the preset's values.
    pub sensor: crate::sensor_draft::SensorDraft,
    /// `[nav] subsamples`.
    pub subsamples: String,
    /// `[nav] vertical`: "free" or "damped".
    pub vertical: String,
    /// `[output] times_s` as comma-separated seconds (empty: the paper's Table 2 times).
    pub times: String,
    /// The segments.
    pub segments: Vec<SegmentDraft>,
    /// `[gnss]` and `[fusion]`.
    pub aiding: crate::aiding_draft::AidingDraft,
    /// `[alignment]`.
    pub align: crate::align_draft::AlignDraft,
    /// Everything of a loaded file the editor does not show (`description`, `[output]`,
    /// `[nav.initial_error]`, other sensor keys, …), written back unchanged.
    pub rest: Table,
}

/// A field whose text is not a value of its type.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldError {
    /// 1-based segment number, for a segment's field.
    pub segment: Option<usize>,
    /// The TOML key.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

/// Why a draft is not a valid scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum DraftError {
    /// A field is not a number (found before the scenario rules are applied).
    Field(FieldError),
    /// The scenario rules (the CLI's message).
    Scenario(ScenarioError),
}

impl DraftError {
    /// The segment the error belongs to, if any.
    pub fn segment(&self) -> Option<usize> {
        match self {
            DraftError::Field(f) => f.segment,
            DraftError::Scenario(s) => s.segment,
        }
    }

    /// The message without the file name and line (the GUI shows where).
    pub fn message(&self) -> String {
        match self {
            DraftError::Field(f) => f.message.clone(),
            DraftError::Scenario(s) => s.message.clone(),
        }
    }
}

impl std::fmt::Display for DraftError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.segment() {
            Some(n) => write!(f, "segment {n}: {}", self.message()),
            None => write!(f, "{}", self.message()),
        }
    }
}

pub(crate) fn number(
    text: &str,
    key: &str,
    segment: Option<usize>,
) -> Result<Option<Value>, DraftError> {
    let t = text.trim();
    if t.is_empty() {
        return Ok(None);
    }
    if let Ok(i) = t.parse::<i64>() {
        return Ok(Some(Value::Integer(i)));
    }
    match t.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(Some(Value::Float(x))),
        _ => Err(DraftError::Field(FieldError {
            segment,
            key: key.to_string(),
            message: format!("`{key}` = \"{t}\" is not a number"),
        })),
    }
}

pub(crate) fn text_of(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Integer(i) => i.to_string(),
        // As TOML writes it: a whole float keeps its ".0" (34.0, not 34).
        Value::Float(x) if x.fract() == 0.0 && x.abs() < 1e15 => format!("{x:.1}"),
        Value::Float(x) => x.to_string(),
        Value::Boolean(b) => b.to_string(),
        Value::Array(a) => a.iter().map(text_of).collect::<Vec<_>>().join(", "),
        other => other.to_string(),
    }
}

pub(crate) fn sub_table<'a>(t: &'a mut Table, key: &str) -> &'a mut Table {
    let v = t
        .entry(key.to_string())
        .or_insert_with(|| Value::Table(Table::new()));
    if !v.is_table() {
        *v = Value::Table(Table::new());
    }
    v.as_table_mut().expect("just made a table")
}

impl Default for Draft {
    fn default() -> Self {
        let initial = [
            ("lat_deg", "34.0"),
            ("lon_deg", "108.9"),
            ("height_m", "100"),
            ("speed_mps", "50"),
            ("pitch_deg", "0"),
            ("roll_deg", "0"),
            ("yaw_deg", "0"),
        ];
        Self {
            name: "gui-scenario".into(),
            seed: "1".into(),
            initial: initial
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
            rate_hz: "100".into(),
            preset: "tactical".into(),
            sensor: Default::default(),
            subsamples: "2".into(),
            vertical: "damped".into(),
            times: String::new(),
            segments: vec![
                SegmentDraft::new("uniform"),
                SegmentDraft::new("turn"),
                SegmentDraft::new("uniform"),
            ],
            aiding: Default::default(),
            align: Default::default(),
            rest: Table::new(),
        }
    }
}

impl Draft {
    /// The draft as the CLI's scenario TOML, or the first field that is not a number.
    pub fn to_toml(&self) -> Result<String, DraftError> {
        let mut root = self.rest.clone();
        root.remove("segment");
        self.aiding.write(&mut root)?;
        self.align.write(&mut root)?;
        root.insert("name".into(), Value::String(self.name.clone()));
        if let Some(v) = number(&self.seed, "seed", None)? {
            root.insert("seed".into(), v);
        }
        {
            let init = sub_table(&mut root, "initial");
            for (k, _, _) in INITIAL {
                init.remove(k);
                if let Some(v) = number(self.initial.get(k).map_or("", |s| s), k, None)? {
                    init.insert(k.into(), v);
                }
            }
        }
        {
            let imu = sub_table(&mut root, "imu");
            imu.remove("rate_hz");
            if let Some(v) = number(&self.rate_hz, "rate_hz", None)? {
                imu.insert("rate_hz".into(), v);
            }
            imu.insert("preset".into(), Value::String(self.preset.clone()));
            self.sensor.write(imu)?;
        }
        {
            let nav = sub_table(&mut root, "nav");
            nav.remove("subsamples");
            if let Some(v) = number(&self.subsamples, "subsamples", None)? {
                nav.insert("subsamples".into(), v);
            }
            nav.insert("vertical".into(), Value::String(self.vertical.clone()));
        }
        {
            let out = sub_table(&mut root, "output");
            out.remove("times_s");
            if !self.times.trim().is_empty() {
                let mut arr = Vec::new();
                for part in self.times.split(',') {
                    arr.push(number(part, "times_s", None)?.ok_or_else(|| {
                        DraftError::Field(FieldError {
                            segment: None,
                            key: "times_s".into(),
                            message: format!(
                                "Table 2 times \"{}\": give seconds separated by commas",
                                self.times
                            ),
                        })
                    })?);
                }
                out.insert("times_s".into(), Value::Array(arr));
            }
            if out.is_empty() {
                root.remove("output");
            }
        }
        let mut segs = Vec::new();
        for (i, s) in self.segments.iter().enumerate() {
            let n = Some(i + 1);
            let mut t = Table::new();
            t.insert("kind".into(), Value::String(s.kind.clone()));
            if !s.label.trim().is_empty() {
                t.insert("label".into(), Value::String(s.label.clone()));
            }
            for (k, text) in &s.values {
                let text = text.trim();
                if text.is_empty() {
                    continue;
                }
                // The kind's own description of the key says whether it holds three numbers.
                let triple = sinsim::SegmentKind::from_name(&s.kind).is_some_and(|kind| {
                    kind.params().iter().any(|p| {
                        p.key == k.as_str() && p.value == sinsim::motion::ParamValue::Triple
                    })
                });
                let v = match k.as_str() {
                    "direction" => Value::String(text.to_string()),
                    _ if triple => {
                        let mut arr = Vec::new();
                        for part in text.split(',') {
                            arr.push(number(part, k, n)?.ok_or_else(|| {
                                DraftError::Field(FieldError {
                                    segment: n,
                                    key: k.clone(),
                                    message: format!(
                                        "`{k}` = \"{text}\": give three numbers, pitch, roll, yaw"
                                    ),
                                })
                            })?);
                        }
                        Value::Array(arr)
                    }
                    _ => number(text, k, n)?.expect("not empty"),
                };
                t.insert(k.clone(), v);
            }
            segs.push(Value::Table(t));
        }
        root.insert("segment".into(), Value::Array(segs));
        Ok(toml::to_string(&root).expect("a table always serializes"))
    }

    /// The scenario, checked by the library's rules (the CLI's messages).
    pub fn scenario(&self) -> Result<Scenario, DraftError> {
        let text = self.to_toml()?;
        Scenario::from_toml_str(&text, "editor").map_err(DraftError::Scenario)
    }

    /// A draft of a scenario file's text. The file is first checked by the library, so a file the CLI
    /// refuses is refused here with the same message.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        Scenario::from_toml_str(text, origin)?;
        let mut root: Table = toml::from_str(text).map_err(|e| ScenarioError {
            origin: origin.to_string(),
            line: None,
            column: None,
            segment: None,
            message: e.to_string(),
        })?;
        let mut d = Draft {
            segments: Vec::new(),
            ..Draft::default()
        };
        let take = |t: &mut Table, k: &str| t.remove(k).map(|v| text_of(&v));
        d.name = take(&mut root, "name").unwrap_or_else(|| "scenario".into());
        d.seed = take(&mut root, "seed").unwrap_or_else(|| "0".into());
        {
            let init = sub_table(&mut root, "initial");
            for (k, _, _) in INITIAL {
                d.initial
                    .insert(k.to_string(), take(init, k).unwrap_or_default());
            }
        }
        {
            let imu = sub_table(&mut root, "imu");
            d.rate_hz = take(imu, "rate_hz").unwrap_or_else(|| "200".into());
            d.preset = take(imu, "preset").unwrap_or_else(|| "ideal".into());
            d.sensor = crate::sensor_draft::SensorDraft::read(imu);
        }
        {
            let nav = sub_table(&mut root, "nav");
            d.subsamples = take(nav, "subsamples").unwrap_or_else(|| "2".into());
            d.vertical = take(nav, "vertical").unwrap_or_else(|| "free".into());
        }
        if let Some(Value::Table(out)) = root.get_mut("output") {
            d.times = take(out, "times_s").unwrap_or_default();
        }
        d.aiding = crate::aiding_draft::AidingDraft::read(&mut root);
        d.align = crate::align_draft::AlignDraft::read(&mut root);
        if let Some(Value::Array(segs)) = root.remove("segment") {
            for s in segs {
                let Value::Table(mut t) = s else { continue };
                let kind = take(&mut t, "kind").unwrap_or_default();
                let label = take(&mut t, "label").unwrap_or_default();
                let mut values: BTreeMap<String, String> = params(&kind)
                    .iter()
                    .map(|p| (p.key.to_string(), String::new()))
                    .collect();
                for (k, v) in t {
                    values.insert(k, text_of(&v));
                }
                d.segments.push(SegmentDraft {
                    kind,
                    label,
                    values,
                });
            }
        }
        // Drop tables left empty by the fields taken out.
        for key in ["initial", "imu", "nav", "output", "gnss", "fusion"] {
            if let Some(Value::Table(t)) = root.get_mut(key) {
                t.retain(|_, v| !v.as_table().is_some_and(Table::is_empty));
                if t.is_empty() {
                    root.remove(key);
                }
            }
        }
        d.rest = root;
        Ok(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_draft_is_a_valid_scenario() {
        let s = Draft::default().scenario().unwrap();
        assert_eq!(s.segments.len(), 3);
        assert_eq!(s.imu.rate_hz, 100.0);
    }

    #[test]
    fn bad_number_names_segment_and_key() {
        let mut d = Draft::default();
        d.segments[1]
            .values
            .insert("angle_deg".into(), "ninety".into());
        let e = d.scenario().unwrap_err();
        assert_eq!(e.segment(), Some(2));
        assert_eq!(e.message(), "`angle_deg` = \"ninety\" is not a number");
    }

    #[test]
    fn scenario_rules_come_from_the_library() {
        let mut d = Draft::default();
        d.segments[1].values.insert("angle_deg".into(), "-5".into());
        let e = d.scenario().unwrap_err();
        assert_eq!(e.segment(), Some(2));
        assert!(matches!(e, DraftError::Scenario(_)), "{e}");
    }

    /// Every example loads into a draft and writes back a scenario equal to the original.
    #[test]
    fn examples_round_trip_through_the_draft() {
        for text in [
            include_str!("../../../examples/paper.toml"),
            include_str!("../../../examples/car.toml"),
            include_str!("../../../examples/aerobatic.toml"),
            include_str!("../../../examples/tactical-flight.toml"),
            include_str!("../../../examples/ship-24h.toml"),
            include_str!("../../../examples/car-gnss.toml"),
        ] {
            let orig = Scenario::from_toml_str(text, "x").unwrap();
            let d = Draft::from_toml(text, "x").unwrap();
            let mut back = d.scenario().unwrap();
            let mut o = orig.clone();
            for s in o.segments.iter_mut().chain(back.segments.iter_mut()) {
                s.line = None;
            }
            o.origin = back.origin.clone();
            assert_eq!(back.segments, o.segments);
            assert_eq!(back.imu, o.imu);
            assert_eq!(back.nav, o.nav);
            assert_eq!(back.output, o.output);
            assert_eq!(back.initial, o.initial);
            assert_eq!(back.seed, o.seed);
            assert_eq!(back.gnss, o.gnss);
            assert_eq!(back.fusion, o.fusion);
        }
    }
}
