//! The closed-loop error-state Kalman filter around sinsim's own strapdown navigator.
//!
//! The navigator runs on the IMU increments less the filter's bias estimates (and divided by its 1 + ŝ
//! with the 21-state model). The covariance is
//! propagated in steps of at most `covariance_step_s` (and up to every fix and every output row) with
//! the navigator's mean attitude and specific force over the step; at a fix the filter updates
//! (Joseph form), feeds the estimated errors back into the navigator and the bias estimates, and resets
//! them to zero. A fix measured at t arrives `latency` later: it is compared with the navigator's
//! solution at t (kept in a short history) and related to the current errors by δr(t) = δr − Δ·δv.

use super::api::ReceiverModel;
use super::model::{self, Layout, Mat, StepMeans, Vector, ATT, BA, BG, POS, SA, SG, VEL};
use super::settings::{FusionSettings, SensorModel};
use super::smoother::{self, Epoch, Packed, SmoothedRow};
use crate::attitude::{rotation_vector_to_quaternion, wrap_pi, Euler};
use crate::earth::Local;
use crate::frames::{BodyVec, NavVec};
use crate::imu::noise::NoiseStream;
use crate::imu::ImuErrorModel;
use crate::nav::{NavConfig, Strapdown};
use crate::records::{GnssFix, ImuIncrement, NavError, NavState, TruthState};
use nalgebra::{Matrix3, SMatrix, Vector3};
use statrs::distribution::{ChiSquared, ContinuousCDF};
use std::collections::VecDeque;

/// The filter's 1σ at one instant, in the units and axes of the error files.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusedSigma {
    /// Euler-angle errors [pitch, roll, yaw] [rad].
    pub attitude: [f64; 3],
    /// Velocity [E, N, U] [m/s].
    pub velocity: [f64; 3],
    /// Position [E, N, U] [m].
    pub position: [f64; 3],
}

impl FusedSigma {
    /// The horizontal position σ, √(σ_E² + σ_N²) [m]: what the tallies, the figures and the tables
    /// compare a horizontal error with.
    pub fn horizontal(&self) -> f64 {
        self.position[0].hypot(self.position[1])
    }
}

/// The filter's estimates of the sensor errors at one instant (body axes).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorEstimates {
    /// Gyro bias [rad/s].
    pub gyro_bias: [f64; 3],
    /// Accelerometer bias [m/s²].
    pub accel_bias: [f64; 3],
    /// Scale-factor errors (gyro, accelerometer) [-], with the 21-state model.
    pub scale_factors: Option<([f64; 3], [f64; 3])>,
}

/// Counts of what the filter did with the fixes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FusionStats {
    /// Fixes used in an update.
    pub used: u64,
    /// Fixes rejected by the innovation gate.
    pub rejected: u64,
    /// Sum of the normalized innovation squared of the used fixes.
    pub nis_sum: f64,
    /// Sum of the measurement dimensions of the used fixes (the NIS sum's expectation).
    pub nis_dof: u64,
    /// Fixes used although the gate rejected them, because the [`GATE_LOCKOUT`] fixes before were all
    /// rejected (a filter that refuses every fix would never recover).
    pub gate_overrides: u64,
    /// The most fixes in a row outside the gate, rejected or used by the lockout (a filter that has lost
    /// track fails the gate for long runs).
    pub longest_rejected_run: u64,
}

/// Consecutive gate rejections after which the next fix is used whatever its NIS.
pub const GATE_LOCKOUT: u32 = 5;

/// The mean-state accumulator of the current covariance step.
#[derive(Debug, Clone, Copy, Default)]
struct StepSums {
    dt: f64,
    cnb_dt: Matrix3<f64>,
    dv_n: Vector3<f64>,
    /// Σ C·diag(Δθ) and Σ C·diag(Δv), for the scale-factor columns of F.
    c_dtheta: Matrix3<f64>,
    c_dvel: Matrix3<f64>,
}

/// First stream number of the drawn initial error (the receiver's streams start at 1001).
const INITIAL_ERROR_STREAM: u64 = 2001;

/// Stream number of the odometer's noise.
const ODOMETER_STREAM: u64 = 3001;

/// Speeds [m/s] below which the vehicle counts as at rest (ZUPT) and above which the non-holonomic
/// constraint is applied (a car at rest may be pushed sideways by nothing, but its heading is then not
/// worth constraining through a zero velocity).
const REST_SPEED: f64 = 1e-6;

