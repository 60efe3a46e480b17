//! `sinsim diagnose`: what a real data set does not document — the IMU's axes on the vehicle, its
//! mounting rotation and clock offset, the GNSS clock offset and lever arm — measured against a
//! reference, with the flags that apply them.

use crate::imu_input::{warn_gaps, ImuOptions};
use crate::Failure;
use sinsim::analysis::diagnose::{diagnose_gnss, diagnose_imu, DiagnoseSettings};
use sinsim::io::gnss_file::{self, SigmaOverride};
use sinsim::io::reference;
use sinsim::names::Named;
use sinsim::report::diagnose::{flags, write_diagnose, DiagnoseInputs};
use std::path::PathBuf;

/// The options of `sinsim diagnose`.
#[derive(clap::Args)]
pub struct DiagnoseArgs {
    /// The IMU file.
    #[arg(long)]
    pub imu: PathBuf,
    #[command(flatten)]
    pub input: ImuOptions,
    /// The reference: a trajectory with velocity and attitude (a CSV whose header names its columns,
    /// or KF-GINS .nav) of the vehicle the IMU rode on.
    #[arg(long, alias = "truth")]
    pub reference: PathBuf,
    /// GNSS fixes of the same run: their clock offset and the antenna's lever arm are measured too.
    #[arg(long)]
    pub gnss: Option<PathBuf>,
    /// The largest clock offset sought, either way [s].
    #[arg(long, default_value_t = 60.0)]
    pub max_offset_s: f64,
    /// Output directory (diagnose.json, diagnose.png/.svg).
    #[arg(long, short, default_value = "diagnose")]
    pub out: PathBuf,
    /// Do not draw the figure.
    #[arg(long)]
    pub no_plots: bool,
}

/// `sinsim diagnose`.
pub fn diagnose(a: &DiagnoseArgs) -> Result<(), Failure> {
    if !(a.max_offset_s.is_finite() && a.max_offset_s > 0.0 && a.max_offset_s <= 3600.0) {
        return Err(Failure::Input(format!(
            "--max-offset-s {}: allowed: 0 < s <= 3600",
            a.max_offset_s
        )));
    }
    let input = |e: sinsim::io::ReadError| Failure::Input(e.to_string());
    let settings = DiagnoseSettings {
        max_offset_s: a.max_offset_s,
    };
    let r = reference::open(&a.reference).map_err(input)?;
    let parts = r.parts();
    if !(parts.velocity && parts.attitude) {
        return Err(Failure::Input(format!(
            "{}: diagnose needs a reference with velocity and attitude (the vehicle's rotation is what the \
             gyros are matched to); this one gives {}",
            a.reference.display(),
            if parts.velocity { "no attitude" } else { "positions only" }
        )));
    }
    let rows = r.collect::<Result<Vec<_>, _>>().map_err(input)?;
    let mut reader = a.input.open(&a.imu)?;
    let format = reader.format();
    let read_in = a.input.axes()?.unwrap_or(format.default_axes());
    let samples = reader
        .by_ref()
        .collect::<Result<Vec<_>, _>>()
        .map_err(input)?;
    warn_gaps(&reader.bridged(), &a.imu);
    let imu = diagnose_imu(&samples, read_in, &rows, &settings)
        .map_err(|m| Failure::Input(format!("{}: {m}", a.imu.display())))?;
    let gnss = match &a.gnss {
        None => None,
        Some(g) => {
            // The fixes' σ plays no part here.
            let fixes = gnss_file::read(
                g,
                SigmaOverride {
                    position: Some([1.0; 3]),
                    velocity: None,
                },
            )
            .map_err(input)?;
            Some(
                diagnose_gnss(&fixes, &rows, &settings)
                    .map_err(|m| Failure::Input(format!("{}: {m}", g.display())))?,
            )
        }
    };
    let imu_name = a.imu.display().to_string();
    let reference_name = a.reference.display().to_string();
    let gnss_name = a.gnss.as_ref().map(|g| g.display().to_string());
    let files = write_diagnose(
        &imu,
        gnss.as_ref(),
        &DiagnoseInputs {
            imu_file: (&imu_name, format.name()),
            reference: &reference_name,
            gnss_file: gnss_name.as_deref(),
            figures: !a.no_plots,
        },
        &a.out,
    )?;
    let c = imu.rate_correlation;
    let fc = imu.force_correlation;
    say!(
        "{} ({}) against {}, {} intervals:",
        a.imu.display(),
        format.name(),
        a.reference.display(),
        imu.intervals
    );
    say!(
        "  IMU axes: x {}, y {}, z {} (correlation with the reference, rates {:.3}/{:.3}/{:.3}, specific \
         force {:.3}/{:.3}/{:.3})",
        imu.axes.0[0].name(),
        imu.axes.0[1].name(),
        imu.axes.0[2].name(),
        c[0],
        c[1],
        c[2],
        fc[0],
        fc[1],
        fc[2]
    );
    let m = imu.mounting_rad.map(f64::to_degrees);
    say!(
        "  mounting rotation left after the axes: {:.3}°, {:.3}°, {:.3}° (rotation vector, right/forward/up)",
        m[0],
        m[1],
        m[2]
    );
    let (gb, ab) = (imu.gyro_bias_radps, imu.accel_bias_mps2);
    say!(
        "  biases (after the axes): gyro {:.1}/{:.1}/{:.1} °/h, accelerometer {:.2}/{:.2}/{:.2} mg",
        gb[0].to_degrees() * 3600.0,
        gb[1].to_degrees() * 3600.0,
        gb[2].to_degrees() * 3600.0,
        ab[0] / 9.80665e-3,
        ab[1] / 9.80665e-3,
        ab[2] / 9.80665e-3
    );
    say!(
        "  clock: reference time = IMU time + {:.4} s (σ {:.4} s); heading-change residual {:.3}° RMS per \
         interval",
        imu.time_offset_s,
        imu.time_offset_sigma_s,
        imu.residual_rms_rad.to_degrees()
    );
    if let Some(g) = &gnss {
        let (l, s, r) = (g.lever_arm_m, g.lever_arm_sigma_m, g.residual_rms_m);
        say!(
            "  GNSS: reference time = fix time + {:.4} s (σ {:.4} s); lever arm right {:.3}, forward {:.3}, up \
             {:.3} m (σ {:.3}/{:.3}/{:.3} m; up includes any height offset between the two); residual RMS \
             E/N/U {:.3}/{:.3}/{:.3} m over {} fixes",
            g.time_offset_s,
            g.time_offset_sigma_s,
            l[0],
            l[1],
            l[2],
            s[0],
            s[1],
            s[2],
            r[0],
            r[1],
            r[2],
            g.fixes
        );
        if g.trade_off > 0.9 {
            say!(
                "  note: the fixes' clock offset and the lever arm trade off (correlation {:.2}): at a steady \
                 speed a lever arm ahead and a clock late put the antenna at the same place; the σ above \
                 hold only with the rest of the model right",
                g.trade_off
            );
        }
    }
    say!("  flags: {}", flags(&imu, gnss.as_ref()));
    say!("  wrote {} in {}", files.join(", "), a.out.display());
    Ok(())
}
