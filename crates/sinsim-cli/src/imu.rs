//! `sinsim imu IDEAL.csv --scenario S.toml --out imu.csv`: apply a scenario's error model to increments
//! from anywhere.

use crate::imu_input::{warn_gaps, ImuOptions};
use crate::{load_scenario, Failure};
use anyhow::Context;
use sinsim::imu::ErrorInjector;
use sinsim::names::Named;
use sinsim::report::files::CsvWriter;
use sinsim::report::rows::{imu_row, IMU_COLUMNS};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

pub fn imu(
    input: &Path,
    scenario: &Path,
    out: &Path,
    seed: Option<u64>,
    options: &ImuOptions,
) -> Result<(), Failure> {
    // Only a regular file is replaced: writing through a link, or over a FIFO or a device (as root
    // `--out /dev/null` would replace the device), is not what the user meant.
    if let Ok(m) = std::fs::symlink_metadata(out) {
        let t = m.file_type();
        if !t.is_file() {
            let kind = if t.is_symlink() {
                "a symbolic link"
            } else if t.is_dir() {
                "a directory"
            } else {
                "a special file (a FIFO, socket or device)"
            };
            return Err(Failure::Input(format!(
                "--out {}: it is {kind}; allowed: a regular file (replaced) or a new name",
                out.display()
            )));
        }
    }
    let scenario = load_scenario(Some(scenario))?;
    let mut reader = options.open(input)?;
    let seed = seed.unwrap_or(scenario.seed);
    let mut inj = ErrorInjector::new(&scenario.imu.errors, seed);
    let tmp = out.with_file_name(format!(
        ".{}.partial",
        out.file_name()
            .map_or("imu.csv".into(), |n| n.to_string_lossy())
    ));
    let mut count = 0u64;
    let interrupt = crate::interrupt::Interrupt::install();
    let result = (|| -> anyhow::Result<()> {
        let f = File::create(&tmp).with_context(|| format!("cannot write {}", tmp.display()))?;
        let mut csv = CsvWriter::new(BufWriter::new(f), &IMU_COLUMNS)?;
        for s in reader.by_ref() {
            if count.is_multiple_of(4096) && interrupt.pending() {
                anyhow::bail!("interrupted");
            }
            let s = s.map_err(|e| Bad(e.to_string()))?;
            csv.row(&imu_row(&inj.apply(&s)))
                .with_context(|| format!("writing {}", out.display()))?;
            count += 1;
        }
        // A signal that came while the last read waited.
        if interrupt.pending() {
            anyhow::bail!("interrupted");
        }
        csv.finish()
            .with_context(|| format!("writing {}", out.display()))?;
        std::fs::rename(&tmp, out).with_context(|| format!("cannot write {}", out.display()))?;
        Ok(())
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        if let Some(f) = interrupt.failure() {
            return Err(f);
        }
        return Err(match e.downcast::<Bad>() {
            Ok(Bad(m)) => Failure::Input(m),
            Err(e) => e.into(),
        });
    }
    warn_gaps(&reader.bridged(), input);
    say!(
        "{}: {} samples with the errors of {} (preset {}, seed {seed}) → {}",
        input.display(),
        count,
        scenario.origin,
        scenario.imu.preset.name(),
        out.display()
    );
    Ok(())
}

/// A bad row of the input, found while writing (exit code 2, not 1).
#[derive(Debug)]
struct Bad(String);

impl std::fmt::Display for Bad {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Bad {}
