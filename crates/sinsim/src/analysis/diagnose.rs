//! What a user's real files do not say, measured from the files themselves: which way the IMU's axes
//! point on the vehicle, the rotation left after them, the offset between the IMU's clock and the
//! reference's, and with GNSS fixes, the GNSS clock's offset and the antenna's lever arm.
//!
//! The reference's attitude changes are the vehicle's rotation; the IMU senses the same rotation in its
//! own axes and on its own clock. So:
//!
//! 1. **Clock.** About the vertical (the mean specific force's direction in the IMU's axes, whatever
//!    way up it is mounted), the angle the gyros turn over each reference interval, shifted by a
//!    candidate offset τ, is compared with the reference's heading change over that interval; τ is the
//!    offset of least mean square difference (a grid of 20 ms over the search range, then a golden
//!    section search to 0.1 ms). Its σ is the least-squares one, σ_r/√Σ(∂r/∂τ)², with σ_r the
//!    residuals' RMS (independent intervals assumed).
//! 2. **Axes and mounting.** With τ known, the rotation R from the IMU's axes to the vehicle body is the
//!    solution of Wahba's problem (Markley's SVD) over two vector sets: the rotation increments of the
//!    intervals, and the mean specific forces over them, which the reference predicts as
//!    C^b_n·(Δv^n/Δt − g^n). The nearest of the 24 axis permutations P is the IMU's axes. The rest, the
//!    mounting rotation C^ref_imu that `--mount` takes out, comes from the rotations alone with a
//!    constant gyro bias (Gauss–Newton): for a vehicle that stays nearly level, a tilt of the mounting
//!    and an accelerometer bias look the same in the specific force, but not in the rotations, which
//!    turn with the vehicle. The specific force left over is the accelerometer bias.
//! 3. **GNSS.** The fixes less the reference's position at the fix time plus a candidate τ_g leave the
//!    lever arm turned into the navigation frame, C^n_b·L; for each τ_g, L is the least-squares mean of
//!    C^b_n·(p_fix − p_ref), and τ_g the offset of least residual. The vertical lever arm absorbs any
//!    height offset between the GNSS and the reference (a level vehicle cannot tell them apart).
//!
//! The IMU's samples are held in memory (56 bytes each: an hour at 200 Hz is 40 MB).

use crate::attitude::quaternion_to_rotation_vector;
use crate::axes::{AxisDir, SensorAxes};
use crate::earth::Local;
use crate::io::reference::{interpolate, Parts};
use crate::records::{GnssFix, ImuIncrement, TruthState};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// What the search covers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiagnoseSettings {
    /// The largest clock offset sought, either way [s].
    pub max_offset_s: f64,
}

impl Default for DiagnoseSettings {
    fn default() -> Self {
        Self { max_offset_s: 60.0 }
    }
}

/// The IMU's axes, mounting and clock against a reference.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuDiagnosis {
    /// Where the file's x, y, z point on the vehicle.
    pub axes: SensorAxes,
    /// The rotation left after the axes, C^ref_imu = exp([μ×]), as μ [rad].
    pub mounting_rad: [f64; 3],
    /// The gyro bias the rotations show, in the axes after the permutation [rad/s].
    pub gyro_bias_radps: [f64; 3],
    /// The accelerometer bias the specific forces show there [m/s²] (with the mounting from the
    /// rotations: a level vehicle cannot tell the two apart otherwise).
    pub accel_bias_mps2: [f64; 3],
    /// Add it to an IMU time to get the reference's time of the same instant [s].
    pub time_offset_s: f64,
    /// Its 1σ [s].
    pub time_offset_sigma_s: f64,
    /// Correlation of each body axis's rotation increments, reference against the mapped IMU.
    pub rate_correlation: [f64; 3],
    /// The same for the mean specific force.
    pub force_correlation: [f64; 3],
    /// RMS of the heading-change residuals at the offset [rad].
    pub residual_rms_rad: f64,
    /// Reference intervals compared.
    pub intervals: usize,
    /// The mean squared heading residual [rad²] at each offset of the grid (for the figure).
    pub cost: Vec<(f64, f64)>,
    /// Per interval: its middle time on the reference's clock, the reference's heading rate and the
    /// IMU's (shifted by the offset) [rad/s] (for the figure).
    pub heading_rates: Vec<(f64, f64, f64)>,
}

