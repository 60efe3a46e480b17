//! The paper's Table 2 view: navigation errors at chosen times and at the end of the run, and its rows in
//! the units people read. `sinsim run` prints it and the GUI shows it; both collect it here so that they
//! show the same numbers.

use crate::analysis::errors::NavError;

/// A Table 2 row: label and the value it shows of an error.
pub type Row = (&'static str, fn(&NavError) -> f64);

/// The rows: horizontal position, velocity E/N/U, pitch, roll, heading (heading = −yaw, clockwise).
pub const ROWS: [Row; 7] = [
    ("horizontal position [m]", |e| e.horizontal),
    ("velocity E [m/s]", |e| e.velocity[0]),
    ("velocity N [m/s]", |e| e.velocity[1]),
    ("velocity U [m/s]", |e| e.velocity[2]),
    ("pitch [°]", |e| e.attitude[0].to_degrees()),
    ("roll [°]", |e| e.attitude[1].to_degrees()),
    ("heading [°]", |e| -e.attitude[2].to_degrees()),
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
    /// A table for `times` (ascending, seconds), starting from the error at t = 0, which fills any
    /// requested time at zero.
    pub fn new(times: &[f64], initial: NavError) -> Self {
        let mut at = Vec::with_capacity(times.len());
        if times.first().is_some_and(|t| *t <= 1e-9) {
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
