//! `sinsim align`: initial alignment of an IMU file at a known site (`align.json`, `align.png`).

use crate::nav::numbers;
use crate::Failure;
use sinsim::align::{align, AlignMethod, AlignSettings};
use sinsim::io::imu_file;
use sinsim::names::Named;
use sinsim::records::Geodetic;
use sinsim::report::{write_align, AlignInputs};
use sinsim::scenario::Scenario;
use std::path::PathBuf;

/// The options of `sinsim align`.
#[derive(clap::Args)]
pub struct AlignArgs {
    /// The IMU file (at rest or swaying: a parked vehicle, a moored ship).
    #[arg(long)]
    pub imu: PathBuf,
    #[command(flatten)]
    pub input: crate::imu_input::ImuOptions,
    /// The site lat,lon,h (deg, deg, m); a PSINS log gives it in its header, other files need it.
    #[arg(long, allow_hyphen_values = true)]
    pub at: Option<String>,
    /// GNSS fixes (sinsim's gnss.csv, KF-GINS positions, NaveGo's gnss.csv) of a vehicle that drives
    /// off: in-motion alignment (method gnss), the heading from the track, then the filter.
    #[arg(long)]
    pub gnss: Option<PathBuf>,
    #[command(flatten)]
    pub fixes: crate::gnss_input::GnssOptions,
    /// auto (Kalman when the data allow it, else inertial-frame; gnss with --gnss), analytic, inertial,
    /// kalman or gnss.
    #[arg(long, default_value = "auto")]
    pub method: String,
    /// Use only the first T seconds of the data; in motion (--gnss), the T seconds after the track
    /// shows the vehicle moving (default 60): the attitude is reported at their end, where navigation
    /// would start.
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// How far the IMU moves about its place (sway, heave) [m]: the σ of the fine alignment's
    /// zero-velocity and position measurements.
    #[arg(long, default_value_t = 0.05)]
    pub base_motion_m: f64,
    /// A TOML file whose [imu] is the sensor model (preset and keys) for the σ and the filter. Default:
    /// the navigation preset (a gyro that can sense the Earth's rotation).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Output directory.
    #[arg(long, short, default_value = "align")]
    pub out: PathBuf,
    /// Do not draw align.png/.svg.
    #[arg(long)]
    pub no_plots: bool,
}

/// `sinsim align`.
pub fn run(a: &AlignArgs) -> Result<(), Failure> {
    let method = AlignMethod::from_name(&a.method).ok_or_else(|| {
        Failure::Input(format!(
            "--method {}: not a method; allowed: {}",
            a.method,
            AlignMethod::choices()
        ))
    })?;
    if let Some(d) = a.duration_s {
        if !(d.is_finite() && d > 0.0) {
            return Err(Failure::Input(format!(
                "--duration-s {d}: allowed: a number of seconds > 0"
            )));
        }
    }
    if !(a.base_motion_m.is_finite() && a.base_motion_m > 0.0 && a.base_motion_m <= 100.0) {
        return Err(Failure::Input(format!(
            "--base-motion-m {}: allowed: 0 < m <= 100",
            a.base_motion_m
        )));
    }
    let (model, model_name) = match &a.model {
        None => (
            Scenario::settings_from_toml_str(
                "[imu]\npreset = \"navigation\"\n",
                "<navigation preset>",
            )?,
            "navigation preset".to_string(),
        ),
        Some(p) => {
            let text = crate::read_settings(p, "--model")?;
            (
                Scenario::settings_from_toml_str(&text, &p.display().to_string())?,
                p.display().to_string(),
            )
        }
    };
    if let Some(g) = &a.gnss {
        return in_motion(a, g, method, &model, &model_name);
    }
    if method == AlignMethod::Gnss {
        return Err(Failure::Input(
            "--method gnss aligns a moving vehicle on GNSS fixes: give them with --gnss FILE"
                .into(),
        ));
    }
    let (reader, format_name) = open_imu(a)?;
    let header_site = reader.psins_header().map(|h| h.position);
    let (site, site_from) = match (&a.at, header_site) {
        (Some(at), _) => {
            let v = numbers("--at", at, &["lat", "lon", "h"])?;
            if !(v[0].abs() <= 90.0 && v[1].is_finite() && v[2].abs() <= 1e5) {
                return Err(Failure::Input(format!(
                    "--at {at}: allowed: |lat| <= 90 deg, a finite longitude, |h| <= 100000 m"
                )));
            }
            (
                Geodetic::new(v[0].to_radians(), v[1].to_radians(), v[2]),
                "--at".to_string(),
            )
        }
        (None, Some(p)) => (
            Geodetic::new(p[0].to_radians(), p[1].to_radians(), p[2]),
            "the PSINS header".to_string(),
        ),
        (None, None) => {
            return Err(Failure::Input(format!(
            "{}: a {format_name} file does not say where it was recorded; give the site with --at \
                 lat,lon,h",
            a.imu.display()
        )))
        }
    };
    let samples = read_window(reader, a.duration_s, &a.imu)?;
    let settings = AlignSettings {
        method,
        duration_s: a.duration_s,
        base_motion_m: a.base_motion_m,
    };
    let alignment = align(&samples, site, &model.imu.errors, &settings)
        .map_err(|e| Failure::Input(format!("{}: {e}", a.imu.display())))?;
    let inputs = AlignInputs {
        imu_file: (a.imu.display().to_string(), format_name),
        site,
        site_from,
        model: (model.imu.errors.clone(), model_name),
        figures: !a.no_plots,
    };
    let files = write_align(&alignment, &inputs, &a.out)?;
    let r = &alignment.result;
    let [p, ro, y] = r.attitude.to_degrees_wrapped();
    say!(
        "{}: {} alignment on {:.1} s at {:.6}°, {:.6}°: pitch {p:.4}° ± {:.4}°, roll {ro:.4}° ± {:.4}°, \
         yaw {y:.4}° ± {:.4}° at t = {:.2} s",
        a.imu.display(),
        alignment.method.name(),
        alignment.duration_s,
        site.lat.to_degrees(),
        site.lon.to_degrees(),
        r.sigma[0].to_degrees(),
        r.sigma[1].to_degrees(),
        r.sigma[2].to_degrees(),
        r.t
    );
    if !alignment.heading_observable {
        say!(
            "  the gyros' bias is not small beside the Earth rate's horizontal part here: the heading is \
             only as good as its σ"
        );
    }
    say!("  wrote {} in {}", files.join(", "), a.out.display());
    Ok(())
}