/// The land-vehicle aids that are on, with their σ [m/s].
#[derive(Debug, Clone, Copy, PartialEq)]
struct Aids {
    zupt: Option<f64>,
    nhc: Option<f64>,
    odometer: Option<f64>,
}

impl Aids {
    const NONE: Aids = Aids {
        zupt: None,
        nhc: None,
        odometer: None,
    };
}

/// The filter with `N` error states (15 or 21); [`Fusion`] holds one of the two.
#[derive(Debug, Clone)]
pub(super) struct Filter<const N: usize> {
    pub(super) nav: Strapdown,
    sensors: SensorModel,
    step_s: f64,
    /// The gate's χ² threshold by measurement dimension (index = degrees of freedom, 1…6).
    gate: [f64; 7],
    /// The land-vehicle aids: ZUPT σ, NHC σ, odometer σ [m/s], when on.
    aids: Aids,
    /// The vehicle's true speed at the current sample (simulations only), for ZUPT and the odometer.
    pub(super) truth_speed: Option<f64>,
    odometer_noise: NoiseStream,
    lever: Vector3<f64>,
    latency: f64,
    pub(super) layout: Layout,
    /// The receiver's correlated position error as estimated [m, ENU] (zero without its states).
    pub(super) gnss_error: Vector3<f64>,
    pub(super) gyro_bias: Vector3<f64>,
    pub(super) accel_bias: Vector3<f64>,
    /// Scale-factor estimates (zero without scale-factor states).
    pub(super) gyro_scale: Vector3<f64>,
    pub(super) accel_scale: Vector3<f64>,
    p: Mat<N>,
    sums: StepSums,
    buffer: Vec<ImuIncrement>,
    history: VecDeque<NavState>,
    pub(super) pending: VecDeque<GnssFix>,
    omega_eb: Vector3<f64>,
    omega_ib: Vector3<f64>,
    pub(super) stats: FusionStats,
    /// The last fix's (measurement time, NIS, dimension), until taken.
    pub(super) last_nis: Option<(f64, f64, usize)>,
    /// Fixes rejected in a row, for the lockout (reset when one is used).
    rejected_in_row: u32,
    /// Fixes rejected in a row, for the statistics.
    rejection_run: u64,
    /// The smoother's epochs (when it is on) and the transition since the last one.
    epochs: Option<Vec<Epoch<N>>>,
    phi_since: Mat<N>,
    propagated_since_epoch: bool,
    /// Time since the land-vehicle aids were last applied [s].
    since_aids: f64,
}

