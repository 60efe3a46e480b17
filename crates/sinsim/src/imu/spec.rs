//! The `[imu.gyro]` and `[imu.accel]` keys: names, units and rules, and how they override a preset.

use super::model::{ImuErrorModel, TriadErrors};
use super::units::*;
use std::collections::BTreeMap;
use toml::{Spanned, Value};

/// The quantity a key sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    Bias,
    TurnOn,
    Scale,
    TurnOnScale,
    Misalign,
    White,
    GmSigma,
    GmTau,
    RandomWalk,
    Lsb,
    Range,
    GSensitivity,
}

impl Quantity {
    fn what(self) -> &'static str {
        match self {
            Quantity::Bias => "the constant bias",
            Quantity::TurnOn => "the turn-on bias σ",
            Quantity::Scale => "the scale-factor error",
            Quantity::TurnOnScale => "the turn-on scale-factor σ",
            Quantity::Misalign => "the misalignment",
            Quantity::White => "the white noise (random walk of the increments)",
            Quantity::GmSigma => "the bias instability σ",
            Quantity::GmTau => "the bias correlation time",
            Quantity::RandomWalk => "the bias random walk",
            Quantity::Lsb => "the quantization step",
            Quantity::Range => "the measurement range",
            Quantity::GSensitivity => "the g-sensitivity",
        }
    }

    /// The rule a value must satisfy, as a predicate and its wording.
    fn rule(self) -> (fn(f64) -> bool, &'static str) {
        match self {
            Quantity::Bias | Quantity::Scale | Quantity::Misalign | Quantity::GSensitivity => {
                (|_| true, "any finite number")
            }
            Quantity::TurnOn
            | Quantity::TurnOnScale
            | Quantity::White
            | Quantity::GmSigma
            | Quantity::RandomWalk
            | Quantity::Lsb => (|v| v >= 0.0, ">= 0 (a standard deviation or step)"),
            Quantity::GmTau => (|v| v > 0.0, "> 0 seconds"),
            Quantity::Range => (|v| v > 0.0, "> 0"),
        }
    }

    /// The largest magnitude [SI] a value may have for `sensor`: far beyond any real sensor (a consumer
    /// MEMS gyro's turn-on bias is ~0.3 rad/s), so that only a typo or a unit mix-up is refused, and every
    /// later stage stays finite.
    fn ceiling(self, sensor: Sensor) -> f64 {
        let gyro = sensor == Sensor::Gyro;
        match self {
            // 10 rad/s (573 °/s) or 1000 m/s² (100 g).
            Quantity::Bias | Quantity::TurnOn | Quantity::GmSigma => {
                if gyro {
                    10.0
                } else {
                    1000.0
                }
            }
            // 10 % and 0.1 rad (5.7°).
            Quantity::Scale | Quantity::TurnOnScale | Quantity::Misalign => 0.1,
            // 1 rad/√s or 100 m/s/√s of white noise; the same per √s of random walk.
            Quantity::White | Quantity::RandomWalk => {
                if gyro {
                    1.0
                } else {
                    100.0
                }
            }
            // Up to a year.
            Quantity::GmTau => 3.2e7,
            // 1 rad or 100 m/s per count.
            Quantity::Lsb => {
                if gyro {
                    1.0
                } else {
                    100.0
                }
            }
            // 1000 rad/s or 1e5 m/s².
            Quantity::Range => {
                if gyro {
                    1000.0
                } else {
                    1e5
                }
            }
            // 0.1 rad/s per m/s².
            Quantity::GSensitivity => 0.1,
        }
    }

    /// Accepted array lengths (a scalar is always accepted and means every element).
    fn lengths(self) -> &'static [usize] {
        match self {
            Quantity::Misalign => &[6],
            Quantity::GSensitivity => &[3, 9],
            _ => &[3],
        }
    }
}

/// One accepted key: name, quantity, the factor from the key's unit to SI, and the unit as shown.
struct Key(&'static str, Quantity, f64, &'static str);

