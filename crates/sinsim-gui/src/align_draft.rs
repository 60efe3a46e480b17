//! The editor's `[alignment]` fields as typed: whether the run aligns before navigating, the method,
//! the window and the base motion. Other keys of a loaded file's table stay and are written back.

use crate::draft::{number, sub_table, text_of, DraftError};
use toml::{Table, Value};

/// `[alignment]` as the editor shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct AlignDraft {
    /// Whether the run aligns first.
    pub on: bool,
    /// `method` (auto, analytic, inertial, kalman, gnss).
    pub method: String,
    /// `duration_s`.
    pub duration_s: String,
    /// `base_motion_m` (empty: the library's default, 5 cm).
    pub base_motion_m: String,
}

impl Default for AlignDraft {
    fn default() -> Self {
        Self {
            on: false,
            method: "auto".into(),
            duration_s: "300".into(),
            base_motion_m: String::new(),
        }
    }
}

impl AlignDraft {
    /// Takes the fields out of a loaded scenario table (the other keys of `[alignment]` stay).
    pub fn read(root: &mut Table) -> Self {
        let mut d = Self::default();
        if let Some(Value::Table(a)) = root.get_mut("alignment") {
            d.on = true;
            if let Some(v) = a.remove("method") {
                d.method = text_of(&v);
            }
            if let Some(v) = a.remove("duration_s") {
                d.duration_s = text_of(&v);
            }
            if let Some(v) = a.remove("base_motion_m") {
                d.base_motion_m = text_of(&v);
            }
        }
        d
    }

    /// Writes the fields into `root`, or removes `[alignment]` when the run does not align.
    pub fn write(&self, root: &mut Table) -> Result<(), DraftError> {
        if !self.on {
            root.remove("alignment");
            return Ok(());
        }
        let a = sub_table(root, "alignment");
        a.insert("method".into(), Value::String(self.method.clone()));
        a.remove("duration_s");
        if let Some(v) = number(&self.duration_s, "duration_s", None)? {
            a.insert("duration_s".into(), v);
        }
        a.remove("base_motion_m");
        if let Some(v) = number(&self.base_motion_m, "base_motion_m", None)? {
            a.insert("base_motion_m".into(), v);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_alignment_table_round_trips() {
        let mut root: Table =
            toml::from_str("[alignment]\nmethod = \"kalman\"\nduration_s = 120.0\n").unwrap();
        let d = AlignDraft::read(&mut root);
        assert!(d.on);
        assert_eq!(
            (d.method.as_str(), d.duration_s.as_str()),
            ("kalman", "120.0")
        );
        let mut out = Table::new();
        d.write(&mut out).unwrap();
        assert_eq!(out["alignment"]["duration_s"].as_float(), Some(120.0));
        assert!(out["alignment"].get("base_motion_m").is_none());
        let off = AlignDraft::default();
        off.write(&mut out).unwrap();
        assert!(out.get("alignment").is_none());
    }
}
