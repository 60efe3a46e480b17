//! `sinsim nav`: navigate an external increment file, optionally against a reference trajectory.

use crate::Failure;
use anyhow::Context;
use sinsim::attitude::{rotation_vector_to_quaternion, Euler};
use sinsim::frames::{BodyVec, NavVec};
use sinsim::io;
use sinsim::io::ReadError;
use sinsim::motion::{MAX_HEIGHT, MAX_SPEED, MIN_HEIGHT};
use sinsim::names::shown_number;
use sinsim::nav::coefficients::MAX_SUBSAMPLES;
use sinsim::nav::{NavConfig, Strapdown, Variant, VelocityRotation};
use sinsim::records::NavError;
use sinsim::records::{NavState, TruthState};
use sinsim::report::figures::FigureSeries;
use sinsim::report::files::{CsvWriter, StagedDir};
use sinsim::report::resources::peak_rss_bytes;
use sinsim::report::rows::{error_json, error_row, truth_row, ERROR_COLUMNS, TRUTH_COLUMNS};
use sinsim::Named;
use std::io::Write;
use std::iter::Peekable;
use std::path::PathBuf;

/// The options of `sinsim nav`.
#[derive(clap::Args)]
pub struct NavArgs {
    /// The increment file.
    #[arg(long)]
    pub imu: PathBuf,
    #[command(flatten)]
    pub input: crate::imu_input::ImuOptions,
    /// Initial state lat,lon,h,vE,vN,vU,pitch,roll,yaw (deg, m, m/s ENU, deg; yaw counter-clockwise from
    /// north), at the start of the first interval. Default: the reference's first row, or the header
    /// of a PSINS count log.
    #[arg(long, allow_hyphen_values = true)]
    pub init: Option<String>,
    /// Start from `sinsim align`'s align.json: its attitude at its t_s, at its site (in motion, the
    /// aligning filter's position and velocity there); the samples before are skipped.
    #[arg(long)]
    pub init_from: Option<PathBuf>,
    /// Start from a static alignment on the first --align-duration-s of the file: auto, analytic,
    /// inertial or kalman (as `sinsim align`, the navigation preset's sensor model); at rest at the site
    /// (--at, or a PSINS log's header).
    #[arg(long)]
    pub align: Option<String>,
    /// The alignment's window [s].
    #[arg(long, default_value_t = 60.0)]
    pub align_duration_s: f64,
    /// A TOML file whose [imu] is the sensor model --align uses (as `sinsim align --model`). Default:
    /// the navigation preset.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// The site lat,lon,h (deg, deg, m) for --align, where the file does not give it.
    #[arg(long, allow_hyphen_values = true)]
    pub at: Option<String>,
    /// Reference trajectory (a CSV whose header names its columns: sinsim truth.csv, a PSINS avp CSV, a
    /// NED CSV; or KF-GINS .nav) to compare with at its rows: writes errors.csv.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Output directory.
    #[arg(long, short, default_value = "nav")]
    pub out: PathBuf,
    /// IMU samples per update (1 to 6).
    #[arg(long, default_value_t = 2)]
    pub subsamples: usize,
    /// The coning and sculling variant: multi (the N-sample coefficients), one-plus-previous (with
    /// --subsamples 1: the previous sample's 1/12 cross products) or polynomial (integrated along the
    /// polynomials through each update's samples; for manoeuvres).
    #[arg(long, default_value = "multi")]
    pub variant: String,
    /// Use the second-order velocity rotation term instead of the exact one.
    #[arg(long)]
    pub second_order: bool,
    #[command(flatten)]
    pub corrections: crate::imu_input::Corrections,
    /// Do not draw the figures (trajectory, imu, and errors with a reference; PNG and SVG).
    #[arg(long)]
    pub no_plots: bool,
    /// Times after the start [s] at which to print the errors.
    #[arg(long, value_delimiter = ',', default_value = "1,5,10,20,30,50,100")]
    pub times: Vec<f64>,
}

