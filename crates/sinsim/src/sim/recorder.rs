//! What a run keeps of its stream: the thinned rows of the stored series, the errors at the requested
//! times (the paper's Table 2) and at the end, and the run's extremes. Every caller that stores or shows
//! a run (files, figures, the GUI, the Monte Carlo) thins through this one counter, so they keep the same
//! rows.

use super::{Run, Step, Update};
use crate::frames::BodyVec;
use crate::records::{ImuIncrement, NavError, TruthState};

/// A Table 2 row: label and the value it shows of an error.
pub type TableRow = (&'static str, fn(&NavError) -> f64);

/// The rows: horizontal position, velocity E/N/U, pitch, roll, heading (heading = −yaw, clockwise).
pub const TABLE_ROWS: [TableRow; 7] = [
    ("horizontal position [m]", |e| e.horizontal),
    ("velocity E [m/s]", |e| e.velocity[0]),
    ("velocity N [m/s]", |e| e.velocity[1]),
    ("velocity U [m/s]", |e| e.velocity[2]),
    ("pitch [°]", |e| e.attitude[0].to_degrees()),
    ("roll [°]", |e| e.attitude[1].to_degrees()),
    // Heading clockwise from north, as the paper's Table 2: the opposite sign of `att_yaw_deg`.
    ("heading [°] (cw, −att_yaw)", |e| {
        -e.attitude[2].to_degrees()
    }),
];

/// Collects the errors at the first navigation update at or after each requested time, and the last.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorTable {
    times: Vec<f64>,
    /// The error at each requested time reached so far.
    pub at: Vec<NavError>,
    /// The error at the last update seen (the initial error before any).
    pub last: NavError,
}

impl ErrorTable {
    /// A table for `times` (ascending, seconds), starting from the error where navigation starts
    /// (`initial.t`), which fills a requested time there.
    pub fn new(times: &[f64], initial: NavError) -> Self {
        let mut at = Vec::with_capacity(times.len());
        if times.first().is_some_and(|t| *t <= initial.t + 1e-9) {
            at.push(initial);
        }
        Self {
            times: times.to_vec(),
            at,
            last: initial,
        }
    }

    /// Whether an update at `t` fills a requested time (so its error must be computed).
    pub fn due(&self, t: f64) -> bool {
        self.at.len() < self.times.len() && t >= self.times[self.at.len()] - 1e-9
    }

    /// Records the error of an update at `t` for every requested time it fills.
    pub fn record(&mut self, t: f64, error: NavError) {
        while self.due(t) {
            self.at.push(error);
        }
    }

    /// The requested times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }
}

/// Increments summed over the samples since the last kept row: the exact increment over their union,
/// so a thinned IMU series is still an increment series at the lower rate.
#[derive(Debug, Clone, Copy, Default)]
struct ImuSum {
    t: f64,
    dt: f64,
    dtheta: [f64; 3],
    dvel: [f64; 3],
}

impl ImuSum {
    fn add(&mut self, s: &ImuIncrement) {
        self.t = s.t;
        self.dt += s.dt;
        let (w, v) = (s.dtheta.to_array(), s.dvel.to_array());
        for a in 0..3 {
            self.dtheta[a] += w[a];
            self.dvel[a] += v[a];
        }
    }

    fn take(&mut self) -> ImuIncrement {
        let s = std::mem::take(self);
        ImuIncrement {
            t: s.t,
            dt: s.dt,
            dtheta: BodyVec::from_array(s.dtheta),
            dvel: BodyVec::from_array(s.dvel),
        }
    }
}

/// What one step contributes to the kept series.
#[derive(Debug, Clone, Copy)]
pub struct Record {
    /// When this sample is a kept row: the ideal and the measured increments summed since the last
    /// kept row.
    pub sample: Option<(ImuIncrement, ImuIncrement)>,
    /// When this step's update is a kept row: the update.
    pub update: Option<Update>,
    /// The error of this step's update, when the recorder computed it (a kept row with errors, or a
    /// requested time). Use it rather than computing it again.
    pub error: Option<NavError>,
}

/// The run as a whole, when it has ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// The errors at the requested times and at the last update.
    pub table: ErrorTable,
    /// The truth at the end.
    pub last_truth: TruthState,
    /// Samples seen.
    pub samples: u64,
    /// Updates seen.
    pub updates: u64,
    /// Largest speed [m/s].
    pub max_speed: f64,
    /// Lowest and highest height [m].
    pub height_range: [f64; 2],
}

