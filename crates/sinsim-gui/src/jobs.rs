//! Simulation in the background: a scenario runs through the library's streaming pipeline on a worker
//! thread, which keeps a few thousand points of every plotted series and the Table 2 errors, reports its
//! progress and stops when cancelled. The window never waits for it.

use sinsim::analysis::montecarlo::{monte_carlo, McStats};
use sinsim::report::{write_run, ReportError, RunOptions};
use sinsim::scenario::Scenario;
use sinsim::sim::{ErrorTable, Recorder, Simulation};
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

fn push3(s: &mut [Series; 3], t: f64, v: [f64; 3]) {
    for (series, x) in s.iter_mut().zip(v) {
        series.push([t, x]);
    }
}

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
    let updates_every = (every / scenario.nav.config.subsamples as u64).max(1);
    let t0 = run.initial_truth();
    let origin = t0.position();
    let en = |s: &sinsim::TruthState| {
        let [e, n, _] = origin.enu_to(&s.position());
        [e, n]
    };
    let mut r = SimResult {
        samples: n,
        duration_s: run.plan().duration(),
        fused: run.has_fusion().then(|| FusedSeries {
            outages: scenario
                .gnss
                .as_ref()
                .map(|g| g.outages.clone())
                .unwrap_or_default(),
            ..FusedSeries::default()
        }),
        ..SimResult::default()
    };
    let segs = run.plan().segments.clone();
    let kind_of = |i: usize| segs.get(i).map_or(SegmentKind::Static, |s| s.kind);
    r.track.push((kind_of(0), vec![en(&t0)]));
    r.boundaries.push(en(&t0));
    r.boundary_times.push(0.0);
    let mut seg = 0usize;
    let deg = 180.0 / std::f64::consts::PI;
    let mut rec = Recorder::new(&run, &scenario.output.times_s)
        .samples_every(every)
        .updates_every(updates_every)
        .errors_at_rows(true)
        .keep_last(true);
    while let Some(step) = run.next() {
        let step = step.map_err(JobError::failed)?;
        let kept = rec.record(&step);
        if let Some(f) = r.fused.as_mut() {
            f.fixes += u64::from(step.fix().is_some());
            if let (Some(u), Some(e), Some(fu)) = (kept.update, kept.error, step.fused()) {
                let t = u.nav.t;
                let fe = sinsim::NavError::new(&fu.nav, &fu.truth);
                let sg = run.fusion_sigma().expect("a run with fusion");
                f.horizontal.push([t, fe.horizontal]);
                f.horizontal_3s
                    .push([t, 3.0 * sg.position[0].hypot(sg.position[1])]);
                f.vertical.push([t, fe.position[2]]);
                f.vertical_3s.push([t, 3.0 * sg.position[2]]);
                f.yaw.push([t, fe.attitude[2].to_degrees()]);
                f.yaw_3s.push([t, 3.0 * sg.attitude[2].to_degrees()]);
                f.inertial_horizontal.push([t, e.horizontal]);
            }
        }
        let s = &step.sample;
        let t = s.truth.t;
        let p = en(&s.truth);
        while seg + 1 < segs.len() && t > segs[seg].t_end + 1e-9 {
            seg += 1;
            r.track.push((kind_of(seg), vec![p]));
            r.boundaries.push(p);
            r.boundary_times.push(segs[seg].t_start);
        }
        if kept.sample.is_some() {
            r.track.last_mut().expect("one polyline").1.push(p);
            r.height.push([t, s.truth.height]);
            let a = s.truth.attitude;
            push3(
                &mut r.attitude,
                t,
                [a.pitch * deg, a.roll * deg, a.yaw * deg],
            );
            push3(&mut r.velocity, t, s.truth.vel.to_array());
            // The rates of this sample (not the mean since the last kept one), so the noise shows as
            // the sensor makes it.
            let dt = s.imu.dt;
            let rate = |v: [f64; 3], f: f64| v.map(|x| x / dt * f);
            push3(&mut r.gyro_ideal, t, rate(s.imu.dtheta.to_array(), deg));
            push3(
                &mut r.gyro_measured,
                t,
                rate(step.measured.dtheta.to_array(), deg),
            );
            push3(&mut r.accel_ideal, t, rate(s.imu.dvel.to_array(), 1.0));
            push3(
                &mut r.accel_measured,
                t,
                rate(step.measured.dvel.to_array(), 1.0),
            );
            done.store(rec.samples() * PROGRESS_FULL / n, Ordering::Relaxed);
            if cancel.load(Ordering::Relaxed) {
                return Err(JobError::Cancelled);
            }
        }
        if let (Some(_), Some(e)) = (kept.update, kept.error) {
            push3(&mut r.err_attitude, t, e.attitude.map(|x| x * deg));
            push3(&mut r.err_velocity, t, e.velocity);
            push3(&mut r.err_position, t, e.position);
            r.err_horizontal.push([t, e.horizontal]);
        }
    }
    done.store(PROGRESS_FULL, Ordering::Relaxed);
    r.table = Some(rec.finish().table);
    Ok(r)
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
