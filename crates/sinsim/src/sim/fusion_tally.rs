//! What a run's fused (or smoothed) solution amounts to: RMS errors while GNSS is available and inside
//! outages, and each outage's drift beside the filter's own σ at its end.

use crate::records::NavError;

/// Sums of squared errors over a set of epochs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RmsSums {
    /// Epochs summed.
    pub n: u64,
    horizontal2: f64,
    vertical2: f64,
    velocity2: [f64; 3],
    attitude2: [f64; 3],
}

/// RMS errors over a set of epochs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rms {
    /// Epochs.
    pub epochs: u64,
    /// Horizontal position [m].
    pub horizontal_m: f64,
    /// Vertical position [m].
    pub vertical_m: f64,
    /// Velocity [E, N, U] [m/s].
    pub velocity_mps: [f64; 3],
    /// Euler angles [pitch, roll, yaw] [rad].
    pub attitude: [f64; 3],
}

impl RmsSums {
    fn add(&mut self, e: &NavError) {
        self.n += 1;
        self.horizontal2 += e.horizontal * e.horizontal;
        self.vertical2 += e.position[2] * e.position[2];
        for i in 0..3 {
            self.velocity2[i] += e.velocity[i] * e.velocity[i];
            self.attitude2[i] += e.attitude[i] * e.attitude[i];
        }
    }

    /// The RMS values, `None` over no epochs.
    pub fn rms(&self) -> Option<Rms> {
        (self.n > 0).then(|| {
            let n = self.n as f64;
            Rms {
                epochs: self.n,
                horizontal_m: (self.horizontal2 / n).sqrt(),
                vertical_m: (self.vertical2 / n).sqrt(),
                velocity_mps: self.velocity2.map(|x| (x / n).sqrt()),
                attitude: self.attitude2.map(|x| (x / n).sqrt()),
            }
        })
    }
}

/// The drift over one outage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutageDrift {
    /// Start of the outage [s].
    pub start_s: f64,
    /// End of the outage [s].
    pub end_s: f64,
    /// The largest horizontal error inside it [m].
    pub max_horizontal_m: f64,
    /// When it occurred [s].
    pub t_max_s: f64,
    /// The largest vertical error inside it (magnitude) [m].
    pub max_vertical_m: f64,
    /// The horizontal error at the last epoch inside the outage [m].
    pub end_horizontal_m: f64,
    /// The filter's horizontal 1σ (√(σ_E² + σ_N²)) there [m].
    pub end_sigma_horizontal_m: f64,
}

/// Collects [`Rms`] and [`OutageDrift`]s over a run's epochs.
#[derive(Debug, Clone, PartialEq)]
pub struct FusionTally {
    outages: Vec<[f64; 2]>,
    /// Epochs with GNSS available (outside every outage).
    pub with_gnss: RmsSums,
    /// Epochs inside outages.
    pub in_outages: RmsSums,
    /// One per outage that the run reached.
    pub drifts: Vec<OutageDrift>,
}

impl FusionTally {
    /// A tally for the outage windows `outages`.
    pub fn new(outages: &[[f64; 2]]) -> Self {
        Self {
            outages: outages.to_vec(),
            with_gnss: RmsSums::default(),
            in_outages: RmsSums::default(),
            drifts: Vec::new(),
        }
    }

    /// The outage `t` falls strictly inside, if any.
    fn outage(&self, t: f64) -> Option<usize> {
        self.outages.iter().position(|[a, b]| t > *a && t < *b)
    }

    /// Whether the epoch at `t` is the last inside an outage when epochs are `step` apart: the caller
    /// passes the σ there to [`FusionTally::record`].
    pub fn wants_sigma(&self, t: f64, step: f64) -> bool {
        self.outage(t)
            .is_some_and(|i| t + step >= self.outages[i][1] - 1e-9)
    }

    /// Takes in the error at one epoch, with the horizontal σ where [`FusionTally::wants_sigma`] asked.
    pub fn record(&mut self, e: &NavError, sigma_horizontal: Option<f64>) {
        match self.outage(e.t) {
            None => self.with_gnss.add(e),
            Some(i) => {
                self.in_outages.add(e);
                let [start_s, end_s] = self.outages[i];
                if self.drifts.last().is_none_or(|d| d.start_s != start_s) {
                    self.drifts.push(OutageDrift {
                        start_s,
                        end_s,
                        max_horizontal_m: 0.0,
                        t_max_s: e.t,
                        max_vertical_m: 0.0,
                        end_horizontal_m: f64::NAN,
                        end_sigma_horizontal_m: f64::NAN,
                    });
                }
                let d = self.drifts.last_mut().expect("pushed");
                if e.horizontal >= d.max_horizontal_m {
                    d.max_horizontal_m = e.horizontal;
                    d.t_max_s = e.t;
                }
                d.max_vertical_m = d.max_vertical_m.max(e.position[2].abs());
                d.end_horizontal_m = e.horizontal;
                if let Some(s) = sigma_horizontal {
                    d.end_sigma_horizontal_m = s;
                }
            }
        }
    }
}

