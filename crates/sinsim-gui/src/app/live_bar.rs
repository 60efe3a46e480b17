//! The live bar: fly with buttons or keys, at a chosen speed-up, with the INS flown alongside on a
//! worker thread (`crate::live`), and the speed, heading and height read out.

use super::SinsimApp;
use crate::draft::DraftError;
use crate::live::{Live, COMMANDS};
use egui::RichText;

/// What *Stop live* is waiting for the user to decide.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopLive {
    /// Asking whether the flight replaces the editor's segments.
    Asking,
}

impl SinsimApp {
    /// Starts live mode from the editor's initial state and settings, at the *Live speed* typed (the
    /// editor's initial speed when empty). The Monte Carlo envelopes go: they were of another scenario.
    pub fn start_live(&mut self) {
        if !self.validate() {
            self.status = "live: the scenario is not valid; mend it first".into();
            return;
        }
        let mut base = self.scenario.clone().expect("validated");
        let speed = self.live_speed.trim();
        if !speed.is_empty() {
            match speed.parse::<f64>() {
                Ok(v) if (0.0..=sinsim::motion::MAX_SPEED).contains(&v) => {
                    base.initial.speed_mps = v;
                }
                _ => {
                    self.status = format!(
                        "Live speed \"{speed}\": allowed a speed from 0 to {} m/s, or empty for the \
                         initial speed",
                        sinsim::motion::MAX_SPEED
                    );
                    return;
                }
            }
        }
        if let Some(j) = self.job.take() {
            j.cancel();
        }
        self.edited_at = None;
        self.mc = None;
        let mut left_out = Vec::new();
        if base.motion.smoothing_s > 0.0 {
            left_out.push("smoothing");
        }
        if base.alignment.is_some() {
            left_out.push("the alignment");
        }
        if base.fusion.as_ref().is_some_and(|f| f.smoother) {
            left_out.push("the smoother");
        }
        self.live_initial_speed = base.initial.speed_mps;
        self.live_frame_at = None;
        self.live = Some(Live::new(&base));
        self.stop_live = None;
        self.status = if left_out.is_empty() {
            "live: fly with the buttons or the keys".into()
        } else {
            format!(
                "live: fly with the buttons or the keys (flown without {})",
                left_out.join(", ")
            )
        };
    }

    /// Asks whether the flight replaces the editor's segments (see [`SinsimApp::confirm_stop_live`]).
    pub fn stop_live(&mut self) {
        if self.live.is_some() {
            self.stop_live = Some(StopLive::Asking);
        }
    }

    /// Ends live mode. With `keep`, the recorded segments replace the editor's, the scenario gets a new
    /// name and no file (a *Save* then asks for one, and cannot overwrite the file it came from); without,
    /// the flight is dropped and the editor is as it was.
    pub fn confirm_stop_live(&mut self, keep: bool) {
        self.stop_live = None;
        let Some(l) = self.live.take() else {
            return;
        };
        let segs = l.finish();
        if !keep || segs.is_empty() {
            self.status = "live: flight discarded; the editor is as it was".into();
            self.edited_at = Some(f64::NEG_INFINITY);
            return;
        }
        self.status = format!(
            "live: recorded {} segments as \"{}-live\"; Save asks for a file",
            segs.len(),
            self.draft.name
        );
        self.draft.name = format!("{}-live", self.draft.name);
        self.draft
            .initial
            .insert("speed_mps".into(), format!("{}", self.live_initial_speed));
        self.draft.segments = segs;
        self.path.clear();
        self.selected = None;
        self.edited_at = Some(f64::NEG_INFINITY);
        if let Some(note) = self.fit_to_new_segments() {
            self.status.push_str(&format!("; {note}"));
        }
        self.validate();
    }

    /// Adapts, or drops, what the recorded segments cannot satisfy, and says what it did: a static
    /// `[alignment]` needs the vehicle at rest for its window, which a flight started in motion does
    /// not give (the scenario was invalid at once).
    fn fit_to_new_segments(&mut self) -> Option<String> {
        if self.validate() || !self.draft.align.on {
            return None;
        }
        // Only when the alignment is what fails: without it the scenario holds.
        let mut without = self.draft.clone();
        without.align.on = false;
        if without
            .scenario()
            .and_then(|s| s.plan().map_err(DraftError::Scenario))
            .is_err()
        {
            return None;
        }
        let old = self.draft.align.clone();
        // A static window that the recorded rest at the start can still hold (at least 10 s).
        let rest: f64 = self
            .draft
            .segments
            .iter()
            .take_while(|s| s.kind == "static" || s.kind == "sway")
            .filter_map(|s| {
                s.values
                    .get("duration_s")
                    .and_then(|v| v.parse::<f64>().ok())
            })
            .sum();
        if old.method != "gnss" && rest >= 10.0 {
            self.draft.align.duration_s = format!("{}", rest.floor());
            if self.validate() {
                return Some(format!(
                    "the alignment window is now {} s, the rest the flight starts with",
                    rest.floor()
                ));
            }
        }
        self.draft.align = crate::align_draft::AlignDraft { on: false, ..old };
        Some(
            "alignment turned off: the flight does not start at rest long enough for it (tick it \
             again with method gnss, or add a static segment first)"
                .into(),
        )
    }

