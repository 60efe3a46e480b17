//! The IMU file readers and writers and the single-file analyses (errors, navigation, alignment,
//! Allan deviation) over numpy arrays.

use crate::{array2, increments, value_error, PyScenario};
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

/// `imu` (an (n, 7) array of ideal increments) with the sensor errors of `scenario`'s `[imu]`, drawn
/// with `seed` (else the scenario's), as `sinsim imu` gives them.
#[pyfunction]
#[pyo3(signature = (imu, scenario, seed=None))]
pub(crate) fn apply_errors<'py>(
    py: Python<'py>,
    imu: PyReadonlyArray2<'py, f64>,
    scenario: &PyScenario,
    seed: Option<u64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let seed = crate::checked_seed(seed)?;
    let samples = increments(&imu)?;
    let model = scenario.inner.imu.errors.clone();
    let seed = seed.unwrap_or(scenario.inner.seed);
    let rows = py.detach(move || {
        let mut inj = sinsim::imu::ErrorInjector::new(&model, seed);
        samples
            .iter()
            .map(|s| sinsim::report::rows::imu_row(&inj.apply(s)))
            .collect::<Vec<_>>()
    });
    Ok(array2(py, rows))
}

/// Navigates `imu` (an (n, 7) array of increments) from `init` (a truth row: t_s, lat_deg, lon_deg,
/// h_m, vE_mps, vN_mps, vU_mps, pitch_deg, roll_deg, yaw_deg) with the rotation-vector strapdown
/// navigator: the samples after `init`'s time, `subsamples` per update (a shorter last update for the
/// rest). Returns the solution at `init` and after every update, as nav.csv's rows.
#[pyfunction]
#[pyo3(signature = (imu, init, subsamples=2, variant="multi", second_order=false))]
pub(crate) fn navigate<'py>(
    py: Python<'py>,
    imu: PyReadonlyArray2<'py, f64>,
    init: [f64; 10],
    subsamples: usize,
    variant: &str,
    second_order: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    use sinsim::names::Named;
    use sinsim::nav::{NavConfig, Strapdown, Variant, VelocityRotation};
    let samples = increments(&imu)?;
    if !(1..=6).contains(&subsamples) {
        return Err(value_error(format!(
            "subsamples = {subsamples}; allowed: 1 to 6"
        )));
    }
    let variant = Variant::from_name(variant).ok_or_else(|| {
        value_error(format!(
            "variant = \"{variant}\"; allowed: {}",
            Variant::allowed()
        ))
    })?;
    if variant == Variant::OnePlusPrevious && subsamples != 1 {
        return Err(value_error(format!(
            "variant one-plus-previous needs subsamples = 1 (it is {subsamples})"
        )));
    }
    if let Some(x) = init.iter().find(|x| !x.is_finite()) {
        return Err(value_error(format!(
            "init holds {x}; allowed: finite values"
        )));
    }
    crate::check_truth_row("init", &init)?;
    let r = |d: f64| d.to_radians();
    let start = sinsim::TruthState {
        t: init[0],
        lat: r(init[1]),
        lon: r(init[2]),
        height: init[3],
        vel: sinsim::NavVec::new(init[4], init[5], init[6]),
        attitude: sinsim::Euler::new(r(init[7]), r(init[8]), r(init[9])),
    };
    let config = NavConfig {
        subsamples,
        variant,
        velocity_rotation: if second_order {
            VelocityRotation::SecondOrder
        } else {
            VelocityRotation::Exact
        },
    };
    let rows = py.detach(move || {
        use sinsim::report::rows::truth_row;
        let mut nav = Strapdown::new(sinsim::NavState::from_truth(&start), config);
        let mut rows = vec![truth_row(&nav.state().as_truth())];
        let after: Vec<_> = samples
            .into_iter()
            .filter(|s| s.t > start.t + 1e-9)
            .collect();
        for chunk in after.chunks(subsamples) {
            nav.update(chunk);
            rows.push(truth_row(&nav.state().as_truth()));
        }
        rows
    });
    Ok(array2(py, rows))
}

/// An (n, 7) array of increments, the site a file's header gives and the samples bridged in gaps.
type ArrayAndSite<'py> = (Bound<'py, PyArray2<f64>>, Option<[f64; 3]>, u64);

