//! `sinsim montecarlo SCENARIO --runs N --out DIR`: independent noise draws in parallel, with per-time mean
//! and σ of every error component, the Table 2 statistics and a figure with σ envelopes. With
//! `--shard K/M --partial FILE` only shard K of M runs and its exact sums go to FILE; `sinsim montecarlo
//! merge FILES... --out DIR` merges the shards into the same outputs as one run over all of them.

use crate::{load_scenario, Failure};
use indicatif::{ProgressBar, ProgressStyle};
use sinsim::analysis::montecarlo::{monte_carlo_part, shard_range, McPartial, McStats};
use sinsim::report::files::StagedDir;
use sinsim::report::mc_partial::{read_partial, write_partial};
pub use sinsim::report::montecarlo::{mean_std_columns, push_mean_std, NAMES};
use sinsim::report::montecarlo::{stat_every, write_merged, write_montecarlo, McWritten};
use std::path::PathBuf;

/// The options of `sinsim montecarlo`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct McArgs {
    /// Merge shards instead of running.
    #[command(subcommand)]
    pub merge: Option<McCommand>,
    /// Scenario file (TOML); default the built-in paper scenario.
    pub scenario: Option<PathBuf>,
    /// Number of runs (≥ 2).
    #[arg(long, default_value_t = 100)]
    pub runs: u64,
    /// Output directory.
    #[arg(long, short, default_value = "mc")]
    pub out: PathBuf,
    /// Rate of the stored statistics [Hz].
    #[arg(long, default_value_t = 1.0)]
    pub stat_rate_hz: f64,
    /// Do not draw the figure.
    #[arg(long)]
    pub no_plots: bool,
    /// The seed the runs' seeds derive from, instead of the scenario's.
    #[arg(long, value_parser = crate::seed_range())]
    pub seed: Option<u64>,
    /// Run only shard K of M (K = 0 … M−1: runs K·N/M to (K+1)·N/M − 1) and write its exact sums to
    /// --partial, for `sinsim montecarlo merge`.
    #[arg(long, value_name = "K/M", requires = "partial")]
    pub shard: Option<String>,
    /// The file of the shard's sums (with --shard).
    #[arg(long, value_name = "FILE", requires = "shard")]
    pub partial: Option<PathBuf>,
}

/// `sinsim montecarlo merge`.
#[derive(clap::Subcommand)]
pub enum McCommand {
    /// Merge the partial files of shards 0 … M−1 into mc_stats.csv and the rest, identical to one run
    /// over all the runs.
    Merge {
        /// The shards' --partial files, in any order.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Output directory.
        #[arg(long, short, default_value = "mc")]
        out: PathBuf,
        /// Do not draw the figure.
        #[arg(long)]
        no_plots: bool,
    },
}

/// Checks a flag that must be a finite number > 0 (`--stat-rate-hz`, `--step-s`).
pub fn positive(flag: &str, v: f64) -> Result<(), Failure> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Failure::Input(format!("--{flag} {v}: allowed > 0")))
    }
}

/// `--shard K/M` as (K, M).
fn parse_shard(text: &str) -> Result<(u64, u64), Failure> {
    let bad = || {
        Failure::Input(format!(
            "--shard {text}: allowed K/M with whole numbers 0 <= K < M (shard K of M)"
        ))
    };
    let (k, m) = text.split_once('/').ok_or_else(bad)?;
    let (k, m): (u64, u64) = (
        k.trim().parse().map_err(|_| bad())?,
        m.trim().parse().map_err(|_| bad())?,
    );
    if m == 0 || k >= m {
        return Err(bad());
    }
    Ok((k, m))
}

pub fn montecarlo(a: &McArgs) -> Result<(), Failure> {
    if let Some(McCommand::Merge {
        files,
        out,
        no_plots,
    }) = &a.merge
    {
        return merge(files, out, *no_plots);
    }
    if a.runs < 2 {
        return Err(Failure::Input(format!(
            "--runs {}: allowed at least 2",
            a.runs
        )));
    }
    positive("stat-rate-hz", a.stat_rate_hz)?;
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    let mut scenario = load_scenario(a.scenario.as_deref())?;
    if let Some(seed) = a.seed {
        scenario.seed = seed;
    }
    // A segment that cannot be flown is reported before the progress bar shows (the library checks it
    // again when the runs start).
    scenario.plan()?;
    let rate = scenario.imu.rate_hz;
    let (every, update_hz) = stat_every(&scenario, a.stat_rate_hz);
    let range = match shard {
        Some((k, m)) => shard_range(a.runs, k, m),
        None => 0..a.runs,
    };
    let started = std::time::Instant::now();
    let bar = ProgressBar::new(range.end - range.start);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, ETA {eta}")
            .expect("a valid template"),
    );
    if std::env::var_os("CI").is_some() {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let part = monte_carlo_part(&scenario, rate, a.runs, range.clone(), every, &|| {
        bar.inc(1)
    })?;
    bar.finish_and_clear();
    let secs = started.elapsed().as_secs_f64();
    if let (Some((k, m)), Some(path)) = (shard, &a.partial) {
        write_partial(&part, path)?;
        say!(
            "{}: shard {k}/{m}: runs {}..{} of {} on {} threads in {:.2} s; wrote {}",
            scenario.name,
            range.start,
            range.end,
            a.runs,
            rayon::current_num_threads(),
            secs,
            path.display()
        );
        return Ok(());
    }
    let stats = part.finish().map_err(|e| Failure::Input(e.to_string()))?;
    let written = write_montecarlo(
        &scenario,
        &stats,
        every,
        update_hz,
        secs,
        !a.no_plots,
        StagedDir::create(&a.out)?,
    )?;
    let how = format!(
        "{}: {} runs on {} threads in {secs:.2} s ({:.2} runs/s)",
        scenario.name,
        stats.runs,
        rayon::current_num_threads(),
        stats.runs as f64 / secs
    );
    print_stats(&how, &stats, &written, &a.out)
}

