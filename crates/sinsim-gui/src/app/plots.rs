//! The plot tabs: trajectory, attitude and velocity, IMU, errors (with Monte Carlo envelopes), the
//! GNSS/INS filter's errors with 3σ, Table 2.

use super::fusion_tab::{fusion_plots, nees_plot};
use super::plot_kit::*;
use super::{SinsimApp, Tab};
use crate::jobs::Series;
use egui::Color32;
use egui_plot::{Line, LineStyle, PlotPoints, Points, VLine};
use sinsim::imu::units::MILLI_G;
use sinsim::{Named, SegmentKind};

const TABS: [(Tab, &str); 7] = [
    (Tab::Trajectory, "Trajectory"),
    (Tab::Motion, "Attitude & velocity"),
    (Tab::Imu, "IMU"),
    (Tab::Errors, "Errors"),
    (Tab::Fusion, "GNSS/INS"),
    (Tab::Align, "Alignment"),
    (Tab::Table, "Table 2"),
];

/// A colour per segment kind (map) and per axis.
fn kind_colour(kind: SegmentKind) -> Color32 {
    match kind {
        SegmentKind::Static => Color32::GRAY,
        SegmentKind::Uniform => Color32::from_rgb(60, 120, 220),
        SegmentKind::Accelerate => Color32::from_rgb(40, 170, 80),
        SegmentKind::Decelerate => Color32::from_rgb(200, 140, 30),
        SegmentKind::Turn => Color32::from_rgb(220, 60, 60),
        SegmentKind::Climb => Color32::from_rgb(150, 70, 200),
        SegmentKind::Dive => Color32::from_rgb(90, 40, 140),
        SegmentKind::Custom => Color32::from_rgb(20, 160, 170),
        SegmentKind::Sway => Color32::from_rgb(120, 120, 60),
    }
}

/// The error the sensor model added, measured − ideal per axis (both series are taken at the same
/// samples), times `scale` (3600 for °/s → °/h).
pub fn imu_error(measured: &[Series; 3], ideal: &[Series; 3], scale: f64) -> [Series; 3] {
    std::array::from_fn(|k| {
        measured[k]
            .iter()
            .zip(&ideal[k])
            .map(|(m, i)| [m[0], (m[1] - i[1]) * scale])
            .collect()
    })
}

impl SinsimApp {
    /// The selected segment's start and end [s] in the plan of the editor's segments (none while the
    /// plan is of other segments).
    pub fn selected_span(&self) -> Option<(f64, f64)> {
        let p = self.matching_plan()?;
        let s = p.segments.get(self.selected?)?;
        Some((s.t_start, s.t_end))
    }

    /// The choice between the pure inertial solution and the GNSS/INS filter (Errors and Table 2 of a
    /// scenario with a filter).
    pub(super) fn solution_choice(&mut self, ui: &mut egui::Ui) {
        ui.selectable_value(&mut self.filter_errors, false, "pure inertial")
            .on_hover_text("the strapdown solution alone, never corrected by GNSS");
        ui.selectable_value(&mut self.filter_errors, true, "GNSS/INS filter");
        ui.separator();
    }

