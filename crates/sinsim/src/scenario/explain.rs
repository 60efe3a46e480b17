//! The TOML reader's errors in the user's words: which segment and kind, only that kind's keys, the
//! nearest key to a misspelt one, types as people call them ("a number", never `f64` or `RawSegment`),
//! user strings cut to a readable length.

use super::ScenarioError;
use crate::motion::SegmentKind;
use crate::names::Named;

/// The longest user string quoted back in a message [chars].
const SHOWN_CHARS: usize = 40;

/// `s` for a message: quoted text cut to [`SHOWN_CHARS`] characters.
pub(super) fn shown(s: &str) -> String {
    if s.chars().count() <= SHOWN_CHARS {
        s.to_string()
    } else {
        let cut: String = s.chars().take(SHOWN_CHARS).collect();
        format!("{cut}…")
    }
}

/// The allowed key nearest to `key`, if it is near enough to be a misspelling.
pub(super) fn nearest<'a>(key: &str, allowed: &[&'a str]) -> Option<&'a str> {
    allowed
        .iter()
        .map(|a| (strsim::jaro_winkler(key, a), *a))
        .filter(|(score, _)| *score >= 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, a)| a)
}

/// "; did you mean `x`?" when a key near `key` is allowed.
pub(super) fn suggestion(key: &str, allowed: &[&str]) -> String {
    nearest(key, allowed).map_or_else(String::new, |k| format!("; did you mean `{k}`?"))
}

/// Where an error line sits: the table header above it and, in a `[[segment]]`, its number and kind.
struct Place {
    /// The table's name (`initial`, `imu.gyro`, `segment`), `None` at the top level.
    table: Option<String>,
    /// 1-based segment number.
    segment: Option<usize>,
    /// The segment's `kind`, when it names a known one.
    kind: Option<SegmentKind>,
    /// The key written on the error's line, if any.
    key: Option<String>,
}

fn place(text: &str, line: usize) -> Place {
    let lines: Vec<&str> = text.lines().collect();
    let mut table = None;
    let mut header = None;
    let mut segments = 0;
    for (i, l) in lines.iter().enumerate().take(line) {
        let t = l.trim();
        if t.starts_with("[[") {
            let name = t.trim_matches(|c| c == '[' || c == ']').trim().to_string();
            if name == "segment" {
                segments += 1;
            }
            table = Some(name);
            header = Some(i);
        } else if t.starts_with('[') {
            table = Some(t.trim_matches(|c| c == '[' || c == ']').trim().to_string());
            header = Some(i);
        }
    }
    let in_segment = table.as_deref() == Some("segment");
    let kind = in_segment.then(|| {
        let start = header.map_or(0, |h| h + 1);
        lines[start..]
            .iter()
            .take_while(|l| !l.trim_start().starts_with('['))
            .find_map(|l| {
                let (k, v) = l.split_once('=')?;
                (k.trim() == "kind").then(|| v.trim().trim_matches(['"', '\'']).to_string())
            })
            .and_then(|k| SegmentKind::from_name(&k))
    });
    let key = lines
        .get(line.saturating_sub(1))
        .and_then(|l| l.split_once('='))
        .map(|(k, _)| k.trim().trim_matches(['"', '\'']).to_string())
        .filter(|k| !k.is_empty() && !k.starts_with('['));
    Place {
        table,
        segment: in_segment.then_some(segments),
        kind: kind.flatten(),
        key,
    }
}

/// The keys a segment of `kind` may carry.
fn segment_keys(kind: SegmentKind) -> Vec<&'static str> {
    ["kind", "label"]
        .into_iter()
        .chain(kind.params().iter().map(|p| p.key))
        .collect()
}

/// A type as the reader names it (`f64`, `a sequence`, `struct RawSegment`) in user words.
fn user_type(t: &str) -> String {
    let t = t.trim();
    match t {
        "f64" | "f32" => "a number".into(),
        "i64" | "u64" | "i32" | "u32" | "usize" | "isize" | "an integer" => "a whole number".into(),
        "a string" | "string" => "a string in quotes".into(),
        "a boolean" | "bool" => "true or false".into(),
        "a sequence" | "sequence" => "an array [ … ]".into(),
        "a map" | "map" => "a table".into(),
        _ if t.starts_with("struct ") || t.starts_with("Raw") => "a table".into(),
        _ if t.starts_with("an array of length") => {
            format!(
                "{} numbers in [ … ]",
                t.trim_start_matches("an array of length").trim()
            )
        }
        _ => t.to_string(),
    }
}

