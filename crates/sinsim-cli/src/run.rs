//! `sinsim run`: the report layer's [`write_run`] into `--out`, and what it did printed.

use crate::{load_scenario, Failure};
use sinsim::names::Named;
use sinsim::records::NavError;
use sinsim::report::rows::truth_row;
use sinsim::report::{write_run, RunOptions};
use sinsim::scenario::{OutputFormat, Scenario};
use sinsim::sim::TABLE_ROWS;
use std::path::Path;

/// Command-line settings that replace the scenario's own.
#[derive(Debug, Default, Clone, Copy)]
pub struct Overrides {
    /// IMU rate [Hz] (`--rate-hz`).
    pub rate_hz: Option<f64>,
    /// Noise seed (`--seed`).
    pub seed: Option<u64>,
    /// Series file format (`--format`).
    pub format: Option<OutputFormat>,
}

/// `sinsim run`: simulates the scenario and writes its files into `out`.
pub fn run(
    scenario: Option<&Path>,
    out: &Path,
    overrides: Overrides,
    plots: bool,
) -> Result<(), Failure> {
    let mut scenario = load_scenario(scenario)?;
    if let Some(f) = overrides.format {
        scenario.output.format = f;
    }
    let options = RunOptions {
        rate_hz: overrides.rate_hz,
        seed: overrides.seed,
        figures: plots,
    };
    let r = write_run(&scenario, options, out, &mut |_, _| true)?;
    crate::warn_jumps_inside_updates(&r.plan, r.rate_hz, scenario.nav.config.subsamples);
    let last = r.summary.last_truth;
    let fin = truth_row(&last);
    say!(
        "{} ({}): {} segments, {} s, {} samples at {} Hz, {:.3} km travelled",
        scenario.name,
        scenario.origin,
        r.plan.segments.len(),
        last.t,
        r.summary.samples,
        r.rate_hz,
        r.plan.distance() / 1000.0
    );
    say!(
        "  start {:.6}° {:.6}° {:.2} m  →  end {:.6}° {:.6}° {:.2} m, speed {:.3} m/s, yaw {:.3}°",
        scenario.initial.lat_deg,
        scenario.initial.lon_deg,
        scenario.initial.height_m,
        fin[1],
        fin[2],
        fin[3],
        last.vel.norm(),
        fin[9]
    );
    print_table2(&scenario, &r.summary.table.at, &r.summary.table.last)?;
    say!(
        "  IMU errors: preset {}{}, seed {}",
        scenario.imu.preset.name(),
        if scenario.imu.errors.is_ideal() {
            " (no errors: imu.csv = imu_ideal.csv)"
        } else {
            ""
        },
        r.seed
    );
    say!(
        "  wrote {} in {} ({:.2} s)",
        r.files.join(", "),
        r.dir.display(),
        r.wall_s
    );
    Ok(())
}

/// Prints the navigation errors at the output times (the paper's Table 2) and at the end.
fn print_table2(scenario: &Scenario, at: &[NavError], last: &NavError) -> Result<(), Failure> {
    let mut cols: Vec<&NavError> = at.iter().collect();
    cols.push(last);
    let head: Vec<String> = at
        .iter()
        .map(|e| format!("{:>12}", format!("{} s", e.t)))
        .chain(std::iter::once(format!(
            "{:>14}",
            format!("end {} s", last.t)
        )))
        .collect();
    let n = scenario.nav.config.subsamples;
    say!(
        "  navigation error (nav − truth), {n} sub-sample{} per update ({}), {} velocity rotation:",
        if n == 1 { "" } else { "s" },
        sinsim::nav::Variant::of(&scenario.nav.config).name(),
        scenario.nav.config.velocity_rotation.name()
    );
    say!("  {:<24}{}", "time", head.join(""));
    for (label, f) in TABLE_ROWS {
        let cells: Vec<String> = cols
            .iter()
            .enumerate()
            .map(|(i, e)| {
                let w = if i + 1 == cols.len() { 14 } else { 12 };
                format!("{:>w$.3e}", f(e))
            })
            .collect();
        say!("  {label:<24}{}", cells.join(""));
    }
    Ok(())
}
