//! Monte Carlo over the sensor noise: N independent runs of the pipeline, in parallel, with per-time mean
//! and standard deviation of every error component.
//!
//! Run i uses the seed `run_seed(scenario seed, i)` (SplitMix64 of the pair), so any run can be repeated
//! alone. Runs are processed in fixed blocks of `BLOCK` consecutive indices; each block's statistics are
//! accumulated in index order and the blocks are merged in index order, so the result is bit-identical
//! whatever the number of threads.

use super::exact::ExactSum;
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

/// Exact sums of one component set at each recorded time.
type Cells<const K: usize> = Vec<[ExactSum; K]>;

/// Adds `x` to the cells `sums` (grown to its length), and with `squares` its squares to those.
fn add_cells<const K: usize>(sums: &mut Cells<K>, x: &[[f64; K]], square: bool) {
    if sums.len() < x.len() {
        sums.resize_with(x.len(), || std::array::from_fn(|_| ExactSum::default()));
    }
    for (cell, v) in sums.iter_mut().zip(x) {
        for c in 0..K {
            cell[c].add(if square { v[c] * v[c] } else { v[c] });
        }
    }
}

/// Merges the cells `src` into `dst` (grown to its length).
fn merge_cells<const K: usize>(dst: &mut Cells<K>, src: &Cells<K>) {
    if dst.len() < src.len() {
        dst.resize_with(src.len(), || std::array::from_fn(|_| ExactSum::default()));
    }
    for (a, b) in dst.iter_mut().zip(src) {
        for c in 0..K {
            a[c].merge(&b[c]);
        }
    }
}

/// The Monte Carlo's statistics before they are divided out: exact Σx and Σx² at each recorded time
/// (and with fusion, of the fused errors, the NEES and the NIS), with the counts. Being exact, sums of
/// any subsets of the runs merge into the same numbers in any order, so a Monte Carlo split into shards
/// (threads, batch jobs, Dask tasks) gives the single-process result bit for bit; see [`McPartial`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sums {
    pub(crate) n: u64,
    pub(crate) s1: Cells<COMPONENTS>,
    pub(crate) s2: Cells<COMPONENTS>,
    /// With fusion: Σx and Σx² of the fused solution's error components at each time.
    pub(crate) f1: Cells<COMPONENTS>,
    pub(crate) f2: Cells<COMPONENTS>,
    /// With fusion: Σ NEES of the position, velocity and attitude blocks at each time.
    pub(crate) nees: Cells<3>,
    /// With fusion: Σ NIS and the count at each fix index, the fix's time and dimension.
    pub(crate) nis: Vec<NisSum>,
    pub(crate) used: u64,
    pub(crate) rejected: u64,
}

/// The NIS of one fix epoch summed over runs.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NisSum {
    pub(crate) t: f64,
    pub(crate) dof: usize,
    pub(crate) sum: ExactSum,
    pub(crate) n: u64,
}

impl Sums {
    fn add_run(&mut self, r: &RunSeries) {
        self.n += 1;
        add_cells(&mut self.s1, &r.errors, false);
        add_cells(&mut self.s2, &r.errors, true);
        add_cells(&mut self.f1, &r.fused, false);
        add_cells(&mut self.f2, &r.fused, true);
        add_cells(&mut self.nees, &r.nees, false);
        for (k, (t, nis, dof)) in r.nis.iter().enumerate() {
            let e = self.nis_at(k, *t, *dof);
            e.sum.add(*nis);
            e.n += 1;
        }
        self.used += r.used;
        self.rejected += r.rejected;
    }

    fn nis_at(&mut self, k: usize, t: f64, dof: usize) -> &mut NisSum {
        while self.nis.len() <= k {
            self.nis.push(NisSum {
                t,
                dof,
                sum: ExactSum::default(),
                n: 0,
            });
        }
        &mut self.nis[k]
    }

    /// Adds the runs `o` holds.
    pub fn merge(&mut self, o: &Sums) {
        self.n += o.n;
        merge_cells(&mut self.s1, &o.s1);
        merge_cells(&mut self.s2, &o.s2);
        merge_cells(&mut self.f1, &o.f1);
        merge_cells(&mut self.f2, &o.f2);
        merge_cells(&mut self.nees, &o.nees);
        for (k, x) in o.nis.iter().enumerate() {
            let e = self.nis_at(k, x.t, x.dof);
            e.sum.merge(&x.sum);
            e.n += x.n;
        }
        self.used += o.used;
        self.rejected += o.rejected;
    }