/// The GNSS clock and lever arm against a reference.
#[derive(Debug, Clone, PartialEq)]
pub struct GnssDiagnosis {
    /// Add it to a fix time to get the reference's time of the same instant [s].
    pub time_offset_s: f64,
    /// Its 1σ [s].
    pub time_offset_sigma_s: f64,
    /// The antenna's position in the vehicle body [right, forward, up] [m].
    pub lever_arm_m: [f64; 3],
    /// Its 1σ [m].
    pub lever_arm_sigma_m: [f64; 3],
    /// RMS of what is left [E, N, U] [m].
    pub residual_rms_m: [f64; 3],
    /// Fixes compared.
    pub fixes: usize,
    /// The independent fixes they are worth (their residuals drift slowly; the σ use this).
    pub independent_fixes: f64,
    /// The largest correlation of the clock offset with a lever-arm component (near 1: at a steady
    /// speed the two cannot be told apart, and the offset is only as good as its σ says).
    pub trade_off: f64,
    /// The mean squared residual [m²] at each offset tried, the lever arm fitted at each (for the
    /// figure).
    pub cost: Vec<(f64, f64)>,
}

/// The IMU's cumulative angle and velocity increments at its sample boundaries.
struct Cumulative {
    t: Vec<f64>,
    theta: Vec<[f64; 3]>,
    vel: Vec<[f64; 3]>,
}

impl Cumulative {
    fn new(samples: &[ImuIncrement]) -> Self {
        let n = samples.len() + 1;
        let (mut t, mut theta, mut vel) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        let (mut a, mut v) = ([0.0; 3], [0.0; 3]);
        t.push(samples[0].t - samples[0].dt);
        theta.push(a);
        vel.push(v);
        for s in samples {
            let (d, w) = (s.dtheta.to_array(), s.dvel.to_array());
            for i in 0..3 {
                a[i] += d[i];
                v[i] += w[i];
            }
            t.push(s.t);
            theta.push(a);
            vel.push(v);
        }
        Self { t, theta, vel }
    }

    fn span(&self) -> (f64, f64) {
        (self.t[0], *self.t.last().expect("samples"))
    }

    /// (angle, velocity) accumulated up to `t`, linearly between boundaries; `None` outside.
    fn at(&self, t: f64) -> Option<([f64; 3], [f64; 3])> {
        let (a, b) = self.span();
        if !(a..=b).contains(&t) {
            return None;
        }
        let i = self
            .t
            .partition_point(|x| *x < t)
            .clamp(1, self.t.len() - 1);
        let (t0, t1) = (self.t[i - 1], self.t[i]);
        let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        let lerp = |x: &[f64; 3], y: &[f64; 3]| std::array::from_fn(|k| x[k] + (y[k] - x[k]) * w);
        Some((
            lerp(&self.theta[i - 1], &self.theta[i]),
            lerp(&self.vel[i - 1], &self.vel[i]),
        ))
    }

    /// The increments over (a, b].
    fn between(&self, a: f64, b: f64) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let (ta, va) = self.at(a)?;
        let (tb, vb) = self.at(b)?;
        Some((
            Vector3::from(tb) - Vector3::from(ta),
            Vector3::from(vb) - Vector3::from(va),
        ))
    }
}

/// A reference interval: its ends, the body rotation over it, and the specific force the reference
/// predicts there (body axes).
struct Interval {
    a: f64,
    b: f64,
    rotation: Vector3<f64>,
    force: Vector3<f64>,
}

/// The shortest reference interval used [s]: a reference at hundreds of Hz is taken in steps of this.
const MIN_INTERVAL_S: f64 = 0.2;
/// The longest [s]: across a gap the reference's attitude change says nothing.
const MAX_INTERVAL_S: f64 = 2.0;

fn intervals(reference: &[TruthState]) -> Vec<Interval> {
    let mut out = Vec::new();
    let mut i = 0;
    while i + 1 < reference.len() {
        let a = &reference[i];
        let mut j = i + 1;
        while j + 1 < reference.len() && reference[j].t - a.t < MIN_INTERVAL_S {
            j += 1;
        }
        let b = &reference[j];
        let h = b.t - a.t;
        if (MIN_INTERVAL_S * 0.5..=MAX_INTERVAL_S).contains(&h) {
            let (qa, qb) = (a.attitude.to_quaternion(), b.attitude.to_quaternion());
            let rotation = quaternion_to_rotation_vector(&(qa.inverse() * qb));
            let mid = interpolate(
                a,
                b,
                a.t + 0.5 * h,
                Parts {
                    velocity: true,
                    attitude: true,
                },
            );
            let g = Local::new(mid.lat, mid.height).gravity();
            let acc = (b.vel - a.vel) / h;
            let f_n = Vector3::new(acc.x(), acc.y(), acc.z() + g);
            let c = mid.attitude.to_quaternion();
            out.push(Interval {
                a: a.t,
                b: b.t,
                rotation,
                force: c.inverse() * f_n,
            });
        }
        i = j;
    }
    out
}

