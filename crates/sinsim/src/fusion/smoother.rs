//! The fixed-interval Rauch–Tung–Striebel smoother over a closed-loop filter's run.
//!
//! The forward pass keeps, at each epoch (every used fix and every stored output row), what the backward
//! pass needs: the solution after the epoch, the covariance after it, the covariance before its update
//! (when it had one), the transition from the previous epoch and the correction fed back there. Nothing
//! is kept between epochs, so memory is at most [`epoch_bytes`] per epoch (about 4 KB with 15 states,
//! 7 KB with 21; the covariances are kept as their upper triangles).
//!
//! In a closed loop the filter's error estimate is zero after every feedback, so the backward recursion
//! works on corrections relative to the fed-back solution: with s the smoothed error after epoch k+1,
//! s⁻ = s + δx̂_{k+1} is the same error relative to the solution before that epoch's correction, and
//! (Rauch, Tung, Striebel 1965; Gelb, *Applied Optimal Estimation*, §5.4)
//!
//! C_k = P_k⁺·Φᵀ·(P_{k+1}⁻)⁻¹,  s_k = C_k·s⁻,  P^s_k = P_k⁺ + C_k·(P^s_{k+1} − P_{k+1}⁻)·C_kᵀ.

use super::filter::SensorEstimates;
use super::model::{Mat, Vector, BA, BG, SA, SG};
use crate::records::{NavState, TruthState};
use nalgebra::{SMatrix, Vector3};

/// A covariance kept as its upper triangle (half the memory of the full matrix).
#[derive(Debug, Clone)]
pub(super) struct Packed(Box<[f64]>);

impl Packed {
    pub(super) fn pack<const N: usize>(m: &Mat<N>) -> Self {
        let mut p = Vec::with_capacity(N * (N + 1) / 2);
        for r in 0..N {
            for c in r..N {
                p.push(m[(r, c)]);
            }
        }
        Self(p.into_boxed_slice())
    }

    fn unpack<const N: usize>(&self) -> Mat<N> {
        let mut m = Mat::<N>::zeros();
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
pub(super) struct Epoch<const N: usize> {
    pub(super) nav: NavState,
    pub(super) gyro_bias: Vector3<f64>,
    pub(super) accel_bias: Vector3<f64>,
    pub(super) gyro_scale: Vector3<f64>,
    pub(super) accel_scale: Vector3<f64>,
    /// Transition from the previous epoch.
    pub(super) phi: Mat<N>,
    /// Covariance before this epoch's update; `None` without one (then it equals `p_plus`).
    pub(super) p_minus: Option<Packed>,
    pub(super) p_plus: Packed,
    /// The correction fed back at this epoch (zero without an update).
    pub(super) dx: Vector<N>,
    /// The truth, when the epoch is an output row.
    pub(super) output: Option<TruthState>,
}

/// Memory [bytes] one epoch of an `N`-state filter takes at most: the record, its covariance after and
/// (at a fix) before it.
pub const fn epoch_bytes<const N: usize>() -> usize {
    std::mem::size_of::<Epoch<N>>() + 2 * (N * (N + 1) / 2) * 8
}

/// The smoothed solution at one output row.
#[derive(Debug, Clone, Copy)]
pub struct SmoothedRow {
    /// The smoothed solution.
    pub nav: NavState,
    /// The truth at its time.
    pub truth: TruthState,
    /// The smoothed sensor errors.
    pub sensors: SensorEstimates,
    /// The smoothed covariance of the navigation errors (position, velocity, misalignment: the first
    /// nine states).
    pub p: SMatrix<f64, 9, 9>,
}

/// The backward pass over `epochs` (consumed from the end, so memory falls as it goes); returns the
/// output rows in time order.
pub(super) fn backward<const N: usize>(
    mut epochs: Vec<Epoch<N>>,
    scales: bool,
    correct: fn(&mut NavState, &Vector<N>),
) -> Vec<SmoothedRow> {
    let mut rows = Vec::new();
    let Some(last) = epochs.pop() else {
        return rows;
    };
    let mut s = Vector::<N>::zeros();
    let mut ps = last.p_plus.unpack::<N>();
    let emit = |e: &Epoch<N>, s: &Vector<N>, ps: &Mat<N>, rows: &mut Vec<SmoothedRow>| {
        if let Some(truth) = e.output {
            let mut nav = e.nav;
            correct(&mut nav, s);
            rows.push(SmoothedRow {
                nav,
                truth,
                sensors: SensorEstimates {
                    gyro_bias: (e.gyro_bias + s.fixed_rows::<3>(BG)).into(),
                    accel_bias: (e.accel_bias + s.fixed_rows::<3>(BA)).into(),
                    scale_factors: scales.then(|| {
                        (
                            (e.gyro_scale + s.fixed_rows::<3>(SG)).into(),
                            (e.accel_scale + s.fixed_rows::<3>(SA)).into(),
                        )
                    }),
                },
                p: ps.fixed_view::<9, 9>(0, 0).into_owned(),
            });
        }
    };
    emit(&last, &s, &ps, &mut rows);
    let mut next = last;
    while let Some(e) = epochs.pop() {
        let p_minus = next.p_minus.as_ref().unwrap_or(&next.p_plus).unpack::<N>();
        let s_minus = s + next.dx;
        let p_plus = e.p_plus.unpack::<N>();
        // C = P⁺·Φᵀ·(P⁻)⁻¹, from the solve P⁻·Cᵀ = Φ·P⁺ (P⁻ symmetric positive definite).
        let rhs = next.phi * p_plus;
        let ct = match p_minus.cholesky() {
            Some(ch) => ch.solve(&rhs),
            // Singular only in degenerate set-ups (a state with no uncertainty at all): the rare path
            // goes through a dynamic matrix, as the SVD is not available for a generic N.
            None => nalgebra::DMatrix::from_column_slice(N, N, p_minus.as_slice())
                .pseudo_inverse(1e-30)
                .map_or(Mat::<N>::zeros(), |pi| {
                    Mat::<N>::from_column_slice(pi.as_slice()) * rhs
                }),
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
