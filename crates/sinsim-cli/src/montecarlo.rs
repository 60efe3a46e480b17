//! `sinsim montecarlo SCENARIO --runs N --out DIR`: independent noise draws in parallel, with per-time mean
//! and σ of every error component, the Table 2 statistics and a figure with σ envelopes.

use crate::{load_scenario, Failure};
use indicatif::{ProgressBar, ProgressStyle};
use sinsim::analysis::montecarlo::monte_carlo;
use sinsim::report::files::StagedDir;
pub use sinsim::report::montecarlo::{mean_std_columns, push_mean_std, NAMES};
use sinsim::report::montecarlo::{stat_every, write_montecarlo};

/// The options of `sinsim montecarlo`.
#[derive(clap::Args)]
pub struct McArgs {
    /// Scenario file (TOML); default the built-in paper scenario.
    pub scenario: Option<std::path::PathBuf>,
    /// Number of runs (≥ 2).
    #[arg(long, default_value_t = 100)]
    pub runs: u64,
    /// Output directory.
    #[arg(long, short, default_value = "mc")]
    pub out: std::path::PathBuf,
    /// Rate of the stored statistics [Hz].
    #[arg(long, default_value_t = 1.0)]
    pub stat_rate_hz: f64,
    /// Do not draw the figure.
    #[arg(long)]
    pub no_plots: bool,
    /// The seed the runs' seeds derive from, instead of the scenario's.
    #[arg(long)]
    pub seed: Option<u64>,
}

/// Checks a flag that must be a finite number > 0 (`--stat-rate-hz`, `--step-s`).
pub fn positive(flag: &str, v: f64) -> Result<(), Failure> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Failure::Input(format!("--{flag} {v}: allowed > 0")))
    }
}

pub fn montecarlo(a: &McArgs) -> Result<(), Failure> {
    if a.runs < 2 {
        return Err(Failure::Input(format!(
            "--runs {}: allowed at least 2",
            a.runs
        )));
    }
    positive("stat-rate-hz", a.stat_rate_hz)?;
    let mut scenario = load_scenario(a.scenario.as_deref())?;
    if let Some(seed) = a.seed {
        scenario.seed = seed;
    }
    // A segment that cannot be flown is reported before the progress bar shows (the library checks it
    // again when the runs start).
    scenario.plan()?;
    let rate = scenario.imu.rate_hz;
    let (every, update_hz) = stat_every(&scenario, a.stat_rate_hz);
    let started = std::time::Instant::now();
    let bar = ProgressBar::new(a.runs);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, ETA {eta}")
            .expect("a valid template"),
    );
    if std::env::var_os("CI").is_some() {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let stats = monte_carlo(&scenario, rate, a.runs, every, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let secs = started.elapsed().as_secs_f64();

    let written = write_montecarlo(
        &scenario,
        &stats,
        every,
        update_hz,
        secs,
        !a.no_plots,
        StagedDir::create(&a.out)?,
    )?;

    say!(
        "{}: {} runs on {} threads in {:.2} s ({:.2} runs/s)",
        scenario.name,
        stats.runs,
        rayon::current_num_threads(),
        secs,
        stats.runs as f64 / secs
    );
    say!(
        "  {:>8} {:>24} {:>22} {:>22}",
        "t [s]",
        "horizontal [m]",
        "vel E [m/s]",
        "heading [°]"
    );
    for &k in &written.at {
        say!(
            "  {:>8} {:>11.4e} ± {:<10.3e} {:>10.3e} ± {:<9.3e} {:>10.3e} ± {:<9.3e}",
            stats.times[k],
            stats.mean[k][9],
            stats.std[k][9],
            stats.mean[k][3],
            stats.std[k][3],
            -stats.mean[k][2] * 57.295_779_513_082_32,
            stats.std[k][2] * 57.295_779_513_082_32
        );
    }
    if let Some(c) = written.consistency {
        let (lo, hi) = c.band;
        say!(
            "  filter consistency over {} runs: NEES inside the 95 % band [{lo:.3}, {hi:.3}] at {:.1} % \
             (position), {:.1} % (velocity), {:.1} % (attitude) of the times; NIS inside its band at \
             {:.1} % of the {} fix epochs; {} fixes rejected of {}",
            stats.runs,
            100.0 * c.nees_inside[0],
            100.0 * c.nees_inside[1],
            100.0 * c.nees_inside[2],
            100.0 * c.nis_inside,
            c.nis_epochs,
            c.rejected,
            c.used + c.rejected
        );
    }
    say!(
        "  wrote {} in {}",
        written.files.join(", "),
        a.out.display()
    );
    Ok(())
}
