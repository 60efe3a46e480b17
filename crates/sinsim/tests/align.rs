//! Initial alignment against theory: at rest the Kalman fine alignment settles at the classic limit
//! φ_E = −∇_N/g, φ_N = ∇_E/g, φ_U = −ε_E/(ω_ie cos L) set by the biases; on a swaying base the analytic
//! method fails and the inertial-frame + Kalman alignment still reaches that limit; bad data are refused.

use sinsim::align::{
    align, bias_limit, misalignment, AlignError, AlignMethod, AlignSettings, StaticLimits,
};
use sinsim::imu::units::{DEG_PER_HOUR, DEG_PER_SQRT_HOUR, MICRO_G, MPS_PER_SQRT_HOUR};
use sinsim::imu::{ImuErrorModel, TriadErrors};
use sinsim::records::{Geodetic, ImuIncrement, TruthState};
use sinsim::{InitialState, Scenario, SegmentMotion, Simulation};

/// A navigation-grade IMU with constant biases (the limit's premise) and white noise low enough
/// (ARW 0.0005 °/√h: 1e-4 rad of heading noise after 10 minutes at 34°) that the bias limit dominates.
fn nav_grade(gyro_bias_dph: [f64; 3], accel_bias_ug: [f64; 3]) -> ImuErrorModel {
    ImuErrorModel {
        gyro: TriadErrors {
            bias: gyro_bias_dph.map(|b| b * DEG_PER_HOUR),
            white: [0.0005 * DEG_PER_SQRT_HOUR; 3],
            ..TriadErrors::default()
        },
        accel: TriadErrors {
            bias: accel_bias_ug.map(|b| b * MICRO_G),
            white: [0.003 * MPS_PER_SQRT_HOUR; 3],
            ..TriadErrors::default()
        },
        ..ImuErrorModel::default()
    }
}

/// The measured increments of `segments` from `start` with `imu`, and the truth at the end.
fn data(
    start: InitialState,
    segments: Vec<sinsim::Segment>,
    imu: &ImuErrorModel,
) -> (Vec<ImuIncrement>, TruthState) {
    let s = Scenario::build("align", start, segments)
        .rate_hz(100.0)
        .errors(imu.clone())
        .finish()
        .unwrap();
    let mut out = Vec::new();
    let mut last = None;
    for step in Simulation::new(&s).seed(3).run().unwrap() {
        let step = step.unwrap();
        out.push(step.measured);
        last = Some(step.sample.truth);
    }
    (out, last.unwrap())
}

/// At rest at three latitudes, headings and grades, ten minutes each: the Kalman alignment's
/// misalignment matches the limit within twice the filter's own σ (the filter splits the tilt it sees between
/// misalignment and accelerometer bias by their priors, so it lands near the limit, not on it), and
/// that σ is what the unobservable biases allow: between 0.5 and 1.5 times the limit σ of
/// [`StaticLimits`] (σ_∇/g level, σ_ε/(ω_ie cos L) heading).
#[test]
fn static_kalman_alignment_settles_at_the_bias_limit() {
    let imu = nav_grade([0.01, -0.008, 0.006], [40.0, -30.0, 25.0]);
    for (lat, yaw, pitch, roll) in [
        (34.0, -90.6, 0.0, 0.0),
        (-52.0, 30.0, 3.0, -2.0),
        (70.0, 160.0, -1.5, 4.0),
    ] {
        let start = InitialState::at(lat, 100.0, 50.0).with_attitude(pitch, roll, yaw);
        let (samples, truth) = data(
            start,
            vec![SegmentMotion::Static { duration_s: 600.0 }.into()],
            &imu,
        );
        let site = Geodetic::new(truth.lat, truth.lon, truth.height);
        let a = align(&samples, site, &imu, &AlignSettings::default()).unwrap();
        assert_eq!(a.method, AlignMethod::Kalman);
        let phi = misalignment(&a.result.attitude, &truth);
        let want = bias_limit(&imu, &truth.attitude, truth.lat, truth.height);
        let theory = StaticLimits::new(&imu, truth.lat, truth.height, 600.0).sigma();
        // The filter's σ is of the Euler angles [pitch, roll, yaw]; at these small tilts pitch and roll
        // are the level misalignments and yaw the heading one.
        for i in 0..3 {
            let sigma = a.result.sigma[i];
            eprintln!(
                "lat {lat}: φ[{i}] = {:.3e} rad, limit {:.3e}, filter σ {sigma:.2e}, theory σ {:.2e}",
                phi[i], want[i], theory[i]
            );
            assert!(
                (phi[i] - want[i]).abs() < 2.0 * sigma,
                "lat {lat}, axis {i}: φ {:.3e} vs limit {:.3e} (σ {sigma:.2e})",
                phi[i],
                want[i]
            );
            assert!(
                (0.5..1.5).contains(&(sigma / theory[i])),
                "lat {lat}, axis {i}: filter σ {sigma:.2e} vs theory {:.2e}",
                theory[i]
            );
        }
    }
}

