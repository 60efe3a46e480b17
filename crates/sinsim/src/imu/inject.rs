//! Applying the error model to ideal increments, sample by sample (`docs/imu-errors.md`).
//!
//! For each triad and each sample interval of length Δt, with true increments x (Δθ or Δv):
//! 1. scale factor and misalignment: y = (I + S + S_on + M)·x (S_on the turn-on scale-factor error,
//!    diagonal, drawn once per run);
//! 2. biases: y += (b + b_on + b_GM,k + b_RW,k)·Δt (constant, turn-on, Gauss–Markov, random walk; the
//!    processes are held over the interval and advanced after it);
//! 3. gyros only: g-sensitivity y += G·Δv (G times the true specific-force increment);
//! 4. white noise: y += N·√Δt·w (N the ARW or VRW density);
//! 5. saturation: y is clipped to ±range·Δt;
//! 6. quantization: r = y + carry, out = q·round(r/q), carry = r − out (no drift: the sum of the outputs
//!    stays within one step of the sum of the inputs).
//!
//! Then b_GM,k+1 = e^(−Δt/τ)·b_GM,k + σ·√(1 − e^(−2Δt/τ))·w (exact discretization, stationary from the first
//! sample) and b_RW,k+1 = b_RW,k + K·√Δt·w.

use super::model::{ImuErrorModel, TriadErrors};
use super::noise::{NoiseStream, Term, Triad};
use crate::frames::BodyVec;
use crate::records::ImuIncrement;
use nalgebra::{Matrix3, Vector3};

/// The per-axis state of the random processes.
#[derive(Debug, Clone)]
struct Axis {
    turn_on: f64,
    gm: f64,
    rw: f64,
    carry: f64,
    white: NoiseStream,
    gm_noise: NoiseStream,
    rw_noise: NoiseStream,
}

#[derive(Debug, Clone)]
struct TriadState {
    errors: TriadErrors,
    matrix: Matrix3<f64>,
    /// The turn-on scale-factor errors drawn for this run.
    turn_on_scale: [f64; 3],
    axes: [Axis; 3],
    /// Δt for which `phi` and `gm_gain` were computed.
    cached_dt: f64,
    phi: [f64; 3],
    gm_gain: [f64; 3],
    inv_lsb: [f64; 3],
}

/// Rounds to the nearest integer, ties to even, for |x| < 2⁵¹ (adding and subtracting 1.5·2⁵² makes the
/// FPU round; this avoids a libm call on targets without SSE4.1). Larger |x| are returned as they are, which
/// is already an integer.
#[inline]
fn round_half_even(x: f64) -> f64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²
    if x.abs() < 2_251_799_813_685_248.0 {
        (x + MAGIC) - MAGIC
    } else {
        x.round()
    }
}

impl TriadState {
    fn new(errors: &TriadErrors, seed: u64, triad: Triad) -> Self {
        let axes = [0, 1, 2].map(|a| {
            let mut turn = NoiseStream::new(seed, triad, a, Term::TurnOn);
            let mut gm_noise = NoiseStream::new(seed, triad, a, Term::GaussMarkov);
            Axis {
                turn_on: errors.turn_on_sigma[a] * turn.normal(),
                gm: errors.gm_sigma[a] * gm_noise.normal(),
                rw: 0.0,
                carry: 0.0,
                white: NoiseStream::new(seed, triad, a, Term::White),
                gm_noise,
                rw_noise: NoiseStream::new(seed, triad, a, Term::RandomWalk),
            }
        });
        let turn_on_scale = std::array::from_fn(|a| {
            let sigma = errors.turn_on_scale_sigma[a];
            if sigma > 0.0 {
                sigma * NoiseStream::turn_on_scale(seed, triad, a).normal()
            } else {
                0.0
            }
        });
        let matrix =
            errors.scale_misalign_matrix() + Matrix3::from_diagonal(&Vector3::from(turn_on_scale));
        Self {
            errors: errors.clone(),
            matrix,
            turn_on_scale,
            axes,
            cached_dt: f64::NAN,
            phi: [0.0; 3],
            gm_gain: [0.0; 3],
            inv_lsb: errors.lsb.map(|q| if q > 0.0 { 1.0 / q } else { 0.0 }),
        }
    }

