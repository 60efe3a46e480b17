//! `sinsim fuse`: the GNSS/INS filter and smoother on files — any supported IMU file, a GNSS fix file
//! (sinsim's gnss.csv, KF-GINS positions, NaveGo's gnss.csv), optionally a reference — with the outputs
//! of a simulated run.

use crate::nav::{numbers, parse_init};
use crate::Failure;
use sinsim::io::gnss_file::{self, SigmaOverride};
use sinsim::io::imu_file::{self, ImuFileFormat};
use sinsim::io::{navego, reference, ReadError};
use sinsim::records::{ImuIncrement, NavState, TruthState};
use sinsim::report::{write_fuse, FuseInputs};
use sinsim::scenario::Scenario;
use std::path::PathBuf;

/// The options of `sinsim fuse`.
#[derive(clap::Args)]
pub struct FuseArgs {
    /// The IMU file.
    #[arg(long)]
    pub imu: PathBuf,
    /// Its format: csv, psins, psins-log, kfgins (detected when absent), or navego (NaveGo's CSV of
    /// specific force and rate, forward-right-down).
    #[arg(long)]
    pub format: Option<String>,
    /// The GNSS fix file: sinsim's gnss.csv, KF-GINS positions (t lat lon h σN σE σU) or NaveGo's gnss.csv.
    #[arg(long)]
    pub gnss: PathBuf,
    /// Position σ of the fixes E,N,U [m] (one number: all axes), replacing the file's (needed when it has
    /// none).
    #[arg(long, allow_hyphen_values = true)]
    pub gnss_sigma: Option<String>,
    /// Velocity σ E,N,U [m/s]: use the file's velocities with this σ (without it they are not used).
    #[arg(long, allow_hyphen_values = true)]
    pub gnss_velocity_sigma: Option<String>,
    /// Initial state lat,lon,h,vE,vN,vU,pitch,roll,yaw (deg, m, m/s ENU, deg; yaw counter-clockwise from
    /// north) at the start of the first IMU interval. Default: the reference's first row.
    #[arg(long, allow_hyphen_values = true)]
    pub init: Option<String>,
    /// A reference to compare with (sinsim truth.csv, a PSINS avp CSV, a NED CSV such as NaveGo's
    /// ref.csv): writes fused_errors.csv.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// A TOML file with the filter's settings: [imu] (the sensor model: preset and keys), [nav], [gnss]
    /// (lever_arm_m, latency_s), [fusion], [output]. A whole scenario file serves too. Default: the
    /// tactical preset's sensor model and the default filter.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Output directory.
    #[arg(long, short, default_value = "fuse")]
    pub out: PathBuf,
    /// Do not draw fusion.png/.svg (the filter's errors and 3σ against the reference).
    #[arg(long)]
    pub no_plots: bool,
}

/// The settings file (`--model`): its tables checked as a scenario's, what a scenario needs besides
/// filled in by the library; without one, the tactical preset's sensor model.
fn model(path: Option<&std::path::Path>) -> Result<Scenario, Failure> {
    let (text, origin) = match path {
        None => (
            "[imu]\npreset = \"tactical\"\n".to_string(),
            "<default fusion model>".to_string(),
        ),
        Some(p) => (
            std::fs::read_to_string(p)
                .map_err(|e| Failure::Input(format!("--model {}: {e}", p.display())))?,
            p.display().to_string(),
        ),
    };
    Ok(Scenario::settings_from_toml_str(&text, &origin)?)
}

fn triple(flag: &str, s: &str) -> Result<[f64; 3], Failure> {
    let v = if s.contains(',') {
        numbers(flag, s, &["E", "N", "U"])?
    } else {
        let x = numbers(flag, s, &["σ"])?[0];
        vec![x; 3]
    };
    if let Some(x) = v.iter().find(|x| !(**x > 0.0 && **x <= 1e4)) {
        return Err(Failure::Input(format!(
            "{flag}: σ {x} out of range; allowed: 0 < σ <= 10000"
        )));
    }
    Ok([v[0], v[1], v[2]])
}

use sinsim::report::Stream;

