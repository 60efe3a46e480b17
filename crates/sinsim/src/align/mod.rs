//! Initial alignment: the attitude of an IMU at a known position from its own data, before navigation.
//!
//! Three methods (see [`coarse`] and [`fine`]): the analytic double-vector alignment (a base at rest),
//! the inertial-frame alignment (robust to a swaying base: the gyros track the sway), and the Kalman
//! fine alignment (the GNSS/INS filter told the base does not move) started from the inertial-frame
//! result. [`AlignMethod::Auto`] takes the Kalman alignment when the data are long enough for it (a
//! minute) and the gyros can sense the Earth's rotation, the inertial-frame one for shorter data, and
//! the analytic one (the level from gravity; no heading) when the gyros cannot sense it.
//!
//! At rest the attitude can only be as good as the sensors allow (Britting; Titterton & Weston §10.2):
//! with accelerometer biases ∇ and gyro biases ε in navigation axes, the levelling settles at
//! φ_E = −∇_N/g, φ_N = ∇_E/g and gyrocompassing at φ_U = −ε_E/(ω_ie·cos L); white gyro noise adds a
//! heading σ of ARW/(ω_ie·cos L·√T) after T seconds. [`StaticLimits`] gives these for a sensor model.

pub mod coarse;
mod fine;
mod motion;

pub use motion::{in_motion, track_start, InMotionSettings, TrackStart};

use crate::attitude::Euler;
use crate::earth::{Local, OMEGA_IE};
use crate::frames::Cnb;
use crate::imu::ImuErrorModel;
use crate::names::Named;
use crate::records::{Geodetic, ImuIncrement};
use std::fmt;

/// How to align.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AlignMethod {
    /// Kalman fine alignment when the data allow it, else the inertial-frame coarse alignment.
    Auto,
    /// Analytic (double-vector) coarse alignment: a base at rest only.
    Analytic,
    /// Inertial-frame coarse alignment: robust to sway.
    Inertial,
    /// Kalman fine alignment from the inertial-frame result.
    Kalman,
    /// In motion with GNSS: the heading from the track, then the filter ([`in_motion`]).
    Gnss,
}

impl Named for AlignMethod {
    const ALL: &'static [(&'static str, Self)] = &[
        ("auto", AlignMethod::Auto),
        ("analytic", AlignMethod::Analytic),
        ("inertial", AlignMethod::Inertial),
        ("kalman", AlignMethod::Kalman),
        ("gnss", AlignMethod::Gnss),
    ];
}

/// What the alignment is asked to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlignSettings {
    /// The method.
    pub method: AlignMethod,
    /// Use only the first `duration_s` seconds of the data (all of it when `None`).
    pub duration_s: Option<f64>,
    /// How far the IMU may move about its place (sway, heave, people getting in) [m]: the σ of the
    /// fine alignment's position and zero-velocity measurements (as m/s).
    pub base_motion_m: f64,
}

impl Default for AlignSettings {
    fn default() -> Self {
        Self {
            method: AlignMethod::Auto,
            duration_s: None,
            base_motion_m: 0.05,
        }
    }
}

/// Shortest data a static alignment accepts [s].
pub const MIN_DURATION_S: f64 = 10.0;
/// Shortest data the Kalman fine alignment is chosen for by `auto` [s].
pub const MIN_KALMAN_S: f64 = 60.0;
/// Largest |latitude| [deg] at which the heading is sought.
pub const MAX_LAT_DEG: f64 = 89.0;

/// Why an alignment could not be made.
#[derive(Debug, Clone, PartialEq)]
pub enum AlignError {
    /// Too little data.
    TooShort {
        /// Seconds of data.
        seconds: f64,
        /// Seconds needed.
        needed: f64,
    },
    /// Too close to a pole for the heading.
    NearPole {
        /// The latitude [deg].
        lat_deg: f64,
    },
    /// The IMU moved during the data (a static method cannot use them).
    Moving {
        /// The velocity change the fit could not explain [m/s].
        velocity_mps: f64,
    },
    /// The vehicle turned during the data: it drives, and a static method cannot use them.
    Turning {
        /// The turn about the vertical beyond the gyros' steady drift [deg].
        degrees: f64,
        /// When the turn was largest [s].
        at_s: f64,
    },
    /// The data span no attitude (e.g. no specific force).
    Degenerate(String),
}

