//! The native part of the `sinsim` Python package (see `python/sinsim/__init__.py` for the API users
//! see): scenarios parsed and checked by the library with the command line's messages, and runs kept in
//! memory and handed over as numpy columns without copies.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sinsim::report::{run_in_memory, RunOptions};
use sinsim::Scenario;

/// A scenario, checked by the same rules and with the same messages as `sinsim check`.
#[pyclass(name = "Scenario", module = "sinsim._sinsim", frozen)]
#[derive(Clone)]
struct PyScenario {
    inner: Scenario,
}

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

#[pymethods]
impl PyScenario {
    /// Reads and checks the scenario file at `path` (a `ValueError` with the command line's message
    /// when it is wrong).
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| value_error(format!("{}: {e}", path.display())))?;
        Self::from_toml(&text, Some(path.display().to_string()))
    }

    /// Parses and checks scenario TOML `text`; `origin` names it in messages.
    #[staticmethod]
    #[pyo3(signature = (text, origin=None))]
    fn from_toml(text: &str, origin: Option<String>) -> PyResult<Self> {
        let origin = origin.unwrap_or_else(|| "<scenario>".to_string());
        Scenario::from_toml_str(text, &origin)
            .map(|inner| Self { inner })
            .map_err(value_error)
    }

    /// The built-in example `name` (`paper`, `car`, …).
    #[staticmethod]
    fn example(name: &str) -> PyResult<Self> {
        match sinsim::examples::scenario(name) {
            Some(r) => r.map(|inner| Self { inner }).map_err(value_error),
            None => Err(value_error(format!(
                "no example `{name}`; allowed: {}",
                sinsim::examples::names().join(", ")
            ))),
        }
    }

    /// The scenario as TOML, in the form `from_toml` reads (every key written out).
    fn to_toml(&self) -> String {
        self.inner.to_toml_string()
    }

    /// The scenario as a dict of its TOML tables (`initial`, `imu`, `nav`, …, and `segment`, the list
    /// of segments), every key written out: edit it and give it to `from_dict`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: toml::Value = toml::from_str(&self.inner.to_toml_string()).map_err(value_error)?;
        to_py(py, &v)
    }

    /// A scenario from a dict of TOML tables (as `to_dict` gives), checked as a file is.
    #[staticmethod]
    #[pyo3(signature = (tables, origin=None))]
    fn from_dict(tables: &Bound<'_, PyAny>, origin: Option<String>) -> PyResult<Self> {
        let v = from_py(tables, "")?;
        if !v.is_table() {
            return Err(value_error("a scenario is a dict of TOML tables"));
        }
        let text = toml::to_string(&v).map_err(value_error)?;
        Self::from_toml(
            &text,
            Some(origin.unwrap_or_else(|| "<scenario dict>".into())),
        )
    }

    /// A copy with top-level tables or keys replaced: `initial`, `imu`, `nav`, `motion`, `gnss`,
    /// `fusion`, `alignment`, `output` (dicts), `segments` (a list of segment dicts), `name`,
    /// `description`, `seed`; `None` removes an optional table. Checked as a file is.
    #[pyo3(signature = (**changes))]
    fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut v: toml::Value =
            toml::from_str(&self.inner.to_toml_string()).map_err(value_error)?;
        let table = v.as_table_mut().expect("a scenario is a table");
        if let Some(changes) = changes {
            for (k, val) in changes.iter() {
                let key: String = k.extract()?;
                let key = if key == "segments" {
                    "segment".to_string()
                } else {
                    key
                };
                if val.is_none() {
                    table.remove(&key);
                } else {
                    table.insert(key.clone(), from_py(&val, &key)?);
                }
            }
        }
        let text = toml::to_string(&v).map_err(value_error)?;
        Self::from_toml(&text, Some(self.inner.origin.clone()))
    }

    /// Where the scenario came from (a path, or a name), as messages show it.
    #[getter]
    fn origin(&self) -> String {
        self.inner.origin.clone()
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The scenario's noise seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    /// The IMU rate [Hz].
    #[getter]
    fn rate_hz(&self) -> f64 {
        self.inner.imu.rate_hz
    }

    /// The duration of the motion [s] (plans the segments; a `ValueError` if one cannot be flown).
    #[getter]
    fn duration_s(&self) -> PyResult<f64> {
        Ok(self.inner.plan().map_err(value_error)?.duration())
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, origin={:?}, segments={})",
            self.inner.name,
            self.inner.origin,
            self.inner.segments.len()
        )
    }
}

