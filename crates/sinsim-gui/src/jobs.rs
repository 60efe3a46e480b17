//! Simulation in the background: a scenario runs through the library's streaming pipeline on a worker
//! thread, which keeps a few thousand points of every plotted series and the Table 2 errors, reports its
//! progress and stops when cancelled. The window never waits for it.

use crate::collect::Collector;
use sinsim::analysis::montecarlo::{monte_carlo, monte_carlo_part, McPartial, McStats};
use sinsim::report::{write_run, ReportError, RunOptions};
use sinsim::scenario::Scenario;
use sinsim::sim::{ErrorTable, Simulation};
use sinsim::SegmentKind;
use std::fmt;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
#[cfg(not(target_arch = "wasm32"))]
use std::thread::JoinHandle;

/// Points kept per series (the plots need no more).
pub const POINTS: u64 = 4000;

/// A plotted series: (x, y) points.
pub type Series = Vec<[f64; 2]>;

/// What a finished run shows.
#[derive(Debug, Clone, Default)]
pub struct SimResult {
    /// East–north track [m] from the start, one polyline per segment, with the segment's kind.
    pub track: Vec<(SegmentKind, Series)>,
    /// The whole planned east–north track [m], drawn under the streamed one while a first run goes
    /// (empty when not computed).
    pub planned: Series,
    /// Segment starts on the map [m].
    pub boundaries: Series,
    /// Segment start times [s].
    pub boundary_times: Vec<f64>,
    /// Height [m] over time.
    pub height: Series,
    /// Pitch, roll, yaw [°] over time.
    pub attitude: [Series; 3],
    /// Velocity E, N, U [m/s] over time.
    pub velocity: [Series; 3],
    /// Ideal gyro rates x, y, z [°/s] (increment / interval).
    pub gyro_ideal: [Series; 3],
    /// Gyro rates with errors [°/s].
    pub gyro_measured: [Series; 3],
    /// Ideal specific force x, y, z [m/s²].
    pub accel_ideal: [Series; 3],
    /// Specific force with errors [m/s²].
    pub accel_measured: [Series; 3],
    /// Attitude errors pitch, roll, yaw [°].
    pub err_attitude: [Series; 3],
    /// Velocity errors E, N, U [m/s].
    pub err_velocity: [Series; 3],
    /// Position errors E, N, U [m].
    pub err_position: [Series; 3],
    /// Horizontal position error [m].
    pub err_horizontal: Series,
    /// Errors at the output times and at the end (the Table 2 view).
    pub table: Option<ErrorTable>,
    /// IMU samples simulated.
    pub samples: u64,
    /// Duration [s].
    pub duration_s: f64,
    /// With a GNSS/INS filter: its errors and 3σ.
    pub fused: Option<FusedSeries>,
    /// The truth at the last sample taken in (where the live vehicle is).
    pub now: Option<sinsim::TruthState>,
    /// With `[alignment]`: how the alignment converged.
    pub alignment: Option<AlignSeries>,
}

impl SimResult {
    /// Every series over time (not the map's), in one order, so that they can be thinned or spliced
    /// together.
    pub fn time_series_mut(&mut self) -> Vec<&mut Series> {
        let mut v: Vec<&mut Series> = vec![&mut self.height, &mut self.err_horizontal];
        for t in [
            &mut self.attitude,
            &mut self.velocity,
            &mut self.gyro_ideal,
            &mut self.gyro_measured,
            &mut self.accel_ideal,
            &mut self.accel_measured,
            &mut self.err_attitude,
            &mut self.err_velocity,
            &mut self.err_position,
        ] {
            v.extend(t.iter_mut());
        }
        if let Some(f) = self.fused.as_mut() {
            v.extend(f.filter.series_mut());
            v.push(&mut f.inertial_horizontal);
            for t in [
                &mut f.err_attitude,
                &mut f.err_velocity,
                &mut f.err_position,
            ] {
                v.extend(t.iter_mut());
            }
        }
        v
    }

