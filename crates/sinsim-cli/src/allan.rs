//! `sinsim allan FILE --out DIR`: overlapping Allan deviation of all six channels, the fitted noise terms,
//! `allan.csv`, `allan.json` and the log-log figure `allan.png`.

use crate::imu_input::ImuOptions;
use crate::Failure;
use sinsim::report::allan::{channel_json, write_allan, CHANNELS, ROUNDING_NOTE};
use sinsim::report::files::StagedDir;
use std::path::Path;

pub fn allan(path: &Path, out: &Path, input: &ImuOptions) -> Result<(), Failure> {
    let samples = input.read_all(path)?;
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
