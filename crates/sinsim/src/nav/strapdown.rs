//! Strapdown mechanization in the ENU frame on WGS-84, updated from N IMU sub-samples per step
//! (Savage, "Strapdown Analytics", ch. 7, in the form of docs/conventions.md):
//!
//! - attitude: q_k = q(ζ)* ⊗ q_{k−1} ⊗ q(φ), with φ the coning-compensated rotation vector of the body
//!   and ζ = ω^n_in·T the rotation of the navigation frame over the step, at its mid-point;
//! - velocity: v_k = exp(−[ζ×])·(v_{k−1} + C^n_b(k−1)·(ν + Δv_rot + Δv_scul)) +
//!   (I − ½[ζ×] + ⅙[ζ×]²)·(gⁿ − ω^n_ie × v)·T, ν = ΣΔv_i, the last term at the step's mid-point. This is the
//!   usual v_{k−1} + (I − ½[ζ×])·C·Δv + (g − (2ω_ie + ω_en)×v)·T with the navigation-frame rotation ω_in×v
//!   taken exactly instead of to first order (the first-order form leaves −(1/12)·ζ×(ζ×f)·T per step, a
//!   vertical acceleration error of ~3e-13 m/s² from the Earth rate alone);
//! - position: ∫v dt by a three-point rule through the velocities at the step's start, after its first
//!   ⌊N/2⌋ samples and at its end (Simpson for even N; the trapezoid for N = 1), radii at the mid-point.
//!
//! The mid-point quantities are first extrapolated from the previous step, then corrected once with the
//! new velocity (predictor–corrector), so that jumps of the acceleration at segment boundaries do not
//! bias the Coriolis term.

use super::coefficients;
use super::settings::Variant;
use crate::attitude::{quaternion_to_rotation_vector, rotation_vector_to_quaternion};
use crate::earth::{offset_sin_cos, Local};
use crate::frames::{BodyVec, NavVec};
use crate::names::Named;
use crate::records::{ImuIncrement, NavState};
use nalgebra::{UnitQuaternion, Vector3};

/// The rotation term Δv_rot of the velocity update.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VelocityRotation {
    /// ½ α × ν, the usual second-order form (misses (T³/6)·ω×(ω×f) per step).
    SecondOrder,
    /// Savage's closed form for constant rates, (1 − cos a)/a²·α×ν + (1 − sin a/a)/a²·α×(α×ν), a = |α|.
    Exact,
}

/// Settings of the navigator (`[nav]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavConfig {
    /// IMU samples per update, 1…6.
    pub subsamples: usize,
    /// The coning and sculling algorithm.
    pub variant: Variant,
    /// The velocity rotation term.
    pub velocity_rotation: VelocityRotation,
}

impl Named for VelocityRotation {
    const ALL: &'static [(&'static str, Self)] = &[
        ("exact", VelocityRotation::Exact),
        ("second-order", VelocityRotation::SecondOrder),
    ];
}

impl Default for NavConfig {
    fn default() -> Self {
        Self {
            subsamples: 2,
            variant: Variant::Multi,
            velocity_rotation: VelocityRotation::Exact,
        }
    }
}

/// The strapdown navigator.
#[derive(Debug, Clone)]
pub struct Strapdown {
    state: NavState,
    config: NavConfig,
    /// Velocity change over the previous update (for the mid-point extrapolation), if any.
    prev_dv: Option<NavVec>,
    /// Last sub-sample of the previous update (for the one-plus-previous variant).
    prev_sample: Option<(Vector3<f64>, Vector3<f64>)>,
    /// sin φ, cos φ of the current position and 1/(R_M + h) of the last mid-point, carried from the
    /// previous update by angle addition (saves a sin/cos, a square root and divisions per update);
    /// recomputed from scratch every `LOCAL_REFRESH` updates.
    carried: Option<(f64, f64, f64)>,
    updates: u64,
    /// Kahan compensation of (φ, λ, h): the low-order bits lost in the last additions.
    pos_comp: [f64; 3],
}

/// Updates between exact recomputations of the carried Earth quantities.
const LOCAL_REFRESH: u64 = 256;

