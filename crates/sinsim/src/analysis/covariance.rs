//! Linear covariance analysis: the standard SINS error model propagated along the scenario's own
//! trajectory, giving the theoretical mean and σ of every navigation error component over time — what a
//! Monte Carlo of infinitely many runs would give, as far as the errors stay small enough to be linear.
//!
//! State (33): misalignment φ [E, N, U] (C^n_b(nav) = exp(−[φ×])·C^n_b(truth), as
//! [`NavError::misalignment`](crate::records::NavError)), velocity error δv [E, N, U], position
//! error δL, δλ, δh, per sensor triad the turn-on bias, the Gauss–Markov bias and the random-walk bias
//! (3 each, body axes), and the turn-on scale-factor errors of both triads (3 each, random constants
//! entering as δω^b ∋ diag(ω^b)·s_g, δf^b ∋ diag(f^b)·s_a). The error equations (Titterton & Weston ch. 12; Yan Gongmin's PSINS `etm`, ENU
//! form), with ω_in = ω_ie + ω_en and δω the errors those rates take from δv and δp:
//!
//! ```text
//! φ̇  = −ω_in × φ + δω_in − C^n_b δω^b
//! δv̇ = f^n × φ + v × (2δω_ie + δω_en) − (2ω_ie + ω_en) × δv + C^n_b δf^b + [0, 0, 2g/R·δh − ∂g/∂L·δL]
//! δL̇ = δv_N/(R_M+h) − v_N δh/(R_M+h)²
//! δλ̇ = δv_E sec L/(R_N+h) + v_E sec L tan L δL/(R_N+h) − v_E sec L δh/(R_N+h)²
//! δḣ = δv_U
//! δω_ie = [0, −ω_ie sin L δL, ω_ie cos L δL]
//! δω_en = [−δv_N/(R_M+h) + v_N δh/(R_M+h)², δv_E/(R_N+h) − v_E δh/(R_N+h)²,
//!          tan L δv_E/(R_N+h) + v_E sec²L δL/(R_N+h) − v_E tan L δh/(R_N+h)²]
//! ```
//!
//! with R = √(R_M R_N) + h, and with the damped vertical channel (`[nav] vertical = "damped"`) the loop's
//! δḣ −= (2/τ)δh, δv̇_U −= (1/τ² + 2g/R)δh. The sensor errors δω^b, δf^b split into a deterministic part,
//! which drives the mean (constant bias, scale factor and misalignment times the true rate or specific
//! force, g-sensitivity), and random parts, which drive the covariance: turn-on bias (random constant,
//! σ² at t = 0), Gauss–Markov bias (ḃ = −b/τ + w, PSD 2σ²/τ, stationary at t = 0), random-walk bias (PSD
//! K²) and white noise (PSD N², ARW / VRW). Quantization (its carried remainder keeps the summed error
//! within one step, so it adds no growing error) and saturation (not linear) are left out.
//!
//! Propagation: every `step` of whole navigation updates, Φ = I + Fh + (Fh)²/2 with F at the step's mean
//! truth; the white-noise input Q = ∫C^n_b N² C^b_n dt is summed sample by sample and entered by the
//! trapezoidal rule Q_d = ½(Φ Q Φᵀ + Q); the deterministic input u = ∫(−C^n_b δΔθ, C^n_b δΔv) likewise,
//! x̄ ← Φ x̄ + (I + Fh/2) u.

use crate::attitude::{rotation_vector_to_quaternion, wrap_pi, Euler};
use crate::earth::{gravity, Local, OMEGA_IE};
use crate::frames::Cnb;
use crate::imu::units::ARCSEC;
use crate::imu::TriadErrors;
use crate::nav::Vertical;
use crate::records::TruthState;
use crate::scenario::Scenario;
use crate::sim::SimError;
use crate::trajectory::TruthGenerator;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Number of states.
pub const STATES: usize = 33;
type Mat = SMatrix<f64, STATES, STATES>;
type Vct = SVector<f64, STATES>;