    /// This run's series with the part from `a` to `b` [s] replaced by `detail`'s (a run of the same
    /// scenario kept at a finer step over that window): what the plots show when zoomed in.
    pub fn with_detail(&self, mut detail: SimResult, (a, b): (f64, f64)) -> SimResult {
        let mut out = self.clone();
        for (s, d) in out
            .time_series_mut()
            .into_iter()
            .zip(detail.time_series_mut())
        {
            let before = s.iter().take_while(|p| p[0] < a);
            let inside = d.iter().filter(|p| p[0] >= a && p[0] <= b);
            let after = s.iter().skip_while(|p| p[0] <= b);
            *s = before.chain(inside).chain(after).copied().collect();
        }
        out
    }
}

/// The alignment before navigation: its σ over the window, and its error where navigation starts.
#[derive(Debug, Clone, Default)]
pub struct AlignSeries {
    /// The method that aligned (`auto` resolved).
    pub method: String,
    /// 3σ of pitch, roll and yaw [°] over the window.
    pub sigma3: [Series; 3],
    /// The attitude error (pitch, roll, yaw) [°] where navigation starts, and when.
    pub error: [f64; 3],
    /// The time navigation starts [s].
    pub t: f64,
    /// Whether the gyros could sense the Earth's rotation for a heading.
    pub heading_observable: bool,
    /// The static limits (level, heading) [°] from the sensor biases and noise after the window, 1σ.
    pub limits: Option<[f64; 2]>,
}

impl AlignSeries {
    /// The series of the run's alignment.
    pub fn of(a: &sinsim::sim::AlignedStart) -> Self {
        let deg = 180.0 / std::f64::consts::PI;
        let al = &a.alignment;
        let sigma3 = std::array::from_fn(|k| {
            al.history
                .iter()
                .map(|e| [e.t, 3.0 * e.sigma[k] * deg])
                .collect()
        });
        Self {
            method: sinsim::Named::name(al.method).to_string(),
            sigma3,
            error: a.error.attitude.map(|x| x * deg),
            t: a.error.t,
            heading_observable: al.heading_observable,
            limits: al.limits.as_ref().map(|l| {
                [
                    l.level_bias.hypot(l.level_noise) * deg,
                    l.heading_bias.hypot(l.heading_noise) * deg,
                ]
            }),
        }
    }
}

/// A solution's horizontal, vertical and yaw errors with their 3σ over time (the filter's or the
/// smoother's).
#[derive(Debug, Clone, Default)]
pub struct ErrorCurves {
    /// Horizontal position error [m].
    pub horizontal: Series,
    /// Its 3σ, 3·√(σ_E² + σ_N²) [m].
    pub horizontal_3s: Series,
    /// Vertical position error [m].
    pub vertical: Series,
    /// Its 3σ [m].
    pub vertical_3s: Series,
    /// Yaw error [°].
    pub yaw: Series,
    /// Its 3σ [°].
    pub yaw_3s: Series,
}

impl ErrorCurves {
    /// Adds the error `e` of a solution whose 1σ is `sigma`, at the solution's time.
    pub fn push(&mut self, e: &sinsim::NavError, sigma: &sinsim::fusion::FusedSigma) {
        let t = e.t;
        self.horizontal.push([t, e.horizontal]);
        self.horizontal_3s.push([t, 3.0 * sigma.horizontal()]);
        self.vertical.push([t, e.position[2]]);
        self.vertical_3s.push([t, 3.0 * sigma.position[2]]);
        self.yaw.push([t, e.attitude[2].to_degrees()]);
        self.yaw_3s.push([t, 3.0 * sigma.attitude[2].to_degrees()]);
    }

    /// Every series, to thin them together.
    pub fn series_mut(&mut self) -> [&mut Series; 6] {
        [
            &mut self.horizontal,
            &mut self.horizontal_3s,
            &mut self.vertical,
            &mut self.vertical_3s,
            &mut self.yaw,
            &mut self.yaw_3s,
        ]
    }
}