const GYRO_KEYS: &[Key] = &[
    Key("bias_dph", Quantity::Bias, DEG_PER_HOUR, "°/h"),
    Key("bias_dps", Quantity::Bias, DEG_PER_S, "°/s"),
    Key("turn_on_bias_dph", Quantity::TurnOn, DEG_PER_HOUR, "°/h"),
    Key("turn_on_bias_dps", Quantity::TurnOn, DEG_PER_S, "°/s"),
    Key("scale_ppm", Quantity::Scale, PPM, "ppm"),
    Key("turn_on_scale_ppm", Quantity::TurnOnScale, PPM, "ppm"),
    Key("misalign_arcsec", Quantity::Misalign, ARCSEC, "arcsec"),
    Key("misalign_urad", Quantity::Misalign, 1e-6, "µrad"),
    Key("arw_dpsh", Quantity::White, DEG_PER_SQRT_HOUR, "°/√h"),
    Key(
        "arw_dphpsqrthz",
        Quantity::White,
        DEG_PER_HOUR_PER_SQRT_HZ,
        "°/h/√Hz",
    ),
    Key(
        "bias_instability_dph",
        Quantity::GmSigma,
        DEG_PER_HOUR,
        "°/h",
    ),
    Key("correlation_s", Quantity::GmTau, 1.0, "s"),
    Key(
        "rrw_dphpsh",
        Quantity::RandomWalk,
        DEG_PER_HOUR_PER_SQRT_HOUR,
        "°/h/√h",
    ),
    Key("lsb_rad", Quantity::Lsb, 1.0, "rad"),
    Key("lsb_arcsec", Quantity::Lsb, ARCSEC, "arcsec"),
    Key("range_dps", Quantity::Range, DEG_PER_S, "°/s"),
    Key(
        "g_sensitivity_dphpg",
        Quantity::GSensitivity,
        DEG_PER_HOUR / G0,
        "°/h/g",
    ),
];

const ACCEL_KEYS: &[Key] = &[
    Key("bias_mg", Quantity::Bias, MILLI_G, "mg"),
    Key("bias_ug", Quantity::Bias, MICRO_G, "µg"),
    Key("bias_mps2", Quantity::Bias, 1.0, "m/s²"),
    Key("turn_on_bias_mg", Quantity::TurnOn, MILLI_G, "mg"),
    Key("turn_on_bias_ug", Quantity::TurnOn, MICRO_G, "µg"),
    Key("scale_ppm", Quantity::Scale, PPM, "ppm"),
    Key("turn_on_scale_ppm", Quantity::TurnOnScale, PPM, "ppm"),
    Key("misalign_arcsec", Quantity::Misalign, ARCSEC, "arcsec"),
    Key("misalign_urad", Quantity::Misalign, 1e-6, "µrad"),
    Key("vrw_mg_psqrthz", Quantity::White, MILLI_G, "mg/√Hz"),
    Key("vrw_ug_psqrthz", Quantity::White, MICRO_G, "µg/√Hz"),
    Key(
        "vrw_mps_psqrth",
        Quantity::White,
        MPS_PER_SQRT_HOUR,
        "m/s/√h",
    ),
    Key("bias_instability_mg", Quantity::GmSigma, MILLI_G, "mg"),
    Key("bias_instability_ug", Quantity::GmSigma, MICRO_G, "µg"),
    Key("correlation_s", Quantity::GmTau, 1.0, "s"),
    Key("rrw_ug_psqrts", Quantity::RandomWalk, MICRO_G, "µg/√s"),
    Key("rrw_mps2_psqrts", Quantity::RandomWalk, 1.0, "m/s²/√s"),
    Key("lsb_mps", Quantity::Lsb, 1.0, "m/s"),
    Key("range_g", Quantity::Range, G0, "g"),
];

/// Which triad a table describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sensor {
    /// `[imu.gyro]`.
    Gyro,
    /// `[imu.accel]`.
    Accel,
}

impl Sensor {
    fn keys(self) -> &'static [Key] {
        match self {
            Sensor::Gyro => GYRO_KEYS,
            Sensor::Accel => ACCEL_KEYS,
        }
    }
    /// The table's name in the file.
    pub fn section(self) -> &'static str {
        match self {
            Sensor::Gyro => "[imu.gyro]",
            Sensor::Accel => "[imu.accel]",
        }
    }
    /// Every key the table accepts.
    pub fn key_names(self) -> Vec<&'static str> {
        self.keys().iter().map(|k| k.0).collect()
    }
}

