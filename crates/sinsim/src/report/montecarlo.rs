//! `sinsim montecarlo`'s outputs: `mc_stats.csv` (per-time mean and σ of every error component),
//! `mc_summary.json` (the Table 2 statistics, how the run seeds derive, the filter's consistency), with
//! `[fusion]` `nees.csv`, `nis.csv` and `mc_fused_stats.csv`, and the figures `mc` and `nees`. The
//! command and the Python package both write through here (the package into memory).

use super::files::{CsvWriter, MemoryOutput, StagedDir};
use super::plot::{figure, Panel};
use super::{Context, ReportError, Result};
use crate::analysis::montecarlo::{run_seed, Consistency, McPartial, McStats, COMPONENTS};
use crate::scenario::Scenario;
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

/// How often a Monte Carlo of `scenario` stores its statistics for about `stat_rate_hz`: every how
/// many navigation updates, and the update rate [Hz].
pub fn stat_every(scenario: &Scenario, stat_rate_hz: f64) -> (u64, f64) {
    let update_hz = scenario.imu.rate_hz / scenario.nav.config.subsamples as f64;
    (
        ((update_hz / stat_rate_hz).round() as u64).max(1),
        update_hz,
    )
}

/// The statistics of partials merged into `total`, once they hold every run, written into `dir` as
/// [`write_montecarlo`] writes them; the scenario is the one the partials carry. `name` says what was
/// merged in the message of an incomplete merge; `wall_s` is the merge's time. Returns the scenario
/// and the statistics with what was written.
pub fn write_merged(
    total: McPartial,
    name: &str,
    wall_s: f64,
    figures: bool,
    dir: StagedDir,
) -> Result<(Scenario, McStats, McWritten)> {
    let scenario = Scenario::from_toml_str(&total.scenario_toml, &total.origin)
        .map_err(|e| ReportError::Sim(e.into()))?;
    let update_hz = total.rate_hz / scenario.nav.config.subsamples as f64;
    let every = total.every;
    let stats = total
        .finish()
        .map_err(|e| ReportError::Input(format!("{name}: {e}")))?;
    let written = write_montecarlo(&scenario, &stats, every, update_hz, wall_s, figures, dir)?;
    Ok((scenario, stats, written))
}

/// How consistent the filter was over the runs (with `[fusion]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct McConsistency {
    /// The two-sided 95 % band of the run-averaged NEES.
    pub band: (f64, f64),
    /// The fraction of the statistics times at which each block's mean NEES is inside it [position,
    /// velocity, attitude].
    pub nees_inside: [f64; 3],
    /// The fraction below it (a pessimistic σ); the rest of those outside are above it (optimistic).
    pub nees_below: [f64; 3],
    /// The fraction of the fix epochs whose mean NIS is inside its band.
    pub nis_inside: f64,
    /// The number of fix epochs.
    pub nis_epochs: usize,
    /// Fixes used and rejected over all runs.
    pub used: u64,
    /// Fixes rejected by the innovation gate over all runs.
    pub rejected: u64,
}

/// What [`write_montecarlo`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct McWritten {
    /// The files, in the order written.
    pub files: Vec<String>,
    /// The index into the statistics of each `[output] times_s` (the first time at or after it).
    pub at: Vec<usize>,
    /// The filter's consistency, with `[fusion]`.
    pub consistency: Option<McConsistency>,
    /// What a memory output received (empty for a directory).
    pub memory: MemoryOutput,
}

/// Writes the statistics `stats` of `scenario`'s Monte Carlo (stored every `every` navigation updates
/// at `update_hz`; it took `wall_s`) into `dir` and commits it; `figures` draws `mc` and `nees`.
pub fn write_montecarlo(
    scenario: &Scenario,
    stats: &McStats,
    every: u64,
    update_hz: f64,
    wall_s: f64,
    figures: bool,
    mut dir: StagedDir,
) -> Result<McWritten> {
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
    let mut inside_fractions = None;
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
            let below = |b: usize| {
                c.nees.iter().filter(|x| x[b] < lo).count() as f64 / c.nees.len().max(1) as f64
            };
            inside_fractions = Some(McConsistency {
                band: (lo, hi),
                nees_inside: [inside(0), inside(1), inside(2)],
                nees_below: [below(0), below(1), below(2)],
                nis_inside: nis_inside as f64 / c.nis.len().max(1) as f64,
                nis_epochs: c.nis.len(),
                used: c.used,
                rejected: c.rejected,
            });
            serde_json::json!({
                "nees_band_95": [lo, hi],
                "nees_below_fraction": {
                    "position": below(0),
                    "velocity": below(1),
                    "attitude": below(2),
                },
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
        "wall_s": wall_s,
        "at_times": table,
        "fusion_consistency": consistency,
    });
    let mut f = dir.file("mc_summary.json")?;
    serde_json::to_writer_pretty(&mut f, &summary).context("writing mc_summary.json")?;
    writeln!(f).context("writing mc_summary.json")?;
    f.flush().context("writing mc_summary.json")?;
    drop(f);
    if figures && !dir.is_memory() {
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
        let png = dir.staged_path("mc.png")?;
        let svg = dir.staged_path("mc.svg")?;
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
            let png = dir.staged_path("nees.png")?;
            let svg = dir.staged_path("nees.svg")?;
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
    let memory = dir.take_memory();
    dir.commit()?;
    Ok(McWritten {
        files: files.into_iter().map(String::from).collect(),
        at,
        consistency: inside_fractions,
        memory,
    })
}