impl fmt::Display for AlignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AlignError::TooShort { seconds, needed } => write!(
                f,
                "the data last {seconds:.3} s; allowed: at least {needed} s (the Earth rate and gravity \
                 are averaged over the data)"
            ),
            AlignError::NearPole { lat_deg } => write!(
                f,
                "latitude {lat_deg:.4}° is beyond ±{MAX_LAT_DEG}°: near the pole the Earth rate is \
                 nearly vertical, its horizontal part ω_ie·cos L (which points north) vanishes, and the \
                 heading cannot be found from it"
            ),
            AlignError::Moving { velocity_mps } => write!(
                f,
                "the IMU moved: its velocity changed by {velocity_mps:.2} m/s over the data, more than \
                 the {} m/s a base at rest or swaying shows; a static alignment needs data at rest (use \
                 the part before the vehicle moved, `--duration-s`), or align in motion on GNSS fixes \
                 (`--gnss FILE`, method gnss)",
                coarse::MAX_BASE_VELOCITY
            ),
            AlignError::Turning { degrees, at_s } => write!(
                f,
                "the vehicle moves: it turned by {degrees:.0}° about the vertical (beyond the gyros' steady \
                 drift) by t = {at_s:.1} s; a static alignment needs the vehicle at rest or swaying in place \
                 (use the part before it moved, `--duration-s`), or align in motion on GNSS fixes \
                 (`--gnss FILE`, method gnss)"
            ),
            AlignError::Degenerate(m) => write!(f, "no attitude fits the data: {m}"),
        }
    }
}

impl std::error::Error for AlignError {}

/// The attitude estimate at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Time [s] (the end of the data used so far).
    pub t: f64,
    /// The attitude.
    pub attitude: Euler,
    /// Its 1σ [pitch, roll, yaw] [rad].
    pub sigma: [f64; 3],
    /// Gyro bias estimate [rad/s] (body axes; the Kalman alignment only).
    pub gyro_bias: Option<[f64; 3]>,
    /// Accelerometer bias estimate [m/s²] (the Kalman alignment only).
    pub accel_bias: Option<[f64; 3]>,
}

impl Estimate {
    /// The estimate of the filter `f` whose navigator is at `nav` (its covariance brought up to date).
    fn of_filter(f: &mut crate::fusion::Fusion, nav: &crate::records::NavState) -> Self {
        let sigma = f.sigma();
        let (gyro_bias, accel_bias) = f.biases();
        Self {
            t: nav.t,
            attitude: nav.euler(),
            sigma: sigma.attitude,
            gyro_bias: Some(gyro_bias),
            accel_bias: Some(accel_bias),
        }
    }

    /// Appends the filter's estimate at its last state to `history`, unless the history already ends
    /// there.
    fn close_history(history: &mut Vec<Self>, f: &mut crate::fusion::Fusion) {
        let last = *f.state();
        if history.last().is_none_or(|e| e.t < last.t) {
            history.push(Self::of_filter(f, &last));
        }
    }
}

/// The theoretical limits of a static alignment with a sensor model, at a latitude, after T seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticLimits {
    /// Levelling limit from the accelerometer bias, σ_∇/g [rad].
    pub level_bias: f64,
    /// Gyrocompassing limit from the gyro bias, σ_ε/(ω_ie cos L) [rad].
    pub heading_bias: f64,
    /// Levelling noise after T, VRW/(g·√T) [rad].
    pub level_noise: f64,
    /// Heading noise after T, ARW/(ω_ie·cos L·√T) [rad].
    pub heading_noise: f64,
}

impl StaticLimits {
    /// The limits for `imu` at latitude `lat`, height `height`, after `t` seconds (horizontal axes:
    /// the root mean square of the x and y sensors, as the heading is not known beforehand).
    pub fn new(imu: &ImuErrorModel, lat: f64, height: f64, t: f64) -> Self {
        let g = Local::new(lat, height).gravity();
        let w_h = OMEGA_IE * lat.cos();
        let bias = |tr: &crate::imu::TriadErrors| {
            let a = |i: usize| {
                tr.bias[i].powi(2) + tr.turn_on_sigma[i].powi(2) + tr.gm_sigma[i].powi(2)
            };
            (0.5 * (a(0) + a(1))).sqrt()
        };
        let white = |tr: &crate::imu::TriadErrors| {
            (0.5 * (tr.white[0].powi(2) + tr.white[1].powi(2))).sqrt()
        };
        Self {
            level_bias: bias(&imu.accel) / g,
            heading_bias: bias(&imu.gyro) / w_h,
            level_noise: white(&imu.accel) / (g * t.sqrt()),
            heading_noise: white(&imu.gyro) / (w_h * t.sqrt()),
        }
    }

    /// The combined 1σ [pitch, roll, yaw] [rad].
    pub fn sigma(&self) -> [f64; 3] {
        let level = self.level_bias.hypot(self.level_noise);
        [level, level, self.heading_bias.hypot(self.heading_noise)]
    }
}