/// The filter's (and the smoother's) errors and 3σ over time, and the outages (the GNSS/INS tab).
#[derive(Debug, Clone, Default)]
pub struct FusedSeries {
    /// The filter's errors: forward, each from the fixes up to its time.
    pub filter: ErrorCurves,
    /// The RTS smoother's errors (with `[fusion] smoother = true`, once the run has ended): each from
    /// every fix of the run, before and after it.
    pub smoothed: Option<ErrorCurves>,
    /// The pure inertial solution's horizontal error, for comparison [m].
    pub inertial_horizontal: Series,
    /// GNSS outages [s].
    pub outages: Vec<[f64; 2]>,
    /// Fixes the receiver produced.
    pub fixes: u64,
    /// The run's numbers, from every update (not from the plotted points, which thinning and zooming
    /// change): the same as `summary.json`'s.
    pub numbers: FusionNumbers,
    /// The filter's attitude errors [pitch, roll, yaw] [°] (the Errors tab, beside the pure inertial
    /// solution's).
    pub err_attitude: [Series; 3],
    /// Its velocity errors [E, N, U] [m/s].
    pub err_velocity: [Series; 3],
    /// Its position errors [E, N, U] [m].
    pub err_position: [Series; 3],
    /// Its errors at the output times and at the end (Table 2, beside the pure inertial solution's).
    pub table: Option<sinsim::sim::ErrorTable>,
}

/// A GNSS/INS run's numbers as the library tallies them (see [`sinsim::sim::RunTallies`]).
#[derive(Debug, Clone, Default)]
pub struct FusionNumbers {
    /// The filter's RMS errors and outage drifts, over every update.
    pub filter: Option<sinsim::sim::FusionTally>,
    /// The smoother's, over the stored rows (once the run has ended, with a smoother).
    pub smoother: Option<sinsim::sim::FusionTally>,
    /// The filter's horizontal error at the last update [m].
    pub end_horizontal_m: Option<f64>,
}

/// Why a background job gave no result.
#[derive(Debug, Clone, PartialEq)]
pub enum JobError {
    /// It was asked to stop (a newer edit replaced it): not a failure to show.
    Cancelled,
    /// It failed: the message to show.
    Failed(String),
}

impl fmt::Display for JobError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            JobError::Cancelled => write!(f, "cancelled"),
            JobError::Failed(m) => write!(f, "{m}"),
        }
    }
}

impl JobError {
    fn failed(e: impl fmt::Display) -> Self {
        JobError::Failed(e.to_string())
    }
}

/// Units of the progress counter of [`simulate`]: parts per million of the run.
pub const PROGRESS_FULL: u64 = 1_000_000;

/// Samples a simulation takes per step of its job: a few milliseconds of work in a browser, where the
/// steps run between frames.
pub const CHUNK: u64 = 5_000;

/// What a job does in steps: each call does a share of the work and returns the result once done.
pub type Stepper<T> = Box<dyn FnMut(&AtomicBool, &AtomicU64) -> Option<Result<T, JobError>> + Send>;

/// `scenario`'s run as a [`Stepper`] of [`CHUNK`] samples a step, reporting the fraction done (in
/// units of [`PROGRESS_FULL`]) and stopping when cancelled.
pub fn simulation(scenario: Scenario) -> Stepper<SimResult> {
    stepped_run(scenario, None, None)
}

/// The most integration steps the planned track may cost (ship-24h takes 4.4e6, about 1.5 s on a
/// worker thread before the run starts): beyond, the plan (a long fast sway) is not flown twice.
const MAX_PLANNED_STEPS: f64 = 5e6;

/// The plan of `run` flown at about [`POINTS`] samples (the exact truth, thinned), as east–north
/// points from the start: the map of the whole route before the run has streamed it.
fn planned_track(run: &sinsim::sim::Run) -> Series {
    let plan = run.plan();
    let d = plan.duration();
    if d.is_nan()
        || d <= 0.0
        || sinsim::trajectory::quadrature_steps(&plan.phases) > MAX_PLANNED_STEPS
    {
        return Vec::new();
    }
    let origin = run.initial_truth().position();
    let rate = (POINTS as f64 / d).min(run.rate_hz());
    let mut out = Vec::with_capacity(POINTS as usize + 1);
    for s in sinsim::trajectory::TruthGenerator::new(plan, rate) {
        let Ok(s) = s else { break };
        let [e, n, _] = origin.enu_to(&s.truth.position());
        out.push([e, n]);
    }
    out
}

