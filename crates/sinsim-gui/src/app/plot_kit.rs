//! What every plot of the window shares: the 1-2-5 grid and its tick labels, the plot ids, the time
//! axis (linked, zoomed in time only, kept inside the run), the keys drawn above the plots, and the
//! colours.

use crate::jobs::Series;
use egui::Color32;
use egui_plot::Plot;

/// The finest grid line the plots draw [px]; with it, a spacer's base step is this many pixels' worth.
pub(super) const GRID_MIN_PX: f32 = 8.0;

/// The step of 1, 2 or 5 times a power of ten next at or above `x`, and the one below it that
/// divides it (5 under 10, 1 under 2, 1 under 5).
fn step_125(x: f64) -> (f64, f64) {
    let e = x.log10().floor();
    let p = 10f64.powf(e);
    let m = x / p;
    let eps = 1e-9;
    if m <= 1.0 + eps {
        (p, p / 2.0)
    } else if m <= 2.0 + eps {
        (2.0 * p, p)
    } else if m <= 5.0 + eps {
        (5.0 * p, p)
    } else {
        (10.0 * p, 5.0 * p)
    }
}

/// The grid and tick marks of a plot axis whose tick labels need `label_px` between them: the label
/// step is the 1-2-5 step (1, 2 or 5 times a power of ten) next above `label_px` pixels, with finer
/// grid lines at a step that divides it and coarser ones at ten and a hundred times it. egui_plot's
/// default steps are powers of ten with a tenfold jump between levels, so a short plot (a NEES plot
/// over 0–8, a yaw error of ±0.07°) could fall between two levels and show no tick label at all; here
/// every axis has labels at regular values, at most 2.5 times `label_px` apart.
pub fn grid_125(label_px: f32) -> impl Fn(egui_plot::GridInput) -> Vec<egui_plot::GridMark> {
    move |input| {
        let (lo, hi) = input.bounds;
        let per_px = input.base_step_size.abs() / f64::from(GRID_MIN_PX);
        if !(per_px.is_finite() && per_px > 0.0 && lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Vec::new();
        }
        let (label, fine) = step_125(per_px * f64::from(label_px));
        // Every level is a whole multiple of the finest (the label step is 2 or 5 times it, the
        // coarser ones 10 and 100 times the label step), so one pass over the finest marks gives each
        // value once, with the largest step it is on: its line and label the strongest.
        let ratio = (label / fine).round() as i64;
        let (first, last) = ((lo / fine).ceil() as i64, (hi / fine).floor() as i64);
        (first..=last)
            .map(|k| {
                let step_size = if k % (100 * ratio) == 0 {
                    100.0 * label
                } else if k % (10 * ratio) == 0 {
                    10.0 * label
                } else if k % ratio == 0 {
                    label
                } else {
                    fine
                };
                egui_plot::GridMark {
                    value: k as f64 * fine,
                    step_size,
                }
            })
            .collect()
    }
}

/// Pixels between tick labels on the x and y axes: egui_plot fades labels in from 60 to 80 px (x) and
/// 20 to 30 px (y) apart, so these are fully drawn.
const LABEL_PX: [f32; 2] = [80.0, 30.0];

/// A tick label: as many decimals as its step needs (0.5 → one, 0.05 → two, 20 → none). egui_plot's
/// default rounds −log10(step), which gives 0.5 no decimal, so that 3.5 would read "4".
pub fn tick_label(mark: egui_plot::GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let decimals = (-(mark.step_size.log10() + 1e-9).floor()).max(0.0) as usize;
    let text = format!("{:.*}", decimals, mark.value);
    // No "-0" at zero.
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

/// The egui id of the plot named `name` ("gyro", "fused_h", …), for reading its memory (bounds, plot
/// area) in tests and scripts.
pub fn plot_id(name: &str) -> egui::Id {
    egui::Id::unique(("sinsim-plot", name))
}

/// A plot with the 1-2-5 grid ([`grid_125`]) and its tick labels ([`tick_label`]) on both axes.
pub(super) fn plot(id: &str) -> Plot<'_> {
    Plot::new(id)
        .id(plot_id(id))
        .grid_spacing(GRID_MIN_PX..=300.0)
        .x_grid_spacer(grid_125(LABEL_PX[0]))
        .y_grid_spacer(grid_125(LABEL_PX[1]))
        .x_axis_formatter(tick_label)
        .y_axis_formatter(tick_label)
}

/// Width [points] of every time plot's y axis, so that stacked plots' time axes line up (their tick
/// labels differ in length: "0.001" beside "2000").
pub const Y_AXIS_PX: f32 = 64.0;

