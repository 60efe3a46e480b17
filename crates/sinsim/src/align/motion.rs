//! In-motion alignment with GNSS, for a vehicle that starts moving with an unknown heading.
//!
//! The choice: a heading from the GNSS track, then the GNSS/INS filter. Once the fixes show the vehicle
//! moving — a constant-acceleration track fitted to [`InMotionSettings::track_window_s`] of fixes, with
//! the outliers its residuals reveal left out, gives a horizontal speed of `min_speed_mps` and a displacement many
//! times the fixes' σ — the velocity's direction gives the yaw (a land vehicle moves along its forward
//! axis, up to its side slip) and its climb the pitch; the roll starts level. A single wild fix (a jump
//! of metres between two fixes, common in raw GPS) moves a fitted track by its share of the window and is
//! then removed, so it cannot start the alignment on a false heading. From there the filter (its
//! small-angle model is valid: the track is within the side slip and the fit's σ of the heading, and
//! its initial σ says so) refines the attitude as the vehicle accelerates and turns, which makes the
//! heading observable through the fixes. The result is the estimate where navigation would start: at
//! the end of the window ([`InMotionSettings::window_s`]). A large-misalignment model (unknown heading
//! from the first sample) would start earlier, at rest, but a parked vehicle cannot see its heading
//! from GNSS anyway, and the track is available the moment it moves.

use super::{AlignError, AlignMethod, Alignment, Estimate};
use crate::attitude::Euler;
use crate::frames::NavVec;
use crate::fusion::{Fusion, FusionSettings, ReceiverModel};
use crate::imu::ImuErrorModel;
use crate::nav::NavConfig;
use crate::records::{Geodetic, GnssFix, ImuIncrement, NavState};

/// What the in-motion alignment needs besides the data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InMotionSettings {
    /// The horizontal speed from which the track gives the heading [m/s].
    pub min_speed_mps: f64,
    /// The span of fixes a track (constant acceleration) is fitted to [s].
    pub track_window_s: f64,
    /// Initial 1σ of the attitude taken from the track [pitch/roll (level), yaw] [rad]: the side slip
    /// and the unknown roll of a vehicle on the road.
    pub sigma_level: f64,
    /// Initial 1σ of the yaw [rad] (the track fit's own σ is added).
    pub sigma_yaw: f64,
    /// How long the filter runs after the track gave the start [s]; `None`: over all the samples given.
    pub window_s: Option<f64>,
    /// The receiver: lever arm and latency.
    pub receiver: ReceiverModel,
}

impl Default for InMotionSettings {
    fn default() -> Self {
        Self {
            min_speed_mps: 0.3,
            track_window_s: 5.0,
            sigma_level: 2f64.to_radians(),
            sigma_yaw: 5f64.to_radians(),
            window_s: None,
            receiver: ReceiverModel::white([0.0; 3], 0.0),
        }
    }
}

/// The displacement over a track window, in fix σ, from which its direction is taken.
const MIN_DISPLACEMENT_SIGMAS: f64 = 5.0;
/// The largest σ of the track's heading taken [rad] (σ_v/v): about 3°, well inside the filter's small-angle
/// model.
const MAX_HEADING_SIGMA: f64 = 0.05;

/// Where the track starts: the last fix of the first window that shows the vehicle moving, the fitted
/// position and velocity there [local ENU m relative to that fix, m/s], and the fit's σ of the
/// horizontal velocity [m/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackStart {
    /// The fix the filter starts at.
    pub fix: usize,
    /// Its time [s].
    pub t: f64,
    /// The fitted position there.
    pub position: Geodetic,
    /// The fitted velocity [ENU m/s].
    pub velocity: NavVec,
    /// The fit's 1σ of each horizontal velocity component [m/s].
    pub sigma_velocity: f64,
    /// Fixes the fit left out as outliers.
    pub outliers: usize,
}

/// A track fitted to a window of fixes.
struct TrackFit {
    /// The position at the last fix, relative to it [ENU m].
    position: [f64; 3],
    /// The velocity there [ENU m/s].
    velocity: [f64; 3],
    /// Its σ per horizontal axis [m/s].
    sigma_velocity: f64,
    /// Fixes left out.
    outliers: usize,
    /// The horizontal displacement over the window [m].
    displacement: f64,
}

