//! Coarse alignment at a known position: the attitude from the sensed gravity and Earth rate.
//!
//! - **Analytic** (double-vector, TRIAD): the mean specific force and angular rate over the window are
//!   gravity and the Earth rate seen in body axes; the triads they span in n (up, and up × Earth rate =
//!   West) and in b give C^n_b. Right for a base at rest; a swaying base turns the body under the means,
//!   so they are no longer the gravity and Earth rate of one attitude.
//! - **Inertial-frame** (Qin Yongyuan, *Inertial Navigation*, §8.2; Yan Gongmin's PSINS `aligni0`): the
//!   gyros track the body relative to its own starting orientation b0, fixed in inertial space, so the
//!   specific force integrated in b0, V^b0(t) = ∫ C^b0_b f^b dt, is immune to any rotation of the base; in
//!   the n frame of the start (i0, also inertially fixed) the same integral of gravity is known in closed
//!   form, V^i0(t) = ∫ C^i0_n(τ) fⁿ dτ, as the Earth turns. The rotation that best maps the V^b0 onto the
//!   V^i0 (Wahba's problem, by SVD) is C^i0_b0, and C^n_b(t) = C^n_i0(t)·C^i0_b0·C^b0_b(t). Linear sway and
//!   heave only add the base's velocity (a fraction of a m/s) to integrals that reach g·t.

use super::AlignError;
use crate::attitude::rotation_vector_to_quaternion;
use crate::earth::{Local, OMEGA_IE};
use crate::frames::Cnb;
use crate::records::ImuIncrement;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// Largest velocity change [m/s] a base at rest may show in the inertial-frame fit (sway and heave of
/// a moored ship stay well below it; a vehicle that drives off exceeds it within seconds).
pub const MAX_BASE_VELOCITY: f64 = 1.0;

/// The orthonormal triad spanned by `a` and `a × b`.
fn triad(a: &Vector3<f64>, b: &Vector3<f64>) -> Option<Matrix3<f64>> {
    let t1 = a.try_normalize(1e-300)?;
    let t2 = a.cross(b).try_normalize(1e-300)?;
    let t3 = t1.cross(&t2);
    Some(Matrix3::from_columns(&[t1, t2, t3]))
}

/// The analytic (double-vector) coarse alignment of `samples` at latitude `lat`, height `height`:
/// C^n_b of the window (for a base at rest, its attitude throughout).
pub fn analytic(samples: &[ImuIncrement], lat: f64, height: f64) -> Result<Cnb, AlignError> {
    let (mut dth, mut dv, mut t) = (Vector3::zeros(), Vector3::zeros(), 0.0);
    for s in samples {
        dth += s.dtheta.vector();
        dv += s.dvel.vector();
        t += s.dt;
    }
    let (f_b, w_b) = (dv / t, dth / t);
    let l = Local::new(lat, height);
    let f_n = Vector3::new(0.0, 0.0, l.gravity());
    let w_n = *l.earth_rate_n().vector();
    let (Some(n), Some(b)) = (triad(&f_n, &w_n), triad(&f_b, &w_b)) else {
        return Err(AlignError::Degenerate(
            "the mean specific force and angular rate are parallel or zero".into(),
        ));
    };
    Ok(Cnb::from_matrix_unchecked(n * b.transpose()))
}

/// C^i0_n(t) = exp([u×]·Ω·t), u the Earth's axis in the start's n frame: the n frame turning with the
/// Earth, seen from the inertially fixed frame that coincided with it at t = 0.
fn earth_turn(u: &Vector3<f64>, t: f64) -> Matrix3<f64> {
    *rotation_vector_to_quaternion(&(u * (OMEGA_IE * t)))
        .to_rotation_matrix()
        .matrix()
}

/// V^i0(t) = ∫₀ᵗ C^i0_n(τ)·f dτ in closed form (Rodrigues: the part of f along u stays, the rest turns
/// about u at Ω).
fn gravity_integral(u: &Vector3<f64>, f: &Vector3<f64>, t: f64) -> Vector3<f64> {
    let along = u * u.dot(f);
    let across = f - along;
    let th = OMEGA_IE * t;
    along * t + across * (th.sin() / OMEGA_IE) + u.cross(&across) * ((1.0 - th.cos()) / OMEGA_IE)
}

/// What the inertial-frame alignment gives: the attitude at the start and at the end of the window, and
/// the largest velocity the fit left unexplained (the base's own motion).
#[derive(Debug, Clone, Copy)]
pub struct InertialFit {
    /// C^n_b at the first sample's start.
    pub start: Cnb,
    /// C^n_b at the last sample's end.
    pub end: Cnb,
    /// Largest |V^i0 − C·V^b0| over the fitted times [m/s].
    pub residual_mps: f64,
}

