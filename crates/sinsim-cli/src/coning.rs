//! `sinsim coning` and `sinsim sculling`: the attitude and velocity algorithms under classical coning and
//! sculling motion, against their theory.

use crate::Failure;
use sinsim::nav::coefficients::MAX_SUBSAMPLES;
use sinsim::nav::VelocityRotation;
use sinsim::validation::coning::Coning;
use sinsim::validation::sculling::Sculling;

/// The flags both benchmarks share.
#[derive(clap::Args)]
pub struct MotionArgs {
    /// Half-cone angle α (coning), or angular amplitude A of the oscillation about x (sculling) [deg].
    #[arg(long)]
    pub half_angle_deg: f64,
    /// Coning or oscillation frequency [Hz].
    #[arg(long)]
    pub freq_hz: f64,
    /// IMU sample rate [Hz].
    #[arg(long)]
    pub rate_hz: f64,
    /// Samples per update (1 to 6).
    #[arg(long, default_value_t = 2)]
    pub subsamples: usize,
    /// Duration [s].
    #[arg(long, default_value_t = 20.0)]
    pub duration_s: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

impl MotionArgs {
    /// Checks the shared flags; `extra` are further (name, value) pairs that must be > 0.
    fn check(&self, extra: &[(&str, f64)]) -> Result<(), Failure> {
        for (name, v) in [
            ("half-angle-deg", self.half_angle_deg),
            ("freq-hz", self.freq_hz),
            ("rate-hz", self.rate_hz),
            ("duration-s", self.duration_s),
        ]
        .iter()
        .chain(extra)
        {
            if !(v.is_finite() && *v > 0.0) {
                return Err(Failure::Input(format!("--{name} {v}: allowed > 0")));
            }
        }
        if self.half_angle_deg >= 90.0 {
            return Err(Failure::Input(format!(
                "--half-angle-deg {}: allowed 0 < half-angle < 90",
                self.half_angle_deg
            )));
        }
        if self.rate_hz > sinsim::scenario::MAX_RATE_HZ {
            return Err(Failure::Input(format!(
                "--rate-hz {}: allowed at most {}",
                self.rate_hz,
                sinsim::scenario::MAX_RATE_HZ
            )));
        }
        // The motion must be sampled: its frequency below the Nyquist frequency of the updates.
        let nyquist = self.rate_hz / (2.0 * self.subsamples.max(1) as f64);
        if self.freq_hz >= nyquist {
            return Err(Failure::Input(format!(
                "--freq-hz {}: allowed below {nyquist} Hz (half the update rate, {} Hz / {} sub-samples)",
                self.freq_hz, self.rate_hz, self.subsamples
            )));
        }
        // Bounded work: at most 1e8 samples.
        if self.duration_s * self.rate_hz > 1e8 {
            return Err(Failure::Input(format!(
                "--duration-s {} at {} Hz is {:.2e} samples; allowed: at most 1e8",
                self.duration_s,
                self.rate_hz,
                self.duration_s * self.rate_hz
            )));
        }
        if !(1..=MAX_SUBSAMPLES).contains(&self.subsamples) {
            return Err(Failure::Input(format!(
                "--subsamples {}: allowed 1 to {MAX_SUBSAMPLES}",
                self.subsamples
            )));
        }
        if (self.subsamples as f64 / self.rate_hz) > self.duration_s {
            return Err(Failure::Input(
                "--duration-s is shorter than one update".into(),
            ));
        }
        Ok(())
    }

    fn describe(&self, what: &str, updates: u64, extra: &str) -> String {
        format!(
            "{what} {}°, {} Hz, sampled at {} Hz, {} sub-sample{}{extra}, {updates} updates",
            self.half_angle_deg,
            self.freq_hz,
            self.rate_hz,
            self.subsamples,
            if self.subsamples == 1 { "" } else { "s" }
        )
    }
}

/// The options of `sinsim coning`.
#[derive(clap::Args)]
pub struct ConingArgs {
    #[command(flatten)]
    pub motion: MotionArgs,
    /// With --subsamples 1: add the previous sample's 1/12 cross product.
    #[arg(long)]
    pub one_plus_previous: bool,
}

/// The options of `sinsim sculling`.
#[derive(clap::Args)]
pub struct ScullingArgs {
    #[command(flatten)]
    pub motion: MotionArgs,
    /// Specific-force amplitude B along y [m/s²].
    #[arg(long, default_value_t = 10.0)]
    pub accel_mps2: f64,
    /// Use the second-order velocity rotation term instead of the exact one.
    #[arg(long)]
    pub second_order: bool,
}

pub fn coning(a: &ConingArgs) -> Result<(), Failure> {
    let m = &a.motion;
    m.check(&[])?;
    if a.one_plus_previous && m.subsamples != 1 {
        return Err(Failure::Input(
            "--one-plus-previous needs --subsamples 1".into(),
        ));
    }
    let r = Coning {
        half_angle: m.half_angle_deg.to_radians(),
        freq_hz: m.freq_hz,
        rate_hz: m.rate_hz,
        subsamples: m.subsamples,
        duration_s: m.duration_s,
        one_plus_previous: a.one_plus_previous,
    }
    .run();
    if m.json {
        say!(
            "{}",
            serde_json::json!({
                "measured_drift_radps": r.measured_drift_radps,
                "theory_drift_radps": r.theory_drift_radps,
                "true_coning_rate_radps": r.true_coning_rate_radps,
                "updates": r.updates,
            })
        );
    } else {
        let extra = if a.one_plus_previous {
            " + previous"
        } else {
            ""
        };
        say!("{}", m.describe("coning α =", r.updates, extra));
        say!(
            "  measured drift along the cone axis: {:.6e} rad/s (computed − true)",
            r.measured_drift_radps
        );
        say!(
            "  theory ρ_N·α²·Ω·(ΩT)^(2N):          {:.6e} rad/s",
            r.theory_drift_radps
        );
        say!(
            "  true coning rate Ω(1 − cos α):       {:.6e} rad/s",
            r.true_coning_rate_radps
        );
    }
    Ok(())
}

pub fn sculling(a: &ScullingArgs) -> Result<(), Failure> {
    let m = &a.motion;
    m.check(&[("accel-mps2", a.accel_mps2)])?;
    let r = Sculling {
        angle_amplitude: m.half_angle_deg.to_radians(),
        accel_amplitude: a.accel_mps2,
        freq_hz: m.freq_hz,
        rate_hz: m.rate_hz,
        subsamples: m.subsamples,
        duration_s: m.duration_s,
        rotation: if a.second_order {
            VelocityRotation::SecondOrder
        } else {
            VelocityRotation::Exact
        },
    }
    .run();
    if m.json {
        say!(
            "{}",
            serde_json::json!({
                "measured_drift_mps2": r.measured_drift_mps2,
                "theory_drift_mps2": r.theory_drift_mps2,
                "true_sculling_mps2": r.true_sculling_mps2,
                "updates": r.updates,
            })
        );
    } else {
        let extra = format!(", B = {} m/s²", a.accel_mps2);
        say!("{}", m.describe("sculling A =", r.updates, &extra));
        say!(
            "  measured drift (z): {:.6e} m/s² (computed − true)",
            r.measured_drift_mps2
        );
        say!(
            "  theory ρ_N·A·B·(ΩT)^(2N): {:.6e} m/s²",
            r.theory_drift_mps2
        );
        say!(
            "  true sculling acceleration B·J₁(A): {:.6e} m/s²",
            r.true_sculling_mps2
        );
    }
    Ok(())
}
