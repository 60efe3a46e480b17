//! The segment list: add any kind, select, move, duplicate, delete; the selected segment's parameters,
//! built from the library's description of the kinds.

use super::{field, SinsimApp};
use crate::draft::{params, DraftError, SegmentDraft};
use egui::{Color32, RichText};

const RED: Color32 = Color32::from_rgb(220, 50, 50);
use sinsim::motion::ParamValue;
use sinsim::{Named, SegmentKind};

/// What a button of the segment list does to its segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SegmentAction {
    Up,
    Down,
    Duplicate,
    Delete,
}

impl SinsimApp {
    /// The segment list with its buttons and the selected segment's parameters; returns whether anything
    /// changed.
    pub(super) fn segment_list(&mut self, ui: &mut egui::Ui) -> bool {
        let mut changed = false;
        ui.separator();
        ui.horizontal(|ui| {
            ui.heading("Segments");
            ui.menu_button("Add segment", |ui| {
                for (name, kind) in SegmentKind::ALL {
                    if ui.button(kind.label()).clicked() {
                        let at = self.selected.map_or(self.draft.segments.len(), |i| i + 1);
                        self.draft.segments.insert(at, SegmentDraft::new(name));
                        self.selected = Some(at);
                        self.structural = true;
                        changed = true;
                        ui.close();
                    }
                }
            });
        });
        let bad = self.error.as_ref().and_then(DraftError::segment);
        // Start times from the plan, when it is the plan of these segments.
        let starts: Vec<f64> = self
            .valid_plan()
            .map_or_else(Vec::new, |p| p.segments.iter().map(|s| s.t_start).collect());
        let mut action: Option<(usize, SegmentAction)> = None;
        // The list in a box of its own, and the selected segment's editor below it: opening an editor
        // never moves the row under the cursor.
        // A third of the window's height (it kept 260 px at any size), within reason.
        let list_height = (ui.ctx().content_rect().height() * 0.3).clamp(120.0, 480.0);
        egui::ScrollArea::vertical()
            .id_salt("segment-list")
            .max_height(list_height)
            .show(ui, |ui| {
                for (i, s) in self.draft.segments.iter().enumerate() {
                    ui.horizontal(|ui| {
                        let start = starts
                            .get(i)
                            .map_or("        ".to_string(), |t| format!("{t:>7.1} s"));
                        let mut line = format!("{}. {start}  {}", i + 1, s.summary());
                        if !s.label.is_empty() {
                            line.push_str(&format!("  \u{2014} {}", s.label));
                        }
                        // A refused row: red text, or on the selection's blue a mark (red on blue
                        // cannot be read).
                        let refused = bad == Some(i + 1);
                        if refused && self.selected == Some(i) {
                            line.push_str("  (not valid)");
                        }
                        let mut text = RichText::new(line).monospace();
                        if refused && self.selected != Some(i) {
                            text = text.color(RED);
                        }
                        // The selected row has the buttons, at the right edge; every row's text is cut
                        // to the room left.
                        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                            if self.selected == Some(i) {
                                for (icon, what, tip) in [
                                    ("delete", SegmentAction::Delete, "Delete"),
                                    ("copy", SegmentAction::Duplicate, "Duplicate"),
                                    ("down", SegmentAction::Down, "Move down"),
                                    ("up", SegmentAction::Up, "Move up"),
                                ] {
                                    let b = egui::Button::new(icon).small();
                                    if ui.add(b).on_hover_text(tip).clicked() {
                                        action = Some((i, what));
                                    }
                                }
                            }
                            ui.with_layout(
                                egui::Layout::left_to_right(egui::Align::Center),
                                |ui| {
                                    let row =
                                        egui::Button::selectable(self.selected == Some(i), text)
                                            .wrap_mode(egui::TextWrapMode::Truncate);
                                    if ui.add(row).clicked() {
                                        if self.selected != Some(i) {
                                            // A bank or rate typed for another turn is not this one's.
                                            self.turn_by = TurnBy::default();
                                        }
                                        self.selected = Some(i);
                                    }
                                },
                            );
                        });
                    });
                    if bad == Some(i + 1) {
                        if let Some(e) = &self.error {
                            let words = super::messages::in_words(&e.message(), Some(&s.kind));
                            super::messages::show(ui, &format!("    {words}"));
                        }
                    }
                }
            });
        ui.separator();
        if let Some(i) = self.selected.filter(|i| *i < self.draft.segments.len()) {
            changed |= self.segment_editor(ui, i);
        } else {
            ui.weak("Select a segment to edit it.");
        }
        if let Some((i, what)) = action {
            changed = true;
            self.structural = true;
            let segs = &mut self.draft.segments;
            match what {
                SegmentAction::Up if i > 0 => {
                    segs.swap(i, i - 1);
                    self.selected = Some(i - 1);
                }
                SegmentAction::Down if i + 1 < segs.len() => {
                    segs.swap(i, i + 1);
                    self.selected = Some(i + 1);
                }
                SegmentAction::Duplicate => {
                    segs.insert(i + 1, segs[i].clone());
                    self.selected = Some(i + 1);
                }
                SegmentAction::Delete => {
                    self.structural = false;
                    changed = false;
                    self.ask_delete(i);
                }
                _ => {
                    changed = false;
                    self.structural = false;
                }
            }
        }
        changed
    }

    /// The parameters of segment `i`; for a turn also its bank and rate, and the duration set from a bank
    /// or a rate. Returns whether anything changed.
    fn segment_editor(&mut self, ui: &mut egui::Ui, i: usize) -> bool {
        let mut changed = false;
        let info = self.valid_plan().map(|p| (p.segments[i].clone(), p.lat0));
        let seg = &mut self.draft.segments[i];
        let head = match &info {
            Some((s, _)) => format!(
                "Segment {}: {}, {:.1}\u{2013}{:.1} s",
                i + 1,
                seg.kind,
                s.t_start,
                s.t_end
            ),
            None => format!("Segment {}: {}", i + 1, seg.kind),
        };
        ui.label(RichText::new(head).strong());
        changed |= field(ui, "Label", "", &mut seg.label);
        // This segment's message, at the field it is about (or at the end), in the editor's words.
        let message = self
            .error
            .as_ref()
            .filter(|e| e.segment() == Some(i + 1))
            .map(|e| {
                (
                    super::messages::error_key(e, Some(&seg.kind)),
                    super::messages::in_words(&e.message(), Some(&seg.kind)),
                )
            });
        let mut said = false;
        for p in params(&seg.kind) {
            let text = seg.values.entry(p.key.to_string()).or_default();
            if let ParamValue::Choice(choices) = p.value {
                ui.horizontal(|ui| {
                    ui.add_sized([150.0, 18.0], egui::Label::new(p.label));
                    for d in choices {
                        changed |= ui.selectable_value(text, d.to_string(), *d).changed();
                    }
                });
            } else {
                changed |= field(ui, p.label, p.unit, text);
            }
            if let Some((_, m)) = message.as_ref().filter(|(k, _)| *k == Some(p.key)) {
                super::messages::show(ui, m);
                said = true;
            }
        }
        if seg.kind == "turn" {
            changed |= turn_by(ui, seg, info.as_ref(), &mut self.turn_by);
        }
        if let (Some((_, m)), false) = (&message, said) {
            super::messages::show(ui, m);
        }
        changed
    }
}

