//! The window: the scenario editor on the left, plots and the Table 2 view on the right. Every edit
//! re-validates the scenario with the library's rules and, after a short pause in typing, re-simulates
//! it in the background. The panels are in the submodules; the jobs they start are in `crate::jobs`.

mod confirm;
mod editor;
mod file_dialog;
mod fusion_tab;
mod link;
mod live_bar;
mod messages;
mod outages;
mod plot_kit;
mod plots;
mod readout;
mod segments;
mod table;
mod top_bar;
mod zoom;

pub use confirm::Confirm;
pub use file_dialog::{FileDialog, Purpose};
pub use fusion_tab::fusion_numbers;
pub use link::LINK_KEYS;
pub use outages::OutageDrag;
pub use plot_kit::{clamped_view, min_span, plot_id};
pub use plots::imu_error;
pub use readout::readout_text;
pub use table::{cell, csv as table_csv, rows as table_rows};
pub use zoom::{wanted as zoom_wanted, Detail, ZOOM_SETTLE_S};

use crate::draft::{Draft, DraftError};
use crate::history::History;
use crate::jobs::{ExportJob, JobError, McJob, SimJob, SimResult};
use crate::live::Live;
use sinsim::analysis::montecarlo::McStats;
use sinsim::scenario::Scenario;
use std::path::PathBuf;
use std::sync::Arc;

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
    /// The GNSS/INS filter's errors and 3σ.
    Fusion,
    /// How the alignment before navigation converged.
    Align,
    /// Errors at the output times.
    Table,
}

