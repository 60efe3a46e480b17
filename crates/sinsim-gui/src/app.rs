//! The window: the scenario editor on the left, plots and the Table 2 view on the right. Every edit
//! re-validates the scenario with the library's rules and, after a short pause in typing, re-simulates
//! it in the background.

use crate::draft::{params, Draft, DraftError, SegmentDraft, INITIAL, SENSOR};
use crate::live::{Live, COMMANDS};
use crate::sim::{simulate, ExportJob, JobError, McJob, Series, SimJob, SimResult};
use egui::{Color32, RichText};
use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints, Points, VLine};
use sinsim::analysis::montecarlo::McStats;
use sinsim::imu::Preset;
use sinsim::motion::ParamValue;
use sinsim::scenario::Scenario;
use sinsim::sim::TABLE_ROWS;
use sinsim::{Named, SegmentKind};
use std::path::PathBuf;

/// Seconds without an edit before the scenario is re-simulated.
pub const DEBOUNCE_S: f64 = 0.3;

/// The plot tabs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tab {
    /// East–north map and height.
    Trajectory,
    /// Attitude and velocity over time.
    Motion,
    /// Gyro and accelerometer outputs, ideal and with errors.
    Imu,
    /// Navigation errors.
    Errors,
    /// Errors at the output times.
    Table,
}

const TABS: [(Tab, &str); 5] = [
    (Tab::Trajectory, "Trajectory"),
    (Tab::Motion, "Attitude & velocity"),
    (Tab::Imu, "IMU"),
    (Tab::Errors, "Errors"),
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
    }
}

/// What a button of the segment list does to its segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SegmentAction {
    Up,
    Down,
    Duplicate,
    Delete,
}

const AXES: [Color32; 3] = [
    Color32::from_rgb(220, 60, 60),
    Color32::from_rgb(40, 160, 70),
    Color32::from_rgb(50, 100, 220),
];

/// The application state.
pub struct SinsimApp {
    /// The scenario as typed.
    pub draft: Draft,
    /// The current validation error, if the draft is not a valid scenario.
    pub error: Option<DraftError>,
    /// The last valid scenario.
    pub scenario: Option<Scenario>,
    /// The latest finished run.
    pub result: Option<SimResult>,
    /// The selected segment (0-based).
    pub selected: Option<usize>,
    /// The visible tab.
    pub tab: Tab,
    /// Path for open and save.
    pub path: String,
    /// Last status message (opened, saved, errors).
    pub status: String,
    /// Log-scale error plots.
    pub log_errors: bool,
    /// The live session, when live mode is on.
    pub live: Option<Live>,
    /// Directory for *Export* (the CLI's output files).
    pub export_dir: String,
    export_job: Option<ExportJob>,
    /// Runs of the Monte Carlo asked for (text of its field).
    pub mc_runs: String,
    /// The Monte Carlo statistics of the current scenario, once run.
    pub mc: Option<McStats>,
    mc_job: Option<McJob>,
    job: Option<SimJob>,
    edited_at: Option<f64>,
    repaint: Option<egui::Context>,
}

impl Default for SinsimApp {
    fn default() -> Self {
        Self::new(Draft::default())
    }
}

impl SinsimApp {
    /// An app editing `draft`; the first simulation starts at the first frame.
    pub fn new(draft: Draft) -> Self {
        Self {
            draft,
            error: None,
            scenario: None,
            result: None,
            selected: None,
            tab: Tab::Trajectory,
            path: "scenario.toml".into(),
            status: String::new(),
            log_errors: false,
            live: None,
            export_dir: "out".into(),
            export_job: None,
            mc_runs: "50".into(),
            mc: None,
            mc_job: None,
            job: None,
            edited_at: Some(f64::NEG_INFINITY),
            repaint: None,
        }
    }

    /// An app with the scenario file at `path` loaded (or the default draft and the error).
    pub fn open_path(path: &str) -> Self {
        let mut app = Self {
            path: path.to_string(),
            ..Self::default()
        };
        app.open();
        app
    }

    /// Marks the draft edited: validation and a new run follow after [`DEBOUNCE_S`].
    pub fn edited(&mut self, now: f64) {
        self.edited_at = Some(now);
        self.mc = None; // the statistics were of the scenario before the edit
        self.validate();
    }

    /// Checks the draft now; returns whether it is a valid scenario.
    pub fn validate(&mut self) -> bool {
        match self.draft.scenario() {
            Ok(s) => {
                self.scenario = Some(s);
                self.error = None;
                true
            }
            Err(e) => {
                self.error = Some(e);
                false
            }
        }
    }