/// `sinsim fuse`.
pub fn fuse(a: &FuseArgs) -> Result<(), Failure> {
    let input = |e: ReadError| Failure::Input(e.to_string());
    let model = model(a.model.as_deref())?;
    let sigma = SigmaOverride {
        position: a
            .gnss_sigma
            .as_deref()
            .map(|s| triple("--gnss-sigma", s))
            .transpose()?,
        velocity: a
            .gnss_velocity_sigma
            .as_deref()
            .map(|s| triple("--gnss-velocity-sigma", s))
            .transpose()?,
    };
    let fixes = gnss_file::read(&a.gnss, sigma).map_err(input)?;
    // The IMU stream and the start of its first interval.
    let (imu, format, t_first): (Stream<ImuIncrement>, String, f64) =
        if a.format.as_deref() == Some("navego") {
            let mut r = navego::open(&a.imu).map_err(input)?;
            let t0 = r.start_time().map_err(input)?;
            (Box::new(r), "navego".into(), t0)
        } else {
            let f = a
                .format
                .as_deref()
                .map(|f| {
                    ImuFileFormat::parse(f, false)
                        .map_err(|m| Failure::Input(format!("--format: {m}, navego")))
                })
                .transpose()?;
            let mut r = imu_file::open(&a.imu, f).map_err(input)?.peekable();
            let t0 = match r.peek() {
                Some(Ok(s)) => s.t - s.dt,
                Some(Err(e)) => return Err(input(e.clone())),
                None => return Err(Failure::Input(format!("{}: no samples", a.imu.display()))),
            };
            let name = "detected or given".to_string();
            (Box::new(r), name, t0)
        };
    let mut truth: Option<(Stream<TruthState>, String)> = match &a.truth {
        None => None,
        Some(p) => Some((
            Box::new(reference::open(p).map_err(input)?),
            p.display().to_string(),
        )),
    };
    let start = match &a.init {
        Some(init) => NavState::from_truth(&parse_init(init, t_first)?),
        None => {
            let Some((t, name)) = truth.take() else {
                return Err(Failure::Input(
                    "give the initial state with --init lat,lon,h,vE,vN,vU,pitch,roll,yaw or a reference with \
                     --truth"
                        .into(),
                ));
            };
            let mut t = t.peekable();
            let first = loop {
                match t.peek() {
                    None => {
                        return Err(Failure::Input(format!(
                            "{name}: no row at or after the IMU's start ({t_first} s)"
                        )))
                    }
                    Some(Err(e)) => return Err(input(e.clone())),
                    Some(Ok(s)) if s.t < t_first - 1e-6 => {
                        t.next();
                    }
                    Some(Ok(s)) => break *s,
                }
            };
            if (first.t - t_first).abs() > 1e-6 {
                return Err(Failure::Input(format!(
                    "{name}: its first row at or after the IMU's start is at {} s, not at the start of the \
                     first IMU interval ({t_first} s); give --init",
                    first.t
                )));
            }
            truth = Some((Box::new(t), name));
            NavState::from_truth(&first)
        }
    };
    let interrupt = crate::interrupt::Interrupt::install();
    let gnss_name = a.gnss.display().to_string();
    let fixes_in_file = fixes.len();
    let r = match write_fuse(
        FuseInputs {
            imu,
            imu_file: (a.imu.display().to_string(), format),
            fixes,
            gnss_file: gnss_name,
            truth,
            start,
            model,
            figures: !a.no_plots,
        },
        &a.out,
        &mut |_| !interrupt.pending(),
    ) {
        Ok(r) => r,
        Err(e) => return Err(interrupt.failure().unwrap_or_else(|| e.into())),
    };
    say!(
        "{}: {} updates; {} of {fixes_in_file} fixes in the IMU's span, {} used, {} rejected by the gate",
        a.imu.display(),
        r.updates,
        r.fixes_in_span,
        r.stats.used,
        r.stats.rejected
    );
    if let Some((f, s)) = &r.rms {
        let line = |name: &str, x: &sinsim::sim::Rms| {
            format!(
                "  {name:<9} RMS against the reference: horizontal {:.3e} m, vertical {:.3e} m, velocity {:.3e} m/s, \
                 pitch/roll/yaw {:.3e}/{:.3e}/{:.3e}°",
                x.horizontal_m,
                x.vertical_m,
                x.velocity_mps.iter().map(|v| v * v).sum::<f64>().sqrt(),
                x.attitude[0].to_degrees(),
                x.attitude[1].to_degrees(),
                x.attitude[2].to_degrees()
            )
        };
        say!("{}", line("filter", f));
        if let Some(s) = s {
            say!("{}", line("smoother", s));
        }
    }
    say!("  wrote {} in {}", r.files.join(", "), r.dir.display());
    Ok(())
}
