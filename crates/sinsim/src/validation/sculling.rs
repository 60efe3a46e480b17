//! Classical sculling motion and the velocity algorithm's drift.
//!
//! The body rolls about x as θ(t) = A·sin Ωt while it senses a specific force f^b = [0, B·sin Ωt, 0] along
//! y, in phase. The exact increments are Δθ = [A(sin Ωb − sin Ωa), 0, 0] and Δv = [0, B(cos Ωa − cos Ωb)/Ω, 0].
//! In the non-rotating frame the specific force is C(t)·f^b = [0, B sin Ωt cos θ, B sin Ωt sin θ], whose z
//! part rectifies to a mean of B·J₁(A) (the sculling acceleration). The velocity algorithm's residual is a
//! drift along z, compared here with ρ_N·A·B·(ΩT)^{2N} (the coning coefficients of docs/conventions.md, by the
//! coning–sculling duality); the computed velocity lags (negative drift). The true velocity comes from a fine
//! Gauss–Legendre quadrature. Measured: N = 1 and 2 match to 0.2 %; with N = 3 the drift is 2.5–4.5 times
//! the formula and falls only as ~T⁵, because the exact rotation term (constant ω and f) and the sculling
//! term leave a fourth-order residual for this motion (docs/validation.md).

use crate::attitude::rotation_vector_to_quaternion;
use crate::nav::strapdown::body_increments;
use crate::nav::VelocityRotation;
use crate::validation::coning::RHO;
use nalgebra::{UnitQuaternion, Vector3};

/// Parameters of a sculling run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sculling {
    /// Angular amplitude A [rad].
    pub angle_amplitude: f64,
    /// Specific-force amplitude B [m/s²].
    pub accel_amplitude: f64,
    /// Frequency [Hz].
    pub freq_hz: f64,
    /// IMU sample rate [Hz].
    pub rate_hz: f64,
    /// Samples per update N.
    pub subsamples: usize,
    /// Duration [s].
    pub duration_s: f64,
    /// The velocity rotation term under test.
    pub rotation: VelocityRotation,
}

/// The measured and theoretical drift.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScullingResult {
    /// Mean z acceleration error of the computed velocity [m/s²] (computed minus true).
    pub measured_drift_mps2: f64,
    /// ρ_N·A·B·(ΩT)^{2N} [m/s²].
    pub theory_drift_mps2: f64,
    /// The true sculling acceleration B·J₁(A) ≈ A·B/2 [m/s²] (from the quadrature: mean of C·f along z).
    pub true_sculling_mps2: f64,
    /// Updates run.
    pub updates: u64,
}

impl Sculling {
    fn omega(&self) -> f64 {
        std::f64::consts::TAU * self.freq_hz
    }

    fn increments(&self, a: f64, b: f64) -> (Vector3<f64>, Vector3<f64>) {
        let om = self.omega();
        (
            Vector3::new(
                self.angle_amplitude * ((om * b).sin() - (om * a).sin()),
                0.0,
                0.0,
            ),
            Vector3::new(
                0.0,
                self.accel_amplitude * ((om * a).cos() - (om * b).cos()) / om,
                0.0,
            ),
        )
    }

    /// ∫₀ᵀ C(t)·f^b(t) dt, the exact velocity change, by 8-point Gauss–Legendre on 64 panels per period.
    fn true_velocity(&self, t_end: f64) -> Vector3<f64> {
        const X: [f64; 4] = [
            0.183_434_642_495_650,
            0.525_532_409_916_329,
            0.796_666_477_413_627,
            0.960_289_856_497_536,
        ];
        const W: [f64; 4] = [
            0.362_683_783_378_362,
            0.313_706_645_877_887,
            0.222_381_034_453_374,
            0.101_228_536_290_376,
        ];
        let om = self.omega();
        let panels = ((t_end * self.freq_hz * 64.0).ceil() as usize).max(1);
        let h = t_end / panels as f64;
        let f = |t: f64| {
            let th = self.angle_amplitude * (om * t).sin();
            let s = self.accel_amplitude * (om * t).sin();
            Vector3::new(0.0, s * th.cos(), s * th.sin())
        };
        let mut sum = Vector3::zeros();
        for p in 0..panels {
            let mid = (p as f64 + 0.5) * h;
            for (x, w) in X.iter().zip(W) {
                sum += (f(mid - 0.5 * h * x) + f(mid + 0.5 * h * x)) * w;
            }
        }
        sum * (0.5 * h)
    }

    /// Runs attitude and velocity updates in the non-rotating frame and measures the z drift.
    pub fn run(&self) -> ScullingResult {
        let n = self.subsamples.clamp(1, 6);
        let h = 1.0 / self.rate_hz;
        let t_upd = n as f64 * h;
        let updates = (self.duration_s / t_upd).floor() as u64;
        let mut q = UnitQuaternion::identity();
        let mut v = Vector3::zeros();
        let mut dth = [Vector3::zeros(); 6];
        let mut dvs = [Vector3::zeros(); 6];
        for k in 0..updates {
            for i in 0..n {
                let j = k * n as u64 + i as u64;
                (dth[i], dvs[i]) = self.increments(j as f64 * h, (j + 1) as f64 * h);
            }
            let (phi, dv_b) = body_increments(&dth[..n], &dvs[..n], self.rotation, None);
            v += q * dv_b;
            q = UnitQuaternion::new_normalize(
                (q * rotation_vector_to_quaternion(&phi)).into_inner(),
            );
        }
        let t_end = updates as f64 * t_upd;
        let truth = self.true_velocity(t_end);
        let om = self.omega();
        ScullingResult {
            measured_drift_mps2: (v.z - truth.z) / t_end,
            theory_drift_mps2: RHO[n - 1]
                * self.angle_amplitude
                * self.accel_amplitude
                * (om * t_upd).powi(2 * n as i32),
            true_sculling_mps2: truth.z / t_end,
            updates,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(n: usize, f: f64, r: f64) -> ScullingResult {
        Sculling {
            angle_amplitude: 2f64.to_radians(),
            accel_amplitude: 10.0,
            freq_hz: f,
            rate_hz: r,
            subsamples: n,
            duration_s: 20.0,
            rotation: VelocityRotation::Exact,
        }
        .run()
    }

    /// N = 1 and 2 within 5 % of −ρ_N·A·B·(ΩT)^{2N}, falling by 2^{2N} per doubling of the rate; the true
    /// sculling acceleration is B·J₁(A) (J₁(A) ≈ A/2 − A³/16).
    #[test]
    fn drift_matches_theory_for_one_and_two_samples() {
        for (n, f, r) in [(1, 5.0, 200.0), (2, 10.0, 200.0)] {
            let a = run(n, f, r);
            let b = run(n, f, 2.0 * r);
            for x in [&a, &b] {
                let ratio = -x.measured_drift_mps2 / x.theory_drift_mps2;
                assert!((ratio - 1.0).abs() < 0.05, "N={n}: ratio {ratio}");
            }
            let fall = a.measured_drift_mps2 / b.measured_drift_mps2;
            assert!(
                (fall / 2f64.powi(2 * n as i32) - 1.0).abs() < 0.1,
                "N={n}: fell by {fall}"
            );
            let amp = 2f64.to_radians();
            let j1 = amp / 2.0 - amp.powi(3) / 16.0 + amp.powi(5) / 384.0;
            assert!(
                (a.true_sculling_mps2 / (10.0 * j1) - 1.0).abs() < 1e-3,
                "{}",
                a.true_sculling_mps2
            );
        }
    }
}