/// `sinsim montecarlo merge FILES --out DIR`.
fn merge(files: &[PathBuf], out: &std::path::Path, no_plots: bool) -> Result<(), Failure> {
    let started = std::time::Instant::now();
    let mut total: Option<McPartial> = None;
    for f in files {
        let p = read_partial(f)?;
        match total.as_mut() {
            None => total = Some(p),
            Some(t) => t
                .merge(&p)
                .map_err(|e| Failure::Input(format!("{}: {e}", f.display())))?,
        }
    }
    let total = total.expect("clap requires a file");
    let secs = started.elapsed().as_secs_f64();
    let (scenario, stats, written) = write_merged(
        total,
        &format!("merging {} files", files.len()),
        secs,
        !no_plots,
        StagedDir::create(out)?,
    )?;
    let how = format!(
        "{}: {} runs merged from {} partial files in {secs:.2} s",
        scenario.name,
        stats.runs,
        files.len()
    );
    print_stats(&how, &stats, &written, out)
}

/// What `sinsim montecarlo` prints of its statistics.
fn print_stats(
    how: &str,
    stats: &McStats,
    written: &McWritten,
    out: &std::path::Path,
) -> Result<(), Failure> {
    say!("{how}");
    let table = |title: &str,
                 mean: &[[f64; sinsim::analysis::montecarlo::COMPONENTS]],
                 std: &[[f64; sinsim::analysis::montecarlo::COMPONENTS]]|
     -> Result<(), Failure> {
        say!("  {title}:");
        say!(
            "  {:>8} {:>24} {:>22} {:>22}",
            "t [s]",
            "horizontal [m]",
            "vel E [m/s]",
            "yaw [°]"
        );
        for &k in &written.at {
            say!(
                "  {:>8} {:>11.4e} ± {:<10.3e} {:>10.3e} ± {:<9.3e} {:>10.3e} ± {:<9.3e}",
                stats.times[k],
                mean[k][9],
                std[k][9],
                mean[k][3],
                std[k][3],
                mean[k][2].to_degrees(),
                std[k][2].to_degrees()
            );
        }
        Ok(())
    };
    match &stats.fusion {
        Some(f) => {
            table(
                "the GNSS/INS filter's errors (mean ± σ over the runs; yaw as att_yaw_deg)",
                &f.fused_mean,
                &f.fused_std,
            )?;
            say!("  (the unaided navigator's are in mc_stats.csv, the filter's in mc_fused_stats.csv)");
        }
        None => table(
            "navigation errors (mean ± σ over the runs; yaw as att_yaw_deg)",
            &stats.mean,
            &stats.std,
        )?,
    }
    if let Some(c) = written.consistency {
        let (lo, hi) = c.band;
        let block = |i: usize| {
            let (inside, below) = (c.nees_inside[i], c.nees_below[i]);
            let above = (1.0 - inside - below).max(0.0);
            format!(
                "{:.1} % in band, {:.1} % below (pessimistic σ), {:.1} % above (optimistic σ)",
                100.0 * inside,
                100.0 * below,
                100.0 * above
            )
        };
        say!(
            "  filter consistency over {} runs, mean NEES against the 95 % band [{lo:.3}, {hi:.3}] of the \
             times: position {}; velocity {}; attitude {}",
            stats.runs,
            block(0),
            block(1),
            block(2)
        );
        say!(
            "  NIS inside its band at {:.1} % of the {} fix epochs; {} fixes rejected of {}",
            100.0 * c.nis_inside,
            c.nis_epochs,
            c.rejected,
            c.used + c.rejected
        );
    }
    say!("  wrote {} in {}", written.files.join(", "), out.display());
    Ok(())
}