/// `sinsim align --gnss`: in-motion alignment on an IMU file and its GNSS fixes.
fn in_motion(
    a: &AlignArgs,
    gnss: &std::path::Path,
    method: AlignMethod,
    model: &Scenario,
    model_name: &str,
) -> Result<(), Failure> {
    use sinsim::align::InMotionSettings;
    use sinsim::fusion::ReceiverModel;
    if !matches!(method, AlignMethod::Auto | AlignMethod::Gnss) {
        return Err(Failure::Input(format!(
            "--gnss aligns in motion (method gnss); --method {} is a static method",
            method.name()
        )));
    }
    let fixes = a.fixes.read(gnss)?;
    let (reader, format_name) = open_imu(a)?;
    // The whole file: the window counts from where the track starts.
    let samples = read_window(reader, None, &a.imu)?;
    let settings = InMotionSettings {
        receiver: model
            .gnss
            .as_ref()
            .map_or(ReceiverModel::white([0.0; 3], 0.0), ReceiverModel::from),
        window_s: Some(a.duration_s.unwrap_or(60.0)),
        ..InMotionSettings::default()
    };
    let alignment = sinsim::align::in_motion(&samples, &fixes, &model.imu.errors, &settings)
        .map_err(|e| Failure::Input(format!("{}: {e}", gnss.display())))?;
    let site = fixes
        .iter()
        .find(|f| f.t >= alignment.history[0].t - 1.0)
        .map_or(fixes[0].position, |f| f.position);
    let inputs = AlignInputs {
        imu_file: (a.imu.display().to_string(), format_name),
        site,
        site_from: format!("{} (the fix where the filter started)", gnss.display()),
        model: (model.imu.errors.clone(), model_name.to_string()),
        figures: !a.no_plots,
    };
    let files = write_align(&alignment, &inputs, &a.out)?;
    let r = &alignment.result;
    let [p, ro, y] = r.attitude.to_degrees_wrapped();
    say!(
        "{}: in-motion alignment from t = {:.2} s (the track at {} m/s) to {:.2} s: pitch {p:.4}° ± {:.4}°, \
         roll {ro:.4}° ± {:.4}°, yaw {y:.4}° ± {:.4}°",
        a.imu.display(),
        alignment.history[0].t,
        settings.min_speed_mps,
        r.t,
        r.sigma[0].to_degrees(),
        r.sigma[1].to_degrees(),
        r.sigma[2].to_degrees(),
    );
    say!("  wrote {} in {}", files.join(", "), a.out.display());
    Ok(())
}

/// Opens `--imu` as the IMU options say; also names the format.
fn open_imu(
    a: &AlignArgs,
) -> Result<
    (
        imu_file::ImuReader<std::io::BufReader<std::fs::File>>,
        String,
    ),
    Failure,
> {
    let reader = a.input.open(&a.imu)?;
    let name = reader.format().name().to_string();
    Ok((reader, name))
}

/// The samples of the first `duration_s` of `reader` (all of them without a duration): memory is what
/// the alignment uses.
fn read_window(
    mut reader: imu_file::ImuReader<std::io::BufReader<std::fs::File>>,
    duration_s: Option<f64>,
    path: &std::path::Path,
) -> Result<Vec<sinsim::records::ImuIncrement>, Failure> {
    let mut samples = Vec::new();
    let mut t0 = None;
    for s in reader.by_ref() {
        let s = s.map_err(|e| Failure::Input(e.to_string()))?;
        let start = *t0.get_or_insert(s.t - s.dt);
        // Half a sample of slack: a clock a hair short of 1/rate still gives the whole window.
        if duration_s.is_some_and(|d| s.t - start > d + 0.5 * s.dt) {
            break;
        }
        samples.push(s);
    }
    crate::imu_input::warn_gaps(&reader.bridged(), path);
    Ok(samples)
}