/// What a running simulation has drawn so far: its points up to now, refreshed every twentieth of the
/// run, so that a long run fills the plots as it streams.
pub type Partial = Arc<std::sync::Mutex<Option<Arc<SimResult>>>>;

/// Parts of the run between two [`Partial`] snapshots.
const SNAPSHOTS: u64 = 20;

/// The series of `scenario`'s run from `a` to `b` [s] only, at the step that keeps about [`POINTS`]
/// points in that window (every sample of a short one): the full-rate data of a zoomed-in view. The
/// run streams from its start (the errors there depend on all before) and stops after `b`.
pub fn window_of(scenario: Scenario, (a, b): (f64, f64)) -> Stepper<SimResult> {
    stepped_run(scenario, Some((a, b)), None)
}

fn stepped_run(
    scenario: Scenario,
    window: Option<(f64, f64)>,
    partial: Option<Partial>,
) -> Stepper<SimResult> {
    let mut state: Option<(sinsim::sim::Run, Collector, u64)> = None;
    let mut next_snapshot = 0u64;
    let mut failed = false;
    Box::new(move |cancel: &AtomicBool, done: &AtomicU64| {
        if failed {
            return Some(Err(JobError::Failed("the run already failed".into())));
        }
        if state.is_none() {
            match Simulation::new(&scenario).run() {
                Ok(run) => {
                    let planned = if partial.is_some() && window.is_none() {
                        planned_track(&run)
                    } else {
                        Vec::new()
                    };
                    let n = run.sample_count();
                    let (every, last) = match window {
                        None => ((n / POINTS).max(1), n),
                        Some((a, b)) => {
                            let in_window = ((b - a) * run.rate_hz()).max(1.0) as u64;
                            let last = ((b * run.rate_hz()).ceil() as u64 + 1).min(n);
                            ((in_window / POINTS).max(1), last)
                        }
                    };
                    let mut run = run;
                    let mut c = Collector::new(&mut run, &scenario, every, window.is_none())
                        .with_planned(planned);
                    if window.is_some() {
                        c = c.without_smoother();
                    }
                    state = Some((run, c, last));
                }
                Err(e) => {
                    failed = true;
                    return Some(Err(JobError::failed(e)));
                }
            }
        }
        let (run, c, last) = state.as_mut().expect("just made");
        let stop = run.samples_taken() + CHUNK;
        while run.samples_taken() < stop {
            let step = match run.next() {
                Some(Ok(s)) if run.samples_taken() <= *last => s,
                Some(Err(e)) => {
                    failed = true;
                    return Some(Err(JobError::failed(e)));
                }
                // The end of the run, or of the window.
                _ => {
                    done.store(PROGRESS_FULL, Ordering::Relaxed);
                    let (mut run, c, _) = state.take().expect("running");
                    return Some(Ok(c.finish(&mut run)));
                }
            };
            let inside = window.is_none_or(|(a, b)| {
                let t = step.sample.truth.t;
                t >= a && t <= b
            });
            if inside && c.step(run, &step) {
                done.store(
                    run.samples_taken() * PROGRESS_FULL / (*last).max(1),
                    Ordering::Relaxed,
                );
                if cancel.load(Ordering::Relaxed) {
                    return Some(Err(JobError::Cancelled));
                }
            }
        }
        if cancel.load(Ordering::Relaxed) {
            return Some(Err(JobError::Cancelled));
        }
        if let Some(p) = &partial {
            if run.samples_taken() >= next_snapshot {
                next_snapshot = run.samples_taken() + (*last / SNAPSHOTS).max(1);
                *p.lock().unwrap_or_else(|e| e.into_inner()) = Some(Arc::new(c.snapshot(run)));
            }
        }
        None
    })
}

/// Runs `scenario` to the end (or until `cancel`), reporting the fraction done in `done` (in units of
/// [`PROGRESS_FULL`]).
pub fn simulate(
    scenario: &Scenario,
    cancel: &AtomicBool,
    done: &AtomicU64,
) -> Result<SimResult, JobError> {
    let mut step = simulation(scenario.clone());
    loop {
        if let Some(r) = step(cancel, done) {
            return r;
        }
    }
}