    pub(super) fn plots(&mut self, ui: &mut egui::Ui) {
        // Wrapped: the Errors tab's Monte Carlo controls must not widen the panel past the window.
        ui.horizontal_wrapped(|ui| {
            for (tab, name) in TABS {
                ui.selectable_value(&mut self.tab, tab, name);
            }
            if self.tab == Tab::Imu {
                ui.separator();
                ui.selectable_value(&mut self.imu_errors, false, "outputs");
                ui.selectable_value(&mut self.imu_errors, true, "errors (measured − ideal)");
            }
            if self.tab == Tab::Fusion && self.draft.aiding.gnss {
                ui.separator();
                ui.toggle_value(&mut self.draw_outages, "Draw outages")
                    .on_hover_text(
                    "drag across a plot to add a GNSS outage, drag an outage's edge to move it, \
                         click inside one to remove it (Ctrl+Z takes an edit back)",
                );
            }
            if self.tab == Tab::Errors {
                ui.separator();
                ui.checkbox(&mut self.log_errors, "log scale");
                ui.separator();
                let l = ui.label("Runs");
                ui.add(egui::TextEdit::singleline(&mut self.mc_runs).desired_width(50.0))
                    .labelled_by(l.id);
                match &self.mc_job {
                    Some(j) => {
                        ui.add(
                            egui::ProgressBar::new(j.progress())
                                .desired_width(120.0)
                                .show_percentage(),
                        );
                        if ui.button("Cancel Monte Carlo").clicked() {
                            self.cancel_monte_carlo();
                        }
                    }
                    None => {
                        if ui.button("Monte Carlo").clicked() {
                            self.start_monte_carlo();
                        }
                    }
                }
            }
        });
        ui.separator();
        if self.error.is_some() && self.result.is_some() && self.live.is_none() {
            ui.colored_label(
                Color32::from_rgb(220, 50, 50),
                "stale: the plots show the last valid scenario; mend the editor's error to update them",
            );
        }
        let shown = self.shown();
        if self.result.is_none() && shown.is_some() {
            if let Some(j) = &self.job {
                ui.label(format!(
                    "simulating: {:.0} % streamed; the plots fill as the run goes (Cancel in the top bar)",
                    100.0 * j.progress()
                ));
            }
        }
        let Some(r) = shown.as_ref() else {
            ui.label(if self.job.is_some() {
                "simulating…"
            } else {
                "no result yet"
            });
            return;
        };
        let live = self.live.is_some();
        let half = (ui.available_height() / 2.0 - 8.0).max(120.0);
        // The selected segment's start and end [s], marked on every plot over time.
        let span = self.selected_span();
        // The time axes' visible range, read off the plots over time as they are drawn (all share it).
        let view = std::cell::Cell::new(None);
        let duration = r.duration_s;
        let mark = |p: &mut egui_plot::PlotUi| {
            view.set(Some(clamp_time(p, duration)));
            if let Some((a, b)) = span {
                p.vline(VLine::new("selected segment", a).color(SELECTED).width(1.5));
                p.vline(VLine::new("", b).color(SELECTED).width(1.5));
            }
        };
        // `log`: the floor of a log-scale plot (see [`log_floor`]); `None` draws the values as they are.
        // `unit`: of the values, for the hover readout.
        let lines = |plot_ui: &mut egui_plot::PlotUi,
                     names: [&str; 3],
                     s: &[Series; 3],
                     log: Option<f64>,
                     unit: &str| {
            let named: Vec<(&str, &Series)> = names.iter().copied().zip(s.iter()).collect();
            super::readout::readout(plot_ui, r, &named, unit);
            for ((name, series), colour) in names.iter().zip(s).zip(AXES) {
                let pts: PlotPoints = series
                    .iter()
                    .map(|p| {
                        [
                            p[0],
                            log.map_or(p[1], |floor| p[1].abs().max(floor).log10()),
                        ]
                    })
                    .collect();
                plot_ui.line(Line::new(*name, pts).color(colour));
            }
        };
        match self.tab {
            Tab::Trajectory => {
                let mut kinds: Vec<SegmentKind> = Vec::new();
                for (kind, _) in &r.track {
                    if !kinds.contains(kind) {
                        kinds.push(*kind);
                    }
                }
                let mut items: Vec<(&str, Color32, bool)> = kinds
                    .iter()
                    .map(|k| (k.name(), kind_colour(*k), false))
                    .collect();
                if self.selected.is_some() {
                    items.push(("selected segment", SELECTED, false));
                }
                if self.result.is_none() && !r.planned.is_empty() {
                    items.push(("planned route", Color32::from_gray(110), false));
                }
                key(ui, &items);
                plot("map")
                    .data_aspect(1.0)
                    .height(half - KEY_PX)
                    .x_axis_label("east [m]")
                    .y_axis_label("north [m]")
                    .show(ui, |p| {
                        // The whole route, under what has streamed of it so far.
                        if !r.planned.is_empty() {
                            p.line(
                                Line::new("", PlotPoints::from(r.planned.clone()))
                                    .color(Color32::from_gray(110))
                                    .width(1.0),
                            );
                        }
                        let mut shown = std::collections::BTreeSet::new();
                        for (kind, s) in &r.track {
                            let name = if shown.insert(*kind) { kind.name() } else { "" };
                            p.line(
                                Line::new(name, PlotPoints::from(s.clone()))
                                    .color(kind_colour(*kind))
                                    .width(2.0),
                            );
                        }
                        // The selected segment over its own colour.
                        if let Some((_, line)) = self.selected.and_then(|i| r.track.get(i)) {
                            p.line(
                                Line::new("selected segment", PlotPoints::from(line.clone()))
                                    .color(SELECTED)
                                    .width(5.0),
                            );
                        }
                        p.points(
                            Points::new("segment starts", PlotPoints::from(r.boundaries.clone()))
                                .radius(2.0)
                                .color(Color32::from_gray(200)),
                        );
                        // The live vehicle, where the last streamed sample has it.
                        if live {
                            if let Some(v) = r.track.last().and_then(|(_, s)| s.last()) {
                                p.points(
                                    Points::new("vehicle", PlotPoints::from(vec![*v]))
                                        .radius(6.0)
                                        .shape(egui_plot::MarkerShape::Diamond)
                                        .color(Color32::from_rgb(255, 220, 60)),
                                );
                            }
                        }
                    });
                key(
                    ui,
                    &[
                        ("height", AXES[2], false),
                        ("segment boundaries", BOUNDARY, true),
                    ],
                );
                let (lo, hi) = min_span(&r.height, MIN_HEIGHT_SPAN_M);
                timed("height")
                    .height(half - KEY_PX)
                    .x_axis_label("time [s]")
                    .y_axis_label("height [m]")
                    .include_y(lo)
                    .include_y(hi)
                    .show(ui, |p| {
                        p.line(
                            Line::new("height", PlotPoints::from(r.height.clone())).color(AXES[2]),
                        );
                        super::readout::readout(p, r, &[("height", &r.height)], "m");
                        for t in &r.boundary_times {
                            p.vline(
                                VLine::new("", *t)
                                    .color(BOUNDARY)
                                    .style(LineStyle::dashed_loose()),
                            );
                        }
                        mark(p);
                    });
            }
            Tab::Motion => {
                key3(ui, ["pitch", "roll", "yaw"]);
                timed("attitude")
                    .height(half - KEY_PX)
                    .y_axis_label("attitude [°]")
                    .show(ui, |p| {
                        lines(p, ["pitch", "roll", "yaw"], &r.attitude, None, "°");
                        mark(p);
                    });
                key3(ui, ["east", "north", "up"]);
                timed("velocity")
                    .height(half - KEY_PX)
                    .x_axis_label("time [s]")
                    .y_axis_label("velocity [m/s]")
                    .show(ui, |p| {
                        lines(p, ["east", "north", "up"], &r.velocity, None, "m/s");
                        mark(p);
                    });
            }
            Tab::Imu if self.imu_errors => {
                // The sensor errors themselves: what the error model added to the ideal outputs.
                key3(ui, ["x (right)", "y (forward)", "z (up)"]);
                timed("gyro_error")
                    .height(half - KEY_PX)
                    .y_axis_label("gyro error [°/h]")
                    .show(ui, |p| {
                        let e = imu_error(&r.gyro_measured, &r.gyro_ideal, 3600.0);
                        lines(p, ["x (right)", "y (forward)", "z (up)"], &e, None, "°/h");
                        mark(p);
                    });
                key3(ui, ["x (right)", "y (forward)", "z (up)"]);
                timed("accel_error")
                    .height(half - KEY_PX)
                    .x_axis_label("time [s]")
                    .y_axis_label("accelerometer error [mg]")
                    .show(ui, |p| {
                        let e = imu_error(&r.accel_measured, &r.accel_ideal, 1.0 / MILLI_G);
                        lines(p, ["x (right)", "y (forward)", "z (up)"], &e, None, "mg");
                        mark(p);
                    });
            }
            Tab::Imu => {
                // Measured solid, ideal dashed and lighter: the two are told apart where they overlap.
                let both = |p: &mut egui_plot::PlotUi,
                            measured: &[Series; 3],
                            ideal: &[Series; 3],
                            unit: &str| {
                    lines(
                        p,
                        ["x measured", "y measured", "z measured"],
                        measured,
                        None,
                        unit,
                    );
                    for ((name, series), colour) in ["x ideal", "y ideal", "z ideal"]
                        .iter()
                        .zip(ideal)
                        .zip(AXES)
                    {
                        p.line(
                            Line::new(*name, PlotPoints::from(series.clone()))
                                .color(colour.gamma_multiply(0.6))
                                .width(2.0)
                                .style(LineStyle::dashed_dense()),
                        );
                    }
                };
                let imu_key = |ui: &mut egui::Ui| {
                    let items: Vec<(&str, Color32, bool)> = ["x", "y", "z"]
                        .iter()
                        .zip(AXES)
                        .map(|(n, c)| (*n, c, false))
                        .chain([("measured (solid)", Color32::GRAY, false)])
                        .chain([("ideal (dashed)", Color32::GRAY, true)])
                        .collect();
                    key(ui, &items);
                };
                imu_key(ui);
                timed("gyro")
                    .height(half - KEY_PX)
                    .y_axis_label("angular rate [°/s] (x right, y forward, z up)")
                    .show(ui, |p| {
                        both(p, &r.gyro_measured, &r.gyro_ideal, "°/s");
                        mark(p);
                    });
                imu_key(ui);
                timed("accel")
                    .height(half - KEY_PX)
                    .x_axis_label("time [s]")
                    .y_axis_label("specific force [m/s²]")
                    .show(ui, |p| {
                        both(p, &r.accel_measured, &r.accel_ideal, "m/s²");
                        mark(p);
                    });
            }
            Tab::Errors => {
                let log = self.log_errors;
                // The filter's errors, or the pure inertial solution's (said when there is a filter).
                if r.fused.is_some() {
                    ui.horizontal_wrapped(|ui| {
                        self.solution_choice(ui);
                        ui.label(if self.filter_errors {
                            "The GNSS/INS filter's errors (fused − truth)"
                        } else {
                            "The pure inertial solution's errors (navigation − truth, never \
                             corrected by GNSS)"
                        });
                    });
                }
                let filter = r.fused.as_ref().filter(|_| self.filter_errors);
                let mc = self.mc.as_ref();
                // The Monte Carlo's mean and σ of the solution shown.
                let stats = mc.and_then(|m| match filter {
                    None => Some((&m.times, &m.mean, &m.std)),
                    Some(_) => m
                        .fusion
                        .as_ref()
                        .map(|c| (&m.times, &c.fused_mean, &c.fused_std)),
                });
                // Mean ± σ of the Monte Carlo for components c0..c0+3, scaled, dashed in the axis colours.
                let envelopes =
                    |p: &mut egui_plot::PlotUi, c0: usize, scale: f64, log: Option<f64>| {
                        let Some((times, means, sds)) = stats else {
                            return;
                        };
                        for (k, colour) in AXES.iter().enumerate() {
                            for sign in [1.0, -1.0] {
                                let pts: PlotPoints = times
                                    .iter()
                                    .zip(means.iter().zip(sds))
                                    .map(|(t, (mean, sd))| {
                                        let y = (mean[c0 + k] + sign * sd[c0 + k]) * scale;
                                        [*t, log.map_or(y, |floor| y.abs().max(floor).log10())]
                                    })
                                    .collect();
                                p.line(
                                    Line::new("", pts)
                                        .color(colour.gamma_multiply(0.7))
                                        .style(LineStyle::dashed_loose()),
                                );
                            }
                        }
                    };
                let third = (ui.available_height() / 3.0 - 8.0).max(100.0);
                let unit = |u: &str| {
                    if log {
                        format!("log10 |error| [{u}]")
                    } else {
                        format!("error [{u}]")
                    }
                };
                let enu = ["east", "north", "up"];
                // (plot id, unit, series names, series, first Monte Carlo component, its scale)
                let (att, vel, pos) = match filter {
                    Some(f) => (&f.err_attitude, &f.err_velocity, &f.err_position),
                    None => (&r.err_attitude, &r.err_velocity, &r.err_position),
                };
                let panels = [
                    (
                        "err_att",
                        "°",
                        ["pitch", "roll", "yaw"],
                        att,
                        0,
                        180.0 / std::f64::consts::PI,
                    ),
                    ("err_vel", "m/s", enu, vel, 3, 1.0),
                    ("err_pos", "m", enu, pos, 6, 1.0),
                ];
                let mc_label = mc.map(|m| format!("Monte Carlo mean ± σ of {} runs", m.runs));
                for (i, (id, u, names, series, c0, scale)) in panels.into_iter().enumerate() {
                    let mut items: Vec<(&str, Color32, bool)> = names
                        .iter()
                        .zip(AXES)
                        .map(|(n, c)| (*n, c, false))
                        .collect();
                    if let (Some(_), Some(label)) = (stats, mc_label.as_deref()) {
                        items.push((label, Color32::GRAY, true));
                    }
                    key(ui, &items);
                    let mut plot = timed(id).height(third - KEY_PX).y_axis_label(unit(u));
                    if i + 1 == panels.len() {
                        plot = plot.x_axis_label("time [s]");
                    }
                    plot.show(ui, |p| {
                        // One floor for the run and its envelopes, computed only for a log scale.
                        let floor = log.then(|| log_floor(series.iter()));
                        lines(p, names, series, floor, u);
                        envelopes(p, c0, scale, floor);
                        mark(p);
                    });
                }
            }
            Tab::Fusion => {
                let nees = self
                    .mc
                    .as_ref()
                    .and_then(|m| m.fusion.as_ref().map(|c| (m, c)));
                // Parsed only while drawing: the field's text is what a drag edits.
                let outages = self.draw_outages.then(|| self.draft_outages()).flatten();
                let draw = outages.as_deref().map(|o| (o, &mut self.outage_drag));
                let edit = fusion_plots(ui, r, nees.is_some(), &view, draw);
                if let Some((m, c)) = nees {
                    nees_plot(ui, m, c);
                }
                if let Some(e) = edit {
                    self.edit_outages(e);
                }
            }
            Tab::Align => align_plots(ui, r.alignment.as_ref()),
            Tab::Table => self.table(ui),
        }
        self.view = view.get();
    }
}

