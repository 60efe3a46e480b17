//! The fixed-interval Rauch–Tung–Striebel smoother over a closed-loop filter's run.
//!
//! The forward pass keeps, at each epoch (every used fix and every stored output row), what the backward
//! pass needs: the solution after the epoch, the covariance after it, the covariance before its update
//! (when it had one), the transition from the previous epoch and the correction fed back there. Nothing
//! is kept between epochs, so memory is at most [`EPOCH_BYTES`] per epoch (about 4 KB; the covariances
//! are kept as their upper triangles).
//!
//! In a closed loop the filter's error estimate is zero after every feedback, so the backward recursion
//! works on corrections relative to the fed-back solution: with s the smoothed error after epoch k+1,
//! s⁻ = s + δx̂_{k+1} is the same error relative to the solution before that epoch's correction, and
//! (Rauch, Tung, Striebel 1965; Gelb, *Applied Optimal Estimation*, §5.4)
//!
//! C_k = P_k⁺·Φᵀ·(P_{k+1}⁻)⁻¹,  s_k = C_k·s⁻,  P^s_k = P_k⁺ + C_k·(P^s_{k+1} − P_{k+1}⁻)·C_kᵀ.

use super::model::{Mat, Vector, BA, BG, N};
use crate::records::{NavState, TruthState};
use nalgebra::Vector3;

/// Entries of the upper triangle of a symmetric N × N matrix.
const PACKED: usize = N * (N + 1) / 2;

/// A covariance kept as its upper triangle (half the memory of the full matrix).
#[derive(Debug, Clone)]
pub(super) struct Packed(Box<[f64; PACKED]>);

impl Packed {
    pub(super) fn pack(m: &Mat) -> Self {
        let mut p = Box::new([0.0; PACKED]);
        let mut k = 0;
        for r in 0..N {
            for c in r..N {
                p[k] = m[(r, c)];
                k += 1;
            }
        }
        Self(p)
    }

    fn unpack(&self) -> Mat {
        let mut m = Mat::zeros();
        let mut k = 0;
        for r in 0..N {
            for c in r..N {
                m[(r, c)] = self.0[k];
                m[(c, r)] = self.0[k];
                k += 1;
            }
        }
        m
    }
}

/// One epoch of the forward pass.
#[derive(Debug, Clone)]
pub(super) struct Epoch {
    pub(super) nav: NavState,
    pub(super) gyro_bias: Vector3<f64>,
    pub(super) accel_bias: Vector3<f64>,
    /// Transition from the previous epoch.
    pub(super) phi: Mat,
    /// Covariance before this epoch's update; `None` without one (then it equals `p_plus`).
    pub(super) p_minus: Option<Packed>,
    pub(super) p_plus: Packed,
    /// The correction fed back at this epoch (zero without an update).
    pub(super) dx: Vector,
    /// The truth, when the epoch is an output row.
    pub(super) output: Option<TruthState>,
}

/// Memory [bytes] one epoch takes at most: the record, its covariance after and (at a fix) before it.
pub const EPOCH_BYTES: usize = std::mem::size_of::<Epoch>() + 2 * PACKED * 8;

/// The smoothed solution at one output row.
#[derive(Debug, Clone, Copy)]
pub struct SmoothedRow {
    /// The smoothed solution.
    pub nav: NavState,
    /// The truth at its time.
    pub truth: TruthState,
    /// Smoothed gyro bias [rad/s].
    pub gyro_bias: [f64; 3],
    /// Smoothed accelerometer bias [m/s²].
    pub accel_bias: [f64; 3],
    /// The smoothed covariance.
    pub p: Mat,
}

/// The backward pass over `epochs` (consumed from the end, so memory falls as it goes); returns the
/// output rows in time order.
pub(super) fn backward(
    mut epochs: Vec<Epoch>,
    correct: fn(&mut NavState, &Vector),
) -> Vec<SmoothedRow> {
    let mut rows = Vec::new();
    let Some(last) = epochs.pop() else {
        return rows;
    };
    let mut s = Vector::zeros();
    let mut ps = last.p_plus.unpack();
    let emit = |e: &Epoch, s: &Vector, ps: &Mat, rows: &mut Vec<SmoothedRow>| {
        if let Some(truth) = e.output {
            let mut nav = e.nav;
            correct(&mut nav, s);
            rows.push(SmoothedRow {
                nav,
                truth,
                gyro_bias: (e.gyro_bias + s.fixed_rows::<3>(BG)).into(),
                accel_bias: (e.accel_bias + s.fixed_rows::<3>(BA)).into(),
                p: *ps,
            });
        }
    };
    emit(&last, &s, &ps, &mut rows);
    let mut next = last;
    while let Some(e) = epochs.pop() {
        let p_minus = next.p_minus.as_ref().unwrap_or(&next.p_plus).unpack();
        let s_minus = s + next.dx;
        let p_plus = e.p_plus.unpack();
        // C = P⁺·Φᵀ·(P⁻)⁻¹, from the solve P⁻·Cᵀ = Φ·P⁺ (P⁻ symmetric positive definite).
        let rhs = next.phi * p_plus;
        let ct = match p_minus.cholesky() {
            Some(ch) => ch.solve(&rhs),
            None => p_minus
                .pseudo_inverse(1e-30)
                .map_or(Mat::zeros(), |pi| pi * rhs),
        };
        let c = ct.transpose();
        s = c * s_minus;
        ps = p_plus + c * (ps - p_minus) * ct;
        ps = (ps + ps.transpose()) * 0.5;
        emit(&e, &s, &ps, &mut rows);
        next = e;
    }
    rows.reverse();
    rows
}
