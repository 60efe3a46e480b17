//! `sinsim covariance SCENARIO --out DIR`: the theoretical mean and σ of every navigation error component
//! from the linear SINS error model along the scenario's trajectory (`cov_stats.csv`, a figure), and with
//! `--runs N` the same from an N-run Monte Carlo beside it.

use crate::montecarlo::{mean_std_columns, push_mean_std};
use crate::{load_scenario, Failure};
use sinsim::analysis::covariance::{covariance, CovStats, LINEAR_COMPONENTS};
use sinsim::analysis::montecarlo::{monte_carlo, McStats};
use sinsim::report::files::{CsvWriter, StagedDir};
use sinsim::report::plot::{figure, Panel};

const DEG: f64 = 57.295_779_513_082_32;

/// Names of the linear components with the factor to their unit: the Monte Carlo's first nine (all but
/// the horizontal error, which is not linear in the state).
pub fn names() -> &'static [(&'static str, f64)] {
    &crate::montecarlo::NAMES[..LINEAR_COMPONENTS]
}

/// The options of `sinsim covariance`.
#[derive(clap::Args)]
pub struct CovArgs {
    /// Scenario file (TOML); default the built-in paper scenario.
    pub scenario: Option<std::path::PathBuf>,
    /// Output directory.
    #[arg(long, short, default_value = "cov")]
    pub out: std::path::PathBuf,
    /// Rate of the stored statistics [Hz].
    #[arg(long, default_value_t = 1.0)]
    pub stat_rate_hz: f64,
    /// Propagation step of the error model [s] (rounded to whole navigation updates).
    #[arg(long, default_value_t = 0.05)]
    pub step_s: f64,
    /// Also run a Monte Carlo of this many runs and compare (0 = none; otherwise ≥ 2).
    #[arg(long, default_value_t = 0)]
    pub runs: u64,
    /// Do not draw the figure.
    #[arg(long)]
    pub no_plots: bool,
}

/// The covariance and, if asked, the Monte Carlo statistics of a scenario.
pub struct Analysis {
    /// From the linear model.
    pub cov: CovStats,
    /// From the Monte Carlo, when `runs` ≥ 2.
    pub mc: Option<McStats>,
}

/// Runs the analysis of `scenario` (already loaded) with statistics at about `stat_rate_hz`, the model
/// propagated in steps of about `step_s`, and a Monte Carlo of `runs` runs beside it when `runs` ≥ 2.
pub fn analyse(
    scenario: &sinsim::scenario::Scenario,
    stat_rate_hz: f64,
    step_s: f64,
    runs: u64,
) -> Result<Analysis, Failure> {
    let rate = scenario.imu.rate_hz;
    let update_hz = rate / scenario.nav.config.subsamples as f64;
    let every = ((update_hz / stat_rate_hz).round() as u64).max(1);
    let bad = |e: sinsim::sim::SimError| Failure::Input(e.to_string());
    let cov = covariance(scenario, rate, every, step_s).map_err(bad)?;
    let mc = if runs >= 2 {
        Some(monte_carlo(scenario, rate, runs, every, &|| {}).map_err(bad)?)
    } else {
        None
    };
    Ok(Analysis { cov, mc })
}

impl Analysis {
    /// The largest |σ_MC/σ_cov − 1| of component `c` over the records from `from_s` on (0 without a
    /// Monte Carlo; records where the covariance σ is zero are left out).
    pub fn sigma_departure(&self, c: usize, from_s: f64) -> f64 {
        let Some(mc) = &self.mc else { return 0.0 };
        let cov = &self.cov;
        (0..cov.times.len())
            .filter(|&k| cov.times[k] >= from_s && cov.std[k][c] > 0.0)
            .map(|k| (mc.std[k][c] / cov.std[k][c] - 1.0).abs())
            .fold(0.0, f64::max)
    }
}

/// The σ figure: covariance σ (and the Monte Carlo σ) of the nine components.
pub fn sigma_panels(a: &Analysis) -> Vec<Panel> {
    let titles = [
        ("Pitch", "σ [°]", 0),
        ("Roll", "σ [°]", 1),
        ("Yaw", "σ [°]", 2),
        ("East velocity", "σ [m/s]", 3),
        ("North velocity", "σ [m/s]", 4),
        ("Up velocity", "σ [m/s]", 5),
        ("East position", "σ [m]", 6),
        ("North position", "σ [m]", 7),
        ("Up position", "σ [m]", 8),
    ];
    titles
        .iter()
        .map(|(title, y, c)| {
            let f = names()[*c].1;
            let mut series = vec![(
                "covariance σ".to_string(),
                a.cov
                    .times
                    .iter()
                    .zip(&a.cov.std)
                    .map(|(t, s)| (*t, s[*c] * f))
                    .collect(),
            )];
            if let Some(mc) = &a.mc {
                series.push((
                    format!("Monte Carlo σ ({} runs)", mc.runs),
                    mc.times
                        .iter()
                        .zip(&mc.std)
                        .map(|(t, s)| (*t, s[*c] * f))
                        .collect(),
                ));
            }
            Panel {
                title: title.to_string(),
                x_label: "time [s]".into(),
                y_label: y.to_string(),
                series,
                markers: Vec::new(),
                dots: Vec::new(),
                equal_axes: false,
                shaded: Vec::new(),
            }
        })
        .collect()
}

