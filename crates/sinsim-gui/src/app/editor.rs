//! The scenario editor: name, seed, initial state, IMU errors, navigation settings, every field as typed.

use super::{field, SinsimApp};
use crate::draft::{INITIAL, SENSOR};
use egui::Color32;
use sinsim::gnss::GnssPreset;
use sinsim::imu::Preset;
use sinsim::nav::VerticalKind;
use sinsim::Named;

impl SinsimApp {
    /// The editor; returns whether anything changed.
    pub(super) fn editor(&mut self, ui: &mut egui::Ui) -> bool {
        let mut changed = false;
        // The banner's line is always there, so the fields below do not move when it comes and goes.
        match &self.error {
            Some(e) => {
                ui.colored_label(Color32::from_rgb(220, 50, 50), format!("Not valid: {e}"));
            }
            None => {
                ui.weak("Valid scenario");
            }
        }
        egui::CollapsingHeader::new("Scenario")
            .default_open(true)
            .show(ui, |ui| {
                changed |= field(ui, "Name", "", &mut self.draft.name);
                changed |= field(ui, "Seed", "", &mut self.draft.seed);
                changed |= field(ui, "Table 2 times", "s", &mut self.draft.times);
            });
        egui::CollapsingHeader::new("Initial state")
            .default_open(true)
            .show(ui, |ui| {
                for (k, label, unit) in INITIAL {
                    let text = self.draft.initial.entry(k.to_string()).or_default();
                    changed |= field(ui, label, unit, text);
                }
            });
        egui::CollapsingHeader::new("IMU errors")
            .default_open(false)
            .show(ui, |ui| {
                changed |= field(ui, "IMU rate", "Hz", &mut self.draft.rate_hz);
                ui.horizontal(|ui| {
                    ui.add_sized([150.0, 18.0], egui::Label::new("Preset"));
                    egui::ComboBox::from_id_salt("preset")
                        .selected_text(self.draft.preset.clone())
                        .show_ui(ui, |ui| {
                            for p in Preset::names() {
                                changed |= ui
                                    .selectable_value(&mut self.draft.preset, p.to_string(), p)
                                    .changed();
                            }
                        });
                });
                ui.label("Per axis x, y, z (empty: the preset's value)");
                for (triad, key, label, unit) in SENSOR {
                    let texts = self
                        .draft
                        .sensor
                        .entry((triad.to_string(), key.to_string()))
                        .or_default();
                    ui.horizontal(|ui| {
                        let l = ui.add_sized([150.0, 18.0], egui::Label::new(label));
                        for (axis, t) in ["x", "y", "z"].iter().zip(texts.iter_mut()) {
                            let r = ui
                                .add(
                                    egui::TextEdit::singleline(t)
                                        .desired_width(50.0)
                                        .id_salt(("sensor", triad, key, *axis)),
                                )
                                .labelled_by(l.id)
                                .on_hover_text(format!("{label} {axis} [{unit}]"));
                            changed |= r.changed();
                        }
                        ui.label(unit);
                    });
                }
            });
        egui::CollapsingHeader::new("Navigation")
            .default_open(false)
            .show(ui, |ui| {
                changed |= field(ui, "Sub-samples", "", &mut self.draft.subsamples);
                ui.horizontal(|ui| {
                    ui.add_sized([150.0, 18.0], egui::Label::new("Vertical channel"));
                    for v in VerticalKind::names() {
                        changed |= ui
                            .selectable_value(&mut self.draft.vertical, v.to_string(), v)
                            .changed();
                    }
                });
            });
        egui::CollapsingHeader::new("GNSS / fusion")
            .default_open(false)
            .show(ui, |ui| {
                let a = &mut self.draft.aiding;
                changed |= ui.checkbox(&mut a.gnss, "GNSS receiver").changed();
                if a.gnss {
                    ui.horizontal(|ui| {
                        ui.add_sized([150.0, 18.0], egui::Label::new("GNSS preset"));
                        egui::ComboBox::from_id_salt("gnss_preset")
                            .selected_text(a.preset.clone())
                            .show_ui(ui, |ui| {
                                for p in GnssPreset::names() {
                                    changed |= ui
                                        .selectable_value(&mut a.preset, p.to_string(), p)
                                        .changed();
                                }
                            });
                    });
                    changed |= field(ui, "GNSS rate", "Hz", &mut a.rate_hz);
                    ui.horizontal(|ui| {
                        let l = ui.add_sized([150.0, 18.0], egui::Label::new("Lever arm"));
                        for (axis, t) in ["right", "forward", "up"]
                            .iter()
                            .zip(a.lever_arm.iter_mut())
                        {
                            changed |= ui
                                .add(
                                    egui::TextEdit::singleline(t)
                                        .desired_width(50.0)
                                        .id_salt(("lever", *axis)),
                                )
                                .labelled_by(l.id)
                                .on_hover_text(format!("antenna {axis} of the IMU [m]"))
                                .changed();
                        }
                        ui.label("m");
                    });
                    changed |= field(ui, "Outages", "s", &mut a.outages);
                    ui.weak("start-end, start-end (e.g. 120-180, 300-360)");
                    changed |= ui.checkbox(&mut a.fusion, "GNSS/INS filter").changed();
                    if a.fusion {
                        changed |= ui
                            .checkbox(&mut a.scales, "Estimate scale factors (21 states)")
                            .on_hover_text(
                                "15 states: position, velocity, attitude, gyro and accelerometer \
                                 biases; 21 adds a scale factor per sensor axis",
                            )
                            .changed();
                        changed |= ui
                            .checkbox(&mut a.smoother, "RTS smoother (in exported files)")
                            .changed();
                    }
                }
            });
        changed |= self.segment_list(ui);
        changed
    }
}