/// A TOML value as a Python object (tables as dicts, arrays as lists).
fn to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    use pyo3::IntoPyObjectExt;
    Ok(match v {
        toml::Value::String(s) => s.into_bound_py_any(py)?,
        toml::Value::Integer(i) => i.into_bound_py_any(py)?,
        toml::Value::Float(f) => f.into_bound_py_any(py)?,
        toml::Value::Boolean(b) => b.into_bound_py_any(py)?,
        toml::Value::Datetime(d) => d.to_string().into_bound_py_any(py)?,
        toml::Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            pyo3::types::PyList::new(py, items)?.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A Python object as a TOML value; `at` names the key in messages.
fn from_py(o: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    use pyo3::types::{PyBool, PyFloat, PyInt, PyString};
    if o.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(o.extract()?));
    }
    if o.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(o.extract().map_err(|_| {
            value_error(format!(
                "`{at}`: an integer beyond the 64-bit range of a scenario file"
            ))
        })?));
    }
    if o.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(o.extract()?));
    }
    if o.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(o.extract()?));
    }
    if let Ok(d) = o.cast::<PyDict>() {
        let mut t = toml::map::Map::new();
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| value_error(format!("`{at}`: table keys must be strings")))?;
            let inner = if at.is_empty() {
                key.clone()
            } else {
                format!("{at}.{key}")
            };
            t.insert(key, from_py(&v, &inner)?);
        }
        return Ok(toml::Value::Table(t));
    }
    // numpy scalars and arrays, tuples and lists.
    if let Ok(f) = o.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    if let Ok(items) = o.try_iter() {
        let mut a = Vec::new();
        for (i, x) in items.enumerate() {
            a.push(from_py(&x?, &format!("{at}[{i}]"))?);
        }
        return Ok(toml::Value::Array(a));
    }
    Err(value_error(format!(
        "`{at}`: {} has no TOML form; allowed: numbers, strings, booleans, lists and dicts",
        o.get_type().name()?
    )))
}

/// Runs `scenario` as `sinsim run` does and returns (tables, summary JSON text): each table a dict of
/// column name → numpy array (handed over without copying), in the file's column order, plus the
/// column order itself under `"__columns__"`. The GIL is released while the run works; every few
/// thousand samples it is taken back to call `progress(done, total)` (if given) and to look for Ctrl-C,
/// which stops the run with KeyboardInterrupt, as an exception raised by `progress` does.
#[pyfunction]
#[pyo3(signature = (scenario, seed=None, rate_hz=None, progress=None))]
fn run<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    seed: Option<u64>,
    rate_hz: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    let s = scenario.inner.clone();
    let options = RunOptions {
        rate_hz,
        seed,
        figures: false,
    };
    let (result, failure) = py.detach(move || {
        let mut failure: Option<PyErr> = None;
        let r = run_in_memory(&s, options, &mut |done, total| {
            Python::attach(|py| {
                let called = py.check_signals().and_then(|_| match &progress {
                    Some(cb) => cb.call1(py, (done, total)).map(drop),
                    None => Ok(()),
                });
                match called {
                    Ok(()) => true,
                    Err(e) => {
                        failure = Some(e);
                        false
                    }
                }
            })
        });
        (r, failure)
    });
    if let Some(e) = failure {
        return Err(e);
    }
    let (_, memory) = result.map_err(value_error)?;
    tables_of(py, memory)
}

