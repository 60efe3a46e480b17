//! `sinsim montecarlo SCENARIO --runs N --out DIR`: independent noise draws in parallel, with per-time mean
//! and σ of every error component, the Table 2 statistics and a figure with σ envelopes.

use crate::{load_scenario, Failure};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use sinsim::analysis::montecarlo::{monte_carlo, run_seed, Consistency, COMPONENTS};
use sinsim::report::files::{CsvWriter, StagedDir};
use sinsim::report::plot::{figure, Panel};
use std::io::Write;

/// Names of the statistics' components, with the factor to their unit.
pub const NAMES: [(&str, f64); COMPONENTS] = [
    ("att_pitch_deg", 57.295_779_513_082_32),
    ("att_roll_deg", 57.295_779_513_082_32),
    ("att_yaw_deg", 57.295_779_513_082_32),
    ("vel_E_mps", 1.0),
    ("vel_N_mps", 1.0),
    ("vel_U_mps", 1.0),
    ("pos_E_m", 1.0),
    ("pos_N_m", 1.0),
    ("pos_U_m", 1.0),
    ("pos_horizontal_m", 1.0),
];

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

/// The columns `t_s`, then `<name>_mean` and `<name>_std` for each of `names`.
pub fn mean_std_columns(names: &[(&str, f64)]) -> Vec<String> {
    let mut cols = vec!["t_s".to_string()];
    for (n, _) in names {
        cols.push(format!("{n}_mean"));
        cols.push(format!("{n}_std"));
    }
    cols
}

