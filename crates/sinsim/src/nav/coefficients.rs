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