/// `sinsim covariance`.
pub fn run(a: &CovArgs) -> Result<(), Failure> {
    crate::montecarlo::positive("stat-rate-hz", a.stat_rate_hz)?;
    crate::montecarlo::positive("step-s", a.step_s)?;
    if a.runs == 1 {
        return Err(Failure::Input(
            "--runs 1: allowed 0 (no Monte Carlo) or at least 2".into(),
        ));
    }
    let scenario = load_scenario(a.scenario.as_deref())?;
    let started = std::time::Instant::now();
    let an = analyse(&scenario, a.stat_rate_hz, a.step_s, a.runs)?;
    let secs = started.elapsed().as_secs_f64();
    let cov = &an.cov;

    let mut dir = StagedDir::create(&a.out)?;
    let mut cols = mean_std_columns(names());
    cols.push("pos_horizontal_rms_m".into());
    for ax in ["E", "N", "U"] {
        cols.push(format!("phi_{ax}_std_arcsec"));
    }
    if let Some(mc) = &an.mc {
        for (n, _) in names() {
            cols.push(format!("mc_{n}_std"));
        }
        assert_eq!(mc.times.len(), cov.times.len());
    }
    let col_refs: Vec<&str> = cols.iter().map(String::as_str).collect();
    let mut csv = CsvWriter::new(dir.file("cov_stats.csv")?, &col_refs)?;
    for (k, t) in cov.times.iter().enumerate() {
        let mut row = vec![*t];
        push_mean_std(&mut row, names(), &cov.mean[k], &cov.std[k]);
        row.push(cov.horizontal_rms[k]);
        row.extend(cov.misalignment_std[k].map(|x| x * DEG * 3600.0));
        if let Some(mc) = &an.mc {
            for (c, (_, f)) in names().iter().enumerate() {
                row.push(mc.std[k][c] * f);
            }
        }
        csv.row(&row)?;
    }
    csv.finish()?;
    let mut files = vec!["cov_stats.csv"];
    if !a.no_plots {
        let png = dir.staged_path("cov.png")?;
        let svg = dir.staged_path("cov.svg")?;
        let title = match &an.mc {
            Some(mc) => format!(
                "{}: linear covariance σ and Monte Carlo σ ({} runs)",
                scenario.name, mc.runs
            ),
            None => format!("{}: linear covariance σ", scenario.name),
        };
        figure(&png, &svg, &title, &sigma_panels(&an), 3, (1600, 1100))?;
        files.extend(["cov.png", "cov.svg"]);
    }
    dir.commit()?;

    say!(
        "{}: linear error model, {} records, {:.2} s{}",
        scenario.name,
        cov.times.len(),
        secs,
        match &an.mc {
            Some(mc) => format!(" (with a {}-run Monte Carlo)", mc.runs),
            None => String::new(),
        }
    );
    let k = cov.times.len() - 1;
    say!(
        "  at {} s: σ position E/N/U {:.3e} / {:.3e} / {:.3e} m, velocity {:.3e} / {:.3e} / {:.3e} m/s, \
         heading {:.3e}°",
        cov.times[k],
        cov.std[k][6],
        cov.std[k][7],
        cov.std[k][8],
        cov.std[k][3],
        cov.std[k][4],
        cov.std[k][5],
        cov.std[k][2] * DEG
    );
    if let Some(mc) = &an.mc {
        let worst = (0..LINEAR_COMPONENTS)
            .map(|c| an.sigma_departure(c, 0.0))
            .fold(0.0, f64::max);
        say!(
            "  Monte Carlo σ / covariance σ − 1: at most {:.1} % over all components and times (sampling \
             standard error {:.1} %)",
            100.0 * worst,
            100.0 / (2.0 * (mc.runs as f64 - 1.0)).sqrt()
        );
    }
    say!("  wrote {} in {}", files.join(", "), a.out.display());
    Ok(())
}
