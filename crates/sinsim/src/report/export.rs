//! `sinsim gnss`: a scenario's GNSS fixes alone, as sinsim's `gnss.csv` or as KF-GINS's text files (its
//! GNSS positions, the measured IMU increments and the reference), so that other filters can be fed
//! the same simulated data.

use super::files::{StagedDir, TableWriter};
use super::rows::{gnss_columns, gnss_row};
use super::{Context, ReportError, Result};
use crate::io::kfgins;
use crate::names::Named;
use crate::scenario::Scenario;
use crate::sim::{SimError, Simulation};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The file set [`write_gnss`] writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GnssExport {
    /// `gnss.csv` (or `.parquet`, as `[output] format` says).
    #[default]
    Sinsim,
    /// KF-GINS: `gnss.pos`, `imu.txt` (measured increments at the IMU rate) and `truth.nav` (thinned by
    /// `[output]`).
    Kfgins,
}

impl Named for GnssExport {
    const ALL: &'static [(&'static str, Self)] = &[
        ("sinsim", GnssExport::Sinsim),
        ("kfgins", GnssExport::Kfgins),
    ];
}

/// What [`write_gnss`] wrote.
#[derive(Debug, Clone)]
pub struct GnssReport {
    /// Fixes written.
    pub fixes: u64,
    /// Files written, by name.
    pub files: Vec<String>,
    /// Their directory.
    pub dir: PathBuf,
}

/// Simulates `scenario` (with `seed` if given) and writes its GNSS fixes into `out` in the `export`
/// file set; nothing is left behind on failure or when `progress` returns false.
pub fn write_gnss(
    scenario: &Scenario,
    seed: Option<u64>,
    export: GnssExport,
    out: &Path,
    progress: &mut dyn FnMut(u64, u64) -> bool,
) -> Result<GnssReport> {
    let Some(gnss) = &scenario.gnss else {
        return Err(ReportError::Sim(SimError::Scenario(crate::ScenarioError {
            origin: scenario.origin.clone(),
            line: None,
            column: None,
            segment: None,
            message:
                "has no [gnss] table; add one (for example `[gnss] preset = \"rtk\"`) to simulate \
                      a receiver"
                    .into(),
        })));
    };
    // The fixes do not depend on the filter: run without it.
    let mut plain = scenario.clone();
    plain.fusion = None;
    let mut sim = Simulation::new(&plain);
    if let Some(s) = seed {
        sim = sim.seed(s);
    }
    let run = sim.run()?;
    let n = run.sample_count();
    let truth_every = plain.output.every(run.rate_hz());
    let initial = run.initial_truth();
    let mut dir = StagedDir::create(out)?;
    let mut fixes = 0;
    let mut files = Vec::new();
    match export {
        GnssExport::Sinsim => {
            let velocity = gnss.velocity_sigma_mps.is_some();
            let mut w = TableWriter::create(
                &mut dir,
                "gnss",
                plain.output.format,
                &gnss_columns(velocity),
            )?;
            for (k, step) in run.enumerate() {
                let step = step?;
                if let Some(f) = step.fix() {
                    w.row(&gnss_row(f, velocity))?;
                    fixes += 1;
                }
                if (k as u64 + 1).is_multiple_of(4096) && !progress(k as u64 + 1, n) {
                    return Err(ReportError::Cancelled);
                }
            }
            w.finish()?;
            files.push(format!("gnss.{}", plain.output.format.name()));
        }
        GnssExport::Kfgins => {
            let mut pos = dir.file("gnss.pos")?;
            let mut imu = dir.file("imu.txt")?;
            let mut nav = dir.file("truth.nav")?;
            let (pp, ip, np) = (
                dir.path("gnss.pos"),
                dir.path("imu.txt"),
                dir.path("truth.nav"),
            );
            let ctx = |p: &Path| format!("writing {}", p.display());
            nav.write_all(kfgins::line(&kfgins::nav_row(&initial)).as_bytes())
                .with_context(|| ctx(&np))?;
            for (k, step) in run.enumerate() {
                let step = step?;
                imu.write_all(kfgins::line(&kfgins::imu_row(&step.measured)).as_bytes())
                    .with_context(|| ctx(&ip))?;
                if (k as u64 + 1).is_multiple_of(truth_every) {
                    nav.write_all(kfgins::line(&kfgins::nav_row(&step.sample.truth)).as_bytes())
                        .with_context(|| ctx(&np))?;
                }
                if let Some(f) = step.fix() {
                    pos.write_all(kfgins::line(&kfgins::gnss_row(f)).as_bytes())
                        .with_context(|| ctx(&pp))?;
                    fixes += 1;
                }
                if (k as u64 + 1).is_multiple_of(4096) && !progress(k as u64 + 1, n) {
                    return Err(ReportError::Cancelled);
                }
            }
            for (mut f, p) in [(pos, pp), (imu, ip), (nav, np)] {
                f.flush().with_context(|| ctx(&p))?;
            }
            files.extend(["gnss.pos", "imu.txt", "truth.nav"].map(String::from));
        }
    }
    let shown = dir.path("");
    dir.commit()?;
    progress(n, n);
    Ok(GnssReport {
        fixes,
        files,
        dir: shown,
    })
}