/// What the user typed to set a turn's duration from: the bank [deg] and the rate [deg/s].
#[derive(Debug, Clone, Default)]
pub struct TurnBy {
    /// Bank angle as typed.
    pub bank: String,
    /// Turn rate as typed.
    pub rate: String,
}

/// A turn's bank and rate as the plan makes them, and the two fields that set its duration from a bank or
/// a rate instead (duration = heading change / rate, rate = g·tan γ / v for a bank γ).
fn turn_by(
    ui: &mut egui::Ui,
    seg: &mut SegmentDraft,
    info: Option<&(sinsim::motion::SegmentSummary, f64)>,
    by: &mut TurnBy,
) -> bool {
    let num = |k: &str| seg.values.get(k).and_then(|t| t.trim().parse::<f64>().ok());
    let (angle, duration) = (num("angle_deg"), num("duration_s"));
    let rate = angle.zip(duration).map(|(a, d)| a / d);
    match (info, rate) {
        (Some((s, _)), Some(r)) => {
            let bank = s.bank_deg.map_or("flat (roll_s = 0)".to_string(), |b| {
                format!("{:.2}°", b.abs())
            });
            ui.label(format!(
                "bank {bank}, turn rate {r:.3} °/s, at {:.1} m/s",
                s.speed.0
            ));
        }
        _ => {
            ui.weak("bank and turn rate: once the scenario is valid");
        }
    }
    let mut changed = false;
    let mut set = |ui: &mut egui::Ui,
                   label: &str,
                   unit: &str,
                   text: &mut String,
                   to: &dyn Fn(f64) -> Option<f64>| {
        ui.horizontal(|ui| {
            let l = ui.add_sized([150.0, 18.0], egui::Label::new(label));
            ui.add(
                egui::TextEdit::singleline(text)
                    .desired_width(60.0)
                    .id_salt(("turn-by", label)),
            )
            .labelled_by(l.id);
            ui.label(unit);
            if ui
                .button(format!("set duration from {}", label.to_lowercase()))
                .clicked()
            {
                match text.trim().parse::<f64>().ok().and_then(to) {
                    Some(d) if d.is_finite() && d > 0.0 => {
                        seg.values
                            .insert("duration_s".into(), format!("{}", (d * 1e3).round() / 1e3));
                        changed = true;
                    }
                    _ => {
                        text.clear();
                    }
                }
            }
        });
    };
    let a = angle.unwrap_or(f64::NAN);
    set(ui, "Turn rate", "°/s", &mut by.rate, &|r| {
        (r > 0.0).then(|| a / r)
    });
    if let Some((s, lat0)) = info {
        let (v, h, lat0) = (s.speed.0, s.height.0, *lat0);
        set(ui, "Bank", "°", &mut by.bank, &|b| {
            (b > 0.0 && b < sinsim::motion::MAX_BANK_DEG && v > 0.0).then(|| {
                a / sinsim::motion::coordinated_rate(v, b.to_radians(), lat0, h).to_degrees()
            })
        });
    }
    changed
}
