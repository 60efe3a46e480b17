//! Truth and ideal-IMU checks against closed forms and independent integrals.

mod common;

use approx::assert_relative_eq;
use common::run;
use sinsim::attitude::Euler;
use sinsim::earth::{self, Local};
use sinsim::frames::NavVec;
use sinsim::motion::PhasePart;

/// Static vehicle: ω^b_ib = C^b_n·ω^n_ie and f^b = C^b_n·[0, 0, g] exactly (ω^n_en = 0, v = 0), so over Δt
/// the increments are those vectors times Δt (docs/conventions.md, Earth model; the IMU equations of module 3).
#[test]
fn static_increments_are_earth_rate_and_gravity() {
    for &(lat, h, pitch, roll, yaw) in &[
        (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64),
        (34.0, 100.0, 0.0, 0.0, 30.0),
        (-62.5, 3500.0, 5.0, -3.0, -120.0),
        (80.0, -50.0, -10.0, 20.0, 179.0),
    ] {
        let text = format!(
            "[initial]\nlat_deg = {lat}\nlon_deg = 7\nheight_m = {h}\npitch_deg = {pitch}\nroll_deg = {roll}\nyaw_deg = {yaw}\n\
             [imu]\nrate_hz = 50\n[[segment]]\nkind = \"static\"\nduration_s = 2\n"
        );
        let (_, samples) = run(&text);
        assert_eq!(samples.len(), 100);
        let local = Local::new(lat.to_radians(), h);
        let cnb = Euler::from_degrees(pitch, roll, yaw).to_dcm();
        let w = cnb.transpose_mul(&local.earth_rate_n());
        let f = cnb.transpose_mul(&NavVec::new(0.0, 0.0, local.gravity()));
        for s in &samples {
            let dt = s.imu.dt;
            assert_relative_eq!(dt, 0.02, max_relative = 1e-12);
            for (got, want) in s.imu.dtheta.to_array().iter().zip((w * dt).to_array()) {
                assert!(
                    (got - want).abs() <= 1e-12 * (w * dt).norm(),
                    "{got} vs {want}"
                );
            }
            for (got, want) in s.imu.dvel.to_array().iter().zip((f * dt).to_array()) {
                assert!(
                    (got - want).abs() <= 1e-12 * (f * dt).norm(),
                    "{got} vs {want}"
                );
            }
            assert_eq!(s.truth.lat, lat.to_radians());
            assert_eq!(s.truth.height, h);
        }
    }
}

/// Meridian arc ∫_{φ0}^{φ1} (R_M(φ) + h) dφ by composite Simpson in latitude (not time), 20 000 panels.
fn meridian_arc(phi0: f64, phi1: f64, h: f64) -> f64 {
    let n = 20_000;
    let dx = (phi1 - phi0) / n as f64;
    let f = |p: f64| earth::meridian_radius(p) + h;
    let mut s = f(phi0) + f(phi1);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        s += w * f(phi0 + i as f64 * dx);
    }
    s * dx / 3.0
}

/// Straight northbound leg at constant speed: the meridian arc from the start to the final latitude equals
/// v·T (the length of the path at constant height), to 1 µm (the issue asks for 1 mm).
#[test]
fn northbound_leg_matches_meridian_arc() {
    for &(lat, h, v, t) in &[
        (34.0f64, 100.0f64, 250.0, 600.0),
        (-45.0, 10_000.0, 300.0, 1200.0),
    ] {
        let text = format!(
            "[initial]\nlat_deg = {lat}\nlon_deg = 101\nheight_m = {h}\nspeed_mps = {v}\n\
             [[segment]]\nkind = \"uniform\"\nduration_s = {t}\n"
        );
        let (_, samples) = run(&text);
        let end = samples.last().unwrap().truth;
        assert_relative_eq!(end.t, t, max_relative = 1e-15);
        let arc = meridian_arc(lat.to_radians(), end.lat, h);
        println!(
            "northbound {lat}°, {v} m/s × {t} s: arc − v·T = {:e} m",
            arc - v * t
        );
        assert!((arc - v * t).abs() < 1e-6, "arc {arc} vs {}", v * t);
        // Longitude does not move (v_E = 0 exactly), height stays.
        assert_eq!(end.lon, 101f64.to_radians());
        assert!((end.height - h).abs() < 1e-9);
    }
}

