//! The truth generator: exact position, velocity and attitude on WGS-84, and the exact ideal IMU
//! increments Δθ = ∫ω^b_ib dt and Δv = ∫f^b dt over every sample interval, streamed sample by sample.
//!
//! Attitude and velocity come in closed form from the [`MotionPlan`]. Position (φ, λ, h) solves
//! φ̇ = v_N/(R_M+h), λ̇ = v_E/((R_N+h)cos φ), ḣ = v_U (paper, module 2) with the 3-stage Gauss–Legendre
//! collocation method (implicit Runge–Kutta of order 6), whose nodes also carry the 3-point Gauss–Legendre
//! quadrature (order 6) of the sensed rates (paper, module 3):
//! ω^b_ib = C^b_n(ω^n_ie + ω^n_en) + ω^b_nb and f^b = C^b_n(v̇ⁿ + (2ω^n_ie + ω^n_en) × vⁿ − gⁿ).
//! Every sample interval is split at phase boundaries, so each quadrature sees a smooth integrand: an
//! interval that straddles a boundary is as exact as any other. `docs/truth.md` gives the residuals.

use crate::earth::Local;
use crate::frames::BodyVec;
use crate::motion::{MotionPlan, MotionState, Phase, PlanTail};
use crate::records::{ImuIncrement, Sample, TruthState};
use std::fmt;

/// Why generation stopped early.
#[derive(Debug, Clone, PartialEq)]
pub enum TrajectoryError {
    /// The trajectory came too close to a pole, where the local-level frame is singular.
    NearPole {
        /// Time [s].
        t: f64,
        /// Latitude reached [deg].
        lat_deg: f64,
    },
}

impl fmt::Display for TrajectoryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NearPole { t, lat_deg } => write!(
                f,
                "the trajectory reaches latitude {lat_deg:.4}° at t = {t} s; allowed: |latitude| < {MAX_LAT_DEG}° \
                 (the East-North-Up frame is singular at the poles)"
            ),
        }
    }
}

impl std::error::Error for TrajectoryError {}

/// Largest Euler-angle change in one quadrature step [rad]. The 3-point Gauss–Legendre rule integrates
/// sin(ωt) over a step h with relative error about (ωh)⁶/2 016 000: below 1e-14 at ωh = 0.05.
const MAX_ANGLE_PER_STEP: f64 = 0.05;

/// The Gauss–Legendre steps the generator takes over `phases` whatever its rate: each phase's
/// duration over its longest step (a sway's is a 200th of its period) or its fastest rotation's
/// 0.05 rad. A run at rate r takes about max(this, duration·r) steps, and flying a plan at 1 Hz (the
/// pole check of `preflight`) about this many: the work of a fast sway, which the sample count does
/// not see.
pub fn quadrature_steps(phases: &[crate::motion::Phase]) -> f64 {
    phases
        .iter()
        .map(|p| {
            let d = p.end() - p.t0;
            (d * p.max_rate() / MAX_ANGLE_PER_STEP).max(d / p.max_step())
        })
        .filter(|x| !x.is_nan())
        .sum()
}

/// Largest |latitude| [deg] the generator accepts.
pub const MAX_LAT_DEG: f64 = 89.99;

/// Gauss–Legendre 3-stage nodes c_i, weights b_i and collocation matrix a_ij (Butcher 1964).
mod gl3 {
    const S: f64 = 0.387_298_334_620_741_7; // √15/10
    const S15: f64 = 0.258_198_889_747_161_1; // √15/15
    const S24: f64 = 0.161_374_306_091_976; // √15/24
    const S30: f64 = 0.129_099_444_873_580_5; // √15/30
    pub const C: [f64; 3] = [0.5 - S, 0.5, 0.5 + S];
    pub const B: [f64; 3] = [5.0 / 18.0, 4.0 / 9.0, 5.0 / 18.0];
    pub const A: [[f64; 3]; 3] = [
        [5.0 / 36.0, 2.0 / 9.0 - S15, 5.0 / 36.0 - S30],
        [5.0 / 36.0 + S24, 2.0 / 9.0, 5.0 / 36.0 - S24],
        [5.0 / 36.0 + S30, 2.0 / 9.0 + S15, 5.0 / 36.0],
    ];
}