const PHI: usize = 0;
const DV: usize = 3;
const DP: usize = 6;
const GYRO: usize = 9; // turn-on, Gauss–Markov, random walk: GYRO, GYRO + 3, GYRO + 6
const ACCEL: usize = 18;
const GYRO_SCALE: usize = 27;
const ACCEL_SCALE: usize = 30;

/// The linear error components reported, in the order of the Monte Carlo's first nine:
/// attitude [pitch, roll, yaw] [rad], velocity [E, N, U] [m/s], position [E, N, U] [m].
pub const LINEAR_COMPONENTS: usize = 9;

/// Mean and σ of the navigation errors over time, from the linear error model.
#[derive(Debug, Clone, PartialEq)]
pub struct CovStats {
    /// Times [s] (t = 0 and every `every`-th navigation update).
    pub times: Vec<f64>,
    /// Mean of each component at each time.
    pub mean: Vec<[f64; LINEAR_COMPONENTS]>,
    /// σ of each component at each time.
    pub std: Vec<[f64; LINEAR_COMPONENTS]>,
    /// RMS of the horizontal position error [m]: √(mean_E² + mean_N² + σ_E² + σ_N²).
    pub horizontal_rms: Vec<f64>,
    /// σ of the misalignment φ [E, N, U] [rad].
    pub misalignment_std: Vec<[f64; 3]>,
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

fn set(f: &mut Mat, row: usize, col: usize, m: &Matrix3<f64>) {
    f.fixed_view_mut::<3, 3>(row, col).copy_from(m);
}

fn diag(v: [f64; 3]) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::from(v))
}

/// Mean truth quantities over one propagation step.
struct StepInputs {
    h: f64,
    lat: f64,
    height: f64,
    vel: Vector3<f64>,
    /// Mean C^n_b over the step.
    cnb: Matrix3<f64>,
    /// Mean specific force in n.
    f_n: Vector3<f64>,
    /// ∫ C N_g² Cᵀ dt and ∫ C N_a² Cᵀ dt.
    q_gyro: Matrix3<f64>,
    q_accel: Matrix3<f64>,
    /// Deterministic inputs ∫(−C δΔθ) and ∫ C δΔv.
    u_phi: Vector3<f64>,
    u_dv: Vector3<f64>,
    /// ∫ C·diag(ω^b) dt and ∫ C·diag(f^b) dt: what the turn-on scale factors drive.
    c_omega: Matrix3<f64>,
    c_force: Matrix3<f64>,
    samples: usize,
}

impl StepInputs {
    fn new() -> Self {
        Self {
            h: 0.0,
            lat: 0.0,
            height: 0.0,
            vel: Vector3::zeros(),
            cnb: Matrix3::zeros(),
            f_n: Vector3::zeros(),
            q_gyro: Matrix3::zeros(),
            q_accel: Matrix3::zeros(),
            u_phi: Vector3::zeros(),
            u_dv: Vector3::zeros(),
            c_omega: Matrix3::zeros(),
            c_force: Matrix3::zeros(),
            samples: 0,
        }
    }
}

