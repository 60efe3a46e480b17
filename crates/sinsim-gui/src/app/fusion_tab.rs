//! The GNSS/INS tab: the filter's (and the smoother's) errors with ±3σ, outages shaded and drawn, its
//! numbers from the run's tallies, and the Monte Carlo's NEES.

use super::plot_kit::{clamp_time, inside, key, timed, AXES, KEY_PX};
use crate::jobs::{Series, SimResult};
use egui::Color32;
use egui_plot::{Line, LineStyle, PlotPoints};

/// The Monte Carlo's NEES (position, velocity, attitude, 3 degrees of freedom each) averaged over the
/// runs, with the 95 % band an honest covariance keeps it in (χ²(3N)/N quantiles).
pub(super) fn nees_plot(
    ui: &mut egui::Ui,
    m: &sinsim::analysis::montecarlo::McStats,
    c: &sinsim::analysis::montecarlo::Consistency,
) {
    let band = sinsim::analysis::montecarlo::Consistency::band(m.runs, 3, 0.95);
    let share = |k: usize| 100.0 * inside(c.nees.iter().map(|v| v[k]), band);
    ui.label(format!(
        "NEES of {} runs, 95 % band {:.2}–{:.2}: inside {:.0} % (position), {:.0} % (velocity), {:.0} % \
         (attitude)",
        m.runs,
        band.0,
        band.1,
        share(0),
        share(1),
        share(2)
    ));
    let mut items: Vec<(&str, Color32, bool)> = ["position", "velocity", "attitude"]
        .iter()
        .zip(AXES)
        .map(|(n, c)| (*n, c, false))
        .collect();
    items.push(("95 % band", Color32::from_gray(160), true));
    key(ui, &items);
    timed("nees")
        .height((ui.available_height() - 8.0).max(90.0))
        .x_axis_label("time [s]")
        .y_axis_label("mean NEES")
        .show(ui, |p| {
            for (k, (name, colour)) in ["position", "velocity", "attitude"]
                .iter()
                .zip(AXES)
                .enumerate()
            {
                let pts: PlotPoints = m
                    .times
                    .iter()
                    .zip(&c.nees)
                    .map(|(t, v)| [*t, v[k]])
                    .collect();
                p.line(Line::new(*name, pts).color(colour));
            }
            for (name, y) in [("95 % band", band.0), ("", band.1)] {
                p.hline(
                    egui_plot::HLine::new(name, y)
                        .color(Color32::from_gray(160))
                        .style(LineStyle::dashed_loose()),
                );
            }
        });
}

/// The GNSS/INS tab's numbers in words, from the run's tallies (the same as `summary.json`'s, whatever
/// the plots show): the horizontal error at the end, fused and pure inertial (`inertial_end`), and the
/// horizontal RMS with GNSS and inside outages, filtered and smoothed.
pub fn fusion_numbers(f: &crate::jobs::FusedSeries, inertial_end: Option<f64>) -> String {
    let m = |x: Option<f64>| x.map_or("–".to_string(), |v| format!("{v:.3} m"));
    let n = &f.numbers;
    let mut text = format!(
        "{} GNSS fixes; errors with ±3σ (dashed); grey: GNSS outages. Horizontal error at the end: {} \
         fused, {} pure inertial",
        f.fixes,
        m(n.end_horizontal_m),
        m(inertial_end)
    );
    let rms = |t: &Option<sinsim::sim::FusionTally>, outages: bool| {
        t.as_ref().and_then(|t| {
            if outages {
                t.in_outages.rms()
            } else {
                t.with_gnss.rms()
            }
            .map(|r| r.horizontal_m)
        })
    };
    for (outages, what) in [(false, "with GNSS"), (true, "in outages")] {
        let filtered = rms(&n.filter, outages);
        if filtered.is_none() {
            continue;
        }
        text.push_str(&format!("; horizontal RMS {what} {} filtered", m(filtered)));
        if n.smoother.is_some() {
            text.push_str(&format!(", {} smoothed", m(rms(&n.smoother, outages))));
        }
    }
    text
}