/// Sensed angular rate ω^b_ib and specific force f^b for a motion state at a position.
#[inline]
pub fn sensed(m: &MotionState, local: &Local) -> (BodyVec, BodyVec) {
    let w_ie = local.earth_rate_n();
    let w_en = local.transport_rate_n(&m.vel);
    let w_in = w_ie + w_en;
    let omega = m.cnb.transpose_mul(&w_in) + m.omega_nb;
    let f_n = m.acc + (w_ie + w_in).cross(&m.vel) - local.gravity_n();
    (omega, m.cnb.transpose_mul(&f_n))
}

/// Streams the truth and the ideal IMU increments of a [`MotionPlan`] at a fixed rate.
///
/// Samples are at t_k = k/rate for k = 1…N with N = ⌊duration·rate⌋ (a trailing part of a sample interval is
/// not output). Memory does not grow with the run: the generator holds only the plan and the current state.
#[derive(Debug, Clone)]
pub struct TruthGenerator {
    phases: Vec<Phase>,
    rate_hz: f64,
    n_samples: u64,
    k: u64,
    phase: usize,
    /// (φ, λ, h) at the last output time.
    pos: [f64; 3],
    /// Kahan compensation of `pos`: the low-order bits lost when adding each step's small increment to
    /// the large coordinate (without it, rounding would walk the latitude by ~1e-10 m per step).
    pos_comp: [f64; 3],
    t: f64,
    failed: bool,
}

/// The samples at `rate_hz` in `duration` seconds, tolerating the rounding of durations that are
/// meant to be whole multiples of the sample interval.
fn samples_in(duration: f64, rate_hz: f64) -> u64 {
    let x = duration * rate_hz;
    (x + 1e-9 * x.max(1.0)).floor() as u64
}

impl TruthGenerator {
    /// A generator for `plan` at `rate_hz` samples per second.
    pub fn new(plan: &MotionPlan, rate_hz: f64) -> Self {
        assert!(
            rate_hz > 0.0 && rate_hz.is_finite(),
            "rate must be positive"
        );
        let n_samples = samples_in(plan.duration(), rate_hz);
        let pos = [plan.lat0, plan.lon0, plan.height0];
        Self {
            phases: plan.phases.clone(),
            rate_hz,
            n_samples,
            k: 0,
            phase: 0,
            pos,
            pos_comp: [0.0; 3],
            t: 0.0,
            failed: false,
        }
    }

    /// Continues with `tail` (planned by [`MotionPlan::plan_from`] on the plan this generator flies) in
    /// place of the phases from `tail.first_phase()` on. The motion already generated must stay as it
    /// was: the phases up to the current one the same ([`Phase::continues_as`]), the current one
    /// possibly longer (a command still held in the window's live mode). Those keep their exact values,
    /// so the stream goes on without a seam; the phases after come from the tail. Fails, changing
    /// nothing, otherwise. The cost is that of the tail, not of the plan.
    pub fn splice(&mut self, tail: &PlanTail) -> Result<(), String> {
        let (first, new) = (tail.first_phase(), tail.phases());
        if first > self.phases.len() {
            return Err(format!(
                "the new motion starts at phase {} of a plan of {} phases",
                first + 1,
                self.phases.len()
            ));
        }
        let n_samples = samples_in(tail.end(), self.rate_hz);
        if n_samples < self.k {
            return Err(format!(
                "the new motion ends at t = {} s, before t = {} s, which is already generated",
                tail.end(),
                self.t
            ));
        }
        // A sample that ends on a phase's end to rounding (the end a little before the sample time) has
        // stepped into the next phase by a rounding error; that next phase is not flown yet.
        while self.phase > 0 && self.phases[self.phase].t0 >= self.t - 1e-9 {
            self.phase -= 1;
        }
        if self.k == 0 || first > self.phase {
            self.phases.truncate(first);
            self.phases.extend_from_slice(new);
            self.n_samples = n_samples;
            return Ok(());
        }
        for i in first..=self.phase {
            let Some(p) = new.get(i - first) else {
                return Err(format!(
                    "the new motion ends before t = {} s, which is already generated",
                    self.t
                ));
            };
            let (old, d) = (&self.phases[i], p.duration);
            let same_length = i == self.phase || (old.duration - d).abs() <= 1e-12 * d.max(1e-3);
            if !(old.continues_as(p) && same_length) {
                return Err(format!(
                    "the new motion changes phase {} (from t = {} s), which is already generated",
                    i + 1,
                    self.phases[i].t0
                ));
            }
        }
        let now = &new[self.phase - first];
        if now.end() < self.t - 1e-9 {
            return Err(format!(
                "the new motion ends phase {} at t = {} s, before t = {} s, which is already generated",
                self.phase + 1,
                now.end(),
                self.t
            ));
        }
        self.phases[self.phase].duration = now.duration;
        self.phases.truncate(self.phase + 1);
        self.phases
            .extend_from_slice(&new[self.phase + 1 - first..]);
        self.n_samples = n_samples;
        Ok(())
    }