/// The state `--init lat,lon,h,vE,vN,vU,pitch,roll,yaw` gives (deg, m, m/s ENU, deg) at time `t`,
/// checked: latitude, height and velocity in range.
pub(crate) fn parse_init(init: &str, t: f64) -> Result<TruthState, Failure> {
    let v = numbers(
        "--init",
        init,
        &[
            "lat_deg",
            "lon_deg",
            "h_m",
            "vE_mps",
            "vN_mps",
            "vU_mps",
            "pitch_deg",
            "roll_deg",
            "yaw_deg",
        ],
    )?;
    if v[0].abs() >= 90.0 {
        return Err(Failure::Input(format!(
            "--init: latitude {}° out of range; allowed -90 < lat < 90",
            v[0]
        )));
    }
    if !(MIN_HEIGHT..=MAX_HEIGHT).contains(&v[2]) {
        return Err(Failure::Input(format!(
            "--init: height {} m out of range; allowed -10000 to 100000 m",
            shown_number(v[2])
        )));
    }
    if let Some(x) = v[3..6].iter().find(|x| x.abs() > MAX_SPEED) {
        return Err(Failure::Input(format!(
            "--init: velocity {} m/s out of range; allowed: each within ±{MAX_SPEED} m/s",
            shown_number(*x)
        )));
    }
    Ok(TruthState {
        t,
        lat: v[0].to_radians(),
        lon: v[1].to_radians(),
        height: v[2],
        vel: NavVec::new(v[3], v[4], v[5]),
        attitude: Euler::from_degrees(v[6], v[7], v[8]),
    })
}

pub(crate) fn numbers(flag: &str, s: &str, names: &[&str]) -> Result<Vec<f64>, Failure> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != names.len() {
        return Err(Failure::Input(format!(
            "{flag}: expected {} comma-separated numbers {}; got {}",
            names.len(),
            names.join(","),
            parts.len()
        )));
    }
    parts
        .iter()
        .zip(names)
        .enumerate()
        .map(|(i, (p, n))| {
            p.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    Failure::Input(format!(
                        "{flag}: `{p}` (field {}, {n}) is not a finite number",
                        i + 1
                    ))
                })
        })
        .collect()
}

/// The next reference row, taken from the stream when `take` holds for it (a bad row is an error).
fn pop_ref_if<I: Iterator<Item = Result<TruthState, ReadError>>>(
    reference: &mut Option<Peekable<I>>,
    take: impl Fn(&TruthState) -> bool,
) -> Result<Option<TruthState>, Failure> {
    let Some(r) = reference.as_mut() else {
        return Ok(None);
    };
    match r.peek() {
        Some(Ok(s)) if take(s) => Ok(r.next().and_then(Result::ok)),
        Some(Err(_)) => Err(Failure::Input(
            r.next()
                .and_then(Result::err)
                .map_or_else(String::new, |e| e.to_string()),
        )),
        _ => Ok(None),
    }
}

