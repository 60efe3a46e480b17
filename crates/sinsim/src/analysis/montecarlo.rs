//! Monte Carlo over the sensor noise: N independent runs of the pipeline, in parallel, with per-time mean
//! and standard deviation of every error component.
//!
//! Run i uses the seed `run_seed(scenario seed, i)` (SplitMix64 of the pair), so any run can be repeated
//! alone. Runs are processed in fixed blocks of `BLOCK` consecutive indices; each block's statistics are
//! accumulated in index order and the blocks are merged in index order, so the result is bit-identical
//! whatever the number of threads.

use crate::records::NavError;
use crate::scenario::Scenario;
use crate::sim::{Recorder, SimError, Simulation};
use rayon::prelude::*;

/// Error components tracked: attitude (3, rad), velocity (3, m/s), position (3, m), horizontal (m).
pub const COMPONENTS: usize = 10;

/// Runs per block of the deterministic reduction.
const BLOCK: usize = 8;

/// The seed of run `index` under the scenario seed `seed` (SplitMix64 of seed ⊕ golden·(index + 1)).
pub fn run_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed ^ index.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The tracked components of an error, in the order of [`COMPONENTS`].
pub fn components(e: &NavError) -> [f64; COMPONENTS] {
    e.components()
}

/// Sums for mean and variance at each recorded time (Σx and Σx² relative to the first run's value would be
/// more robust; with errors of similar size across runs plain sums in f64 are ample here).
#[derive(Debug, Clone, PartialEq)]
struct Sums {
    n: u64,
    s1: Vec<[f64; COMPONENTS]>,
    s2: Vec<[f64; COMPONENTS]>,
    /// With fusion: Σx and Σx² of the fused solution's error components at each time.
    f1: Vec<[f64; COMPONENTS]>,
    f2: Vec<[f64; COMPONENTS]>,
    /// With fusion: Σ NEES of the position, velocity and attitude blocks at each time.
    nees: Vec<[f64; 3]>,
    /// With fusion: Σ NIS and the count at each fix index, the fix's time and dimension.
    nis: Vec<NisSum>,
    used: u64,
    rejected: u64,
}

/// The NIS of one fix epoch summed over runs.
#[derive(Debug, Clone, Copy, PartialEq)]
struct NisSum {
    t: f64,
    dof: usize,
    sum: f64,
    n: u64,
}

/// One run's series: times, error components, and with fusion the NEES at the same times, the NIS of
/// every fix, and the filter's counts.
struct RunSeries {
    times: Vec<f64>,
    errors: Vec<[f64; COMPONENTS]>,
    fused: Vec<[f64; COMPONENTS]>,
    nees: Vec<[f64; 3]>,
    nis: Vec<(f64, f64, usize)>,
    used: u64,
    rejected: u64,
}

#[allow(clippy::needless_range_loop)] // the component index c runs over parallel arrays
impl Sums {
    fn new(len: usize) -> Self {
        Self {
            n: 0,
            s1: vec![[0.0; COMPONENTS]; len],
            s2: vec![[0.0; COMPONENTS]; len],
            f1: Vec::new(),
            f2: Vec::new(),
            nees: Vec::new(),
            nis: Vec::new(),
            used: 0,
            rejected: 0,
        }
    }
    /// Adds `x` and its squares into the sums `s1`, `s2` (grown to its length).
    fn add_squares(
        s1: &mut Vec<[f64; COMPONENTS]>,
        s2: &mut Vec<[f64; COMPONENTS]>,
        x: &[[f64; COMPONENTS]],
    ) {
        s1.resize(x.len().max(s1.len()), [0.0; COMPONENTS]);
        s2.resize(x.len().max(s2.len()), [0.0; COMPONENTS]);
        for (k, v) in x.iter().enumerate() {
            for c in 0..COMPONENTS {
                s1[k][c] += v[c];
                s2[k][c] += v[c] * v[c];
            }
        }
    }
    fn add_nis(&mut self, k: usize, t: f64, dof: usize, sum: f64, n: u64) {
        if self.nis.len() <= k {
            self.nis.resize(
                k + 1,
                NisSum {
                    t,
                    dof,
                    sum: 0.0,
                    n: 0,
                },
            );
        }
        self.nis[k].sum += sum;
        self.nis[k].n += n;
    }
    fn add_run(&mut self, r: &RunSeries) {
        self.n += 1;
        Self::add_squares(&mut self.f1, &mut self.f2, &r.fused);
        for (k, x) in r.errors.iter().enumerate() {
            for c in 0..COMPONENTS {
                self.s1[k][c] += x[c];
                self.s2[k][c] += x[c] * x[c];
            }
        }
        if !r.nees.is_empty() {
            self.nees.resize(r.nees.len(), [0.0; 3]);
            for (k, x) in r.nees.iter().enumerate() {
                for b in 0..3 {
                    self.nees[k][b] += x[b];
                }
            }
        }
        for (k, (t, nis, dof)) in r.nis.iter().enumerate() {
            self.add_nis(k, *t, *dof, *nis, 1);
        }
        self.used += r.used;
        self.rejected += r.rejected;
    }
    fn merge(&mut self, o: &Sums) {
        self.n += o.n;
        for (dst, src) in [(&mut self.f1, &o.f1), (&mut self.f2, &o.f2)] {
            dst.resize(src.len().max(dst.len()), [0.0; COMPONENTS]);
            for (a, b) in dst.iter_mut().zip(src) {
                for c in 0..COMPONENTS {
                    a[c] += b[c];
                }
            }
        }
        for k in 0..self.s1.len() {
            for c in 0..COMPONENTS {
                self.s1[k][c] += o.s1[k][c];
                self.s2[k][c] += o.s2[k][c];
            }
        }
        if !o.nees.is_empty() {
            self.nees.resize(o.nees.len(), [0.0; 3]);
            for (k, x) in o.nees.iter().enumerate() {
                for b in 0..3 {
                    self.nees[k][b] += x[b];
                }
            }
        }
        for (k, x) in o.nis.iter().enumerate() {
            self.add_nis(k, x.t, x.dof, x.sum, x.n);
        }
        self.used += o.used;
        self.rejected += o.rejected;
    }
}