/// A key table as read from the file, with the byte span of every value.
pub type KeyTable = BTreeMap<String, Spanned<Value>>;

/// An error in a key table: the byte offset of the offending value, and the message.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecError {
    /// Byte offset in the scenario text, when known.
    pub offset: Option<usize>,
    /// What is wrong and what is allowed.
    pub message: String,
}

/// `x` to 5 significant digits, for a limit in a message.
fn short(x: f64) -> String {
    let r: f64 = format!("{x:.4e}").parse().unwrap_or(x);
    format!("{r}")
}

fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(f) => Some(*f),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// Reads a scalar or an array of one of `lengths`, in the key's unit.
fn values(key: &str, section: &str, v: &Value, lengths: &[usize]) -> Result<Vec<f64>, String> {
    let allowed = || {
        let l: Vec<String> = lengths.iter().map(|n| n.to_string()).collect();
        format!("a number or an array of {} numbers", l.join(" or "))
    };
    match v {
        Value::Array(a) => {
            if !lengths.contains(&a.len()) {
                return Err(format!(
                    "{section} `{key}` has {} values; allowed: {}",
                    a.len(),
                    allowed()
                ));
            }
            a.iter()
                .map(|x| {
                    number(x).ok_or_else(|| {
                        format!(
                            "{section} `{key}` holds a non-number; allowed: {}",
                            allowed()
                        )
                    })
                })
                .collect()
        }
        other => number(other)
            .map(|x| vec![x])
            .ok_or_else(|| format!("{section} `{key}` must be {}", allowed())),
    }
}

/// Applies the keys of `table` on top of `model` (usually a preset's), checking names, types, ranges and
/// that no quantity is given twice.
pub fn apply(model: &mut ImuErrorModel, sensor: Sensor, table: &KeyTable) -> Result<(), SpecError> {
    let section = sensor.section();
    let mut seen: Vec<(Quantity, &str)> = Vec::new();
    for (name, spanned) in table {
        let offset = Some(spanned.span().start);
        let err = |message: String| SpecError { offset, message };
        let Some(key) = sensor.keys().iter().find(|k| k.0 == name) else {
            return Err(err(format!(
                "unknown key `{name}` in {section}; allowed: {}",
                sensor.key_names().join(", ")
            )));
        };
        if let Some((_, other)) = seen.iter().find(|(q, _)| *q == key.1) {
            return Err(err(format!(
                "{section} `{other}` and `{name}` both give {}; use one of them",
                key.1.what()
            )));
        }
        seen.push((key.1, name.as_str()));
        let raw = values(name, section, spanned.get_ref(), key.1.lengths()).map_err(err)?;
        let (ok, rule) = key.1.rule();
        for x in &raw {
            if !x.is_finite() {
                return Err(err(format!(
                    "{section} `{name}` = {x} is not a finite number; allowed: {rule}"
                )));
            }
            if !ok(*x) {
                return Err(err(format!(
                    "{section} `{name}` = {x} is out of range; allowed: {rule}"
                )));
            }
            let limit = key.1.ceiling(sensor) / key.2;
            if x.abs() > limit {
                return Err(err(format!(
                    "{section} `{name}` = {} is out of range; allowed: |{name}| <= {} (larger than any \
                     real sensor's: a typo or a unit?)",
                    crate::names::shown_number(*x),
                    short(limit)
                )));
            }
        }
        let si: Vec<f64> = raw.iter().map(|x| x * key.2).collect();
        let triad: &mut TriadErrors = match sensor {
            Sensor::Gyro => &mut model.gyro,
            Sensor::Accel => &mut model.accel,
        };
        let axes = |v: &[f64]| -> [f64; 3] {
            if v.len() == 1 {
                [v[0]; 3]
            } else {
                [v[0], v[1], v[2]]
            }
        };
        match key.1 {
            Quantity::Bias => triad.bias = axes(&si),
            Quantity::TurnOn => triad.turn_on_sigma = axes(&si),
            Quantity::Scale => triad.scale = axes(&si),
            Quantity::TurnOnScale => triad.turn_on_scale_sigma = axes(&si),
            Quantity::Misalign => {
                triad.misalign = if si.len() == 1 {
                    [si[0]; 6]
                } else {
                    [si[0], si[1], si[2], si[3], si[4], si[5]]
                }
            }
            Quantity::White => triad.white = axes(&si),
            Quantity::GmSigma => triad.gm_sigma = axes(&si),
            Quantity::GmTau => triad.gm_tau = axes(&si),
            Quantity::RandomWalk => triad.random_walk = axes(&si),
            Quantity::Lsb => triad.lsb = axes(&si),
            Quantity::Range => triad.range = axes(&si),
            Quantity::GSensitivity => {
                model.g_sensitivity = match si.len() {
                    1 => nalgebra::Matrix3::identity() * si[0],
                    3 => nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(
                        si[0], si[1], si[2],
                    )),
                    _ => nalgebra::Matrix3::from_row_slice(&si),
                }
            }
        }
    }
    Ok(())
}