/// The application state.
pub struct SinsimApp {
    /// The scenario as typed.
    pub draft: Draft,
    /// The current validation error, if the draft is not a valid scenario.
    pub error: Option<DraftError>,
    /// The last valid scenario.
    pub scenario: Option<Scenario>,
    /// Its motion plan (segment start times, banks).
    pub plan: Option<sinsim::motion::MotionPlan>,
    /// The latest finished run.
    pub result: Option<Arc<SimResult>>,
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
    /// The IMU tab shows the sensor errors (measured − ideal) instead of the outputs.
    pub imu_errors: bool,
    /// The Errors tab and Table 2 show the GNSS/INS filter's errors instead of the pure inertial
    /// solution's (for a scenario with a filter).
    pub filter_errors: bool,
    /// The live session, when live mode is on.
    pub live: Option<Live>,
    /// The initial speed for live mode [m/s] as typed; empty: the editor's.
    pub live_speed: String,
    /// The initial speed the live flight started at.
    live_initial_speed: f64,
    /// The time [s] of the last live frame.
    live_frame_at: Option<f64>,
    /// The confirmation of *Stop live*, while it is open.
    pub stop_live: Option<live_bar::StopLive>,
    /// Directory for *Export* (the CLI's output files).
    pub export_dir: String,
    export_job: Option<ExportJob>,
    /// Runs of the Monte Carlo asked for (text of its field).
    pub mc_runs: String,
    /// The Monte Carlo statistics of the current scenario, once run.
    pub mc: Option<McStats>,
    mc_job: Option<McJob>,
    job: Option<SimJob>,
    /// The running simulation's points so far (shown while there is no result yet).
    pub partial: crate::jobs::Partial,
    edited_at: Option<f64>,
    repaint: Option<egui::Context>,
    /// The draft's undo and redo.
    pub history: History,
    /// The draft as last opened or saved (the editor has unsaved changes when it differs).
    pub saved: Draft,
    /// The file last opened or saved and its text then: *Save* asks before replacing a file that is not
    /// this one as it was (another file, or this one changed on disk since).
    disk: Option<(String, String)>,
    /// An action waiting for the user's confirmation.
    pub confirm: Option<Confirm>,
    /// The next edit is structural (a step of its own in the history).
    structural: bool,
    /// The frame's time [s].
    clock: f64,
    /// A turn's bank or rate as typed, to set its duration from.
    pub turn_by: segments::TurnBy,
    /// The file dialog, while it is open.
    pub file_dialog: Option<FileDialog>,
    /// *Draw outages*: the GNSS/INS plots take drags as outage edits instead of pans.
    pub draw_outages: bool,
    /// An outage drag in progress.
    pub outage_drag: Option<OutageDrag>,
    /// The time axes' visible range [s] at the last frame (none while no plot over time is shown).
    pub view: Option<(f64, f64)>,
    /// The view last seen, and since when.
    view_seen: Option<((f64, f64), f64)>,
    /// The zoomed-in stretch at full rate, once run.
    pub detail: Option<zoom::Detail>,
    detail_job: Option<SimJob>,
    /// What the running zoomed-in run refines: the run, its stretch and step.
    detail_for: Option<(Arc<SimResult>, (f64, f64), u64)>,
    /// Where the browser's file picker leaves the file chosen in *Upload…*.
    #[cfg(target_arch = "wasm32")]
    upload: crate::web::Inbox,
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
            history: History::new(&draft),
            saved: draft.clone(),
            disk: None,
            confirm: None,
            structural: false,
            clock: 0.0,
            turn_by: Default::default(),
            file_dialog: None,
            draw_outages: false,
            outage_drag: None,
            view: None,
            view_seen: None,
            detail: None,
            detail_job: None,
            detail_for: None,
            #[cfg(target_arch = "wasm32")]
            upload: crate::web::Inbox::default(),
            draft,
            error: None,
            scenario: None,
            plan: None,
            result: None,
            selected: None,
            tab: Tab::Trajectory,
            path: "scenario.toml".into(),
            status: String::new(),
            log_errors: false,
            imu_errors: false,
            filter_errors: false,
            live: None,
            live_speed: String::new(),
            live_initial_speed: 0.0,
            live_frame_at: None,
            stop_live: None,
            export_dir: "out".into(),
            export_job: None,
            mc_runs: "50".into(),
            mc: None,
            mc_job: None,
            job: None,
            partial: Default::default(),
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
        let group = !std::mem::take(&mut self.structural);
        self.history.record(&self.draft, now, group);
        self.edited_at = Some(now);
        // The statistics, and a zoomed-in run, were of the scenario before the edit.
        self.mc = None;
        self.detail_job = None;
        self.detail_for = None;
        self.validate();
    }

    /// The last valid plan when it has as many segments as the editor (after an edit that made the draft
    /// invalid it may be of other segments).
    pub fn matching_plan(&self) -> Option<&sinsim::motion::MotionPlan> {
        self.plan
            .as_ref()
            .filter(|p| p.segments.len() == self.draft.segments.len())
    }

    /// The plan of the editor's segments as they stand: [`Self::matching_plan`] while the draft is valid.
    pub fn valid_plan(&self) -> Option<&sinsim::motion::MotionPlan> {
        self.matching_plan().filter(|_| self.error.is_none())
    }

    /// Checks the draft now; returns whether it is a valid scenario.
    pub fn validate(&mut self) -> bool {
        // The motion is planned here too, so that a segment the vehicle cannot fly (a bank over the
        // limit, a static segment while moving) is refused at its row like a mistyped value.
        match self
            .draft
            .scenario()
            .and_then(|s| s.plan().map(|p| (s, p)).map_err(DraftError::Scenario))
        {
            Ok((s, p)) => {
                self.scenario = Some(s);
                self.plan = Some(p);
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
        self.partial = Default::default();
        self.job = Some(SimJob::start_streaming(
            scenario,
            self.partial.clone(),
            move || {
                if let Some(c) = &ctx {
                    c.request_repaint();
                }
            },
        ));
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
        if cfg!(target_arch = "wasm32") {
            self.status =
                "Export writes a directory of files: run the scenario with the sinsim command \
                           or the native window (Save downloads the scenario)"
                    .into();
            return;
        }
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
        let dir = PathBuf::from(&self.export_dir);
        match export_contents(&dir) {
            Err(e) => {
                self.status = format!("not exported: {e}");
                return;
            }
            Ok((earlier, others)) if !earlier.is_empty() || others > 0 => {
                self.confirm = Some(Confirm::Export { earlier, others });
                return;
            }
            Ok(_) => {}
        }
        self.export_now(text, Vec::new());
    }

    /// Exports without asking; after a successful run, removes the files of `earlier` the new run did
    /// not write.
    pub(super) fn export_now(&mut self, text: String, earlier: Vec<String>) {
        let scenario = self.scenario.clone().expect("validated");
        let dir = PathBuf::from(&self.export_dir);
        self.status = format!("exporting to {} …", dir.display());
        let ctx = self.repaint.clone();
        self.export_job = Some(ExportJob::start(scenario, text, dir, earlier, move || {
            if let Some(c) = &ctx {
                c.request_repaint();
            }
        }));
    }

    /// Exports after the user agreed to replace an earlier run's files.
    pub(super) fn confirm_export(&mut self, earlier: Vec<String>) {
        match self.draft.to_toml() {
            Ok(text) if self.validate() => self.export_now(text, earlier),
            _ => self.status = "not exported: the scenario is not valid".into(),
        }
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

    /// Stops a running Monte Carlo (its statistics are dropped).
    pub fn cancel_monte_carlo(&mut self) {
        if let Some(j) = self.mc_job.take() {
            j.cancel();
            self.status = "Monte Carlo cancelled".into();
        }
    }

    /// Blocks until a running Monte Carlo finishes and takes its statistics.
    pub fn wait_for_monte_carlo(&mut self) {
        if let Some(j) = self.mc_job.take() {
            match j.join() {
                Ok(s) => {
                    self.status = format!(
                        "Monte Carlo of {} runs: σ envelopes in Errors{}",
                        s.runs,
                        if s.fusion.is_some() {
                            ", the filter's NEES in GNSS/INS"
                        } else {
                            ""
                        }
                    );
                    self.mc = Some(s);
                }
                Err(e) => self.status = format!("Monte Carlo failed: {e}"),
            }
        }
    }

    /// Whether a Monte Carlo is in progress.
    pub fn running_monte_carlo(&self) -> bool {
        self.mc_job.is_some()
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
                self.result = Some(Arc::new(r));
            }
            Err(JobError::Cancelled) => {}
            Err(e) => self.status = format!("simulation failed: {e}"),
        }
    }

    /// Opens the file at `self.path`.
    pub fn open(&mut self) {
        if cfg!(target_arch = "wasm32") {
            self.status =
                "a browser page opens no paths: Upload… a scenario file, drop one on the \
                           page, or choose one of the Examples"
                    .into();
            return;
        }
        match std::fs::read_to_string(&self.path) {
            Err(e) => self.status = format!("cannot read {}: {e}", self.path),
            Ok(text) => {
                let path = self.path.clone();
                if self.load(&text, &path) {
                    self.status = format!("opened {path}");
                    self.disk = Some((path, text));
                }
            }
        }
    }

    /// Opens a scenario file that arrived whole; its name becomes *File* (where *Save* writes, or in a
    /// browser the name of the download).
    pub fn open_received(&mut self, name: &str, text: &str) {
        if self.load(text, name) {
            self.path = name.to_string();
            self.status = format!("opened {name}");
            // A dropped file's name may not be a path here: Save asks before writing at it.
            self.disk = None;
        }
    }

    /// Takes in a file dropped on the window (natively read at once, in a browser read by the page and
    /// taken at a later frame). One file is a scenario; several are refused (which would be the one
    /// meant?).
    fn dropped(&mut self, files: Vec<egui::DroppedFileHandle>, ctx: &egui::Context) {
        let [f] = &files[..] else {
            if !files.is_empty() {
                self.status = format!(
                    "{} files dropped: drop one scenario file (.toml) to open it",
                    files.len()
                );
            }
            return;
        };
        let name = f.path().display().to_string();
        #[cfg(not(target_arch = "wasm32"))]
        {
            let _ = ctx;
            let text = f.bytes().and_then(file_text);
            match text {
                Ok(t) => self.receive(name, t),
                Err(e) => self.status = format!("cannot read the dropped {name}: {e}"),
            }
        }
        #[cfg(target_arch = "wasm32")]
        crate::web::read_dropped(f.clone(), name, &self.upload, ctx);
    }

    /// Opens the built-in example `name` (see [`crate::examples`]); it has no file, so *Save* asks for
    /// one and cannot overwrite the repository's.
    pub fn open_example(&mut self, name: &str) {
        let Some(text) = crate::examples::example(name) else {
            self.status = format!("no example called {name}");
            return;
        };
        if self.load(text, &format!("examples/{name}.toml")) {
            self.path.clear();
            self.disk = None;
            self.status = format!("opened the example {name}; Save asks for a file name");
        }
    }

    /// Puts the scenario `text` into the editor as the bottom of a new undo history (undo cannot go back
    /// past it to a draft that *File* does not name); false, with the library's message in the status
    /// line, when it is not a scenario.
    fn load(&mut self, text: &str, origin: &str) -> bool {
        match Draft::from_toml(text, origin) {
            Err(e) => {
                self.status = e.to_string();
                false
            }
            Ok(d) => {
                self.draft = d;
                self.saved = self.draft.clone();
                self.history = History::new(&self.draft);
                self.selected = None;
                self.result = None;
                self.mc = None;
                self.edited_at = Some(f64::NEG_INFINITY);
                self.validate();
                true
            }
        }
    }

    /// Saves the draft to `self.path` as the CLI's scenario TOML (in a browser: as a download of that
    /// name), asking first when that replaces a file other than the one opened or saved, or one changed
    /// on disk since.
    pub fn save(&mut self) {
        if self.path.trim().is_empty() {
            self.status = "not saved: type a file name in File first".into();
            return;
        }
        if let Some(why) = self.overwrite_question() {
            self.confirm = Some(Confirm::Overwrite(why));
            return;
        }
        self.save_now();
    }

    /// Why saving at `self.path` would replace what the user may not mean to (`None`: it would not).
    fn overwrite_question(&self) -> Option<String> {
        if cfg!(target_arch = "wasm32") {
            return None;
        }
        let on_disk = std::fs::read(&self.path).ok()?;
        match &self.disk {
            Some((p, text)) if *p == self.path => (on_disk != text.as_bytes()).then(|| {
                format!(
                    "{} changed on disk since it was opened or saved here; saving replaces those                      changes.",
                    self.path
                )
            }),
            _ => Some(format!(
                "{} exists and is not the file this scenario was opened from or saved to; saving                  replaces it.",
                self.path
            )),
        }
    }

    /// Saves without asking.
    pub(super) fn save_now(&mut self) {
        match self.draft.to_toml() {
            Err(e) => self.status = format!("not saved: {e}"),
            Ok(text) => {
                let p = PathBuf::from(&self.path);
                let text_written = text.clone();
                #[cfg(not(target_arch = "wasm32"))]
                let written = std::fs::write(&p, text).map_err(|e| e.to_string());
                #[cfg(target_arch = "wasm32")]
                let written = crate::web::download(
                    &p.file_name()
                        .map_or("scenario.toml".into(), |f| f.to_string_lossy()),
                    &text,
                );
                self.status = match written {
                    Ok(()) => {
                        self.saved = self.draft.clone();
                        self.disk = Some((self.path.clone(), text_written));
                        format!("saved {}", p.display())
                    }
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
        self.clock = now;
        if self.live.is_none() && self.confirm.is_none() && self.file_dialog.is_none() {
            self.undo_keys(ui);
            let dropped = ui.input_mut(|i| std::mem::take(&mut i.raw.dropped_files));
            self.dropped(dropped, ui.ctx());
            #[cfg(target_arch = "wasm32")]
            if let Some(r) = self.upload.take() {
                match r {
                    Ok((name, text)) => self.receive(name, text),
                    Err(e) => self.status = format!("upload failed: {e}"),
                }
            }
        }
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
            // In a browser the run takes a step each frame: the next frame at once.
            if cfg!(target_arch = "wasm32") {
                ui.ctx().request_repaint();
            } else {
                ui.ctx()
                    .request_repaint_after(std::time::Duration::from_millis(50));
            }
        }
        // The browser tab says what the window is doing (and a test reads it from the page).
        #[cfg(target_arch = "wasm32")]
        crate::web::set_title(&format!(
            "{}{} — sinsim: {}",
            self.draft.name,
            if self.unsaved() { "*" } else { "" },
            match &self.live {
                Some(l) => format!("live t = {:.1} s", l.t),
                None => self.status.clone(),
            }
        ));
        egui::Panel::top("top").show(ui, |ui| self.top_bar(ui));
        // The status on a line of its own, where a long message has the window's width.
        egui::Panel::bottom("status").show(ui, |ui| {
            ui.add(egui::Label::new(&self.status).truncate())
                .on_hover_text(&self.status);
        });
        if self.live.is_some() {
            egui::Panel::top("live").show(ui, |ui| self.live_bar(ui));
            self.live_step(ui);
            self.stop_live_dialog(ui);
        }
        egui::Panel::left("editor")
            .resizable(true)
            .default_size(440.0)
            .min_size(400.0)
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
        self.zoom(now, &ui.ctx().clone());
        egui::CentralPanel::default().show(ui, |ui| self.plots(ui));
        self.file_dialog_window(ui);
        self.confirm_dialog(ui);
    }
}

/// A dropped or uploaded file's bytes as a scenario's text (what the parser then reads).
pub(crate) fn file_text(bytes: Vec<u8>) -> Result<String, String> {
    String::from_utf8(bytes).map_err(|_| "not UTF-8 text".to_string())
}

/// A labelled text field of the editor; returns whether it changed.
fn field(ui: &mut egui::Ui, label: &str, unit: &str, text: &mut String) -> bool {
    hinted(ui, label, unit, text, "")
}

/// A labelled text field showing `hint` in grey while empty (the value an empty field stands for);
/// returns whether it changed.
fn hinted(ui: &mut egui::Ui, label: &str, unit: &str, text: &mut String, hint: &str) -> bool {
    let mut c = false;
    ui.horizontal(|ui| {
        let l = ui.add_sized([150.0, 18.0], egui::Label::new(label));
        c = ui
            .add(
                egui::TextEdit::singleline(text)
                    .desired_width(110.0)
                    .hint_text(hint)
                    // A fixed id, not one counted from the widgets above: the error banner coming and
                    // going above would otherwise hand the focus to another field mid-typing.
                    .id_salt(("field", label)),
            )
            .labelled_by(l.id)
            .changed();
        ui.label(unit);
    });
    c
}

impl eframe::App for SinsimApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        SinsimApp::ui(self, ui);
    }
}

/// What the directory `dir` holds: the files of an earlier run (the names a run writes, and the
/// window's `scenario.toml`) and how many other entries (both empty when it does not exist).
fn export_contents(dir: &std::path::Path) -> Result<(Vec<String>, usize), String> {
    if !dir.exists() {
        return Ok((Vec::new(), 0));
    }
    if !dir.is_dir() {
        return Err(format!("{} exists and is not a directory", dir.display()));
    }
    let names = sinsim::report::run_output_names();
    let mut earlier = Vec::new();
    let mut others = 0;
    let entries =
        std::fs::read_dir(dir).map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let file = e.file_type().is_ok_and(|t| t.is_file());
        if file && (names.contains(&name) || name == "scenario.toml") {
            earlier.push(name);
        } else {
            others += 1;
        }
    }
    earlier.sort();
    Ok((earlier, others))
}
