//! The top bar: open, save, export (with progress), the run's progress and cancel, live mode, status.

use super::SinsimApp;

impl SinsimApp {
    pub(super) fn top_bar(&mut self, ui: &mut egui::Ui) {
        // Wrapped: in a narrow window the controls go on to a second line instead of off the edge.
        ui.horizontal_wrapped(|ui| {
            let l = ui.label("File");
            ui.add(egui::TextEdit::singleline(&mut self.path).desired_width(150.0))
                .labelled_by(l.id);
            if ui.button("Open").clicked() {
                self.ask_open();
            }
            ui.menu_button("Examples", |ui| {
                for (name, _) in crate::examples::EXAMPLES {
                    if ui.button(name).clicked() {
                        self.ask_example(name);
                        ui.close();
                    }
                }
            });
            if ui.button("Save").clicked() {
                self.save();
            }
            // A browser page has no directories to browse: it uploads a file instead.
            #[cfg(target_arch = "wasm32")]
            if ui
                .button("Upload…")
                .on_hover_text("open a scenario file from this computer (or drop one on the page)")
                .clicked()
            {
                if let Err(e) = crate::web::upload(&self.upload, ui.ctx()) {
                    self.status = format!("upload failed: {e}");
                }
            }
            if !cfg!(target_arch = "wasm32") {
                ui.menu_button("Browse…", |ui| {
                    for (label, purpose) in [
                        ("Open a file…", super::Purpose::Open),
                        ("Save as…", super::Purpose::Save),
                        ("Export into…", super::Purpose::Export),
                    ] {
                        if ui.button(label).clicked() {
                            self.browse(purpose);
                            ui.close();
                        }
                    }
                });
            }
            let unsaved = self.unsaved();
            fixed(ui, 64.0, |ui| {
                if unsaved {
                    ui.weak("(unsaved)");
                }
            });
            let editing = self.live.is_none();
            if ui
                .add_enabled(
                    editing && self.history.can_undo(),
                    egui::Button::new("Undo"),
                )
                .on_hover_text("Ctrl+Z")
                .clicked()
            {
                self.undo();
            }
            if ui
                .add_enabled(
                    editing && self.history.can_redo(),
                    egui::Button::new("Redo"),
                )
                .on_hover_text("Ctrl+Shift+Z")
                .clicked()
            {
                self.redo();
            }
            ui.separator();
            let l = ui.label("Export to");
            ui.add(egui::TextEdit::singleline(&mut self.export_dir).desired_width(90.0))
                .labelled_by(l.id);
            // Fixed widths for what changes while a job runs, so that nothing after it moves.
            fixed(ui, 180.0, |ui| self.export_controls(ui));
            ui.separator();
            fixed(ui, 200.0, |ui| self.run_controls(ui));
            // Its own id scope: the Run button's place holds a progress bar and a Cancel button while a
            // run goes, and the automatic ids after it would change, losing a click on *Live* made in
            // the frame a run ends.
            ui.push_id("live-controls", |ui| self.live_controls(ui));
        });
    }

    fn export_controls(&mut self, ui: &mut egui::Ui) {
        match &self.export_job {
            None => {
                if ui.button("Export").clicked() {
                    self.export();
                }
            }
            Some(j) => {
                ui.add(
                    egui::ProgressBar::new(j.progress())
                        .desired_width(80.0)
                        .show_percentage(),
                );
                if ui.button("Stop export").clicked() {
                    j.cancel();
                }
            }
        }
    }

    fn run_controls(&mut self, ui: &mut egui::Ui) {
        if let Some(j) = &self.job {
            ui.add(
                egui::ProgressBar::new(j.progress())
                    .desired_width(130.0)
                    .show_percentage(),
            );
            if ui.button("Cancel").clicked() {
                if let Some(j) = self.job.take() {
                    j.cancel();
                }
                self.status = "run cancelled".into();
            }
        } else if ui.button("Run").clicked() {
            self.start_run();
        }
    }

    fn live_controls(&mut self, ui: &mut egui::Ui) {
        {
            if self.live.is_none() {
                if ui.button("Live").clicked() {
                    self.start_live();
                }
                let l = ui.label("at");
                ui.add(
                    egui::TextEdit::singleline(&mut self.live_speed)
                        .desired_width(50.0)
                        .hint_text("initial"),
                )
                .labelled_by(l.id)
                .on_hover_text(
                    "live mode's starting speed [m/s]; empty: the editor's initial speed",
                );
                ui.label("m/s");
            }
        }
    }
}

/// Lays out `add` in a strip exactly `width` wide and one control high, whatever it holds (a button,
/// or a progress bar and a button), so that nothing after it moves and the row keeps its height.
fn fixed(ui: &mut egui::Ui, width: f32, add: impl FnOnce(&mut egui::Ui)) {
    let size = egui::vec2(width, ui.spacing().interact_size.y);
    ui.allocate_ui_with_layout(
        size,
        egui::Layout::left_to_right(egui::Align::Center),
        |ui| {
            ui.set_min_size(size);
            ui.set_max_width(width);
            add(ui);
        },
    );
}
