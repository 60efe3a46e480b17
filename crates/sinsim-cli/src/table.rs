//! The navigation-error table that `run` and `nav` print: the errors at chosen times and at the end, one
//! row per quantity (the paper's Table 2 layout), in one notation.

use crate::Failure;
use sinsim::nav::NavConfig;
use sinsim::records::NavError;
use sinsim::sim::TABLE_ROWS;
use sinsim::Named;

/// The algorithm in words: "2 sub-samples per update (multi), exact velocity rotation".
pub fn algorithm(c: &NavConfig) -> String {
    let n = c.subsamples;
    format!(
        "{n} sub-sample{} per update ({}), {} velocity rotation",
        if n == 1 { "" } else { "s" },
        c.variant.name(),
        c.velocity_rotation.name()
    )
}

/// Prints the errors `at` the chosen times and `last` (at the end), with times counted from `t0`.
pub fn print_errors(
    algorithm: &str,
    at: &[NavError],
    last: &NavError,
    t0: f64,
) -> Result<(), Failure> {
    let mut cols: Vec<&NavError> = at.iter().collect();
    cols.push(last);
    let time = |t: f64| {
        let r = ((t - t0) * 1e9).round() / 1e9;
        format!("{r} s")
    };
    let head: Vec<String> = at
        .iter()
        .map(|e| format!("{:>12}", time(e.t)))
        .chain(std::iter::once(format!(
            "{:>14}",
            format!("end {}", time(last.t))
        )))
        .collect();
    say!("  navigation error (nav − truth), {algorithm}:");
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

/// Prints what the GNSS/INS filter (and smoother) achieved: RMS errors with GNSS and in outages, and
/// each outage's largest horizontal drift beside the filter's 3σ at its end.
pub fn print_fusion(f: &sinsim::report::FusionResult) -> Result<(), Failure> {
    let s = &f.stats;
    say!(
        "  GNSS/INS: {} fixes used, {} rejected by the innovation gate{}",
        s.used,
        s.rejected,
        if s.nis_dof > 0 {
            format!(
                ", mean NIS per degree of freedom {:.3}",
                s.nis_sum / s.nis_dof as f64
            )
        } else {
            String::new()
        }
    );
    let rms = |name: &str, t: &sinsim::sim::FusionTally| -> Result<(), Failure> {
        for (label, r) in [
            ("with GNSS", t.with_gnss.rms()),
            ("in outages", t.in_outages.rms()),
        ] {
            if let Some(r) = r {
                say!(
                    "  {name:<9} RMS {label:<11} horizontal {:.3e} m, vertical {:.3e} m, velocity {:.3e} m/s, \
                     yaw {:.3e}°",
                    r.horizontal_m,
                    r.vertical_m,
                    (r.velocity_mps.iter().map(|v| v * v).sum::<f64>()).sqrt(),
                    r.attitude[2].to_degrees()
                );
            }
        }
        Ok(())
    };
    rms("filter", &f.filter)?;
    if let Some(sm) = &f.smoother {
        rms("smoother", sm)?;
    }
    for (i, d) in f.filter.drifts.iter().enumerate() {
        let smoothed = f
            .smoother
            .as_ref()
            .and_then(|s| s.drifts.get(i))
            .map(|s| format!(", smoother {:.3} m", s.max_horizontal_m))
            .unwrap_or_default();
        say!(
            "  outage {}–{} s: largest horizontal drift {:.3} m (filter 3σ at its end {:.3} m){smoothed}",
            d.start_s,
            d.end_s,
            d.max_horizontal_m,
            3.0 * d.end_sigma_horizontal_m
        );
    }
    Ok(())
}