/// Golden-section minimum of `f` on [a, b] to `tol`.
fn golden(mut a: f64, mut b: f64, tol: f64, f: impl Fn(f64) -> f64) -> f64 {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    while (b - a).abs() > tol {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

/// A coarse grid over [−max, max] (steps of [`COARSE_STEP_S`]), a fine one (20 ms) within a coarse step
/// of its best point, then a golden section: the minimum and every (offset, cost) tried on the grids.
/// The costs here vary smoothly over a reference interval and a manoeuvre's seconds, so the coarse grid
/// cannot step over their minimum.
fn search(max: f64, cost: &dyn Fn(f64) -> f64) -> Option<(f64, Vec<(f64, f64)>)> {
    let grid = |from: f64, to: f64, step: f64| -> Vec<(f64, f64)> {
        let n = ((to - from) / step).round() as i64;
        (0..=n)
            .map(|k| {
                let t = from + k as f64 * step;
                (t, cost(t))
            })
            .collect()
    };
    let best = |g: &[(f64, f64)]| {
        g.iter()
            .filter(|(_, c)| c.is_finite())
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .map(|p| p.0)
    };
    let n = (max / COARSE_STEP_S).ceil();
    let mut tried = grid(-n * COARSE_STEP_S, n * COARSE_STEP_S, COARSE_STEP_S);
    let t = best(&tried)?;
    let fine = grid(t - COARSE_STEP_S, t + COARSE_STEP_S, 0.02);
    let t = best(&fine)?;
    tried.extend(fine);
    tried.sort_by(|a, b| a.0.total_cmp(&b.0));
    let tau = golden(t - 0.02, t + 0.02, 1e-4, |x| {
        let c = cost(x);
        if c.is_finite() {
            c
        } else {
            f64::INFINITY
        }
    });
    Some((tau, tried))
}

/// The coarse grid's step [s].
const COARSE_STEP_S: f64 = 0.25;

/// The nearest of the 24 axis permutations to the rotation `r` (most trace of Pᵀ·R), as a matrix.
fn nearest_axes(r: &Matrix3<f64>) -> Matrix3<f64> {
    let mut best: Option<(f64, Matrix3<f64>)> = None;
    for x in AxisDir::ALL_DIRS {
        for y in AxisDir::ALL_DIRS {
            for z in AxisDir::ALL_DIRS {
                let Ok(a) = SensorAxes::new([x, y, z]) else {
                    continue;
                };
                let m = Matrix3::from_fn(|i, j| a.matrix()[i][j]);
                let score = (m.transpose() * r).trace();
                if best.as_ref().is_none_or(|b| score > b.0) {
                    best = Some((score, m));
                }
            }
        }
    }
    best.expect("24 rotations").1
}

/// The number of independent values a series of residuals holds: n·(1 − ρ)/(1 + ρ) with ρ its lag-one
/// autocorrelation (exact for a first-order autoregressive series). GNSS errors drift slowly, so 7000
/// fixes may carry the information of a few dozen, and a σ from all of them would be far too small.
fn effective_count(res: &[f64]) -> f64 {
    let n = res.len();
    if n < 3 {
        return n as f64;
    }
    let rho = correlation(&res[..n - 1], &res[1..]).clamp(0.0, 0.999_999);
    (n as f64 * (1.0 - rho) / (1.0 + rho)).max(1.0)
}

fn correlation(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx).powi(2);
        syy += (b - my).powi(2);
    }
    if sxx > 0.0 && syy > 0.0 {
        sxy / (sxx * syy).sqrt()
    } else {
        0.0
    }
}

