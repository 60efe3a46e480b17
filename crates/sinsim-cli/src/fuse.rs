//! `sinsim fuse`: the GNSS/INS filter and smoother on files — any supported IMU file, a GNSS fix file
//! (sinsim's gnss.csv, KF-GINS positions, NaveGo's gnss.csv), optionally a reference — with the outputs
//! of a simulated run.

use crate::gnss_input::GnssOptions;
use crate::imu_input::ImuOptions;
use crate::nav::parse_init;
use crate::Failure;
use sinsim::align::InMotionSettings;
use sinsim::gnss::{GnssPreset, GnssSettings};
use sinsim::io::{reference, ReadError};
use sinsim::names::{shown_number, Named};
use sinsim::records::NavState;
use sinsim::report::{write_fuse, FuseInputs, FuseStart, ImuFileInfo, Reference};
use sinsim::scenario::Scenario;
use std::path::PathBuf;

/// The options of `sinsim fuse`.
#[derive(clap::Args)]
pub struct FuseArgs {
    /// The IMU file.
    #[arg(long)]
    pub imu: PathBuf,
    #[command(flatten)]
    pub input: ImuOptions,
    /// The GNSS fix file: a CSV with a header naming its columns (sinsim's gnss.csv, NaveGo's gnss.csv,
    /// t_s,lat_deg,lon_deg,h_m logs) or KF-GINS positions (t lat lon h σN σE σU).
    #[arg(long)]
    pub gnss: PathBuf,
    #[command(flatten)]
    pub fixes: GnssOptions,
    /// The antenna's position right,forward,up of the IMU [m], replacing the --model's `[gnss]
    /// lever_arm_m` (`sinsim diagnose` measures it).
    #[arg(long, allow_hyphen_values = true)]
    pub lever_arm_m: Option<String>,
    /// GNSS outages start,end[,start,end…] [s]: the fixes inside are not used (besides the --model's
    /// `[gnss] outages`).
    #[arg(long, allow_hyphen_values = true)]
    pub gnss_outages: Option<String>,
    /// Initial state lat,lon,h,vE,vN,vU,pitch,roll,yaw (deg, m, m/s ENU, deg; yaw counter-clockwise from
    /// north) at the start of the first IMU interval. Default: the reference at the first IMU sample
    /// inside its span; without a reference, an in-motion alignment (--align gnss).
    #[arg(long, allow_hyphen_values = true)]
    pub init: Option<String>,
    /// Start from an alignment: gnss (in motion, the heading from the fixes' track, then the filter over
    /// --align-window-s; navigation starts at its end).
    #[arg(long, value_parser = ["gnss"])]
    pub align: Option<String>,
    /// The in-motion alignment's window after the track shows the vehicle moving [s].
    #[arg(long, default_value_t = 60.0)]
    pub align_window_s: f64,
    /// The speed from which the track gives the heading [m/s].
    #[arg(long, default_value_t = 0.3)]
    pub align_min_speed_mps: f64,
    /// A reference to compare with (a CSV whose header names its columns: sinsim truth.csv, a PSINS avp
    /// CSV, a NED CSV such as NaveGo's ref.csv; or KF-GINS .nav): it is interpolated to every stored
    /// row inside its span, and fused_errors.csv written.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Biases to remove (the filter estimates what is left) and the IMU's mounting.
    #[command(flatten)]
    pub corrections: crate::imu_input::Corrections,
    /// A TOML file with the filter's settings: [imu] (the sensor model: preset and keys), [nav], [gnss]
    /// (lever_arm_m, latency_s, outages), [fusion], [output]. A whole scenario file serves too. Default:
    /// the tactical preset's sensor model and the default filter.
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
        Some(p) => (crate::read_settings(p, "--model")?, p.display().to_string()),
    };
    Ok(Scenario::settings_from_toml_str(&text, &origin)?)
}

/// `--gnss-outages start,end[,start,end…]`, checked: pairs of finite times, each starting before it
/// ends, in order without overlap.
pub(crate) fn outages(s: &str) -> Result<Vec<[f64; 2]>, Failure> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| {
            Failure::Input(format!(
                "--gnss-outages {s}: allowed: comma-separated finite times start,end[,start,end…] [s]"
            ))
        })?;
    if v.is_empty() || !v.len().is_multiple_of(2) {
        return Err(Failure::Input(format!(
            "--gnss-outages {s}: {} numbers; allowed: pairs start,end[,start,end…] [s]",
            v.len()
        )));
    }
    let w: Vec<[f64; 2]> = v.chunks(2).map(|c| [c[0], c[1]]).collect();
    for (i, [a, b]) in w.iter().enumerate() {
        if a >= b {
            return Err(Failure::Input(format!(
                "--gnss-outages: outage {} = [{a}, {b}] ends before it starts; allowed: start < end",
                i + 1
            )));
        }
        if i > 0 && *a < w[i - 1][1] {
            return Err(Failure::Input(format!(
                "--gnss-outages: outage {} = [{a}, {b}] starts before outage {} ends ({} s); allowed: in \
                 order, without overlap",
                i + 1,
                i,
                w[i - 1][1]
            )));
        }
    }
    Ok(w)
}