/// The Alignment tab: the 3σ of pitch and roll (level) and of yaw (heading) over the window as the
/// alignment converged, the error where navigation starts as a point on each, and the static limits.
fn align_plots(ui: &mut egui::Ui, a: Option<&crate::jobs::AlignSeries>) {
    let Some(a) = a else {
        ui.label(
            "No alignment in this scenario: tick \"Align before navigating\" in the editor's \
             Initial alignment section (the vehicle at rest or swaying for the window).",
        );
        return;
    };
    let last = |k: usize| a.sigma3[k].last().map_or(f64::NAN, |p| p[1]);
    let mut text = format!(
        "{} alignment; error where navigation starts ({:.1} s): pitch {:.5}°, roll {:.5}°, yaw {:.4}° \
         (3σ {:.5}°, {:.5}°, {:.4}°)",
        a.method,
        a.t,
        a.error[0],
        a.error[1],
        a.error[2],
        last(0),
        last(1),
        last(2)
    );
    if let Some([level, heading]) = a.limits {
        text.push_str(&format!(
            "; static limits (1σ): level {level:.5}°, heading {heading:.4}°"
        ));
    }
    if !a.heading_observable {
        text.push_str("; the gyros cannot sense the Earth's rotation: no heading");
    }
    ui.label(text);
    let half = (ui.available_height() / 2.0 - 8.0).max(100.0);
    for (id, unit, axes) in [
        ("align_level", "level 3σ and error [°]", &[0usize, 1][..]),
        ("align_heading", "heading 3σ and error [°]", &[2usize][..]),
    ] {
        let names: Vec<String> = axes
            .iter()
            .map(|k| {
                format!(
                    "{} 3σ (line), error at the start (dot)",
                    ["pitch", "roll", "yaw"][*k]
                )
            })
            .collect();
        let mut items: Vec<(&str, Color32, bool)> = names
            .iter()
            .zip(axes)
            .map(|(n, k)| (n.as_str(), AXES[*k], false))
            .collect();
        if a.limits.is_some() {
            items.push(("static limit (3σ)", Color32::from_gray(160), true));
        }
        key(ui, &items);
        // The same y-axis width as the time plots, so the two share their time axis's pixels.
        let mut plot = plot(id)
            .height(half - KEY_PX)
            .y_axis_min_width(Y_AXIS_PX)
            .y_axis_label(unit);
        if id == "align_heading" {
            plot = plot.x_axis_label("time [s]");
        }
        plot.show(ui, |p| {
            for &k in axes {
                let name = ["pitch", "roll", "yaw"][k];
                p.line(
                    Line::new(format!("{name} 3σ"), PlotPoints::from(a.sigma3[k].clone()))
                        .color(AXES[k]),
                );
                p.points(
                    Points::new(
                        format!("{name} error at the start"),
                        PlotPoints::from(vec![[a.t, a.error[k].abs()]]),
                    )
                    .radius(5.0)
                    .color(AXES[k]),
                );
            }
            if let Some(l) = a.limits {
                let v = if axes.len() == 2 { l[0] } else { l[1] };
                p.hline(
                    egui_plot::HLine::new("static limit (3σ)", 3.0 * v)
                        .color(Color32::from_gray(160))
                        .style(LineStyle::dashed_loose()),
                );
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The IMU error is measured − ideal at each sample, scaled.
    #[test]
    fn imu_error_is_measured_minus_ideal() {
        let m: [Series; 3] = std::array::from_fn(|k| vec![[0.0, 1.0 + k as f64], [0.1, 2.0]]);
        let i: [Series; 3] = std::array::from_fn(|_| vec![[0.0, 0.5], [0.1, 2.5]]);
        let e = imu_error(&m, &i, 3600.0);
        assert_eq!(e[0], vec![[0.0, 1800.0], [0.1, -1800.0]]);
        assert_eq!(e[2][0], [0.0, 2.5 * 3600.0]);
    }
}