/// The IMU's axes, mounting and clock offset from `samples` (read in the axes `read_in`, the format's
/// usual ones unless told otherwise) against `reference` (with velocity and attitude), or why not.
pub fn diagnose_imu(
    samples: &[ImuIncrement],
    read_in: SensorAxes,
    reference: &[TruthState],
    settings: &DiagnoseSettings,
) -> Result<ImuDiagnosis, String> {
    if samples.len() < 100 {
        return Err(format!(
            "{} IMU samples; at least 100 are needed",
            samples.len()
        ));
    }
    let cum = Cumulative::new(samples);
    let ivs = intervals(reference);
    if ivs.len() < 20 {
        return Err(format!(
            "the reference gives {} usable intervals (of 0.1 to 2 s between rows); at least 20 are needed",
            ivs.len()
        ));
    }
    // The vertical in the IMU's axes: the mean specific force.
    let (_, v_all) = cum
        .between(cum.span().0, cum.span().1)
        .expect("its own span");
    let up_imu = v_all
        .try_normalize(1e-9)
        .ok_or("the IMU's mean specific force is zero: no vertical to find")?;
    let heading = |tau: f64| -> (f64, usize) {
        let (mut ss, mut n) = (0.0, 0usize);
        for iv in &ivs {
            if let Some((d, _)) = cum.between(iv.a - tau, iv.b - tau) {
                ss += (iv.rotation.z - d.dot(&up_imu)).powi(2);
                n += 1;
            }
        }
        (ss, n)
    };
    // Offsets that leave fewer than half the intervals inside the IMU's span do not count.
    let need = ivs.len().div_ceil(2).max(20);
    let cost = |tau: f64| {
        let (ss, n) = heading(tau);
        if n >= need {
            ss / n as f64
        } else {
            f64::NAN
        }
    };
    let (tau, grid) = search(settings.max_offset_s, &cost).ok_or_else(|| {
        format!(
            "no clock offset within ±{} s leaves half the reference's span inside the IMU's: the files \
             do not overlap (give --max-offset-s)",
            settings.max_offset_s
        )
    })?;
    let (ss, n) = heading(tau);
    let sigma_r2 = ss / (n.max(2) - 1) as f64;
    // ∂r/∂τ by central differences of 1 ms.
    let h = 1e-3;
    let mut jj = 0.0;
    for iv in &ivs {
        if let (Some((p, _)), Some((m, _))) = (
            cum.between(iv.a - tau - h, iv.b - tau - h),
            cum.between(iv.a - tau + h, iv.b - tau + h),
        ) {
            jj += ((p.dot(&up_imu) - m.dot(&up_imu)) / (2.0 * h)).powi(2);
        }
    }
    let res: Vec<f64> = ivs
        .iter()
        .filter_map(|iv| {
            let (d, _) = cum.between(iv.a - tau, iv.b - tau)?;
            Some(iv.rotation.z - d.dot(&up_imu))
        })
        .collect();
    let inflation = n as f64 / effective_count(&res);
    let sigma_tau = if jj > 0.0 {
        (sigma_r2 * inflation / jj).sqrt()
    } else {
        f64::INFINITY
    };
    // Wahba's problem over the rotations and the forces, each set scaled to unit mean square.
    let mut pairs_r = Vec::new();
    let mut pairs_f = Vec::new();
    let mut dts = Vec::new();
    for iv in &ivs {
        if let Some((d, v)) = cum.between(iv.a - tau, iv.b - tau) {
            pairs_r.push((iv.rotation, d));
            pairs_f.push((iv.force, v / (iv.b - iv.a)));
            dts.push(iv.b - iv.a);
        }
    }
    let ms = |p: &[(Vector3<f64>, Vector3<f64>)]| {
        p.iter().map(|(b, _)| b.norm_squared()).sum::<f64>() / p.len() as f64
    };
    let (wr, wf) = (1.0 / ms(&pairs_r).max(1e-30), 1.0 / ms(&pairs_f).max(1e-30));
    let mut bm = Matrix3::zeros();
    for (b, r) in &pairs_r {
        bm += wr * b * r.transpose();
    }
    for (b, r) in &pairs_f {
        bm += wf * b * r.transpose();
    }
    let svd = bm.svd(true, true);
    let (u, vt) = (svd.u.expect("asked"), svd.v_t.expect("asked"));
    let d = (u * vt).determinant().signum();
    let r = u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt;
    // r maps the vectors as read (in `read_in`) to the body; as read, v = A·v_file.
    let pm = nearest_axes(&r);
    let a = Matrix3::from_fn(|i, j| read_in.matrix()[i][j]);
    let file = pm * a;
    let axes = axes_of(&file).ok_or("the rotation found is no axis permutation")?;
    // The mounting from the rotations alone, with a constant gyro bias b (in the axes after the
    // permutation): θ_body = M·(P·θ_read − b·Δt), by Gauss–Newton on M = exp([μ×])·M. The specific
    // forces cannot give it: for a vehicle that stays nearly level, a tilt of the mounting and an
    // accelerometer bias look the same (δ × g = −∇); the rotations turn with the vehicle and can.
    let mut m = Matrix3::identity();
    let mut b = Vector3::zeros();
    for _ in 0..4 {
        let mut nm = nalgebra::SMatrix::<f64, 6, 6>::zeros();
        let mut rhs = nalgebra::SVector::<f64, 6>::zeros();
        for ((y, x_read), dt) in pairs_r.iter().zip(&dts) {
            let x = m * (pm * x_read - b * *dt);
            let res = y - x;
            let mut j = nalgebra::SMatrix::<f64, 3, 6>::zeros();
            j.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(-x.cross_matrix()));
            j.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * *dt));
            nm += j.transpose() * j;
            rhs += j.transpose() * res;
        }
        let Some(d) = nm.try_inverse().map(|inv| inv * rhs) else {
            break;
        };
        let dq = crate::attitude::rotation_vector_to_quaternion(&Vector3::new(d[0], d[1], d[2]));
        m = dq.to_rotation_matrix().matrix() * m;
        b += Vector3::new(d[3], d[4], d[5]);
    }
    let mq = UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(m));
    let mu = quaternion_to_rotation_vector(&mq);
    let r = m * pm;
    // What is left of the specific force is the accelerometer bias (after the permutation).
    let accel_bias = pairs_f
        .iter()
        .map(|(fb, fr)| pm * fr - m.transpose() * fb)
        .sum::<Vector3<f64>>()
        / pairs_f.len() as f64;
    let corr = |pairs: &[(Vector3<f64>, Vector3<f64>)]| -> [f64; 3] {
        std::array::from_fn(|i| {
            let x: Vec<f64> = pairs.iter().map(|(b, _)| b[i]).collect();
            let y: Vec<f64> = pairs.iter().map(|(_, v)| (r * v)[i]).collect();
            correlation(&x, &y)
        })
    };
    let heading_rates = ivs
        .iter()
        .filter_map(|iv| {
            let (d, _) = cum.between(iv.a - tau, iv.b - tau)?;
            let h = iv.b - iv.a;
            Some((0.5 * (iv.a + iv.b), iv.rotation.z / h, d.dot(&up_imu) / h))
        })
        .collect();
    Ok(ImuDiagnosis {
        axes,
        mounting_rad: [mu.x, mu.y, mu.z],
        gyro_bias_radps: [b.x, b.y, b.z],
        accel_bias_mps2: [accel_bias.x, accel_bias.y, accel_bias.z],
        time_offset_s: tau,
        time_offset_sigma_s: sigma_tau,
        rate_correlation: corr(&pairs_r),
        force_correlation: corr(&pairs_f),
        residual_rms_rad: (ss / n as f64).sqrt(),
        intervals: n,
        cost: grid.into_iter().filter(|(_, c)| c.is_finite()).collect(),
        heading_rates,
    })
}

