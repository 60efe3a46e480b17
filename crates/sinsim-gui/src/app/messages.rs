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
}
