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
}

#[allow(clippy::needless_range_loop)] // the component index c runs over parallel arrays
impl Sums {
    fn new(len: usize) -> Self {
        Self {
            n: 0,
            s1: vec![[0.0; COMPONENTS]; len],
            s2: vec![[0.0; COMPONENTS]; len],
        }
    }
    fn add_run(&mut self, series: &[[f64; COMPONENTS]]) {
        self.n += 1;
        for (k, x) in series.iter().enumerate() {
            for c in 0..COMPONENTS {
                self.s1[k][c] += x[c];
                self.s2[k][c] += x[c] * x[c];
            }
        }
    }
    fn merge(&mut self, o: &Sums) {
        self.n += o.n;
        for k in 0..self.s1.len() {
            for c in 0..COMPONENTS {
                self.s1[k][c] += o.s1[k][c];
                self.s2[k][c] += o.s2[k][c];
            }
        }
    }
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
}

/// One run's error series at every `every`-th update (and t = 0).
fn one_run(
    scenario: &Scenario,
    rate_hz: f64,
    seed: u64,
    every: u64,
) -> Result<(Vec<f64>, Vec<[f64; COMPONENTS]>), SimError> {
    let run = Simulation::new(scenario)
        .rate_hz(rate_hz)
        .seed(seed)
        .run()?;
    let mut times = vec![0.0];
    let mut series = vec![run.initial_error().components()];
    let mut rec = Recorder::new(&run, &[])
        .samples_every(u64::MAX)
        .updates_every(every)
        .errors_at_rows(true);
    for step in run {
        if let Some(e) = rec.record(&step?).error {
            times.push(e.t);
            series.push(e.components());
        }
    }
    Ok((times, series))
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
                    let (ti, series) =
                        one_run(scenario, rate_hz, run_seed(scenario.seed, i), every)?;
                    let s = sums.get_or_insert_with(|| Sums::new(series.len()));
                    s.add_run(&series);
                    t = ti;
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
    let mean: Vec<[f64; COMPONENTS]> = tot.s1.iter().map(|s| s.map(|x| x / n)).collect();
    let std = tot
        .s2
        .iter()
        .zip(&mean)
        .map(|(s2, m)| {
            let mut out = [0.0; COMPONENTS];
            for c in 0..COMPONENTS {
                out[c] = ((s2[c] - n * m[c] * m[c]) / (n - 1.0)).max(0.0).sqrt();
            }
            out
        })
        .collect();
    Ok(McStats {
        runs: tot.n,
        times,
        mean,
        std,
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