/// A plot over time: its time axis and cursor linked with every other plot over time, so that zooming
/// or panning one moves them all and the cursor shows the same instant in each. The wheel with Ctrl
/// (or a pinch) zooms time only, the y axis keeping its fit; the plain wheel pans in time, within the
/// run ([`clamp_time`]); a double click resets the view. All y axes have one width, so the plot areas
/// of stacked plots start at the same pixel.
pub(super) fn timed(id: &str) -> Plot<'_> {
    let group = egui::Id::unique("sinsim-time-axis");
    plot(id)
        .link_axis(group, [true, false])
        .link_cursor(group, [true, false])
        .allow_zoom([true, false])
        .allow_scroll([true, false])
        .allow_double_click_reset(true)
        .y_axis_min_width(Y_AXIS_PX)
}

/// The margin egui_plot's automatic bounds leave on each side, as a fraction of the data's span.
const AUTO_MARGIN: f64 = 0.05;

/// Keeps a time plot's view inside the run, `0` to `duration` [s] with the automatic margin: a pan
/// past either end stops there, and a view wider than the run is the whole run. Returns the view.
pub fn clamp_time(p: &mut egui_plot::PlotUi, duration: f64) -> (f64, f64) {
    let x = p.plot_bounds().range_x();
    let (a, b) = (*x.start(), *x.end());
    // A double click shows the whole run again (egui_plot's own reset is undone by the linked axes).
    if p.response().double_clicked() {
        p.set_auto_bounds([true, true]);
        return (a, b);
    }
    // A view the user has not moved follows the data (a live flight grows; a view clamped while it
    // was short would stay at its first second).
    if p.auto_bounds().x {
        return (a, b);
    }
    let Some((lo, hi)) = time_limits(duration) else {
        return (a, b);
    };
    let (c, d) = clamped_view((a, b), (lo, hi));
    if (c, d) != (a, b) {
        p.set_plot_bounds_x(c..=d);
    }
    (c, d)
}

/// The widest view of a run of `duration` [s] (`None` for an empty run).
fn time_limits(duration: f64) -> Option<(f64, f64)> {
    (duration.is_finite() && duration > 0.0)
        .then(|| (-AUTO_MARGIN * duration, (1.0 + AUTO_MARGIN) * duration))
}

/// `view` moved (not resized) to lie inside `limits`, or `limits` when it is wider.
pub fn clamped_view(view: (f64, f64), limits: (f64, f64)) -> (f64, f64) {
    let (a, b) = view;
    let (lo, hi) = limits;
    if b - a >= hi - lo {
        (lo, hi)
    } else if a < lo {
        (lo, lo + (b - a))
    } else if b > hi {
        (hi - (b - a), hi)
    } else {
        (a, b)
    }
}

/// The smallest magnitude a log-scale plot shows for these series: a millionth of their largest (so
/// that a value crossing zero, or an envelope of a mean near zero, does not stretch the axis down to
/// 1e-12), and never below the smallest positive f64.
pub fn log_floor<'a>(series: impl IntoIterator<Item = &'a Series>) -> f64 {
    let top = series
        .into_iter()
        .flat_map(|s| s.iter().map(|p| p[1].abs()))
        .filter(|y| y.is_finite())
        .fold(0.0, f64::max);
    (top * 1e-6).max(f64::MIN_POSITIVE)
}

/// A plot's key, drawn above the plot in one wrapped row: a legend inside the plot area hides the data
/// it names (the ends of the error curves, an outage, the last 3σ). `dashed` marks a dashed line.
pub(super) fn key(ui: &mut egui::Ui, items: &[(&str, Color32, bool)]) {
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 4.0;
        for (name, colour, dashed) in items {
            // A short stroke in the series' colour and style.
            let (rect, _) = ui.allocate_exact_size(egui::vec2(22.0, 12.0), egui::Sense::hover());
            let (y, stroke) = (rect.center().y, egui::Stroke::new(2.5, *colour));
            if *dashed {
                for k in 0..3 {
                    let x = rect.left() + 8.0 * k as f32;
                    ui.painter()
                        .line_segment([egui::pos2(x, y), egui::pos2(x + 5.0, y)], stroke);
                }
            } else {
                ui.painter().line_segment(
                    [egui::pos2(rect.left(), y), egui::pos2(rect.right(), y)],
                    stroke,
                );
            }
            ui.label(*name);
            ui.add_space(8.0);
        }
    });
}

/// The key of three series in the axis colours.
pub(super) fn key3(ui: &mut egui::Ui, names: [&str; 3]) {
    let items: Vec<(&str, Color32, bool)> = names
        .iter()
        .zip(AXES)
        .map(|(n, c)| (*n, c, false))
        .collect();
    key(ui, &items);
}

/// Height [points] of a key row above a plot.
pub(super) const KEY_PX: f32 = 22.0;

/// Colour of the segment boundaries on the height plot (dashed: grid lines are solid grey).
pub(super) const BOUNDARY: Color32 = Color32::from_rgb(150, 120, 200);

/// The least span [m] of the height axis: a flat height is drawn on ±0.5 m, not on ±45 km.
pub(super) const MIN_HEIGHT_SPAN_M: f64 = 1.0;

