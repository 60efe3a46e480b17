//! A phase: a span of time with constant Euler-angle rates and constant along-track acceleration, whose
//! attitude, velocity and acceleration are closed-form functions of time.
//!
//! With smoothing, the jump of the rates and of the acceleration where two phases meet is spread over a
//! window of width w centred on the boundary: the rate follows r₋ + Δr·S(y), y = (t − t_b)/w + ½ ∈ [0, 1],
//! with the quintic smoothstep S(y) = 10y³ − 15y⁴ + 6y⁵ (rate C², angle C³). S(y) + S(1 − y) = 1, so the
//! rate integrates over the window to what the jump gives: the angle equals the unsmoothed one outside
//! the windows, and every segment keeps its heading change, bank, climb angle and speed change exactly.
//! Inside, the angle is the unsmoothed one plus Δr·w·D(x), x = y − ½, D(x) = P(y) − max(0, x) with
//! P(y) = ∫₀ʸ S = y⁴(5/2 − 3y + y²): still a closed form. The speed is smoothed the same way.
//!
//! A sway phase (a moored ship, a vehicle with its engine running) is the other closed form: each Euler
//! angle oscillates about its start, e_i(τ) = e_i0 + A_i·sin(ω_i τ), at a fixed position but for the
//! heave h(τ) = H·(1 − cos ω_h τ) (at rest at both ends of a whole number of heave periods).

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
    /// A swaying base.
    Sway,
    /// Pull-up (climb) or push-over (dive).
    PitchIn,
    /// Straight climb or dive at constant flight-path angle.
    SteadyPitch,
    /// Level-off of a climb or pull-out of a dive.
    PitchOut,
}

impl PhasePart {
    /// The part in words, for messages.
    pub fn describe(self) -> &'static str {
        match self {
            PhasePart::Whole => "phase",
            PhasePart::RollIn => "roll-in",
            PhasePart::SteadyTurn => "steady turn",
            PhasePart::RollOut => "roll-out",
            PhasePart::Sway => "sway",
            PhasePart::PitchIn => "pull-up (push-over)",
            PhasePart::SteadyPitch => "straight climb (dive)",
            PhasePart::PitchOut => "level-off (pull-out)",
        }
    }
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
    /// The smoothed change at the start (the jump from the previous phase), if any.
    blend_in: Option<Blend>,
    /// The smoothed change at the end (the jump to the next phase), if any.
    blend_out: Option<Blend>,
    /// Non-zero for each angle that moves somewhere in the phase (its rate, or a blend, is non-zero).
    moving: EulerRates,
    /// The oscillation of a sway phase.
    sway: Option<Sway>,
}

/// The oscillation of a sway phase: Euler angles e_i0 + A_i·sin(ω_i τ), height h0 + H·(1 − cos ω_h τ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sway {
    /// Amplitudes [pitch, roll, yaw] [rad].
    pub amplitude: [f64; 3],
    /// Angular frequencies 2π/period [pitch, roll, yaw] [rad/s].
    pub omega: [f64; 3],
    /// Heave amplitude H [m] (the height swings between h0 and h0 + 2H).
    pub heave: f64,
    /// Heave angular frequency [rad/s].
    pub heave_omega: f64,
}

impl Sway {
    /// The angle offsets and their rates at `tau`.
    #[inline]
    fn at(&self, tau: f64) -> ([f64; 3], [f64; 3]) {
        let mut e = [0.0; 3];
        let mut r = [0.0; 3];
        for i in 0..3 {
            if self.amplitude[i] != 0.0 {
                let (s, c) = (self.omega[i] * tau).sin_cos();
                e[i] = self.amplitude[i] * s;
                r[i] = self.amplitude[i] * self.omega[i] * c;
            }
        }
        (e, r)
    }

    /// The heave's vertical velocity and acceleration at `tau`.
    #[inline]
    fn heave_at(&self, tau: f64) -> (f64, f64) {
        if self.heave == 0.0 {
            return (0.0, 0.0);
        }
        let w = self.heave_omega;
        let (s, c) = (w * tau).sin_cos();
        (self.heave * w * s, self.heave * w * w * c)
    }
}

/// A jump of the Euler-angle rates and of the along-track acceleration between two phases, spread over a
/// window of `width` seconds centred on their boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blend {
    /// The jump of the rates (next − previous) [rad/s].
    pub rates: EulerRates,
    /// The jump of the acceleration (next − previous) [m/s²].
    pub accel: f64,
    /// The window's width [s].
    pub width: f64,
}

/// The quintic smoothstep S(y) = 10y³ − 15y⁴ + 6y⁵ on [0, 1].
#[inline]
fn smoothstep(y: f64) -> f64 {
    y * y * y * (10.0 + y * (-15.0 + 6.0 * y))
}

