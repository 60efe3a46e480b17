//! In-motion alignment with GNSS, for a vehicle that starts moving with an unknown heading.
//!
//! The choice: a heading from the GNSS track, then the GNSS/INS filter. Once the fixes show a
//! horizontal speed of `min_speed_mps`, the velocity's direction gives the yaw (a land vehicle moves
//! along its forward axis, up to its side slip) and its climb the pitch; the roll starts level. From
//! there the filter (its small-angle model is valid: the track is within the side slip of the heading, a
//! degree or two for a car, and its initial σ says so) refines the attitude as the vehicle accelerates
//! and turns, which makes the heading observable through the velocity fixes. A large-misalignment
//! model (unknown heading from the first sample) would start earlier, at rest, but a parked vehicle
//! cannot see its heading from GNSS anyway, and the track is available the moment it moves.

use super::{AlignError, AlignMethod, Alignment, Estimate};
use crate::attitude::Euler;
use crate::frames::NavVec;
use crate::fusion::{Fusion, FusionSettings, ReceiverModel};
use crate::imu::ImuErrorModel;
use crate::nav::NavConfig;
use crate::records::{GnssFix, ImuIncrement, NavState};

/// What the in-motion alignment needs besides the data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InMotionSettings {
    /// The horizontal speed from which the track gives the heading [m/s].
    pub min_speed_mps: f64,
    /// Initial 1σ of the attitude taken from the track [pitch/roll (level), yaw] [rad]: the side slip
    /// and the unknown roll of a vehicle on the road.
    pub sigma_level: f64,
    /// Initial 1σ of the yaw [rad].
    pub sigma_yaw: f64,
    /// The receiver: lever arm and latency.
    pub receiver: ReceiverModel,
}

impl Default for InMotionSettings {
    fn default() -> Self {
        Self {
            min_speed_mps: 3.0,
            sigma_level: 2f64.to_radians(),
            sigma_yaw: 5f64.to_radians(),
            receiver: ReceiverModel::white([0.0; 3], 0.0),
        }
    }
}

/// The velocity of fix `k` [ENU m/s]: its own, or the position difference to the fix before.
fn velocity(fixes: &[GnssFix], k: usize) -> Option<NavVec> {
    if let Some(v) = fixes[k].velocity {
        return Some(v);
    }
    let (a, b) = (fixes.get(k.checked_sub(1)?)?, &fixes[k]);
    let dt = b.t - a.t;
    (dt > 0.0).then(|| {
        let d = a.position.enu_to(&b.position);
        NavVec::new(d[0] / dt, d[1] / dt, d[2] / dt)
    })
}

/// Aligns a moving vehicle: the track of `fixes` gives the start, the filter on `samples` and the
/// fixes after it refines it; the estimate once per second, the result at the last sample.
pub fn in_motion(
    samples: &[ImuIncrement],
    fixes: &[GnssFix],
    imu: &ImuErrorModel,
    settings: &InMotionSettings,
) -> Result<Alignment, AlignError> {
    let start = (0..fixes.len())
        .find_map(|k| {
            let v = velocity(fixes, k)?;
            (v.x().hypot(v.y()) >= settings.min_speed_mps).then_some((k, v))
        })
        .ok_or_else(|| {
            AlignError::Degenerate(format!(
                "the GNSS fixes never show a horizontal speed of {} m/s: an in-motion alignment needs \
                 the vehicle moving (the track gives the heading)",
                settings.min_speed_mps
            ))
        })?;
    let (k0, v) = start;
    let fix = &fixes[k0];
    // The first IMU sample ending at or after the fix: the filter starts there.
    let i0 = samples.partition_point(|s| s.t < fix.t - 1e-9);
    if i0 >= samples.len() {
        return Err(AlignError::TooShort {
            seconds: 0.0,
            needed: super::MIN_DURATION_S,
        });
    }
    let t_start = samples[i0].t;
    let dt = t_start - fix.t;
    let pos = fix
        .position
        .offset_enu([v.x() * dt, v.y() * dt, v.z() * dt]);
    let horizontal = v.x().hypot(v.y());
    let attitude = Euler::new(v.z().atan2(horizontal), 0.0, (-v.x()).atan2(v.y()));
    let initial = NavState {
        t: t_start,
        lat: pos.lat,
        lon: pos.lon,
        height: pos.height,
        vel: v,
        q: attitude.to_quaternion(),
    };
    let sp = fix.sigma_position.iter().fold(0.0f64, |m, s| m.max(*s));
    let fusion = FusionSettings {
        initial_sigma_position_m: sp.max(0.01),
        initial_sigma_velocity_mps: 0.3,
        initial_sigma_attitude: [
            settings.sigma_level,
            settings.sigma_level,
            settings.sigma_yaw,
        ],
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
    let mut next_fix = k0 + 1;
    let mut history = Vec::new();
    let mut next_out = t_start;
    history.push(Estimate::of_filter(&mut filter, &initial));
    next_out += 1.0;
    for s in &samples[i0 + 1..] {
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
    })
}
