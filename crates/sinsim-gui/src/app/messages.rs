//! Validation messages in the editor's words, at the field they are about: the library names the
//! file's keys (`angle_deg`, `roll_s`), the editor shows labels (Heading change, Roll-in / roll-out).

use crate::draft::{params, DraftError, INITIAL};

/// The (key, label) pairs of the fields a message of `segment` (1-based; `None`: the initial state)
/// can be about, for a segment of `kind`.
fn labels(kind: Option<&str>) -> Vec<(&'static str, &'static str)> {
    match kind {
        Some(k) => params(k).iter().map(|p| (p.key, p.label)).collect(),
        None => INITIAL.iter().map(|(k, l, _)| (*k, *l)).collect(),
    }
}

/// The file key an error is about: a field's own, or the first key of the section that the
/// library's message names in backticks.
pub fn error_key(e: &DraftError, kind: Option<&str>) -> Option<&'static str> {
    let known = labels(kind);
    match e {
        DraftError::Field(f) => known.iter().find(|(k, _)| *k == f.key).map(|(k, _)| *k),
        DraftError::Scenario(s) => {
            let mut parts = s.message.split('`').skip(1).step_by(2);
            parts.find_map(|w| known.iter().find(|(k, _)| *k == w).map(|(k, _)| *k))
        }
    }
}

/// `message` with each backticked key of the section replaced by its label ("`angle_deg` = -5" →
/// "Heading change = -5").
pub fn in_words(message: &str, kind: Option<&str>) -> String {
    let mut out = message.to_string();
    for (key, label) in labels(kind) {
        out = out.replace(&format!("`{key}`"), label);
    }
    out
}

/// Whether an error `e` is about the initial state (no segment, and a key of `[initial]`).
pub fn about_initial(e: &DraftError) -> bool {
    e.segment().is_none() && error_key(e, None).is_some()
}

/// The table (`imu`, `gnss`, `alignment`, … or `""` for the top level) and key an error of the draft
/// whose TOML is `toml` is about: the table from the line the library names (its last header at or
/// before that line, or a `[table]` the message starts with), the key from the message's first
/// backticked word (a field's own key for a field that is not a number).
pub fn table_key(e: &DraftError, toml: &str) -> Option<(Option<String>, String)> {
    match e {
        DraftError::Field(f) => Some((None, f.key.clone())),
        DraftError::Scenario(s) => {
            let key = s.message.split('`').nth(1)?.to_string();
            let named = s
                .message
                .strip_prefix('[')
                .and_then(|m| m.split_once(']'))
                .map(|(t, _)| t.to_string());
            let from_line = s.line.map(|line| {
                toml.lines()
                    .take(line)
                    .filter_map(|l| {
                        let l = l.trim();
                        l.strip_prefix('[').and_then(|h| h.split(']').next())
                    })
                    .last()
                    .unwrap_or("")
                    .trim_start_matches('[')
                    .to_string()
            });
            Some((named.or(from_line), key))
        }
    }
}

/// The editor's fields outside the initial state and the segments: (table, key, label).
pub const FIELDS: [(&str, &str, &str); 15] = [
    ("", "name", "Name"),
    ("", "seed", "Seed"),
    ("output", "times_s", "Table 2 times"),
    ("imu", "rate_hz", "IMU rate"),
    ("nav", "subsamples", "Sub-samples"),
    ("gnss", "rate_hz", "GNSS rate"),
    ("gnss", "lever_arm_m", "Lever arm"),
    ("gnss", "position_sigma_m", "Position σ"),
    ("gnss", "velocity_sigma_mps", "Velocity σ"),
    ("gnss", "outages", "Outages"),
    ("fusion", "zupt_sigma_mps", "ZUPT σ"),
    ("fusion", "nhc_sigma_mps", "NHC σ"),
    ("fusion", "odometer_sigma_mps", "Odometer σ"),
    ("alignment", "duration_s", "Alignment window"),
    ("alignment", "base_motion_m", "Base motion"),
];

/// A message about one of [`FIELDS`]: its table, key and label, and the message in the label's words.
#[derive(Debug, Clone)]
pub struct AtField {
    /// The field's table and key.
    pub table: &'static str,
    /// The key.
    pub key: &'static str,
    /// Its label.
    pub label: &'static str,
    /// The message, with the key in the label's words.
    pub text: String,
}

/// The field of [`FIELDS`] an error of the draft (whose TOML is `toml`) is about, if any.
pub fn at_field(e: &DraftError, toml: &str) -> Option<AtField> {
    if e.segment().is_some() || about_initial(e) {
        return None;
    }
    let (table, key) = table_key(e, toml)?;
    let (t, k, l) = FIELDS
        .iter()
        .find(|(t, k, _)| *k == key && table.as_deref().is_none_or(|x| x == *t))?;
    Some(AtField {
        table: t,
        key: k,
        label: l,
        text: e.message().replace(&format!("`{k}`"), l),
    })
}

/// A validation message in red, wrapped to the panel (whole, never cut).
pub fn show(ui: &mut egui::Ui, text: &str) {
    ui.add(
        egui::Label::new(egui::RichText::new(text).color(egui::Color32::from_rgb(220, 50, 50)))
            .wrap(),
    );
}

/// Shows `at`'s message under the field `table`/`key` when it is about it.
pub fn say(ui: &mut egui::Ui, at: &Option<AtField>, table: &str, key: &str) {
    if let Some(a) = at.as_ref().filter(|a| a.table == table && a.key == key) {
        show(ui, &a.text);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::draft::FieldError;

    #[test]
    fn keys_become_labels_and_the_field_is_found() {
        let turn = Some("turn");
        let m = "`angle_deg` = -5 is out of range; allowed: 0 < angle_deg";
        let words = in_words(m, turn);
        assert!(words.starts_with("Heading change = -5"), "{words}");
        let e = DraftError::Field(FieldError {
            segment: Some(2),
            key: "roll_s".into(),
            message: "not a number".into(),
        });
        assert_eq!(error_key(&e, turn), Some("roll_s"));
        assert_eq!(
            in_words("`lat_deg` = 95 is out of range", None),
            "Latitude = 95 is out of range"
        );
    }

    #[test]
    fn the_table_of_a_message_comes_from_its_line() {
        let toml = "name = \"a\"\n[imu]\nrate_hz = 0\n[gnss]\nrate_hz = -1\n";
        let err = |line, message: &str| {
            DraftError::Scenario(sinsim::scenario::ScenarioError {
                origin: "editor".into(),
                line: Some(line),
                column: None,
                segment: None,
                message: message.into(),
            })
        };
        let imu = err(3, "`rate_hz` = 0 is out of range");
        assert_eq!(
            table_key(&imu, toml),
            Some((Some("imu".into()), "rate_hz".into()))
        );
        let gnss = err(5, "[gnss] `rate_hz` = -1 is out of range");
        assert_eq!(
            table_key(&gnss, toml),
            Some((Some("gnss".into()), "rate_hz".into()))
        );
        let top = err(1, "`name` is empty");
        assert_eq!(
            table_key(&top, toml),
            Some((Some(String::new()), "name".into()))
        );
    }
}