/// P(y) = ∫₀ʸ S = y⁴(5/2 − 3y + y²).
#[inline]
fn smoothstep_integral(y: f64) -> f64 {
    let y2 = y * y;
    y2 * y2 * (2.5 + y * (-3.0 + y))
}

/// The smoothed minus the unsmoothed (rate factor, angle factor) at `tau` into a phase of `duration`:
/// the rate is r + Σ Δr·f and the angle e₀ + r·τ + Σ Δr·w·g over the phase's blends.
#[inline]
fn blend_factors(b: &Blend, tau: f64, duration: f64, at_start: bool) -> Option<(f64, f64)> {
    let w = b.width;
    if at_start {
        // The window's second half: x = τ/w ∈ [0, ½], the jump already taken by the unsmoothed rate.
        (tau < 0.5 * w).then(|| {
            let y = tau / w + 0.5;
            (smoothstep(y) - 1.0, smoothstep_integral(y) - (y - 0.5))
        })
    } else {
        // The window's first half: x = (τ − d)/w ∈ [−½, 0], the jump still ahead.
        let x = (tau - duration) / w;
        (x > -0.5).then(|| {
            let y = x + 0.5;
            (smoothstep(y), smoothstep_integral(y))
        })
    }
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
            blend_in: None,
            blend_out: None,
            moving: rates,
            sway: None,
        }
    }

    /// A sway phase at rest from `t0` for `duration`, oscillating about `euler0` as `sway` says.
    pub fn sway(segment: usize, t0: f64, duration: f64, euler0: Euler, sway: Sway) -> Self {
        let mut p = Self::new(
            segment,
            PhasePart::Sway,
            t0,
            duration,
            0.0,
            0.0,
            euler0,
            EulerRates::default(),
        );
        let rate = |i: usize| sway.amplitude[i] * sway.omega[i];
        p.moving = EulerRates {
            pitch: rate(0),
            roll: rate(1),
            yaw: rate(2),
        };
        p.sway = Some(sway);
        p
    }

    /// Whether `other` is this phase with another duration, to rounding: the same segment part, its
    /// start time, speed, angles, rates and acceleration within 1e-12 (relative) of these, no
    /// smoothing, the same sway. A held turn's rate is its angle over its duration, and its bank follows
    /// from the rate, so both round differently in the last bit as the turn grows.
    pub fn continues_as(&self, other: &Phase) -> bool {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1e-3);
        let (e, f) = (&self.euler0, &other.euler0);
        self.segment == other.segment
            && self.part == other.part
            && close(self.t0, other.t0)
            && close(self.speed0, other.speed0)
            && close(e.pitch, f.pitch)
            && close(e.roll, f.roll)
            && close(e.yaw, f.yaw)
            && close(self.accel, other.accel)
            && close(self.rates.pitch, other.rates.pitch)
            && close(self.rates.roll, other.rates.roll)
            && close(self.rates.yaw, other.rates.yaw)
            && self.blend_in.is_none()
            && self.blend_out.is_none()
            && other.blend_in.is_none()
            && other.blend_out.is_none()
            && self.sway == other.sway
    }

    /// The phase's oscillation, if it is a sway phase.
    pub fn sway_motion(&self) -> Option<&Sway> {
        self.sway.as_ref()
    }

    /// Spreads the jumps at the phase's start (`blend_in`, from the previous phase) and end (`blend_out`,
    /// to the next) over their windows. The caller checks that the half-windows fit in the phase.
    pub(crate) fn set_blends(&mut self, blend_in: Option<Blend>, blend_out: Option<Blend>) {
        self.blend_in = blend_in;
        self.blend_out = blend_out;
        let mut m = self.rates;
        for b in [blend_in, blend_out].into_iter().flatten() {
            m.pitch = m.pitch.abs() + b.rates.pitch.abs();
            m.roll = m.roll.abs() + b.rates.roll.abs();
            m.yaw = m.yaw.abs() + b.rates.yaw.abs();
        }
        self.moving = m;
    }

    /// Whether the phase's start or end is smoothed.
    pub fn is_blended(&self) -> bool {
        self.blend_in.is_some() || self.blend_out.is_some()
    }

    /// The times inside the phase where a smoothing window starts or ends (the integrand is C² there,
    /// not smoother: quadratures split at them). Empty without smoothing.
    pub fn breaks(&self) -> impl Iterator<Item = f64> + '_ {
        let a = self.blend_in.map(|b| self.t0 + 0.5 * b.width);
        let b = self.blend_out.map(|b| self.end() - 0.5 * b.width);
        a.into_iter()
            .chain(b)
            .filter(move |t| *t > self.t0 && *t < self.end())
    }

    /// The longest quadrature step that resolves the smoothing windows [s] (infinite without smoothing).
    ///
    /// Inside a window of width w the rate is a quintic in time, and the 3-point Gauss–Legendre error of a
    /// step h grows as (h/w)⁷ times the window's swing: measured, about 5e-4·(h/w)⁷·|Δr|·w rad per step for
    /// the angle increment and v times that for the velocity increment (|Δr| the rate jump, v the speed;
    /// |Δa|·w for an acceleration jump). Steps of w/n with n = (5e11·swing)^(1/7) keep it below 1e-15:
    /// n ≈ 76 for a 0.5 s window around a 0.3 rad/s roll-in at 200 m/s (no extra step at 200 Hz), n ≈ 90
    /// for a 0.1 s window around a 12 rad/s jump at 80 m/s.
    pub fn max_step(&self) -> f64 {
        if let Some(s) = &self.sway {
            // 3-point Gauss–Legendre on a sinusoid: error ~ (ωh)⁷/2e6 of the swing; 200 steps per
            // period (ωh = 0.031) leave it below 1e-16.
            let fastest = s
                .omega
                .iter()
                .chain([&s.heave_omega])
                .fold(0.0f64, |m, w| m.max(*w));
            return if fastest > 0.0 {
                std::f64::consts::TAU / fastest / 200.0
            } else {
                f64::INFINITY
            };
        }
        let v = (self.speed0.abs() + self.accel.abs() * self.duration).max(1.0);
        [self.blend_in, self.blend_out]
            .into_iter()
            .flatten()
            .map(|b| {
                let r = &b.rates;
                let dr = r.pitch.abs().max(r.roll.abs()).max(r.yaw.abs());
                let swing = (dr * v + b.accel.abs()) * b.width;
                let n = (5e11 * swing).powf(1.0 / 7.0).max(1.0);
                b.width / n
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The largest |Euler-angle rate| anywhere in the phase (for step sizes) [rad/s].
    pub fn max_rate(&self) -> f64 {
        let m = self.moving;
        m.pitch.abs().max(m.roll.abs()).max(m.yaw.abs())
    }

    /// The sum over the phase's blends of `f(blend, rate factor, angle factor)` at `tau`.
    #[inline]
    fn blended<T: Default + std::ops::AddAssign>(
        &self,
        tau: f64,
        f: impl Fn(&Blend, f64, f64) -> T,
    ) -> T {
        let mut sum = T::default();
        for (b, start) in [(self.blend_in, true), (self.blend_out, false)] {
            if let Some(b) = b {
                if let Some((r, g)) = blend_factors(&b, tau, self.duration, start) {
                    sum += f(&b, r, g);
                }
            }
        }
        sum
    }

    /// Euler-angle rates at `tau` seconds into the phase [rad/s].
    #[inline]
    pub fn rates_at(&self, tau: f64) -> EulerRates {
        if let Some(s) = &self.sway {
            let (_, r) = s.at(tau);
            return EulerRates {
                pitch: r[0],
                roll: r[1],
                yaw: r[2],
            };
        }
        if !self.is_blended() {
            return self.rates;
        }
        let [p, r, y] = self
            .blended(tau, |b, f, _| {
                Triple([b.rates.pitch * f, b.rates.roll * f, b.rates.yaw * f])
            })
            .0;
        EulerRates {
            pitch: self.rates.pitch + p,
            roll: self.rates.roll + r,
            yaw: self.rates.yaw + y,
        }
    }

    /// Along-track acceleration at `tau` seconds into the phase [m/s²].
    #[inline]
    pub fn accel_at(&self, tau: f64) -> f64 {
        if !self.is_blended() {
            return self.accel;
        }
        self.accel + self.blended(tau, |b, f, _| b.accel * f)
    }

    /// End time [s].
    #[inline]
    pub fn end(&self) -> f64 {
        self.t0 + self.duration
    }

    /// Euler angles at `tau` seconds into the phase.
    #[inline]
    pub fn euler_at(&self, tau: f64) -> Euler {
        if let Some(s) = &self.sway {
            let (d, _) = s.at(tau);
            let e0 = self.euler0;
            return Euler::new(e0.pitch + d[0], e0.roll + d[1], e0.yaw + d[2]);
        }
        let e = Euler::new(
            self.euler0.pitch + self.rates.pitch * tau,
            self.euler0.roll + self.rates.roll * tau,
            self.euler0.yaw + self.rates.yaw * tau,
        );
        if !self.is_blended() {
            return e;
        }
        let [p, r, y] = self
            .blended(tau, |b, _, g| {
                let k = b.width * g;
                Triple([b.rates.pitch * k, b.rates.roll * k, b.rates.yaw * k])
            })
            .0;
        Euler::new(e.pitch + p, e.roll + r, e.yaw + y)
    }

    /// Speed at `tau` seconds into the phase.
    #[inline]
    pub fn speed_at(&self, tau: f64) -> f64 {
        let v = self.speed0 + self.accel * tau;
        if !self.is_blended() {
            return v;
        }
        v + self.blended(tau, |b, _, g| b.accel * b.width * g)
    }

    /// Velocity vⁿ at `tau` seconds into the phase (needs only pitch and yaw).
    #[inline]
    pub fn velocity_at(&self, tau: f64) -> NavVec {
        if let Some(s) = &self.sway {
            return NavVec::new(0.0, 0.0, s.heave_at(tau).0);
        }
        let e = Euler {
            roll: self.euler0.roll,
            ..self.euler_at(tau)
        };
        let moving = EulerRates {
            roll: 0.0,
            ..self.moving
        };
        let u = EulerTrig::moved(&self.trig0, &e, &moving).forward_n();
        let v = self.speed_at(tau);
        NavVec::new(v * u[0], v * u[1], v * u[2])
    }

    /// The full motion state at `tau` seconds into the phase.
    #[inline]
    pub fn state(&self, tau: f64) -> MotionState {
        let euler = self.euler_at(tau);
        let speed = self.speed_at(tau);
        let trig = EulerTrig::moved(&self.trig0, &euler, &self.moving);
        let u = trig.forward_n();
        let (du_dp, du_dy) = trig.forward_n_partials();
        let rates = self.rates_at(tau);
        let (rp, ry) = (rates.pitch, rates.yaw);
        if let Some(s) = &self.sway {
            let (vu, au) = s.heave_at(tau);
            return MotionState {
                speed: 0.0,
                euler,
                cnb: trig.cnb(),
                vel: NavVec::new(0.0, 0.0, vu),
                acc: NavVec::new(0.0, 0.0, au),
                omega_nb: trig.body_rate(&rates),
            };
        }
        let a = self.accel_at(tau);
        let acc = |i: usize| a * u[i] + speed * (rp * du_dp[i] + ry * du_dy[i]);
        MotionState {
            speed,
            euler,
            cnb: trig.cnb(),
            vel: NavVec::new(speed * u[0], speed * u[1], speed * u[2]),
            acc: NavVec::new(acc(0), acc(1), acc(2)),
            omega_nb: trig.body_rate(&rates),
        }
    }

    /// Height gained over the phase, ∫ v(τ) sin θ(τ) dτ [m] (a sway's heave, H·(1 − cos ω_h d)).
    pub fn height_gain(&self) -> f64 {
        if let Some(s) = &self.sway {
            return s.heave * (1.0 - (s.heave_omega * self.duration).cos());
        }
        self.integrate(|tau| self.speed_at(tau) * self.euler_at(tau).pitch.sin())
    }

    /// Distance travelled over the phase, ∫ v(τ) dτ [m].
    pub fn distance(&self) -> f64 {
        self.integrate(|tau| self.speed_at(tau))
    }

    /// ∫ f over the phase by composite 5-point Gauss–Legendre quadrature, split at the smoothing windows'
    /// edges, with panels short enough (pitch change ≤ 0.1 rad) that the error is below 1e-15 relative.
    fn integrate(&self, f: impl Fn(f64) -> f64) -> f64 {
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
        let mut cuts = vec![0.0];
        cuts.extend(self.breaks().map(|t| t - self.t0));
        cuts.push(self.duration);
        let mut sum = 0.0;
        for piece in cuts.windows(2) {
            let (a, b) = (piece[0], piece[1]);
            // (At most a million panels: the planner keeps phases and rates within bounds.)
            let panels =
                ((self.moving.pitch.abs() * (b - a) / 0.1).ceil() as usize).clamp(1, 1_000_000);
            let h = (b - a) / panels as f64;
            let mut s = 0.0;
            for p in 0..panels {
                let mid = a + (p as f64 + 0.5) * h;
                for (x, w) in X.iter().zip(W) {
                    s += w * f(mid + 0.5 * h * x);
                }
            }
            sum += 0.5 * h * s;
        }
        sum
    }
}

/// Three numbers that add component by component (the blends' sum over angles).
#[derive(Default)]
struct Triple([f64; 3]);

impl std::ops::AddAssign for Triple {
    fn add_assign(&mut self, o: Self) {
        for (a, b) in self.0.iter_mut().zip(o.0) {
            *a += b;
        }
    }
}