/// Runs `runs` noise draws of `scenario` as `sinsim montecarlo` does (run i's seed derived from
/// `seed`, else the scenario's; statistics at about `stat_rate_hz`) and returns its files as
/// name → bytes (`mc_stats.csv`, `mc_summary.json`, and with fusion `mc_fused_stats.csv`, `nees.csv`,
/// `nis.csv`). The GIL is released while the runs work, on all cores; `progress(done, runs)` is called
/// after each run.
#[pyfunction]
#[pyo3(signature = (scenario, runs, seed=None, stat_rate_hz=1.0, progress=None))]
fn montecarlo<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    runs: u64,
    seed: Option<u64>,
    stat_rate_hz: f64,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    use sinsim::analysis::montecarlo::monte_carlo;
    use sinsim::report::files::StagedDir;
    use sinsim::report::montecarlo::{stat_every, write_montecarlo};
    if runs < 2 {
        return Err(value_error(format!("runs = {runs}; allowed: at least 2")));
    }
    if !(stat_rate_hz.is_finite() && stat_rate_hz > 0.0) {
        return Err(value_error(format!(
            "stat_rate_hz = {stat_rate_hz}; allowed: > 0"
        )));
    }
    let mut s = scenario.inner.clone();
    if let Some(seed) = seed {
        s.seed = seed;
    }
    let written = py
        .detach(move || -> Result<_, String> {
            let (every, update_hz) = stat_every(&s, stat_rate_hz);
            let started = std::time::Instant::now();
            let done = std::sync::atomic::AtomicU64::new(0);
            let tick = || {
                let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                if let Some(cb) = &progress {
                    // A progress display that fails does not stop the runs.
                    Python::attach(|py| drop(cb.call1(py, (k, runs))));
                }
            };
            let stats =
                monte_carlo(&s, s.imu.rate_hz, runs, every, &tick).map_err(|e| e.to_string())?;
            let wall = started.elapsed().as_secs_f64();
            write_montecarlo(
                &s,
                &stats,
                every,
                update_hz,
                wall,
                false,
                StagedDir::memory(),
            )
            .map_err(|e| e.to_string())
        })
        .map_err(value_error)?;
    files_dict(py, written.memory)
}

/// Shard `k` of `m` of a Monte Carlo of `runs` runs of the scenario TOML `toml` (from `origin`),
/// as the bytes of its partial sums (what `sinsim montecarlo --shard K/M --partial` writes): the
/// task of one Dask worker. The GIL is released while it works.
#[pyfunction]
#[pyo3(signature = (toml, origin, runs, k, m, seed=None, stat_rate_hz=1.0))]
#[allow(clippy::too_many_arguments)] // the shard's identity, each needed once
fn montecarlo_part<'py>(
    py: Python<'py>,
    toml: &str,
    origin: &str,
    runs: u64,
    k: u64,
    m: u64,
    seed: Option<u64>,
    stat_rate_hz: f64,
) -> PyResult<Bound<'py, pyo3::types::PyBytes>> {
    use sinsim::analysis::montecarlo::{monte_carlo_part as part, shard_range};
    use sinsim::report::mc_partial::partial_bytes;
    use sinsim::report::montecarlo::stat_every;
    if m == 0 || k >= m {
        return Err(value_error(format!("shard {k}/{m}; allowed: 0 <= k < m")));
    }
    let mut s = Scenario::from_toml_str(toml, origin).map_err(value_error)?;
    if let Some(seed) = seed {
        s.seed = seed;
    }
    let bytes = py
        .detach(move || -> Result<Vec<u8>, String> {
            let (every, _) = stat_every(&s, stat_rate_hz);
            let p = part(
                &s,
                s.imu.rate_hz,
                runs,
                shard_range(runs, k, m),
                every,
                &|| {},
            )
            .map_err(|e| e.to_string())?;
            Ok(partial_bytes(&p))
        })
        .map_err(value_error)?;
    Ok(pyo3::types::PyBytes::new(py, &bytes))
}

