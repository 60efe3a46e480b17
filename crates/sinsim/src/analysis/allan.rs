//! Overlapping Allan deviation of increment data and the IEEE Std 952 slope fits (white noise, bias
//! instability, rate random walk).
//!
//! For increments x_k over a constant interval τ₀, with the cumulative sums θ_j = Σ_{k<j} x_k, the overlapping
//! Allan variance at τ = m·τ₀ is σ²(τ) = Σ_{j=0}^{N−2m} (θ_{j+2m} − 2θ_{j+m} + θ_j)² / (2τ²(N − 2m + 1)).
//! For a rate with white noise of density N it is N²/τ; for a bias random walk of density K it is K²τ/3;
//! for flicker (bias instability B) it is flat at (2 ln 2/π)·B² (0.664·B in deviation).

/// Cluster sizes m: about `per_decade` log-spaced values from 1 to ⌊N/4⌋ (each distinct, increasing).
pub fn cluster_sizes(n: usize, per_decade: usize) -> Vec<usize> {
    let max = n / 4;
    let mut out: Vec<usize> = Vec::new();
    if max == 0 {
        return out;
    }
    let steps = ((max as f64).log10() * per_decade as f64).floor() as usize;
    for i in 0..=steps {
        let m = 10f64.powf(i as f64 / per_decade as f64).round() as usize;
        if out.last() != Some(&m) && m <= max {
            out.push(m);
        }
    }
    out
}

/// Overlapping Allan deviation of one channel of increments at the cluster sizes `ms`, in the units of
/// the rate (increment / τ₀). The mean rate is removed first (it cancels exactly in the second differences;
/// removing it keeps the cumulative sums small).
pub fn overlapping_adev(increments: &[f64], tau0: f64, ms: &[usize]) -> Vec<f64> {
    let n = increments.len();
    let mean = increments.iter().sum::<f64>() / n as f64;
    let mut theta = Vec::with_capacity(n + 1);
    theta.push(0.0);
    let mut acc = 0.0;
    for x in increments {
        acc += x - mean;
        theta.push(acc);
    }
    ms.iter()
        .map(|&m| {
            let terms = n + 1 - 2 * m;
            let mut s = 0.0;
            for j in 0..terms {
                let d = theta[j + 2 * m] - 2.0 * theta[j + m] + theta[j];
                s += d * d;
            }
            let tau = m as f64 * tau0;
            (s / (2.0 * tau * tau * terms as f64)).sqrt()
        })
        .collect()
}

/// The noise terms read off one Allan-deviation curve (rate units: rad/s or m/s²).
#[derive(Debug, Clone, PartialEq)]
pub struct AllanFit {
    /// White-noise density N [rate·√s] and the mean slope of the region it was read from. The region is
    /// the first run of cluster times (from the shortest) whose local log-log slope is within ±0.15 of −½;
    /// N is the mean of σ(τ)·√τ over it, weighted by 1/τ (the estimates' degrees of freedom fall as 1/τ).
    /// `None` when no such region comes before the curve's minimum.
    pub white: Option<(f64, f64)>,
    /// Bias instability B = σ_min/√(2 ln 2/π) = σ_min/0.664 [rate], with the τ of the minimum; `None` when
    /// the curve still falls at the longest τ (the value would only be an upper bound) or rises from the
    /// shortest (no flat bottom after a falling part: nothing in the data looks like a bias instability).
    pub bias_instability: Option<(f64, f64)>,
    /// Rate random walk K [rate/√s]: σ(τ) = K·√(τ/3) over the first run after the minimum whose slope is
    /// within ±0.15 of +½, weighted as for N; with its mean slope. `None` when there is none.
    pub random_walk: Option<(f64, f64)>,
}

/// Local log-log slopes by central differences (one-sided at the ends).
fn slopes(tau: &[f64], adev: &[f64]) -> Vec<f64> {
    let n = tau.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            if a == b {
                return f64::NAN;
            }
            (adev[b].ln() - adev[a].ln()) / (tau[b].ln() - tau[a].ln())
        })
        .collect()
}