/// Reads an IMU file in any supported format (`csv`, `psins`, `psins-log`, `kfgins`, `navego`; detected
/// when `format` is None, refused with the candidates where two formats could read it) as an (n, 7)
/// array in the IMU files' column order, and the site its header gives (a PSINS log's [lat, lon, h],
/// degrees and metres), if any. `axes` says where the file's x, y, z point on the vehicle
/// (`"right,backward,down"`; default the format's own), `time_offset_s` is added to every time. Gaps of
/// a few missing samples are bridged; their count is returned as the third item.
#[pyfunction]
#[pyo3(signature = (path, format=None, axes=None, time_offset_s=0.0))]
pub(crate) fn read_imu<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    format: Option<&str>,
    axes: Option<&str>,
    time_offset_s: f64,
) -> PyResult<ArrayAndSite<'py>> {
    use sinsim::io::imu_file::{self, ImuFileFormat};
    let asked = format
        .map(|f| ImuFileFormat::parse(f, false))
        .transpose()
        .map_err(|m| value_error(format!("format: {m}")))?;
    let axes = axes
        .map(sinsim::axes::SensorAxes::parse)
        .transpose()
        .map_err(|m| value_error(format!("axes: {m}")))?;
    if !(time_offset_s.is_finite() && time_offset_s.abs() <= 1.3e5) {
        return Err(value_error(format!(
            "time_offset_s = {time_offset_s}; allowed: a finite number of seconds within ±130000"
        )));
    }
    let mut reader = imu_file::open(&path, asked).map_err(value_error)?;
    if let Some(a) = axes {
        reader = reader.with_axes(a);
    }
    let mut reader = reader.with_time_offset(time_offset_s);
    let site = reader.psins_header().map(|h| h.position);
    let (rows, gaps) = py
        .detach(move || -> Result<(Vec<[f64; 7]>, u64), String> {
            let rows = reader
                .by_ref()
                .map(|s| {
                    s.map(|s| sinsim::report::rows::imu_row(&s))
                        .map_err(|e| e.to_string())
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok((rows, reader.bridged().samples))
        })
        .map_err(value_error)?;
    Ok((array2(py, rows), site, gaps))
}

/// Aligns `imu` (an (n, 7) array of increments of an IMU at rest or on a swaying base) at `site`
/// ([lat, lon, h], degrees and metres) as `sinsim align` does; the sensor model is `model`'s `[imu]`
/// (default: the navigation preset). Returns (the keys of align.json as JSON text, the estimate over
/// time as rows of [t, pitch, roll, yaw, σ pitch, σ roll, σ yaw] in degrees).
#[pyfunction]
#[pyo3(signature = (imu, site, method="auto", duration_s=None, base_motion_m=0.05, model=None, gnss=None))]
#[allow(clippy::too_many_arguments)] // sinsim align's options, each needed once
pub(crate) fn align<'py>(
    py: Python<'py>,
    imu: PyReadonlyArray2<'py, f64>,
    site: Option<[f64; 3]>,
    method: &str,
    duration_s: Option<f64>,
    base_motion_m: f64,
    model: Option<&PyScenario>,
    gnss: Option<&str>,
) -> PyResult<(String, Bound<'py, PyArray2<f64>>)> {
    use sinsim::align::{AlignMethod, AlignSettings};
    use sinsim::names::Named;
    use sinsim::report::{align_json, AlignInputs};
    let samples = increments(&imu)?;
    let method = AlignMethod::from_name(method).ok_or_else(|| {
        value_error(format!(
            "method = \"{method}\"; allowed: {}",
            AlignMethod::allowed()
        ))
    })?;
    if gnss.is_some() && !matches!(method, AlignMethod::Auto | AlignMethod::Gnss) {
        return Err(value_error(format!(
            "gnss fixes align in motion (method gnss); method {} is a static method",
            method.name()
        )));
    }
    if method == AlignMethod::Gnss && gnss.is_none() {
        return Err(value_error(
            "method gnss aligns a moving vehicle on GNSS fixes: give them with gnss=",
        ));
    }
    if let Some(d) = duration_s.filter(|d| !(d.is_finite() && *d > 0.0)) {
        return Err(value_error(format!(
            "duration_s = {d}; allowed: a number of seconds > 0"
        )));
    }
    if !(base_motion_m.is_finite() && base_motion_m > 0.0 && base_motion_m <= 100.0) {
        return Err(value_error(format!(
            "base_motion_m = {base_motion_m}; allowed: 0 < m <= 100"
        )));
    }
    let (errors, model_name) = match model {
        Some(m) => (m.inner.imu.errors.clone(), m.inner.origin.clone()),
        None => (
            sinsim::imu::presets::Preset::Navigation.model(),
            "navigation preset".to_string(),
        ),
    };
    let samples = match duration_s {
        None => samples,
        Some(d) => {
            let t0 = samples[0].t - samples[0].dt;
            samples
                .into_iter()
                .take_while(|s| s.t - t0 <= d + 1e-9)
                .collect()
        }
    };
    let (a, geo, site_from) = if let Some(text) = gnss {
        use sinsim::align::InMotionSettings;
        use sinsim::fusion::ReceiverModel;
        use sinsim::io::gnss_file::{self, SigmaOverride};
        let fixes =
            gnss_file::parse(text, "<gnss>", SigmaOverride::default()).map_err(value_error)?;
        let settings = InMotionSettings {
            receiver: model
                .and_then(|m| m.inner.gnss.as_ref())
                .map_or(ReceiverModel::white([0.0; 3], 0.0), ReceiverModel::from),
            ..InMotionSettings::default()
        };
        let e2 = errors.clone();
        let f2 = fixes.clone();
        let a = py
            .detach(move || sinsim::align::in_motion(&samples, &f2, &e2, &settings))
            .map_err(value_error)?;
        let start = a.history.first().map_or(0.0, |e| e.t);
        let site = fixes
            .iter()
            .find(|f| f.t >= start - 1.0)
            .map_or(fixes[0].position, |f| f.position);
        (a, site, "the fix where the filter started".to_string())
    } else {
        let site = site.ok_or_else(|| {
            value_error("the increments do not say where they were recorded; give site=[lat_deg, lon_deg, h_m]")
        })?;
        if !(site[0].abs() <= 90.0 && site[1].is_finite() && site[2].abs() <= 1e5) {
            return Err(value_error(format!(
                "site = {site:?}; allowed: |lat| <= 90 deg, a finite longitude, |h| <= 100000 m"
            )));
        }
        let geo = sinsim::Geodetic::new(site[0].to_radians(), site[1].to_radians(), site[2]);
        let settings = AlignSettings {
            method,
            duration_s: None,
            base_motion_m,
        };
        let e2 = errors.clone();
        let a = py
            .detach(move || sinsim::align::align(&samples, geo, &e2, &settings))
            .map_err(value_error)?;
        (a, geo, "site".to_string())
    };
    let inputs = AlignInputs {
        imu_file: ("<array>".into(), "array".into()),
        site: geo,
        site_from,
        model: (errors, model_name),
        figures: false,
    };
    let json = align_json(&a, &inputs).to_string();
    let rows: Vec<[f64; 7]> = a
        .history
        .iter()
        .map(|e| {
            let [p, r, y] = e.attitude.to_degrees_wrapped();
            let sg = e.sigma.map(f64::to_degrees);
            [e.t, p, r, y, sg[0], sg[1], sg[2]]
        })
        .collect();
    Ok((json, array2(py, rows)))
}

