//! Classical coning motion and the attitude algorithm's drift along the cone axis.
//!
//! The body attitude (relative to an inertial frame) is q(t) = [cos(α/2), 0, sin(α/2)·cos Ωt,
//! sin(α/2)·sin Ωt]: a rotation by the half-cone angle α about an axis that turns in the y–z plane at Ω.
//! Its body rate is ω(t) = 2·q*⊗q̇ = [−2Ω sin²(α/2), −Ω sin α sin Ωt, Ω sin α cos Ωt], so the exact angle
//! increments over [a, b] are Δθ = [−2Ω sin²(α/2)·(b − a), sin α·(cos Ωb − cos Ωa), sin α·(sin Ωb − sin Ωa)].
//! The body x axis is the cone axis; the motion rotates the body about it at the true coning rate
//! Ω(1 − cos α), which an algorithm that ignores coning (φ = ΣΔθ) reports as zero. With the N-sample
//! cross-product coefficients the residual drift along the cone axis is ε ≈ ρ_N·α²·Ω·(ΩT)^{2N}, T = N·h
//! (docs/conventions.md; small α; N = 1 means no correction). The computed attitude lags: the measured drift
//! (computed minus true) is negative. For N ≥ 4 terms in α⁴ dominate unless α is very small.

use crate::attitude::{quaternion_to_rotation_vector, rotation_vector_to_quaternion};
use crate::nav::strapdown::body_increments;
use crate::nav::VelocityRotation;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Residual drift ratios ρ_N of the N-sample algorithms (N = 1: one sample plus the previous one).
pub const RHO: [f64; 6] = [
    1.0 / 12.0,
    1.0 / 960.0,
    1.0 / 204_120.0,
    1.211_02e-8,
    1.847_04e-11,
    1.912_23e-14,
];

/// Parameters of a coning run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coning {
    /// Half-cone angle α [rad].
    pub half_angle: f64,
    /// Coning frequency Ω/2π [Hz].
    pub freq_hz: f64,
    /// IMU sample rate [Hz].
    pub rate_hz: f64,
    /// Samples per attitude update N (1 = one sample plus the previous one's 1/12 cross product).
    pub subsamples: usize,
    /// Duration [s] (rounded down to whole updates).
    pub duration_s: f64,
    /// With one sub-sample: add the previous sample's 1/12 cross product.
    pub one_plus_previous: bool,
}

/// The measured and theoretical drift.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConingResult {
    /// Drift of the computed attitude along the cone axis [rad/s] (computed minus true).
    pub measured_drift_radps: f64,
    /// ρ_N·α²·Ω·(ΩT)^{2N} [rad/s].
    pub theory_drift_radps: f64,
    /// The motion's true coning rate Ω(1 − cos α) [rad/s].
    pub true_coning_rate_radps: f64,
    /// Updates run.
    pub updates: u64,
}

impl Coning {
    /// The exact attitude q^i_b at time t.
    pub fn attitude(&self, t: f64) -> UnitQuaternion<f64> {
        let (s, c) = (0.5 * self.half_angle).sin_cos();
        let w = std::f64::consts::TAU * self.freq_hz * t;
        UnitQuaternion::new_unchecked(Quaternion::new(c, 0.0, s * w.cos(), s * w.sin()))
    }

    /// The exact angle increment over [a, b].
    pub fn increment(&self, a: f64, b: f64) -> Vector3<f64> {
        let om = std::f64::consts::TAU * self.freq_hz;
        let sa = self.half_angle.sin();
        let s2 = (0.5 * self.half_angle).sin();
        Vector3::new(
            -2.0 * om * s2 * s2 * (b - a),
            sa * ((om * b).cos() - (om * a).cos()),
            sa * ((om * b).sin() - (om * a).sin()),
        )
    }