/// Merges the partial sums `parts` (bytes of `montecarlo_part`, in any order) and returns the files of
/// the whole Monte Carlo as `montecarlo` does.
#[pyfunction]
fn montecarlo_merge<'py>(py: Python<'py>, parts: Vec<Vec<u8>>) -> PyResult<Bound<'py, PyDict>> {
    use sinsim::analysis::montecarlo::McPartial;
    use sinsim::report::files::StagedDir;
    use sinsim::report::mc_partial::partial_from_bytes;
    use sinsim::report::montecarlo::write_merged;
    let n = parts.len();
    let written = py
        .detach(move || -> Result<_, String> {
            let started = std::time::Instant::now();
            let mut total: Option<McPartial> = None;
            for (i, b) in parts.iter().enumerate() {
                let p = partial_from_bytes(b, &format!("part {i}")).map_err(|e| e.to_string())?;
                match total.as_mut() {
                    None => total = Some(p),
                    Some(t) => t.merge(&p).map_err(|e| format!("part {i}: {e}"))?,
                }
            }
            let total = total.ok_or("no parts to merge")?;
            let wall = started.elapsed().as_secs_f64();
            let name = format!("merging {n} parts");
            write_merged(total, &name, wall, false, StagedDir::memory())
                .map(|(_, _, written)| written)
                .map_err(|e| e.to_string())
        })
        .map_err(value_error)?;
    files_dict(py, written.memory)
}

/// The rows (t, Δθ, Δv) of an (n, 7) float64 array in the IMU files' column order, checked as the
/// file's rows are.
fn increments(imu: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<sinsim::ImuIncrement>> {
    let a = imu.as_array();
    if a.ncols() != 7 {
        return Err(value_error(format!(
            "the increments have {} columns; allowed: 7 ({})",
            a.ncols(),
            sinsim::report::rows::IMU_COLUMNS.join(", ")
        )));
    }
    let rows: Vec<(f64, [f64; 6])> = a
        .rows()
        .into_iter()
        .map(|r| (r[0], [r[1], r[2], r[3], r[4], r[5], r[6]]))
        .collect();
    sinsim::io::imu_csv::increments_from_rows(&rows).map_err(value_error)
}

/// An (n, k) float64 array of `rows`.
fn array2<'py, const K: usize>(py: Python<'py>, rows: Vec<[f64; K]>) -> Bound<'py, PyArray2<f64>> {
    let n = rows.len();
    let flat: Vec<f64> = rows.into_iter().flatten().collect();
    PyArray1::from_vec(py, flat)
        .reshape([n, K])
        .expect("n·K values make an (n, K) array")
}

/// `imu` (an (n, 7) array of ideal increments) with the sensor errors of `scenario`'s `[imu]`, drawn
/// with `seed` (else the scenario's), as `sinsim imu` gives them.
#[pyfunction]
#[pyo3(signature = (imu, scenario, seed=None))]
fn apply_errors<'py>(
    py: Python<'py>,
    imu: PyReadonlyArray2<'py, f64>,
    scenario: &PyScenario,
    seed: Option<u64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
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
fn navigate<'py>(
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
    if init[1].abs() >= 90.0 {
        return Err(value_error(format!(
            "init lat_deg = {}; allowed: -90 < lat_deg < 90",
            init[1]
        )));
    }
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

/// An (n, 7) array of increments and the site a file's header gives.
type ArrayAndSite<'py> = (Bound<'py, PyArray2<f64>>, Option<[f64; 3]>);

/// Reads an IMU file in any supported format (`csv`, `psins`, `psins-log`, `kfgins`; detected when
/// `format` is None) as an (n, 7) array in the IMU files' column order, and the site its header gives
/// (a PSINS log's [lat, lon, h], degrees and metres), if any.
#[pyfunction]
#[pyo3(signature = (path, format=None))]
fn read_imu<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    format: Option<&str>,
) -> PyResult<ArrayAndSite<'py>> {
    use sinsim::io::imu_file::{self, ImuFileFormat};
    let asked = format
        .map(|f| ImuFileFormat::parse(f, false))
        .transpose()
        .map_err(|m| value_error(format!("format: {m}")))?;
    let reader = imu_file::open(&path, asked).map_err(value_error)?;
    let site = reader.psins_header().map(|h| h.position);
    let rows = py
        .detach(move || -> Result<Vec<[f64; 7]>, String> {
            reader
                .map(|s| {
                    s.map(|s| sinsim::report::rows::imu_row(&s))
                        .map_err(|e| e.to_string())
                })
                .collect()
        })
        .map_err(value_error)?;
    Ok((array2(py, rows), site))
}

