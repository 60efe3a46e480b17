//! The editor's GNSS and fusion fields as typed: a receiver (preset, rate, σ, lever arm, outages) and
//! the filter (on or off, with or without scale-factor states and the smoother, and its aids: ZUPT,
//! the non-holonomic constraint, an odometer, the receiver's correlated-error states). The other `[gnss]` and `[fusion]` keys of a loaded
//! file stay in the draft's untouched rest and are written back unchanged.

use crate::draft::{sub_table, DraftError, FieldError};
use toml::{Table, Value};

/// `[gnss]` and `[fusion]` as the editor shows them.
#[derive(Debug, Clone, PartialEq)]
pub struct AidingDraft {
    /// Whether the scenario has a receiver.
    pub gnss: bool,
    /// `[gnss] preset` (empty: none, the file's own σ keys).
    pub preset: String,
    /// `[gnss] rate_hz`.
    pub rate_hz: String,
    /// `[gnss] lever_arm_m`, right, forward, up.
    pub lever_arm: [String; 3],
    /// `[gnss] outages` as "start-end, start-end" seconds.
    pub outages: String,
    /// `[gnss] position_sigma_m` E, N, U (all empty: the preset's).
    pub position_sigma: [String; 3],
    /// `[gnss] velocity_sigma_mps` E, N, U (all empty: the preset's, or no velocity fixes).
    pub velocity_sigma: [String; 3],
    /// Whether the scenario has the filter.
    pub fusion: bool,
    /// `[fusion] smoother`.
    pub smoother: bool,
    /// `[fusion] states = 21`: also estimate the scale factors.
    pub scales: bool,
    /// `[fusion] zupt`: zero-velocity updates while at rest.
    pub zupt: bool,
    /// `[fusion] zupt_sigma_mps` (empty: the library's).
    pub zupt_sigma: String,
    /// `[fusion] nhc`: the land vehicle's non-holonomic constraint.
    pub nhc: bool,
    /// `[fusion] nhc_sigma_mps` (empty: the library's).
    pub nhc_sigma: String,
    /// `[fusion] odometer_sigma_mps` (empty: no odometer).
    pub odometer_sigma: String,
    /// `[fusion] gnss_markov_states`: estimate the receiver's correlated error (on by default).
    pub markov: bool,
}

impl Default for AidingDraft {
    fn default() -> Self {
        Self {
            gnss: false,
            preset: "rtk".into(),
            rate_hz: "1".into(),
            lever_arm: ["0".into(), "0".into(), "0".into()],
            outages: String::new(),
            position_sigma: Default::default(),
            velocity_sigma: Default::default(),
            fusion: false,
            smoother: false,
            scales: false,
            zupt: false,
            zupt_sigma: String::new(),
            nhc: false,
            nhc_sigma: String::new(),
            odometer_sigma: String::new(),
            markov: true,
        }
    }
}

fn field_error(key: &str, message: String) -> DraftError {
    DraftError::Field(FieldError {
        segment: None,
        key: key.to_string(),
        message,
    })
}

fn number(text: &str, key: &str) -> Result<f64, DraftError> {
    let t = text.trim();
    t.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| field_error(key, format!("[gnss] `{key}` = \"{t}\" is not a number")))
}

/// An edit of the GNSS outages made on the time axis of the GNSS/INS plots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OutageEdit {
    /// A new outage from one time to another (in either order), dragged across the plot.
    Add(f64, f64),
    /// Outage `index` removed (a click inside it).
    Remove(usize),
    /// Edge `edge` (0 the start, 1 the end) of outage `index` dragged to a time.
    Move {
        /// The outage (0-based, in time order).
        index: usize,
        /// 0: its start; 1: its end.
        edge: usize,
        /// Where the edge was dropped [s].
        to: f64,
    },
}

/// `outages` after `edit`, as the library takes them: in time order, none shorter than `min_s`
/// (a click, not a drag), overlapping or touching ones merged into one, none before t = 0.
pub fn edit_outages(outages: &[[f64; 2]], edit: OutageEdit, min_s: f64) -> Vec<[f64; 2]> {
    let mut v = outages.to_vec();
    match edit {
        OutageEdit::Add(a, b) => v.push([a.min(b), a.max(b)]),
        OutageEdit::Remove(i) => {
            if i < v.len() {
                v.remove(i);
            }
        }
        OutageEdit::Move { index, edge, to } => {
            if let Some(o) = v.get_mut(index) {
                o[edge.min(1)] = to;
                *o = [o[0].min(o[1]), o[0].max(o[1])];
            }
        }
    }
    let mut v: Vec<[f64; 2]> = v
        .into_iter()
        .map(|[a, b]| [a.max(0.0), b.max(0.0)])
        .filter(|[a, b]| b - a >= min_s)
        .collect();
    v.sort_by(|x, y| x[0].total_cmp(&y[0]));
    let mut merged: Vec<[f64; 2]> = Vec::with_capacity(v.len());
    for o in v {
        match merged.last_mut() {
            Some(last) if o[0] <= last[1] => last[1] = last[1].max(o[1]),
            _ => merged.push(o),
        }
    }
    merged
}