/// Straight eastbound leg (yaw −90°, counter-clockwise): the path is the parallel circle of radius
/// (R_N + h)·cos φ, so Δλ = v·T/((R_N + h) cos φ), to 1 µm along the parallel.
#[test]
fn eastbound_leg_matches_parallel_circle() {
    let (lat, h, v, t) = (34.0f64, 100.0, 200.0, 780.0);
    let text = format!(
        "[initial]\nlat_deg = {lat}\nlon_deg = 101\nheight_m = {h}\nspeed_mps = {v}\nyaw_deg = -90\n\
         [[segment]]\nkind = \"uniform\"\nduration_s = {t}\n"
    );
    let (_, samples) = run(&text);
    let end = samples.last().unwrap().truth;
    let phi = lat.to_radians();
    let r = (earth::prime_vertical_radius(phi) + h) * phi.cos();
    let dlon = v * t / r;
    println!(
        "eastbound: along-parallel error {:e} m",
        (end.lon - 101f64.to_radians() - dlon) * r
    );
    assert!(((end.lon - 101f64.to_radians() - dlon) * r).abs() < 1e-6);
    assert!(((end.lat - phi) * earth::meridian_radius(phi)).abs() < 1e-6);
}

const TURN: &str = r#"
[initial]
lat_deg = 34.0
lon_deg = 101.0
height_m = 1000.0
speed_mps = 100.0
[imu]
rate_hz = 200
[[segment]]
kind = "uniform"
duration_s = 3.3
[[segment]]
kind = "turn"
direction = "right"
angle_deg = 90
duration_s = 15.7
roll_s = 2.1
[[segment]]
kind = "uniform"
duration_s = 2
"#;

/// Coordinated turn: bank = atan(v·ω/g) (paper eq. 3), no lateral specific force in the steady phase beyond
/// the Coriolis and transport-rate terms, and a heading change of exactly `angle_deg`.
#[test]
fn coordinated_turn() {
    let (plan, samples) = run(TURN);
    let v: f64 = 100.0;
    let omega = 90f64.to_radians() / 15.7;
    let g = earth::gravity(34f64.to_radians(), 1000.0);
    let bank = (v * omega / g).atan();
    let summary = &plan.segments[1];
    assert_relative_eq!(
        summary.bank_deg.unwrap(),
        bank.to_degrees(),
        max_relative = 1e-14
    );
    // Right turn: right wing down (roll > 0), yaw decreases by 90°.
    let steady = plan
        .phases
        .iter()
        .find(|p| p.part == PhasePart::SteadyTurn)
        .unwrap();
    assert_relative_eq!(steady.euler0.roll, bank, max_relative = 1e-14);
    // Bound on the sensed lateral force left over: |(2ω_ie + ω_en) × v| ≤ (2ω_ie + v/R)·v.
    let bound = (2.0 * earth::OMEGA_IE + v / 6.3e6) * v + 1e-4 * g;
    let mut checked = 0;
    for s in &samples {
        let t0 = s.truth.t - s.imu.dt;
        if t0 >= steady.t0 && s.truth.t <= steady.end() {
            let f = s.imu.dvel * (1.0 / s.imu.dt);
            assert!(
                f.x().abs() < bound,
                "lateral f {} at t={}",
                f.x(),
                s.truth.t
            );
            // The lift carries weight and centripetal force: |f| = g / cos γ to the same bound.
            assert!((f.z() - g / bank.cos()).abs() < bound, "f_z {}", f.z());
            checked += 1;
        }
    }
    assert!(checked > 3000);
    // Compared with the centripetal acceleration v·ω ≈ 10 m/s², the residual is below 0.3 %.
    assert!(bound < 3e-3 * v * omega);
    let end = samples.last().unwrap().truth;
    assert_relative_eq!(end.attitude.yaw, -90f64.to_radians(), epsilon = 1e-12);
    assert!(end.attitude.roll.abs() < 1e-12);
    // The velocity follows the heading: it now points East at the same speed.
    assert_relative_eq!(end.vel.x(), v, epsilon = 1e-9);
    assert!(end.vel.y().abs() < 1e-9);
}