/// One error term of a triad as a form edits it: what it is, how many values it takes, and the keys that
/// set it (the first is the usual one) with their units.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// What the term is ("the constant bias").
    pub what: &'static str,
    /// Values a full entry takes: 3 (per axis), 6 (misalignment) or 9 (g-sensitivity, row by row).
    pub len: usize,
    /// The keys (name, unit) that set the term.
    pub keys: Vec<(&'static str, &'static str)>,
}

/// Every error term `sensor` has, in the order of the keys: what a form needs to offer all of them.
pub fn terms(sensor: Sensor) -> Vec<Term> {
    let mut out: Vec<(Quantity, Term)> = Vec::new();
    for k in sensor.keys() {
        match out.iter_mut().find(|(q, _)| *q == k.1) {
            Some((_, t)) => t.keys.push((k.0, k.3)),
            None => out.push((
                k.1,
                Term {
                    what: k.1.what(),
                    len: *k.1.lengths().last().expect("a quantity has a length"),
                    keys: vec![(k.0, k.3)],
                },
            )),
        }
    }
    out.into_iter().map(|(_, t)| t).collect()
}

/// The value of the term that `key` sets, in `key`'s unit, as `model` has it (a preset's, for a form to
/// show beside an empty field); `None` for a key `sensor` does not have.
pub fn value_in(model: &ImuErrorModel, sensor: Sensor, key: &str) -> Option<Vec<f64>> {
    let k = sensor.keys().iter().find(|k| k.0 == key)?;
    let t: &TriadErrors = match sensor {
        Sensor::Gyro => &model.gyro,
        Sensor::Accel => &model.accel,
    };
    let si: Vec<f64> = match k.1 {
        Quantity::Bias => t.bias.to_vec(),
        Quantity::TurnOn => t.turn_on_sigma.to_vec(),
        Quantity::Scale => t.scale.to_vec(),
        Quantity::TurnOnScale => t.turn_on_scale_sigma.to_vec(),
        Quantity::Misalign => t.misalign.to_vec(),
        Quantity::White => t.white.to_vec(),
        Quantity::GmSigma => t.gm_sigma.to_vec(),
        Quantity::GmTau => t.gm_tau.to_vec(),
        Quantity::RandomWalk => t.random_walk.to_vec(),
        Quantity::Lsb => t.lsb.to_vec(),
        Quantity::Range => t.range.to_vec(),
        Quantity::GSensitivity => model.g_sensitivity.transpose().iter().copied().collect(),
    };
    // To 12 significant digits: the unit conversions leave binary noise (500.00000000000006 ppm).
    let round = |x: f64| format!("{x:.11e}").parse::<f64>().unwrap_or(x);
    Some(si.iter().map(|x| round(x / k.2)).collect())
}