/// (1 − cos a)/a² and (1 − sin a/a)/a² from a² (Taylor series below a² = 1e-2, where the first omitted
/// terms, a¹⁰/11! and a¹⁰/13!, are below 3e-19; a step of 10 ms turns less than 0.1 rad at 10 rad/s).
fn rotation_factors(a2: f64) -> (f64, f64) {
    if a2 < 1e-2 {
        (
            0.5 - a2 / 24.0 * (1.0 - a2 / 30.0 * (1.0 - a2 / 56.0 * (1.0 - a2 / 90.0))),
            1.0 / 6.0 - a2 / 120.0 * (1.0 - a2 / 42.0 * (1.0 - a2 / 72.0 * (1.0 - a2 / 110.0))),
        )
    } else {
        let a = a2.sqrt();
        ((1.0 - a.cos()) / a2, (1.0 - a.sin() / a) / a2)
    }
}

/// The vector `v` rotated by the rotation vector −z (Rodrigues):
/// v − (sin θ/θ)·z×v + ((1 − cos θ)/θ²)·z×(z×v), θ = |z|, the factors by their series for θ < 0.01
/// (a navigation-frame rotation per step is ~1e-6 rad; the truncation is below θ⁶/5040 ≈ 2e-16 there).
#[inline]
fn rotate_by_minus(z: &NavVec, v: &NavVec) -> NavVec {
    let t2 = z.dot(z);
    let (s1, s2) = if t2 < 1e-4 {
        (
            1.0 - t2 / 6.0 * (1.0 - t2 / 20.0),
            0.5 - t2 / 24.0 * (1.0 - t2 / 30.0),
        )
    } else {
        let t = t2.sqrt();
        (t.sin() / t, (1.0 - t.cos()) / t2)
    };
    let zv = z.cross(v);
    *v - zv * s1 + z.cross(&zv) * s2
}

/// Coning-compensated rotation vector φ and the body-frame velocity increment (ν + Δv_rot + Δv_scul) of
/// `dth`, `dvs` (the first j samples of an update), with the cross-product coefficients for j samples.
pub fn body_increments(
    dth: &[Vector3<f64>],
    dvs: &[Vector3<f64>],
    rotation: VelocityRotation,
    prev: Option<(Vector3<f64>, Vector3<f64>)>,
) -> (Vector3<f64>, Vector3<f64>) {
    let n = dth.len();
    let alpha: Vector3<f64> = dth.iter().sum();
    let nu: Vector3<f64> = dvs.iter().sum();
    let (phi, scul) = if n == 1 {
        match prev {
            Some((pth, pdv)) => (
                alpha + pth.cross(&dth[0]) / 12.0,
                (pth.cross(&dvs[0]) + pdv.cross(&dth[0])) / 12.0,
            ),
            None => (alpha, Vector3::zeros()),
        }
    } else {
        let mut s_th = Vector3::zeros();
        let mut s_dv = Vector3::zeros();
        for (i, c) in coefficients::coning(n).iter().enumerate() {
            s_th += dth[i] * *c;
            s_dv += dvs[i] * *c;
        }
        (
            alpha + s_th.cross(&dth[n - 1]),
            s_th.cross(&dvs[n - 1]) + s_dv.cross(&dth[n - 1]),
        )
    };
    let rot = match rotation {
        VelocityRotation::SecondOrder => alpha.cross(&nu) * 0.5,
        VelocityRotation::Exact => {
            let (f1, f2) = rotation_factors(alpha.norm_squared());
            alpha.cross(&nu) * f1 + alpha.cross(&alpha.cross(&nu)) * f2
        }
    };
    (phi, nu + rot + scul)
}