/// Work in the background: its progress (a counter out of a total), a request to stop, and the result.
/// On a worker thread natively; in a browser, where a page has one thread, its steps run between frames
/// (each time the window asks whether it has finished), so that the page stays responsive.
pub struct Job<T> {
    #[cfg(not(target_arch = "wasm32"))]
    handle: Option<JoinHandle<Result<T, JobError>>>,
    #[cfg(target_arch = "wasm32")]
    steps: std::cell::RefCell<InPage<T>>,
    done: Arc<AtomicU64>,
    cancel: Arc<AtomicBool>,
    total: u64,
    what: &'static str,
}

/// A job in a page: the steps still to run, or the result.
#[cfg(target_arch = "wasm32")]
enum InPage<T> {
    Running(Stepper<T>),
    Done(Result<T, JobError>),
    Taken,
}

impl<T: Send + 'static> Job<T> {
    /// Runs `work(cancel, done)` in the background (it counts `done` up to `total` and stops when
    /// `cancel` is set); `repaint` is called when it finishes. `what` names the work in messages.
    fn spawn(
        what: &'static str,
        total: u64,
        work: impl FnOnce(&AtomicBool, &AtomicU64) -> Result<T, JobError> + Send + 'static,
        repaint: impl Fn() + Send + 'static,
    ) -> Self {
        let mut work = Some(work);
        Self::stepped(
            what,
            total,
            Box::new(move |c: &AtomicBool, d: &AtomicU64| work.take().map(|w| w(c, d))),
            repaint,
        )
    }

    /// Runs `step` until it returns the result: on a worker thread, or (in a browser) one step per
    /// frame.
    fn stepped(
        what: &'static str,
        total: u64,
        mut step: Stepper<T>,
        repaint: impl Fn() + Send + 'static,
    ) -> Self {
        let cancel = Arc::new(AtomicBool::new(false));
        let done = Arc::new(AtomicU64::new(0));
        #[cfg(not(target_arch = "wasm32"))]
        let handle = {
            let (c, d) = (cancel.clone(), done.clone());
            std::thread::spawn(move || {
                let r = loop {
                    if let Some(r) = step(&c, &d) {
                        break r;
                    }
                };
                repaint();
                r
            })
        };
        #[cfg(target_arch = "wasm32")]
        let _ = (&mut step, repaint);
        Self {
            #[cfg(not(target_arch = "wasm32"))]
            handle: Some(handle),
            #[cfg(target_arch = "wasm32")]
            steps: std::cell::RefCell::new(InPage::Running(step)),
            done,
            cancel,
            total: total.max(1),
            what,
        }
    }

    /// Fraction done, 0 … 1.
    pub fn progress(&self) -> f32 {
        (self.done.load(Ordering::Relaxed) as f64 / self.total as f64).min(1.0) as f32
    }

    /// Asks the worker to stop (work that writes files removes what it wrote).
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Whether the work has finished (in a browser, this runs its next step).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn is_finished(&self) -> bool {
        self.handle.as_ref().is_none_or(JoinHandle::is_finished)
    }

    /// Whether the work has finished (in a browser, this runs its next step).
    #[cfg(target_arch = "wasm32")]
    pub fn is_finished(&self) -> bool {
        // Steps for up to 25 ms of the frame: the page stays responsive, and the run goes as fast as
        // it can between frames.
        let start = js_sys::Date::now();
        let mut s = self.steps.borrow_mut();
        while let InPage::Running(step) = &mut *s {
            if let Some(r) = step(&self.cancel, &self.done) {
                *s = InPage::Done(r);
            } else if js_sys::Date::now() - start > 25.0 {
                break;
            }
        }
        !matches!(*s, InPage::Running(_))
    }

    /// Waits for the work and returns its result; a panic in it becomes an error naming the work.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn join(mut self) -> Result<T, JobError> {
        match self.handle.take().map(JoinHandle::join) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(JobError::Failed(format!(
                "the {} thread panicked",
                self.what
            ))),
            None => Err(JobError::Failed(format!(
                "the {} was already collected",
                self.what
            ))),
        }
    }

    /// Runs the work to its end and returns its result.
    #[cfg(target_arch = "wasm32")]
    pub fn join(self) -> Result<T, JobError> {
        while !self.is_finished() {}
        match self.steps.replace(InPage::Taken) {
            InPage::Done(r) => r,
            _ => Err(JobError::Failed(format!(
                "the {} was already collected",
                self.what
            ))),
        }
    }
}

