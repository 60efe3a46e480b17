//! Inertial error dynamics with closed forms: a vehicle at rest with one deliberate sensor error, navigated
//! by the full nonlinear pipeline, against the solution of the linearized SINS error equations written out
//! by hand. Each check returns the measured and the closed-form series so that tests can assert on them
//! and `sinsim validate` can tabulate and plot them.
//!
//! Notation: ω_s = √(g/R) the Schuler frequency, Ω = ω_ie the Earth rate, b an accelerometer bias, ε a gyro
//! bias, τ the vertical damping loop's time constant.

use crate::earth::{gravity, meridian_radius, prime_vertical_radius, OMEGA_IE};
use crate::imu::units::{DEG_PER_HOUR, G0, MICRO_G};
use crate::imu::ImuErrorModel;
use crate::motion::{InitialState, SegmentMotion};
use crate::nav::{NavSettings, Vertical};
use crate::records::NavError;
use crate::scenario::Scenario;
use crate::sim::{Recorder, Simulation};

/// One measured series against its closed form.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesCheck {
    /// Short name ("Schuler, North accelerometer bias: δv_N").
    pub name: String,
    /// The closed form, as text.
    pub formula: String,
    /// Unit of the values.
    pub unit: &'static str,
    /// Times [s].
    pub t: Vec<f64>,
    /// Navigation minus truth from the simulation.
    pub measured: Vec<f64>,
    /// The closed form at the same times.
    pub theory: Vec<f64>,
}

impl SeriesCheck {
    /// Largest |measured − theory|.
    pub fn worst_misfit(&self) -> f64 {
        self.measured
            .iter()
            .zip(&self.theory)
            .map(|(m, t)| (m - t).abs())
            .fold(0.0, f64::max)
    }

    /// Largest |theory|.
    pub fn amplitude(&self) -> f64 {
        self.theory.iter().map(|t| t.abs()).fold(0.0, f64::max)
    }

    /// Worst misfit relative to the amplitude.
    pub fn relative_misfit(&self) -> f64 {
        self.worst_misfit() / self.amplitude()
    }
}

/// The one deliberate sensor error of a check.
#[derive(Clone, Copy)]
enum Bias {
    /// Gyro bias [°/h] per axis.
    Gyro([f64; 3]),
    /// Accelerometer bias [µg] per axis.
    Accel([f64; 3]),
}

/// Errors every `every_s` seconds of a static run at `lat_deg`, 50 Hz, with one sensor bias and the
/// vertical channel damped with time constant `damped_s` (free when `None`).
fn static_errors(
    lat_deg: f64,
    duration_s: f64,
    every_s: f64,
    bias: Bias,
    damped_s: Option<f64>,
) -> Vec<NavError> {
    let mut errors = ImuErrorModel::default();
    match bias {
        Bias::Gyro(b) => errors.gyro.bias = b.map(|x| x * DEG_PER_HOUR),
        Bias::Accel(b) => errors.accel.bias = b.map(|x| x * MICRO_G),
    }
    let nav = NavSettings {
        vertical: damped_s.map_or(Vertical::Free, |time_constant_s| Vertical::Damped {
            time_constant_s,
        }),
        ..NavSettings::default()
    };
    let s = Scenario::build(
        "closed-form check",
        InitialState::at(lat_deg, 30.0, 0.0),
        [SegmentMotion::Static { duration_s }.into()],
    )
    .rate_hz(50.0)
    .errors(errors)
    .nav(nav)
    .finish()
    .expect("a valid scenario");
    let run = Simulation::new(&s).run().expect("a valid run");
    let per = (every_s * 25.0).round() as u64; // updates at 25 Hz (2 sub-samples)
    let mut rec = Recorder::new(&run, &[])
        .samples_every(u64::MAX)
        .updates_every(per)
        .errors_at_rows(true);
    run.filter_map(|step| rec.record(&step.expect("static motion")).error)
        .collect()
}