    /// Steps 1, 2, 4, 5, 6 for one interval; `extra` is added after step 2 (the g-sensitivity).
    #[inline]
    fn apply(&mut self, x: &Vector3<f64>, extra: &Vector3<f64>, dt: f64) -> Vector3<f64> {
        if dt != self.cached_dt {
            for a in 0..3 {
                let phi = (-dt / self.errors.gm_tau[a]).exp();
                self.phi[a] = phi;
                self.gm_gain[a] = self.errors.gm_sigma[a] * (1.0 - phi * phi).sqrt();
            }
            self.cached_dt = dt;
        }
        let e = &self.errors;
        let sqrt_dt = dt.sqrt();
        let y = self.matrix * x + extra;
        let mut out = Vector3::zeros();
        for a in 0..3 {
            let s = &mut self.axes[a];
            let mut v = y[a] + (e.bias[a] + s.turn_on + s.gm + s.rw) * dt;
            if e.white[a] > 0.0 {
                v += e.white[a] * sqrt_dt * s.white.normal();
            }
            let limit = e.range[a] * dt;
            v = v.clamp(-limit, limit);
            if e.lsb[a] > 0.0 {
                let r = v + s.carry;
                v = e.lsb[a] * round_half_even(r * self.inv_lsb[a]);
                s.carry = r - v;
            }
            out[a] = v;
            if e.gm_sigma[a] > 0.0 {
                s.gm = self.phi[a] * s.gm + self.gm_gain[a] * s.gm_noise.normal();
            }
            if e.random_walk[a] > 0.0 {
                s.rw += e.random_walk[a] * sqrt_dt * s.rw_noise.normal();
            }
        }
        out
    }
}

/// Corrupts ideal increments with an [`ImuErrorModel`], streaming, reproducibly for a seed.
#[derive(Debug, Clone)]
pub struct ErrorInjector {
    gyro: TriadState,
    accel: TriadState,
    g_sensitivity: Matrix3<f64>,
}

impl ErrorInjector {
    /// An injector for `model` whose random terms are drawn from streams keyed by `seed`.
    pub fn new(model: &ImuErrorModel, seed: u64) -> Self {
        Self {
            gyro: TriadState::new(&model.gyro, seed, Triad::Gyro),
            accel: TriadState::new(&model.accel, seed, Triad::Accel),
            g_sensitivity: model.g_sensitivity,
        }
    }

    /// The turn-on biases drawn for this run: (gyro [rad/s], accel [m/s²]).
    pub fn turn_on_biases(&self) -> ([f64; 3], [f64; 3]) {
        (
            self.gyro.axes.each_ref().map(|a| a.turn_on),
            self.accel.axes.each_ref().map(|a| a.turn_on),
        )
    }

    /// The scale-factor errors of this run: the constant part plus the turn-on draw, per axis (gyro,
    /// accel) [-].
    pub fn scale_factors(&self) -> ([f64; 3], [f64; 3]) {
        let of = |t: &TriadState| std::array::from_fn(|a| t.errors.scale[a] + t.turn_on_scale[a]);
        (of(&self.gyro), of(&self.accel))
    }

    /// The biases as they are now: constant + turn-on + Gauss–Markov + random walk, per axis (gyro
    /// [rad/s], accel [m/s²]).
    pub fn current_biases(&self) -> ([f64; 3], [f64; 3]) {
        let now = |t: &TriadState| {
            std::array::from_fn(|a| {
                let s = &t.axes[a];
                t.errors.bias[a] + s.turn_on + s.gm + s.rw
            })
        };
        (now(&self.gyro), now(&self.accel))
    }

    /// The measured increments for the true increments `ideal` (same time and interval).
    #[inline]
    pub fn apply(&mut self, ideal: &ImuIncrement) -> ImuIncrement {
        let dt = ideal.dt;
        let dth = ideal.dtheta.vector();
        let dv = ideal.dvel.vector();
        let g_term = self.g_sensitivity * dv;
        let gyro = self.gyro.apply(dth, &g_term, dt);
        let accel = self.accel.apply(dv, &Vector3::zeros(), dt);
        ImuIncrement {
            t: ideal.t,
            dt,
            dtheta: BodyVec::from_vector(gyro),
            dvel: BodyVec::from_vector(accel),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::round_half_even;

    #[test]
    fn rounding() {
        for (x, r) in [
            (0.5, 0.0),
            (1.5, 2.0),
            (-2.5, -2.0),
            (2.4999, 2.0),
            (-7.6, -8.0),
            (1e17, 1e17),
        ] {
            assert_eq!(round_half_even(x), r, "{x}");
        }
    }
}