/// The misalignment φ [E, N, U] [rad] a static alignment at attitude `attitude`, latitude `lat` and
/// height `height` settles at for the constant biases (`bias`) of `imu`: φ_E = −∇_N/g, φ_N = ∇_E/g,
/// φ_U = −ε_E/(ω_ie cos L), the biases resolved in navigation axes.
pub fn bias_limit(imu: &ImuErrorModel, attitude: &Euler, lat: f64, height: f64) -> [f64; 3] {
    let c = *attitude.to_dcm().matrix();
    let acc = c * nalgebra::Vector3::from(imu.accel.bias);
    let gyro = c * nalgebra::Vector3::from(imu.gyro.bias);
    let g = Local::new(lat, height).gravity();
    [-acc.y / g, acc.x / g, -gyro.x / (OMEGA_IE * lat.cos())]
}

/// The misalignment φ [E, N, U] [rad] of an estimated `attitude` against the `truth`:
/// C^n_b(estimate) = exp(−[φ×])·C^n_b(truth), as in the error files.
pub fn misalignment(attitude: &Euler, truth: &crate::records::TruthState) -> [f64; 3] {
    let nav = crate::records::NavState {
        q: attitude.to_quaternion(),
        ..crate::records::NavState::from_truth(truth)
    };
    crate::records::NavError::new(&nav, truth).misalignment
}

/// An alignment's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Alignment {
    /// The method that made it (`auto` resolved).
    pub method: AlignMethod,
    /// The estimate at the end of the data used.
    pub result: Estimate,
    /// The estimate over time (once per second for the Kalman alignment; the coarse methods at the end).
    pub history: Vec<Estimate>,
    /// The coarse attitude at the end of the data (the inertial-frame one, or the analytic one).
    pub coarse: Euler,
    /// The theoretical limits of a static alignment on the data (none in motion).
    pub limits: Option<StaticLimits>,
    /// Seconds of data used.
    pub duration_s: f64,
    /// Whether the gyros can sense the Earth's rotation well enough for a heading (their bias below a
    /// third of its horizontal part); when not, the yaw is only as good as its σ.
    pub heading_observable: bool,
    /// In motion: the aligning filter's whole state at the result (position and velocity too), from
    /// which navigation goes on.
    pub nav: Option<crate::records::NavState>,
}

/// The smallest turn about the vertical, beyond the gyros' steady drift, taken as the vehicle driving
/// [deg]: a moored ship yaws by a few degrees, a parked car by less.
pub const MAX_STATIC_TURN_DEG: f64 = 10.0;

/// Whether the data show the vehicle turning: the angle turned about the mean specific force's
/// direction (the vertical, whatever the IMU's axes), less the straight line fitted to it (a constant
/// gyro bias and the Earth's rate turn it steadily), beyond [`MAX_STATIC_TURN_DEG`] and five times the
/// angle random walk's σ over the data.
pub fn turning(samples: &[ImuIncrement], imu: &ImuErrorModel) -> Option<AlignError> {
    let mut f = nalgebra::Vector3::zeros();
    for s in samples {
        f += s.dvel.vector();
    }
    let up = f.try_normalize(1e-12)?;
    let (mut psi, mut t) = (0.0, 0.0);
    let (mut n, mut st, mut stt, mut sp, mut stp) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut series = Vec::with_capacity(samples.len());
    for s in samples {
        psi += s.dtheta.vector().dot(&up);
        t += s.dt;
        series.push((t, psi));
        n += 1.0;
        st += t;
        stt += t * t;
        sp += psi;
        stp += t * psi;
    }
    let det = n * stt - st * st;
    if n < 3.0 || det <= 0.0 {
        return None;
    }
    let b = (n * stp - st * sp) / det;
    let a = (sp - b * st) / n;
    let (worst, at) = series
        .iter()
        .map(|(t, p)| ((p - a - b * t).abs(), *t))
        .fold((0.0, 0.0), |m, x| if x.0 > m.0 { x } else { m });
    let arw = imu.gyro.white.iter().fold(0.0f64, |m, w| m.max(*w));
    let limit = MAX_STATIC_TURN_DEG.to_radians().max(5.0 * arw * t.sqrt());
    let t0 = samples.first().map_or(0.0, |s| s.t - s.dt);
    (worst > limit).then(|| AlignError::Turning {
        degrees: worst.to_degrees(),
        at_s: t0 + at,
    })
}