/// One value of every component at each time.
type Series = Vec<[f64; COMPONENTS]>;

/// Mean and standard deviation (with N − 1) from Σx and Σx² over `n` runs.
fn mean_std(s1: &[[f64; COMPONENTS]], s2: &[[f64; COMPONENTS]], n: f64) -> (Series, Series) {
    let mean: Vec<[f64; COMPONENTS]> = s1.iter().map(|s| s.map(|x| x / n)).collect();
    let std = s2
        .iter()
        .zip(&mean)
        .map(|(s2, m)| {
            std::array::from_fn(|c| ((s2[c] - n * m[c] * m[c]) / (n - 1.0)).max(0.0).sqrt())
        })
        .collect();
    (mean, std)
}

/// Per-time statistics of a Monte Carlo run.
#[derive(Debug, Clone, PartialEq)]
pub struct McStats {
    /// Number of runs.
    pub runs: u64,
    /// Times [s] of the statistics (every `every` navigation updates, plus t = 0).
    pub times: Vec<f64>,
    /// Mean of each component at each time.
    pub mean: Vec<[f64; COMPONENTS]>,
    /// Standard deviation (with N − 1) of each component at each time.
    pub std: Vec<[f64; COMPONENTS]>,
    /// With `[fusion]`: the filter's consistency over the runs.
    pub fusion: Option<Consistency>,
}

/// The filter's consistency over the Monte Carlo runs: the NEES of its position, velocity and attitude
/// blocks averaged over the runs at each statistics time, and the NIS averaged at each fix epoch. When the
/// covariance is honest the run average of N draws of χ²(m) is χ²(N·m)/N distributed (Bar-Shalom, Li,
/// Kirubarajan, *Estimation with Applications to Tracking and Navigation*, §5.4.2).
#[derive(Debug, Clone, PartialEq)]
pub struct Consistency {
    /// Mean NEES [position, velocity, attitude] at each of [`McStats::times`] (3 degrees of freedom each).
    pub nees: Vec<[f64; 3]>,
    /// Mean of the fused solution's error components at each of [`McStats::times`].
    pub fused_mean: Vec<[f64; COMPONENTS]>,
    /// Their standard deviation (with N − 1).
    pub fused_std: Vec<[f64; COMPONENTS]>,
    /// (fix time [s], mean NIS, measurement dimension, runs) at each fix epoch.
    pub nis: Vec<(f64, f64, usize, u64)>,
    /// Fixes used by the filter over all runs.
    pub used: u64,
    /// Fixes rejected by its innovation gate over all runs.
    pub rejected: u64,
}

impl Consistency {
    /// The two-sided band that holds the mean of `runs` draws of χ²(`dof`) with probability `p`:
    /// the χ²(runs·dof) quantiles of (1 ∓ p)/2, divided by `runs`.
    pub fn band(runs: u64, dof: usize, p: f64) -> (f64, f64) {
        use statrs::distribution::{ChiSquared, ContinuousCDF};
        let k = (runs as f64) * dof as f64;
        let chi = ChiSquared::new(k).expect("dof > 0");
        (
            chi.inverse_cdf((1.0 - p) / 2.0) / runs as f64,
            chi.inverse_cdf((1.0 + p) / 2.0) / runs as f64,
        )
    }
    /// The band of probability `p` of each fix epoch's mean NIS ([`Consistency::nis`] order). Epochs
    /// share their (runs, dimension) nearly always, so each distinct pair's quantiles are computed once.
    pub fn nis_bands(&self, p: f64) -> Vec<(f64, f64)> {
        let mut known: Vec<((u64, usize), (f64, f64))> = Vec::new();
        self.nis
            .iter()
            .map(
                |&(_, _, dof, n)| match known.iter().find(|(k, _)| *k == (n, dof)) {
                    Some((_, band)) => *band,
                    None => {
                        let band = Self::band(n, dof, p);
                        known.push(((n, dof), band));
                        band
                    }
                },
            )
            .collect()
    }
}