/// A quadratic (constant acceleration) fitted to the fixes `w`, positions relative to the last and
/// times relative to it: the position and velocity at the last fix, the velocity's σ, the fixes left
/// out, and the fitted horizontal displacement over the window. Outliers: residuals beyond 4 times the median horizontal residual, removed once and refitted.
/// (A straight line would do for a steady drive, but not for one that speeds up: its end lags the
/// vehicle by a·T²/12, metres for a car pulling away.)
fn fit_track(w: &[GnssFix]) -> Option<TrackFit> {
    use nalgebra::{Matrix3, Vector3};
    let last = w.last()?;
    let pts: Vec<(Vector3<f64>, [f64; 3])> = w
        .iter()
        .map(|f| {
            let t = f.t - last.t;
            (
                Vector3::new(1.0, t, 0.5 * t * t),
                last.position.enu_to(&f.position),
            )
        })
        .collect();
    // Coefficients (position, velocity, acceleration at the last fix) per axis, and the velocity's σ.
    let fit = |keep: &[bool]| -> Option<([Vector3<f64>; 3], f64)> {
        let mut n = Matrix3::zeros();
        let mut rhs = [Vector3::zeros(); 3];
        let mut count = 0.0f64;
        for ((b, p), k) in pts.iter().zip(keep) {
            if *k {
                count += 1.0;
                n += b * b.transpose();
                for i in 0..3 {
                    rhs[i] += b * p[i];
                }
            }
        }
        let inv = n.try_inverse().filter(|_| count >= 5.0)?;
        let c: [Vector3<f64>; 3] = std::array::from_fn(|i| inv * rhs[i]);
        let mut ss = 0.0;
        for ((b, p), k) in pts.iter().zip(keep) {
            if *k {
                ss += (0..2).map(|i| (p[i] - c[i].dot(b)).powi(2)).sum::<f64>() / 2.0;
            }
        }
        let var = ss / (count - 3.0).max(1.0);
        Some((c, (var * inv[(1, 1)]).sqrt()))
    };
    let residuals = |c: &[Vector3<f64>; 3]| -> Vec<f64> {
        pts.iter()
            .map(|(b, p)| (p[0] - c[0].dot(b)).hypot(p[1] - c[1].dot(b)))
            .collect()
    };
    let (c, _) = fit(&vec![true; pts.len()])?;
    let res = residuals(&c);
    let mut sorted = res.clone();
    sorted.sort_by(f64::total_cmp);
    let limit = (4.0 * sorted[sorted.len() / 2]).max(1e-6);
    let keep: Vec<bool> = res.iter().map(|r| *r <= limit).collect();
    let out = keep.iter().filter(|k| !**k).count();
    let (c, sv) = fit(&keep)?;
    // The fitted horizontal displacement over the window.
    let b0 = &pts[0].0;
    let disp = (c[0][0] - c[0].dot(b0)).hypot(c[1][0] - c[1].dot(b0));
    Some(TrackFit {
        position: c.map(|x| x[0]),
        velocity: c.map(|x| x[1]),
        sigma_velocity: sv,
        outliers: out,
        displacement: disp,
    })
}

/// The start of the track in `fixes` (see [`InMotionSettings`]), or `None` when they never show the
/// vehicle moving.
pub fn track_start(fixes: &[GnssFix], settings: &InMotionSettings) -> Option<TrackStart> {
    let mut from = 0;
    for j in 0..fixes.len() {
        while fixes[j].t - fixes[from].t > settings.track_window_s + 1e-9 {
            from += 1;
        }
        let w = &fixes[from..=j];
        if w.len() < 5 || fixes[j].t - fixes[from].t < 0.8 * settings.track_window_s {
            continue;
        }
        let Some(TrackFit {
            position: p0,
            velocity: v,
            sigma_velocity: sv,
            outliers,
            displacement: disp,
        }) = fit_track(w)
        else {
            continue;
        };
        let speed = v[0].hypot(v[1]);
        let s = &fixes[j].sigma_position;
        let sigma_h = s[0].hypot(s[1]) / std::f64::consts::SQRT_2;
        if speed >= settings.min_speed_mps
            && disp >= MIN_DISPLACEMENT_SIGMAS * sigma_h
            && sv < MAX_HEADING_SIGMA * speed
        {
            return Some(TrackStart {
                fix: j,
                t: fixes[j].t,
                position: fixes[j].position.offset_enu(p0),
                velocity: NavVec::new(v[0], v[1], v[2]),
                sigma_velocity: sv,
                outliers,
            });
        }
    }
    None
}

