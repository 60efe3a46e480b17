//! Simulation in the background: a scenario runs through the library's streaming pipeline on a worker
//! thread, which keeps a few thousand points of every plotted series and the Table 2 errors, reports its
//! progress and stops when cancelled. The window never waits for it.

use crate::collect::Collector;
use sinsim::analysis::montecarlo::{monte_carlo, McStats};
use sinsim::report::{write_run, ReportError, RunOptions};
use sinsim::scenario::Scenario;
use sinsim::sim::{ErrorTable, Simulation};
use sinsim::SegmentKind;
use std::fmt;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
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
}

/// The filter's errors and 3σ over time, and the outages (the GNSS/INS tab).
#[derive(Debug, Clone, Default)]
pub struct FusedSeries {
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
    /// The pure inertial solution's horizontal error, for comparison [m].
    pub inertial_horizontal: Series,
    /// GNSS outages [s].
    pub outages: Vec<[f64; 2]>,
    /// Fixes the receiver produced.
    pub fixes: u64,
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

/// Runs `scenario` to the end (or until `cancel`), reporting the fraction done in `done` (in units of
/// [`PROGRESS_FULL`]).
pub fn simulate(
    scenario: &Scenario,
    cancel: &AtomicBool,
    done: &AtomicU64,
) -> Result<SimResult, JobError> {
    let mut run = Simulation::new(scenario).run().map_err(JobError::failed)?;
    let n = run.sample_count();
    let every = (n / POINTS).max(1);
    let mut c = Collector::new(&run, scenario, every, true);
    while let Some(step) = run.next() {
        let step = step.map_err(JobError::failed)?;
        if c.step(&mut run, &step) {
            done.store(c.samples() * PROGRESS_FULL / n, Ordering::Relaxed);
            if cancel.load(Ordering::Relaxed) {
                return Err(JobError::Cancelled);
            }
        }
    }
    done.store(PROGRESS_FULL, Ordering::Relaxed);
    Ok(c.finish())
}

/// Work on a worker thread: its progress (a counter out of a total), a request to stop, and the result.
pub struct Job<T> {
    handle: Option<JoinHandle<Result<T, JobError>>>,
    done: Arc<AtomicU64>,
    cancel: Arc<AtomicBool>,
    total: u64,
    what: &'static str,
}

impl<T: Send + 'static> Job<T> {
    /// Runs `work(cancel, done)` on a new thread (it counts `done` up to `total` and stops when `cancel`
    /// is set); `repaint` is called when it finishes. `what` names the work in messages.
    fn spawn(
        what: &'static str,
        total: u64,
        work: impl FnOnce(&AtomicBool, &AtomicU64) -> Result<T, JobError> + Send + 'static,
        repaint: impl Fn() + Send + 'static,
    ) -> Self {
        let cancel = Arc::new(AtomicBool::new(false));
        let done = Arc::new(AtomicU64::new(0));
        let (c, d) = (cancel.clone(), done.clone());
        let handle = std::thread::spawn(move || {
            let r = work(&c, &d);
            repaint();
            r
        });
        Self {
            handle: Some(handle),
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

    /// Whether the worker has finished.
    pub fn is_finished(&self) -> bool {
        self.handle.as_ref().is_none_or(JoinHandle::is_finished)
    }

    /// Waits for the worker and returns its result; a panic in it becomes an error naming the work.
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
        Job::spawn(
            "simulation",
            PROGRESS_FULL,
            move |cancel, done| simulate(&scenario, cancel, done),
            repaint,
        )
    }
}

impl McJob {
    /// Starts `runs` noise draws of `scenario`, with statistics at about [`POINTS`] / 8 times.
    pub fn start(scenario: Scenario, runs: u64, repaint: impl Fn() + Send + 'static) -> Self {
        let work = move |_: &AtomicBool, done: &AtomicU64| {
            let run = Simulation::new(&scenario).run().map_err(JobError::failed)?;
            let every = (run.update_count() / (POINTS / 8)).max(1);
            monte_carlo(&scenario, run.rate_hz(), runs, every, &|| {
                done.fetch_add(1, Ordering::Relaxed);
            })
            .map_err(JobError::failed)
        };
        Job::spawn("Monte Carlo", runs, work, repaint)
    }
}

impl ExportJob {
    /// Starts writing `scenario` (whose file text is `toml`) into `dir`.
    pub fn start(
        scenario: Scenario,
        toml: String,
        dir: PathBuf,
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
                    std::fs::write(&path, toml)
                        .map_err(|e| {
                            JobError::Failed(format!("cannot write {}: {e}", path.display()))
                        })
                        .map(|()| format!("exported to {}", report.dir.display()))
                }
                Err(ReportError::Cancelled) => Err(JobError::Cancelled),
                Err(e) => Err(JobError::failed(e)),
            }
        };
        Job::spawn("export", PROGRESS_FULL, work, repaint)
    }
}