/// Aligns `imu` (an (n, 7) array of increments of an IMU at rest or on a swaying base) at `site`
/// ([lat, lon, h], degrees and metres) as `sinsim align` does; the sensor model is `model`'s `[imu]`
/// (default: the navigation preset). Returns (the keys of align.json as JSON text, the estimate over
/// time as rows of [t, pitch, roll, yaw, σ pitch, σ roll, σ yaw] in degrees).
#[pyfunction]
#[pyo3(signature = (imu, site, method="auto", duration_s=None, base_motion_m=0.05, model=None, gnss=None))]
#[allow(clippy::too_many_arguments)] // sinsim align's options, each needed once
fn align<'py>(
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
fn allan<'py>(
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

/// The files of a memory output as name → bytes.
fn files_dict<'py>(
    py: Python<'py>,
    memory: sinsim::report::files::MemoryOutput,
) -> PyResult<Bound<'py, PyDict>> {
    let files = PyDict::new(py);
    for (name, bytes) in memory.files {
        files.set_item(name, pyo3::types::PyBytes::new(py, &bytes))?;
    }
    Ok(files)
}

/// A truth row (t_s, lat_deg, lon_deg, h_m, vE, vN, vU, pitch_deg, roll_deg, yaw_deg) as a state.
fn truth_of(r: &[f64]) -> sinsim::TruthState {
    let d = |x: f64| x.to_radians();
    sinsim::TruthState {
        t: r[0],
        lat: d(r[1]),
        lon: d(r[2]),
        height: r[3],
        vel: sinsim::NavVec::new(r[4], r[5], r[6]),
        attitude: sinsim::Euler::new(d(r[7]), d(r[8]), d(r[9])),
    }
}

/// Tables and summary of a run kept in memory, for Python: each table a dict of column → numpy array
/// with the order under `"__columns__"`, and the summary's JSON text.
fn tables_of<'py>(
    py: Python<'py>,
    memory: sinsim::report::files::MemoryOutput,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    let tables = PyDict::new(py);
    for (stem, table) in memory.tables {
        let columns = PyDict::new(py);
        for (name, values) in table.names.iter().zip(table.columns) {
            columns.set_item(name, PyArray1::from_vec(py, values))?;
        }
        columns.set_item("__columns__", table.names)?;
        tables.set_item(stem, columns)?;
    }
    let summary = memory
        .files
        .get("summary.json")
        .map(|b| String::from_utf8_lossy(b).into_owned())
        .unwrap_or_default();
    Ok((tables, summary))
}