    pub(super) fn live_bar(&mut self, ui: &mut egui::Ui) {
        let Some(live) = self.live.as_mut() else {
            return;
        };
        // Keys fly the vehicle only when no text field has the focus ("w" typed into a path is a "w").
        let keys = !ui.ctx().egui_wants_keyboard_input() && self.stop_live.is_none();
        let mut stop = false;
        ui.horizontal(|ui| {
            ui.label(RichText::new(format!("LIVE  t = {:.1} s", live.t)).strong());
            // A key flies its command while it is held and the vehicle cruises on when it is let
            // go; a button latches its command until another is chosen.
            for (label, key) in COMMANDS {
                let active = live.command == label;
                let pressed = keys && ui.input(|i| i.key_pressed(key));
                let released = keys && ui.input(|i| i.key_released(key));
                if ui
                    .selectable_label(active, format!("{label} ({key:?})"))
                    .on_hover_text("hold the key, or click to keep it on")
                    .clicked()
                    || pressed
                {
                    live.command(label);
                } else if released && active && label != COMMANDS[0].0 {
                    live.command(COMMANDS[0].0);
                }
            }
            ui.separator();
            let l = ui.label("Speed-up");
            ui.add(egui::Slider::new(&mut live.speedup, 0.25..=20.0).logarithmic(true))
                .labelled_by(l.id);
            stop = ui.button("Stop live").clicked();
        });
        ui.horizontal(|ui| match live.now() {
            Some(now) => {
                let v = now.vel.to_array();
                // Heading clockwise from north = −yaw (the yaw counts counter-clockwise).
                // (+0.0 turns −0.0 into 0.0, and 359.96° shows as 0.0°, not 360.0°.)
                let mut heading = (-now.attitude.yaw.to_degrees()).rem_euclid(360.0) + 0.0;
                if heading >= 359.95 {
                    heading = 0.0;
                }
                ui.label(format!(
                    "speed {:.1} m/s   heading {heading:.1}°   height {:.1} m   climb {:+.1} m/s",
                    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
                    now.height,
                    v[2]
                ));
            }
            None => {
                ui.label("starting…");
            }
        });
        if stop {
            self.stop_live();
        }
    }

    /// The confirmation of *Stop live*.
    pub(super) fn stop_live_dialog(&mut self, ui: &mut egui::Ui) {
        if self.stop_live.is_none() {
            return;
        }
        let n = self.live.as_ref().map_or(0, |l| l.recorded.len() + 1);
        let mut answer = None;
        egui::Modal::new(egui::Id::unique("stop-live")).show(ui.ctx(), |ui| {
            ui.heading("End the live flight?");
            ui.label(format!(
                "The flight (about {n} segments) replaces the editor's {} segments, as a new scenario \
                 \"{}-live\" without a file.",
                self.draft.segments.len(),
                self.draft.name
            ));
            ui.horizontal(|ui| {
                if ui.button("Replace the segments").clicked() {
                    answer = Some(Some(true));
                }
                if ui.button("Discard the flight").clicked() {
                    answer = Some(Some(false));
                }
                if ui.button("Keep flying").clicked() {
                    answer = Some(None);
                }
            });
        });
        match answer {
            Some(Some(keep)) => self.confirm_stop_live(keep),
            Some(None) => self.stop_live = None,
            None => {}
        }
    }

    /// Advances the live vehicle by the frame's time; the worker flies it, and its newest snapshot is
    /// shown.
    pub(super) fn live_step(&mut self, ui: &mut egui::Ui) {
        // The wall-clock time since the last live frame (not egui's stable_dt, which stands for the
        // last frame's length and lags when frames come seldom, as in a busy or background page); a
        // pause longer than a quarter second is not flown through at once.
        let now = ui.input(|i| i.time);
        let dt = (now - self.live_frame_at.unwrap_or(now)).clamp(0.0, 0.25);
        self.live_frame_at = Some(now);
        let asking = self.stop_live.is_some();
        let Some(live) = self.live.as_mut() else {
            return;
        };
        // While the confirmation is open the clock stands still.
        if !asking {
            live.frame(dt);
        }
        ui.ctx().request_repaint();
        if let Some(r) = live.take_result() {
            self.result = Some(r);
        }
        if let Some(m) = live.message.take() {
            self.status = format!("live: {m}");
        }
        if let Some(e) = live.error() {
            self.status = format!("live stopped: {e}");
            self.live = None;
            self.stop_live = None;
        }
    }
}