/// One run's error series at every `every`-th update (and where navigation starts).
fn one_run(
    scenario: &Scenario,
    rate_hz: f64,
    seed: u64,
    every: u64,
) -> Result<RunSeries, SimError> {
    let mut run = Simulation::new(scenario)
        .rate_hz(rate_hz)
        .seed(seed)
        .run()?;
    let fusion = run.has_fusion();
    let mut out = RunSeries {
        times: vec![run.initial_error().t],
        errors: vec![run.initial_error().components()],
        fused: Vec::new(),
        nees: Vec::new(),
        nis: Vec::new(),
        used: 0,
        rejected: 0,
    };
    if fusion {
        let start = run.fusion_state().expect("has fusion");
        let e = NavError::new(&start, &run.nav_start_truth());
        out.fused.push(e.components());
        out.nees.push(run.fusion_nees(&e).expect("has fusion"));
    }
    let mut rec = Recorder::new(&run, &[])
        .samples_every(u64::MAX)
        .updates_every(every)
        .errors_at_rows(true);
    while let Some(step) = run.next() {
        let step = step?;
        if let Some(e) = rec.record(&step).error {
            out.times.push(e.t);
            out.errors.push(e.components());
            if let Some(f) = step.fused() {
                let fe = NavError::new(&f.nav, &f.truth);
                out.fused.push(fe.components());
                out.nees.push(run.fusion_nees(&fe).expect("has fusion"));
            }
        }
        if fusion {
            if let Some(n) = run.fusion_take_nis() {
                out.nis.push(n);
            }
        }
    }
    if let Some(s) = run.fusion_stats() {
        (out.used, out.rejected) = (s.used, s.rejected);
    }
    Ok(out)
}

/// Runs `runs` noise draws of `scenario` in parallel and returns their statistics at every `every`-th
/// navigation update. `progress` is called (from any thread) after each finished run.
#[allow(clippy::needless_range_loop)]
pub fn monte_carlo(
    scenario: &Scenario,
    rate_hz: f64,
    runs: u64,
    every: u64,
    progress: &(dyn Fn() + Sync),
) -> Result<McStats, SimError> {
    assert!(runs >= 2 && every >= 1);
    let per_run = scenario.plan()?.duration() * rate_hz;
    if runs as f64 * per_run > crate::sim::MAX_MONTE_CARLO_SAMPLES {
        return Err(SimError::TooMuchWork {
            origin: scenario.origin.clone(),
            samples: runs as f64 * per_run,
            allowed: crate::sim::MAX_MONTE_CARLO_SAMPLES,
        });
    }
    // Blocks are run a wave at a time and merged in block order as each wave ends, so memory holds one
    // wave's sums (not every block's to the end), and the result is the same whatever the thread count.
    let n_blocks = runs.div_ceil(BLOCK as u64);
    let wave = (4 * rayon::current_num_threads()).max(1) as u64;
    let mut times = Vec::new();
    let mut total: Option<Sums> = None;
    for first in (0..n_blocks).step_by(wave as usize) {
        let blocks: Vec<u64> = (first..(first + wave).min(n_blocks)).collect();
        let partial: Vec<Result<(Vec<f64>, Sums), SimError>> = blocks
            .par_iter()
            .map(|&b| {
                let mut sums: Option<Sums> = None;
                let mut t = Vec::new();
                for i in b * BLOCK as u64..((b + 1) * BLOCK as u64).min(runs) {
                    let series = one_run(scenario, rate_hz, run_seed(scenario.seed, i), every)?;
                    let s = sums.get_or_insert_with(|| Sums::new(series.errors.len()));
                    s.add_run(&series);
                    t = series.times;
                    progress();
                }
                Ok((t, sums.expect("a block has at least one run")))
            })
            .collect();
        for r in partial {
            let (t, s) = r?;
            times = t;
            match total.as_mut() {
                None => total = Some(s),
                Some(tot) => tot.merge(&s),
            }
        }
    }
    let tot = total.expect("at least one block");
    let n = tot.n as f64;
    let (mean, std) = mean_std(&tot.s1, &tot.s2, n);
    let (fused_mean, fused_std) = mean_std(&tot.f1, &tot.f2, n);
    let fusion = scenario.fusion.is_some().then(|| Consistency {
        fused_mean,
        fused_std,
        nees: tot.nees.iter().map(|x| x.map(|v| v / n)).collect(),
        nis: tot
            .nis
            .iter()
            .map(|x| (x.t, x.sum / x.n as f64, x.dof, x.n))
            .collect(),
        used: tot.used,
        rejected: tot.rejected,
    });
    Ok(McStats {
        runs: tot.n,
        times,
        mean,
        std,
        fusion,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_differ_and_repeat() {
        assert_eq!(run_seed(1, 5), run_seed(1, 5));
        assert_ne!(run_seed(1, 5), run_seed(1, 6));
        assert_ne!(run_seed(1, 5), run_seed(2, 5));
    }
}