/// The GNSS/INS tab: the filter's horizontal, vertical and yaw errors with their ±3σ (dashed), the
/// smoother's beside them when the scenario has one, outages shaded, and the pure inertial solution's
/// final error in words (on the plot it would dwarf the filter's).
///
/// With `draw` (the editor's outages and the drag in progress), the plots take drags as outage edits
/// instead of pans (see [`super::outages`]); the edit made, if any, is returned.
pub(super) fn fusion_plots(
    ui: &mut egui::Ui,
    r: &SimResult,
    room_for_nees: bool,
    view: &std::cell::Cell<Option<(f64, f64)>>,
    mut draw: Option<(&[[f64; 2]], &mut Option<super::OutageDrag>)>,
) -> Option<crate::aiding_draft::OutageEdit> {
    let (inertial_end, duration) = (r.table.as_ref().map(|t| t.last.horizontal), r.duration_s);
    let Some(f) = r.fused.as_ref() else {
        ui.label(
            "No GNSS/INS filter in this scenario: tick \"GNSS receiver\" and \"GNSS/INS filter\" in \
             the editor's GNSS / fusion section.",
        );
        return None;
    };
    let mut edit = None;
    ui.label(fusion_numbers(f, inertial_end));
    let n = if room_for_nees { 4.0 } else { 3.0 };
    let third = (ui.available_height() / n - 8.0).max(90.0);
    let grey = Color32::from_gray(200).gamma_multiply(0.35);
    type Pick = fn(&crate::jobs::ErrorCurves) -> (&Series, &Series);
    let panels: [(&str, &str, Pick, bool); 3] = [
        (
            "fused_h",
            "horizontal [m]",
            |c| (&c.horizontal, &c.horizontal_3s),
            false,
        ),
        (
            "fused_v",
            "vertical [m]",
            |c| (&c.vertical, &c.vertical_3s),
            true,
        ),
        ("fused_yaw", "yaw [°]", |c| (&c.yaw, &c.yaw_3s), true),
    ];
    // (name, curves, colour of the error, colour of its 3σ)
    let mut solutions = vec![("filter", &f.filter, AXES[0], AXES[1])];
    if let Some(s) = &f.smoothed {
        solutions.push(("smoother", s, AXES[2], Color32::from_rgb(150, 70, 200)));
    }
    for (i, (id, unit, pick, two_sided)) in panels.into_iter().enumerate() {
        let top = pick(&f.filter)
            .1
            .iter()
            .map(|p| p[1].abs())
            .fold(1e-9, f64::max)
            * 1.1;
        let mut items: Vec<(String, Color32, bool)> = Vec::new();
        for (name, _, colour, sigma_colour) in &solutions {
            items.push((name.to_string(), *colour, false));
            items.push((format!("{name} ±3σ"), *sigma_colour, true));
        }
        items.push(("GNSS outage (grey)".into(), Color32::from_gray(200), false));
        let items: Vec<(&str, Color32, bool)> =
            items.iter().map(|(n, c, d)| (n.as_str(), *c, *d)).collect();
        // One key, above the first of the three plots (they draw the same solutions).
        if i == 0 {
            key(ui, &items);
        }
        let mut plot = timed(id)
            .height(if i == 0 { third - KEY_PX } else { third })
            .y_axis_label(unit.to_string());
        if i == 2 && !room_for_nees {
            plot = plot.x_axis_label("time [s]");
        }
        if draw.is_some() {
            plot = plot.allow_drag(false).allow_boxed_zoom(false);
        }
        let bottom = if two_sided { -top } else { 0.0 };
        plot.show(ui, |p| {
            view.set(Some(clamp_time(p, duration)));
            // Drawing: the editor's outages (what is edited); otherwise the run's.
            let shaded = draw.as_ref().map_or(&f.outages[..], |(o, _)| o);
            for [a, b] in shaded {
                p.polygon(
                    egui_plot::Polygon::new(
                        "",
                        PlotPoints::from(vec![[*a, bottom], [*b, bottom], [*b, top], [*a, top]]),
                    )
                    .fill_color(grey)
                    .stroke(egui::Stroke::NONE),
                );
            }
            let labels: Vec<(String, String)> = solutions
                .iter()
                .map(|(name, ..)| (name.to_string(), format!("{name} 3σ")))
                .collect();
            let mut shown: Vec<(&str, &Series)> = Vec::new();
            for ((_, curves, ..), (e, s3)) in solutions.iter().zip(&labels) {
                let (err, sigma) = pick(curves);
                shown.push((e, err));
                shown.push((s3, sigma));
            }
            super::readout::readout(p, r, &shown, unit_of(unit));
            for (name, curves, colour, sigma_colour) in &solutions {
                let (err, sigma) = pick(curves);
                p.line(Line::new(*name, PlotPoints::from(err.clone())).color(*colour));
                let label = format!("{name} 3σ");
                p.line(
                    Line::new(label.clone(), PlotPoints::from(sigma.clone()))
                        .color(*sigma_colour)
                        .style(LineStyle::dashed_loose()),
                );
                if two_sided {
                    let neg: Vec<[f64; 2]> = sigma.iter().map(|q| [q[0], -q[1]]).collect();
                    p.line(
                        Line::new(label, PlotPoints::from(neg))
                            .color(*sigma_colour)
                            .style(LineStyle::dashed_loose()),
                    );
                }
            }
            if let Some((outages, drag)) = draw.as_mut() {
                if let Some(e) = super::outages::outage_input(p, outages, drag, (bottom, top)) {
                    edit = Some(e);
                }
            }
        });
    }
    edit
}

/// The unit in a y-axis label "name [unit]".
fn unit_of(label: &str) -> &str {
    label
        .rsplit_once('[')
        .and_then(|(_, u)| u.strip_suffix(']'))
        .unwrap_or("")
}
