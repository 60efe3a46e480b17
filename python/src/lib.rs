//! The native part of the `sinsim` Python package (see `python/sinsim/__init__.py` for the API users
//! see): scenarios parsed and checked by the library with the command line's messages, and runs kept in
//! memory and handed over as numpy columns without copies.

mod files;
mod fuse;
mod runs;
mod scenario;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
pub(crate) use scenario::PyScenario;

/// `seed` checked against the range every command takes (what a scenario file can hold).
pub(crate) fn checked_seed(seed: Option<u64>) -> PyResult<Option<u64>> {
    seed.map(|s| sinsim::scenario::check_seed(s).map_err(value_error))
        .transpose()
}

/// A truth row (t, lat, lon, h, vE, vN, vU, pitch, roll, yaw; degrees) checked as `--init` is: finite,
/// |latitude| < 90°, the height and velocity in the motion's ranges. `what` names it in the message.
pub(crate) fn check_truth_row(what: &str, r: &[f64]) -> PyResult<()> {
    use sinsim::motion::{MAX_HEIGHT, MAX_SPEED, MIN_HEIGHT};
    if let Some(x) = r.iter().find(|x| !x.is_finite()) {
        return Err(value_error(format!(
            "{what} holds {x}; allowed: finite values"
        )));
    }
    if r[1].abs() >= 90.0 {
        return Err(value_error(format!(
            "{what} lat_deg = {}; allowed: -90 < lat_deg < 90",
            r[1]
        )));
    }
    if !(MIN_HEIGHT..=MAX_HEIGHT).contains(&r[3]) {
        return Err(value_error(format!(
            "{what} h_m = {}; allowed: {MIN_HEIGHT} to {MAX_HEIGHT} m",
            sinsim::names::shown_number(r[3])
        )));
    }
    if let Some(v) = r[4..7].iter().find(|v| v.abs() > MAX_SPEED) {
        return Err(value_error(format!(
            "{what} velocity {} m/s; allowed: each within ±{MAX_SPEED} m/s",
            sinsim::names::shown_number(*v)
        )));
    }
    Ok(())
}

/// A Python `ValueError` with the library's message.
pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The rows (t, Δθ, Δv) of an (n, 7) float64 array in the IMU files' column order, checked as the
/// file's rows are.
pub(crate) fn increments(imu: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<sinsim::ImuIncrement>> {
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
pub(crate) fn array2<'py, const K: usize>(
    py: Python<'py>,
    rows: Vec<[f64; K]>,
) -> Bound<'py, PyArray2<f64>> {
    let n = rows.len();
    let flat: Vec<f64> = rows.into_iter().flatten().collect();
    PyArray1::from_vec(py, flat)
        .reshape([n, K])
        .expect("n·K values make an (n, K) array")
}

/// The files of a memory output as name → bytes.
pub(crate) fn files_dict<'py>(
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
pub(crate) fn truth_of(r: &[f64]) -> sinsim::TruthState {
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
pub(crate) fn tables_of<'py>(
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

/// The native module.
#[pymodule]
fn _sinsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<scenario::PyScenario>()?;
    m.add_function(wrap_pyfunction!(runs::run, m)?)?;
    m.add_function(wrap_pyfunction!(runs::montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(files::apply_errors, m)?)?;
    m.add_function(wrap_pyfunction!(files::navigate, m)?)?;
    m.add_function(wrap_pyfunction!(files::read_imu, m)?)?;
    m.add_function(wrap_pyfunction!(files::align, m)?)?;
    m.add_function(wrap_pyfunction!(files::allan, m)?)?;
    m.add_function(wrap_pyfunction!(fuse::fuse, m)?)?;
    m.add_function(wrap_pyfunction!(files::write_imu, m)?)?;
    m.add_function(wrap_pyfunction!(runs::montecarlo_part, m)?)?;
    m.add_function(wrap_pyfunction!(runs::montecarlo_merge, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("IMU_COLUMNS", sinsim::report::rows::IMU_COLUMNS.to_vec())?;
    m.add(
        "TRUTH_COLUMNS",
        sinsim::report::rows::TRUTH_COLUMNS.to_vec(),
    )?;
    Ok(())
}
