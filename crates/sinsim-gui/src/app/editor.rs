//! The scenario editor: name, seed, initial state, IMU errors, navigation settings, every field as typed.

use super::messages::say;

/// An error's table (when known), key and message.
type TableKeyMessage = (Option<String>, String, String);
use super::{field, hinted, SinsimApp};
use crate::draft::INITIAL;
use crate::sensor_draft::{label, preset_hints, preset_model, TRIADS};
use egui::Color32;
use sinsim::gnss::GnssPreset;
use sinsim::imu::spec;
use sinsim::imu::Preset;
use sinsim::nav::VerticalKind;
use sinsim::Named;

impl SinsimApp {
    /// The editor; returns whether anything changed.
    pub(super) fn editor(&mut self, ui: &mut egui::Ui) -> bool {
        let mut changed = false;
        // The error's table and key, from the draft's TOML written once a frame: for a message about
        // one of the other sections' fields (shown at that field) and about a sensor term.
        let toml = self
            .error
            .as_ref()
            .map(|_| self.draft.to_toml().unwrap_or_default());
        let (at, about) = match (&self.error, &toml) {
            (Some(e), Some(toml)) => (
                super::messages::at_field(e, toml),
                super::messages::table_key(e, toml).map(|(t, k)| (t, k, e.message())),
            ),
            _ => (None, None),
        };
        // The banner's line is always there, so the fields below do not move when it comes and goes.
        match &self.error {
            Some(e) => {
                // One short line saying where (the whole message, in the field's words, is at its
                // field): a message that wrapped would move every field below it mid-typing.
                let kind = e
                    .segment()
                    .and_then(|n| self.draft.segments.get(n - 1))
                    .map(|s| s.kind.clone());
                let key = super::messages::error_key(e, kind.as_deref());
                let label = |k: &str| super::messages::in_words(&format!("`{k}`"), kind.as_deref());
                let text = match (e.segment(), key, &at) {
                    (Some(n), Some(k), _) => format!("Not valid: segment {n}, {}", label(k)),
                    (Some(n), None, _) => format!("Not valid: segment {n} (see its row)"),
                    (None, Some(k), _) => format!("Not valid: {} (Initial state)", label(k)),
                    (None, None, Some(a)) => format!("Not valid: {} (see the field)", a.label),
                    (None, None, None) => format!("Not valid: {}", e.message()),
                };
                // Cut at the panel's edge only when no field shows the message (egui shows the
                // whole of a cut label on hover).
                ui.add(
                    egui::Label::new(
                        egui::RichText::new(&text).color(Color32::from_rgb(220, 50, 50)),
                    )
                    .truncate(),
                );
            }
            None => {
                ui.weak("Valid scenario");
            }
        }
        egui::CollapsingHeader::new("Scenario")
            .default_open(true)
            .show(ui, |ui| {
                changed |= field(ui, "Name", "", &mut self.draft.name);
                say(ui, &at, "", "name");
                changed |= field(ui, "Seed", "", &mut self.draft.seed);
                say(ui, &at, "", "seed");
                changed |= field(ui, "Table 2 times", "s", &mut self.draft.times);
                say(ui, &at, "output", "times_s");
            });
        egui::CollapsingHeader::new("Initial state")
            .default_open(true)
            .show(ui, |ui| {
                let at = self
                    .error
                    .as_ref()
                    .filter(|e| super::messages::about_initial(e))
                    .map(|e| (super::messages::error_key(e, None), e.message()));
                for (k, label, unit) in INITIAL {
                    let text = self.draft.initial.entry(k.to_string()).or_default();
                    changed |= field(ui, label, unit, text);
                    // The message under the field it is about, in the editor's words, whole.
                    if let Some((_, m)) = at.as_ref().filter(|(key, _)| *key == Some(k)) {
                        super::messages::show(ui, &super::messages::in_words(m, None));
                    }
                }
            });
        egui::CollapsingHeader::new("IMU errors")
            .default_open(false)
            .show(ui, |ui| {
                changed |= field(ui, "IMU rate", "Hz", &mut self.draft.rate_hz);
                say(ui, &at, "imu", "rate_hz");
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
                ui.weak(
                    "Body axes: x right, y forward, z up. Grey values are the preset's; type to \
                     override a term (all its values), empty it to take the preset's again.",
                );
                changed |= self.sensor_terms(ui, &about);
            });
        egui::CollapsingHeader::new("Navigation")
            .default_open(false)
            .show(ui, |ui| {
                changed |= field(ui, "Sub-samples", "", &mut self.draft.subsamples);
                say(ui, &at, "nav", "subsamples");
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
                    say(ui, &at, "gnss", "rate_hz");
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
                    say(ui, &at, "gnss", "lever_arm_m");
                    // σ per axis; the empty fields show the preset's.
                    let preset = sinsim::gnss::GnssPreset::from_name(&a.preset)
                        .map(|p| sinsim::gnss::GnssSettings::preset(p, 1.0));
                    for (label, unit, texts, hint, key) in [
                        (
                            "Position σ",
                            "m",
                            &mut a.position_sigma,
                            preset.as_ref().map(|p| p.position_sigma_m),
                            "position_sigma_m",
                        ),
                        (
                            "Velocity σ",
                            "m/s",
                            &mut a.velocity_sigma,
                            preset.as_ref().and_then(|p| p.velocity_sigma_mps),
                            "velocity_sigma_mps",
                        ),
                    ] {
                        ui.horizontal(|ui| {
                            let l = ui.add_sized([150.0, 18.0], egui::Label::new(label));
                            for (k, (axis, t)) in
                                ["E", "N", "U"].iter().zip(texts.iter_mut()).enumerate()
                            {
                                let h = hint.map_or("none".to_string(), |v| {
                                    sinsim::names::shown_number(v[k])
                                });
                                changed |= ui
                                    .add(
                                        egui::TextEdit::singleline(t)
                                            .desired_width(50.0)
                                            .hint_text(h)
                                            .id_salt((label, *axis)),
                                    )
                                    .labelled_by(l.id)
                                    .on_hover_text(format!(
                                        "{label} {axis} [{unit}]; empty: the preset's"
                                    ))
                                    .changed();
                            }
                            ui.label(unit);
                        });
                        say(ui, &at, "gnss", key);
                    }
                    changed |= field(ui, "Outages", "s", &mut a.outages);
                    say(ui, &at, "gnss", "outages");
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
                        changed |= ui.checkbox(&mut a.smoother, "RTS smoother").changed();
                        ui.label("Aids");
                        let defaults = sinsim::fusion::FusionSettings::default();
                        let shown = sinsim::names::shown_number;
                        for (on, label, hover, sigma, sigma_label, default, key) in [
                            (
                                &mut a.zupt,
                                "Zero-velocity updates at rest",
                                "ZUPT: the filter is told the velocity is zero while the vehicle \
                                 stands (a simulation knows when)",
                                &mut a.zupt_sigma,
                                "ZUPT σ",
                                defaults.zupt_sigma_mps,
                                "zupt_sigma_mps",
                            ),
                            (
                                &mut a.nhc,
                                "Non-holonomic constraint",
                                "a land vehicle neither slides sideways nor leaves the road: no \
                                 lateral or vertical body velocity",
                                &mut a.nhc_sigma,
                                "NHC σ",
                                defaults.nhc_sigma_mps,
                                "nhc_sigma_mps",
                            ),
                        ] {
                            changed |= ui.checkbox(on, label).on_hover_text(hover).changed();
                            if *on {
                                changed |= hinted(ui, sigma_label, "m/s", sigma, &shown(default));
                                say(ui, &at, "fusion", key);
                            }
                        }
                        changed |= hinted(ui, "Odometer σ", "m/s", &mut a.odometer_sigma, "none");
                        say(ui, &at, "fusion", "odometer_sigma_mps");
                        changed |= ui
                            .checkbox(&mut a.markov, "Estimate the receiver's correlated error")
                            .on_hover_text(
                                "three more states for the fixes' Gauss–Markov error (when the \
                                 receiver has one); off, the filter takes the whole σ as white",
                            )
                            .changed();
                    }
                }
            });
        egui::CollapsingHeader::new("Initial alignment")
            .default_open(false)
            .show(ui, |ui| {
                let a = &mut self.draft.align;
                changed |= ui
                    .checkbox(&mut a.on, "Align before navigating")
                    .on_hover_text(
                        "the run finds the initial attitude from the first seconds of its own \
                         erroneous IMU data (the vehicle at rest or swaying), then navigates from it",
                    )
                    .changed();
                if a.on {
                    ui.horizontal(|ui| {
                        ui.add_sized([150.0, 18.0], egui::Label::new("Method"));
                        for m in sinsim::align::AlignMethod::names() {
                            changed |= ui.selectable_value(&mut a.method, m.to_string(), m).changed();
                        }
                    });
                    changed |= field(ui, "Alignment window", "s", &mut a.duration_s);
                    say(ui, &at, "alignment", "duration_s");
                    changed |= field(ui, "Base motion", "m", &mut a.base_motion_m);
                    say(ui, &at, "alignment", "base_motion_m");
                    ui.weak("base motion: the Kalman alignment's measurement σ (empty: 0.05 m)");
                }
            });
        changed |= self.segment_list(ui);
        changed
    }

    /// Every error term of both triads: a row per term with its unit (any of the term's keys) and its
    /// values, the preset's shown in the empty fields.
    /// `about`: the error's table, key and message, shown under the term's row it is about
    /// (`[imu.gyro] `bias_dph` …`).
    fn sensor_terms(&mut self, ui: &mut egui::Ui, about: &Option<TableKeyMessage>) -> bool {
        let mut changed = false;
        // The preset's model once a frame, for the hints of every term of both triads.
        let model = preset_model(&self.draft.preset);
        for (name, sensor) in TRIADS {
            let title = if name == "gyro" {
                "Gyro"
            } else {
                "Accelerometer"
            };
            egui::CollapsingHeader::new(title)
                .id_salt(("sensor-triad", name))
                .default_open(true)
                .show(ui, |ui| {
                    let terms = spec::terms(sensor);
                    for (k, (term, d)) in terms
                        .iter()
                        .zip(self.draft.sensor.triad_mut(sensor))
                        .enumerate()
                    {
                        let text = label(sensor, term);
                        let hints = preset_hints(model.as_ref(), sensor, &d.key, term.len);
                        let axes = axis_names(term.len);
                        ui.horizontal(|ui| {
                            let l = ui.add_sized([150.0, 18.0], egui::Label::new(&text).truncate());
                            l.clone().on_hover_text(&text);
                            let unit = term
                                .keys
                                .iter()
                                .find(|(key, _)| *key == d.key)
                                .map_or("", |(_, u)| u);
                            if term.keys.len() > 1 {
                                egui::ComboBox::from_id_salt(("unit", name, k))
                                    .width(70.0)
                                    .selected_text(unit)
                                    .show_ui(ui, |ui| {
                                        for (key, u) in &term.keys {
                                            changed |= ui
                                                .selectable_value(&mut d.key, key.to_string(), *u)
                                                .on_hover_text(*key)
                                                .changed();
                                        }
                                    });
                            } else {
                                ui.add_sized([70.0, 18.0], egui::Label::new(unit));
                            }
                            ui.vertical(|ui| {
                                for (row, chunk) in d.texts.chunks_mut(3).enumerate() {
                                    ui.horizontal(|ui| {
                                        for (j, t) in chunk.iter_mut().enumerate() {
                                            let i = row * 3 + j;
                                            changed |= ui
                                                .add(
                                                    egui::TextEdit::singleline(t)
                                                        .desired_width(56.0)
                                                        .hint_text(&hints[i])
                                                        .id_salt(("sensor", name, k, i)),
                                                )
                                                .labelled_by(l.id)
                                                .on_hover_text(format!(
                                                    "{text} {} [{unit}] ({})",
                                                    axes[i], d.key
                                                ))
                                                .changed();
                                        }
                                    });
                                }
                            });
                        });
                        // This term's message, under its row, named as the row is.
                        let table = format!("imu.{name}");
                        if let Some((_, key, m)) = about.as_ref().filter(|(t, key, _)| {
                            t.as_deref() == Some(table.as_str())
                                && term.keys.iter().any(|(k, _)| k == key)
                        }) {
                            let words = m
                                .replace(&format!("[{table}] "), "")
                                .replace(&format!("`{key}`"), &text);
                            super::messages::show(ui, &words);
                        }
                    }
                });
        }
        changed
    }
}

/// The names of a term's values: per axis, the six misalignments ("xy" is the part of the y input the
/// x axis senses), or the 3 × 3 g-sensitivity row by row.
fn axis_names(len: usize) -> Vec<&'static str> {
    match len {
        6 => vec!["xy", "xz", "yx", "yz", "zx", "zy"],
        9 => vec!["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"],
        _ => vec!["x", "y", "z"],
    }
}