/// The range of `s`'s values widened about its middle to at least `span` (a constant series would
/// otherwise get an axis of its own rounding).
pub fn min_span(s: &Series, span: f64) -> (f64, f64) {
    let (lo, hi) = s
        .iter()
        .map(|p| p[1])
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return (-0.5 * span, 0.5 * span);
    }
    let mid = 0.5 * (lo + hi);
    (lo.min(mid - 0.5 * span), hi.max(mid + 0.5 * span))
}

/// Highlight colour of the selected segment on every plot.
pub(super) const SELECTED: Color32 = Color32::from_rgb(255, 200, 40);

pub(super) const AXES: [Color32; 3] = [
    Color32::from_rgb(220, 60, 60),
    Color32::from_rgb(40, 160, 70),
    Color32::from_rgb(50, 100, 220),
];

/// The share of the mean NEES values inside the band `(lo, hi)`.
pub fn inside(values: impl Iterator<Item = f64>, (lo, hi): (f64, f64)) -> f64 {
    let (mut n, mut k) = (0usize, 0usize);
    for v in values {
        n += 1;
        k += usize::from(v >= lo && v <= hi);
    }
    if n == 0 {
        0.0
    } else {
        k as f64 / n as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A log-scale floor a millionth below the largest value: an error of metres crossing zero goes
    /// down to 1e-6 m on the axis, not to 1e-12.
    #[test]
    fn the_log_floor_follows_the_data() {
        let s: Series = vec![[0.0, 0.0], [1.0, -250.0], [2.0, 3.0], [3.0, f64::NAN]];
        assert_eq!(log_floor([&s]), 250.0 * 1e-6);
        let zeros: Series = vec![[0.0, 0.0]];
        assert_eq!(log_floor([&zeros]), f64::MIN_POSITIVE);
    }

    /// The 1-2-5 grid on a NEES plot over 0.3–8.2 on 140 px: 30 px is 1.69 in value, so labels every
    /// 2 (35 px apart), finer lines every 1, coarser at 20 and 200 (none in view); with egui_plot's
    /// powers of ten the labels would be every 10 (177 px, none in view but 0, outside). Every value
    /// is one mark, of its largest step.
    #[test]
    fn the_grid_labels_a_short_plot_at_regular_values() {
        let (lo, hi, px) = (0.3, 8.2, 140.0);
        let per_px = (hi - lo) / px;
        let marks = grid_125(30.0)(egui_plot::GridInput {
            bounds: (lo, hi),
            base_step_size: per_px * f64::from(GRID_MIN_PX),
        });
        let pairs: Vec<(f64, f64)> = marks.iter().map(|m| (m.value, m.step_size)).collect();
        assert_eq!(
            pairs,
            vec![
                (1.0, 1.0),
                (2.0, 2.0),
                (3.0, 1.0),
                (4.0, 2.0),
                (5.0, 1.0),
                (6.0, 2.0),
                (7.0, 1.0),
                (8.0, 2.0)
            ]
        );
        assert_eq!(step_125(0.07), (0.1, 0.05));
        assert_eq!(step_125(1.5), (2.0, 1.0));
        assert_eq!(step_125(3.0), (5.0, 1.0));
        assert_eq!(step_125(2.0), (2.0, 1.0));
        // A yaw error of ±0.07° on 150 px: 30 px is 0.028°, so labels every 0.05° (54 px apart) at
        // -0.05, 0, 0.05, finer lines every 0.01.
        let marks = grid_125(30.0)(egui_plot::GridInput {
            bounds: (-0.07, 0.07),
            base_step_size: 0.14 / 150.0 * f64::from(GRID_MIN_PX),
        });
        let labelled: Vec<f64> = marks
            .iter()
            .filter(|m| m.step_size >= 0.05 - 1e-12)
            .map(|m| m.value)
            .collect();
        assert_eq!(labelled.len(), 3);
        assert!((labelled[0] + 0.05).abs() < 1e-12 && labelled[1] == 0.0);
        assert_eq!(marks.len(), 15); // -0.07, -0.06, … 0.07
                                     // Labels with the decimals of their step.
        let label = |value: f64, step_size: f64| {
            tick_label(egui_plot::GridMark { value, step_size }, &(0.0..=1.0))
        };
        assert_eq!(label(3.5, 0.5), "3.5");
        assert_eq!(label(-0.05, 0.05), "-0.05");
        assert_eq!(label(0.1 + 0.2, 0.1), "0.3");
        assert_eq!(label(40.0, 20.0), "40");
        assert_eq!(label(-1e-17, 0.01), "0.00");
        assert_eq!(label(1.0, 1.0), "1");
        // Degenerate bounds draw no grid rather than looping.
        assert!(grid_125(30.0)(egui_plot::GridInput {
            bounds: (0.0, 1.0),
            base_step_size: 0.0
        })
        .is_empty());
    }
}