/// Aligns a moving vehicle: the track of `fixes` gives the start, the filter on `samples` and the
/// fixes after it refines it; the estimate once per second, the result at the end of the window (or
/// of the samples).
pub fn in_motion(
    samples: &[ImuIncrement],
    fixes: &[GnssFix],
    imu: &ImuErrorModel,
    settings: &InMotionSettings,
) -> Result<Alignment, AlignError> {
    let start = track_start(fixes, settings).ok_or_else(|| {
        AlignError::Degenerate(format!(
            "the GNSS fixes never show the vehicle moving (a straight stretch of {} s at {} m/s or more, \
             over {MIN_DISPLACEMENT_SIGMAS} times the fixes' σ): an in-motion alignment needs the vehicle \
             moving (the track gives the heading)",
            settings.track_window_s, settings.min_speed_mps
        ))
    })?;
    let v = start.velocity;
    // The first IMU sample ending at or after the fix: the filter starts there.
    let i0 = samples.partition_point(|s| s.t < start.t - 1e-9);
    if i0 >= samples.len() {
        return Err(AlignError::Degenerate(format!(
            "the track starts at {:.3} s, after the IMU's last sample ({:.3} s)",
            start.t,
            samples.last().map_or(f64::NAN, |s| s.t)
        )));
    }
    let t_start = samples[i0].t;
    let dt = t_start - start.t;
    let horizontal = v.x().hypot(v.y());
    let attitude = Euler::new(v.z().atan2(horizontal), 0.0, (-v.x()).atan2(v.y()));
    // The track is the antenna's: the IMU is the lever arm away from it.
    let lever =
        attitude.to_dcm() * crate::frames::BodyVec::from_array(settings.receiver.lever_arm_m);
    let l = lever.to_array();
    let pos = start
        .position
        .offset_enu([v.x() * dt - l[0], v.y() * dt - l[1], v.z() * dt - l[2]]);
    let initial = NavState {
        t: t_start,
        lat: pos.lat,
        lon: pos.lon,
        height: pos.height,
        vel: v,
        q: attitude.to_quaternion(),
    };
    let sp = fixes[start.fix]
        .sigma_position
        .iter()
        .fold(0.0f64, |m, s| m.max(*s));
    let sigma_yaw = settings
        .sigma_yaw
        .hypot(start.sigma_velocity / horizontal)
        .min(30f64.to_radians());
    let level = settings
        .sigma_level
        .hypot(start.sigma_velocity / horizontal)
        .min(30f64.to_radians());
    let fusion = FusionSettings {
        initial_sigma_position_m: sp.max(0.01),
        initial_sigma_velocity_mps: 0.3f64.max(3.0 * start.sigma_velocity),
        // The climb angle from the track is as uncertain as its heading (σ_v/v, the axes alike).
        initial_sigma_attitude: [level, level, sigma_yaw],
        ..FusionSettings::default()
    };
    let mut filter = Fusion::new(
        initial,
        NavConfig::default(),
        &fusion,
        imu,
        &settings.receiver,
        0,
    );
    let end = settings.window_s.map_or(f64::INFINITY, |w| t_start + w);
    let mut next_fix = start.fix + 1;
    let mut history = Vec::new();
    let mut next_out = t_start;
    history.push(Estimate::of_filter(&mut filter, &initial));
    next_out += 1.0;
    for s in &samples[i0 + 1..] {
        if s.t > end + 1e-9 {
            break;
        }
        while next_fix < fixes.len() && fixes[next_fix].t <= s.t + 1e-9 {
            filter.add_fix(fixes[next_fix]);
            next_fix += 1;
        }
        if let Some(nav) = filter.push(s) {
            if nav.t >= next_out - 1e-9 {
                next_out += 1.0;
                history.push(Estimate::of_filter(&mut filter, &nav));
            }
        }
    }
    Estimate::close_history(&mut history, &mut filter);
    let last = *filter.state();
    let result = *history.last().expect("at least the start");
    Ok(Alignment {
        method: AlignMethod::Gnss,
        result,
        coarse: attitude,
        history,
        limits: None,
        duration_s: last.t - t_start,
        heading_observable: true,
        nav: Some(last),
    })
}