impl<const N: usize> Filter<N> {
    #[allow(clippy::too_many_arguments)] // the filter's inputs, each needed once
    pub(super) fn new(
        initial: NavState,
        config: NavConfig,
        settings: &FusionSettings,
        imu: &ImuErrorModel,
        receiver: &ReceiverModel,
        layout: Layout,
        seed: u64,
        draw_attitude: bool,
    ) -> Self {
        debug_assert_eq!(layout.states(), N);
        let sensors = settings.sensor_model(imu);
        let mut p0 = [0.0; N];
        for i in 0..3 {
            p0[POS + i] = settings.initial_sigma_position_m;
            p0[VEL + i] = settings.initial_sigma_velocity_mps;
            p0[ATT + i] = settings.initial_sigma_attitude[i];
            p0[BG + i] = sensors.gyro_bias0[i];
            p0[BA + i] = sensors.accel_bias0[i];
            if layout.scales {
                p0[SG + i] = sensors.gyro_scale0[i];
                p0[SA + i] = sensors.accel_scale0[i];
            }
            if let (Some(g), Some((sigma, _))) = (layout.gnss_index(), layout.gnss_markov) {
                // Stationary: the receiver's error has its full σ from the first fix.
                p0[g + i] = sigma[i];
            }
        }
        let mut start = initial;
        if settings.draw_initial_error {
            // Navigation = truth + δx: the navigator starts off by a draw from N(0, P0) (position,
            // velocity, attitude; the biases are drawn by the sensor model itself).
            let mut dx = Vector::<N>::zeros();
            for i in 0..if draw_attitude { 9 } else { ATT } {
                dx[i] =
                    p0[i] * NoiseStream::numbered(seed, INITIAL_ERROR_STREAM + i as u64).normal();
            }
            correct(&mut start, &(-dx));
        }
        let gate = |m: f64| {
            let p = settings.gate_probability;
            if p >= 1.0 {
                f64::INFINITY
            } else {
                ChiSquared::new(m).expect("dof > 0").inverse_cdf(p)
            }
        };
        let mut history = VecDeque::new();
        history.push_back(start);
        let p = Mat::from_diagonal(&Vector::from_fn(|i, _| p0[i] * p0[i]));
        let epochs = settings.smoother.then(|| {
            vec![Epoch {
                nav: start,
                gyro_bias: Vector3::zeros(),
                accel_bias: Vector3::zeros(),
                gyro_scale: Vector3::zeros(),
                accel_scale: Vector3::zeros(),
                phi: Mat::<N>::identity(),
                p_minus: None,
                p_plus: Packed::pack(&p),
                dx: Vector::<N>::zeros(),
                output: None,
            }]
        });
        Self {
            nav: Strapdown::new(start, config),
            sensors,
            step_s: settings.covariance_step_s,
            gate: std::array::from_fn(|m| if m == 0 { 0.0 } else { gate(m as f64) }),
            aids: Aids {
                zupt: settings.zupt.then_some(settings.zupt_sigma_mps),
                nhc: settings.nhc.then_some(settings.nhc_sigma_mps),
                odometer: settings.odometer_sigma_mps,
            },
            truth_speed: None,
            odometer_noise: NoiseStream::numbered(seed, ODOMETER_STREAM),
            lever: Vector3::from(receiver.lever_arm_m),
            latency: receiver.latency_s,
            layout,
            gnss_error: Vector3::zeros(),
            gyro_bias: Vector3::zeros(),
            accel_bias: Vector3::zeros(),
            gyro_scale: Vector3::zeros(),
            accel_scale: Vector3::zeros(),
            p,
            sums: StepSums::default(),
            buffer: Vec::with_capacity(config.subsamples),
            history,
            pending: VecDeque::new(),
            omega_eb: Vector3::zeros(),
            omega_ib: Vector3::zeros(),
            stats: FusionStats::default(),
            last_nis: None,
            rejected_in_row: 0,
            rejection_run: 0,
            epochs,
            phi_since: Mat::<N>::identity(),
            propagated_since_epoch: false,
            since_aids: 0.0,
        }
    }

    pub(super) fn push(&mut self, measured: &ImuIncrement) -> Option<NavState> {
        let mut s = *measured;
        let scales = self.layout.scales;
        let compensate = |x: &Vector3<f64>, bias: &Vector3<f64>, scale: &Vector3<f64>| {
            let y = x - bias * s.dt;
            if scales {
                y.component_div(&scale.add_scalar(1.0))
            } else {
                y
            }
        };
        s.dtheta = BodyVec::from_vector(compensate(
            s.dtheta.vector(),
            &self.gyro_bias,
            &self.gyro_scale,
        ));
        s.dvel = BodyVec::from_vector(compensate(
            s.dvel.vector(),
            &self.accel_bias,
            &self.accel_scale,
        ));
        self.buffer.push(s);
        if self.buffer.len() < self.nav.config().subsamples {
            return None;
        }
        self.navigate();
        Some(*self.nav.state())
    }

    /// Navigates the buffered samples (fewer than `subsamples` only at the end of a file).
    fn navigate(&mut self) {
        let cnb0 = *self.nav.state().cnb().matrix();
        let (mut dt, mut dth, mut dv) = (0.0, Vector3::zeros(), Vector3::zeros());
        for s in &self.buffer {
            dt += s.dt;
            dth += s.dtheta.vector();
            dv += s.dvel.vector();
        }
        self.nav.update(&self.buffer);
        self.buffer.clear();
        let state = *self.nav.state();
        let cnb1 = *state.cnb().matrix();
        let w_ie = Local::new(state.lat, state.height).earth_rate_n();
        self.omega_ib = dth / dt;
        self.omega_eb = self.omega_ib - cnb1.transpose() * w_ie.vector();
        let c_mid = (cnb0 + cnb1) * 0.5;
        self.sums.dt += dt;
        self.sums.cnb_dt += c_mid * dt;
        self.sums.dv_n += c_mid * dv;
        if self.layout.scales {
            self.sums.c_dtheta += c_mid * Matrix3::from_diagonal(&dth);
            self.sums.c_dvel += c_mid * Matrix3::from_diagonal(&dv);
        }
        let t = state.t;
        self.history.push_back(state);
        // Keep what a fix that has not yet arrived can still need.
        let keep_from = t - self.latency - 2.0 * dt;
        while self.history.len() > 2 && self.history[1].t < keep_from {
            self.history.pop_front();
        }
        while self
            .pending
            .front()
            .is_some_and(|f| f.t + self.latency <= t + 1e-9)
        {
            let fix = self.pending.pop_front().expect("checked");
            self.propagate();
            self.update(&fix, t);
        }
        if self.sums.dt >= self.step_s - 1e-9 {
            self.propagate();
        }
        // The aids keep their own clock: fixes restart the covariance step, and at 10 Hz of fixes the
        // step would never fill.
        self.since_aids += dt;
        if self.since_aids >= self.step_s - 1e-9 {
            self.since_aids = 0.0;
            if self.aids != Aids::NONE {
                self.propagate();
                self.body_aids();
            }
        }
    }

