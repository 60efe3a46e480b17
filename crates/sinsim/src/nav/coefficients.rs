//! Multi-sample coning and sculling coefficients in cross-product form (docs/conventions.md, "Equivalent
//! rotation vector"): φ = ΣΔθ_i + (Σ_{i<N} c_i Δθ_i) × Δθ_N, and the same c_i for sculling.

/// c_1 … c_{N−1} for N = 1…6 sub-samples (empty for N = 1).
pub fn coning(n: usize) -> &'static [f64] {
    match n {
        2 => &[2.0 / 3.0],
        3 => &[9.0 / 20.0, 27.0 / 20.0],
        4 => &[54.0 / 105.0, 92.0 / 105.0, 214.0 / 105.0],
        5 => &[250.0 / 504.0, 525.0 / 504.0, 650.0 / 504.0, 1375.0 / 504.0],
        6 => &[
            2315.0 / 4620.0,
            4558.0 / 4620.0,
            7296.0 / 4620.0,
            7834.0 / 4620.0,
            15797.0 / 4620.0,
        ],
        _ => &[],
    }
}

/// Largest supported number of sub-samples.
pub const MAX_SUBSAMPLES: usize = 6;

/// The antisymmetric coefficients A of the polynomial multi-sample algorithm for `n` sub-samples: the
/// body rate and the specific force are taken as polynomials of degree n − 1 through the n increments,
/// and the second-order terms integrated exactly for them, so that the coning term is
/// β = Σ_{i<j} A_ij Δθ_i × Δθ_j and the sculling term Σ_{i,j} A_ij Δθ_i × Δv_j.
///
/// With unit sample interval, ω(t) = Σ_k a_k t^k on [0, n]: Δθ_i = Σ_k M_ik a_k with
/// M_ik = (i^{k+1} − (i−1)^{k+1})/(k+1); the form Q(x, y) = ½∫X × y dt (X = ∫x) is Σ_kl P_kl x̂_k × ŷ_l with
/// P_kl = ½ n^{k+l+2}/((k+1)(k+l+2)), i.e. G = M⁻ᵀ P M⁻¹ in the increments, and A = G − Gᵀ (the sample
/// interval cancels). For n = 2 this is the classical 2/3.
pub fn polynomial(n: usize) -> [[f64; MAX_SUBSAMPLES]; MAX_SUBSAMPLES] {
    use nalgebra::DMatrix;
    let mut out = [[0.0; MAX_SUBSAMPLES]; MAX_SUBSAMPLES];
    if !(2..=MAX_SUBSAMPLES).contains(&n) {
        return out;
    }
    let minv = moment_matrix_inverse(n);
    let nf = n as f64;
    let p = DMatrix::from_fn(n, n, |k, l| {
        let (k, l) = (k as i32, l as i32);
        0.5 * nf.powi(k + l + 2) / (((k + 1) * (k + l + 2)) as f64)
    });
    let g = minv.transpose() * p * &minv;
    for i in 0..n {
        for j in 0..n {
            out[i][j] = g[(i, j)] - g[(j, i)];
        }
    }
    out
}

/// M⁻¹ of [`polynomial`]'s moment matrix for `n` samples (unit interval): the coefficients a_k of the
/// polynomial rate Σ a_k t^k whose integrals over the n intervals are the n increments, a = M⁻¹θ.
/// Inverted once per process for every n and then shared, because the navigator needs it every update.
pub fn moment_inverse(n: usize) -> &'static [[f64; MAX_SUBSAMPLES]; MAX_SUBSAMPLES] {
    type Table = [[f64; MAX_SUBSAMPLES]; MAX_SUBSAMPLES];
    static TABLES: std::sync::OnceLock<[Table; MAX_SUBSAMPLES + 1]> = std::sync::OnceLock::new();
    let tables = TABLES.get_or_init(|| {
        std::array::from_fn(|n| {
            let minv = moment_matrix_inverse(n);
            let mut out = [[0.0; MAX_SUBSAMPLES]; MAX_SUBSAMPLES];
            for k in 0..n {
                for i in 0..n {
                    out[k][i] = minv[(k, i)];
                }
            }
            out
        })
    });
    &tables[n]
}

/// M⁻¹ with M_ik = (i^{k+1} − (i−1)^{k+1})/(k+1), i = 1…n, k = 0…n−1: shared by both coefficient sets so
/// the rate fit and the coning form come from one matrix.
fn moment_matrix_inverse(n: usize) -> nalgebra::DMatrix<f64> {
    let m = nalgebra::DMatrix::from_fn(n, n, |i, k| {
        let (i, k) = ((i + 1) as f64, k as i32);
        (i.powi(k + 1) - (i - 1.0).powi(k + 1)) / (k + 1) as f64
    });
    m.try_inverse().expect("the moment matrix is invertible")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::needless_range_loop)] // i, j index the coefficient matrix and the samples alike
    fn polynomial_coefficients_are_the_classical_ones_for_two_samples() {
        let a = polynomial(2);
        assert!((a[0][1] - 2.0 / 3.0).abs() < 1e-12, "{}", a[0][1]);
        assert!((a[1][0] + 2.0 / 3.0).abs() < 1e-12);
        // For ω = a + c·t² the exact second-order term is T⁴/12·a×c (T = 3 samples of unit length).
        let a3 = polynomial(3);
        let th = |i: f64| [1.0, (i.powi(3) - (i - 1.0).powi(3)) / 3.0]; // [a part, c part]
        let mut beta = 0.0; // coefficient of a × c
        for i in 0..3 {
            for j in i + 1..3 {
                let (x, y) = (th((i + 1) as f64), th((j + 1) as f64));
                beta += a3[i][j] * (x[0] * y[1] - x[1] * y[0]);
            }
        }
        assert!((beta - 81.0 / 12.0).abs() < 1e-9, "{beta}");
    }
}