/// A swaying base (3°/5°/1.5° at 8/11/6 s, 0.3 m heave): the analytic method is off by far more than its
/// σ, the inertial-frame + Kalman alignment reaches the same bias limit as at rest, within 2σ.
#[test]
fn swaying_base_defeats_the_analytic_method_not_the_inertial_frame_one() {
    let imu = nav_grade([0.01, -0.008, 0.006], [40.0, -30.0, 25.0]);
    let start = InitialState::at(30.0, 114.0, 10.0).with_attitude(0.0, 0.0, 40.0);
    let sway = SegmentMotion::Sway {
        duration_s: 600.0,
        amplitude_deg: [3.0, 5.0, 1.5],
        period_s: [8.0, 11.0, 6.0],
        heave_m: 0.3,
        heave_period_s: 5.0,
    };
    let (samples, truth) = data(start, vec![sway.into()], &imu);
    let site = Geodetic::new(truth.lat, truth.lon, 10.0);
    let settings = |method| AlignSettings {
        method,
        base_motion_m: 0.5,
        ..AlignSettings::default()
    };
    let analytic = align(&samples, site, &imu, &settings(AlignMethod::Analytic)).unwrap();
    let e = misalignment(&analytic.result.attitude, &truth);
    let worst = e.iter().map(|x| x.abs()).fold(0.0, f64::max);
    eprintln!("analytic on sway: |φ| up to {:.2}°", worst.to_degrees());
    assert!(worst > 0.5f64.to_radians(), "{e:?}");
    let kalman = align(&samples, site, &imu, &settings(AlignMethod::Auto)).unwrap();
    assert_eq!(kalman.method, AlignMethod::Kalman);
    let phi = misalignment(&kalman.result.attitude, &truth);
    let want = bias_limit(&imu, &truth.attitude, truth.lat, truth.height);
    for i in 0..3 {
        let sigma = kalman.result.sigma[i];
        eprintln!(
            "sway kalman φ[{i}] = {:.3e}, limit {:.3e}, σ {sigma:.2e}",
            phi[i], want[i]
        );
        assert!((phi[i] - want[i]).abs() < 2.0 * sigma, "axis {i}");
    }
    // The analytic error is many of its σ.
    assert!(worst > 10.0 * analytic.result.sigma[0]);
}

/// Bad data: a vehicle that drives off, too short a window, a latitude beyond ±89°.
#[test]
fn bad_alignment_data_are_refused_with_the_reason() {
    let imu = nav_grade([0.01; 3], [30.0; 3]);
    let start = InitialState::at(34.0, 108.0, 400.0);
    let (moving, truth) = data(
        start,
        vec![
            SegmentMotion::Static { duration_s: 20.0 }.into(),
            SegmentMotion::Accelerate {
                accel_mps2: 1.0,
                end: sinsim::motion::SpeedChangeEnd::Duration(10.0),
            }
            .into(),
        ],
        &imu,
    );
    let site = Geodetic::new(truth.lat, 108f64.to_radians(), 400.0);
    let e = align(&moving, site, &imu, &AlignSettings::default()).unwrap_err();
    assert!(matches!(e, AlignError::Moving { .. }), "{e}");
    assert!(e.to_string().contains("the IMU moved"), "{e}");
    // The first 20 s alone are at rest.
    let ok = AlignSettings {
        duration_s: Some(20.0),
        ..AlignSettings::default()
    };
    assert!(align(&moving, site, &imu, &ok).is_ok());
    let short = AlignSettings {
        duration_s: Some(5.0),
        ..AlignSettings::default()
    };
    let e = align(&moving, site, &imu, &short).unwrap_err();
    assert!(e.to_string().contains("at least 10 s"), "{e}");
    let pole = Geodetic::new(89.5f64.to_radians(), 0.0, 0.0);
    let e = align(&moving, pole, &imu, &ok).unwrap_err();
    assert!(e.to_string().contains("near the pole"), "{e}");
}