    /// The land-vehicle pseudo-measurements, once per covariance step: zero velocity at rest (ZUPT),
    /// zero lateral and vertical body velocity when moving (the non-holonomic constraint of a car), and
    /// the odometer's forward speed. Body velocity of the navigator: v_b = Cᵀv, and with the errors
    /// δv_b = Cᵀδv − Cᵀ[v×]φ.
    fn body_aids(&mut self) {
        let s = *self.nav.state();
        let now = s.t;
        let at_rest = self.truth_speed.is_some_and(|v| v < REST_SPEED);
        if let (Some(sz), true) = (self.aids.zupt, at_rest) {
            let mut h = SMatrix::<f64, 3, N>::zeros();
            h.fixed_view_mut::<3, 3>(0, VEL)
                .copy_from(&Matrix3::identity());
            let y = *s.vel.vector();
            self.correct_with(now, &h, &y, &[sz * sz; 3], self.gate[3], false);
        }
        let c = *s.cnb().matrix();
        let v = *s.vel.vector();
        let ct = c.transpose();
        let dphi = -(ct * model::skew(&v));
        let vb = ct * v;
        let body_rows = |rows: &[usize]| {
            let mut h = SMatrix::<f64, 2, N>::zeros();
            for (k, &r) in rows.iter().enumerate() {
                for j in 0..3 {
                    h[(k, VEL + j)] = ct[(r, j)];
                    h[(k, ATT + j)] = dphi[(r, j)];
                }
            }
            h
        };
        let moving = vb.norm() > 0.5;
        if let (Some(sn), true) = (self.aids.nhc, moving) {
            let h = body_rows(&[0, 2]);
            let y = nalgebra::Vector2::new(vb.x, vb.z);
            self.correct_with(now, &h, &y, &[sn * sn; 2], self.gate[2], false);
        }
        if let (Some(so), Some(speed)) = (self.aids.odometer, self.truth_speed) {
            let measured = speed + so * self.odometer_noise.normal();
            let h2 = body_rows(&[1, 1]);
            let h = h2.fixed_rows::<1>(0).into_owned();
            let y = nalgebra::Vector1::new(vb.y - measured);
            self.correct_with(now, &h, &y, &[so * so], self.gate[1], false);
        }
    }

    /// Propagates the covariance over the accumulated step.
    fn propagate(&mut self) {
        let sums = std::mem::take(&mut self.sums);
        if sums.dt <= 0.0 {
            return;
        }
        let (phi, qd) = self.transition(&sums);
        if let Some((_, tau)) = self.layout.gnss_markov {
            for (e, tau) in self.gnss_error.iter_mut().zip(tau) {
                *e *= (-sums.dt / tau).exp();
            }
        }
        self.p = phi * self.p * phi.transpose() + qd;
        if self.epochs.is_some() {
            self.phi_since = phi * self.phi_since;
            self.propagated_since_epoch = true;
        }
        self.p = (self.p + self.p.transpose()) * 0.5;
    }

    /// The covariance as [`Self::propagate`] would make it now, without propagating: asking for the
    /// σ or the NEES must not change where the filter propagates (each propagation linearizes over its
    /// own interval, so an extra one would move the estimates, by parts per million).
    fn peek_p(&self) -> Mat<N> {
        if self.sums.dt <= 0.0 {
            return self.p;
        }
        let (phi, qd) = self.transition(&self.sums);
        let p = phi * self.p * phi.transpose() + qd;
        (p + p.transpose()) * 0.5
    }

