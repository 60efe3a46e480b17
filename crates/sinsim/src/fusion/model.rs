//! The error-state model of the loosely coupled filter: the 15 or 21 states (and three more for a
//! receiver with a correlated error), their continuous dynamics F and process noise Q over a covariance
//! step, and the GNSS measurement matrices.
//!
//! States (navigation minus truth, ENU): δr [m], δv [m/s], φ [rad] with C^n_b(nav) = (I − [φ×])·C^n_b(true)
//! (the misalignment of [`crate::records::NavError`]), and the residual gyro and accelerometer biases δb_g
//! [rad/s], δb_a [m/s²] (sensor output minus truth after the filter's compensation), and with 21 states
//! the residual scale-factor errors δs_g, δs_a [-] (diagonal: the sensed rate is (1 + s)·ω + b per axis,
//! and the filter divides by its 1 + ŝ). The dynamics are the
//! usual φ-angle model in the local-level frame (Savage, *Strapdown Analytics*, ch. 12; in ENU as in Yan
//! Gongmin's PSINS):
//!
//! - δṙ = δv (the couplings through the radii, ~v/R ≈ 3e-6 /s, are left out);
//! - δv̇ = fⁿ × φ + C^n_b·δb_a − (2ω_ie + ω_en) × δv + v × (2δω_ie + δω_en) + δg, δg_U = (2g/R)·δr_U;
//! - φ̇ = −ω_in × φ + δω_in − C^n_b·δb_g, δω_in from δr_N (latitude) and δv;
//! - ḃ = w: random walks (see [`super::FusionSettings::sensor_model`]);
//! - scale factors (21 states): φ̇ ∋ −C^n_b·diag(ω^b_ib)·δs_g, δv̇ ∋ C^n_b·diag(f^b)·δs_a, ṡ = 0 (random
//!   constants, as the simulated turn-on scale error is; Groves, *Principles of GNSS, Inertial, and
//!   Multisensor Integrated Navigation Systems*, §14.2.7);
//! - the receiver's first-order Gauss–Markov position error (when `[gnss]` has one and the filter models
//!   it, the last three states): δε = ε − ε̂ [m, ENU], δε̇ = −δε/τ + w with density 2σ²/τ, the estimate
//!   ε̂ decaying as e^(−Δ/τ) between fixes; a position fix then measures δr − δε (Groves §14.3.2 calls
//!   this modelling the receiver's correlated error as augmented states).

use super::settings::SensorModel;
use crate::earth::Local;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Error states without scale factors.
pub const BIASES: usize = 15;
/// Error states with the scale factors.
pub const SCALES: usize = 21;

/// Which optional blocks a filter has, and so where its states sit: the 15 base states, then the
/// scale factors (SG, SA), then the receiver's correlated position error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// The gyro and accelerometer scale-factor blocks.
    pub scales: bool,
    /// The receiver's Gauss–Markov position error modelled as states: its σ [m] and correlation time
    /// [s], E/N/U.
    pub gnss_markov: Option<([f64; 3], [f64; 3])>,
}

impl Layout {
    /// The number of states.
    pub fn states(&self) -> usize {
        BIASES + if self.scales { 6 } else { 0 } + if self.gnss_markov.is_some() { 3 } else { 0 }
    }

    /// The first index of the receiver-error block, if there is one.
    pub fn gnss_index(&self) -> Option<usize> {
        self.gnss_markov
            .map(|_| if self.scales { SCALES } else { BIASES })
    }
}
/// The state covariance and transition matrices of an `N`-state filter.
pub type Mat<const N: usize> = SMatrix<f64, N, N>;
/// An error-state vector.
pub type Vector<const N: usize> = SVector<f64, N>;

/// First index of each block.
pub const POS: usize = 0;
/// Velocity block.
pub const VEL: usize = 3;
/// Misalignment block.
pub const ATT: usize = 6;
/// Gyro bias block.
pub const BG: usize = 9;
/// Accelerometer bias block.
pub const BA: usize = 12;
/// Gyro scale-factor block (21 states).
pub const SG: usize = 15;
/// Accelerometer scale-factor block (21 states).
pub const SA: usize = 18;

/// The skew-symmetric matrix [a×] with [a×]·b = a × b.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The navigator's mean state over one covariance step, from which F is formed.
#[derive(Debug, Clone, Copy)]
pub struct StepMeans {
    /// Latitude [rad] and height [m] at the step's end.
    pub lat: f64,
    /// Height [m].
    pub height: f64,
    /// Velocity [m/s] (ENU).
    pub vel: Vector3<f64>,
    /// Mean specific force in n [m/s²].
    pub f_n: Vector3<f64>,
    /// Mean C^n_b.
    pub cnb: Matrix3<f64>,
    /// Mean C^n_b·diag(ω^b_ib): what a gyro scale error does to the misalignment rate.
    pub c_omega: Matrix3<f64>,
    /// Mean C^n_b·diag(f^b): what an accelerometer scale error does to the velocity rate.
    pub c_force: Matrix3<f64>,
}

fn set<const N: usize>(m: &mut Mat<N>, r: usize, c: usize, b: &Matrix3<f64>) {
    m.fixed_view_mut::<3, 3>(r, c).copy_from(b);
}

