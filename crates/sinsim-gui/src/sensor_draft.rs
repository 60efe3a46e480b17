//! The `[imu.gyro]` and `[imu.accel]` terms as the editor holds them: every term the library has (bias,
//! turn-on bias, scale factor, misalignment, noise, bias instability and its correlation time, random
//! walk, quantization, range, g-sensitivity), each under the key the user picked (its unit), with the
//! values as typed. An empty term takes the preset's value, which the editor shows in the empty fields.

use crate::draft::{number, sub_table, text_of, DraftError, FieldError};
use sinsim::imu::spec::{self, Sensor, Term};
use sinsim::imu::{ImuErrorModel, Preset};
use sinsim::Named;
use toml::{Table, Value};

/// The two triads: the table name and the sensor.
pub const TRIADS: [(&str, Sensor); 2] = [("gyro", Sensor::Gyro), ("accel", Sensor::Accel)];

/// One term as typed.
#[derive(Debug, Clone, PartialEq)]
pub struct TermDraft {
    /// The key it is written under (one of the term's keys: the unit).
    pub key: String,
    /// The values as typed, [`Term::len`] of them; all empty: the preset's.
    pub texts: Vec<String>,
    /// The file gave one value for all: written back as one while the values stay equal.
    pub scalar: bool,
}

/// The terms of both triads as typed, in the order of [`spec::terms`].
#[derive(Debug, Clone, PartialEq)]
pub struct SensorDraft {
    /// Gyro terms.
    pub gyro: Vec<TermDraft>,
    /// Accelerometer terms.
    pub accel: Vec<TermDraft>,
}

impl Default for SensorDraft {
    fn default() -> Self {
        let empty = |s: Sensor| {
            spec::terms(s)
                .iter()
                .map(|t| TermDraft {
                    key: t.keys[0].0.to_string(),
                    texts: vec![String::new(); t.len],
                    scalar: false,
                })
                .collect()
        };
        Self {
            gyro: empty(Sensor::Gyro),
            accel: empty(Sensor::Accel),
        }
    }
}

/// The values of a term from the file's `value` (a scalar means every element; three values of a
/// 9-element g-sensitivity are its diagonal), as the editor's texts.
fn texts_of(v: &Value, len: usize) -> Vec<String> {
    match v {
        Value::Array(a) if a.len() == len => a.iter().map(text_of).collect(),
        Value::Array(a) if a.len() == 3 && len == 9 => (0..9)
            .map(|i| {
                if i % 4 == 0 {
                    text_of(&a[i / 4])
                } else {
                    "0".into()
                }
            })
            .collect(),
        // Any other length: the library has refused the file before the editor reads it.
        other => vec![text_of(other); len],
    }
}

impl SensorDraft {
    /// The triad's terms.
    pub fn triad(&self, sensor: Sensor) -> &[TermDraft] {
        match sensor {
            Sensor::Gyro => &self.gyro,
            Sensor::Accel => &self.accel,
        }
    }

    /// The triad's terms, to edit.
    pub fn triad_mut(&mut self, sensor: Sensor) -> &mut Vec<TermDraft> {
        match sensor {
            Sensor::Gyro => &mut self.gyro,
            Sensor::Accel => &mut self.accel,
        }
    }

    /// Takes the terms out of `imu` (the `[imu]` table of a file the library has accepted).
    pub fn read(imu: &mut Table) -> Self {
        let mut d = Self::default();
        for (name, sensor) in TRIADS {
            let t = sub_table(imu, name);
            for (term, draft) in spec::terms(sensor).iter().zip(d.triad_mut(sensor)) {
                for (key, _) in &term.keys {
                    if let Some(v) = t.remove(*key) {
                        draft.key = key.to_string();
                        draft.texts = texts_of(&v, term.len);
                        draft.scalar = !v.is_array();
                    }
                }
            }
            if t.is_empty() {
                imu.remove(name);
            }
        }
        d
    }

    /// Writes the terms given into `imu`; a term with some values and not others is refused.
    pub fn write(&self, imu: &mut Table) -> Result<(), DraftError> {
        for (name, sensor) in TRIADS {
            let t = sub_table(imu, name);
            for (term, draft) in spec::terms(sensor).iter().zip(self.triad(sensor)) {
                for (key, _) in &term.keys {
                    t.remove(*key);
                }
                if draft.texts.iter().all(|s| s.trim().is_empty()) {
                    continue;
                }
                let key = &draft.key;
                let mut arr = Vec::new();
                for s in &draft.texts {
                    match number(s, key, None)? {
                        Some(v) => arr.push(v),
                        None => {
                            return Err(DraftError::Field(FieldError {
                                segment: None,
                                key: key.clone(),
                                message: format!(
                                    "[imu.{name}] `{key}`: give all {} values or none (none: the \
                                     preset's)",
                                    term.len
                                ),
                            }))
                        }
                    }
                }
                let one = draft.scalar
                    && draft
                        .texts
                        .iter()
                        .all(|x| x.trim() == draft.texts[0].trim());
                let value = if one {
                    arr.swap_remove(0)
                } else {
                    Value::Array(arr)
                };
                t.insert(key.clone(), value);
            }
            if t.is_empty() {
                imu.remove(name);
            }
        }
        Ok(())
    }
}

