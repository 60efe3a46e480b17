//! The segment list: add any kind, select, move, duplicate, delete; the selected segment's parameters,
//! built from the library's description of the kinds.

use super::{field, SinsimApp};
use crate::draft::{params, DraftError, SegmentDraft};
use egui::{Color32, RichText};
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
                        changed = true;
                        ui.close();
                    }
                }
            });
        });
        // The selected segment's parameters, above the list so that they stay in view.
        if let Some(i) = self.selected.filter(|i| *i < self.draft.segments.len()) {
            let seg = &mut self.draft.segments[i];
            ui.label(RichText::new(format!("Segment {}: {}", i + 1, seg.kind)).strong());
            changed |= field(ui, "Label", "", &mut seg.label);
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
            }
            if let Some(e) = self.error.as_ref().filter(|e| e.segment() == Some(i + 1)) {
                ui.colored_label(Color32::from_rgb(220, 50, 50), e.message());
            }
        }
        ui.separator();
        let bad = self.error.as_ref().and_then(DraftError::segment);
        let mut action: Option<(usize, SegmentAction)> = None;
        for (i, s) in self.draft.segments.iter().enumerate() {
            ui.horizontal(|ui| {
                let mut text = RichText::new(format!("{}. {}", i + 1, s.summary()));
                if bad == Some(i + 1) {
                    text = text.color(Color32::from_rgb(220, 50, 50));
                }
                if ui
                    .selectable_label(self.selected == Some(i), text)
                    .clicked()
                {
                    self.selected = Some(i);
                }
                for (icon, what, tip) in [
                    ("up", SegmentAction::Up, "Move up"),
                    ("down", SegmentAction::Down, "Move down"),
                    ("copy", SegmentAction::Duplicate, "Duplicate"),
                    ("delete", SegmentAction::Delete, "Delete"),
                ] {
                    let b = egui::Button::new(icon).small();
                    if ui.add(b).on_hover_text(tip).clicked() {
                        action = Some((i, what));
                    }
                }
            });
        }
        if let Some((i, what)) = action {
            changed = true;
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
                    segs.remove(i);
                    self.selected = None;
                }
                _ => changed = false,
            }
        }
        changed
    }
}