    /// Number of samples (IMU intervals) the generator will produce.
    pub fn sample_count(&self) -> u64 {
        self.n_samples
    }

    /// The sample rate [Hz].
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// The truth at t = 0.
    pub fn initial(&self) -> TruthState {
        let p = &self.phases[0];
        TruthState {
            t: 0.0,
            lat: self.pos[0],
            lon: self.pos[1],
            height: self.pos[2],
            vel: p.velocity_at(0.0),
            attitude: p.euler_at(0.0),
        }
    }

    /// One Gauss–Legendre step of length `h` from `tau0` into `phase`, adding the increments into `acc`.
    #[allow(clippy::needless_range_loop)] // the stage index i and the component index c read as in the textbook
    fn step(&mut self, phase_idx: usize, tau0: f64, h: f64, acc: &mut (BodyVec, BodyVec)) {
        let phase = &self.phases[phase_idx];
        // An array literal, not `[0, 1, 2].map(..)`: `map` builds the 200-byte states through a memcpy each
        // (17 % of the generator's time in a profile).
        let states = [
            phase.state(tau0 + gl3::C[0] * h),
            phase.state(tau0 + gl3::C[1] * h),
            phase.state(tau0 + gl3::C[2] * h),
        ];
        let y0 = self.pos;
        // Collocation: Y_i = y0 + h Σ_j a_ij F(t_j, Y_j), y1 = y0 + h Σ_j b_j F(t_j, Y_j), F = (φ̇, λ̇, ḣ).
        // F does not depend on λ, depends on (φ, h) only through the radii (∂F/∂φ ~ 1e-9/s, ∂F/∂h ~ 1e-11/s
        // at 300 m/s), and ḣ = v_U is known. So one fixed-point round from the guess (φ0, h0 + c_i·h·v_U)
        // leaves stage errors below 1e-16 rad at 200 Hz, and a second evaluation gives y1 (docs/truth.md).
        let base = Local::new(y0[0], y0[2]);
        let mut f = [[0.0; 3]; 3];
        for i in 0..3 {
            let guess = Local {
                height: y0[2] + gl3::C[i] * h * states[i].vel.z(),
                ..base
            };
            f[i] = guess.position_rate(&states[i].vel);
        }
        let mut locals = [base; 3];
        let mut f1 = [[0.0; 3]; 3];
        for i in 0..3 {
            let stage = |c: usize| h * (0..3).map(|j| gl3::A[i][j] * f[j][c]).sum::<f64>();
            locals[i] = base.offset(stage(0), y0[2] + stage(2));
            f1[i] = locals[i].position_rate(&states[i].vel);
        }
        for c in 0..3 {
            let delta = h * (0..3).map(|j| gl3::B[j] * f1[j][c]).sum::<f64>();
            // Kahan summation: pos + comp carries the position to well below one ulp of pos.
            let d = delta - self.pos_comp[c];
            let sum = self.pos[c] + d;
            self.pos_comp[c] = (sum - self.pos[c]) - d;
            self.pos[c] = sum;
        }
        for i in 0..3 {
            let (w, sf) = sensed(&states[i], &locals[i]);
            acc.0 += w * (h * gl3::B[i]);
            acc.1 += sf * (h * gl3::B[i]);
        }
    }
}