/// Aligns at `site` on `samples` (an IMU at rest or swaying there), the sensors modelled by `imu` (for
/// the σ and the fine filter), as `settings` say.
pub fn align(
    samples: &[ImuIncrement],
    site: Geodetic,
    imu: &ImuErrorModel,
    settings: &AlignSettings,
) -> Result<Alignment, AlignError> {
    if settings.method == AlignMethod::Gnss {
        return Err(AlignError::Degenerate(
            "the gnss method aligns a moving vehicle on GNSS fixes (in_motion; `sinsim align --gnss`)"
                .into(),
        ));
    }
    if site.lat.to_degrees().abs() > MAX_LAT_DEG {
        return Err(AlignError::NearPole {
            lat_deg: site.lat.to_degrees(),
        });
    }
    let t0 = samples.first().map_or(0.0, |s| s.t - s.dt);
    // Half a sample of slack: a clock whose interval is a hair short of 1/rate still gives 10 s.
    let half = samples.first().map_or(0.0, |s| 0.5 * s.dt);
    let used = match settings.duration_s {
        Some(d) => &samples[..samples.partition_point(|s| s.t - t0 <= d + half)],
        None => samples,
    };
    let duration_s = used.last().map_or(0.0, |s| s.t - t0);
    if duration_s + half < MIN_DURATION_S {
        return Err(AlignError::TooShort {
            seconds: duration_s,
            needed: MIN_DURATION_S,
        });
    }
    let limits = StaticLimits::new(imu, site.lat, site.height, duration_s);
    let sigma = limits.sigma();
    let heading_observable = limits.heading_bias < 1.0 / 3.0;
    let t_end = t0 + duration_s;
    let at_end = |c: &Cnb, method| {
        let e = Estimate {
            t: t_end,
            attitude: Euler::from_dcm(c),
            sigma,
            gyro_bias: None,
            accel_bias: None,
        };
        (e, method)
    };
    if let Some(turn) = turning(used, imu) {
        return Err(turn);
    }
    let fit = coarse::inertial(used, site.lat, site.height)?;
    // Gyros that track the base well enough to gyrocompass also tell a moving base from a swaying one
    // (the fit's residual velocity). Gyros that cannot (MEMS: their bias turns the tracked frame by
    // degrees a minute) leave only the accelerometers: a mean specific force that is not gravity.
    if heading_observable && fit.residual_mps > coarse::MAX_BASE_VELOCITY {
        return Err(AlignError::Moving {
            velocity_mps: fit.residual_mps,
        });
    }
    if !heading_observable {
        let (mut dv, mut t) = (nalgebra::Vector3::zeros(), 0.0);
        for s in used {
            dv += s.dvel.vector();
            t += s.dt;
        }
        let excess = (dv.norm() / t - Local::new(site.lat, site.height).gravity()).abs();
        if excess > 0.2 {
            return Err(AlignError::Moving {
                velocity_mps: excess * t,
            });
        }
    }
    let method = match settings.method {
        AlignMethod::Auto if duration_s >= MIN_KALMAN_S && heading_observable => {
            AlignMethod::Kalman
        }
        AlignMethod::Auto if heading_observable => AlignMethod::Inertial,
        // The inertial-frame method needs gyros that track the base: without them, the level from
        // gravity alone (the heading is then only as good as its σ).
        AlignMethod::Auto => AlignMethod::Analytic,
        m => m,
    };
    let (result, history, coarse_attitude) = match method {
        AlignMethod::Analytic => {
            let c = coarse::analytic(used, site.lat, site.height)?;
            let (e, _) = at_end(&c, method);
            (e, vec![e], e.attitude)
        }
        AlignMethod::Inertial => {
            let (e, _) = at_end(&fit.end, method);
            (e, vec![e], e.attitude)
        }
        AlignMethod::Kalman | AlignMethod::Auto | AlignMethod::Gnss => {
            // The filter starts from the coarse attitude at the start with three times its σ (its
            // small-angle model wants the start within a few degrees: a heading the gyros cannot sense
            // is left to the coarse result).
            let sigma0 = [
                (3.0 * sigma[0]).clamp(1e-5, 0.05),
                (3.0 * sigma[1]).clamp(1e-5, 0.05),
                (3.0 * sigma[2]).clamp(1e-4, 0.2),
            ];
            let history = fine::kalman(used, site, fit.start, sigma0, imu, settings)?;
            let last = *history.last().expect("at least one estimate");
            (last, history, Euler::from_dcm(&fit.end))
        }
    };
    Ok(Alignment {
        method,
        result,
        history,
        coarse: coarse_attitude,
        limits: Some(limits),
        duration_s,
        heading_observable,
        nav: None,
    })
}
