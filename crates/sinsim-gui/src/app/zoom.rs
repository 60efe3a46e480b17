//! The full-rate data when zoomed in: the plots keep about [`POINTS`] points a series for the whole
//! run, which hides the sensor noise and the fast motion of a short stretch. When the time axes have
//! stayed on a stretch for a moment, the stretch is run again in the background with every sample kept
//! (or enough for [`POINTS`] in view) and spliced into the plotted series: decimated for the view, not
//! for the data.

use super::SinsimApp;
use crate::jobs::{SimJob, SimResult, POINTS};
use std::sync::Arc;

/// Seconds the view must stay put before the stretch in it is run again.
pub const ZOOM_SETTLE_S: f64 = 0.3;

/// A run's series with a stretch at full rate spliced in.
pub struct Detail {
    /// The run it refines (the plots use it only while that run is the one shown).
    pub base: Arc<SimResult>,
    /// The stretch [s].
    pub window: (f64, f64),
    /// The step kept within it [samples].
    pub every: u64,
    /// The run's series with the stretch's spliced in.
    pub merged: Arc<SimResult>,
}

/// The stretch to run again for a view of `view` [s] on `r`, and the step to keep in it, if the plotted
/// points in view are sparser than the data: the view widened by a fifth on each side (a small pan
/// stays detailed), clipped to the run.
pub fn wanted(r: &SimResult, view: (f64, f64)) -> Option<((f64, f64), u64)> {
    if r.samples < 2 || r.duration_s <= 0.0 {
        return None;
    }
    let rate = r.samples as f64 / r.duration_s;
    let every_run = (r.samples / POINTS).max(1);
    let (a, b) = (view.0.max(0.0), view.1.min(r.duration_s));
    if every_run == 1 || b <= a {
        return None;
    }
    let pad = 0.2 * (b - a);
    let window = ((a - pad).max(0.0), (b + pad).min(r.duration_s));
    let every = (((window.1 - window.0) * rate) as u64 / POINTS).max(1);
    // Worth a run only if it shows at least twice the detail.
    (every * 2 <= every_run).then_some((window, every))
}

impl SinsimApp {
    /// The result the plots show: the run's, with the zoomed-in stretch at full rate when there is one.
    pub fn shown(&self) -> Option<Arc<SimResult>> {
        // Before the first result: what the running simulation has streamed so far.
        let Some(r) = self.result.as_ref() else {
            let p = self.partial.lock().unwrap_or_else(|e| e.into_inner());
            return p.clone().filter(|_| self.job.is_some());
        };
        match &self.detail {
            Some(d) if Arc::ptr_eq(&d.base, r) => Some(d.merged.clone()),
            _ => Some(r.clone()),
        }
    }

    /// Called each frame with the time axes' visible range: once it has settled, runs the stretch in
    /// view again at full rate (or takes in the run that finished).
    pub(super) fn zoom(&mut self, now: f64, ctx: &egui::Context) {
        if let Some(j) = self.detail_job.take() {
            if j.is_finished() {
                if let (Ok(d), Some((base, window, every))) = (j.join(), self.detail_for.take()) {
                    let merged = Arc::new(base.with_detail(d, window));
                    self.detail = Some(Detail {
                        base,
                        window,
                        every,
                        merged,
                    });
                }
            } else {
                self.detail_job = Some(j);
                ctx.request_repaint_after(std::time::Duration::from_millis(50));
                return;
            }
        }
        // Only for a finished run of the scenario in the editor, and not while flying live.
        let idle = self.job.is_none() && self.edited_at.is_none() && self.error.is_none();
        let (Some(r), Some(view), Some(scenario), true, true) = (
            self.result.clone(),
            self.view,
            self.scenario.clone(),
            idle,
            self.live.is_none(),
        ) else {
            return;
        };
        if self.view_seen.map(|(v, _)| v) != Some(view) {
            self.view_seen = Some((view, now));
            ctx.request_repaint_after(std::time::Duration::from_secs_f64(ZOOM_SETTLE_S));
            return;
        }
        let since = self.view_seen.map_or(now, |(_, t)| t);
        if now - since < ZOOM_SETTLE_S {
            ctx.request_repaint_after(std::time::Duration::from_secs_f64(ZOOM_SETTLE_S));
            return;
        }
        let Some((window, every)) = wanted(&r, view) else {
            return;
        };
        // Already there: a detail of this run covering the view at this step or finer.
        if let Some(d) = &self.detail {
            let (a, b) = (view.0.max(0.0), view.1.min(r.duration_s));
            if Arc::ptr_eq(&d.base, &r) && d.window.0 <= a && d.window.1 >= b && d.every <= every {
                return;
            }
        }
        let c = ctx.clone();
        self.detail_for = Some((r, window, every));
        self.detail_job = Some(SimJob::start_window(scenario, window, move || {
            c.request_repaint();
        }));
    }

    /// Blocks until the zoomed-in run (if any) finishes and takes it in (tests and scripted use).
    pub fn wait_for_zoom(&mut self, ctx: &egui::Context) {
        if let Some(j) = &self.detail_job {
            while !j.is_finished() {
                #[cfg(not(target_arch = "wasm32"))]
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
        }
        self.zoom(f64::INFINITY, ctx);
    }
}