impl<T> Drop for Job<T> {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}

/// A simulation of the scenario in the editor.
pub type SimJob = Job<SimResult>;
/// A Monte Carlo over the sensor noise (the library's `monte_carlo`, all cores).
pub type McJob = Job<McStats>;
/// An export: the report layer's `write_run`, the same files as `sinsim run`, with the scenario saved
/// beside them as `scenario.toml`; its result is the message to show.
pub type ExportJob = Job<String>;

impl SimJob {
    /// Starts `scenario` on a worker thread; `repaint` is called when it finishes.
    pub fn start(scenario: Scenario, repaint: impl Fn() + Send + 'static) -> Self {
        Job::stepped("simulation", PROGRESS_FULL, simulation(scenario), repaint)
    }

    /// Starts `scenario` as [`SimJob::start`] does, leaving its points so far in `partial` as it
    /// streams.
    pub fn start_streaming(
        scenario: Scenario,
        partial: Partial,
        repaint: impl Fn() + Send + 'static,
    ) -> Self {
        Job::stepped(
            "simulation",
            PROGRESS_FULL,
            stepped_run(scenario, None, Some(partial)),
            repaint,
        )
    }

    /// Starts the run of `scenario` over `window` only, at full rate (see [`window_of`]).
    pub fn start_window(
        scenario: Scenario,
        window: (f64, f64),
        repaint: impl Fn() + Send + 'static,
    ) -> Self {
        Job::stepped(
            "zoomed-in run",
            PROGRESS_FULL,
            window_of(scenario, window),
            repaint,
        )
    }
}

/// Statistics times of a Monte Carlo of `run`: about [`POINTS`] / 8 of them.
fn mc_every(run: &sinsim::sim::Run) -> u64 {
    (run.update_count() / (POINTS / 8)).max(1)
}

/// `runs` noise draws of `scenario` as a [`Stepper`] of one run a step, for a browser page (one
/// thread, between frames): the library's partials of one run each, merged as they come. The partials'
/// sums are exact, so the statistics are bit for bit those of the library's `monte_carlo` over all the
/// runs at once.
pub fn monte_carlo_steps(scenario: Scenario, runs: u64) -> Stepper<McStats> {
    let mut setup: Option<(f64, u64)> = None;
    let mut merged: Option<McPartial> = None;
    let mut next = 0;
    Box::new(move |cancel: &AtomicBool, done: &AtomicU64| {
        if cancel.load(Ordering::Relaxed) {
            return Some(Err(JobError::Cancelled));
        }
        let (rate, every) = match setup {
            Some(s) => s,
            None => match Simulation::new(&scenario).run() {
                Ok(run) => *setup.insert((run.rate_hz(), mc_every(&run))),
                Err(e) => return Some(Err(JobError::failed(e))),
            },
        };
        let part = match monte_carlo_part(&scenario, rate, runs, next..next + 1, every, &|| {}) {
            Ok(p) => p,
            Err(e) => return Some(Err(JobError::failed(e))),
        };
        match merged.as_mut() {
            None => merged = Some(part),
            Some(m) => {
                if let Err(e) = m.merge(&part) {
                    return Some(Err(JobError::failed(e)));
                }
            }
        }
        next += 1;
        done.store(next, Ordering::Relaxed);
        (next >= runs).then(|| {
            merged
                .take()
                .expect("at least one run")
                .finish()
                .map_err(JobError::failed)
        })
    })
}