    /// The number of runs summed.
    pub fn runs(&self) -> u64 {
        self.n
    }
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

/// One value of every component at each time.
type Series = Vec<[f64; COMPONENTS]>;

/// Mean and standard deviation (with N − 1) from the exact Σx and Σx² over `n` runs.
fn mean_std(s1: &Cells<COMPONENTS>, s2: &Cells<COMPONENTS>, n: f64) -> (Series, Series) {
    let mean: Series = s1
        .iter()
        .map(|s| std::array::from_fn(|c| s[c].value() / n))
        .collect();
    let std = s2
        .iter()
        .zip(&mean)
        .map(|(s2, m)| {
            std::array::from_fn(|c| {
                ((s2[c].value() - n * m[c] * m[c]) / (n - 1.0))
                    .max(0.0)
                    .sqrt()
            })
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
pub fn monte_carlo(
    scenario: &Scenario,
    rate_hz: f64,
    runs: u64,
    every: u64,
    progress: &(dyn Fn() + Sync),
) -> Result<McStats, SimError> {
    assert!(runs >= 2 && every >= 1);
    let part = monte_carlo_part(scenario, rate_hz, runs, 0..runs, every, progress)?;
    Ok(part.finish().expect("one part of all the runs is complete"))
}

/// A share of a Monte Carlo: the exact sums of the runs in `ranges` of a Monte Carlo of `runs_total`
/// runs of a scenario (kept as its TOML, to tell partials of different Monte Carlos apart). Partials of
/// disjoint ranges [`McPartial::merge`] into one; once they cover every run, [`McPartial::finish`]
/// gives the statistics, bit for bit those of [`monte_carlo`] over all the runs at once.
#[derive(Debug, Clone, PartialEq)]
pub struct McPartial {
    /// The scenario, as `Scenario::to_toml_string` writes it.
    pub scenario_toml: String,
    /// Its origin, for messages.
    pub origin: String,
    /// The seed the runs' seeds derive from.
    pub seed: u64,
    /// The IMU rate [Hz].
    pub rate_hz: f64,
    /// Statistics every this many navigation updates.
    pub every: u64,
    /// The number of runs of the whole Monte Carlo.
    pub runs_total: u64,
    /// The run indices summed, as half-open ranges in increasing order.
    pub ranges: Vec<(u64, u64)>,
    /// The statistics times [s].
    pub times: Vec<f64>,
    /// Whether the scenario has a filter.
    pub fusion: bool,
    /// The sums.
    pub sums: Sums,
}

/// Why partials cannot be merged or finished.
#[derive(Debug, Clone, PartialEq)]
pub struct McMergeError(pub String);

impl std::fmt::Display for McMergeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for McMergeError {}

/// Shard `k` of `m` (k = 0 … m − 1) of `runs` runs: the run indices [k·runs/m, (k+1)·runs/m).
pub fn shard_range(runs: u64, k: u64, m: u64) -> std::ops::Range<u64> {
    let at = |i: u64| ((i as u128 * runs as u128) / m as u128) as u64;
    at(k)..at(k + 1)
}

/// The runs `range` of a Monte Carlo of `runs_total` runs of `scenario` (run i's seed is
/// `run_seed(scenario.seed, i)`), as a partial; see [`McPartial`].
pub fn monte_carlo_part(
    scenario: &Scenario,
    rate_hz: f64,
    runs_total: u64,
    range: std::ops::Range<u64>,
    every: u64,
    progress: &(dyn Fn() + Sync),
) -> Result<McPartial, SimError> {
    assert!(every >= 1 && range.end <= runs_total);
    let plan = scenario.plan()?;
    // A sway's integration steps count as samples, as for one run.
    let per_run =
        (plan.duration() * rate_hz).max(crate::trajectory::quadrature_steps(&plan.phases));
    let runs = range.end - range.start;
    if runs as f64 * per_run > crate::sim::MAX_MONTE_CARLO_SAMPLES {
        return Err(SimError::TooMuchWork {
            origin: scenario.origin.clone(),
            samples: runs as f64 * per_run,
            allowed: crate::sim::MAX_MONTE_CARLO_SAMPLES,
        });
    }
    // Blocks are run a wave at a time and merged as each wave ends, so memory holds one wave's sums;
    // the sums being exact, neither the blocks nor the thread count change the result.
    let n_blocks = runs.div_ceil(BLOCK as u64);
    let wave = (4 * rayon::current_num_threads()).max(1) as u64;
    let mut times = Vec::new();
    let mut total = Sums::default();
    for first in (0..n_blocks).step_by(wave as usize) {
        let blocks: Vec<u64> = (first..(first + wave).min(n_blocks)).collect();
        let partial: Vec<Result<(Vec<f64>, Sums), SimError>> = blocks
            .par_iter()
            .map(|&b| {
                let mut sums = Sums::default();
                let mut t = Vec::new();
                let start = range.start + b * BLOCK as u64;
                for i in start..(start + BLOCK as u64).min(range.end) {
                    let series = one_run(scenario, rate_hz, run_seed(scenario.seed, i), every)?;
                    sums.add_run(&series);
                    t = series.times;
                    progress();
                }
                Ok((t, sums))
            })
            .collect();
        for r in partial {
            let (t, s) = r?;
            times = t;
            total.merge(&s);
        }
    }
    if times.is_empty() {
        // An empty shard still knows the times (for merging): one run's would give them, but the
        // motion plan and the thinning do too.
        times = one_run_times(scenario, rate_hz, every)?;
    }
    Ok(McPartial {
        scenario_toml: scenario.to_toml_string(),
        origin: scenario.origin.clone(),
        seed: scenario.seed,
        rate_hz,
        every,
        runs_total,
        ranges: if runs > 0 {
            vec![(range.start, range.end)]
        } else {
            Vec::new()
        },
        times,
        fusion: scenario.fusion.is_some(),
        sums: total,
    })
}

/// The statistics times of a run of `scenario` (no noise is drawn for them; the navigation updates
/// are counted off the sample grid).
fn one_run_times(scenario: &Scenario, rate_hz: f64, every: u64) -> Result<Vec<f64>, SimError> {
    let run = Simulation::new(scenario)
        .rate_hz(rate_hz)
        .ideal_imu(true)
        .run()?;
    let start = run.initial_error().t;
    let m = run.nav_config().subsamples as f64;
    let dt = m / rate_hz;
    let mut times = vec![start];
    let n = run.update_count();
    let mut k = every;
    while k <= n {
        times.push(start + k as f64 * dt);
        k += every;
    }
    Ok(times)
}

impl McPartial {
    /// Adds the runs of `other`, a partial of the same Monte Carlo over other runs.
    pub fn merge(&mut self, other: &McPartial) -> Result<(), McMergeError> {
        if other.scenario_toml != self.scenario_toml
            || other.seed != self.seed
            || other.rate_hz.to_bits() != self.rate_hz.to_bits()
            || other.every != self.every
            || other.runs_total != self.runs_total
        {
            return Err(McMergeError(format!(
                "the partials belong to different Monte Carlos ({}, seed {}, {} runs at {} Hz, every {} \
                 updates; and {}, seed {}, {} runs at {} Hz, every {} updates); allowed: partials of the \
                 same scenario, seed, runs and statistics rate",
                self.origin,
                self.seed,
                self.runs_total,
                self.rate_hz,
                self.every,
                other.origin,
                other.seed,
                other.runs_total,
                other.rate_hz,
                other.every
            )));
        }
        for (a, b) in &other.ranges {
            if let Some((c, d)) = self.ranges.iter().find(|(c, d)| a < d && c < b) {
                return Err(McMergeError(format!(
                    "runs {a}..{b} are in two partials (the other holds {c}..{d}); allowed: each run \
                     in one partial"
                )));
            }
        }
        if !self.ranges.is_empty()
            && !other.ranges.is_empty()
            && (other.times.len() != self.times.len()
                || other
                    .times
                    .iter()
                    .zip(&self.times)
                    .any(|(a, b)| a.to_bits() != b.to_bits()))
        {
            return Err(McMergeError(format!(
                "the partials' statistics times differ ({} and {} times); allowed: partials of the same \
                 Monte Carlo",
                self.times.len(),
                other.times.len()
            )));
        }
        if self.ranges.is_empty() && !other.ranges.is_empty() {
            // An empty shard's times were counted off the grid; a run's are what the runs give.
            self.times = other.times.clone();
        }
        self.ranges.extend(&other.ranges);
        self.ranges.sort_unstable();
        self.sums.merge(&other.sums);
        Ok(())
    }

    /// The statistics, once the partials merged cover every run.
    pub fn finish(self) -> Result<McStats, McMergeError> {
        let mut next = 0;
        for (a, b) in &self.ranges {
            if *a != next {
                return Err(McMergeError(format!(
                    "runs {next}..{a} of the {} are in no partial; allowed: partials that together \
                     hold every run (shards 0 … M−1 of M)",
                    self.runs_total
                )));
            }
            next = *b;
        }
        if next != self.runs_total {
            return Err(McMergeError(format!(
                "runs {next}..{} of the {} are in no partial; allowed: partials that together hold \
                 every run (shards 0 … M−1 of M)",
                self.runs_total, self.runs_total
            )));
        }
        if self.sums.n < 2 {
            return Err(McMergeError(format!(
                "the partials hold {} runs; allowed: at least 2 (a standard deviation needs two)",
                self.sums.n
            )));
        }
        let tot = self.sums;
        let n = tot.n as f64;
        let (mean, std) = mean_std(&tot.s1, &tot.s2, n);
        let (fused_mean, fused_std) = mean_std(&tot.f1, &tot.f2, n);
        let fusion = self.fusion.then(|| Consistency {
            fused_mean,
            fused_std,
            nees: tot
                .nees
                .iter()
                .map(|x| std::array::from_fn(|b| x[b].value() / n))
                .collect(),
            nis: tot
                .nis
                .iter()
                .map(|x| (x.t, x.sum.value() / x.n as f64, x.dof, x.n))
                .collect(),
            used: tot.used,
            rejected: tot.rejected,
        });
        Ok(McStats {
            runs: tot.n,
            times: self.times,
            mean,
            std,
            fusion,
        })
    }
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
