//! The GNSS fix file options `fuse` and `align` share (`--gnss-sigma`, `--gnss-velocity-sigma`,
//! `--gnss-time-offset-s`) and the one way to read fixes with them.

use crate::Failure;
use sinsim::io::gnss_file::{self, SigmaOverride};
use sinsim::records::GnssFix;
use std::path::Path;

/// How to read a fix file.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct GnssOptions {
    /// Position σ of the fixes E,N,U [m] (one number: all axes), replacing the file's (needed when it has
    /// none).
    #[arg(long, allow_hyphen_values = true)]
    pub gnss_sigma: Option<String>,
    /// Velocity σ E,N,U [m/s]: use the file's velocities with this σ (without it they are not used).
    #[arg(long, allow_hyphen_values = true)]
    pub gnss_velocity_sigma: Option<String>,
    /// Seconds to add to every fix time to get the time of the same instant on the IMU's (offset) clock
    /// and the reference's (`sinsim diagnose` measures it).
    #[arg(long, allow_hyphen_values = true)]
    pub gnss_time_offset_s: Option<f64>,
}

/// `E,N,U` or one number of a σ flag, each in (0, 10 000].
pub fn triple(flag: &str, s: &str) -> Result<[f64; 3], Failure> {
    let v = if s.contains(',') {
        crate::nav::numbers(flag, s, &["E", "N", "U"])?
    } else {
        let x = crate::nav::numbers(flag, s, &["σ"])?[0];
        vec![x; 3]
    };
    if let Some(x) = v.iter().find(|x| !(**x > 0.0 && **x <= 1e4)) {
        return Err(Failure::Input(format!(
            "{flag}: σ {x} out of range; allowed: 0 < σ <= 10000"
        )));
    }
    Ok([v[0], v[1], v[2]])
}

impl GnssOptions {
    /// The fixes of `path`, with the σ and the clock the options give.
    pub fn read(&self, path: &Path) -> Result<Vec<GnssFix>, Failure> {
        let sigma = SigmaOverride {
            position: self
                .gnss_sigma
                .as_deref()
                .map(|s| triple("--gnss-sigma", s))
                .transpose()?,
            velocity: self
                .gnss_velocity_sigma
                .as_deref()
                .map(|s| triple("--gnss-velocity-sigma", s))
                .transpose()?,
        };
        let mut fixes = gnss_file::read(path, sigma).map_err(|e| Failure::Input(e.to_string()))?;
        if let Some(dt) = self.gnss_time_offset_s {
            if !(dt.is_finite() && dt.abs() <= 1.3e5) {
                return Err(Failure::Input(format!(
                    "--gnss-time-offset-s {dt}: allowed: a finite number of seconds within ±130000"
                )));
            }
            for f in &mut fixes {
                f.t += dt;
            }
        }
        Ok(fixes)
    }
}