/// The sensor axes whose matrix is `m` (a signed permutation), if it is one.
fn axes_of(m: &Matrix3<f64>) -> Option<SensorAxes> {
    let mut dirs = [AxisDir::Right; 3];
    for (col, d) in dirs.iter_mut().enumerate() {
        let (row, v) = (0..3)
            .map(|r| (r, m[(r, col)]))
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?;
        if (v.abs() - 1.0).abs() > 1e-9 {
            return None;
        }
        *d = AxisDir::of(row, v > 0.0);
    }
    SensorAxes::new(dirs).ok()
}

/// The reference at `t` from rows in memory (binary search and [`interpolate`]).
fn reference_at(reference: &[TruthState], t: f64) -> Option<TruthState> {
    let i = reference.partition_point(|r| r.t < t);
    if i == 0 {
        return (reference.first()?.t - t <= 1e-9).then(|| reference[0]);
    }
    let b = reference.get(i)?;
    let a = &reference[i - 1];
    if b.t - a.t > MAX_INTERVAL_S * 5.0 {
        return None;
    }
    Some(interpolate(
        a,
        b,
        t,
        Parts {
            velocity: true,
            attitude: true,
        },
    ))
}

/// Per fix, its position less the reference's [ENU m] and the reference's attitude; and the sum of the
/// differences in body axes.
type Differences = (Vec<(Vector3<f64>, UnitQuaternion<f64>)>, Vector3<f64>);

