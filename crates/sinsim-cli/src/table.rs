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

/// A time after the start for a column head: to the millisecond, without trailing zeros ("10.05 s").
fn time_label(t: f64, t0: f64) -> String {
    let r = ((t - t0) * 1e3).round() / 1e3;
    format!("{} s", r + 0.0)
}

/// Prints the errors `at` the chosen times and `last` (at the end), with times counted from `t0`: one
/// column per time, the end's last (a time that is the end is not printed twice).
pub fn print_errors(
    algorithm: &str,
    at: &[NavError],
    last: &NavError,
    t0: f64,
) -> Result<(), Failure> {
    let mut cols: Vec<(String, &NavError)> = at
        .iter()
        .filter(|e| (e.t - last.t).abs() > 1e-9)
        .map(|e| (time_label(e.t, t0), e))
        .collect();
    cols.push((format!("end {}", time_label(last.t, t0)), last));
    // Each column as wide as its head or a number, with two spaces between.
    let width = |head: &str| head.chars().count().max(10) + 2;
    say!("  navigation error (nav − truth), {algorithm}:");
    let head: String = cols
        .iter()
        .map(|(h, _)| format!("{h:>w$}", w = width(h)))
        .collect();
    say!("  {:<30}{head}", "time after the start");
    for (label, f) in TABLE_ROWS {
        let cells: String = cols
            .iter()
            .map(|(h, e)| format!("{:>w$.3e}", f(e), w = width(h)))
            .collect();
        say!("  {label:<30}{cells}");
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