/// The state an `align.json` gives navigation to start from: its attitude at its `t_s`, at its site at
/// rest, or (in motion) at the aligning filter's position and velocity there.
pub fn start_from_json(path: &std::path::Path) -> Result<sinsim::records::TruthState, Failure> {
    use sinsim::attitude::Euler;
    use sinsim::frames::NavVec;
    let bad = |m: &str| Failure::Input(format!("--init-from {}: {m}", path.display()));
    let text = sinsim::io::read_text(path, 1 << 20)
        .map_err(|e| Failure::Input(format!("--init-from {e}")))?;
    let j: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(&format!("not JSON: {e}")))?;
    let num = |v: &serde_json::Value, k: &str| -> Result<f64, Failure> {
        v[k].as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
            bad(&format!(
                "no number `{k}` (an align.json of `sinsim align` has it)"
            ))
        })
    };
    let (lat, lon, h, vel) = match j.get("nav").filter(|n| !n.is_null()) {
        Some(n) => (
            num(n, "lat_deg")?,
            num(n, "lon_deg")?,
            num(n, "h_m")?,
            NavVec::new(num(n, "vE_mps")?, num(n, "vN_mps")?, num(n, "vU_mps")?),
        ),
        None => (
            num(&j, "lat_deg")?,
            num(&j, "lon_deg")?,
            num(&j, "h_m")?,
            NavVec::zeros(),
        ),
    };
    if lat.abs() >= 90.0 {
        return Err(bad(&format!("latitude {lat}° out of range")));
    }
    Ok(sinsim::records::TruthState {
        t: num(&j, "t_s")?,
        lat: lat.to_radians(),
        lon: lon.to_radians(),
        height: h,
        vel,
        attitude: Euler::from_degrees(
            num(&j, "pitch_deg")?,
            num(&j, "roll_deg")?,
            num(&j, "yaw_deg")?,
        ),
    })
}

/// A static alignment of `window` (the first samples of a file) at `site` [deg, deg, m] by `method`,
/// as the start of navigation: at rest at the site, the aligned attitude at the window's end; and the
/// line that says so.
pub fn static_start(
    window: &[sinsim::records::ImuIncrement],
    site: [f64; 3],
    method: &str,
    duration_s: f64,
    model: Option<&std::path::Path>,
) -> Result<(sinsim::records::TruthState, String), Failure> {
    use sinsim::frames::NavVec;
    let method = AlignMethod::from_name(method)
        .filter(|m| *m != AlignMethod::Gnss)
        .ok_or_else(|| {
            Failure::Input(format!(
                "--align {method}: allowed: auto, analytic, inertial, kalman (in motion, align with `sinsim \
                 align --gnss` and start from its align.json with --init-from)"
            ))
        })?;
    if !(site[0].abs() < 90.0 && site[1].is_finite() && site[2].abs() <= 1e5) {
        return Err(Failure::Input(format!(
            "--at {},{},{}: allowed: |lat| < 90 deg, a finite longitude, |h| <= 100000 m",
            site[0], site[1], site[2]
        )));
    }
    let model = match model {
        None => Scenario::settings_from_toml_str(
            "[imu]\npreset = \"navigation\"\n",
            "<navigation preset>",
        )?,
        Some(p) => {
            let text = crate::read_settings(p, "--model")?;
            Scenario::settings_from_toml_str(&text, &p.display().to_string())?
        }
    };
    let geo = Geodetic::new(site[0].to_radians(), site[1].to_radians(), site[2]);
    let settings = AlignSettings {
        method,
        duration_s: Some(duration_s),
        base_motion_m: 0.05,
    };
    let a = align(window, geo, &model.imu.errors, &settings)
        .map_err(|e| Failure::Input(format!("--align: {e}")))?;
    let r = a.result;
    let [p, ro, y] = r.attitude.to_degrees_wrapped();
    let line = format!(
        "  aligned ({}) on the first {:.1} s: pitch {p:.4}° ± {:.4}°, roll {ro:.4}° ± {:.4}°, yaw {y:.4}° ± \
         {:.4}°; navigation starts at {:.3} s",
        a.method.name(),
        a.duration_s,
        r.sigma[0].to_degrees(),
        r.sigma[1].to_degrees(),
        r.sigma[2].to_degrees(),
        r.t
    );
    Ok((
        sinsim::records::TruthState {
            t: r.t,
            lat: geo.lat,
            lon: geo.lon,
            height: geo.height,
            vel: NavVec::zeros(),
            attitude: r.attitude,
        },
        line,
    ))
}