/// The inertial-frame coarse alignment of `samples` at latitude `lat`, height `height`.
pub fn inertial(
    samples: &[ImuIncrement],
    lat: f64,
    height: f64,
) -> Result<InertialFit, AlignError> {
    let l = Local::new(lat, height);
    let f_n = Vector3::new(0.0, 0.0, l.gravity());
    let u = Vector3::new(0.0, lat.cos(), lat.sin());
    // The body's attitude relative to b0 and the specific force integrated in b0 (the rotation within a
    // sample by the half-increment cross product, the usual first-order velocity rotation term).
    let n = samples.len();
    let every = (n / 200).max(1);
    let mut q = UnitQuaternion::identity();
    let mut v_b0 = Vector3::zeros();
    let mut t = 0.0;
    let mut pairs: Vec<(f64, Vector3<f64>)> = Vec::with_capacity(n / every + 1);
    for (k, s) in samples.iter().enumerate() {
        let (dth, dv) = (s.dtheta.vector(), s.dvel.vector());
        v_b0 += q * (dv + 0.5 * dth.cross(dv));
        q *= rotation_vector_to_quaternion(dth);
        t += s.dt;
        if (k + 1) % every == 0 || k + 1 == n {
            pairs.push((t, v_b0));
        }
    }
    // Wahba's problem over the pairs from a tenth of the window on (the early integrals are short and
    // nearly parallel): the rotation C minimizing Σ|a − C·b|². All the integrals point nearly along
    // gravity·t, and the heading rests on their small part across it (of relative size ω_ie·t/2): an
    // SVD of Σ a·bᵀ, whose second singular value is then 1e-7 of the first, loses that part (nalgebra's
    // SVD gave 12° of heading error on exact data over 20 s). So: the double-vector (TRIAD) solution
    // of the last pair and the middle one, then Gauss–Newton steps on a small rotation δ, C ← exp([δ×])·C,
    // whose normal equations (Σ |c|²I − c·cᵀ) δ = Σ c × (a − c), c = C·b, a 3×3 solve, keep it.
    let t_end = t;
    let used: Vec<(Vector3<f64>, Vector3<f64>)> = pairs
        .iter()
        .filter(|(tk, _)| *tk >= 0.1 * t_end)
        .map(|(tk, vb)| (gravity_integral(&u, &f_n, *tk), *vb))
        .collect();
    let degenerate = || AlignError::Degenerate("the velocity integrals span no rotation".into());
    let (last, mid) = (used.last().ok_or_else(degenerate)?, used[used.len() / 2]);
    let (Some(ti), Some(tb)) = (triad(&last.0, &mid.0), triad(&last.1, &mid.1)) else {
        return Err(degenerate());
    };
    let mut c_i0_b0 = ti * tb.transpose();
    for _ in 0..3 {
        let (mut n, mut g) = (Matrix3::zeros(), Vector3::zeros());
        for (a, vb) in &used {
            let c = c_i0_b0 * vb;
            n += Matrix3::identity() * c.norm_squared() - c * c.transpose();
            g += c.cross(&(a - c));
        }
        let delta = n.lu().solve(&g).ok_or_else(degenerate)?;
        c_i0_b0 = *rotation_vector_to_quaternion(&delta)
            .to_rotation_matrix()
            .matrix()
            * c_i0_b0;
        if delta.norm() < 1e-15 {
            break;
        }
    }
    let residual_mps = used
        .iter()
        .map(|(a, vb)| (a - c_i0_b0 * vb).norm())
        .fold(0.0, f64::max);
    let c_b0_b = *q.to_rotation_matrix().matrix();
    let end = earth_turn(&u, t_end).transpose() * c_i0_b0 * c_b0_b;
    Ok(InertialFit {
        start: Cnb::from_matrix_unchecked(c_i0_b0),
        end: Cnb::from_matrix_unchecked(end),
        residual_mps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed-form integral against a fine trapezoid of the rotating gravity.
    #[test]
    fn gravity_integral_matches_quadrature() {
        let u = Vector3::new(0.0, 0.6f64.cos(), 0.6f64.sin());
        let f = Vector3::new(0.0, 0.0, 9.79);
        let t = 600.0;
        let n = 60_000;
        let h = t / n as f64;
        let mut sum = Vector3::zeros();
        for k in 0..=n {
            let w = if k == 0 || k == n { 0.5 } else { 1.0 };
            sum += earth_turn(&u, k as f64 * h) * f * (w * h);
        }
        assert!((sum - gravity_integral(&u, &f, t)).norm() < 1e-6, "{sum:?}");
    }
}