/// Linear interpolation of two navigation states (slerp for the attitude) at time `t`.
fn interpolate(a: &NavState, b: &NavState, t: f64) -> NavState {
    let w = if b.t > a.t {
        ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let lerp = |x: f64, y: f64| x + (y - x) * w;
    NavState {
        t,
        lat: lerp(a.lat, b.lat),
        lon: lerp(a.lon, b.lon),
        height: lerp(a.height, b.height),
        vel: a.vel + (b.vel - a.vel) * w,
        q: a.q.slerp(&b.q, w),
    }
}

pub fn nav(a: NavArgs) -> Result<(), Failure> {
    if !(1..=MAX_SUBSAMPLES).contains(&a.subsamples) {
        return Err(Failure::Input(format!(
            "--subsamples {}: allowed 1 to {MAX_SUBSAMPLES}",
            a.subsamples
        )));
    }
    let input = |e: sinsim::io::ReadError| Failure::Input(e.to_string());
    let mut reader = a.input.open(&a.imu)?;
    let format = reader.format();
    let header = reader.psins_header();
    let mut samples = (&mut reader).peekable();
    // The reference is read as the navigation reaches it, one row at a time.
    let mut truth = match &a.truth {
        None => None,
        Some(p) => Some(io::reference::open(p).map_err(input)?.peekable()),
    };
    let (bg, ba) = a.corrections.biases()?;
    let (bg, ba) = (BodyVec::from_array(bg), BodyVec::from_array(ba));
    let first = match samples.peek() {
        Some(Ok(s)) => *s,
        Some(Err(e)) => return Err(input(e.clone())),
        None => unreachable!("a reader gives at least one row or an error"),
    };
    // The initial state: --init at the start of the first interval, an alignment (--init-from, --align),
    // the reference at the first IMU sample boundary inside its span, or the header of a PSINS count log.
    let sources = [a.init.is_some(), a.init_from.is_some(), a.align.is_some()];
    if sources.iter().filter(|x| **x).count() > 1 {
        return Err(Failure::Input(
            "--init, --init-from and --align each give the start; give one".into(),
        ));
    }
    let t_first = first.t - first.dt;
    let start: TruthState = if let Some(init) = &a.init {
        parse_init(init, t_first)?
    } else if let Some(p) = &a.init_from {
        crate::align::start_from_json(p)?
    } else if let Some(method) = &a.align {
        let site = match &header {
            Some(h) => [h.position[0], h.position[1], h.position[2]],
            None => match &a.at {
                Some(at) => {
                    let v = numbers("--at", at, &["lat", "lon", "h"])?;
                    [v[0], v[1], v[2]]
                }
                None => {
                    return Err(Failure::Input(format!(
                        "--align: {} does not say where it was recorded; give the site with --at lat,lon,h",
                        a.imu.display()
                    )))
                }
            },
        };
        let mut window = Vec::new();
        while let Some(s) = samples.next_if(|s| {
            s.as_ref()
                .is_ok_and(|s| s.t - t_first <= a.align_duration_s + 0.5 * s.dt)
        }) {
            window.push(s.map_err(input)?);
        }
        let (state, line) = crate::align::static_start(
            &window,
            site,
            method,
            a.align_duration_s,
            a.model.as_deref(),
        )?;
        say!("{line}");
        state
    } else if let Some(p) = &a.truth {
        let r = io::reference::open(p).map_err(input)?;
        let parts = r.parts();
        if !(parts.velocity && parts.attitude) {
            return Err(Failure::Input(format!(
                "{}: gives no velocity and attitude to start from; give --init",
                p.display()
            )));
        }
        let mut track = io::reference::ReferenceTrack::new(r, parts);
        let r0 = track.start().map_err(input)?.unwrap_or(t_first);
        let mut skipped = 0u64;
        while samples
            .peek()
            .is_some_and(|s| s.as_ref().is_ok_and(|s| s.t - s.dt < r0 - 1e-9))
        {
            samples.next();
            skipped += 1;
        }
        let t0 = match samples.peek() {
            Some(Ok(s)) => s.t - s.dt,
            Some(Err(e)) => return Err(input(e.clone())),
            None => {
                return Err(Failure::Input(format!(
                    "{}: starts at {} s, after the IMU's last sample; the files do not overlap (a clock \
                     offset? --imu-time-offset-s)",
                    p.display(),
                    shown_number(r0)
                )))
            }
        };
        if skipped > 0 {
            eprintln!(
                "note: the IMU starts {} s before the reference: navigation starts at {} s, the first IMU \
                 sample inside the reference's span; {skipped} samples before it skipped",
                shown_number(r0 - t_first),
                shown_number(t0)
            );
        }
        track.at(t0).map_err(input)?.ok_or_else(|| {
            Failure::Input(format!(
                "{}: has no state at the IMU's start {} s; give --init",
                p.display(),
                shown_number(t0)
            ))
        })?
    } else if let Some(h) = &header {
        if h.position[0].abs() >= 90.0 {
            return Err(Failure::Input(format!(
                "{}: the header's latitude {}° is out of range; give --init",
                a.imu.display(),
                h.position[0]
            )));
        }
        eprintln!(
            "warning: {}: the only attitude is the log header's (PSINS marks it \"maybe inaccurate\"): a \
             degree off gives kilometres within minutes; align first (--align auto, or --init-from \
             align.json from `sinsim align`) or give --init",
            a.imu.display()
        );
        TruthState {
            t: h.t0,
            lat: h.position[0].to_radians(),
            lon: h.position[1].to_radians(),
            height: h.position[2],
            vel: NavVec::from_array(h.velocity_mps),
            attitude: Euler::from_degrees(h.attitude_deg[0], h.attitude_deg[1], h.attitude_deg[2]),
        }
    } else {
        return Err(Failure::Input(
            "give the initial state with --init lat,lon,h,vE,vN,vU,pitch,roll,yaw, an alignment (--align, \
             --init-from align.json) or a reference with --truth (a PSINS count log carries a start in its \
             header)"
                .into(),
        ));
    };
    let variant = Variant::from_name(&a.variant).ok_or_else(|| {
        Failure::Input(format!(
            "--variant {}: allowed {}",
            a.variant,
            Variant::allowed()
        ))
    })?;
    if variant == Variant::OnePlusPrevious && a.subsamples != 1 {
        return Err(Failure::Input(format!(
            "--variant one-plus-previous needs --subsamples 1 (it is {})",
            a.subsamples
        )));
    }
    let config = NavConfig {
        subsamples: a.subsamples,
        variant,
        velocity_rotation: if a.second_order {
            VelocityRotation::SecondOrder
        } else {
            VelocityRotation::Exact
        },
    };
    // Mounting rotation of the IMU relative to the reference's body: C^ref_imu = exp([μ×]). The IMU's
    // attitude is the reference's times it, and it is taken out again before comparing.
    let mount = a
        .corrections
        .mount()?
        .map(|v| rotation_vector_to_quaternion(NavVec::from_array(v).vector()));
    let mut nav0 = NavState::from_truth(&start);
    if let Some(m) = mount {
        nav0.q *= m;
    }
    let unmount = |mut n: NavState| {
        if let Some(m) = mount {
            n.q *= m.inverse();
        }
        n
    };
    let mut navigator = Strapdown::new(nav0, config);
    let mut dir = StagedDir::create(&a.out)?;
    let mut nav_csv = CsvWriter::new(dir.file("nav.csv")?, &TRUTH_COLUMNS)?;
    let mut err_csv = match truth {
        Some(_) => Some(CsvWriter::new(dir.file("errors.csv")?, &ERROR_COLUMNS)?),
        None => None,
    };
    // Errors of the writers name their file (a full disk, above all).
    let (nav_path, err_path) = (dir.path("nav.csv"), dir.path("errors.csv"));
    let wrote = |path: &std::path::Path| {
        let path = path.display().to_string();
        move |e: sinsim::report::ReportError| Failure::Other(anyhow::anyhow!("writing {path}: {e}"))
    };
    nav_csv
        .row(&truth_row(&navigator.state().as_truth()))
        .map_err(wrote(&nav_path))?;
    // Reference rows before the start are not compared.
    while pop_ref_if(&mut truth, |r| r.t < start.t - 1e-9)?.is_some() {}
    // The errors at the requested times (relative to the start) and the last, kept as they pass.
    let mut at: Vec<Option<NavError>> = vec![None; a.times.len()];
    let mut last_error: Option<NavError> = None;
    let mut prev = *navigator.state();
    let mut figures = (!a.no_plots).then(|| FigureSeries::streaming(&start));
    let mut chunk = Vec::with_capacity(a.subsamples);
    let (mut used, mut updates, mut short) = (0u64, 0u64, 0usize);
    let interrupt = crate::interrupt::Interrupt::install();
    while let Some(s) = samples.next() {
        if used.is_multiple_of(4096) {
            if let Some(f) = interrupt.failure() {
                return Err(f); // the staged directory removes what was written
            }
        }
        let mut s = s.map_err(input)?;
        // Navigate from the initial time on.
        if s.t <= start.t + 1e-9 {
            continue;
        }
        s.dtheta -= bg * s.dt;
        s.dvel -= ba * s.dt;
        used += 1;
        if let Some(f) = figures.as_mut() {
            f.sample(&prev.as_truth(), &s);
        }
        chunk.push(s);
        // The samples at the end that do not fill an update are navigated as a shorter last update.
        if chunk.len() < a.subsamples && samples.peek().is_some() {
            continue;
        }
        if chunk.len() < a.subsamples {
            short = chunk.len();
        }
        navigator.update(&chunk);
        chunk.clear();
        updates += 1;
        let cur = *navigator.state();
        nav_csv
            .row(&truth_row(&cur.as_truth()))
            .map_err(wrote(&nav_path))?;
        while let Some(r) = pop_ref_if(&mut truth, |r| r.t <= cur.t + 1e-9)? {
            let e = NavError::new(&unmount(interpolate(&prev, &cur, r.t)), &r);
            if let Some(w) = err_csv.as_mut() {
                w.row(&error_row(&e)).map_err(wrote(&err_path))?;
            }
            for (slot, t) in at.iter_mut().zip(&a.times) {
                if slot.is_none() && e.t - start.t >= t - 1e-6 {
                    *slot = Some(e);
                }
            }
            if let Some(f) = figures.as_mut() {
                if f.error_due() {
                    f.error(&e);
                }
            }
            last_error = Some(e);
        }
        prev = cur;
    }
    drop(samples);
    // A signal that came while the last read waited.
    if let Some(f) = interrupt.failure() {
        return Err(f);
    }
    crate::imu_input::warn_gaps(&reader.bridged(), &a.imu);
    if updates == 0 {
        return Err(Failure::Input(format!(
            "{}: no IMU samples after the initial time {} s",
            a.imu.display(),
            start.t
        )));
    }
    nav_csv.finish().map_err(wrote(&nav_path))?;
    if let Some(w) = err_csv {
        w.finish().map_err(wrote(&err_path))?;
    }
    let fin = *navigator.state();
    let at_times: Vec<NavError> = at.into_iter().flatten().collect();
    let mut at = at_times.clone();
    // And the last comparison, when it is not already there.
    if let Some(last) = last_error {
        if at.last().is_none_or(|e| e.t < last.t) {
            at.push(last);
        }
    }
    let mut files = vec!["nav.csv".to_string()];
    if truth.is_some() {
        files.push("errors.csv".into());
    }
    files.push("summary.json".into());
    if let Some(f) = figures {
        let name = a
            .imu
            .file_stem()
            .map_or_else(|| "nav".into(), |n| n.to_string_lossy().into_owned());
        files.extend(f.write(&mut dir, None, &name)?);
    }
    let summary = serde_json::json!({
        "imu": a.imu.display().to_string(),
        "format": format.name(),
        "reference": a.truth.as_ref().map(|p| p.display().to_string()),
        "start_s": start.t,
        "end_s": fin.t,
        "updates": updates,
        "subsamples": a.subsamples,
        "last_update_subsamples": if short > 0 { short } else { a.subsamples },
        "variant": variant.name(),
        "velocity_rotation": config.velocity_rotation.name(),
        "gyro_bias_removed_radps": bg.to_array(),
        "accel_bias_removed_mps2": ba.to_array(),
        "at_times": at.iter().map(error_json).collect::<Vec<_>>(),
        "peak_rss_bytes": peak_rss_bytes(),
    });
    let mut f = dir.file("summary.json")?;
    serde_json::to_writer_pretty(&mut f, &summary).context("writing summary.json")?;
    writeln!(f).context("writing summary.json")?;
    f.flush().context("writing summary.json")?;
    drop(f);
    dir.commit()?;

    let plural = |n: usize| if n == 1 { "" } else { "s" };
    say!(
        "{} ({}): {} samples from {} s to {} s, {} updates of {} sub-sample{} ({}){}",
        a.imu.display(),
        format.name(),
        used,
        start.t,
        fin.t,
        updates,
        a.subsamples,
        plural(a.subsamples),
        variant.name(),
        if short > 0 {
            format!(", the last of {short} sub-sample{}", plural(short))
        } else {
            String::new()
        }
    );
    if let Some(last) = &last_error {
        crate::table::print_errors(&crate::table::algorithm(&config), &at_times, last, start.t)?;
    }
    say!("  wrote {} in {}", files.join(", "), a.out.display());
    Ok(())
}