    /// The state transition and process noise over the accumulated step `sums`.
    fn transition(&self, sums: &StepSums) -> (Mat<N>, Mat<N>) {
        let s = self.nav.state();
        let means = StepMeans {
            lat: s.lat,
            height: s.height,
            vel: *s.vel.vector(),
            f_n: sums.dv_n / sums.dt,
            cnb: sums.cnb_dt / sums.dt,
            c_omega: sums.c_dtheta / sums.dt,
            c_force: sums.c_dvel / sums.dt,
        };
        let f = model::dynamics::<N>(&means, &self.layout);
        let q = model::noise_density::<N>(&means, &self.sensors, &self.layout);
        model::discretize(&f, &q, sums.dt)
    }

    /// The navigator's solution at `t`, interpolated in the history.
    fn solution_at(&self, t: f64) -> NavState {
        let h = &self.history;
        let i = h.partition_point(|s| s.t < t);
        if i == 0 {
            return h[0];
        }
        if i == h.len() {
            return h[h.len() - 1];
        }
        let (a, b) = (&h[i - 1], &h[i]);
        let u = if b.t > a.t {
            (t - a.t) / (b.t - a.t)
        } else {
            1.0
        };
        NavState {
            t,
            lat: a.lat + (b.lat - a.lat) * u,
            lon: a.lon + (b.lon - a.lon) * u,
            height: a.height + (b.height - a.height) * u,
            vel: a.vel + (b.vel - a.vel) * u,
            q: a.q.slerp(&b.q, u),
        }
    }

    /// The measurement update with `fix` at navigation time `now`.
    fn update(&mut self, fix: &GnssFix, now: f64) {
        let sol = self.solution_at(fix.t);
        let cnb = *sol.cnb().matrix();
        let l_n = cnb * self.lever;
        let predicted = sol.position().offset_enu(l_n.into());
        // Predicted − measured; the receiver's estimated correlated error is part of the prediction,
        // and only the white rest of the fix's σ is measurement noise (floored at 0.1 mm for a file
        // whose σ is below the model's correlated σ).
        let y_pos = Vector3::from(fix.position.enu_to(&predicted)) + self.gnss_error;
        let h_pos = model::position_rows::<N>(&l_n, now - fix.t, &self.layout);
        let markov = self.layout.gnss_markov.map_or([0.0; 3], |(s, _)| s);
        let r_pos: [f64; 3] =
            std::array::from_fn(|i| (fix.sigma_position[i].powi(2) - markov[i].powi(2)).max(1e-8));
        match (fix.velocity, fix.sigma_velocity) {
            (Some(v), Some(sv)) => {
                let v_pred = sol.vel.vector() + cnb * self.omega_eb.cross(&self.lever);
                let y_vel = v_pred - v.vector();
                let h_vel = model::velocity_rows::<N>(
                    &cnb,
                    &self.omega_eb,
                    &self.omega_ib,
                    &self.lever,
                    &self.layout,
                );
                let mut h = SMatrix::<f64, 6, N>::zeros();
                h.fixed_rows_mut::<3>(0).copy_from(&h_pos);
                h.fixed_rows_mut::<3>(3).copy_from(&h_vel);
                let y =
                    nalgebra::Vector6::new(y_pos.x, y_pos.y, y_pos.z, y_vel.x, y_vel.y, y_vel.z);
                let r = [
                    r_pos[0],
                    r_pos[1],
                    r_pos[2],
                    sv[0] * sv[0],
                    sv[1] * sv[1],
                    sv[2] * sv[2],
                ];
                self.correct_with(fix.t, &h, &y, &r, self.gate[6], true);
            }
            _ => self.correct_with(fix.t, &h_pos, &y_pos, &r_pos, self.gate[3], true),
        }
    }