    /// Starts a run of the current draft if it is valid (cancelling a running one).
    pub fn start_run(&mut self) {
        self.edited_at = None;
        if !self.validate() {
            return;
        }
        let scenario = self.scenario.clone().expect("validated");
        let ctx = self.repaint.clone();
        if let Some(j) = self.job.take() {
            j.cancel();
        }
        self.job = Some(SimJob::start(scenario, move || {
            if let Some(c) = &ctx {
                c.request_repaint();
            }
        }));
    }

    /// Starts a Monte Carlo of the current scenario with `self.mc_runs` runs.
    pub fn start_monte_carlo(&mut self) {
        let runs = match self.mc_runs.trim().parse::<u64>() {
            Ok(n) if n >= 2 => n,
            _ => {
                self.status = format!(
                    "Monte Carlo runs \"{}\": allowed an integer >= 2",
                    self.mc_runs
                );
                return;
            }
        };
        if !self.validate() {
            return;
        }
        let scenario = self.scenario.clone().expect("validated");
        let ctx = self.repaint.clone();
        self.mc = None;
        self.mc_job = Some(McJob::start(scenario, runs, move || {
            if let Some(c) = &ctx {
                c.request_repaint();
            }
        }));
    }

    /// Exports the results as `sinsim run` writes them (the series files, `summary.json`, the figures)
    /// into `self.export_dir`, with the scenario saved beside them as `scenario.toml`. The library's report
    /// layer writes them on a worker thread, so the files are exactly the CLI's.
    pub fn export(&mut self) {
        let text = match self.draft.to_toml() {
            Ok(t) => t,
            Err(e) => {
                self.status = format!("not exported: {e}");
                return;
            }
        };
        if !self.validate() {
            self.status = "not exported: the scenario is not valid".into();
            return;
        }
        let scenario = self.scenario.clone().expect("validated");
        let dir = PathBuf::from(&self.export_dir);
        self.status = format!("exporting to {} …", dir.display());
        let ctx = self.repaint.clone();
        self.export_job = Some(ExportJob::start(scenario, text, dir, move || {
            if let Some(c) = &ctx {
                c.request_repaint();
            }
        }));
    }

    /// Blocks until a running export finishes (for tests and scripted use).
    pub fn wait_for_export(&mut self) {
        if let Some(j) = self.export_job.take() {
            self.status = match j.join() {
                Ok(m) => m,
                Err(JobError::Cancelled) => "export cancelled".into(),
                Err(e) => format!("export failed: {e}"),
            };
        }
    }

    /// Blocks until a running Monte Carlo finishes and takes its statistics.
    pub fn wait_for_monte_carlo(&mut self) {
        if let Some(j) = self.mc_job.take() {
            match j.join() {
                Ok(s) => self.mc = Some(s),
                Err(e) => self.status = format!("Monte Carlo failed: {e}"),
            }
        }
    }

    /// Whether a run is in progress.
    pub fn running(&self) -> bool {
        self.job.is_some()
    }

    /// Blocks until the running simulation (if any) finishes and takes its result (for tests and
    /// scripted use).
    pub fn wait_for_simulation(&mut self) {
        if let Some(j) = self.job.take() {
            self.finish(j);
        }
    }

    fn finish(&mut self, j: SimJob) {
        match j.join() {
            Ok(r) => {
                self.result = Some(r);
            }
            Err(JobError::Cancelled) => {}
            Err(e) => self.status = format!("simulation failed: {e}"),
        }
    }

    /// Opens the file at `self.path`.
    pub fn open(&mut self) {
        match std::fs::read_to_string(&self.path) {
            Err(e) => self.status = format!("cannot read {}: {e}", self.path),
            Ok(text) => match Draft::from_toml(&text, &self.path) {
                Err(e) => self.status = e.to_string(),
                Ok(d) => {
                    self.draft = d;
                    self.selected = None;
                    self.result = None;
                    self.status = format!("opened {}", self.path);
                    self.edited_at = Some(f64::NEG_INFINITY);
                    self.validate();
                }
            },
        }
    }

    /// Saves the draft to `self.path` as the CLI's scenario TOML.
    pub fn save(&mut self) {
        match self.draft.to_toml() {
            Err(e) => self.status = format!("not saved: {e}"),
            Ok(text) => {
                let p = PathBuf::from(&self.path);
                self.status = match std::fs::write(&p, text) {
                    Ok(()) => format!("saved {}", p.display()),
                    Err(e) => format!("cannot write {}: {e}", p.display()),
                };
            }
        }
    }