/// `sinsim fuse`.
pub fn fuse(a: &FuseArgs) -> Result<(), Failure> {
    let input = |e: ReadError| Failure::Input(e.to_string());
    let model = model(a.model.as_deref())?;
    let extra_outages = a
        .gnss_outages
        .as_deref()
        .map(outages)
        .transpose()?
        .unwrap_or_default();
    if !(a.align_window_s.is_finite() && (1.0..=3600.0).contains(&a.align_window_s)) {
        return Err(Failure::Input(format!(
            "--align-window-s {}: allowed: 1 to 3600 s",
            a.align_window_s
        )));
    }
    if !(a.align_min_speed_mps.is_finite()
        && a.align_min_speed_mps > 0.0
        && a.align_min_speed_mps <= 100.0)
    {
        return Err(Failure::Input(format!(
            "--align-min-speed-mps {}: allowed: 0 < speed <= 100 m/s",
            a.align_min_speed_mps
        )));
    }
    if a.init.is_some() && a.align.is_some() {
        return Err(Failure::Input(
            "--init and --align both give the start; give one".into(),
        ));
    }
    let mount = a.corrections.mount()?;
    let (gyro_bias, accel_bias) = a.corrections.biases()?;
    let fixes = a.fixes.read(&a.gnss)?;
    let mut model = model;
    if let Some(l) = a.lever_arm_m.as_deref() {
        let l = crate::imu_input::vector("--lever-arm-m", l, 100.0, "m")?;
        model
            .gnss
            .get_or_insert_with(|| GnssSettings::preset(GnssPreset::Ideal, 1.0))
            .lever_arm_m = l;
    }
    let reader = a.input.open(&a.imu)?;
    let format = reader.format();
    let axes = a.input.axes()?.unwrap_or(format.default_axes());
    let truth = match &a.truth {
        None => None,
        Some(p) => {
            let r = reference::open(p).map_err(input)?;
            Some(Reference {
                parts: r.parts(),
                rows: Box::new(r),
                name: p.display().to_string(),
            })
        }
    };
    let align_settings = InMotionSettings {
        min_speed_mps: a.align_min_speed_mps,
        window_s: Some(a.align_window_s),
        ..InMotionSettings::default()
    };
    let start = match (&a.init, &a.align, &truth) {
        (Some(init), _, _) => {
            // At the start of the first IMU interval: peek at it through a second reader.
            let mut first = a.input.open(&a.imu)?;
            let t_first = match first.next() {
                Some(Ok(s)) => s.t - s.dt,
                Some(Err(e)) => return Err(input(e)),
                None => return Err(Failure::Input(format!("{}: no samples", a.imu.display()))),
            };
            FuseStart::State(NavState::from_truth(&parse_init(init, t_first)?))
        }
        (None, Some(_), _) => FuseStart::Align(align_settings),
        (None, None, Some(_)) => FuseStart::Reference,
        (None, None, None) => {
            eprintln!(
                "note: no --init and no --truth: starting from an in-motion alignment on the fixes \
                 (--align gnss)"
            );
            FuseStart::Align(align_settings)
        }
    };
    let interrupt = crate::interrupt::Interrupt::install();
    let gnss_name = a.gnss.display().to_string();
    let fixes_in_file = fixes.len();
    let r = match write_fuse(
        FuseInputs {
            imu: Box::new(reader),
            imu_file: ImuFileInfo {
                name: a.imu.display().to_string(),
                format: format.name().to_string(),
                axes: axes.to_string(),
                time_offset_s: a.input.time_offset()?,
            },
            fixes,
            gnss_file: gnss_name,
            outages: extra_outages,
            truth,
            start,
            mount,
            remove_bias: (gyro_bias, accel_bias),
            model,
            figures: !a.no_plots,
        },
        &a.out,
        &mut |_| !interrupt.pending(),
    ) {
        Ok(r) => r,
        Err(e) => return Err(interrupt.failure().unwrap_or_else(|| e.into())),
    };
    for n in &r.notes {
        eprintln!("note: {n}");
    }
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    say!(
        "{} ({}, axes {axes}): {} updates from {} s; {} of {fixes_in_file} fixes in the IMU's span, {} in \
         outages, {} used, {} rejected by the gate",
        a.imu.display(),
        format.name(),
        r.updates,
        shown_number(r.start.0),
        r.fixes_in_span,
        r.fixes_in_outages,
        r.stats.used,
        r.stats.rejected
    );
    if a.truth.is_some() {
        say!(
            "  compared with the reference at {} stored rows (the filter){}",
            r.compared.0,
            if r.compared.1 > 0 {
                format!(", {} (the smoother)", r.compared.1)
            } else {
                String::new()
            }
        );
    }
    if let Some((f, s)) = &r.rms {
        let line = |name: &str, x: &sinsim::sim::Rms| {
            let mut l = format!(
                "  {name:<9} RMS against the reference: horizontal {:.3} m, vertical {:.3} m",
                x.horizontal_m, x.vertical_m
            );
            if r.compared.0 > 0 && a.truth.is_some() {
                l += &format!(
                    ", velocity {:.3} m/s, pitch/roll/yaw {:.3}/{:.3}/{:.3}°",
                    x.velocity_mps.iter().map(|v| v * v).sum::<f64>().sqrt(),
                    x.attitude[0].to_degrees(),
                    x.attitude[1].to_degrees(),
                    x.attitude[2].to_degrees()
                );
            }
            l
        };
        say!("{}", line("filter", f));
        if let Some(s) = s {
            say!("{}", line("smoother", s));
        }
    }
    for d in &r.drifts {
        say!(
            "  outage {}–{} s: horizontal error up to {:.3} m, {:.3} m at its end (3σ {:.3} m)",
            shown_number(d.start_s),
            shown_number(d.end_s),
            d.max_horizontal_m,
            d.end_horizontal_m,
            3.0 * d.end_sigma_horizontal_m
        );
    }
    say!("  wrote {} in {}", r.files.join(", "), r.dir.display());
    Ok(())
}
