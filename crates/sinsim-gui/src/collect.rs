//! The plotted points of a run, collected step by step from the library's stream: a fixed thinning for a
//! run of known length, or one that doubles whenever the points reach their bound, for a flight that
//! grows while it is flown (live mode), so that the points, and the work of drawing them, stay bounded
//! however long it flies.

use crate::jobs::{AlignSeries, ErrorCurves, FusedSeries, Series, SimResult, POINTS};
use sinsim::scenario::Scenario;
use sinsim::sim::{Recorder, Run, RunTallies, Step};
use sinsim::{Geodetic, NavError, SegmentKind, TruthState};

/// Builds a [`SimResult`] from a run's steps.
pub struct Collector {
    r: SimResult,
    rec: Recorder,
    origin: Geodetic,
    seg: usize,
    every: u64,
    subsamples: u64,
    /// Whether the thinning doubles when the points reach `2 · POINTS` (a growing flight).
    adaptive: bool,
    /// The run's numbers, tallied at every update as `summary.json`'s (a run of known length with a
    /// filter; the smoother keeps the stored rows and smooths them at the end).
    tallies: Option<RunTallies>,
}

fn push3(s: &mut [Series; 3], t: f64, v: [f64; 3]) {
    for (series, x) in s.iter_mut().zip(v) {
        series.push([t, x]);
    }
}

/// Keeps every other point of `s`, and its last.
fn halve(s: &mut Series) {
    let last = s.last().copied();
    let mut k = 0;
    s.retain(|_| {
        k += 1;
        k % 2 == 1
    });
    if let (Some(l), Some(now)) = (last, s.last()) {
        if *now != l {
            s.push(l);
        }
    }
}

impl Collector {
    /// A collector for `run` of `scenario` that keeps every `every`-th sample; `keep_last` keeps the
    /// run's last sample too (a run of known length: its plots end where it ends). With `every` = 0
    /// the thinning starts at 1 and doubles whenever the points reach their bound (a flight that
    /// grows).
    pub fn new(run: &mut Run, scenario: &Scenario, every: u64, keep_last: bool) -> Self {
        let adaptive = every == 0;
        let every = every.max(1);
        let subsamples = scenario.nav.config.subsamples as u64;
        let t0 = run.initial_truth();
        let origin = t0.position();
        let mut r = SimResult {
            samples: run.sample_count(),
            duration_s: run.plan().duration(),
            fused: run.has_fusion().then(|| FusedSeries {
                outages: scenario
                    .gnss
                    .as_ref()
                    .map(|g| g.outages.clone())
                    .unwrap_or_default(),
                table: run.fusion_state().map(|nav| {
                    let start = NavError::new(&nav, &run.nav_start_truth());
                    sinsim::sim::ErrorTable::new(&scenario.output.times_s, start)
                }),
                ..FusedSeries::default()
            }),
            alignment: run.alignment().map(AlignSeries::of),
            ..SimResult::default()
        };
        let kind = run
            .plan()
            .segments
            .first()
            .map_or(SegmentKind::Static, |s| s.kind);
        let start = Self::en_of(&origin, &t0);
        r.track.push((kind, vec![start]));
        r.boundaries.push(start);
        r.boundary_times.push(0.0);
        let rec = Recorder::new(run, &scenario.output.times_s)
            .samples_every(every)
            .updates_every((every / subsamples).max(1))
            .errors_at_rows(true)
            .keep_last(keep_last);
        Self {
            r,
            rec,
            origin,
            seg: 0,
            every,
            subsamples,
            adaptive,
            tallies: (!adaptive && run.has_fusion()).then(|| {
                let outages = scenario
                    .gnss
                    .as_ref()
                    .map(|g| g.outages.clone())
                    .unwrap_or_default();
                RunTallies::new(run, &outages, scenario.output.every(run.update_rate_hz()))
            }),
        }
    }

    fn en_of(origin: &Geodetic, s: &TruthState) -> [f64; 2] {
        let [e, n, _] = origin.enu_to(&s.position());
        [e, n]
    }

    /// Keeps `planned`, the whole planned track, in the result (see [`SimResult::planned`]).
    pub fn with_planned(mut self, planned: Series) -> Self {
        self.r.planned = planned;
        self
    }

    /// Leaves the tallies and the smoother out (a run kept over a window only: the numbers and the
    /// smoother's curves are the whole run's).
    pub fn without_smoother(mut self) -> Self {
        self.tallies = None;
        self
    }

    /// Samples taken in so far.
    pub fn samples(&self) -> u64 {
        self.rec.samples()
    }