    /// Kalman update with rows `h`, innovation `y` (predicted − measured) and noise variances `r`;
    /// rejects the fix when its NIS exceeds `gate`.
    fn correct_with<const M: usize>(
        &mut self,
        t_fix: f64,
        h: &SMatrix<f64, M, N>,
        y: &SMatrix<f64, M, 1>,
        r: &[f64; M],
        gate: f64,
        fix: bool,
    ) {
        let rm = SMatrix::<f64, M, M>::from_diagonal(&SMatrix::<f64, M, 1>::from_fn(|i, _| r[i]));
        let ph = self.p * h.transpose();
        let s = h * ph + rm;
        let Some(s_inv) = s.try_inverse() else {
            self.stats.rejected += 1;
            return;
        };
        let nis = (y.transpose() * s_inv * y)[(0, 0)];
        if !fix {
            // A pseudo-measurement: gated, not counted with the fixes, no lockout bookkeeping.
            if nis.is_nan() || nis > gate {
                return;
            }
            self.apply(h, y, &rm, &ph, &s_inv);
            return;
        }
        self.last_nis = Some((t_fix, nis, M));
        if nis.is_nan() {
            self.reject_fix();
            return;
        }
        if nis > gate {
            if self.rejected_in_row < GATE_LOCKOUT {
                self.rejected_in_row += 1;
                self.reject_fix();
                return;
            }
            self.stats.gate_overrides += 1;
            // Used by the lockout, but outside the gate all the same: the run goes on.
            self.rejection_run += 1;
            self.stats.longest_rejected_run =
                self.stats.longest_rejected_run.max(self.rejection_run);
        } else {
            self.rejection_run = 0;
        }
        self.rejected_in_row = 0;
        self.stats.used += 1;
        self.stats.nis_sum += nis;
        self.stats.nis_dof += M as u64;
        self.apply(h, y, &rm, &ph, &s_inv);
    }

    /// Counts a fix the gate refused.
    fn reject_fix(&mut self) {
        self.stats.rejected += 1;
        self.rejection_run += 1;
        self.stats.longest_rejected_run = self.stats.longest_rejected_run.max(self.rejection_run);
    }

    /// The Kalman gain, the Joseph-form covariance update and the feedback of one measurement.
    fn apply<const M: usize>(
        &mut self,
        h: &SMatrix<f64, M, N>,
        y: &SMatrix<f64, M, 1>,
        rm: &SMatrix<f64, M, M>,
        ph: &SMatrix<f64, N, M>,
        s_inv: &SMatrix<f64, M, M>,
    ) {
        let k = ph * s_inv;
        let dx: Vector<N> = k * y;
        let ikh = Mat::<N>::identity() - k * h;
        let p_minus = self.p;
        self.p = ikh * self.p * ikh.transpose() + k * *rm * k.transpose();
        self.p = (self.p + self.p.transpose()) * 0.5;
        // Feedback: the navigator (and its history, for fixes still to come) and the bias estimates.
        self.nav.correct(|s| correct(s, &dx));
        for s in self.history.iter_mut() {
            correct(s, &dx);
        }
        self.gyro_bias += dx.fixed_rows::<3>(BG);
        self.accel_bias += dx.fixed_rows::<3>(BA);
        if self.layout.scales {
            self.gyro_scale += dx.fixed_rows::<3>(SG);
            self.accel_scale += dx.fixed_rows::<3>(SA);
        }
        if let Some(g) = self.layout.gnss_index() {
            self.gnss_error += dx.fixed_rows::<3>(g);
        }
        if self.epochs.is_some() {
            self.push_epoch(Some(Packed::pack(&p_minus)), dx, None);
        }
    }

    /// Closes the smoother's current interval with an epoch at the current time.
    fn push_epoch(&mut self, p_minus: Option<Packed>, dx: Vector<N>, output: Option<TruthState>) {
        let epoch = Epoch {
            nav: *self.nav.state(),
            gyro_bias: self.gyro_bias,
            accel_bias: self.accel_bias,
            gyro_scale: self.gyro_scale,
            accel_scale: self.accel_scale,
            phi: std::mem::replace(&mut self.phi_since, Mat::<N>::identity()),
            p_minus,
            p_plus: Packed::pack(&self.p),
            dx,
            output,
        };
        self.propagated_since_epoch = false;
        if let Some(e) = self.epochs.as_mut() {
            e.push(epoch);
        }
    }

    /// Marks the current time as an output row of the smoother (with the truth there, for its errors);
    /// does nothing without a smoother.
    pub(super) fn mark_output(&mut self, truth: TruthState) {
        if self.epochs.is_none() {
            return;
        }
        self.propagate();
        let t = self.nav.state().t;
        let last = self.epochs.as_mut().and_then(|e| e.last_mut());
        match last {
            Some(e) if !self.propagated_since_epoch && e.nav.t == t => e.output = Some(truth),
            _ => self.push_epoch(None, Vector::<N>::zeros(), Some(truth)),
        }
    }

