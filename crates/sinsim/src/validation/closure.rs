//! Closure on exact data: a scenario navigated from its own ideal increments, so that every difference from
//! the truth is the navigation algorithm's own error.

use crate::records::NavError;
use crate::scenario::Scenario;
use crate::sim::{Recorder, SimError, Simulation};

/// The largest errors over a run and the final error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closure {
    /// Largest horizontal position error [m].
    pub horizontal: f64,
    /// Largest |vertical| position error [m].
    pub vertical: f64,
    /// Largest |δv| [m/s].
    pub velocity: f64,
    /// Largest misalignment component |φ| [arcsec].
    pub attitude_arcsec: f64,
    /// The error at the last update.
    pub last: NavError,
    /// Duration [s].
    pub duration_s: f64,
}

/// Runs `scenario` at `rate_hz` — with its sensor errors, or with an ideal IMU when `ideal` — and
/// returns the largest errors. With an ideal IMU the navigator starts from the truth at t = 0 even when
/// the scenario has an `[alignment]`: the closure measures the navigator, not an alignment (whose
/// Kalman filter takes a heaving base for one at rest).
pub fn closure(scenario: &Scenario, rate_hz: f64, ideal: bool) -> Result<Closure, SimError> {
    let without_alignment;
    let scenario = if ideal && scenario.alignment.is_some() {
        without_alignment = Scenario {
            alignment: None,
            ..scenario.clone()
        };
        &without_alignment
    } else {
        scenario
    };
    let run = Simulation::new(scenario)
        .rate_hz(rate_hz)
        .ideal_imu(ideal)
        .run()?;
    let mut c = Closure {
        horizontal: 0.0,
        velocity: 0.0,
        attitude_arcsec: 0.0,
        vertical: 0.0,
        last: run.initial_error(),
        duration_s: run.plan().duration(),
    };
    let mut rec = Recorder::new(&run, &[])
        .samples_every(u64::MAX)
        .errors_at_rows(true);
    for step in run {
        if let Some(e) = rec.record(&step?).error {
            c.horizontal = c.horizontal.max(e.horizontal);
            c.vertical = c.vertical.max(e.position[2].abs());
            c.velocity = c.velocity.max(
                (e.velocity[0].powi(2) + e.velocity[1].powi(2) + e.velocity[2].powi(2)).sqrt(),
            );
            let phi = e.misalignment.iter().map(|x| x.abs()).fold(0.0, f64::max);
            c.attitude_arcsec = c.attitude_arcsec.max(phi.to_degrees() * 3600.0);
            c.last = e;
        }
    }
    Ok(c)
}