/// The first contiguous run of indices in `range` whose slope is within 0.15 of `target`.
fn first_run(
    s: &[f64],
    range: std::ops::Range<usize>,
    target: f64,
) -> Option<std::ops::Range<usize>> {
    let near = |i: usize| s[i].is_finite() && (s[i] - target).abs() <= 0.15;
    let start = range.clone().find(|&i| near(i))?;
    let end = (start..range.end).find(|&i| !near(i)).unwrap_or(range.end);
    Some(start..end)
}

/// Weighted (1/τ) mean of `value(i)` and the mean slope over `run`.
fn weighted(
    run: std::ops::Range<usize>,
    tau: &[f64],
    s: &[f64],
    value: impl Fn(usize) -> f64,
) -> (f64, f64) {
    let (mut num, mut den, mut slope) = (0.0, 0.0, 0.0);
    for i in run.clone() {
        let w = 1.0 / tau[i];
        num += w * value(i);
        den += w;
        slope += s[i];
    }
    (num / den, slope / run.len() as f64)
}

/// The relative level below which an Allan deviation is the data's own rounding, not a sensor's noise:
/// σ(τ₀) below 1e-9 of the mean rate (the quietest navigation-grade gyro is some 1e-4 of the Earth rate
/// at 100 Hz; an ideal simulated IMU is 1e-12 of it).
pub const ROUNDING_LEVEL: f64 = 1e-9;

/// Whether a channel's deviation at the shortest τ is at the rounding level of its mean rate (so no noise
/// term can be read from it).
pub fn at_rounding_level(adev_tau0: f64, mean_rate: f64) -> bool {
    adev_tau0 <= ROUNDING_LEVEL * mean_rate.abs()
}

/// Reads N, B and K off an Allan-deviation curve.
pub fn fit(tau: &[f64], adev: &[f64]) -> AllanFit {
    let n = tau.len();
    if n < 3 || adev.iter().any(|a| a.is_nan() || *a <= 0.0) {
        return AllanFit {
            white: None,
            bias_instability: None,
            random_walk: None,
        };
    }
    let s = slopes(tau, adev);
    let imin = (0..n).min_by(|&i, &j| adev[i].total_cmp(&adev[j])).unwrap();
    let white = first_run(&s, 0..imin.max(1), -0.5)
        .map(|r| weighted(r, tau, &s, |i| adev[i] * tau[i].sqrt()));
    let b_factor = (2.0 * std::f64::consts::LN_2 / std::f64::consts::PI).sqrt();
    let bias_instability = (imin > 0 && imin + 1 < n).then(|| (adev[imin] / b_factor, tau[imin]));
    let random_walk = first_run(&s, imin..n, 0.5)
        .map(|r| weighted(r, tau, &s, |i| adev[i] * (3.0 / tau[i]).sqrt()));
    AllanFit {
        white,
        bias_instability,
        random_walk,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cluster_sizes_are_log_spaced_and_bounded() {
        let m = cluster_sizes(1000, 10);
        assert_eq!(m[0], 1);
        assert!(*m.last().unwrap() <= 250);
        assert!(m.windows(2).all(|w| w[1] > w[0]));
        assert!(cluster_sizes(3, 10).is_empty());
    }

    #[test]
    fn deterministic_ramp_and_constant() {
        // A constant rate has zero Allan deviation; a linear rate drift R gives σ(τ) = R·τ/√2.
        let c = vec![0.5; 1000];
        assert!(overlapping_adev(&c, 0.1, &[1, 10])[1].abs() < 1e-15);
        let r = 1e-3;
        let ramp: Vec<f64> = (0..4000)
            .map(|k| r * (k as f64 + 0.5) * 0.01 * 0.01)
            .collect();
        let a = overlapping_adev(&ramp, 0.01, &[100]);
        assert!(
            (a[0] / (r * 1.0 / 2f64.sqrt()) - 1.0).abs() < 1e-9,
            "{}",
            a[0]
        );
    }
}
