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