    /// Points kept now in each time series (the work of drawing a frame).
    pub fn points(&self) -> usize {
        self.r.height.len()
    }

    /// Takes in one step of `run`; returns whether its sample was kept.
    pub fn step(&mut self, run: &mut Run, step: &Step) -> bool {
        let deg = 180.0 / std::f64::consts::PI;
        let kept = self.rec.record(step);
        if let Some(t) = self.tallies.as_mut() {
            // The smoother keeps the stored rows only, as `sinsim run`'s does: every epoch it keeps
            // propagates the filter's covariance there, which would move the filter's numbers.
            t.step(run, step, false);
        }
        let r = &mut self.r;
        if let Some(f) = r.fused.as_mut() {
            f.fixes += u64::from(step.fix().is_some());
            let fused = step.fused().map(|fu| NavError::new(&fu.nav, &fu.truth));
            if let Some(fe) = fused {
                f.numbers.end_horizontal_m = Some(fe.horizontal);
                if let Some(t) = f.table.as_mut() {
                    t.record(fe.t, fe);
                    t.last = fe;
                }
            }
            if let (Some(_), Some(e), Some(fe)) = (kept.update, kept.error, fused) {
                let sg = run.fusion_sigma().expect("a run with fusion");
                f.filter.push(&fe, &sg);
                f.inertial_horizontal.push([fe.t, e.horizontal]);
                let deg = 180.0 / std::f64::consts::PI;
                push3(&mut f.err_attitude, fe.t, fe.attitude.map(|x| x * deg));
                push3(&mut f.err_velocity, fe.t, fe.velocity);
                push3(&mut f.err_position, fe.t, fe.position);
            }
        }
        let s = &step.sample;
        let t = s.truth.t;
        r.now = Some(s.truth);
        let p = Self::en_of(&self.origin, &s.truth);
        let segs = &run.plan().segments;
        while self.seg + 1 < segs.len() && t > segs[self.seg].t_end + 1e-9 {
            self.seg += 1;
            r.track.push((segs[self.seg].kind, vec![p]));
            r.boundaries.push(p);
            r.boundary_times.push(segs[self.seg].t_start);
        }
        let sample_kept = kept.sample.is_some();
        if sample_kept {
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
        }
        if let (Some(_), Some(e)) = (kept.update, kept.error) {
            push3(&mut r.err_attitude, t, e.attitude.map(|x| x * deg));
            push3(&mut r.err_velocity, t, e.velocity);
            push3(&mut r.err_position, t, e.position);
            r.err_horizontal.push([t, e.horizontal]);
        }
        if self.adaptive && r.height.len() >= 2 * POINTS as usize {
            self.thin();
        }
        sample_kept
    }

    /// Halves every series and doubles the thinning from now on.
    fn thin(&mut self) {
        let r = &mut self.r;
        for (_, line) in &mut r.track {
            halve(line);
        }
        for s in r.time_series_mut() {
            halve(s);
        }
        self.every *= 2;
        self.rec
            .set_every(self.every, (self.every / self.subsamples).max(1));
    }

    /// The points so far, with the error table so far (a snapshot of a flight still growing).
    pub fn snapshot(&self, run: &Run) -> SimResult {
        let mut r = self.r.clone();
        r.samples = self.rec.samples();
        r.duration_s = run.plan().duration();
        r.table = Some(self.rec.summary().table);
        r
    }

    /// The points of the whole run, with the smoother's (its backward pass runs here) when the run
    /// has one.
    pub fn finish(self, run: &mut Run) -> SimResult {
        let mut r = self.r;
        r.table = Some(self.rec.finish().table);
        if let (Some(t), Some(f)) = (self.tallies, r.fused.as_mut()) {
            let (filter, smoother) = t.finish(run);
            f.numbers.filter = Some(filter);
            if let Some((tally, epochs)) = smoother {
                // The curves at the smoother's rows (those of `smoothed.csv`), thinned to about as
                // many points as the others, with the last.
                let every = (epochs.len() / POINTS as usize).max(1);
                let mut c = ErrorCurves::default();
                for (k, (row, _)) in epochs.iter().enumerate() {
                    if k % every == 0 || k + 1 == epochs.len() {
                        let e = NavError::new(&row.nav, &row.truth);
                        c.push(&e, &sinsim::fusion::sigma_of(&row.p, &row.nav));
                    }
                }
                f.smoothed = Some(c);
                f.numbers.smoother = Some(tally);
            }
        }
        r
    }
}