/// The continuous dynamics matrix F at `s`.
pub fn dynamics<const N: usize>(s: &StepMeans, layout: &Layout) -> Mat<N> {
    let l = Local::new(s.lat, s.height);
    let (rm, rn) = (l.rm + s.height, l.rn + s.height);
    let tan = l.sin_lat / l.cos_lat;
    let omega = crate::earth::OMEGA_IE;
    let v = s.vel;
    let w_ie = Vector3::new(0.0, omega * l.cos_lat, omega * l.sin_lat);
    let w_en = Vector3::new(-v.y / rm, v.x / rn, v.x * tan / rn);
    let w_in = w_ie + w_en;
    // ∂δω_en/∂δv and ∂(δω_ie, δω_en)/∂δr (only through the latitude, δL = δr_N/R_M).
    let den_dv = Matrix3::new(0.0, -1.0 / rm, 0.0, 1.0 / rn, 0.0, 0.0, tan / rn, 0.0, 0.0);
    let mut die_dr = Matrix3::zeros();
    die_dr[(1, 1)] = -omega * l.sin_lat / rm;
    die_dr[(2, 1)] = omega * l.cos_lat / rm;
    let mut den_dr = Matrix3::zeros();
    den_dr[(2, 1)] = v.x / (rn * l.cos_lat * l.cos_lat) / rm;

    let mut f = Mat::zeros();
    set(&mut f, POS, VEL, &Matrix3::identity());
    let vx = skew(&v);
    set(
        &mut f,
        VEL,
        VEL,
        &(-skew(&(w_ie * 2.0 + w_en)) + vx * den_dv),
    );
    let mut fvr = vx * (die_dr * 2.0 + den_dr);
    fvr[(2, 2)] += 2.0 * l.gravity() / (l.rm * l.rn).sqrt();
    set(&mut f, VEL, POS, &fvr);
    set(&mut f, VEL, ATT, &skew(&s.f_n));
    set(&mut f, VEL, BA, &s.cnb);
    set(&mut f, ATT, ATT, &(-skew(&w_in)));
    set(&mut f, ATT, VEL, &den_dv);
    set(&mut f, ATT, POS, &(die_dr + den_dr));
    set(&mut f, ATT, BG, &(-s.cnb));
    if layout.scales {
        set(&mut f, ATT, SG, &(-s.c_omega));
        set(&mut f, VEL, SA, &s.c_force);
    }
    if let (Some(g), Some((_, tau))) = (layout.gnss_index(), layout.gnss_markov) {
        for i in 0..3 {
            f[(g + i, g + i)] = -1.0 / tau[i];
        }
    }
    f
}

/// The continuous process noise spectral density at `s`: the white noise of the sensors rotated into n,
/// and the bias walks (the scale factors are random constants: no noise).
pub fn noise_density<const N: usize>(s: &StepMeans, m: &SensorModel, layout: &Layout) -> Mat<N> {
    let mut q = Mat::zeros();
    let rot = |w: &[f64; 3]| {
        let d = Matrix3::from_diagonal(&Vector3::from(*w).component_mul(&Vector3::from(*w)));
        s.cnb * d * s.cnb.transpose()
    };
    set(&mut q, VEL, VEL, &rot(&m.accel_white));
    set(&mut q, ATT, ATT, &rot(&m.gyro_white));
    for i in 0..3 {
        q[(BG + i, BG + i)] = m.gyro_bias_walk[i];
        q[(BA + i, BA + i)] = m.accel_bias_walk[i];
    }
    if let (Some(g), Some((sigma, tau))) = (layout.gnss_index(), layout.gnss_markov) {
        for i in 0..3 {
            q[(g + i, g + i)] = 2.0 * sigma[i] * sigma[i] / tau[i];
        }
    }
    q
}

/// Φ = I + FΔ + (FΔ)²/2 and Q_d = (Q + Φ·Q·Φᵀ)·Δ/2 over a step of `dt`: second order in FΔ, whose
/// largest terms over the default 0.1 s step are ~1e-4 (ω_ie) and ~1e-3·g (the specific force) — the
/// neglected third-order terms are far below the noise.
pub fn discretize<const N: usize>(f: &Mat<N>, q: &Mat<N>, dt: f64) -> (Mat<N>, Mat<N>) {
    let fd = f * dt;
    let phi = Mat::<N>::identity() + fd + fd * fd * 0.5;
    let qd = (q + phi * q * phi.transpose()) * (0.5 * dt);
    (phi, qd)
}

/// The rows of H for a GNSS position fix `delay` seconds old, with the lever arm `l_n` = C^n_b·l [m]
/// resolved in n: δr_a = δr − delay·δv + (C^n_b l) × φ (− δε with the receiver-error states; its
/// change over the delay, a fraction Δ/τ ~ 1e-3 of it, is left out).
pub fn position_rows<const N: usize>(
    l_n: &Vector3<f64>,
    delay: f64,
    layout: &Layout,
) -> SMatrix<f64, 3, N> {
    let mut h = SMatrix::<f64, 3, N>::zeros();
    h.fixed_view_mut::<3, 3>(0, POS)
        .copy_from(&Matrix3::identity());
    h.fixed_view_mut::<3, 3>(0, VEL)
        .copy_from(&(Matrix3::identity() * -delay));
    h.fixed_view_mut::<3, 3>(0, ATT).copy_from(&skew(l_n));
    if let Some(g) = layout.gnss_index() {
        h.fixed_view_mut::<3, 3>(0, g)
            .copy_from(&(-Matrix3::identity()));
    }
    h
}

