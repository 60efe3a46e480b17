//! Whether a filter kept track, from its use of the fixes: a filter that has lost track (a wrong noise
//! model, a wrong lever arm, IMU axes read wrongly) still prints numbers and a σ, so the run itself
//! must say when its own innovations contradict it.
//!
//! Two signs, each against what a consistent filter shows. The innovation gate refuses a consistent
//! filter's fix with the gate's small probability (0.01 % by default), so a share of rejected fixes
//! above [`MAX_REJECTED_SHARE`] is not chance. And the mean normalized innovation squared per degree of
//! freedom of a consistent filter lies in the χ² band of its degrees of freedom (Bar-Shalom, Li and
//! Kirubarajan, *Estimation with Applications to Tracking and Navigation*, §5.4); real data stretch
//! it, so only a mean beyond [`NIS_BAND_SLACK`] times the band's edges is taken as far outside.

use super::FusionStats;

/// The share of rejected fixes above which a run warns.
pub const MAX_REJECTED_SHARE: f64 = 0.05;
/// How far beyond the 99 % χ² band (a factor on its lower edge's inverse and its upper edge) the mean
/// NIS per degree of freedom may lie before a run warns.
pub const NIS_BAND_SLACK: f64 = 2.0;

/// The integrity figures of a run and the warnings they give.
#[derive(Debug, Clone, PartialEq)]
pub struct Integrity {
    /// Fixes the filter was given (used and rejected).
    pub fixes: u64,
    /// Fixes the gate rejected.
    pub rejected: u64,
    /// `rejected / fixes`.
    pub rejected_share: f64,
    /// Mean NIS per degree of freedom of the used fixes (1 for a consistent filter).
    pub nis_per_dof: Option<f64>,
    /// The 99 % band of that mean for a consistent filter.
    pub nis_band: Option<(f64, f64)>,
    /// The most fixes in a row outside the gate.
    pub longest_rejected_run: u64,
    /// What the figures say is wrong (empty for a run that kept track).
    pub warnings: Vec<String>,
}

impl Integrity {
    /// The figures of `stats`.
    pub fn of(stats: &FusionStats) -> Self {
        let fixes = stats.used + stats.rejected;
        let rejected_share = if fixes > 0 {
            stats.rejected as f64 / fixes as f64
        } else {
            0.0
        };
        let nis_per_dof = (stats.nis_dof > 0).then(|| stats.nis_sum / stats.nis_dof as f64);
        let nis_band = (stats.nis_dof > 0).then(|| {
            use statrs::distribution::{ChiSquared, ContinuousCDF};
            let k = stats.nis_dof as f64;
            let chi = ChiSquared::new(k).expect("dof > 0");
            (chi.inverse_cdf(0.005) / k, chi.inverse_cdf(0.995) / k)
        });
        let mut warnings = Vec::new();
        if rejected_share > MAX_REJECTED_SHARE {
            warnings.push(format!(
                "the filter rejected {} of {fixes} fixes ({:.1} %, up to {} in a row): its model (sensor \
                 noise, GNSS σ, lever arm, IMU axes) does not fit the data, and its σ cannot be trusted",
                stats.rejected,
                100.0 * rejected_share,
                stats.longest_rejected_run
            ));
        }
        if let (Some(m), Some((lo, hi))) = (nis_per_dof, nis_band) {
            if m > NIS_BAND_SLACK * hi {
                warnings.push(format!(
                    "the innovations are {m:.3} times their predicted size (mean NIS per degree of freedom; \
                     a consistent filter gives {lo:.3} to {hi:.3}): the filter is overconfident, its σ too \
                     small"
                ));
            } else if m < lo / NIS_BAND_SLACK {
                warnings.push(format!(
                    "the innovations are {m:.3} times their predicted size (mean NIS per degree of freedom; \
                     a consistent filter gives {lo:.3} to {hi:.3}): the filter is pessimistic, its σ (above \
                     all the GNSS σ) too large"
                ));
            }
        }
        Self {
            fixes,
            rejected: stats.rejected,
            rejected_share,
            nis_per_dof,
            nis_band,
            longest_rejected_run: stats.longest_rejected_run,
            warnings,
        }
    }

    /// The `integrity` object of a summary.
    pub fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "fixes": self.fixes,
            "rejected": self.rejected,
            "rejected_share": self.rejected_share,
            "nis_per_dof": self.nis_per_dof,
            "nis_band_99": self.nis_band.map(|(a, b)| [a, b]),
            "longest_rejected_run": self.longest_rejected_run,
            "ok": self.warnings.is_empty(),
            "warnings": self.warnings,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warns_on_rejections_and_on_innovations_out_of_band() {
        // 1000 fixes of 3 dof, NIS sum at its expectation: consistent.
        let ok = FusionStats {
            used: 1000,
            rejected: 1,
            nis_sum: 3000.0,
            nis_dof: 3000,
            ..FusionStats::default()
        };
        let i = Integrity::of(&ok);
        assert!(i.warnings.is_empty(), "{:?}", i.warnings);
        // χ²(3000)/3000 has σ √(2/3000) = 0.026: the 99 % band is 1 ± 2.58·0.026 (Wilson–Hilferty).
        let (lo, hi) = i.nis_band.unwrap();
        assert!(
            (lo - 0.934).abs() < 0.002 && (hi - 1.068).abs() < 0.002,
            "{lo} {hi}"
        );
        let lost = FusionStats {
            used: 700,
            rejected: 300,
            nis_sum: 3.0 * 700.0 * 5.0,
            nis_dof: 2100,
            longest_rejected_run: 40,
            ..FusionStats::default()
        };
        let i = Integrity::of(&lost);
        assert_eq!(i.warnings.len(), 2, "{:?}", i.warnings);
        assert!(i.warnings[0].contains("300 of 1000 fixes (30.0 %, up to 40 in a row)"));
        assert!(i.warnings[1].contains("overconfident"));
        let pessimistic = FusionStats {
            nis_sum: 300.0,
            ..ok
        };
        assert!(Integrity::of(&pessimistic).warnings[0].contains("pessimistic"));
    }
}