/// Climb: the height gain is two circular arcs of radius r = v/θ̇ (each r·(1 − cos θ)) plus the straight part
/// v·T·sin θ (paper, module 1, climb phases); ḣ = v_U exactly, so the truth matches to quadrature accuracy.
#[test]
fn climb_height_matches_geometry() {
    let (v, angle, pitch_s, dur) = (150.0f64, 12.0f64, 4.3, 27.1);
    let text = format!(
        "[initial]\nlat_deg = 34\nlon_deg = 101\nheight_m = 100\nspeed_mps = {v}\n[imu]\nrate_hz = 100\n\
         [[segment]]\nkind = \"climb\"\nangle_deg = {angle}\npitch_s = {pitch_s}\nduration_s = {dur}\n\
         [[segment]]\nkind = \"dive\"\nangle_deg = 5\npitch_s = 2\nduration_s = 10\n\
         [[segment]]\nkind = \"uniform\"\nduration_s = 1.03\n"
    );
    let (plan, samples) = run(&text);
    let th = angle.to_radians();
    let r = v / (th / pitch_s);
    let climb = 2.0 * r * (1.0 - th.cos()) + v * dur * th.sin();
    let th2 = 5f64.to_radians();
    let r2 = v / (th2 / 2.0);
    let dive = 2.0 * r2 * (1.0 - th2.cos()) + v * 10.0 * th2.sin();
    let t_climb_end = plan.segments[0].t_end;
    let at = samples
        .iter()
        .find(|s| (s.truth.t - t_climb_end).abs() < 1e-9)
        .expect("a sample at the climb's end (35.7 s at 100 Hz)");
    println!(
        "climb: height error {:e} m",
        at.truth.height - 100.0 - climb
    );
    assert!(
        (at.truth.height - 100.0 - climb).abs() < 1e-9,
        "{}",
        at.truth.height - 100.0 - climb
    );
    assert!((plan.segments[0].height.1 - 100.0 - climb).abs() < 1e-9);
    let end = samples.last().unwrap().truth;
    assert!((end.height - 100.0 - climb + dive).abs() < 1e-7);
    assert!(end.attitude.pitch.abs() < 1e-15);
}

/// An interval that straddles segment and phase boundaries: its increments against an independent fine
/// integral (composite Simpson on each smooth piece of the interval, position by classical RK4 at 10 µs from
/// the start, both using only the closed-form motion and the Earth model).
#[test]
fn straddling_interval_matches_fine_integral() {
    straddling(0.0);
}

/// The same with the changes smoothed over 0.1 s: the windows' edges (where the motion is C²) fall inside
/// the 10 Hz intervals too, and the fine reference splits there as the generator does.
#[test]
fn smoothed_straddling_interval_matches_fine_integral() {
    straddling(0.1);
}

