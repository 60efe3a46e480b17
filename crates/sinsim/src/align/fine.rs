//! Fine alignment by the Kalman filter: the library's GNSS/INS filter (the one navigator, the one error
//! model) at a known position, told every 0.1 s that the base is at rest (zero-velocity update) and
//! every second that it has not left its place (a position fix of the site). From a coarse attitude it
//! estimates the misalignment and the sensor biases; at rest the horizontal accelerometer biases and
//! the East gyro bias stay unobservable, so the attitude settles at the classic limit (see
//! [`super::StaticLimits`]).

use super::{AlignError, AlignSettings, Estimate};
use crate::attitude::dcm_to_quaternion;
use crate::frames::Cnb;
use crate::frames::NavVec;
use crate::fusion::{Fusion, FusionSettings, ReceiverModel};
use crate::imu::ImuErrorModel;
use crate::nav::NavConfig;
use crate::records::{Geodetic, GnssFix, ImuIncrement, NavState};

/// The fine alignment of `samples` from the attitude `start` (C^n_b at the first sample's start) at
/// `site`, with the filter's sensor model `imu` and initial misalignment σ `sigma0` [E, N, U] [rad];
/// the estimate once per second and at the end.
pub(super) fn kalman(
    samples: &[ImuIncrement],
    site: Geodetic,
    start: Cnb,
    sigma0: [f64; 3],
    imu: &ImuErrorModel,
    settings: &AlignSettings,
) -> Result<Vec<Estimate>, AlignError> {
    let t0 = samples.first().map_or(0.0, |s| s.t - s.dt);
    let initial = NavState {
        t: t0,
        lat: site.lat,
        lon: site.lon,
        height: site.height,
        vel: NavVec::zeros(),
        q: dcm_to_quaternion(&start),
    };
    let motion = settings.base_motion_m;
    let fusion = FusionSettings {
        initial_sigma_position_m: motion.max(0.01),
        initial_sigma_velocity_mps: motion.max(0.01),
        initial_sigma_attitude: sigma0,
        zupt: true,
        zupt_sigma_mps: motion.max(0.01),
        ..FusionSettings::default()
    };
    let mut filter = Fusion::new(
        initial,
        NavConfig::default(),
        &fusion,
        imu,
        &ReceiverModel::white([0.0; 3], 0.0),
        0,
    );
    let fix = |t: f64| GnssFix {
        t,
        position: site,
        velocity: None,
        sigma_position: [motion.max(0.01); 3],
        sigma_velocity: None,
    };
    let mut out = Vec::new();
    let mut next_fix = t0 + 1.0;
    let mut next_out = t0 + 1.0;
    for s in samples {
        filter.set_truth_speed(0.0);
        if s.t >= next_fix - 1e-9 {
            filter.add_fix(fix(next_fix));
            next_fix += 1.0;
        }
        if let Some(nav) = filter.push(s) {
            if nav.t >= next_out - 1e-9 {
                next_out += 1.0;
                out.push(Estimate::of_filter(&mut filter, &nav));
            }
        }
    }
    Estimate::close_history(&mut out, &mut filter);
    Ok(out)
}
