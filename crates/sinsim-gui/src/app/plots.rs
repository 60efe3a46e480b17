//! The plot tabs: trajectory, attitude and velocity, IMU, errors (with Monte Carlo envelopes), the
//! GNSS/INS filter's errors with 3σ, Table 2.

use super::{SinsimApp, Tab};
use crate::jobs::Series;
use egui::Color32;
use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints, Points, VLine};
use sinsim::{Named, SegmentKind};

const TABS: [(Tab, &str); 6] = [
    (Tab::Trajectory, "Trajectory"),
    (Tab::Motion, "Attitude & velocity"),
    (Tab::Imu, "IMU"),
    (Tab::Errors, "Errors"),
    (Tab::Fusion, "GNSS/INS"),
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

const AXES: [Color32; 3] = [
    Color32::from_rgb(220, 60, 60),
    Color32::from_rgb(40, 160, 70),
    Color32::from_rgb(50, 100, 220),
];

impl SinsimApp {
    pub(super) fn plots(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            for (tab, name) in TABS {
                ui.selectable_value(&mut self.tab, tab, name);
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
                    }
                    None => {
                        if ui.button("Monte Carlo").clicked() {
                            self.start_monte_carlo();
                        }
                    }
                }
                if let Some(m) = &self.mc {
                    ui.label(format!("σ envelopes of {} runs (dashed)", m.runs));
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
        let Some(r) = &self.result else {
            ui.label(if self.job.is_some() {
                "simulating…"
            } else {
                "no result yet"
            });
            return;
        };
        let live = self.live.is_some();
        let half = (ui.available_height() / 2.0 - 8.0).max(120.0);
        let lines =
            |plot_ui: &mut egui_plot::PlotUi, names: [&str; 3], s: &[Series; 3], log: bool| {
                for ((name, series), colour) in names.iter().zip(s).zip(AXES) {
                    let pts: PlotPoints = series
                        .iter()
                        .map(|p| {
                            [
                                p[0],
                                if log {
                                    p[1].abs().max(1e-12).log10()
                                } else {
                                    p[1]
                                },
                            ]
                        })
                        .collect();
                    plot_ui.line(Line::new(*name, pts).color(colour));
                }
            };
        match self.tab {
            Tab::Trajectory => {
                Plot::new("map")
                    .data_aspect(1.0)
                    .height(half)
                    .legend(Legend::default())
                    .x_axis_label("east [m]")
                    .y_axis_label("north [m]")
                    .show(ui, |p| {
                        let mut shown = std::collections::BTreeSet::new();
                        for (kind, s) in &r.track {
                            let name = if shown.insert(*kind) { kind.name() } else { "" };
                            p.line(
                                Line::new(name, PlotPoints::from(s.clone()))
                                    .color(kind_colour(*kind))
                                    .width(2.0),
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
                Plot::new("height")
                    .height(half)
                    .x_axis_label("time [s]")
                    .y_axis_label("height [m]")
                    .show(ui, |p| {
                        p.line(Line::new("height", PlotPoints::from(r.height.clone())));
                        for t in &r.boundary_times {
                            p.vline(VLine::new("", *t).color(Color32::from_gray(70)));
                        }
                    });
            }
            Tab::Motion => {
                Plot::new("attitude")
                    .height(half)
                    .legend(Legend::default())
                    .y_axis_label("attitude [°]")
                    .show(ui, |p| {
                        lines(p, ["pitch", "roll", "yaw"], &r.attitude, false)
                    });
                Plot::new("velocity")
                    .height(half)
                    .legend(Legend::default())
                    .x_axis_label("time [s]")
                    .y_axis_label("velocity [m/s]")
                    .show(ui, |p| {
                        lines(p, ["east", "north", "up"], &r.velocity, false)
                    });
            }
            Tab::Imu => {
                Plot::new("gyro")
                    .height(half)
                    .legend(Legend::default())
                    .y_axis_label("angular rate [°/s]")
                    .show(ui, |p| {
                        lines(
                            p,
                            ["x (errors)", "y (errors)", "z (errors)"],
                            &r.gyro_measured,
                            false,
                        );
                        lines(p, ["x ideal", "y ideal", "z ideal"], &r.gyro_ideal, false);
                    });
                Plot::new("accel")
                    .height(half)
                    .legend(Legend::default())
                    .x_axis_label("time [s]")
                    .y_axis_label("specific force [m/s²]")
                    .show(ui, |p| {
                        lines(
                            p,
                            ["x (errors)", "y (errors)", "z (errors)"],
                            &r.accel_measured,
                            false,
                        );
                        lines(p, ["x ideal", "y ideal", "z ideal"], &r.accel_ideal, false);
                    });
            }
            Tab::Errors => {
                let log = self.log_errors;
                let mc = self.mc.as_ref();
                // Mean ± σ of the Monte Carlo for components c0..c0+3, scaled, dashed in the axis colours.
                let envelopes = |p: &mut egui_plot::PlotUi, c0: usize, scale: f64| {
                    let Some(m) = mc else { return };
                    for (k, colour) in AXES.iter().enumerate() {
                        for sign in [1.0, -1.0] {
                            let pts: PlotPoints = m
                                .times
                                .iter()
                                .zip(m.mean.iter().zip(&m.std))
                                .map(|(t, (mean, sd))| {
                                    let y = (mean[c0 + k] + sign * sd[c0 + k]) * scale;
                                    [*t, if log { y.abs().max(1e-12).log10() } else { y }]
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
                let panels = [
                    (
                        "err_att",
                        "°",
                        ["pitch", "roll", "yaw"],
                        &r.err_attitude,
                        0,
                        180.0 / std::f64::consts::PI,
                    ),
                    ("err_vel", "m/s", enu, &r.err_velocity, 3, 1.0),
                    ("err_pos", "m", enu, &r.err_position, 6, 1.0),
                ];
                for (i, (id, u, names, series, c0, scale)) in panels.into_iter().enumerate() {
                    let mut plot = Plot::new(id)
                        .height(third)
                        .legend(Legend::default())
                        .y_axis_label(unit(u));
                    if i + 1 == panels.len() {
                        plot = plot.x_axis_label("time [s]");
                    }
                    plot.show(ui, |p| {
                        lines(p, names, series, log);
                        envelopes(p, c0, scale);
                    });
                }
            }
            Tab::Fusion => fusion_plots(ui, r.fused.as_ref()),
            Tab::Table => self.table(ui),
        }
    }
}

/// The GNSS/INS tab: the filter's horizontal, vertical and yaw errors with their ±3σ (dashed), outages
/// shaded, and the pure inertial solution's final error in words (on the plot it would dwarf the filter's).
fn fusion_plots(ui: &mut egui::Ui, f: Option<&crate::jobs::FusedSeries>) {
    let Some(f) = f else {
        ui.label(
            "No GNSS/INS filter in this scenario: tick \"GNSS receiver\" and \"GNSS/INS filter\" in \
             the editor's GNSS / fusion section.",
        );
        return;
    };
    let last = |s: &Series| s.last().map_or(0.0, |p| p[1]);
    ui.label(format!(
        "{} GNSS fixes; filter errors with ±3σ (dashed); grey: GNSS outages. Horizontal error at the \
         end: {:.3} m fused, {:.3} m pure inertial",
        f.fixes,
        last(&f.horizontal),
        last(&f.inertial_horizontal)
    ));
    let third = (ui.available_height() / 3.0 - 8.0).max(100.0);
    let grey = Color32::from_gray(200).gamma_multiply(0.35);
    let panels: [(&str, &str, &Series, &Series, bool); 3] = [
        (
            "fused_h",
            "horizontal [m]",
            &f.horizontal,
            &f.horizontal_3s,
            false,
        ),
        ("fused_v", "vertical [m]", &f.vertical, &f.vertical_3s, true),
        ("fused_yaw", "yaw [°]", &f.yaw, &f.yaw_3s, true),
    ];
    for (i, (id, unit, err, sigma, two_sided)) in panels.into_iter().enumerate() {
        let top = sigma.iter().map(|p| p[1].abs()).fold(1e-9, f64::max) * 1.1;
        let mut plot = Plot::new(id)
            .height(third)
            .legend(Legend::default())
            .y_axis_label(unit.to_string());
        if i == 2 {
            plot = plot.x_axis_label("time [s]");
        }
        plot.show(ui, |p| {
            for [a, b] in &f.outages {
                let bottom = if two_sided { -top } else { 0.0 };
                p.polygon(
                    egui_plot::Polygon::new(
                        "",
                        PlotPoints::from(vec![[*a, bottom], [*b, bottom], [*b, top], [*a, top]]),
                    )
                    .fill_color(grey)
                    .stroke(egui::Stroke::NONE),
                );
            }
            p.line(Line::new("filter", PlotPoints::from(err.clone())).color(AXES[0]));
            p.line(
                Line::new("3σ", PlotPoints::from(sigma.clone()))
                    .color(AXES[1])
                    .style(LineStyle::dashed_loose()),
            );
            if two_sided {
                let neg: Vec<[f64; 2]> = sigma.iter().map(|q| [q[0], -q[1]]).collect();
                p.line(
                    Line::new("", PlotPoints::from(neg))
                        .color(AXES[1])
                        .style(LineStyle::dashed_loose()),
                );
            }
        });
    }
}