/// The terms of `model` that `sensor` has, as the keys that would set them (each quantity under its
/// first key, in that key's unit): what a run uses, preset and overrides together, written so that it can
/// be pasted into a `[imu.gyro]` or `[imu.accel]` table, to 12 significant digits. Terms that are off
/// (zero, or an infinite range) are left out.
pub fn effective(model: &ImuErrorModel, sensor: Sensor) -> Vec<(&'static str, Vec<f64>)> {
    let t: &TriadErrors = match sensor {
        Sensor::Gyro => &model.gyro,
        Sensor::Accel => &model.accel,
    };
    let mut out = Vec::new();
    let mut seen = Vec::new();
    for k in sensor.keys() {
        if seen.contains(&k.1) {
            continue;
        }
        seen.push(k.1);
        match k.1 {
            // The correlation time matters only with a bias instability.
            Quantity::GmTau if t.gm_sigma.iter().all(|x| *x == 0.0) => continue,
            Quantity::Range if t.range.iter().all(|x| x.is_infinite()) => continue,
            _ => {}
        }
        let v = value_in(model, sensor, k.0).expect("the sensor's own key");
        if v.iter().all(|x| *x == 0.0) {
            continue;
        }
        out.push((k.0, v));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imu::presets::Preset;

    /// Every key is offered once, under its term; each term's value reads back in each of its keys'
    /// units: the paper's Table 1 gyro bias 0.85, −0.5, 0.75 °/h is, in °/s,
    /// 0.85/3600, …; the tactical accelerometer's turn-on σ 0.75 mg is 750 µg.
    #[test]
    fn terms_cover_every_key_and_values_read_in_each_unit() {
        for sensor in [Sensor::Gyro, Sensor::Accel] {
            let mut keys: Vec<&str> = terms(sensor)
                .iter()
                .flat_map(|t| t.keys.iter().map(|k| k.0))
                .collect();
            keys.sort_unstable();
            let mut all = sensor.key_names();
            all.sort_unstable();
            assert_eq!(keys, all);
        }
        let g = terms(Sensor::Gyro);
        let mis = g.iter().find(|t| t.keys[0].0 == "misalign_arcsec").unwrap();
        assert_eq!((mis.len, mis.keys[1]), (6, ("misalign_urad", "µrad")));
        let paper = Preset::Paper.model();
        assert_eq!(
            value_in(&paper, Sensor::Gyro, "bias_dph").unwrap(),
            [0.85, -0.5, 0.75]
        );
        let dps = value_in(&paper, Sensor::Gyro, "bias_dps").unwrap();
        assert!((dps[0] - 0.85 / 3600.0).abs() < 1e-15, "{dps:?}");
        let tac = Preset::Tactical.model();
        assert_eq!(
            value_in(&tac, Sensor::Accel, "turn_on_bias_ug").unwrap(),
            [750.0; 3]
        );
        assert_eq!(value_in(&tac, Sensor::Accel, "range_g").unwrap(), [10.0; 3]);
        assert!(value_in(&tac, Sensor::Accel, "arw_dpsh").is_none());
    }

    /// The effective terms of a preset read back through `apply` give the same model.
    #[test]
    fn effective_terms_round_trip_through_the_keys() {
        for preset in [Preset::Paper, Preset::Tactical, Preset::Consumer] {
            let model = preset.model();
            let mut back = ImuErrorModel::default();
            for sensor in [Sensor::Gyro, Sensor::Accel] {
                let table: KeyTable = effective(&model, sensor)
                    .into_iter()
                    .map(|(k, v)| {
                        let arr = Value::Array(v.into_iter().map(Value::Float).collect());
                        (k.to_string(), Spanned::new(0..0, arr))
                    })
                    .collect();
                apply(&mut back, sensor, &table).unwrap();
            }
            let close = |a: &[f64], b: &[f64]| {
                a.iter()
                    .zip(b)
                    .all(|(x, y)| (x - y).abs() <= 1e-12 * x.abs().max(1e-30) || x == y)
            };
            assert!(close(&model.gyro.bias, &back.gyro.bias), "{preset:?}");
            assert!(close(&model.gyro.white, &back.gyro.white), "{preset:?}");
            assert!(
                close(&model.accel.gm_sigma, &back.accel.gm_sigma),
                "{preset:?}"
            );
            assert!(close(&model.accel.range, &back.accel.range), "{preset:?}");
        }
    }
}