/// A swaying base with heave between two static stretches, at 10 Hz with its boundaries (0.37 s and
/// 0.37 + 3 s) inside sample intervals: every interval's increments against the fine integral, the
/// attitude at every sample against the closed form e₀ + A·sin(2πt/T) written out here, and the height
/// against h₀ + H·(1 − cos 2πt/T_h).
#[test]
fn sway_matches_its_closed_form_and_the_fine_integral() {
    let text = r#"
[initial]
lat_deg = 34
lon_deg = 101
height_m = 100
pitch_deg = 1
roll_deg = -2
yaw_deg = 30
[imu]
rate_hz = 10
[[segment]]
kind = "static"
duration_s = 0.37
[[segment]]
kind = "sway"
duration_s = 3.0
amplitude_deg = [2.0, 5.0, 1.5]
period_s = [1.3, 2.1, 0.7]
heave_m = 0.4
heave_period_s = 1.5
[[segment]]
kind = "static"
duration_s = 0.5
"#;
    fine_integral_check(text, 0.0, true);
    let (_, samples) = run(text);
    let (a, t) = ([2.0f64, 5.0, 1.5], [1.3, 2.1, 0.7]);
    for s in &samples {
        let tau = (s.truth.t - 0.37).clamp(0.0, 3.0);
        let off = |i: usize| a[i].to_radians() * (std::f64::consts::TAU * tau / t[i]).sin();
        let e = s.truth.attitude;
        assert!(
            (e.pitch - (1f64.to_radians() + off(0))).abs() < 1e-14,
            "{}",
            s.truth.t
        );
        assert!((e.roll - (-2f64.to_radians() + off(1))).abs() < 1e-14);
        assert!((e.yaw - (30f64.to_radians() + off(2))).abs() < 1e-14);
        let h = 100.0 + 0.4 * (1.0 - (std::f64::consts::TAU * tau / 1.5).cos());
        assert!(
            (s.truth.height - h).abs() < 1e-9,
            "height {} vs {h}",
            s.truth.height
        );
    }
}

fn straddling(smoothing_s: f64) {
    // 10 Hz, boundaries at 0.37 s (accelerate → turn roll-in) and 0.37 + 0.23 = 0.6 s... all inside intervals.
    let text = r#"
[initial]
lat_deg = 34
lon_deg = 101
height_m = 100
speed_mps = 80
[imu]
rate_hz = 10
[[segment]]
kind = "accelerate"
accel_mps2 = 3
duration_s = 0.37
[[segment]]
kind = "turn"
direction = "left"
angle_deg = 20
duration_s = 0.51
roll_s = 0.23
[[segment]]
kind = "climb"
angle_deg = 10
pitch_s = 0.33
duration_s = 0.12
"#;
    fine_integral_check(text, smoothing_s, false);
}