/// The body increments of one update by the polynomial algorithm: the body rate and the specific force
/// taken as the polynomials of degree N − 1 whose integrals over the N sample intervals are the N
/// increments, and the attitude (q̇ = ½ q ⊗ ω) and the body-frame velocity increment (∫ C(t) f dt) integrated
/// along them by classical Runge–Kutta, four steps per sample. Exact for rates and forces that are
/// polynomials of degree N − 1 within the update (to the Runge–Kutta error, ~(ωh/4)⁵), whatever their
/// direction; the coning-optimal cross-product coefficients are not, for N ≥ 3. Time is counted in samples
/// (the increments fix the path, not its pace), so the sample interval drops out. Returns the rotation
/// vector, the velocity increment over the update and the velocity increment over its first `j` samples.
fn polynomial_increments(
    dth: &[Vector3<f64>],
    dvs: &[Vector3<f64>],
    j: usize,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let n = dth.len();
    let minv = coefficients::moment_inverse(n);
    // Polynomial coefficients a_k (rate) and b_k (force): a_k = Σ_i M⁻¹_ki θ_i.
    let mut a = [Vector3::zeros(); coefficients::MAX_SUBSAMPLES];
    let mut b = [Vector3::zeros(); coefficients::MAX_SUBSAMPLES];
    for k in 0..n {
        for i in 0..n {
            a[k] += dth[i] * minv[k][i];
            b[k] += dvs[i] * minv[k][i];
        }
    }
    let eval = |c: &[Vector3<f64>], s: f64| {
        let mut v = Vector3::zeros();
        for ck in c[..n].iter().rev() {
            v = v * s + ck;
        }
        v
    };
    // State: the attitude of the body relative to its start, and the velocity increment in the start frame.
    let deriv = |q: &UnitQuaternion<f64>, s: f64| {
        let w = eval(&a, s);
        let f = eval(&b, s);
        let dq = q.into_inner() * nalgebra::Quaternion::from_imag(w) * 0.5;
        (dq, q * f)
    };
    const STEPS_PER_SAMPLE: usize = 4;
    let h = 1.0 / STEPS_PER_SAMPLE as f64;
    let mut q = UnitQuaternion::identity();
    let mut v = Vector3::zeros();
    let mut v_j = Vector3::zeros();
    for step in 0..n * STEPS_PER_SAMPLE {
        let s = step as f64 * h;
        let advance = |q: &UnitQuaternion<f64>, dq: nalgebra::Quaternion<f64>, k: f64| {
            UnitQuaternion::new_unchecked(q.into_inner() + dq * k)
        };
        let (k1q, k1v) = deriv(&q, s);
        let (k2q, k2v) = deriv(&advance(&q, k1q, 0.5 * h), s + 0.5 * h);
        let (k3q, k3v) = deriv(&advance(&q, k2q, 0.5 * h), s + 0.5 * h);
        let (k4q, k4v) = deriv(&advance(&q, k3q, h), s + h);
        let dq = (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (h / 6.0);
        q = UnitQuaternion::new_normalize(q.into_inner() + dq);
        v += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        if step + 1 == j * STEPS_PER_SAMPLE {
            v_j = v;
        }
    }
    (quaternion_to_rotation_vector(&q), v, v_j)
}

impl Strapdown {
    /// A navigator starting from `initial` with `config`.
    pub fn new(initial: NavState, config: NavConfig) -> Self {
        assert!(
            (1..=coefficients::MAX_SUBSAMPLES).contains(&config.subsamples),
            "subsamples must be 1..=6"
        );
        Self {
            state: initial,
            config,
            prev_dv: None,
            prev_sample: None,
            carried: None,
            updates: 0,
            pos_comp: [0.0; 3],
        }
    }

    /// The current solution.
    pub fn state(&self) -> &NavState {
        &self.state
    }

    /// The configuration.
    pub fn config(&self) -> &NavConfig {
        &self.config
    }

    /// Changes the solution by `f` (a filter feeding its error estimates back); the Earth quantities
    /// carried between updates and the position's summation compensation start afresh from it.
    pub fn correct(&mut self, f: impl FnOnce(&mut NavState)) {
        f(&mut self.state);
        self.carried = None;
        self.pos_comp = [0.0; 3];
    }

    /// Damps the vertical channel toward a reference height `h_ref` over a step of `dt` with a critically
    /// damped loop of time constant `tau`: h −= (2/τ)·δh·dt, v_U −= (1/τ² + 2g/R)·δh·dt, δh = h − h_ref.
    /// (The free channel obeys δḧ = (2g/R)·δh; with the loop, δḧ + (2/τ)·δḣ + δh/τ² = 0.)
    pub fn damp_vertical(&mut self, h_ref: f64, dt: f64, tau: f64) {
        self.carried = None; // the height changes here
        let l = Local::new(self.state.lat, self.state.height);
        let r = (l.rm * l.rn).sqrt() + self.state.height;
        let dh = self.state.height - h_ref;
        self.state.height -= 2.0 / tau * dh * dt;
        let k2 = 1.0 / (tau * tau) + 2.0 * l.gravity() / r;
        self.state.vel -= NavVec::new(0.0, 0.0, k2 * dh * dt);
    }

    /// One update from exactly `config.subsamples` consecutive IMU samples.
    pub fn update(&mut self, samples: &[ImuIncrement]) {
        let n = samples.len();
        // Fewer samples than `subsamples` only for the last update of a file, whose samples do not fill
        // one: the coefficients for that many samples serve.
        assert!(
            (1..=self.config.subsamples).contains(&n),
            "one update takes 1 to `subsamples` samples"
        );
        // Fixed-size buffers: no allocation per update.
        let mut dth_buf = [Vector3::zeros(); coefficients::MAX_SUBSAMPLES];
        let mut dvs_buf = [Vector3::zeros(); coefficients::MAX_SUBSAMPLES];
        for (i, s) in samples.iter().enumerate() {
            dth_buf[i] = *s.dtheta.vector();
            dvs_buf[i] = *s.dvel.vector();
        }
        let (dth, dvs) = (&dth_buf[..n], &dvs_buf[..n]);
        let t_step: f64 = samples.iter().map(|s| s.dt).sum();
        let prev = if self.config.variant == Variant::OnePlusPrevious {
            self.prev_sample
        } else {
            None
        };
        let rotation = self.config.velocity_rotation;
        // The velocity after the first j = ⌊N/2⌋ samples (fraction s of the step), for a three-point
        // position quadrature; none with one sub-sample.
        let j = n / 2;
        let t_j: f64 = samples[..j].iter().map(|s| s.dt).sum();
        let (phi, dv_b, dv_j) = if self.config.variant == Variant::Polynomial {
            polynomial_increments(dth, dvs, j)
        } else {
            let (phi, dv_b) = body_increments(dth, dvs, rotation, prev);
            let dv_j = (j > 0).then(|| body_increments(&dth[..j], &dvs[..j], rotation, prev).1);
            (phi, dv_b, dv_j.unwrap_or_default())
        };
        self.prev_sample = Some((dth[n - 1], dvs[n - 1]));
        let dv_body = BodyVec::from_vector(dv_b);
        let partial = (j > 0).then(|| (BodyVec::from_vector(dv_j), t_j / t_step));

        let s0 = self.state;
        let cnb0 = s0.cnb();
        let dv_sf_b = cnb0 * dv_body;
        // Predictor: mid-point velocity extrapolated from the previous step's change.
        let mut v_mid = match self.prev_dv {
            Some(d) => s0.vel + d * 0.5,
            None => s0.vel,
        };
        let mut v_new = s0.vel;
        let mut zeta = NavVec::zeros();
        // The mid-point position from the predicted mid-point velocity, once per update (the corrector
        // changes it by ~1e-11 rad only where the acceleration jumps); its Earth quantities are reused by
        // both passes, with the inverse radii precomputed (no divisions in the passes).
        let (sin0, cos0, inv_m0) = match self.carried.take() {
            Some(c) if !self.updates.is_multiple_of(LOCAL_REFRESH) => c,
            _ => {
                let l = Local::new(s0.lat, s0.height);
                (l.sin_lat, l.cos_lat, 1.0 / (l.rm + s0.height))
            }
        };
        self.updates += 1;
        // The mid-point latitude needs 1/(R_M + h) only roughly (it moves the radii by ~1e-13): the
        // previous mid-point's serves.
        let dlat_mid = 0.5 * t_step * v_mid.y() * inv_m0;
        let (sm, cm) = offset_sin_cos(sin0, cos0, dlat_mid);
        let mid = Local::from_sin_cos(sm, cm, s0.height + 0.5 * t_step * v_mid.z());
        let inv_m = 1.0 / (mid.rm + mid.height);
        // 1/((R_N + h) cos φ): one division gives both v_E/(R_N+h) (times cos φ) and λ̇ and tan φ/(R_N+h).
        let inv_nc = 1.0 / ((mid.rn + mid.height) * mid.cos_lat);
        let inv_n = inv_nc * mid.cos_lat;
        let w_ie = mid.earth_rate_n();
        let g_n = mid.gravity_n();
        let mut v_part = None;
        for pass in 0..2 {
            // ω^n_en = [−v_N/(R_M+h), v_E/(R_N+h), v_E·tan φ/(R_N+h)].
            let w_en = NavVec::new(
                -v_mid.y() * inv_m,
                v_mid.x() * inv_n,
                v_mid.x() * inv_nc * mid.sin_lat,
            );
            zeta = (w_ie + w_en) * t_step;
            // The ω_in part of the Coriolis term is the rotation of the frame itself: rotate
            // (v + C^n_b·Δv_b) by −ζ exactly; gravity and the remaining −ω_ie×v act along the step,
            // integrated with the frame's rotation to second order (exact for a static vehicle).
            let g_cor = g_n - w_ie.cross(&v_mid);
            // Over a fraction s of the step: rotate by −sζ, integrate g_cor over s·T.
            let advance = |v: NavVec, frac: f64| {
                let z = zeta * frac;
                let g = g_cor - z.cross(&g_cor) * 0.5 + z.cross(&z.cross(&g_cor)) / 6.0;
                rotate_by_minus(&z, &v) + g * (t_step * frac)
            };
            v_new = advance(s0.vel + dv_sf_b, 1.0);
            // The partial velocity is used only by the position rule, after the corrector pass.
            if pass == 1 {
                v_part = partial.map(|(dvj_b, frac)| {
                    let dvj = cnb0 * dvj_b;
                    (advance(s0.vel + dvj, frac), frac)
                });
            }
            // Corrector: the mid-point velocity from both ends.
            v_mid = (s0.vel + v_new) * 0.5;
        }
        self.prev_dv = Some(v_new - s0.vel);

        // Attitude: body rotation φ on the right, navigation-frame rotation ζ on the left.
        let qb = rotation_vector_to_quaternion(&phi);
        let qn = rotation_vector_to_quaternion(zeta.vector());
        let q = qn.inverse() * s0.q * qb;
        // Renormalize by one Newton step, q·(3 − |q|²)/2: the norm drifts by ~1e-16 per update, and the step
        // brings it back to 1 within rounding without a square root.
        let q = q.into_inner();
        let q = UnitQuaternion::new_unchecked(q * (0.5 * (3.0 - q.norm_squared())));

        // Position: ∫v dt over the step by the three-point rule through v(0), v(s·T), v(T), exact for
        // quadratic velocity (Simpson when s = ½); the trapezoid with one sub-sample. Mid-point radii.
        let v_avg = match v_part {
            Some((vs, sf)) => {
                let w1 = 1.0 / (6.0 * sf * (1.0 - sf));
                let w2 = (2.0 - 3.0 * sf) / (6.0 * (1.0 - sf));
                let w0 = 1.0 - w1 - w2;
                s0.vel * w0 + vs * w1 + v_new * w2
            }
            None => (s0.vel + v_new) * 0.5,
        };
        let rate = [v_avg.y() * inv_m, v_avg.x() * inv_nc, v_avg.z()];
        let dlat = rate[0] * t_step;
        let (s1, c1) = offset_sin_cos(sm, cm, dlat - dlat_mid);
        self.carried = Some((s1, c1, inv_m));
        // Compensated (Kahan) summation: the small step added to the large coordinate would otherwise lose
        // its low-order bits, and the rounding would walk the latitude by ~1e-10 m per update.
        let mut pos = [s0.lat, s0.lon, s0.height];
        for (c, d) in [dlat, rate[1] * t_step, rate[2] * t_step]
            .into_iter()
            .enumerate()
        {
            let y = d - self.pos_comp[c];
            let sum = pos[c] + y;
            self.pos_comp[c] = (sum - pos[c]) - y;
            pos[c] = sum;
        }
        self.state = NavState {
            t: samples[n - 1].t,
            lat: pos[0],
            lon: pos[1],
            height: pos[2],
            vel: v_new,
            q,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::rotation_factors;

    #[test]
    fn rotation_factor_series_match_closed_forms() {
        for a in [1e-6f64, 1e-3, 0.05, 0.0999, 0.1001, 0.5] {
            let a2 = a * a;
            let (f1, f2) = rotation_factors(a2);
            let e1 = (1.0 - a.cos()) / a2;
            let e2 = (1.0 - a.sin() / a) / a2;
            // The closed forms lose digits to cancellation at small a; compare where they are good.
            if a > 1e-2 {
                assert!((f1 - e1).abs() < 1e-13, "{a}: {f1} {e1}");
                assert!((f2 - e2).abs() < 1e-11, "{a}: {f2} {e2}");
            }
            // Leading terms: 1/2 − a²/24 and 1/6 − a²/120.
            assert!((f1 - (0.5 - a2 / 24.0)).abs() <= a2 * a2 / 720.0 * 1.01);
            assert!((f2 - (1.0 / 6.0 - a2 / 120.0)).abs() <= a2 * a2 / 5040.0 * 1.01);
        }
    }
}