/// The rows of H for a GNSS velocity fix: δv_a = δv + (C^n_b(ω^b_eb × l)) × φ − C^n_b·[l×]·δω^b, where
/// the rate error δω^b = δb_g (+ diag(ω^b_ib)·δs_g with 21 states).
pub fn velocity_rows<const N: usize>(
    cnb: &Matrix3<f64>,
    omega_eb: &Vector3<f64>,
    omega_ib: &Vector3<f64>,
    lever: &Vector3<f64>,
    layout: &Layout,
) -> SMatrix<f64, 3, N> {
    let mut h = SMatrix::<f64, 3, N>::zeros();
    h.fixed_view_mut::<3, 3>(0, VEL)
        .copy_from(&Matrix3::identity());
    h.fixed_view_mut::<3, 3>(0, ATT)
        .copy_from(&skew(&(cnb * omega_eb.cross(lever))));
    let rate = -cnb * skew(lever);
    h.fixed_view_mut::<3, 3>(0, BG).copy_from(&rate);
    if layout.scales {
        h.fixed_view_mut::<3, 3>(0, SG)
            .copy_from(&(rate * Matrix3::from_diagonal(omega_ib)));
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A static navigator's misalignment couples into velocity by fⁿ × φ = [−g·φ_N, g·φ_E, 0] with
    /// fⁿ = [0, 0, g] (the Schuler loop's first half), and the vertical channel diverges at 2g/R.
    #[test]
    fn static_couplings() {
        let g = Local::new(0.5, 0.0).gravity();
        let s = StepMeans {
            lat: 0.5,
            height: 0.0,
            vel: Vector3::zeros(),
            f_n: Vector3::new(0.0, 0.0, g),
            cnb: Matrix3::identity(),
            c_omega: Matrix3::zeros(),
            c_force: Matrix3::from_diagonal(&Vector3::new(0.0, 0.0, g)),
        };
        let plain = Layout {
            scales: false,
            gnss_markov: None,
        };
        let f = dynamics::<BIASES>(&s, &plain);
        assert!((f[(VEL, ATT + 1)] + g).abs() < 1e-12);
        assert!((f[(VEL + 1, ATT)] - g).abs() < 1e-12);
        let l = Local::new(0.5, 0.0);
        assert!((f[(VEL + 2, POS + 2)] - 2.0 * g / (l.rm * l.rn).sqrt()).abs() < 1e-15);
        // A gyro bias drives the misalignment at −C^n_b·δb_g.
        assert_eq!(f[(ATT, BG)], -1.0);
        // The Earth rate rotates the misalignment: φ̇_E ∋ ω_ie·sin L·φ_N − ω_ie·cos L·φ_U.
        let w = crate::earth::OMEGA_IE;
        assert!((f[(ATT, ATT + 1)] - w * 0.5f64.sin()).abs() < 1e-18);
        assert!((f[(ATT, ATT + 2)] + w * 0.5f64.cos()).abs() < 1e-18);
        // With scale factors: a level accelerometer triad's z scale error is a vertical bias of s·g, and
        // a gyro scale error does nothing without a rate.
        let f21 = dynamics::<SCALES>(
            &s,
            &Layout {
                scales: true,
                ..plain
            },
        );
        assert!((f21[(VEL + 2, SA + 2)] - g).abs() < 1e-12);
        assert_eq!(f21[(VEL, SA)], 0.0);
        assert_eq!(f21.fixed_view::<3, 3>(ATT, SG).norm(), 0.0);
        assert_eq!(f21.fixed_view::<15, 15>(0, 0), f);
    }

    #[test]
    fn lever_arm_rows() {
        // An antenna 1 m East of the IMU: a misalignment about Up (φ_U) moves it by (l × φ) = [1,0,0] ×
        // [0,0,φ_U] = [0, −φ_U, 0].
        let plain = Layout {
            scales: false,
            gnss_markov: None,
        };
        let h = position_rows::<BIASES>(&Vector3::new(1.0, 0.0, 0.0), 0.0, &plain);
        assert_eq!(h[(1, ATT + 2)], -1.0);
        assert_eq!(h[(0, POS)], 1.0);
        // The receiver's correlated error, after the scale factors: the fix measures δr − δε.
        let full = Layout {
            scales: true,
            gnss_markov: Some(([1.5; 3], [300.0; 3])),
        };
        assert_eq!(full.states(), 24);
        let h = position_rows::<24>(&Vector3::zeros(), 0.0, &full);
        assert_eq!(h[(2, 23)], -1.0);
        assert_eq!(h.fixed_view::<3, 6>(0, SG).norm(), 0.0);
    }
}