fn check(
    name: &str,
    formula: &str,
    unit: &'static str,
    errors: &[NavError],
    measured: impl Fn(&NavError) -> f64,
    theory: impl Fn(f64) -> f64,
) -> SeriesCheck {
    SeriesCheck {
        name: name.into(),
        formula: formula.into(),
        unit,
        t: errors.iter().map(|e| e.t).collect(),
        measured: errors.iter().map(&measured).collect(),
        theory: errors.iter().map(|e| theory(e.t)).collect(),
    }
}

/// At rest on the equator (no Foucault modulation), damped vertical channel, North accelerometer bias
/// b = 100 µg over 2 h: δv_N = (b/ω_s)·sin ω_s t, δp_N = (b/ω_s²)·(1 − cos ω_s t), ω_s = √(g/(R_M+h)).
/// North, because an East velocity error couples into the vertical channel through 2Ω × δv at the equator.
pub fn schuler_accelerometer_bias() -> Vec<SeriesCheck> {
    let b = 100e-6 * G0;
    let ws = (gravity(0.0, 0.0) / meridian_radius(0.0)).sqrt();
    let e = static_errors(
        0.0,
        7200.0,
        10.0,
        Bias::Accel([0.0, 100.0, 0.0]),
        Some(100.0),
    );
    vec![
        check(
            "Schuler, North accelerometer bias 100 µg: δv_N",
            "δv_N = (b/ω_s)·sin ω_s t",
            "m/s",
            &e,
            |e| e.velocity[1],
            |t| b / ws * (ws * t).sin(),
        ),
        check(
            "Schuler, North accelerometer bias 100 µg: δp_N",
            "δp_N = (b/ω_s²)·(1 − cos ω_s t)",
            "m",
            &e,
            |e| e.position[1],
            |t| b / (ws * ws) * (1.0 - (ws * t).cos()),
        ),
    ]
}

/// At rest on the equator, damped vertical, North gyro bias ε = 0.01 °/h (parallel to the Earth rate, so no
/// Earth-rate coupling) over 2 h: φ̇_N = δv_E/R − ε, δv̇_E = −g·φ_N give φ_N = −(ε/ω_s)·sin ω_s t and
/// δv_E = R·ε·(1 − cos ω_s t), ω_s = √(g/(R_N+h)). The single-channel form leaves out the East error's
/// coupling into the vertical channel through 2Ω × δv (about 1 % here).
pub fn schuler_gyro_bias() -> Vec<SeriesCheck> {
    let eps = 0.01 * DEG_PER_HOUR;
    let r = prime_vertical_radius(0.0);
    let ws = (gravity(0.0, 0.0) / r).sqrt();
    let e = static_errors(0.0, 7200.0, 10.0, Bias::Gyro([0.0, 0.01, 0.0]), Some(100.0));
    vec![
        check(
            "Schuler, North gyro bias 0.01 °/h: δv_E",
            "δv_E = R·ε·(1 − cos ω_s t)",
            "m/s",
            &e,
            |e| e.velocity[0],
            |t| r * eps * (1.0 - (ws * t).cos()),
        ),
        check(
            "Schuler, North gyro bias 0.01 °/h: φ_N",
            "φ_N = −(ε/ω_s)·sin ω_s t",
            "rad",
            &e,
            |e| e.misalignment[1],
            |t| -eps / ws * (ws * t).sin(),
        ),
    ]
}