/// The overlapping Allan deviation of `imu` (an (n, 7) array of evenly spaced increments) and the noise
/// terms fitted to it, as `sinsim allan` writes them: (allan.csv bytes, allan.json text).
#[pyfunction]
pub(crate) fn allan<'py>(
    py: Python<'py>,
    imu: PyReadonlyArray2<'py, f64>,
) -> PyResult<(Bound<'py, pyo3::types::PyBytes>, String)> {
    use sinsim::report::allan::write_allan;
    use sinsim::report::files::StagedDir;
    let samples = increments(&imu)?;
    let r = py
        .detach(move || write_allan(&samples, "<array>", StagedDir::memory(), false))
        .map_err(value_error)?;
    let file = |n: &str| r.memory.files.get(n).cloned().unwrap_or_default();
    Ok((
        pyo3::types::PyBytes::new(py, &file("allan.csv")),
        String::from_utf8_lossy(&file("allan.json")).into_owned(),
    ))
}

/// Writes `imu` (an (n, 7) array of increments, checked as a file's rows) to `path` in `format`:
/// `csv` (sinsim's imu.csv), `parquet` (the same columns), or `kfgins` (KF-GINS's IMU text, body
/// forward-right-down). All or nothing: the file appears only when written whole.
#[pyfunction]
#[pyo3(signature = (imu, path, format="csv"))]
pub(crate) fn write_imu(
    py: Python<'_>,
    imu: PyReadonlyArray2<'_, f64>,
    path: std::path::PathBuf,
    format: &str,
) -> PyResult<()> {
    use sinsim::report::files::{StagedDir, TableWriter};
    use sinsim::report::rows::{imu_row, IMU_COLUMNS};
    use sinsim::scenario::OutputFormat;
    use std::io::Write;
    let samples = increments(&imu)?;
    let name = path
        .file_name()
        .ok_or_else(|| value_error(format!("{}: not a file path", path.display())))?
        .to_string_lossy()
        .into_owned();
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."))
        .to_path_buf();
    let format = format.to_string();
    py.detach(move || -> Result<(), String> {
        let e = |e: sinsim::report::ReportError| e.to_string();
        let mut dir = StagedDir::create(&parent).map_err(e)?;
        match format.as_str() {
            "csv" | "parquet" => {
                let (stem, ext) = name.rsplit_once('.').unwrap_or((name.as_str(), ""));
                let f = if format == "csv" {
                    OutputFormat::Csv
                } else {
                    OutputFormat::Parquet
                };
                if ext != format {
                    return Err(format!("{name}: a {format} file's name ends in .{format}"));
                }
                let mut w = TableWriter::create(&mut dir, stem, f, &IMU_COLUMNS).map_err(e)?;
                for s in &samples {
                    w.row(&imu_row(s)).map_err(e)?;
                }
                w.finish().map_err(e)?;
            }
            "kfgins" => {
                let mut f = dir.file(&name).map_err(e)?;
                for s in &samples {
                    let line = sinsim::io::kfgins::line(&sinsim::io::kfgins::imu_row(s));
                    f.write_all(line.as_bytes()).map_err(|x| x.to_string())?;
                }
                f.flush().map_err(|x| x.to_string())?;
            }
            other => {
                return Err(format!(
                    "format = \"{other}\"; allowed: csv, parquet, kfgins"
                ))
            }
        }
        dir.commit().map_err(e)
    })
    .map_err(value_error)
}