/// Every interval of `text` (`all`) or those straddling a boundary against the fine integral.
fn fine_integral_check(text: &str, smoothing_s: f64, all: bool) {
    let mut sc = sinsim::scenario::Scenario::from_toml_str(text, "straddling").unwrap();
    sc.motion.smoothing_s = smoothing_s;
    let plan = sc.plan().unwrap();
    let samples: Vec<_> = sinsim::trajectory::TruthGenerator::new(&plan, 10.0)
        .map(Result::unwrap)
        .collect();
    let state = |t: f64| plan.state_at(t);
    // Independent position integration (RK4 in time, 10 µs) from t = 0 to `t`. The displacement from the
    // start is accumulated separately so that rounding does not build up over the many small steps.
    let origin = [plan.lat0, plan.lon0, plan.height0];
    let pos_at = |t_target: f64| {
        let mut d = [0.0f64; 3];
        let n = (t_target / 1e-5).round() as usize;
        let h = t_target / n as f64;
        let f = |t: f64, d: [f64; 3]| {
            Local::new(origin[0] + d[0], origin[2] + d[2]).position_rate(&state(t).vel)
        };
        for i in 0..n {
            let t = i as f64 * h;
            let k1 = f(t, d);
            let k2 = f(t + h / 2.0, [0, 1, 2].map(|c| d[c] + h / 2.0 * k1[c]));
            let k3 = f(t + h / 2.0, [0, 1, 2].map(|c| d[c] + h / 2.0 * k2[c]));
            let k4 = f(t + h, [0, 1, 2].map(|c| d[c] + h * k3[c]));
            for c in 0..3 {
                d[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
            }
        }
        [0, 1, 2].map(|c| origin[c] + d[c])
    };
    let boundaries: Vec<f64> = plan
        .phases
        .iter()
        .flat_map(|p| std::iter::once(p.t0).chain(p.breaks()))
        .collect();
    let mut straddling = 0;
    for s in &samples {
        let (a, b) = (s.truth.t - s.imu.dt, s.truth.t);
        if !all && !boundaries.iter().any(|&t| t > a + 1e-9 && t < b - 1e-9) {
            continue;
        }
        straddling += 1;
        // Composite Simpson (2 000 panels) on each smooth piece of [a, b]: the rates jump at phase
        // boundaries, so the integral is the sum over the pieces. Positions advance by RK4 between nodes.
        let mut cuts = vec![a];
        cuts.extend(boundaries.iter().copied().filter(|&t| t > a && t < b));
        cuts.push(b);
        let mut y = pos_at(a);
        let mut want_w = [0.0; 3];
        let mut want_f = [0.0; 3];
        for piece in cuts.windows(2) {
            let (pa, pb) = (piece[0], piece[1]);
            let n = 2000;
            let h = (pb - pa) / n as f64;
            // Evaluate each piece with its own phase: just inside the piece's ends.
            let phase = plan.phase_index(0.5 * (pa + pb));
            let st = |t: f64| plan.phases[phase].state(t - plan.phases[phase].t0);
            for i in 0..=n {
                let t = pa + i as f64 * h;
                let (w, f) = sinsim::trajectory::sensed(&st(t), &Local::new(y[0], y[2]));
                let wt = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                for c in 0..3 {
                    want_w[c] += wt * h / 3.0 * w.to_array()[c];
                    want_f[c] += wt * h / 3.0 * f.to_array()[c];
                }
                if i < n {
                    let fr = |t: f64, y: [f64; 3]| Local::new(y[0], y[2]).position_rate(&st(t).vel);
                    let k1 = fr(t, y);
                    let k2 = fr(t + h / 2.0, [0, 1, 2].map(|c| y[c] + h / 2.0 * k1[c]));
                    let k3 = fr(t + h / 2.0, [0, 1, 2].map(|c| y[c] + h / 2.0 * k2[c]));
                    let k4 = fr(t + h, [0, 1, 2].map(|c| y[c] + h * k3[c]));
                    for c in 0..3 {
                        y[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
                    }
                }
            }
        }
        println!(
            "straddling ({a:.1}, {b:.1}]: |Δθ − ref| = {:e} rad, |Δv − ref| = {:e} m/s",
            (0..3)
                .map(|c| (s.imu.dtheta.to_array()[c] - want_w[c]).abs())
                .fold(0.0, f64::max),
            (0..3)
                .map(|c| (s.imu.dvel.to_array()[c] - want_f[c]).abs())
                .fold(0.0, f64::max)
        );
        for c in 0..3 {
            let (want_w, want_f) = (want_w[c], want_f[c]);
            let got_w = s.imu.dtheta.to_array()[c];
            let got_f = s.imu.dvel.to_array()[c];
            // Simpson with 2 000 panels per piece is good to ~1e-13 of the increment here.
            assert!(
                (got_w - want_w).abs() < 1e-12 + 1e-9 * want_w.abs(),
                "dθ[{c}] {got_w} vs {want_w} at t={b}"
            );
            assert!(
                (got_f - want_f).abs() < 1e-11 + 1e-9 * want_f.abs(),
                "dv[{c}] {got_f} vs {want_f} at t={b}"
            );
        }
        // The position at the interval's end agrees too (1e-9 m scale).
        let yb = pos_at(b);
        assert!(
            ((yb[0] - s.truth.lat) * 6.4e6).abs() < 1e-8,
            "lat diff {} m",
            (yb[0] - s.truth.lat) * 6.4e6
        );
        assert!((yb[2] - s.truth.height).abs() < 1e-8);
    }
    assert!(straddling >= 4, "only {straddling} straddling intervals");
}