    /// Epochs the smoother holds so far.
    pub(super) fn smoother_epochs(&self) -> usize {
        self.epochs.as_ref().map_or(0, Vec::len)
    }

    /// Runs the smoother's backward pass (consuming its epochs) and returns the smoothed output rows in
    /// time order; empty without a smoother.
    pub(super) fn smooth(&mut self) -> Vec<SmoothedRow> {
        match self.epochs.take() {
            Some(e) => smoother::backward(e, self.layout.scales, correct::<N>),
            None => Vec::new(),
        }
    }

    /// The covariance brought up to the current time.
    pub(super) fn covariance(&mut self) -> &Mat<N> {
        self.propagate();
        &self.p
    }

    /// The filter's 1σ now (of the covariance brought up to date, without propagating it).
    pub(super) fn sigma(&mut self) -> FusedSigma {
        sigma_of(&self.peek_p(), self.nav.state())
    }

    /// The normalized estimation error squared of the position, velocity and misalignment blocks for
    /// the true error `error` of the current solution: eᵀ·P⁻¹·e per block (χ² with 3 degrees of freedom
    /// each when the covariance is honest).
    pub(super) fn nees(&mut self, error: &NavError) -> [f64; 3] {
        nees_of(&self.peek_p(), error)
    }
}

/// The 1σ of covariance `p` (any filter's, or its first nine states: position, velocity,
/// misalignment) for the solution `nav`, in the units and axes of the error files.
pub fn sigma_of<const N: usize>(p: &Mat<N>, nav: &NavState) -> FusedSigma {
    let d = |i: usize| p[(i, i)].max(0.0).sqrt();
    // Euler-angle errors from the misalignment: e ≈ −J·φ with J the Jacobian of the Euler angles of
    // exp([φ×])·C^n_b(nav), by central differences (the Euler convention is then the library's own).
    let q = nav.q;
    let h = 1e-6;
    let mut j = Matrix3::zeros();
    for c in 0..3 {
        let mut e = Vector3::zeros();
        e[c] = h;
        let plus = Euler::from_dcm(&crate::attitude::quaternion_to_dcm(
            &(rotation_vector_to_quaternion(&e) * q),
        ));
        let minus = Euler::from_dcm(&crate::attitude::quaternion_to_dcm(
            &(rotation_vector_to_quaternion(&(-e)) * q),
        ));
        j[(0, c)] = (plus.pitch - minus.pitch) / (2.0 * h);
        j[(1, c)] = wrap_pi(plus.roll - minus.roll) / (2.0 * h);
        j[(2, c)] = wrap_pi(plus.yaw - minus.yaw) / (2.0 * h);
    }
    let pa = p.fixed_view::<3, 3>(ATT, ATT).into_owned();
    let pe = j * pa * j.transpose();
    FusedSigma {
        attitude: std::array::from_fn(|i| pe[(i, i)].max(0.0).sqrt()),
        velocity: std::array::from_fn(|i| d(VEL + i)),
        position: std::array::from_fn(|i| d(POS + i)),
    }
}

/// The NEES of the position, velocity and misalignment blocks of covariance `p` for the true error
/// `error`: eᵀ·P⁻¹·e per block.
pub fn nees_of<const N: usize>(p: &Mat<N>, error: &NavError) -> [f64; 3] {
    let block = |i: usize, e: [f64; 3]| {
        let b = p.fixed_view::<3, 3>(i, i).into_owned();
        let e = Vector3::from(e);
        b.try_inverse()
            .map_or(f64::NAN, |pi| (e.transpose() * pi * e)[(0, 0)])
    };
    [
        block(POS, error.position),
        block(VEL, error.velocity),
        block(ATT, error.misalignment),
    ]
}

/// Removes the estimated errors `dx` from a navigation state (navigation = truth + δx).
fn correct<const N: usize>(s: &mut NavState, dx: &Vector<N>) {
    let p = s
        .position()
        .offset_enu([-dx[POS], -dx[POS + 1], -dx[POS + 2]]);
    (s.lat, s.lon, s.height) = (p.lat, p.lon, p.height);
    s.vel -= NavVec::new(dx[VEL], dx[VEL + 1], dx[VEL + 2]);
    // C_true = (I + [φ×])·C_nav.
    let phi = Vector3::new(dx[ATT], dx[ATT + 1], dx[ATT + 2]);
    s.q = rotation_vector_to_quaternion(&phi) * s.q;
}
