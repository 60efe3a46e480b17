//! `sinsim validate --out DIR`: runs every check of the navigation and error analysis against closed-form
//! theory or an independent computation and writes the report `DIR/validation.md` with its figures in
//! `DIR/validation/`. `sinsim validate --out docs` regenerates the committed `docs/validation.md`.

use crate::covariance::{analyse, names, sigma_panels};
use crate::{load_scenario, Failure};
use sinsim::nav::{NavConfig, Variant, VelocityRotation};
use sinsim::report::files::StagedDir;
use sinsim::report::plot::{figure, Panel};
use sinsim::scenario::Scenario;
use sinsim::validation::closure::{closure, Closure};
use sinsim::validation::coning::Coning;
use sinsim::validation::inertial;
use sinsim::validation::sculling::Sculling;
use sinsim::Named;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// The options of `sinsim validate`.
#[derive(clap::Args)]
pub struct ValidateArgs {
    /// Output directory: `validation.md` there, figures in its `validation/` folder (the layout of
    /// `docs/`; default the current directory).
    #[arg(long, short, default_value = ".")]
    pub out: PathBuf,
    /// Monte Carlo runs for the comparison with the covariance analysis (≥ 2).
    #[arg(long, default_value_t = 200)]
    pub runs: u64,
    /// Leave out the 24-hour example (about a minute of the run).
    #[arg(long)]
    pub quick: bool,
    /// The folder of the shared data sets (psins-lasergyro/, navego-synthetic/, …). Default: the
    /// `SINSIM_DATA` environment variable, else `../shared/data`. Sections whose data set is not there
    /// keep what an existing validation.md in --out says of them.
    #[arg(long)]
    pub data: Option<PathBuf>,
}

/// Where the sections on real and third-party data find their data sets, and what an earlier report
/// says where they are absent: a committed section is never replaced by a "not run" line.
pub struct DataSets {
    dir: PathBuf,
    existing: Option<String>,
}

impl DataSets {
    /// The data folder of `a` (flag, `SINSIM_DATA`, `../shared/data`) and the report already in `--out`.
    pub fn new(a: &ValidateArgs) -> Self {
        Self::at(
            a.data
                .clone()
                .or_else(|| std::env::var_os("SINSIM_DATA").map(PathBuf::from))
                .unwrap_or_else(|| PathBuf::from("../shared/data")),
            std::fs::read_to_string(a.out.join("validation.md")).ok(),
        )
    }

    /// The data folder `dir`, and the earlier report's text.
    fn at(dir: PathBuf, existing: Option<String>) -> Self {
        Self { dir, existing }
    }

    /// Writes the section `key` into `md`: made by `body` from the file `rel` of the data folder when
    /// it is there, between markers that a later run without the data keeps; else the earlier report's
    /// section, or (without one) a line saying where the data set would be.
    pub fn section(
        &self,
        key: &str,
        rel: &str,
        md: &mut String,
        body: impl FnOnce(&std::path::Path, &mut String) -> Result<(), Failure>,
    ) -> Result<(), Failure> {
        let (open, close) = (
            format!("<!-- data: {key} -->\n"),
            format!("<!-- /data: {key} -->\n"),
        );
        let path = self.dir.join(rel);
        if path.exists() {
            md.push_str(&open);
            body(&path, md)?;
            md.push_str(&close);
            md.push('\n');
            return Ok(());
        }
        let kept = self.existing.as_deref().and_then(|old| {
            let a = old.find(&open)?;
            let b = old[a..].find(&close)? + a + close.len();
            Some(old[a..b].to_string())
        });
        match kept {
            Some(k) => {
                say!(
                    "  {} is not here (give --data DIR or SINSIM_DATA): kept the report's section on it",
                    path.display()
                );
                md.push_str(&k);
                md.push('\n');
            }
            None => {
                say!("  {} is not here: its section is not run", path.display());
                let _ = writeln!(
                    md,
                    "Not run: `{}` (from the shared data sets; give `--data DIR` or `SINSIM_DATA`) is not \
                     present here.\n",
                    path.display()
                );
            }
        }
        Ok(())
    }
}

/// A number in a short engineering form: 3 significant digits, exponent when small or large.
fn num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if (1e-2..1e4).contains(&x.abs()) {
        let digits = (2 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.2e}")
    }
}