    /// One frame: the whole window inside `ui`.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        if self.repaint.is_none() {
            self.repaint = Some(ui.ctx().clone());
        }
        let now = ui.input(|i| i.time);
        if self.export_job.as_ref().is_some_and(ExportJob::is_finished) {
            self.wait_for_export();
        }
        if self.export_job.is_some() {
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(100));
        }
        if self.mc_job.as_ref().is_some_and(McJob::is_finished) {
            self.wait_for_monte_carlo();
        }
        if self.mc_job.is_some() {
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(100));
        }
        if self.job.as_ref().is_some_and(SimJob::is_finished) {
            let j = self.job.take().expect("checked");
            self.finish(j);
        }
        if let Some(t) = self.edited_at {
            if now - t >= DEBOUNCE_S {
                self.start_run();
            } else {
                ui.ctx()
                    .request_repaint_after(std::time::Duration::from_secs_f64(DEBOUNCE_S));
            }
        }
        if self.job.is_some() {
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(50));
        }
        egui::Panel::top("top").show(ui, |ui| self.top_bar(ui));
        if self.live.is_some() {
            egui::Panel::top("live").show(ui, |ui| self.live_bar(ui));
            self.live_step(ui);
        }
        egui::Panel::left("editor")
            .resizable(true)
            .default_size(380.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    // In live mode the segments come from the flight: the editor is read-only.
                    let enabled = self.live.is_none();
                    let changed = ui.add_enabled_ui(enabled, |ui| self.editor(ui)).inner;
                    if changed {
                        self.edited(now);
                    }
                });
            });
        egui::CentralPanel::default().show(ui, |ui| self.plots(ui));
    }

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

    fn live_bar(&mut self, ui: &mut egui::Ui) {
        let Some(live) = self.live.as_mut() else {
            return;
        };
        let mut stop = false;
        ui.horizontal(|ui| {
            ui.label(RichText::new(format!("LIVE  t = {:.1} s", live.t)).strong());
            for (label, key) in COMMANDS {
                let active = live.command == label;
                let pressed = ui.input(|i| i.key_pressed(key));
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
    fn live_step(&mut self, ui: &mut egui::Ui) {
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

    fn top_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let l = ui.label("File");
            ui.add(egui::TextEdit::singleline(&mut self.path).desired_width(260.0))
                .labelled_by(l.id);
            if ui.button("Open").clicked() {
                self.open();
            }
            if ui.button("Save").clicked() {
                self.save();
            }
            ui.separator();
            let l = ui.label("Export to");
            ui.add(egui::TextEdit::singleline(&mut self.export_dir).desired_width(120.0))
                .labelled_by(l.id);
            match &self.export_job {
                None => {
                    if ui.button("Export").clicked() {
                        self.export();
                    }
                }
                Some(j) => {
                    ui.add(
                        egui::ProgressBar::new(j.progress())
                            .desired_width(100.0)
                            .show_percentage(),
                    );
                    if ui.button("Stop export").clicked() {
                        j.cancel();
                    }
                }
            }
            ui.separator();
            if let Some(j) = &self.job {
                ui.add(
                    egui::ProgressBar::new(j.progress())
                        .desired_width(160.0)
                        .show_percentage(),
                );
                if ui.button("Cancel").clicked() {
                    if let Some(j) = self.job.take() {
                        j.cancel();
                    }
                    self.status = "run cancelled".into();
                }
            } else if ui.button("Run").clicked() {
                self.start_run();
            }
            if self.live.is_none() && ui.button("Live").clicked() {
                self.start_live();
            }
            ui.label(&self.status);
        });
    }

    /// The editor; returns whether anything changed.
    fn editor(&mut self, ui: &mut egui::Ui) -> bool {
        let mut changed = false;
        if let Some(e) = &self.error {
            ui.colored_label(Color32::from_rgb(220, 50, 50), format!("Not valid: {e}"));
        }
        let field = |ui: &mut egui::Ui, label: &str, unit: &str, text: &mut String| -> bool {
            let mut c = false;
            ui.horizontal(|ui| {
                let l = ui.add_sized([150.0, 18.0], egui::Label::new(label));
                c = ui
                    .add(egui::TextEdit::singleline(text).desired_width(110.0))
                    .labelled_by(l.id)
                    .changed();
                ui.label(unit);
            });
            c
        };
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
                                .add(egui::TextEdit::singleline(t).desired_width(50.0))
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
                    for v in ["free", "damped"] {
                        changed |= ui
                            .selectable_value(&mut self.draft.vertical, v.to_string(), v)
                            .changed();
                    }
                });
            });
        ui.separator();
        ui.horizontal(|ui| {
            ui.heading("Segments");
            ui.menu_button("Add segment", |ui| {
                for (name, kind) in SegmentKind::ALL {
                    if ui.button(kind.label()).clicked() {
                        let at = self.selected.map_or(self.draft.segments.len(), |i| i + 1);
                        self.draft.segments.insert(at, SegmentDraft::new(name));
                        self.selected = Some(at);
                        changed = true;
                        ui.close();
                    }
                }
            });
        });
        // The selected segment's parameters, above the list so that they stay in view.
        if let Some(i) = self.selected.filter(|i| *i < self.draft.segments.len()) {
            let seg = &mut self.draft.segments[i];
            ui.label(RichText::new(format!("Segment {}: {}", i + 1, seg.kind)).strong());
            changed |= field(ui, "Label", "", &mut seg.label);
            for p in params(&seg.kind) {
                let text = seg.values.entry(p.key.to_string()).or_default();
                if let ParamValue::Choice(choices) = p.value {
                    ui.horizontal(|ui| {
                        ui.add_sized([150.0, 18.0], egui::Label::new(p.label));
                        for d in choices {
                            changed |= ui.selectable_value(text, d.to_string(), *d).changed();
                        }
                    });
                } else {
                    changed |= field(ui, p.label, p.unit, text);
                }
            }
            if let Some(e) = self.error.as_ref().filter(|e| e.segment() == Some(i + 1)) {
                ui.colored_label(Color32::from_rgb(220, 50, 50), e.message());
            }
        }
        ui.separator();
        let bad = self.error.as_ref().and_then(DraftError::segment);
        let mut action: Option<(usize, SegmentAction)> = None;
        for (i, s) in self.draft.segments.iter().enumerate() {
            ui.horizontal(|ui| {
                let mut text = RichText::new(format!("{}. {}", i + 1, s.summary()));
                if bad == Some(i + 1) {
                    text = text.color(Color32::from_rgb(220, 50, 50));
                }
                if ui
                    .selectable_label(self.selected == Some(i), text)
                    .clicked()
                {
                    self.selected = Some(i);
                }
                for (icon, what, tip) in [
                    ("up", SegmentAction::Up, "Move up"),
                    ("down", SegmentAction::Down, "Move down"),
                    ("copy", SegmentAction::Duplicate, "Duplicate"),
                    ("delete", SegmentAction::Delete, "Delete"),
                ] {
                    let b = egui::Button::new(icon).small();
                    if ui.add(b).on_hover_text(tip).clicked() {
                        action = Some((i, what));
                    }
                }
            });
        }
        if let Some((i, what)) = action {
            changed = true;
            let segs = &mut self.draft.segments;
            match what {
                SegmentAction::Up if i > 0 => {
                    segs.swap(i, i - 1);
                    self.selected = Some(i - 1);
                }
                SegmentAction::Down if i + 1 < segs.len() => {
                    segs.swap(i, i + 1);
                    self.selected = Some(i + 1);
                }
                SegmentAction::Duplicate => {
                    segs.insert(i + 1, segs[i].clone());
                    self.selected = Some(i + 1);
                }
                SegmentAction::Delete => {
                    segs.remove(i);
                    self.selected = None;
                }
                _ => changed = false,
            }
        }
        changed
    }

    fn plots(&mut self, ui: &mut egui::Ui) {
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
        let Some(r) = &self.result else {
            ui.label(if self.job.is_some() {
                "simulating…"
            } else {
                "no result yet"
            });
            return;
        };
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
            Tab::Table => self.table(ui),
        }
    }

    /// The Table 2 view: one column per output time and the end, the rows of `sinsim run`.
    fn table(&self, ui: &mut egui::Ui) {
        let Some(t) = self.result.as_ref().and_then(|r| r.table.as_ref()) else {
            return;
        };
        ui.label("Navigation error (nav − truth) at the output times and at the end");
        egui::Grid::new("table2").striped(true).show(ui, |ui| {
            ui.label("time");
            for e in &t.at {
                ui.label(format!("{} s", e.t));
            }
            ui.label(format!("end {} s", t.last.t));
            ui.end_row();
            for (label, f) in TABLE_ROWS {
                ui.label(label);
                for e in t.at.iter().chain(std::iter::once(&t.last)) {
                    ui.label(cell(f(e)));
                }
                ui.end_row();
            }
        });
    }
}

/// A Table 2 cell, formatted as `sinsim run` prints it.
pub fn cell(x: f64) -> String {
    format!("{x:.3e}")
}

impl eframe::App for SinsimApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        SinsimApp::ui(self, ui);
    }
}
