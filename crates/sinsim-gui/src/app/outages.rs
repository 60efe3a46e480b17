//! GNSS outages drawn on the time axis of the GNSS/INS plots: with *Draw outages* on, a drag across a
//! plot adds an outage, a drag from near an outage's edge moves that edge, and a click inside one
//! removes it. Each edit rewrites the editor's *Outages* field (so it is a step of the undo history
//! and re-simulates like a typed one).

use super::SinsimApp;
use crate::aiding_draft::{edit_outages, format_outages, parse_outages, OutageEdit};
use egui::Color32;
use egui_plot::{PlotPoints, PlotUi, Polygon};

/// Pixels from an outage's edge within which a drag moves the edge.
const EDGE_PX: f64 = 6.0;

/// A drag on the time axis in progress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OutageDrag {
    /// A new outage from `from` to where the pointer is now (`to`) [s].
    New { from: f64, to: f64 },
    /// Edge `edge` (0 start, 1 end) of outage `index`, now at `to` [s].
    Edge { index: usize, edge: usize, to: f64 },
}

/// The time step drawn outages snap to: a power of ten near five pixels' worth, so that a drag at the
/// full run gives whole seconds and one zoomed in gives hundredths.
fn snap_step(seconds_per_px: f64) -> f64 {
    10f64.powf((5.0 * seconds_per_px).log10().floor())
}

/// The pointer's time on the plot, snapped.
fn pointer_time(p: &PlotUi) -> Option<(f64, f64)> {
    let per_px = p.transform().dvalue_dpos()[0].abs();
    let step = snap_step(per_px);
    p.pointer_coordinate()
        .map(|c| ((c.x / step).round() * step, per_px))
}

/// Takes the pointer's input on one of the GNSS/INS plots over `outages` (the editor's): the edit a
/// finished drag or a click makes, if any. While a drag is on, its outage is drawn as it would be.
pub fn outage_input(
    p: &mut PlotUi,
    outages: &[[f64; 2]],
    drag: &mut Option<OutageDrag>,
    (bottom, top): (f64, f64),
) -> Option<OutageEdit> {
    let response = p.response().clone();
    let now = pointer_time(p);
    if response.drag_started() {
        // Where the button went down: the drag is recognised only some pixels later.
        let origin = p.ctx().input(|i| i.pointer.press_origin()).map(|o| {
            let per_px = p.transform().dvalue_dpos()[0].abs();
            let step = snap_step(per_px);
            let x = p.transform().value_from_position(o).x;
            ((x / step).round() * step, per_px)
        });
        if let Some((t, per_px)) = origin.or(now) {
            let near = outages
                .iter()
                .enumerate()
                .flat_map(|(i, o)| [(i, 0, o[0]), (i, 1, o[1])])
                .filter(|(_, _, x)| (x - t).abs() <= EDGE_PX * per_px)
                .min_by(|a, b| (a.2 - t).abs().total_cmp(&(b.2 - t).abs()));
            *drag = Some(match near {
                Some((index, edge, _)) => OutageDrag::Edge { index, edge, to: t },
                None => OutageDrag::New { from: t, to: t },
            });
        }
    }
    if let (Some(d), Some((t, _))) = (drag.as_mut(), now) {
        match d {
            OutageDrag::New { to, .. } | OutageDrag::Edge { to, .. } => *to = t,
        }
    }
    let edit = drag.map(|d| match d {
        OutageDrag::New { from, to } => OutageEdit::Add(from, to),
        OutageDrag::Edge { index, edge, to } => OutageEdit::Move { index, edge, to },
    });
    // The outages as the drag would leave them, outlined over the plot.
    if let Some(e) = edit {
        for [a, b] in edit_outages(outages, e, 0.0) {
            p.polygon(
                Polygon::new(
                    "",
                    PlotPoints::from(vec![[a, bottom], [b, bottom], [b, top], [a, top]]),
                )
                .fill_color(Color32::from_rgb(60, 120, 220).gamma_multiply(0.25))
                .stroke(egui::Stroke::new(1.0, Color32::from_rgb(60, 120, 220))),
            );
        }
    }
    if response.drag_stopped() {
        *drag = None;
        return edit;
    }
    if response.clicked() {
        if let Some((t, _)) = now {
            if let Some(i) = outages.iter().position(|[a, b]| t > *a && t < *b) {
                return Some(OutageEdit::Remove(i));
            }
        }
    }
    None
}

impl SinsimApp {
    /// The editor's outages, if its field parses (drawing needs them).
    pub fn draft_outages(&self) -> Option<Vec<[f64; 2]>> {
        parse_outages(&self.draft.aiding.outages).ok()
    }

    /// Applies an outage edit made on the plots to the editor's *Outages* field: one step of the undo
    /// history, re-simulated as a typed edit is. Outages shorter than the snap step are dropped.
    pub fn edit_outages(&mut self, edit: OutageEdit) {
        let Some(current) = self.draft_outages() else {
            self.status = "the Outages field does not parse: mend it before drawing".into();
            return;
        };
        let next = edit_outages(&current, edit, 1e-3);
        if next == current {
            return;
        }
        self.draft.aiding.outages = format_outages(&next);
        self.status = format!(
            "outages: {}",
            if next.is_empty() {
                "none".to_string()
            } else {
                self.draft.aiding.outages.clone()
            }
        );
        self.structural = true;
        self.edited(self.clock);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Drawn outages snap to a power of ten near five pixels' worth: 0.6 s a pixel (a 10 min run on
    /// 900 px) gives whole seconds, 0.012 s a pixel hundredths.
    #[test]
    fn drawn_outages_snap_to_the_zoom() {
        assert_eq!(snap_step(0.6), 1.0);
        assert_eq!(snap_step(0.012), 0.01);
        assert_eq!(snap_step(3.0), 10.0);
    }
}