/// In motion with GNSS: a car at rest for 10 s drives off (1.5 m/s² to 15 m/s), turns left and right
/// and changes speed; a tactical IMU, RTK fixes with velocity at 5 Hz. The heading from the track starts
/// the filter as soon as the car moves; after the manoeuvres the heading error is within 3σ and below
/// 0.5°, and the σ has fallen from the initial 5°.
#[test]
fn in_motion_alignment_with_gnss_converges_on_a_car() {
    use sinsim::align::{in_motion, InMotionSettings};
    use sinsim::gnss::{GnssPreset, GnssSettings};
    use sinsim::motion::SpeedChangeEnd;
    let start = InitialState::at(34.0, 108.0, 400.0).with_attitude(0.0, 0.0, 137.0);
    let turn = |direction, angle_deg| SegmentMotion::Turn {
        direction,
        angle_deg,
        duration_s: 10.0,
        roll_s: 1.0,
    };
    let segments: Vec<sinsim::Segment> = vec![
        SegmentMotion::Static { duration_s: 10.0 }.into(),
        SegmentMotion::Accelerate {
            accel_mps2: 1.5,
            end: SpeedChangeEnd::ToSpeed(15.0),
        }
        .into(),
        SegmentMotion::Uniform { duration_s: 20.0 }.into(),
        turn(sinsim::TurnDirection::Left, 90.0).into(),
        SegmentMotion::Uniform { duration_s: 20.0 }.into(),
        turn(sinsim::TurnDirection::Right, 90.0).into(),
        SegmentMotion::Decelerate {
            accel_mps2: 1.0,
            end: SpeedChangeEnd::ToSpeed(8.0),
        }
        .into(),
        SegmentMotion::Uniform { duration_s: 30.0 }.into(),
    ];
    let mut gnss = GnssSettings::preset(GnssPreset::Rtk, 5.0);
    gnss.velocity_sigma_mps = Some([0.03, 0.03, 0.05]);
    let s = Scenario::build("drive-off", start, segments)
        .rate_hz(100.0)
        .preset(sinsim::imu::Preset::Tactical)
        .gnss(gnss)
        .finish()
        .unwrap();
    let (mut samples, mut fixes, mut truths) = (Vec::new(), Vec::new(), Vec::new());
    for step in Simulation::new(&s).seed(9).run().unwrap() {
        let step = step.unwrap();
        samples.push(step.measured);
        truths.push(step.sample.truth);
        if let Some(f) = step.fix() {
            fixes.push(*f);
        }
    }
    let a = in_motion(
        &samples,
        &fixes,
        &s.imu.errors,
        &InMotionSettings::default(),
    )
    .unwrap();
    assert_eq!(a.method, AlignMethod::Gnss);
    let first = a.history[0];
    assert!(
        first.t > 10.0 && first.t < 13.0,
        "starts once moving: {}",
        first.t
    );
    let truth_at = |t: f64| truths[(t * 100.0).round() as usize - 1];
    let yaw_err = |e: &sinsim::align::Estimate| {
        sinsim::attitude::wrap_pi(e.attitude.yaw - truth_at(e.t).attitude.yaw)
    };
    for e in a.history.iter().step_by(10) {
        eprintln!(
            "t {:6.1} s: yaw error {:8.4}°, σ {:.4}°",
            e.t,
            yaw_err(e).to_degrees(),
            e.sigma[2].to_degrees()
        );
    }
    let r = a.result;
    let err = yaw_err(&r);
    assert!(err.abs() < 3.0 * r.sigma[2], "{err} vs σ {}", r.sigma[2]);
    assert!(err.abs() < 0.5f64.to_radians(), "{}", err.to_degrees());
    assert!(
        r.sigma[2] < 0.2 * 5f64.to_radians(),
        "{}",
        r.sigma[2].to_degrees()
    );
}

/// MEMS gyros (the industrial preset, an ADIS16488: a turn-on bias of 0.2 °/s, far above the Earth
/// rate's 12 °/h horizontal part at 34°) cannot find the heading, nor track a base well enough for the
/// inertial-frame method: `auto` takes the analytic levelling and says the heading is not observable,
/// with a yaw σ of tens of degrees; the level is still found within its σ.
#[test]
fn mems_gyros_cannot_find_the_heading_and_say_so() {
    let imu = sinsim::imu::Preset::Industrial.model();
    let start = InitialState::at(34.0, 108.0, 400.0).with_attitude(1.0, -2.0, 50.0);
    let (samples, truth) = data(
        start,
        vec![SegmentMotion::Static { duration_s: 120.0 }.into()],
        &imu,
    );
    let site = Geodetic::new(truth.lat, truth.lon, truth.height);
    let a = align(&samples, site, &imu, &AlignSettings::default()).unwrap();
    assert_eq!(a.method, AlignMethod::Analytic);
    assert!(!a.heading_observable);
    assert!(
        a.result.sigma[2] > 0.5,
        "yaw σ {}°",
        a.result.sigma[2].to_degrees()
    );
    let phi = misalignment(&a.result.attitude, &truth);
    for (i, (p, sigma)) in phi.iter().zip(a.result.sigma).take(2).enumerate() {
        assert!(p.abs() < 3.0 * sigma, "level {i}: {p} vs σ {sigma}");
    }
}
