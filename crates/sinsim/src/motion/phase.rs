//! A phase: a span of time with constant Euler-angle rates and constant along-track acceleration, whose
//! attitude, velocity and acceleration are closed-form functions of time.

use crate::attitude::{Euler, EulerRates, EulerTrig};
use crate::frames::{BodyVec, Cnb, NavVec};

/// Which part of a segment a phase is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PhasePart {
    /// The whole of a static, uniform, accelerate, decelerate or custom segment.
    Whole,
    /// Roll-in of a turn.
    RollIn,
    /// Steady turn at constant heading rate.
    SteadyTurn,
    /// Roll-out of a turn.
    RollOut,
    /// Pull-up (climb) or push-over (dive).
    PitchIn,
    /// Straight climb or dive at constant flight-path angle.
    SteadyPitch,
    /// Level-off of a climb or pull-out of a dive.
    PitchOut,
}

/// A span of time with constant Euler-angle rates and constant along-track acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phase {
    /// 0-based index of the segment it belongs to.
    pub segment: usize,
    /// Which part of the segment.
    pub part: PhasePart,
    /// Start time [s].
    pub t0: f64,
    /// Duration [s] > 0.
    pub duration: f64,
    /// Speed at the start [m/s].
    pub speed0: f64,
    /// Along-track acceleration [m/s²].
    pub accel: f64,
    /// Euler angles at the start [rad].
    pub euler0: Euler,
    /// Constant Euler-angle rates [rad/s].
    pub rates: EulerRates,
    /// Sines and cosines of `euler0`, reused for the angles that do not move.
    trig0: EulerTrig,
}

/// The closed-form motion at one instant.
#[derive(Debug, Clone, Copy)]
pub struct MotionState {
    /// Along-track speed [m/s].
    pub speed: f64,
    /// Euler angles [rad].
    pub euler: Euler,
    /// C^n_b.
    pub cnb: Cnb,
    /// Velocity vⁿ [m/s].
    pub vel: NavVec,
    /// Acceleration v̇ⁿ (time derivative of the ENU components) [m/s²].
    pub acc: NavVec,
    /// Body rate relative to n, ω^b_nb [rad/s].
    pub omega_nb: BodyVec,
}

impl Phase {
    /// A phase starting at `t0` with speed `speed0` and attitude `euler0`, lasting `duration`, with constant
    /// along-track acceleration `accel` and Euler-angle rates `rates`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        segment: usize,
        part: PhasePart,
        t0: f64,
        duration: f64,
        speed0: f64,
        accel: f64,
        euler0: Euler,
        rates: EulerRates,
    ) -> Self {
        Self {
            segment,
            part,
            t0,
            duration,
            speed0,
            accel,
            euler0,
            rates,
            trig0: EulerTrig::new(&euler0),
        }
    }

    /// End time [s].
    #[inline]
    pub fn end(&self) -> f64 {
        self.t0 + self.duration
    }

    /// Euler angles at `tau` seconds into the phase.
    #[inline]
    pub fn euler_at(&self, tau: f64) -> Euler {
        Euler::new(
            self.euler0.pitch + self.rates.pitch * tau,
            self.euler0.roll + self.rates.roll * tau,
            self.euler0.yaw + self.rates.yaw * tau,
        )
    }

    /// Speed at `tau` seconds into the phase.
    #[inline]
    pub fn speed_at(&self, tau: f64) -> f64 {
        self.speed0 + self.accel * tau
    }

    /// Velocity vⁿ at `tau` seconds into the phase (needs only pitch and yaw).
    #[inline]
    pub fn velocity_at(&self, tau: f64) -> NavVec {
        let e = Euler {
            roll: self.euler0.roll,
            ..self.euler_at(tau)
        };
        let rates = EulerRates {
            roll: 0.0,
            ..self.rates
        };
        let u = EulerTrig::moved(&self.trig0, &e, &rates).forward_n();
        let v = self.speed_at(tau);
        NavVec::new(v * u[0], v * u[1], v * u[2])
    }

    /// The full motion state at `tau` seconds into the phase.
    #[inline]
    pub fn state(&self, tau: f64) -> MotionState {
        let euler = self.euler_at(tau);
        let speed = self.speed_at(tau);
        let trig = EulerTrig::moved(&self.trig0, &euler, &self.rates);
        let u = trig.forward_n();
        let (du_dp, du_dy) = trig.forward_n_partials();
        let (rp, ry) = (self.rates.pitch, self.rates.yaw);
        let a = self.accel;
        let acc = |i: usize| a * u[i] + speed * (rp * du_dp[i] + ry * du_dy[i]);
        MotionState {
            speed,
            euler,
            cnb: trig.cnb(),
            vel: NavVec::new(speed * u[0], speed * u[1], speed * u[2]),
            acc: NavVec::new(acc(0), acc(1), acc(2)),
            omega_nb: trig.body_rate(&self.rates),
        }
    }

    /// Height gained over the phase, ∫ v(τ) sin θ(τ) dτ [m], by composite 5-point Gauss–Legendre quadrature
    /// with panels short enough (|θ̇|·panel ≤ 0.1 rad) that the error is below 1e-15 relative.
    pub fn height_gain(&self) -> f64 {
        const X: [f64; 5] = [
            -0.906_179_845_938_664,
            -0.538_469_310_105_683,
            0.0,
            0.538_469_310_105_683,
            0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.236_926_885_056_189,
            0.478_628_670_499_366,
            0.568_888_888_888_889,
            0.478_628_670_499_366,
            0.236_926_885_056_189,
        ];
        let panels = ((self.rates.pitch.abs() * self.duration / 0.1).ceil() as usize).max(1);
        let h = self.duration / panels as f64;
        let mut sum = 0.0;
        for p in 0..panels {
            let mid = (p as f64 + 0.5) * h;
            for (x, w) in X.iter().zip(W) {
                let tau = mid + 0.5 * h * x;
                sum += w * self.speed_at(tau) * (self.euler0.pitch + self.rates.pitch * tau).sin();
            }
        }
        0.5 * h * sum
    }
}