/// The filter's and the smoother's error tallies of one run, kept as `summary.json` keeps them: the
/// filter's at every update, the smoother's at the stored rows (the start and every `row_every`-th
/// update). A window or a program that plots thinned points takes its numbers from here, so they do
/// not depend on what is plotted; it may have the smoother keep other epochs too (its plotted ones),
/// which do not count in the numbers.
#[derive(Debug, Clone)]
pub struct RunTallies {
    filter: FusionTally,
    update_dt: f64,
    row_every: u64,
    k_update: u64,
    /// For each epoch the smoother keeps, in order: whether it is a stored row.
    stored: Vec<bool>,
}

/// A smoothed epoch and whether it is a stored row (else an epoch kept only for the caller).
pub type SmoothedEpoch = (crate::fusion::SmoothedRow, bool);

/// What [`RunTallies::finish`] gives: the filter's tally, and with a smoother its tally (over the
/// stored rows) and every epoch it kept.
pub type FinishedTallies = (FusionTally, Option<(FusionTally, Vec<SmoothedEpoch>)>);

impl RunTallies {
    /// Tallies for `run` (which has a filter) with GNSS outages `outages`, whose stored rows are
    /// every `row_every`-th update (`[output]`'s thinning); the smoother keeps the row at the start.
    pub fn new(run: &mut super::Run, outages: &[[f64; 2]], row_every: u64) -> Self {
        run.fusion_mark_output(run.nav_start_truth());
        Self {
            filter: FusionTally::new(outages),
            update_dt: 1.0 / run.update_rate_hz(),
            row_every: row_every.max(1),
            k_update: 0,
            stored: vec![true],
        }
    }

    /// Takes in one step; returns whether its update is a stored row (the smoother keeps it). With
    /// `keep`, the smoother keeps the step's update even when it is not one (an epoch to plot).
    pub fn step(&mut self, run: &mut super::Run, step: &super::Step, keep: bool) -> bool {
        if step.update.is_some() {
            self.k_update += 1;
        }
        let Some(f) = step.fused() else {
            return false;
        };
        let e = NavError::new(&f.nav, &f.truth);
        let sigma = self.filter.wants_sigma(f.nav.t, self.update_dt).then(|| {
            let s = run.fusion_sigma().expect("a run with a filter");
            s.horizontal()
        });
        self.filter.record(&e, sigma);
        let stored = step.update.is_some() && self.k_update.is_multiple_of(self.row_every);
        if stored || (keep && step.update.is_some()) {
            run.fusion_mark_output(f.truth);
            if run.has_smoother() {
                self.stored.push(stored);
            }
        }
        stored
    }

    /// The filter's tally and, when the run has a smoother, the smoother's over the stored rows with
    /// every epoch it kept (its backward pass runs here).
    pub fn finish(mut self, run: &mut super::Run) -> FinishedTallies {
        // A run that ends inside an outage: its last epoch is the outage's last, and the σ there is
        // the filter's final one (the tally asks for it only before an outage's end).
        if let Some(d) = self.filter.drifts.last_mut() {
            if d.end_sigma_horizontal_m.is_nan() {
                let sigma = run.fusion_sigma().expect("a run with a filter");
                d.end_sigma_horizontal_m = sigma.horizontal();
            }
        }
        let rows = run.fusion_smooth();
        if rows.is_empty() {
            return (self.filter, None);
        }
        debug_assert_eq!(rows.len(), self.stored.len(), "one flag per kept epoch");
        let mut smoother = FusionTally::new(&self.filter.outages);
        for (r, _) in rows.iter().zip(&self.stored).filter(|(_, s)| **s) {
            let e = NavError::new(&r.nav, &r.truth);
            let sigma = crate::fusion::sigma_of(&r.p, &r.nav);
            smoother.record(&e, Some(sigma.horizontal()));
        }
        let epochs = rows.into_iter().zip(self.stored).collect();
        (self.filter, Some((smoother, epochs)))
    }
}