/// Outages as the editor's field writes them: "120-180, 300-360".
pub fn format_outages(outages: &[[f64; 2]]) -> String {
    outages
        .iter()
        .map(|[a, b]| format!("{a}-{b}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// "120-180, 300-360" as windows; empty text, none.
pub fn parse_outages(text: &str) -> Result<Vec<[f64; 2]>, DraftError> {
    let mut out = Vec::new();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let Some((a, b)) = part.split_once('-') else {
            return Err(field_error(
                "outages",
                format!("[gnss] outage \"{part}\" is not start-end in seconds (e.g. 120-180)"),
            ));
        };
        out.push([number(a, "outages")?, number(b, "outages")?]);
    }
    Ok(out)
}

fn num_text(v: &Value) -> String {
    match v {
        Value::Integer(i) => i.to_string(),
        Value::Float(x) => x.to_string(),
        other => other.to_string(),
    }
}

impl AidingDraft {
    /// Writes the fields into the scenario table `root` (keeping the other keys of its `[gnss]` and
    /// `[fusion]`), or removes both tables when there is no receiver.
    pub fn write(&self, root: &mut Table) -> Result<(), DraftError> {
        if !self.gnss {
            root.remove("gnss");
            root.remove("fusion");
            return Ok(());
        }
        let g = sub_table(root, "gnss");
        g.remove("preset");
        if !self.preset.trim().is_empty() {
            g.insert(
                "preset".into(),
                Value::String(self.preset.trim().to_string()),
            );
        }
        g.insert(
            "rate_hz".into(),
            Value::Float(number(&self.rate_hz, "rate_hz")?),
        );
        let mut arm = Vec::new();
        for t in &self.lever_arm {
            arm.push(Value::Float(number(t, "lever_arm_m")?));
        }
        g.insert("lever_arm_m".into(), Value::Array(arm));
        let outages = parse_outages(&self.outages)?;
        g.remove("outages");
        if !outages.is_empty() {
            g.insert(
                "outages".into(),
                Value::Array(
                    outages
                        .iter()
                        .map(|[a, b]| Value::Array(vec![Value::Float(*a), Value::Float(*b)]))
                        .collect(),
                ),
            );
        }
        for (key, texts) in [
            ("position_sigma_m", &self.position_sigma),
            ("velocity_sigma_mps", &self.velocity_sigma),
        ] {
            g.remove(key);
            if texts.iter().all(|t| t.trim().is_empty()) {
                continue;
            }
            if texts.iter().any(|t| t.trim().is_empty()) {
                return Err(field_error(
                    key,
                    format!(
                        "[gnss] `{key}`: give all three (E, N, U) or none (none: the preset's)"
                    ),
                ));
            }
            let mut v = Vec::new();
            for t in texts {
                v.push(Value::Float(number(t, key)?));
            }
            g.insert(key.into(), Value::Array(v));
        }
        if self.fusion {
            let f = sub_table(root, "fusion");
            f.insert("smoother".into(), Value::Boolean(self.smoother));
            f.insert(
                "states".into(),
                Value::Integer(if self.scales { 21 } else { 15 }),
            );
            // The aids: a switch written only when it differs from the library's default, a σ only
            // when given (and its switch on: the library refuses a σ without it).
            for (key, on, default) in [
                ("zupt", self.zupt, false),
                ("nhc", self.nhc, false),
                ("gnss_markov_states", self.markov, true),
            ] {
                f.remove(key);
                if on != default {
                    f.insert(key.into(), Value::Boolean(on));
                }
            }
            for (key, on, text) in [
                ("zupt_sigma_mps", self.zupt, &self.zupt_sigma),
                ("nhc_sigma_mps", self.nhc, &self.nhc_sigma),
                ("odometer_sigma_mps", true, &self.odometer_sigma),
            ] {
                f.remove(key);
                if on && !text.trim().is_empty() {
                    f.insert(key.into(), Value::Float(number(text, key)?));
                }
            }
        } else {
            root.remove("fusion");
        }
        Ok(())
    }

    /// The fields of a loaded scenario table, taken out of it (the other keys stay).
    pub fn read(root: &mut Table) -> Self {
        let mut d = Self::default();
        if let Some(Value::Table(g)) = root.get_mut("gnss") {
            d.gnss = true;
            d.preset = match g.remove("preset") {
                Some(Value::String(s)) => s,
                _ => String::new(),
            };
            if let Some(v) = g.remove("rate_hz") {
                d.rate_hz = num_text(&v);
            }
            if let Some(Value::Array(a)) = g.remove("lever_arm_m") {
                for (i, v) in a.iter().take(3).enumerate() {
                    d.lever_arm[i] = num_text(v);
                }
            }
            for (key, texts) in [
                ("position_sigma_m", &mut d.position_sigma),
                ("velocity_sigma_mps", &mut d.velocity_sigma),
            ] {
                match g.remove(key) {
                    Some(Value::Array(a)) if a.len() == 3 => {
                        for (t, v) in texts.iter_mut().zip(&a) {
                            *t = num_text(v);
                        }
                    }
                    Some(v) => *texts = std::array::from_fn(|_| num_text(&v)),
                    None => {}
                }
            }
            if let Some(Value::Array(o)) = g.remove("outages") {
                let parts: Vec<String> = o
                    .iter()
                    .filter_map(|w| w.as_array())
                    .filter(|w| w.len() == 2)
                    .map(|w| format!("{}-{}", num_text(&w[0]), num_text(&w[1])))
                    .collect();
                d.outages = parts.join(", ");
            }
        }
        if let Some(Value::Table(f)) = root.get_mut("fusion") {
            d.fusion = true;
            d.smoother = matches!(f.remove("smoother"), Some(Value::Boolean(true)));
            d.zupt = matches!(f.remove("zupt"), Some(Value::Boolean(true)));
            d.nhc = matches!(f.remove("nhc"), Some(Value::Boolean(true)));
            d.markov = !matches!(f.remove("gnss_markov_states"), Some(Value::Boolean(false)));
            for (key, text) in [
                ("zupt_sigma_mps", &mut d.zupt_sigma),
                ("nhc_sigma_mps", &mut d.nhc_sigma),
                ("odometer_sigma_mps", &mut d.odometer_sigma),
            ] {
                if let Some(v) = f.remove(key) {
                    *text = num_text(&v);
                }
            }
            // Any other count stays in the table, for the scenario to refuse with its message.
            match f.get("states") {
                Some(Value::Integer(21)) => {
                    d.scales = true;
                    f.remove("states");
                }
                Some(Value::Integer(15)) => {
                    f.remove("states");
                }
                _ => {}
            }
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Edits on the time axis give what the library's `[gnss] outages` rules allow (in order, no
    /// overlap, start before end, none before 0): a drag in either direction adds, an overlapping one
    /// merges, a click-length one is dropped, an edge dragged past the other swaps them.
    #[test]
    fn outage_edits_keep_the_librarys_rules() {
        let o = [[120.0, 180.0], [300.0, 360.0]];
        assert_eq!(
            edit_outages(&o, OutageEdit::Add(250.0, 200.0), 0.5),
            vec![[120.0, 180.0], [200.0, 250.0], [300.0, 360.0]]
        );
        assert_eq!(
            edit_outages(&o, OutageEdit::Add(170.0, 310.0), 0.5),
            vec![[120.0, 360.0]]
        );
        assert_eq!(
            edit_outages(&o, OutageEdit::Add(50.0, 50.2), 0.5),
            o.to_vec()
        );
        assert_eq!(
            edit_outages(&o, OutageEdit::Add(-5.0, 10.0), 0.5),
            vec![[0.0, 10.0], [120.0, 180.0], [300.0, 360.0]]
        );
        assert_eq!(
            edit_outages(&o, OutageEdit::Remove(0), 0.5),
            vec![[300.0, 360.0]]
        );
        let moved = OutageEdit::Move {
            index: 1,
            edge: 0,
            to: 280.0,
        };
        assert_eq!(
            edit_outages(&o, moved, 0.5),
            vec![[120.0, 180.0], [280.0, 360.0]]
        );
        let past = OutageEdit::Move {
            index: 0,
            edge: 1,
            to: 100.0,
        };
        assert_eq!(
            edit_outages(&o, past, 0.5),
            vec![[100.0, 120.0], [300.0, 360.0]]
        );
        assert_eq!(format_outages(&o), "120-180, 300-360");
        assert_eq!(parse_outages(&format_outages(&o)).unwrap(), o.to_vec());
        // What the edits give, the library takes.
        let mut g = sinsim::gnss::GnssSettings::preset(sinsim::gnss::GnssPreset::Rtk, 1.0);
        for e in [
            OutageEdit::Add(170.0, 310.0),
            OutageEdit::Add(250.0, 200.0),
            past,
        ] {
            g.outages = edit_outages(&o, e, 0.5);
            assert_eq!(g.check(200.0), Ok(()), "{e:?}");
        }
    }
}