/// The GNSS/INS filter (and smoother) on your own data, as `sinsim fuse` runs it: `imu` an (n, 7)
/// array of increments, `gnss` the text of a fix file (sinsim's gnss.csv, KF-GINS or NaveGo; its
/// columns say which), `model` the scenario whose `[imu]`, `[nav]`, `[gnss]`, `[fusion]`, `[output]`
/// set the filter, `init` a truth row at the start of the first IMU interval (else the reference's row
/// there), `truth` an (m, 10) array of truth rows to compare with. Returns (tables, summary JSON).
#[pyfunction]
#[pyo3(signature = (imu, gnss, model, init=None, truth=None))]
fn fuse<'py>(
    py: Python<'py>,
    imu: PyReadonlyArray2<'py, f64>,
    gnss: &str,
    model: &PyScenario,
    init: Option<[f64; 10]>,
    truth: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    use sinsim::io::gnss_file::{self, SigmaOverride};
    use sinsim::report::{fuse_in_memory, FuseInputs, Stream};
    let samples = increments(&imu)?;
    let fixes = gnss_file::parse(gnss, "<gnss>", SigmaOverride::default()).map_err(value_error)?;
    let reference: Option<Vec<sinsim::TruthState>> = match &truth {
        None => None,
        Some(t) => {
            let a = t.as_array();
            if a.ncols() != 10 {
                return Err(value_error(format!(
                    "truth has {} columns; allowed: 10 ({})",
                    a.ncols(),
                    sinsim::report::rows::TRUTH_COLUMNS.join(", ")
                )));
            }
            let rows: Vec<Vec<f64>> = a.rows().into_iter().map(|r| r.to_vec()).collect();
            if let Some(k) = rows.iter().position(|r| r.iter().any(|x| !x.is_finite())) {
                return Err(value_error(format!("truth row {k} is not finite")));
            }
            Some(rows.iter().map(|r| truth_of(r)).collect())
        }
    };
    let t_first = samples[0].t - samples[0].dt;
    let start = match (init, &reference) {
        (Some(r), _) => {
            if r.iter().any(|x| !x.is_finite()) || r[1].abs() >= 90.0 {
                return Err(value_error(format!(
                    "init = {r:?}; allowed: finite values with -90 < lat_deg < 90"
                )));
            }
            sinsim::NavState::from_truth(&truth_of(&r))
        }
        (None, Some(rows)) => {
            let first = rows.iter().find(|s| s.t >= t_first - 1e-6).ok_or_else(|| {
                value_error(format!(
                    "truth: no row at or after the IMU's start ({t_first} s)"
                ))
            })?;
            if (first.t - t_first).abs() > 1e-6 {
                return Err(value_error(format!(
                    "truth: its first row at or after the IMU's start is at {} s, not at the start of \
                     the first IMU interval ({t_first} s); give init",
                    first.t
                )));
            }
            sinsim::NavState::from_truth(first)
        }
        (None, None) => {
            return Err(value_error(
                "give the initial state (init, a truth row) or a reference (truth)",
            ))
        }
    };
    let model = model.inner.clone();
    let (result, _) = py.detach(move || {
        let imu: Stream<sinsim::ImuIncrement> = Box::new(samples.into_iter().map(Ok));
        let truth = reference.map(|rows| {
            let s: Stream<sinsim::TruthState> = Box::new(rows.into_iter().map(Ok));
            (s, "<truth>".to_string())
        });
        let inputs = FuseInputs {
            imu,
            imu_file: ("<array>".into(), "array".into()),
            fixes,
            gnss_file: "<gnss>".into(),
            truth,
            start,
            model,
            figures: false,
        };
        (fuse_in_memory(inputs, &mut |_| true), ())
    });
    let (_, memory) = result.map_err(value_error)?;
    tables_of(py, memory)
}

/// Writes `imu` (an (n, 7) array of increments, checked as a file's rows) to `path` in `format`:
/// `csv` (sinsim's imu.csv), `parquet` (the same columns), or `kfgins` (KF-GINS's IMU text, body
/// forward-right-down). All or nothing: the file appears only when written whole.
#[pyfunction]
#[pyo3(signature = (imu, path, format="csv"))]
fn write_imu(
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

/// The native module.
#[pymodule]
fn _sinsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(apply_errors, m)?)?;
    m.add_function(wrap_pyfunction!(navigate, m)?)?;
    m.add_function(wrap_pyfunction!(read_imu, m)?)?;
    m.add_function(wrap_pyfunction!(align, m)?)?;
    m.add_function(wrap_pyfunction!(allan, m)?)?;
    m.add_function(wrap_pyfunction!(fuse, m)?)?;
    m.add_function(wrap_pyfunction!(write_imu, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo_part, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo_merge, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("IMU_COLUMNS", sinsim::report::rows::IMU_COLUMNS.to_vec())?;
    m.add(
        "TRUTH_COLUMNS",
        sinsim::report::rows::TRUTH_COLUMNS.to_vec(),
    )?;
    Ok(())
}
