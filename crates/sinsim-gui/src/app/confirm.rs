//! Undo/redo of the editor and the confirmations of edits that lose work: deleting a segment, and
//! opening a file (typed, dropped or uploaded) over unsaved changes.

use super::SinsimApp;
use egui::{Key, KeyboardShortcut, Modifiers};

/// An action waiting for the user's confirmation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Confirm {
    /// Delete the segment at this index (0-based).
    Delete(usize),
    /// Open the file in *File* over the editor's unsaved changes.
    Open,
    /// Open a built-in example over the editor's unsaved changes.
    Example(&'static str),
    /// Open a file that arrived whole (dropped on the window, or uploaded in a browser) over the
    /// editor's unsaved changes: its name and text.
    Received(String, String),
    /// Save over a file that is not the one opened or saved, or that changed on disk: why it asks.
    Overwrite(String),
    /// Export into a directory that is not empty: the files of an earlier run there (replaced, and
    /// removed where the new run does not write them) and how many other entries (left alone).
    Export {
        /// The earlier run's files.
        earlier: Vec<String>,
        /// Other entries.
        others: usize,
    },
}

impl SinsimApp {
    /// Whether the draft differs from the file it was opened from or last saved to.
    pub fn unsaved(&self) -> bool {
        self.draft != self.saved
    }

    /// Takes the last edit back (Ctrl+Z).
    pub fn undo(&mut self) {
        if self.live.is_some() {
            return;
        }
        match self.history.undo() {
            Some(d) => self.restore(d, "undone"),
            None => self.status = "nothing to undo".into(),
        }
    }

    /// Makes the last undone edit again (Ctrl+Shift+Z, Ctrl+Y).
    pub fn redo(&mut self) {
        if self.live.is_some() {
            return;
        }
        match self.history.redo() {
            Some(d) => self.restore(d, "redone"),
            None => self.status = "nothing to redo".into(),
        }
    }

    fn restore(&mut self, d: crate::draft::Draft, what: &str) {
        self.draft = d;
        if self
            .selected
            .is_some_and(|i| i >= self.draft.segments.len())
        {
            self.selected = None;
        }
        self.status = what.into();
        self.mc = None;
        self.edited_at = Some(f64::NEG_INFINITY);
        self.validate();
    }

    /// Asks before deleting segment `i` (0-based).
    pub fn ask_delete(&mut self, i: usize) {
        if i < self.draft.segments.len() {
            self.confirm = Some(Confirm::Delete(i));
        }
    }

    /// Opens the file in *File*, asking first when the editor has unsaved changes.
    pub fn ask_open(&mut self) {
        if self.unsaved() {
            self.confirm = Some(Confirm::Open);
        } else {
            self.open();
        }
    }

    /// Opens the built-in example `name`, asking first when the editor has unsaved changes.
    pub fn ask_example(&mut self, name: &'static str) {
        if self.unsaved() {
            self.confirm = Some(Confirm::Example(name));
        } else {
            self.open_example(name);
        }
    }

    /// Opens the scenario `text` of the file `name` that arrived whole (dropped on the window, or
    /// uploaded in a browser), asking first when the editor has unsaved changes.
    pub fn receive(&mut self, name: String, text: String) {
        if self.unsaved() {
            self.confirm = Some(Confirm::Received(name, text));
        } else {
            self.open_received(&name, &text);
        }
    }

    /// Carries out the action waiting for confirmation.
    pub fn confirm_yes(&mut self) {
        match self.confirm.take() {
            Some(Confirm::Delete(i)) if i < self.draft.segments.len() => {
                let s = self.draft.segments.remove(i);
                self.selected = None;
                self.status = format!(
                    "deleted segment {} ({}); Ctrl+Z brings it back",
                    i + 1,
                    s.summary()
                );
                self.structural = true;
                self.edited(self.clock);
            }
            Some(Confirm::Open) => self.open(),
            Some(Confirm::Example(name)) => self.open_example(name),
            Some(Confirm::Received(name, text)) => self.open_received(&name, &text),
            Some(Confirm::Overwrite(_)) => self.save_now(),
            Some(Confirm::Export { earlier, .. }) => self.confirm_export(earlier),
            _ => {}
        }
    }

    /// Handles Ctrl+Z, Ctrl+Shift+Z and Ctrl+Y before any text field sees them, so that undo works on
    /// the whole draft wherever the focus is.
    pub(super) fn undo_keys(&mut self, ui: &mut egui::Ui) {
        let redo = ui.input_mut(|i| {
            i.consume_shortcut(&KeyboardShortcut::new(
                Modifiers::COMMAND | Modifiers::SHIFT,
                Key::Z,
            )) || i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::Y))
        });
        let undo = ui
            .input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::Z)));
        if redo {
            self.redo();
        } else if undo {
            self.undo();
        }
    }

    /// The confirmation dialog, while one is waiting.
    pub(super) fn confirm_dialog(&mut self, ui: &mut egui::Ui) {
        let Some(c) = self.confirm.clone() else {
            return;
        };
        let (title, text, yes) = match &c {
            Confirm::Delete(i) => (
                "Delete the segment?",
                format!(
                    "Segment {}: {} goes (Ctrl+Z brings it back).",
                    i + 1,
                    self.draft
                        .segments
                        .get(*i)
                        .map_or(String::new(), |s| s.summary())
                ),
                "Delete",
            ),
            Confirm::Open => (
                "Open over unsaved changes?",
                format!(
                    "Opening {} replaces the editor's unsaved changes (the opened file starts a new \
                     undo history).",
                    self.path
                ),
                "Open anyway",
            ),
            Confirm::Received(name, _) => (
                "Open over unsaved changes?",
                format!(
                    "Opening {name} replaces the editor's unsaved changes (the opened file starts a \
                     new undo history)."
                ),
                "Open anyway",
            ),
            Confirm::Example(name) => (
                "Open over unsaved changes?",
                format!(
                    "Opening the example {name} replaces the editor's unsaved changes (it starts a \
                     new undo history)."
                ),
                "Open anyway",
            ),
            Confirm::Overwrite(why) => ("Replace the file?", why.clone(), "Replace"),
            Confirm::Export { earlier, others } => (
                "Export into a folder that is not empty?",
                export_text(&self.export_dir, earlier, *others),
                "Export anyway",
            ),
        };
        let mut answer = None;
        egui::Modal::new(egui::Id::unique("confirm")).show(ui.ctx(), |ui| {
            ui.heading(title);
            ui.label(text);
            ui.horizontal(|ui| {
                if ui.button(yes).clicked() {
                    answer = Some(true);
                }
                if ui.button("Cancel").clicked() {
                    answer = Some(false);
                }
            });
        });
        match answer {
            Some(true) => self.confirm_yes(),
            Some(false) => self.confirm = None,
            None => {}
        }
    }
}

/// The question before exporting into `dir`, which holds an earlier run's `earlier` files and `others`
/// other entries.
fn export_text(dir: &str, earlier: &[String], others: usize) -> String {
    let mut t = format!("{dir} is not empty.");
    if !earlier.is_empty() {
        t.push_str(&format!(
            " It holds {} file{} of an earlier run ({}): the export replaces them and removes those \
             this scenario does not write, so the folder holds one run's files.",
            earlier.len(),
            if earlier.len() == 1 { "" } else { "s" },
            earlier.join(", ")
        ));
    }
    if others > 0 {
        t.push_str(&format!(
            " {others} other entr{} {} left as {}.",
            if others == 1 { "y" } else { "ies" },
            if others == 1 { "is" } else { "are" },
            if others == 1 { "it is" } else { "they are" }
        ));
    }
    t
}