/// Thins a run's stream into kept rows and collects its error table; see the module documentation.
#[derive(Debug, Clone)]
pub struct Recorder {
    sample_every: u64,
    update_every: u64,
    errors_at_rows: bool,
    keep_last: bool,
    sample_count: u64,
    k_sample: u64,
    k_update: u64,
    sums: (ImuSum, ImuSum),
    table: ErrorTable,
    last_update: Option<Update>,
    last_truth: TruthState,
    max_speed: f64,
    height_range: [f64; 2],
}

impl Recorder {
    /// A recorder for `run` that keeps every sample and every update as a row, tabulates the errors at
    /// `times` (ascending, seconds) and computes no other error.
    pub fn new(run: &Run, times: &[f64]) -> Self {
        let t0 = run.initial_truth();
        Self {
            sample_every: 1,
            update_every: 1,
            errors_at_rows: false,
            keep_last: false,
            sample_count: run.sample_count(),
            k_sample: 0,
            k_update: 0,
            sums: Default::default(),
            table: ErrorTable::new(times, run.initial_error()),
            last_update: None,
            last_truth: t0,
            max_speed: t0.vel.norm(),
            height_range: [t0.height, t0.height],
        }
    }

    /// Keeps every `n`-th sample as a row (`u64::MAX`: none).
    pub fn samples_every(mut self, n: u64) -> Self {
        self.sample_every = n.max(1);
        self
    }

    /// Keeps every `n`-th update as a row (`u64::MAX`: none).
    pub fn updates_every(mut self, n: u64) -> Self {
        self.update_every = n.max(1);
        self
    }

    /// Computes the error of every kept update row.
    pub fn errors_at_rows(mut self, yes: bool) -> Self {
        self.errors_at_rows = yes;
        self
    }

    /// Keeps the last sample as a row too (plots end where the run ends).
    pub fn keep_last(mut self, yes: bool) -> Self {
        self.keep_last = yes;
        self
    }

    /// Samples seen so far.
    pub fn samples(&self) -> u64 {
        self.k_sample
    }

    /// Takes in one step and says what of it is kept.
    pub fn record(&mut self, step: &Step) -> Record {
        let s = &step.sample;
        self.k_sample += 1;
        self.sums.0.add(&s.imu);
        self.sums.1.add(&step.measured);
        let last = self.keep_last && self.k_sample == self.sample_count;
        let sample = (self.k_sample.is_multiple_of(self.sample_every) || last)
            .then(|| (self.sums.0.take(), self.sums.1.take()));
        let mut rec = Record {
            sample,
            update: None,
            error: None,
        };
        if let Some(u) = &step.update {
            self.k_update += 1;
            let row = self.k_update.is_multiple_of(self.update_every);
            if row {
                rec.update = Some(*u);
            }
            if (row && self.errors_at_rows) || self.table.due(u.nav.t) {
                let e = u.error();
                self.table.record(u.nav.t, e);
                rec.error = Some(e);
            }
            self.last_update = Some(*u);
        }
        self.max_speed = self.max_speed.max(s.truth.vel.norm());
        self.height_range = [
            self.height_range[0].min(s.truth.height),
            self.height_range[1].max(s.truth.height),
        ];
        self.last_truth = s.truth;
        rec
    }

    /// Keeps every `samples`-th sample and every `updates`-th update from now on: a run that grows
    /// while it streams (the window's live mode) thins ever more, so that what it keeps stays bounded.
    pub fn set_every(&mut self, samples: u64, updates: u64) {
        self.sample_every = samples.max(1);
        self.update_every = updates.max(1);
    }

    /// The run so far as [`Recorder::finish`] would give it now.
    pub fn summary(&self) -> RunSummary {
        let mut table = self.table.clone();
        if let Some(u) = self.last_update {
            table.last = u.error();
        }
        RunSummary {
            table,
            last_truth: self.last_truth,
            samples: self.k_sample,
            updates: self.k_update,
            max_speed: self.max_speed,
            height_range: self.height_range,
        }
    }

    /// The run as a whole: the error table with the last update's error, and the extremes.
    pub fn finish(self) -> RunSummary {
        self.summary()
    }
}