impl Iterator for TruthGenerator {
    type Item = Result<Sample, TrajectoryError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed || self.k >= self.n_samples {
            return None;
        }
        self.k += 1;
        let t_end = self.k as f64 / self.rate_hz;
        let mut acc = (BodyVec::zeros(), BodyVec::zeros());
        let mut t = self.t;
        loop {
            let last = self.phase + 1 == self.phases.len();
            let p = &self.phases[self.phase];
            let (t0, p_end) = (p.t0, p.end());
            let stop = if !last && p_end < t_end { p_end } else { t_end };
            if stop > t {
                // Keep each Gauss–Legendre step within MAX_ANGLE_PER_STEP of Euler-angle change, where its
                // relative error is below 1e-14 (a 6 rad/s roll at 10 Hz needs 12 steps; 200 Hz flight, 1),
                // and split the interval where a smoothing window starts or ends (the motion is C² there).
                let (fastest, longest) = (p.max_rate(), p.max_step());
                let mut cuts = [stop; 3];
                let mut n_cuts = 0;
                for b in p.breaks().filter(|b| *b > t && *b < stop) {
                    cuts[n_cuts] = b;
                    n_cuts += 1;
                }
                n_cuts += 1;
                let mut a = t;
                for &cut in &cuts[..n_cuts] {
                    let n = ((fastest * (cut - a) / MAX_ANGLE_PER_STEP)
                        .max((cut - a) / longest)
                        .ceil() as usize)
                        .max(1);
                    let h = (cut - a) / n as f64;
                    for i in 0..n {
                        self.step(self.phase, a - t0 + i as f64 * h, h, &mut acc);
                    }
                    a = cut;
                }
                t = stop;
            }
            if stop >= t_end {
                break;
            }
            self.phase += 1;
        }
        let p = &self.phases[self.phase];
        let tau = t_end - p.t0;
        let truth = TruthState {
            t: t_end,
            lat: self.pos[0],
            lon: self.pos[1],
            height: self.pos[2],
            vel: p.velocity_at(tau),
            attitude: p.euler_at(tau),
        };
        let dt = t_end - self.t;
        self.t = t_end;
        if truth.lat.to_degrees().abs() > MAX_LAT_DEG {
            self.failed = true;
            return Some(Err(TrajectoryError::NearPole {
                t: t_end,
                lat_deg: truth.lat.to_degrees(),
            }));
        }
        Some(Ok(Sample {
            truth,
            imu: ImuIncrement {
                t: t_end,
                dt,
                dtheta: acc.0,
                dvel: acc.1,
            },
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::gl3;

    #[test]
    fn gauss_legendre_tableau_is_consistent() {
        // Order conditions: Σ_j a_ij = c_i (stage consistency), Σ b_i c_i^k = 1/(k+1) for k < 6,
        // Σ_j a_ij c_j^k = c_i^(k+1)/(k+1) for k < 3 (stage order 3).
        for i in 0..3 {
            let row: f64 = gl3::A[i].iter().sum();
            assert!((row - gl3::C[i]).abs() < 1e-15);
            for k in 0..3 {
                let s: f64 = (0..3).map(|j| gl3::A[i][j] * gl3::C[j].powi(k)).sum();
                assert!((s - gl3::C[i].powi(k + 1) / (k + 1) as f64).abs() < 1e-15);
            }
        }
        for k in 0..6 {
            let s: f64 = (0..3).map(|i| gl3::B[i] * gl3::C[i].powi(k)).sum();
            assert!((s - 1.0 / (k + 1) as f64).abs() < 1e-15, "k = {k}");
        }
    }
}