    /// Runs the attitude algorithm (q_k = q_{k−1}⊗q(φ_k)) from the exact initial attitude and measures the
    /// drift along the cone axis at the end.
    pub fn run(&self) -> ConingResult {
        let n = self.subsamples.clamp(1, 6);
        let h = 1.0 / self.rate_hz;
        let t_upd = n as f64 * h;
        let updates = (self.duration_s / t_upd).floor() as u64;
        let mut q = self.attitude(0.0);
        let zeros = [Vector3::zeros(); 6];
        // The previous sample for N = 1 with the previous-sample correction: the exact increment just before
        // t = 0.
        let with_prev = n == 1 && self.one_plus_previous;
        let mut prev = with_prev.then(|| (self.increment(-h, 0.0), Vector3::zeros()));
        let mut dth = [Vector3::zeros(); 6];
        for k in 0..updates {
            for (i, d) in dth.iter_mut().enumerate().take(n) {
                let j = k * n as u64 + i as u64;
                *d = self.increment(j as f64 * h, (j + 1) as f64 * h);
            }
            let (phi, _) = body_increments(&dth[..n], &zeros[..n], VelocityRotation::Exact, prev);
            if with_prev {
                prev = Some((dth[0], Vector3::zeros()));
            }
            q = UnitQuaternion::new_normalize(
                (q * rotation_vector_to_quaternion(&phi)).into_inner(),
            );
        }
        let t_end = updates as f64 * t_upd;
        let truth = self.attitude(t_end);
        // Error rotation in the inertial frame: q_computed = q_err ⊗ q_true.
        let err = quaternion_to_rotation_vector(&(q * truth.inverse()));
        let om = std::f64::consts::TAU * self.freq_hz;
        ConingResult {
            measured_drift_radps: err.x / t_end,
            theory_drift_radps: if with_prev {
                // The one-plus-previous algorithm is of fourth order: ε ≈ (1/60)·α²·Ω·(Ωh)⁴ (measured
                // here to 0.3 %; the same coefficient as two samples per update of length 2h).
                self.half_angle.powi(2) * om * (om * h).powi(4) / 60.0
            } else {
                RHO[n - 1] * self.half_angle.powi(2) * om * (om * t_upd).powi(2 * n as i32)
            },
            true_coning_rate_radps: om * (1.0 - self.half_angle.cos()),
            updates,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn increments_integrate_the_rate_of_the_closed_form_attitude() {
        // 2·q*⊗q̇ by a central difference of the closed-form attitude equals the increment's derivative.
        let c = Coning {
            half_angle: 0.1,
            freq_hz: 3.0,
            rate_hz: 100.0,
            subsamples: 2,
            duration_s: 1.0,
            one_plus_previous: false,
        };
        let (t, d) = (0.37, 1e-6);
        let qdot = (c.attitude(t + d).into_inner() - c.attitude(t - d).into_inner()) / (2.0 * d);
        let w = (c.attitude(t).into_inner().conjugate() * qdot) * 2.0;
        let inc = c.increment(t - d, t + d) / (2.0 * d);
        assert!(
            (w.imag() - inc).norm() < 1e-7 * inc.norm(),
            "{} vs {}",
            w.imag(),
            inc
        );
        assert!(w.w.abs() < 1e-9);
    }
}

#[cfg(test)]
mod drift_tests {
    use super::*;

    fn run(n: usize, f: f64, r: f64, prev: bool) -> ConingResult {
        Coning {
            half_angle: 2f64.to_radians(),
            freq_hz: f,
            rate_hz: r,
            subsamples: n,
            duration_s: 20.0,
            one_plus_previous: prev,
        }
        .run()
    }

    /// N = 1, 2, 3 (and one-plus-previous) within 5 % of ε = ρ_N·α²·Ω·(ΩT)^{2N}, drifts far above rounding
    /// (≥ 1e-8 rad/s over 20 s, against ~1e-14 rad of accumulated rounding), and falling by 2^{2N} (4, 16,
    /// 64; 16 for one-plus-previous) when the rate doubles.
    #[test]
    fn drift_matches_theory_and_order() {
        for (n, f, r, prev, order) in [
            (1, 5.0, 200.0, false, 2),
            (1, 5.0, 200.0, true, 4),
            (2, 10.0, 200.0, false, 4),
            (3, 20.0, 300.0, false, 6),
        ] {
            let a = run(n, f, r, prev);
            let b = run(n, f, 2.0 * r, prev);
            for x in [&a, &b] {
                let ratio = -x.measured_drift_radps / x.theory_drift_radps;
                assert!(
                    (ratio - 1.0).abs() < 0.05,
                    "N={n} prev={prev}: ratio {ratio}"
                );
                assert!(x.measured_drift_radps.abs() > 1e-8);
            }
            let fall = a.measured_drift_radps / b.measured_drift_radps;
            let want = 2f64.powi(order);
            assert!(
                (fall / want - 1.0).abs() < 0.1,
                "N={n}: fell by {fall}, want {want}"
            );
        }
    }
}
