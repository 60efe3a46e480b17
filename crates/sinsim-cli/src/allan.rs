//! `sinsim allan FILE --out DIR`: overlapping Allan deviation of all six channels, the fitted noise terms,
//! `allan.csv`, `allan.json` and the log-log figure `allan.png`.

use crate::Failure;
use sinsim::io::imu_file::{self, ImuFileFormat, ImuReader};
use sinsim::records::ImuIncrement;
use sinsim::report::allan::{channel_json, write_allan, CHANNELS, ROUNDING_NOTE};
use sinsim::report::files::StagedDir;
use std::fs::File;
use std::io::BufReader;
use std::path::Path;

/// What `--format` of `nav`, `imu` and `allan` says about an IMU file.
pub const FORMAT_HELP: &str = "csv (sinsim's), psins ([wm, vm, t] text), psins-log (the .imu count log), \
kfgins; detected from the content when absent. Older spellings: `own` = csv, `auto` = absent; `psins` \
on a count log reads it as psins-log (with a note).";

/// Opens an IMU file for streaming in the format `--format` names, or the detected one.
pub fn open_imu(path: &Path, format: Option<&str>) -> Result<ImuReader<BufReader<File>>, Failure> {
    let input = |e: sinsim::io::ReadError| Failure::Input(e.to_string());
    let asked = match format {
        None | Some("auto") => None,
        Some(f) => Some(
            ImuFileFormat::parse(f, false).map_err(|m| Failure::Input(format!("--format: {m}")))?,
        ),
    };
    if asked == Some(ImuFileFormat::Psins) {
        // `psins` meant the count log in `imu` and `allan` before the formats were unified.
        let detected = imu_file::open(path, None).ok().map(|r| r.format());
        if detected == Some(ImuFileFormat::PsinsLog) {
            eprintln!(
                "note: {} is a PSINS count log; `--format psins` now means the [wm, vm, t] text, so it \
                 is read as `--format psins-log`",
                path.display()
            );
            return imu_file::open(path, Some(ImuFileFormat::PsinsLog)).map_err(input);
        }
    }
    imu_file::open(path, asked).map_err(input)
}

/// Reads a whole increment file (the Allan deviation needs every sample at once).
pub fn read_increments(path: &Path, format: Option<&str>) -> Result<Vec<ImuIncrement>, Failure> {
    open_imu(path, format)?
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| Failure::Input(e.to_string()))
}

pub fn allan(path: &Path, out: &Path, format: Option<&str>) -> Result<(), Failure> {
    let samples = read_increments(path, format)?;
    let name = path.display().to_string();
    let r = write_allan(&samples, &name, StagedDir::create(out)?, true)?;
    let (n, tau0, taus, fits, rounding) = (r.samples, r.tau0, &r.taus, &r.fits, r.rounding);
    say!(
        "{}: {n} samples at {:.6} s ({:.1} s), {} cluster times from {:.4} s to {:.1} s",
        path.display(),
        tau0,
        n as f64 * tau0,
        taus.len(),
        taus[0],
        taus[taus.len() - 1]
    );
    say!(
        "{:8} {:>14} {:>16} {:>14} {:>10} {:>16}",
        "channel",
        "ARW/VRW",
        "noise density",
        "bias instab.",
        "at τ [s]",
        "rate rand. walk"
    );
    let fmt = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.4e}"));
    for c in 0..6 {
        let j = channel_json(&fits[c], c < 3, None);
        say!(
            "{:8} {:>14} {:>16} {:>14} {:>10} {:>16}",
            CHANNELS[c],
            fmt(j.random_walk_of_increments),
            fmt(j.noise_density),
            fmt(j.bias_instability),
            j.bias_instability_tau_s
                .map_or("—".into(), |t| format!("{t:.3}")),
            fmt(j.rate_random_walk)
        );
    }
    say!("  gyros: ARW °/√h, density °/h/√Hz, B °/h, K °/h/√h; accels: VRW m/s/√h, density µg/√Hz, B µg, K µg/√s");
    say!("  —: not identifiable (no region of the slope it needs; for B, a minimum inside the τ range)");
    for c in (0..6).filter(|c| rounding[*c]) {
        say!("  {}: not identifiable: {ROUNDING_NOTE}", CHANNELS[c]);
    }
    say!("  wrote {} in {}", r.files.join(", "), out.display());
    Ok(())
}