impl McJob {
    /// Starts `runs` noise draws of `scenario`, with statistics at about [`POINTS`] / 8 times: on
    /// all cores natively, one run a step in a browser page.
    pub fn start(scenario: Scenario, runs: u64, repaint: impl Fn() + Send + 'static) -> Self {
        if cfg!(target_arch = "wasm32") {
            return Job::stepped(
                "Monte Carlo",
                runs,
                monte_carlo_steps(scenario, runs),
                repaint,
            );
        }
        let work = move |_: &AtomicBool, done: &AtomicU64| {
            let run = Simulation::new(&scenario).run().map_err(JobError::failed)?;
            monte_carlo(&scenario, run.rate_hz(), runs, mc_every(&run), &|| {
                done.fetch_add(1, Ordering::Relaxed);
            })
            .map_err(JobError::failed)
        };
        Job::spawn("Monte Carlo", runs, work, repaint)
    }
}

impl ExportJob {
    /// Starts writing `scenario` (whose file text is `toml`) into `dir`; once the run has succeeded,
    /// the files of `earlier` (an earlier run's, found there) that it did not write are removed.
    pub fn start(
        scenario: Scenario,
        toml: String,
        dir: PathBuf,
        earlier: Vec<String>,
        repaint: impl Fn() + Send + 'static,
    ) -> Self {
        let work = move |cancel: &AtomicBool, done: &AtomicU64| {
            let options = RunOptions {
                figures: true,
                ..RunOptions::default()
            };
            let r = write_run(&scenario, options, &dir, &mut |k, n| {
                done.store(k * PROGRESS_FULL / n.max(1), Ordering::Relaxed);
                !cancel.load(Ordering::Relaxed)
            });
            match r {
                Ok(report) => {
                    let path = report.dir.join("scenario.toml");
                    std::fs::write(&path, toml).map_err(|e| {
                        JobError::Failed(format!("cannot write {}: {e}", path.display()))
                    })?;
                    let stale: Vec<&String> = earlier
                        .iter()
                        .filter(|f| *f != "scenario.toml" && !report.files.contains(f))
                        .collect();
                    for f in &stale {
                        let p = report.dir.join(f);
                        std::fs::remove_file(&p).map_err(|e| {
                            JobError::Failed(format!("cannot remove {}: {e}", p.display()))
                        })?;
                    }
                    Ok(if stale.is_empty() {
                        format!("exported to {}", report.dir.display())
                    } else {
                        format!(
                            "exported to {}; removed the earlier run's {}",
                            report.dir.display(),
                            stale
                                .iter()
                                .map(|s| s.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    })
                }
                Err(ReportError::Cancelled) => Err(JobError::Cancelled),
                Err(e) => Err(JobError::failed(e)),
            }
        };
        Job::spawn("export", PROGRESS_FULL, work, repaint)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Monte Carlo of a browser page, one run a step, gives exactly the statistics of the
    /// library's `monte_carlo` on all cores (the partials' sums are exact, so their merge is too):
    /// the filter's NEES included, on the GNSS/INS example.
    #[test]
    fn the_stepped_monte_carlo_equals_the_parallel_one() {
        let text = include_str!("../../../examples/car-gnss.toml");
        let scenario = Scenario::from_toml_str(text, "car-gnss.toml").unwrap();
        let runs = 3;
        let (cancel, done) = (AtomicBool::new(false), AtomicU64::new(0));
        let mut step = monte_carlo_steps(scenario.clone(), runs);
        let mut steps = 0;
        let stepped = loop {
            steps += 1;
            if let Some(r) = step(&cancel, &done) {
                break r.unwrap();
            }
            assert_eq!(done.load(Ordering::Relaxed), steps, "one run a step");
        };
        assert_eq!(steps, runs);
        let run = Simulation::new(&scenario).run().unwrap();
        let all = monte_carlo(&scenario, run.rate_hz(), runs, mc_every(&run), &|| {}).unwrap();
        assert!(stepped.fusion.is_some());
        assert_eq!(stepped, all);
        // Cancelled, it stops at its next step.
        let mut step = monte_carlo_steps(scenario, runs);
        cancel.store(true, Ordering::Relaxed);
        assert!(matches!(
            step(&cancel, &done),
            Some(Err(JobError::Cancelled))
        ));
    }
}