/// The error model's continuous-time matrix F at the step's mean truth.
fn dynamics(s: &StepInputs, gyro: &TriadErrors, accel: &TriadErrors, vertical: Vertical) -> Mat {
    let l = Local::new(s.lat, s.height);
    let (rm, rn) = (l.rm + s.height, l.rn + s.height);
    let (sin, cos) = (l.sin_lat, l.cos_lat);
    let (tan, sec) = (sin / cos, 1.0 / cos);
    let (ve, vn) = (s.vel.x, s.vel.y);
    let w_ie = Vector3::new(0.0, OMEGA_IE * cos, OMEGA_IE * sin);
    let w_en = Vector3::new(-vn / rm, ve / rn, ve * tan / rn);
    // ∂δω/∂δv and ∂δω/∂(δL, δλ, δh).
    let den_dv = Matrix3::new(0.0, -1.0 / rm, 0.0, 1.0 / rn, 0.0, 0.0, tan / rn, 0.0, 0.0);
    let den_dp = Matrix3::new(
        0.0,
        0.0,
        vn / (rm * rm),
        0.0,
        0.0,
        -ve / (rn * rn),
        ve * sec * sec / rn,
        0.0,
        -ve * tan / (rn * rn),
    );
    let die_dp = Matrix3::new(
        0.0,
        0.0,
        0.0,
        -OMEGA_IE * sin,
        0.0,
        0.0,
        OMEGA_IE * cos,
        0.0,
        0.0,
    );
    let g = l.gravity();
    let r = (l.rm * l.rn).sqrt() + s.height;
    let mut f = Mat::zeros();
    let vx = skew(&s.vel);
    set(&mut f, PHI, PHI, &(-skew(&(w_ie + w_en))));
    set(&mut f, PHI, DV, &den_dv);
    set(&mut f, PHI, DP, &(die_dp + den_dp));
    set(&mut f, DV, PHI, &skew(&s.f_n));
    set(&mut f, DV, DV, &(vx * den_dv - skew(&(2.0 * w_ie + w_en))));
    set(&mut f, DV, DP, &(vx * (2.0 * die_dp + den_dp)));
    // Normal gravity's change with height and latitude (the latter matters once δL reaches 1e-4 rad:
    // ∂g/∂L ≈ 0.05 m/s² per rad at 45°).
    f[(DV + 2, DP + 2)] += 2.0 * g / r;
    let d = 1e-5;
    let dg_dlat = (gravity(s.lat + d, s.height) - gravity(s.lat - d, s.height)) / (2.0 * d);
    f[(DV + 2, DP)] -= dg_dlat;
    set(
        &mut f,
        DP,
        DV,
        &Matrix3::new(0.0, 1.0 / rm, 0.0, sec / rn, 0.0, 0.0, 0.0, 0.0, 1.0),
    );
    set(
        &mut f,
        DP,
        DP,
        &Matrix3::new(
            0.0,
            0.0,
            -vn / (rm * rm),
            ve * sec * tan / rn,
            0.0,
            -ve * sec / (rn * rn),
            0.0,
            0.0,
            0.0,
        ),
    );
    for k in 0..3 {
        set(&mut f, PHI, GYRO + 3 * k, &(-s.cnb));
        set(&mut f, DV, ACCEL + 3 * k, &s.cnb);
    }
    set(&mut f, PHI, GYRO_SCALE, &(-s.c_omega));
    set(&mut f, DV, ACCEL_SCALE, &s.c_force);
    for (base, t) in [(GYRO, gyro), (ACCEL, accel)] {
        set(
            &mut f,
            base + 3,
            base + 3,
            &diag(t.gm_tau.map(|tau| -1.0 / tau)),
        );
    }
    if let Vertical::Damped {
        time_constant_s: tau,
    } = vertical
    {
        f[(DP + 2, DP + 2)] -= 2.0 / tau;
        f[(DV + 2, DP + 2)] -= 1.0 / (tau * tau) + 2.0 * g / r;
    }
    f
}

/// d(Euler error)/dφ at `att`: the Jacobian of [pitch, roll, yaw](exp(−[φ×])·C) at φ = 0, by central
/// differences (the Euler errors are the ones [`NavError`](crate::records::NavError) reports).
fn euler_jacobian(att: &Euler) -> Matrix3<f64> {
    let c = att.to_dcm();
    let e0 = Euler::from_dcm(&c);
    let d = 1e-6;
    let mut j = Matrix3::zeros();
    for k in 0..3 {
        let mut col = [0.0; 3];
        for (sgn, w) in [(1.0, 0.5 / d), (-1.0, -0.5 / d)] {
            let mut phi = Vector3::zeros();
            phi[k] = sgn * d;
            // exp(−[φ×]) is a rotation of n onto itself: formed untyped, applied to C^n_b.
            let tilt = *rotation_vector_to_quaternion(&-phi)
                .to_rotation_matrix()
                .matrix();
            let e = Euler::from_dcm(&Cnb::from_matrix_unchecked(tilt * c.matrix()));
            col[0] += w * (e.pitch - e0.pitch);
            col[1] += w * wrap_pi(e.roll - e0.roll);
            col[2] += w * wrap_pi(e.yaw - e0.yaw);
        }
        j.set_column(k, &Vector3::from(col));
    }
    j
}