/// The GNSS clock offset and lever arm from `fixes` against `reference`, or why not.
pub fn diagnose_gnss(
    fixes: &[GnssFix],
    reference: &[TruthState],
    settings: &DiagnoseSettings,
) -> Result<GnssDiagnosis, String> {
    // For an offset: the fixes inside the reference's span, the body-frame differences and their sum.
    let residuals = |tau: f64| -> Option<Differences> {
        let mut d = Vec::new();
        let mut sum = Vector3::zeros();
        for f in fixes {
            let Some(r) = reference_at(reference, f.t + tau) else {
                continue;
            };
            let e = r.position().enu_to(&f.position);
            let q = r.attitude.to_quaternion();
            let body = q.inverse() * Vector3::from(e);
            sum += body;
            d.push((Vector3::from(e), q));
        }
        (d.len() >= 10).then_some((d, sum))
    };
    let need = fixes
        .iter()
        .filter(|f| reference_at(reference, f.t).is_some())
        .count()
        .max(20)
        / 2;
    let cost = |tau: f64| -> f64 {
        match residuals(tau) {
            Some((d, sum)) if d.len() >= need => {
                let l = sum / d.len() as f64;
                d.iter()
                    .map(|(e, q)| (e - q * l).norm_squared())
                    .sum::<f64>()
                    / d.len() as f64
            }
            _ => f64::NAN,
        }
    };
    let (tau, grid) = search(settings.max_offset_s, &cost).ok_or_else(|| {
        format!(
            "no GNSS clock offset within ±{} s puts half the fixes inside the reference's span",
            settings.max_offset_s
        )
    })?;
    let (d, sum) = residuals(tau).expect("the search found it");
    let n = d.len();
    let l = sum / n as f64;
    let mut ss = Vector3::zeros();
    let mut sb = Vector3::zeros();
    let mut east = Vec::with_capacity(n);
    for (e, q) in &d {
        let r = e - q * l;
        ss += r.component_mul(&r);
        let rb = q.inverse() * r;
        sb += rb.component_mul(&rb);
        east.push(r.x);
    }
    let rms = (ss / n as f64).map(f64::sqrt);
    // The residuals' slow drift leaves fewer independent fixes than fixes.
    let n_eff = effective_count(&east);
    let sigma_l = (sb / (n as f64 * (n_eff - 3.0).max(1.0))).map(f64::sqrt);
    // σ of τ_g from the curvature of the cost (mean square) at its minimum, with the lever arm fitted at
    // each offset: J(τ) ≈ J₀ + (Σ(∂r/∂τ)²/n)·δ², and σ² = J₀/(n_eff·J''/2).
    let h = 0.01;
    let curv = (cost(tau + h) - 2.0 * cost(tau) + cost(tau - h)) / (h * h);
    let j0 = cost(tau);
    let sigma_tau = if curv > 0.0 {
        (2.0 * j0 / (n_eff - 1.0).max(1.0) / curv).sqrt()
    } else {
        f64::INFINITY
    };
    // How far the offset and the forward lever arm trade off: at a steady speed v, a lever arm l ahead
    // and a clock late by l/v put the antenna at the same place. Their correlation from the normal
    // equations of the residuals' linearization, ∂e/∂τ = v^n, ∂e/∂L = C^n_b.
    let mut normal = nalgebra::Matrix4::<f64>::zeros();
    for f in fixes {
        let Some(r) = reference_at(reference, f.t + tau) else {
            continue;
        };
        let c = r.attitude.to_quaternion().to_rotation_matrix();
        let v = Vector3::from(r.vel.to_array());
        for row in 0..3 {
            let j = nalgebra::Vector4::new(v[row], c[(row, 0)], c[(row, 1)], c[(row, 2)]);
            normal += j * j.transpose();
        }
    }
    let trade_off = normal.try_inverse().map_or(1.0, |p| {
        (0..3)
            .map(|k| (p[(0, k + 1)] / (p[(0, 0)] * p[(k + 1, k + 1)]).sqrt()).abs())
            .fold(0.0, f64::max)
    });
    Ok(GnssDiagnosis {
        time_offset_s: tau,
        time_offset_sigma_s: sigma_tau,
        lever_arm_m: [l.x, l.y, l.z],
        lever_arm_sigma_m: [sigma_l.x, sigma_l.y, sigma_l.z],
        residual_rms_m: [rms.x, rms.y, rms.z],
        fixes: n,
        independent_fixes: n_eff,
        trade_off,
        cost: grid.into_iter().filter(|(_, c)| c.is_finite()).collect(),
    })
}