fn closure_row(name: &str, c: &Closure, rate: f64, out: &mut String) {
    let _ = writeln!(
        out,
        "| {name} | {} s | {} Hz | {} m | {} m | {} m/s | {}″ |",
        num(c.duration_s),
        num(rate),
        num(c.horizontal),
        num(c.vertical),
        num(c.velocity),
        num(c.attitude_arcsec)
    );
}

fn run_closure(s: &Scenario, rate: f64, config: Option<NavConfig>) -> Result<Closure, Failure> {
    let mut s = s.clone();
    if let Some(c) = config {
        s.nav.config = c;
    }
    Ok(closure(&s, rate, true)?)
}

fn panel(title: &str, y: &str, series: Vec<(String, Vec<(f64, f64)>)>) -> Panel {
    Panel::lines(title, "time [s]", y, series)
}

/// A figure of the report: file stem, panels, title, rows of panels, size in pixels.
use crate::validate_fusion::Figure;

/// `sinsim validate`.
pub fn validate(a: &ValidateArgs) -> Result<(), Failure> {
    if a.runs < 2 {
        return Err(Failure::Input(format!(
            "--runs {}: allowed at least 2",
            a.runs
        )));
    }
    let started = Instant::now();
    let mut md = String::new();
    let mut figs: Vec<Figure> = Vec::new();
    let paper = load_scenario(None)?;
    let exact = paper.nav.config;
    let second = NavConfig {
        velocity_rotation: VelocityRotation::SecondOrder,
        ..exact
    };

    let _ = writeln!(
        md,
        "# Validation against closed-form theory and independent computations\n\n\
         Generated by `sinsim validate --out docs` (sinsim {}); every number below is measured by that \
         run, and the tests named in each section assert the same checks. Regenerate the report after any \
         change to the algorithms.\n",
        env!("CARGO_PKG_VERSION")
    );

    // 1. Closure on exact data.
    say!("validate: closure on exact data");
    let p_exact = run_closure(&paper, 200.0, Some(exact))?;
    let p_second = run_closure(&paper, 200.0, Some(second))?;
    let (h_exact, h_second) = (
        format!("{} mm", num(p_exact.horizontal * 1e3)),
        format!("{} mm", num(p_second.horizontal * 1e3)),
    );
    let (v_exact, v_second) = (
        format!("{} m/s", num(p_exact.velocity)),
        format!("{} m/s", num(p_second.velocity)),
    );
    let (a_exact, a_second) = (
        format!("{}″", num(p_exact.attitude_arcsec)),
        format!("{}″", num(p_second.attitude_arcsec)),
    );
    let _ = writeln!(
        md,
        "## 1. The navigation solution on exact data\n\n\
         The strapdown navigator ([`nav/strapdown.rs`](../crates/sinsim/src/nav/strapdown.rs)) runs on the \
         exact ideal increments of [truth.md](truth.md): with no sensor errors every difference from the \
         truth is the algorithm's own error. Per update of N sub-samples (T = N/rate): coning-compensated \
         rotation vector and sculling term from the cross-product coefficients of docs/conventions.md; the \
         velocity rotation term either **exact** (Savage's closed form for constant rates, default) or \
         **second-order** (½α×ν, the textbook form, as PSINS); the navigation-frame rotation taken exactly; \
         gravity and Coriolis at the mid-point by a predictor–corrector pass; position by a three-point \
         quadrature of the velocity. Columns: largest horizontal, vertical, speed |δv| and attitude |φ| \
         errors over the whole run. Tests: `crates/sinsim/tests/navigation.rs`.\n\n\
         ### The paper's scenario (`examples/paper.toml`, 200 Hz, 2 sub-samples)\n\n\
         | target | exact rotation (default) | second-order rotation | PSINS | pyins | gnss-ins-sim |\n\
         | --- | --- | --- | --- | --- | --- |\n\
         | horizontal ≤ 1 mm after 780 s | **{}** | {} | 19 mm | 8 mm/h | 19 m |\n\
         | velocity ≤ 1e-5 m/s | **{}** | {} | | | |\n\
         | attitude ≤ 0.01″ | **{}** | {} | | | |\n\n\
         The second-order form reproduces PSINS's 19 mm: the ½α×ν update misses (T³/6)·ω×(ω×f) per step, \
         mostly in roll-ins and pull-ups where f is large and ω is across it. The exact form removes that \
         term, and the exact navigation-frame rotation removes −(1/12)·ζ×(ζ×f)·T; what remains is the \
         position quadrature and the mid-point approximations. (The peers' figures are in \
         [benchmarks.md](benchmarks.md#the-peers).)\n",
        h_exact,
        h_second,
        v_exact,
        v_second,
        a_exact,
        a_second,
    );

    let _ = writeln!(
        md,
        "### Convergence with the update interval (paper scenario, N = 2)\n\n\
         | rate | T | exact: horizontal | vertical | \\|δv\\| | \\|φ\\| | second-order: horizontal | \\|δv\\| |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    let mut conv = Vec::new();
    for rate in [100.0, 200.0, 400.0, 800.0] {
        let e = run_closure(&paper, rate, Some(exact))?;
        let s = run_closure(&paper, rate, Some(second))?;
        let _ = writeln!(
            md,
            "| {} Hz | {} ms | {} m | {} m | {} m/s | {}″ | {} m | {} m/s |",
            num(rate),
            num(2e3 / rate),
            num(e.horizontal),
            num(e.vertical),
            num(e.velocity),
            num(e.attitude_arcsec),
            num(s.horizontal),
            num(s.velocity)
        );
        conv.push((e, s));
    }
    let ratio = |k: usize| conv[k].1.horizontal / conv[k + 1].1.horizontal;
    let _ = writeln!(
        md,
        "\nThe second-order algorithm falls as T² (its T³ error per step over T⁻¹ steps): ×{}, ×{}, ×{} \
         per halving (test `errors_fall_at_the_promised_order`: 4 ± 0.5). The exact algorithm \
         falls faster: ×{} in horizontal position from 100 to 400 Hz (test: more than ×16); its attitude \
         falls as T², set by the residual coning of the N = 2 coefficients.\n",
        num(ratio(0)),
        num(ratio(1)),
        num(ratio(2)),
        num(conv[0].0.horizontal / conv[2].0.horizontal)
    );

    let _ = writeln!(
        md,
        "More sub-samples at the same update interval (T = 10 ms, rate = N × 100 Hz), exact rotation:\n\n\
         | N | rate | horizontal | vertical | \\|δv\\| | \\|φ\\| |\n\
         | --- | --- | --- | --- | --- | --- |"
    );
    for n in [1usize, 2, 3, 4, 6] {
        let config = NavConfig {
            subsamples: n,
            ..exact
        };
        let rate = 100.0 * n as f64;
        let c = run_closure(&paper, rate, Some(config))?;
        let _ = writeln!(
            md,
            "| {n} | {} Hz | {} m | {} m | {} m/s | {}″ |",
            num(rate),
            num(c.horizontal),
            num(c.vertical),
            num(c.velocity),
            num(c.attitude_arcsec)
        );
    }
    let _ = writeln!(
        md,
        "\nNo gain beyond N = 2 here: the paper's motion has constant rates within phases and therefore no \
         coning for the extra samples to remove; what remains is set by the update interval.\n"
    );

    let _ = writeln!(
        md,
        "### Every example (ideal IMU, each at its own rate and settings)\n\n\
         | example | duration | rate | horizontal | vertical | \\|δv\\| | \\|φ\\| |\n\
         | --- | --- | --- | --- | --- | --- | --- |"
    );
    // The 24-hour example takes most of a minute: not in a quick report.
    let examples: Vec<(String, Scenario)> = sinsim::examples::ALL
        .iter()
        .filter(|(n, _)| !(a.quick && *n == "ship-24h"))
        .map(|(n, text)| Ok((n.to_string(), Scenario::from_toml_str(text, n)?)))
        .collect::<Result<_, Failure>>()?;
    for (name, s) in &examples {
        say!("validate: closure of {name}");
        let c = run_closure(s, s.imu.rate_hz, None)?;
        closure_row(&format!("`{name}`"), &c, s.imu.rate_hz, &mut md);
        if name == "aerobatic" {
            let config = NavConfig {
                velocity_rotation: VelocityRotation::SecondOrder,
                ..s.nav.config
            };
            let c = run_closure(s, s.imu.rate_hz, Some(config))?;
            closure_row(
                "`aerobatic`, second-order rotation",
                &c,
                s.imu.rate_hz,
                &mut md,
            );
        }
    }
    let one = NavConfig {
        subsamples: 1,
        variant: Variant::Multi,
        ..exact
    };
    let one_prev = NavConfig {
        variant: Variant::OnePlusPrevious,
        ..one
    };
    let c_one = run_closure(&paper, 200.0, Some(one))?;
    let c_prev = run_closure(&paper, 200.0, Some(one_prev))?;
    let _ = writeln!(
        md,
        "\nOne sample per update on the paper's scenario at 200 Hz: {} m horizontally with no coning or \
         sculling term, {} m with the previous sample's 1/12 cross products (\"one-plus-previous\", \
         pyins' algorithm). The latter assumes a body rate smooth across samples, and the motion model \
         changes rates abruptly at every phase boundary, where (T²/12)·ω₁×ω₂ is a false coning correction. \
         Prefer `subsamples = 2` for such motion, or smooth it: with `[motion] smoothing_s` the \
         one-plus-previous update closes best of all (next table). Over long runs the free vertical channel, which grows as \
         e^(t·√(2g/R)) ≈ e^(t/570 s), lifts rounding-level differences; the 24-hour example uses the \
         damped channel.\n",
        num(c_one.horizontal),
        num(c_prev.horizontal)
    );

    // Smooth transitions: closure against rate and sub-samples.
    say!("validate: closure against rate and sub-samples, with and without smoothing");
    let rates = [100.0, 125.0, 150.0, 200.0, 256.0, 333.0, 500.0, 1000.0];
    let variants: Vec<(String, NavConfig)> = (1..=6usize)
        .map(|n| {
            (
                format!("N = {n}"),
                NavConfig {
                    subsamples: n,
                    variant: Variant::Multi,
                    ..exact
                },
            )
        })
        .chain(std::iter::once(("1 + previous".to_string(), one_prev)))
        .chain((2..=6usize).map(|n| {
            (
                format!("polynomial, N = {n}"),
                NavConfig {
                    subsamples: n,
                    variant: Variant::Polynomial,
                    ..exact
                },
            )
        }))
        .collect();
    let mut smoothed = paper.clone();
    smoothed.motion.smoothing_s = 0.5;
    let head: Vec<String> = rates.iter().map(|r| format!("{} Hz", num(*r))).collect();
    let _ = writeln!(
        md,
        "### Closure against rate and sub-samples: instantaneous and smoothed transitions\n\n\
         Largest horizontal error [m] over the paper flight on exact data, exact rotation term. The paper's \
         motion changes Euler-angle rates and acceleration instantaneously; the multi-sample algorithms \
         assume smooth rates within an update, so a change that falls inside one makes a false coning and \
         sculling correction. At 200 Hz every boundary of the paper falls on an update with N = 1 or 2; at \
         other rates most do not. With `[motion] smoothing_s = 0.5` every change is spread over 0.5 s \
         (see [scenario.md](scenario.md#motion--smooth-transitions)): the errors then follow the algorithms' \
         own orders. Test: `crates/sinsim/tests/smoothing.rs` (the paper and an 86-segment flight, N = 2 and \
         one-plus-previous, 100 Hz to 1 kHz: at most 2 mm).\n"
    );
    for (label, scenario) in [
        ("instantaneous (the paper's model)", &paper),
        ("smoothing_s = 0.5", &smoothed),
    ] {
        let _ = writeln!(
            md,
            "**{label}**\n\n| | {} |\n| --- |{}",
            head.join(" | "),
            " --- |".repeat(rates.len())
        );
        for (name, config) in &variants {
            let mut cells = Vec::new();
            for &rate in &rates {
                cells.push(num(run_closure(scenario, rate, Some(*config))?.horizontal));
            }
            let _ = writeln!(md, "| {name} | {} |", cells.join(" | "));
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(
        md,
        "Smoothed, N = 2 and the one-plus-previous update close to well under 2 mm at every rate with the \
         multi variant's coefficients; N ≥ 3 does not at low rates: its update is longer and its \
         cross-product coefficients, optimal for classical coning, are not exact for rates that vary \
         polynomially within an update (for ω = a + ct² the 3-sample coefficients 9/20, 27/20 give \
         T⁴/10·a×c where the exact second-order term is T⁴/12·a×c); its error falls as T⁴. The **polynomial** \
         variant (`[nav] variant = \"polynomial\"`) takes the rate and the specific force through an update's \
         N increments as polynomials of degree N − 1 and integrates the attitude and the velocity along them \
         (Runge–Kutta, four steps per sample): exact for polynomial motion of that degree whatever its \
         direction, it closes smoothed motion to under half a millimetre with any N from 2 to 6 at \
         every rate (test `the_polynomial_variant_closes_with_any_number_of_sub_samples`), at about a fifth of \
         the multi variant's speed ([benchmarks.md](benchmarks.md)). On the instantaneous changes it is no \
         cure: a jump inside an update is no polynomial. One sample per update (N = 1, no coning or sculling \
         term) errs at first order wherever the rates vary; there the one-plus-previous update is the one to \
         use.\n"
    );

    // 2. Coning and sculling.
    say!("validate: coning and sculling");
    let _ = writeln!(
        md,
        "## 2. The attitude algorithm under classical coning (`sinsim coning`)\n\n\
         Classical coning motion has a closed-form attitude, q(t) = [cos(α/2), 0, sin(α/2)·cos Ωt, \
         sin(α/2)·sin Ωt], and closed-form angle increments \
         ([`validation/coning.rs`](../crates/sinsim/src/validation/coning.rs)), so the attitude algorithm's \
         drift along the cone axis is measured exactly over 20 s and compared with \
         ε = ρ_N·α²·Ω·(ΩT)^{{2N}}. \"Per doubling\" is the drift at the rate over the drift at twice the \
         rate; theory 2^{{2N}}. Tests: `validation::coning::drift_tests`, `coning_command_reports_drift_and_theory` \
         (5 % for N = 1–3, the order within 10 %).\n\n\
         | N | α, f, rate | measured drift | theory | ratio | per doubling (theory) |\n\
         | --- | --- | --- | --- | --- | --- |"
    );
    for (n, prev, alpha, f, r) in [
        (1, false, 2.0, 5.0, 200.0),
        (1, true, 2.0, 5.0, 200.0),
        (2, false, 2.0, 10.0, 200.0),
        (3, false, 2.0, 20.0, 300.0),
        (4, false, 1.0, 30.0, 400.0),
    ] {
        let run = |rate: f64| {
            Coning {
                half_angle: f64::to_radians(alpha),
                freq_hz: f,
                rate_hz: rate,
                subsamples: n,
                duration_s: 20.0,
                one_plus_previous: prev,
            }
            .run()
        };
        let (c, c2) = (run(r), run(2.0 * r));
        let order = if prev { 16.0 } else { 4f64.powi(n as i32) };
        // For one-plus-previous the library's theory is its fourth-order (1/60)·α²·Ω·(Ωh)⁴.
        let theory = c.theory_drift_radps;
        let _ = writeln!(
            md,
            "| {}{} | {alpha}°, {f} Hz, {r} Hz | {} rad/s | {} rad/s{} | {} | ÷{} ({}) |",
            n,
            if prev { " + previous" } else { "" },
            num(c.measured_drift_radps),
            num(theory),
            if prev { " (1/60)·α²Ω(Ωh)⁴" } else { "" },
            num(-c.measured_drift_radps / theory),
            num(c.measured_drift_radps / c2.measured_drift_radps),
            num(order)
        );
    }
    let _ = writeln!(
        md,
        "\nThe computed attitude lags the true one (negative drift). For N ≥ 4 the α⁴ terms, which the \
         small-angle formula leaves out, dominate at any α that keeps the drift above rounding, as \
         docs/conventions.md warns. The one-plus-previous variant turns out to be of fourth order — the same as \
         two samples per update of length 2h.\n"
    );
    let _ = writeln!(
        md,
        "## 3. The velocity algorithm under classical sculling (`sinsim sculling`)\n\n\
         The body rolls about x as θ(t) = A·sin Ωt and senses f = [0, B·sin Ωt, 0]: exact increments in \
         closed form, a rectified mean specific force B·J₁(A) along z, and the true velocity by a fine \
         Gauss–Legendre quadrature ([`validation/sculling.rs`](../crates/sinsim/src/validation/sculling.rs)). \
         A = 2°, B = 10 m/s², 20 s; theory ρ_N·A·B·(ΩT)^{{2N}}. Tests: `validation::sculling` and \
         `sculling_command_reports_drift_and_theory` (5 % and the order within 10 % for N = 1, 2).\n\n\
         | N, rotation term | f, rate | measured drift | theory | ratio | per doubling (theory) |\n\
         | --- | --- | --- | --- | --- | --- |"
    );
    for (n, rot, f, r) in [
        (1, VelocityRotation::Exact, 5.0, 200.0),
        (2, VelocityRotation::Exact, 10.0, 200.0),
        (3, VelocityRotation::Exact, 20.0, 300.0),
        (2, VelocityRotation::SecondOrder, 10.0, 200.0),
        (3, VelocityRotation::SecondOrder, 20.0, 300.0),
    ] {
        let run = |rate: f64| {
            Sculling {
                angle_amplitude: 2f64.to_radians(),
                accel_amplitude: 10.0,
                freq_hz: f,
                rate_hz: rate,
                subsamples: n,
                duration_s: 20.0,
                rotation: rot,
            }
            .run()
        };
        let (s, s2) = (run(r), run(2.0 * r));
        let _ = writeln!(
            md,
            "| {n}, {} | {f} Hz, {r} Hz | {} m/s² | {} m/s² | {} | ÷{} ({}) |",
            rot.name(),
            num(s.measured_drift_mps2),
            num(s.theory_drift_mps2),
            num(-s.measured_drift_mps2 / s.theory_drift_mps2),
            num(s.measured_drift_mps2 / s2.measured_drift_mps2),
            num(4f64.powi(n as i32))
        );
    }
    let _ = writeln!(
        md,
        "\nN = 1 and 2 follow the coning coefficients exactly (coning–sculling duality). **N = 3 does not \
         reach sixth order**: the exact rotation term assumes constant ω and f over the update; combined \
         with the cross-product sculling term it is exact through T³ but leaves a T⁴ residual when f \
         varies, which for N ≥ 3 exceeds the coefficients' own residual. A sculling-consistent higher-order \
         rotation term would be needed for N ≥ 3 (not yet built). With the second-order term the \
         (T³/6)·ω×(ω×f) truncation limits N = 3 before that: its drift changes sign and does not fall with \
         the rate.\n"
    );

    // 4. Inertial error dynamics.
    say!("validate: inertial error dynamics");
    let checks = inertial::all();
    let _ = writeln!(
        md,
        "## 4. Inertial error dynamics with closed forms\n\n\
         A vehicle at rest with one deliberate sensor error, navigated by the full nonlinear pipeline \
         (50 Hz, 2 sub-samples), against the solution of the linearized SINS error equations written out \
         by hand in [`validation/inertial.rs`](../crates/sinsim/src/validation/inertial.rs), where each is \
         derived. ω_s = √(g/R) (Schuler, 84.4 min), Ω = ω_ie, b an accelerometer bias, ε a gyro bias, τ \
         the vertical damping time constant. Tests: `crates/sinsim/tests/navigation.rs` \
         (`accelerometer_bias_gives_the_schuler_oscillation`, `gyro_bias_gives_the_schuler_oscillation`, \
         `up_gyro_bias_couples_through_the_earth_rate`, `free_vertical_channel_diverges_as_cosh`, \
         `damped_vertical_channel_follows_its_closed_form`).\n\n\
         | check | closed form | largest value | worst misfit | relative |\n\
         | --- | --- | --- | --- | --- |"
    );
    for c in &checks {
        let _ = writeln!(
            md,
            "| {} | {} | {} {} | {} {} | {} |",
            c.name,
            c.formula,
            num(c.amplitude()),
            c.unit,
            num(c.worst_misfit()),
            c.unit,
            num(c.relative_misfit())
        );
    }
    let _ = writeln!(
        md,
        "\nThe closed forms are the linearized error model, so the misfits are second order in the errors \
         except where a closed form leaves a coupling out: the North-gyro case omits the East velocity \
         error's coupling into the damped vertical channel through 2Ω × δv (about 1 %); the damped channel \
         applies its loop once per update (an Euler step of 40 ms on τ = 100 s).\n\n\
         ![closed-form checks](validation/closed_forms.png)\n"
    );
    figs.push((
        "closed_forms".into(),
        checks
            .iter()
            .map(|c| {
                let pts = |v: &[f64]| c.t.iter().copied().zip(v.iter().copied()).collect();
                panel(
                    &c.name,
                    c.unit,
                    vec![
                        ("simulation".into(), pts(&c.measured)),
                        ("closed form".into(), pts(&c.theory)),
                    ],
                )
            })
            .collect(),
        "Inertial error dynamics: simulation against closed form".into(),
        3,
        (1800, 1500),
    ));

    // 5. Monte Carlo against the linear covariance.
    say!(
        "validate: Monte Carlo ({} runs) against the covariance analysis",
        a.runs
    );
    let tactical = Scenario::from_toml_str(
        include_str!("../../../examples/tactical-flight.toml"),
        "examples/tactical-flight.toml",
    )?;
    let an = analyse(&tactical, 1.0, 0.05, a.runs)?;
    let mc = an.mc.as_ref().expect("runs >= 2");
    let se = 1.0 / (2.0 * (mc.runs as f64 - 1.0)).sqrt();
    let _ = writeln!(
        md,
        "## 5. Monte Carlo against the linear covariance analysis\n\n\
         `sinsim covariance` propagates the standard SINS error model (33 states: misalignment, velocity \
         and position errors, and per triad the turn-on, Gauss–Markov and random-walk biases and the \
         turn-on scale factor; the model and its sources are in [`analysis/covariance.rs`](../crates/sinsim/src/analysis/covariance.rs)) \
         along the scenario's own trajectory; `sinsim montecarlo` simulates independent noise draws \
         through the full nonlinear pipeline. On `examples/tactical-flight.toml` (six minutes of turns, a \
         climb and an acceleration; STIM300-class IMU plus random walks, scale factors and misalignments), \
         {} runs: the σ of each component as the covariance gives it and as the Monte Carlo measures it. \
         The sampling standard error of a σ from {} runs is 1/√(2(N−1)) = {:.1} %. Test: \
         `crates/sinsim/tests/covariance.rs` (every component, every 10 s from 30 s, within 4 standard \
         errors; the means within 4σ/√N). Reproduce: `sinsim covariance examples/tactical-flight.toml \
         --runs {}`.\n\n\
         | component | σ at 120 s: covariance / Monte Carlo | σ at 240 s | σ at 360 s | largest \\|σ_MC/σ_cov − 1\\| from 30 s |\n\
         | --- | --- | --- | --- | --- |",
        mc.runs,
        mc.runs,
        100.0 * se,
        mc.runs
    );
    let at = |t: f64| {
        an.cov
            .times
            .iter()
            .position(|x| (x - t).abs() < 1e-6)
            .expect("a record every second")
    };
    let worst: Vec<f64> = (0..names().len())
        .map(|c| an.sigma_departure(c, 30.0))
        .collect();
    for (c, (name, f)) in names().iter().enumerate() {
        let cell = |t: f64| {
            let k = at(t);
            format!("{} / {}", num(an.cov.std[k][c] * f), num(mc.std[k][c] * f))
        };
        let _ = writeln!(
            md,
            "| `{name}` | {} | {} | {} | {:.1} % |",
            cell(120.0),
            cell(240.0),
            cell(360.0),
            100.0 * worst[c]
        );
    }
    let worst_all = worst.iter().copied().fold(0.0, f64::max);
    let verdict = if worst_all < 4.0 * se {
        format!(
            "The largest departure, {:.1} %, is {:.1} sampling standard errors: the linear model is a \
             faithful account of how the simulated sensor errors become navigation errors, and the \
             simulated noise has the statistics the error model declares.",
            100.0 * worst_all,
            worst_all / se
        )
    } else {
        format!(
            "**The largest departure, {:.1} %, exceeds 4 sampling standard errors: the Monte Carlo and the \
             linear model disagree.**",
            100.0 * worst_all
        )
    };
    let _ = writeln!(
        md,
        "\n{verdict} The covariance mean also follows the nonlinear simulation \
         of deterministic errors (test `covariance_mean_follows_the_nonlinear_simulation_at_rest`: gyro \
         and accelerometer biases and initial misalignments at 45° over 2 h, misfits below 0.2 % of each \
         horizontal component).\n\n\
         ![Monte Carlo against covariance](validation/covariance.png)\n"
    );
    figs.push((
        "covariance".into(),
        sigma_panels(&an),
        format!(
            "{}: linear covariance σ and Monte Carlo σ ({} runs)",
            tactical.name, mc.runs
        ),
        3,
        (1600, 1100),
    ));
    let data = DataSets::new(a);
    crate::validate_fusion::section(a.runs, &mut md, &mut figs, &data)?;
    crate::validate_align::section(&mut md, &mut figs, &data)?;
    let _ = writeln!(
        md,
        "## 8. Monte Carlo bookkeeping\n\n\
         Run i uses the seed SplitMix64(seed ⊕ 0x9E3779B97F4A7C15·(i + 1)), so any run can be repeated \
         alone with `sinsim run --seed`. Runs are reduced in fixed blocks of 8 consecutive indices, merged \
         in index order: the statistics are byte-identical on 1 and 2 threads (tests \
         `monte_carlo_sigma_matches_random_walk_and_is_thread_independent`, `montecarlo_is_thread_independent`). \
         A closed-form check of the Monte Carlo alone: at rest with velocity random walk N only, each \
         horizontal velocity error is a random walk, σ(t) = N·√t (t ≪ the Schuler period), within 15 % \
         for 200 runs.\n\n\
         With the paper's Table 1 sensor errors the errors at 5–500 s are of the paper's order; see \
         [paper-replication.md](paper-replication.md).\n\n\
         Report generated in {:.0} s.",
        started.elapsed().as_secs_f64()
    );

    // Write.
    let mut dir = StagedDir::create(&a.out)?;
    let mut fig_dir = StagedDir::create(&a.out.join("validation"))?;
    let mut names = Vec::new();
    for (stem, panels, title, rows, size) in &figs {
        let png = fig_dir.staged_path(&format!("{stem}.png"))?;
        let svg = fig_dir.staged_path(&format!("{stem}.svg"))?;
        figure(&png, &svg, title, panels, *rows, *size)?;
        names.push(format!("validation/{stem}.png"));
    }
    let mut f = dir.file("validation.md")?;
    f.write_all(md.as_bytes())
        .map_err(|e| Failure::Other(e.into()))?;
    f.flush().map_err(|e| Failure::Other(e.into()))?;
    drop(f);
    fig_dir.commit()?;
    dir.commit()?;
    say!(
        "  wrote validation.md and {} in {} ({:.0} s)",
        names.join(", "),
        a.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A section whose data set is absent keeps the earlier report's (between its markers), or says
    /// it was not run when there is none; present, it is made afresh between the markers.
    #[test]
    fn absent_data_keep_the_committed_section() {
        let dir = std::env::temp_dir().join(format!("sinsim-datasets-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("set")).unwrap();
        std::fs::write(dir.join("set/file.csv"), "x").unwrap();
        let made = |sets: &DataSets| {
            let mut md = String::new();
            sets.section("set", "set/file.csv", &mut md, |_, md| {
                md.push_str("fresh results\n");
                Ok(())
            })
            .unwrap_or_else(|_| panic!("the body does not fail"));
            md
        };
        let fresh = made(&DataSets::at(dir.clone(), None));
        assert_eq!(
            fresh,
            "<!-- data: set -->\nfresh results\n<!-- /data: set -->\n\n"
        );
        let old = format!("# report\n\n{fresh}## next\n");
        let kept = made(&DataSets::at(dir.join("elsewhere"), Some(old)));
        assert_eq!(kept, fresh, "the committed section, word for word");
        let none = made(&DataSets::at(dir.join("elsewhere"), None));
        assert!(
            none.starts_with("Not run:") && none.contains("SINSIM_DATA"),
            "{none}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