/// What the reader found (`string "3"`, `integer `3``, `sequence`) in user words.
fn user_found(f: &str) -> String {
    let f = f.trim();
    if let Some(s) = f.strip_prefix("string ") {
        format!("the string {}", shown(s))
    } else if let Some(s) = f.strip_prefix("integer ") {
        format!("the whole number {}", s.trim_matches('`'))
    } else if let Some(s) = f.strip_prefix("floating point ") {
        format!("the number {}", s.trim_matches('`'))
    } else if let Some(s) = f.strip_prefix("boolean ") {
        s.trim_matches('`').to_string()
    } else {
        user_type(f)
    }
}

/// The reader's error `e` on `text` (from `origin`), worded for the user.
pub(super) fn explain(e: &toml::de::Error, text: &str, origin: &str) -> ScenarioError {
    let (line, column) = match e.span() {
        Some(s) => {
            let (l, c) = super::parse::line_col(text, s.start);
            (Some(l), Some(c))
        }
        None => (None, None),
    };
    let raw = e.message().trim().replace('\n', "; ");
    let p = line.map(|l| place(text, l));
    let segment = p.as_ref().and_then(|p| p.segment);
    let kind_name = p.as_ref().and_then(|p| p.kind).map(|k| k.name());
    let key = p.as_ref().and_then(|p| p.key.clone());
    let message = if let Some(rest) = raw.strip_prefix("unknown field `") {
        let (field, expected) = rest.split_once('`').unwrap_or((rest, ""));
        let listed: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
        match p.as_ref().and_then(|p| p.kind) {
            Some(kind) => {
                let keys = segment_keys(kind);
                format!(
                    "key `{}` does not apply to a `{}` segment; its keys are: {}{}",
                    shown(field),
                    kind.name(),
                    keys.join(", "),
                    suggestion(field, &keys)
                )
            }
            None => {
                let table = p
                    .as_ref()
                    .and_then(|p| p.table.clone())
                    .map_or_else(|| "at the top level".into(), |t| format!("in [{t}]"));
                format!(
                    "unknown key `{}` {table}; allowed: {}{}",
                    shown(field),
                    listed.join(", "),
                    suggestion(field, &listed)
                )
            }
        }
    } else if let Some(rest) = raw.strip_prefix("invalid type: ") {
        let (found, expected) = rest.split_once(", expected ").unwrap_or((rest, ""));
        let what = key
            .as_deref()
            .map_or_else(|| "the value".into(), |k| format!("`{k}`"));
        format!(
            "{what} must be {}, not {}",
            user_type(expected),
            user_found(found)
        )
    } else if let Some(rest) = raw.strip_prefix("invalid length ") {
        let (got, expected) = rest.split_once(", expected ").unwrap_or((rest, ""));
        let what = key
            .as_deref()
            .map_or_else(|| "the array".into(), |k| format!("`{k}`"));
        format!("{what} has {got} values; it needs {}", user_type(expected))
    } else {
        raw
    };
    let message = match (segment, kind_name) {
        (Some(_), Some(k)) if !message.contains(&format!("`{k}` segment")) => {
            format!("({k}) {message}")
        }
        _ => message,
    };
    ScenarioError {
        origin: origin.to_string(),
        line,
        column,
        segment,
        message,
    }
}

/// A file whose lines end in a lone carriage return (old Mac files) reads as one line to the TOML
/// reader, which then reports a confusing column on line 1.
pub(super) fn cr_only(text: &str, origin: &str) -> Option<ScenarioError> {
    (text.contains('\r') && !text.contains('\n')).then(|| ScenarioError {
        origin: origin.to_string(),
        line: None,
        column: None,
        segment: None,
        message: "the lines end in a carriage return alone (CR, old Mac style); save the file with LF or \
                  CR LF line endings"
            .into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_keys_and_cut_strings() {
        let keys = ["duration_s", "accel_mps2", "to_speed_mps"];
        assert_eq!(nearest("duraton_s", &keys), Some("duration_s"));
        assert_eq!(nearest("duration", &keys), Some("duration_s"));
        assert_eq!(nearest("bank_deg", &keys), None);
        let long = "x".repeat(100);
        assert_eq!(shown(&long).chars().count(), SHOWN_CHARS + 1);
        assert_eq!(user_type("f64"), "a number");
        assert_eq!(user_type("struct RawSegment"), "a table");
        assert_eq!(user_found("string \"3\""), "the string \"3\"");
    }
}