/// The output map from the state to the nine linear components at `truth`.
fn output(truth: &TruthState) -> SMatrix<f64, LINEAR_COMPONENTS, STATES> {
    let (east, north) = truth.position().metres_per_radian();
    let mut h = SMatrix::<f64, LINEAR_COMPONENTS, STATES>::zeros();
    h.fixed_view_mut::<3, 3>(0, PHI)
        .copy_from(&euler_jacobian(&truth.attitude));
    h.fixed_view_mut::<3, 3>(3, DV)
        .copy_from(&Matrix3::identity());
    h[(6, DP + 1)] = east;
    h[(7, DP)] = north;
    h[(8, DP + 2)] = 1.0;
    h
}

/// Propagates the linear error model of `scenario` along its trajectory at `rate_hz` and returns the
/// mean and σ at t = 0 and every `every`-th navigation update (the Monte Carlo's times). The model is
/// advanced in steps of about `step_s` (whole navigation updates; at most `every` updates).
pub fn covariance(
    scenario: &Scenario,
    rate_hz: f64,
    every: u64,
    step_s: f64,
) -> Result<CovStats, SimError> {
    assert!(every >= 1 && step_s > 0.0);
    let model = &scenario.imu.errors;
    let (gyro, accel) = (&model.gyro, &model.accel);
    let n_sub = scenario.nav.config.subsamples;
    let t_update = n_sub as f64 / rate_hz;
    // Updates per step: as close to step_s as possible, dividing `every` so steps end at record times.
    let target = ((step_s / t_update).round() as u64).clamp(1, every);
    let per_step = (1..=target)
        .rev()
        .find(|m| every.is_multiple_of(*m))
        .unwrap_or(1);
    let plan = scenario.plan()?;
    let gen = TruthGenerator::new(&plan, rate_hz);
    let t0 = gen.initial();

    // Initial mean: the scenario's initial errors; initial covariance: the random constants and the
    // stationary Gauss–Markov biases.
    let ie = &scenario.nav.initial_error;
    let mut x = Vct::zeros();
    for k in 0..3 {
        x[PHI + k] = ie.attitude_arcsec[k] * ARCSEC;
        x[DV + k] = ie.velocity_mps[k];
    }
    let [dlat, dlon, dh] = t0.position().enu_to_delta(ie.position_m);
    x[DP] = dlat;
    x[DP + 1] = dlon;
    x[DP + 2] = dh;
    let mut p = Mat::zeros();
    for (base, t) in [(GYRO, gyro), (ACCEL, accel)] {
        for k in 0..3 {
            p[(base + k, base + k)] = t.turn_on_sigma[k].powi(2);
            p[(base + 3 + k, base + 3 + k)] = t.gm_sigma[k].powi(2);
        }
    }
    for k in 0..3 {
        p[(GYRO_SCALE + k, GYRO_SCALE + k)] = gyro.turn_on_scale_sigma[k].powi(2);
        p[(ACCEL_SCALE + k, ACCEL_SCALE + k)] = accel.turn_on_scale_sigma[k].powi(2);
    }
    let gm_psd = |t: &TriadErrors| [0, 1, 2].map(|k| 2.0 * t.gm_sigma[k].powi(2) / t.gm_tau[k]);
    let (gm_g, gm_a) = (gm_psd(gyro), gm_psd(accel));
    let n2 = |v: [f64; 3]| diag(v.map(|x| x * x));
    let (white_g, white_a) = (n2(gyro.white), n2(accel.white));
    let (rw_g, rw_a) = (n2(gyro.random_walk), n2(accel.random_walk));
    let m_g = gyro.scale_misalign_matrix() - Matrix3::identity();
    let m_a = accel.scale_misalign_matrix() - Matrix3::identity();
    let (b_g, b_a) = (Vector3::from(gyro.bias), Vector3::from(accel.bias));

    let mut stats = CovStats {
        times: Vec::new(),
        mean: Vec::new(),
        std: Vec::new(),
        horizontal_rms: Vec::new(),
        misalignment_std: Vec::new(),
    };
    let mut record = |t: f64, truth: &TruthState, x: &Vct, p: &Mat| {
        let h = output(truth);
        let mean = h * x;
        let cov = h * p * h.transpose();
        let std: [f64; LINEAR_COMPONENTS] = std::array::from_fn(|i| cov[(i, i)].max(0.0).sqrt());
        stats.times.push(t);
        stats.mean.push(std::array::from_fn(|i| mean[i]));
        stats.horizontal_rms.push(
            (mean[6].powi(2) + mean[7].powi(2) + cov[(6, 6)] + cov[(7, 7)])
                .max(0.0)
                .sqrt(),
        );
        stats.std.push(std);
        stats.misalignment_std.push(std::array::from_fn(|i| {
            p[(PHI + i, PHI + i)].max(0.0).sqrt()
        }));
    };
    record(0.0, &t0, &x, &p);

    let mut inputs = StepInputs::new();
    let mut c_prev = *t0.attitude.to_dcm().matrix();
    let mut in_update = 0;
    let mut updates = 0u64;
    let mut updates_in_step = 0u64;
    for sample in gen {
        let sample =
            sample.map_err(|e| crate::sim::trajectory_error(&scenario.origin, &plan, e))?;
        let (imu, truth) = (&sample.imu, &sample.truth);
        let dt = imu.dt;
        let c = *truth.attitude.to_dcm().matrix();
        let c_mid = 0.5 * (c_prev + c);
        c_prev = c;
        let (dth, dv) = (imu.dtheta.vector(), imu.dvel.vector());
        let s = &mut inputs;
        s.h += dt;
        s.samples += 1;
        s.lat += truth.lat;
        s.height += truth.height;
        s.vel += truth.vel.vector();
        s.cnb += c_mid * dt;
        s.f_n += c_mid * dv;
        s.c_omega += c_mid * Matrix3::from_diagonal(dth);
        s.c_force += c_mid * Matrix3::from_diagonal(dv);
        s.q_gyro += c_mid * white_g * c_mid.transpose() * dt;
        s.q_accel += c_mid * white_a * c_mid.transpose() * dt;
        s.u_phi -= c_mid * (m_g * dth + b_g * dt + model.g_sensitivity * dv);
        s.u_dv += c_mid * (m_a * dv + b_a * dt);
        in_update += 1;
        if in_update < n_sub {
            continue;
        }
        in_update = 0;
        updates += 1;
        updates_in_step += 1;
        if updates_in_step < per_step {
            continue;
        }
        updates_in_step = 0;
        let k = s.samples as f64;
        let h = s.h;
        let mean = StepInputs {
            h,
            lat: s.lat / k,
            height: s.height / k,
            vel: s.vel / k,
            cnb: s.cnb / h,
            f_n: s.f_n / h,
            c_omega: s.c_omega / h,
            c_force: s.c_force / h,
            ..StepInputs::new()
        };
        let f = dynamics(&mean, gyro, accel, scenario.nav.vertical);
        let fh = f * h;
        let phi = Mat::identity() + fh + 0.5 * fh * fh;
        let mut q = Mat::zeros();
        set(&mut q, PHI, PHI, &s.q_gyro);
        set(&mut q, DV, DV, &s.q_accel);
        set(&mut q, GYRO + 3, GYRO + 3, &(diag(gm_g) * h));
        set(&mut q, GYRO + 6, GYRO + 6, &(rw_g * h));
        set(&mut q, ACCEL + 3, ACCEL + 3, &(diag(gm_a) * h));
        set(&mut q, ACCEL + 6, ACCEL + 6, &(rw_a * h));
        let mut u = Vct::zeros();
        u.fixed_rows_mut::<3>(PHI).copy_from(&s.u_phi);
        u.fixed_rows_mut::<3>(DV).copy_from(&s.u_dv);
        x = phi * x + (Mat::identity() + 0.5 * fh) * u;
        p = phi * p * phi.transpose() + 0.5 * (phi * q * phi.transpose() + q);
        p = 0.5 * (p + p.transpose());
        *s = StepInputs::new();
        if updates.is_multiple_of(every) {
            record(truth.t, truth, &x, &p);
        }
    }
    Ok(stats)
}
