//! The live bar: fly with buttons or keys, at a chosen speed-up, with the INS re-simulated alongside.

use super::SinsimApp;
use crate::jobs::simulate;
use crate::live::{Live, COMMANDS};
use egui::RichText;

impl SinsimApp {
    /// Starts live mode from the editor's initial state and settings.
    pub fn start_live(&mut self) {
        if let Some(j) = self.job.take() {
            j.cancel();
        }
        self.edited_at = None;
        self.live = Some(Live::new());
        self.status = "live: fly with the buttons or the keys".into();
    }

    /// Ends live mode: the recorded segments replace the editor's.
    pub fn stop_live(&mut self) {
        if let Some(l) = self.live.take() {
            let segs = l.finish();
            self.status = format!("live: recorded {} segments", segs.len());
            self.draft.segments = segs;
            self.selected = None;
            self.edited_at = Some(f64::NEG_INFINITY);
            self.validate();
        }
    }

    pub(super) fn live_bar(&mut self, ui: &mut egui::Ui) {
        let Some(live) = self.live.as_mut() else {
            return;
        };
        let mut stop = false;
        // Keys fly the vehicle only when no text field has the focus ("w" typed into a path is a "w").
        let keys = !ui.ctx().egui_wants_keyboard_input();
        ui.horizontal(|ui| {
            ui.label(RichText::new(format!("LIVE  t = {:.1} s", live.t)).strong());
            for (label, key) in COMMANDS {
                let active = live.command == label;
                let pressed = keys && ui.input(|i| i.key_pressed(key));
                if ui
                    .selectable_label(active, format!("{label} ({key:?})"))
                    .clicked()
                    || pressed
                {
                    live.command(label);
                }
            }
            ui.separator();
            let l = ui.label("Speed-up");
            ui.add(egui::Slider::new(&mut live.speedup, 0.25..=20.0).logarithmic(true))
                .labelled_by(l.id);
            stop = ui.button("Stop live").clicked();
        });
        if stop {
            self.stop_live();
        }
    }

    /// Advances the live vehicle by the frame's time and re-simulates the flight so far.
    pub(super) fn live_step(&mut self, ui: &mut egui::Ui) {
        let dt = ui.input(|i| i.stable_dt).clamp(0.0, 0.1) as f64;
        let Some(live) = self.live.as_mut() else {
            return;
        };
        live.t += dt * live.speedup;
        ui.ctx().request_repaint();
        let draft = live.draft(&self.draft);
        if draft.segments.is_empty() {
            return; // the first 50 ms: nothing to fly yet
        }
        match draft.scenario() {
            Ok(s) => {
                let stop = std::sync::atomic::AtomicBool::new(false);
                let done = std::sync::atomic::AtomicU64::new(0);
                match simulate(&s, &stop, &done) {
                    Ok(r) => self.result = Some(r),
                    Err(e) => self.status = format!("live: {e}"),
                }
            }
            // A command the vehicle cannot fly any further (e.g. throttle down below standstill):
            // record it up to now and cruise on.
            Err(e) => {
                self.status = format!("live: {e}; cruising");
                let l = self.live.as_mut().expect("checked");
                l.t -= dt * l.speedup;
                l.command("Cruise");
            }
        }
    }
}