/// Gyro bias with Earth-rate coupling: at rest on the equator, damped vertical, Up gyro bias ε = 0.01 °/h
/// over 2 h. The heading error couples through Ω into the East tilt and the North channel; the error
/// model reduces to φ̈_E = −(Ω² + ω_s²)φ_E − Ω²δL + Ωε, δL̈ = ω_s²·φ_E, whose modes are Ω and ω_s
/// ((λ² + Ω²)(λ² + ω_s²) = 0), so from rest
/// δL = (ε/Ω)·[1 − (ω_s² cos Ωt − Ω² cos ω_s t)/(ω_s² − Ω²)] and φ_U = −(ε/Ω)·sin Ωt: the North error
/// grows as R·ε·Ω·t²/2 and the heading error as −ε·t, bounded by the 24 h Earth-rate oscillation.
pub fn earth_rate_gyro_bias() -> Vec<SeriesCheck> {
    let eps = 0.01 * DEG_PER_HOUR;
    let w = OMEGA_IE;
    let r = meridian_radius(0.0);
    let ws2 = gravity(0.0, 0.0) / r;
    let e = static_errors(0.0, 7200.0, 10.0, Bias::Gyro([0.0, 0.0, 0.01]), Some(100.0));
    vec![
        check(
            "Earth-rate coupling, Up gyro bias 0.01 °/h: δp_N",
            "δp_N = R·(ε/Ω)·[1 − (ω_s² cos Ωt − Ω² cos ω_s t)/(ω_s² − Ω²)]",
            "m",
            &e,
            |e| e.position[1],
            |t| {
                r * eps / w
                    * (1.0 - (ws2 * (w * t).cos() - w * w * (ws2.sqrt() * t).cos()) / (ws2 - w * w))
            },
        ),
        check(
            "Earth-rate coupling, Up gyro bias 0.01 °/h: φ_U",
            "φ_U = −(ε/Ω)·sin Ωt",
            "rad",
            &e,
            |e| e.misalignment[2],
            |t| -eps / w * (w * t).sin(),
        ),
    ]
}

/// The free vertical channel at 89.5° latitude (where the Coriolis coupling into the horizontal channels,
/// ∝ 2Ω cos φ, vanishes) with an Up accelerometer bias b = 100 µg, 1000 s: δḧ = k²·δh + b with
/// k² = −∂g/∂h of the gravity model (≈ 2g/R), so δh = (b/k²)(cosh kt − 1) and δv_U = (b/k)·sinh kt.
pub fn free_vertical_channel() -> Vec<SeriesCheck> {
    let b = 100e-6 * G0;
    let lat = 89.5f64.to_radians();
    let dh = 1.0;
    let k2 = (gravity(lat, -dh) - gravity(lat, dh)) / (2.0 * dh);
    let k = k2.sqrt();
    let e = static_errors(89.5, 1000.0, 5.0, Bias::Accel([0.0, 0.0, 100.0]), None);
    vec![
        check(
            "Free vertical channel, Up accelerometer bias 100 µg: δh",
            "δh = (b/k²)·(cosh kt − 1), k² = −∂g/∂h",
            "m",
            &e,
            |e| e.position[2],
            |t| b / k2 * ((k * t).cosh() - 1.0),
        ),
        check(
            "Free vertical channel, Up accelerometer bias 100 µg: δv_U",
            "δv_U = (b/k)·sinh kt",
            "m/s",
            &e,
            |e| e.velocity[2],
            |t| b / k * (k * t).sinh(),
        ),
    ]
}

/// The damped vertical channel (τ = 100 s; gains 2/τ on height and 1/τ² + 2g/R on vertical velocity against
/// a perfect height reference) at 89.5° with an Up accelerometer bias b = 100 µg, 1000 s: the error obeys
/// δḧ + (2/τ)δḣ + δh/τ² = b, critically damped, so δh = b·τ²·[1 − (1 + t/τ)·e^(−t/τ)] → b·τ² = 9.81 m.
pub fn damped_vertical_channel() -> Vec<SeriesCheck> {
    let b = 100e-6 * G0;
    let tau = 100.0;
    let e = static_errors(89.5, 1000.0, 5.0, Bias::Accel([0.0, 0.0, 100.0]), Some(tau));
    vec![check(
        "Damped vertical (τ = 100 s), Up accelerometer bias 100 µg: δh",
        "δh = b·τ²·[1 − (1 + t/τ)·e^(−t/τ)]",
        "m",
        &e,
        |e| e.position[2],
        |t| b * tau * tau * (1.0 - (1.0 + t / tau) * (-t / tau).exp()),
    )]
}

/// Every closed-form check, in the order of the report.
pub fn all() -> Vec<SeriesCheck> {
    let mut v = schuler_accelerometer_bias();
    v.extend(schuler_gyro_bias());
    v.extend(earth_rate_gyro_bias());
    v.extend(free_vertical_channel());
    v.extend(damped_vertical_channel());
    v
}