/// A term's label in the editor: "Gyro constant bias", "Accel. bias instability σ".
pub fn label(sensor: Sensor, term: &Term) -> String {
    let what = term.what.strip_prefix("the ").unwrap_or(term.what);
    match sensor {
        Sensor::Gyro => format!("Gyro {what}"),
        Sensor::Accel => format!("Accel. {what}"),
    }
}

/// The model of the preset called `preset`, whose values the editor shows in the empty fields (none for
/// a name that is not a preset).
pub fn preset_model(preset: &str) -> Option<ImuErrorModel> {
    Preset::from_name(preset).map(|p| p.model())
}

/// The preset's values of the term under `key`, as the editor shows them in empty fields ("" where the
/// preset has none, an infinite range as "none").
pub fn preset_hints(
    model: Option<&ImuErrorModel>,
    sensor: Sensor,
    key: &str,
    len: usize,
) -> Vec<String> {
    let values = model.and_then(|m| spec::value_in(m, sensor, key));
    (0..len)
        .map(|i| match values.as_ref().and_then(|v| v.get(i)) {
            Some(x) if x.is_infinite() => "none".into(),
            Some(x) => sinsim::names::shown_number(*x),
            None => String::new(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file's terms come back as they were written, in the key (unit) the file used; a scalar fills
    /// every axis; three g-sensitivity values are the diagonal.
    #[test]
    fn terms_read_and_write_in_the_files_keys() {
        let mut imu: Table = toml::from_str(
            "[gyro]\nbias_dps = [0.1, 0.2, 0.3]\nscale_ppm = 100\ng_sensitivity_dphpg = [1, 2, 3]\n\
             [accel]\nmisalign_urad = [1, 2, 3, 4, 5, 6]\nrange_g = 8\n",
        )
        .unwrap();
        let d = SensorDraft::read(&mut imu);
        assert!(imu.is_empty(), "{imu:?}");
        let find = |ts: &[TermDraft], key: &str| ts.iter().find(|t| t.key == key).unwrap().clone();
        assert_eq!(find(&d.gyro, "bias_dps").texts, ["0.1", "0.2", "0.3"]);
        assert_eq!(find(&d.gyro, "scale_ppm").texts, ["100"; 3]);
        assert_eq!(
            find(&d.gyro, "g_sensitivity_dphpg").texts,
            ["1", "0", "0", "0", "2", "0", "0", "0", "3"]
        );
        assert_eq!(find(&d.accel, "misalign_urad").texts.len(), 6);
        let mut out = Table::new();
        d.write(&mut out).unwrap();
        let gyro = out["gyro"].as_table().unwrap();
        assert_eq!(gyro.len(), 3);
        assert_eq!(gyro["scale_ppm"].as_integer(), Some(100));
        assert_eq!(gyro["bias_dps"].as_array().unwrap().len(), 3);
        assert_eq!(out["accel"]["range_g"].as_integer(), Some(8));
        // One axis changed: all three are written.
        let mut d = d;
        d.gyro
            .iter_mut()
            .find(|t| t.key == "scale_ppm")
            .unwrap()
            .texts[1] = "90".into();
        let mut out = Table::new();
        d.write(&mut out).unwrap();
        assert_eq!(out["gyro"]["scale_ppm"].as_array().unwrap().len(), 3);
    }

    /// A term half given is refused with the count it needs.
    #[test]
    fn a_term_half_given_is_refused() {
        let mut d = SensorDraft::default();
        d.gyro[0].texts[0] = "1".into();
        let e = d.write(&mut Table::new()).unwrap_err();
        assert!(e.message().contains("give all 3 values or none"), "{e}");
    }

    /// The empty fields show the preset's values: the paper's Table 1 gyro bias 0.85, −0.5, 0.75 °/h.
    #[test]
    fn empty_fields_show_the_presets_values() {
        assert_eq!(
            preset_hints(preset_model("paper").as_ref(), Sensor::Gyro, "bias_dph", 3),
            ["0.85", "-0.5", "0.75"]
        );
        assert_eq!(
            preset_hints(preset_model("ideal").as_ref(), Sensor::Gyro, "range_dps", 3),
            ["none"; 3]
        );
    }
}