/// Appends mean and σ of each of `names`, in its unit, to `row`.
pub fn push_mean_std(row: &mut Vec<f64>, names: &[(&str, f64)], mean: &[f64], std: &[f64]) {
    for (c, (_, f)) in names.iter().enumerate() {
        row.push(mean[c] * f);
        row.push(std[c] * f);
    }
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
    let update_hz = rate / scenario.nav.config.subsamples as f64;
    let every = ((update_hz / a.stat_rate_hz).round() as u64).max(1);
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

    let mut dir = StagedDir::create(&a.out)?;
    let cols = mean_std_columns(&NAMES);
    let col_refs: Vec<&str> = cols.iter().map(String::as_str).collect();
    let mut csv = CsvWriter::new(dir.file("mc_stats.csv")?, &col_refs)?;
    for (k, t) in stats.times.iter().enumerate() {
        let mut row = vec![*t];
        push_mean_std(&mut row, &NAMES, &stats.mean[k], &stats.std[k]);
        csv.row(&row)?;
    }
    csv.finish()?;
    // Table 2 statistics at the output times (the first stored time at or after each).
    let at: Vec<usize> = scenario
        .output
        .times_s
        .iter()
        .filter_map(|t| stats.times.iter().position(|x| *x >= t - 1e-9))
        .collect();
    let table: Vec<serde_json::Value> = at
        .iter()
        .map(|&k| {
            let mut m = serde_json::Map::new();
            m.insert("t_s".into(), serde_json::json!(stats.times[k]));
            for (c, (n, f)) in NAMES.iter().enumerate() {
                m.insert(
                    n.to_string(),
                    serde_json::json!({"mean": stats.mean[k][c] * f, "std": stats.std[k][c] * f}),
                );
            }
            serde_json::Value::Object(m)
        })
        .collect();
    let mut files = vec!["mc_stats.csv", "mc_summary.json"];
    let mut consistency_line = None;
    let consistency = match &stats.fusion {
        None => serde_json::Value::Null,
        Some(c) => {
            let (lo, hi) = Consistency::band(stats.runs, 3, 0.95);
            let mut w = CsvWriter::new(
                dir.file("nees.csv")?,
                &[
                    "t_s", "nees_pos", "nees_vel", "nees_att", "nees_lo", "nees_hi",
                ],
            )?;
            for (t, x) in stats.times.iter().zip(&c.nees) {
                w.row(&[*t, x[0], x[1], x[2], lo, hi])?;
            }
            w.finish()?;
            let mut w = CsvWriter::new(
                dir.file("nis.csv")?,
                &["t_s", "nis", "dof", "nis_lo", "nis_hi"],
            )?;
            let mut nis_inside = 0;
            for ((t, m, dof, _), (a, b)) in c.nis.iter().zip(c.nis_bands(0.95)) {
                nis_inside += usize::from((a..=b).contains(m));
                w.row(&[*t, *m, *dof as f64, a, b])?;
            }
            w.finish()?;
            let mut w = CsvWriter::new(dir.file("mc_fused_stats.csv")?, &col_refs)?;
            for (k, t) in stats.times.iter().enumerate() {
                let mut row = vec![*t];
                push_mean_std(&mut row, &NAMES, &c.fused_mean[k], &c.fused_std[k]);
                w.row(&row)?;
            }
            w.finish()?;
            files.extend(["nees.csv", "nis.csv", "mc_fused_stats.csv"]);
            let inside = |b: usize| {
                c.nees.iter().filter(|x| (lo..=hi).contains(&x[b])).count() as f64
                    / c.nees.len().max(1) as f64
            };
            consistency_line = Some(format!(
                "  filter consistency over {} runs: NEES inside the 95 % band [{lo:.3}, {hi:.3}] at {:.1} % \
                 (position), {:.1} % (velocity), {:.1} % (attitude) of the times; NIS inside its band at \
                 {:.1} % of the {} fix epochs; {} fixes rejected of {}",
                stats.runs,
                100.0 * inside(0),
                100.0 * inside(1),
                100.0 * inside(2),
                100.0 * nis_inside as f64 / c.nis.len().max(1) as f64,
                c.nis.len(),
                c.rejected,
                c.used + c.rejected
            ));
            serde_json::json!({
                "nees_band_95": [lo, hi],
                "nees_inside_fraction": {
                    "position": inside(0),
                    "velocity": inside(1),
                    "attitude": inside(2),
                },
                "nees_mean": {
                    "position": c.nees.iter().map(|x| x[0]).sum::<f64>() / c.nees.len().max(1) as f64,
                    "velocity": c.nees.iter().map(|x| x[1]).sum::<f64>() / c.nees.len().max(1) as f64,
                    "attitude": c.nees.iter().map(|x| x[2]).sum::<f64>() / c.nees.len().max(1) as f64,
                },
                "nis_epochs": c.nis.len(),
                "nis_inside_fraction": nis_inside as f64 / c.nis.len().max(1) as f64,
                "nis_mean_per_dof": c.nis.iter().map(|x| x.1 / x.2 as f64).sum::<f64>()
                    / c.nis.len().max(1) as f64,
                "fixes_used": c.used,
                "fixes_rejected": c.rejected,
            })
        }
    };
    let summary = serde_json::json!({
        "scenario": scenario.origin,
        "runs": stats.runs,
        "seed": scenario.seed,
        "run_seeds": "run i uses run_seed(seed, i) = SplitMix64(seed ^ 0x9E3779B97F4A7C15·(i+1))",
        "first_run_seed": run_seed(scenario.seed, 0),
        "stat_interval_s": every as f64 / update_hz,
        "threads": rayon::current_num_threads(),
        "wall_s": secs,
        "at_times": table,
        "fusion_consistency": consistency,
    });
    let mut f = dir.file("mc_summary.json")?;
    serde_json::to_writer_pretty(&mut f, &summary).context("writing mc_summary.json")?;
    writeln!(f).context("writing mc_summary.json")?;
    f.flush().context("writing mc_summary.json")?;
    drop(f);
    if !a.no_plots {
        let env = |c: usize, scale: f64| -> Vec<(String, Vec<(f64, f64)>)> {
            let pts = |sign: f64| {
                stats
                    .times
                    .iter()
                    .enumerate()
                    .map(|(k, t)| (*t, (stats.mean[k][c] + sign * stats.std[k][c]) * scale))
                    .collect()
            };
            vec![
                ("mean".into(), pts(0.0)),
                ("mean + σ".into(), pts(1.0)),
                ("mean − σ".into(), pts(-1.0)),
            ]
        };
        let p = |title: &str, y: &str, c: usize, scale: f64| Panel {
            title: title.into(),
            x_label: "time [s]".into(),
            y_label: y.into(),
            series: env(c, scale),
            markers: Vec::new(),
            dots: Vec::new(),
            equal_axes: false,
            shaded: Vec::new(),
        };
        let deg = 57.295_779_513_082_32;
        let panels = vec![
            p("East position", "error [m]", 6, 1.0),
            p("North position", "error [m]", 7, 1.0),
            p("Up position", "error [m]", 8, 1.0),
            p("East velocity", "error [m/s]", 3, 1.0),
            p("North velocity", "error [m/s]", 4, 1.0),
            p("Up velocity", "error [m/s]", 5, 1.0),
            p("Pitch", "error [°]", 0, deg),
            p("Roll", "error [°]", 1, deg),
            p("Yaw", "error [°]", 2, deg),
        ];
        let png = dir.staged_path("mc.png");
        let svg = dir.staged_path("mc.svg");
        figure(
            &png,
            &svg,
            &format!(
                "{}: Monte Carlo, {} runs (mean ± σ)",
                scenario.name, stats.runs
            ),
            &panels,
            3,
            (1600, 1100),
        )?;
        files.extend(["mc.png", "mc.svg"]);
        if let Some(c) = &stats.fusion {
            let (lo, hi) = Consistency::band(stats.runs, 3, 0.95);
            let (t0, t1) = (
                stats.times.first().copied().unwrap_or(0.0),
                stats.times.last().copied().unwrap_or(1.0),
            );
            let block = |title: &str, b: usize| Panel {
                title: title.into(),
                x_label: "time [s]".into(),
                y_label: "mean NEES".into(),
                series: vec![
                    (
                        format!("mean over {} runs", stats.runs),
                        stats
                            .times
                            .iter()
                            .zip(&c.nees)
                            .map(|(t, x)| (*t, x[b]))
                            .collect(),
                    ),
                    (
                        "95 % band".into(),
                        vec![(t0, lo), (t1, lo), (t1, hi), (t0, hi), (t0, lo)],
                    ),
                ],
                markers: Vec::new(),
                dots: Vec::new(),
                equal_axes: false,
                shaded: Vec::new(),
            };
            let png = dir.staged_path("nees.png");
            let svg = dir.staged_path("nees.svg");
            figure(
                &png,
                &svg,
                &format!(
                    "{}: filter consistency, NEES (3 degrees of freedom per block)",
                    scenario.name
                ),
                &[
                    block("Position", 0),
                    block("Velocity", 1),
                    block("Attitude", 2),
                ],
                3,
                (1400, 1100),
            )?;
            files.extend(["nees.png", "nees.svg"]);
        }
    }
    dir.commit()?;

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
    for &k in &at {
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
    if let Some(l) = consistency_line {
        say!("{l}");
    }
    say!("  wrote {} in {}", files.join(", "), a.out.display());
    Ok(())
}
