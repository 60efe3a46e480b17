//! `sinsim.Scenario`: scenarios parsed and checked by the library, and their TOML tables as Python dicts.

use crate::value_error;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sinsim::Scenario;

/// A scenario, checked by the same rules and with the same messages as `sinsim check`.
#[pyclass(name = "Scenario", module = "sinsim._sinsim", frozen)]
#[derive(Clone)]
pub(crate) struct PyScenario {
    pub(crate) inner: Scenario,
}

#[pymethods]
impl PyScenario {
    /// Reads and checks the scenario file at `path` (a `ValueError` with the command line's message
    /// when it is wrong).
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        let text = sinsim::io::read_text(&path, sinsim::scenario::MAX_SCENARIO_BYTES)
            .map_err(value_error)?;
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

    /// The duration of the motion [s] (plans the segments; a `ValueError` if one cannot be flown). The
    /// run's last sample ends on the sample grid, up to one interval before it (`sinsim run` prints
    /// both).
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
pub(crate) fn to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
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

/// The deepest nesting a scenario's tables take: a scenario nests four levels (`[imu.gyro]` holds
/// arrays); a list that holds itself, or a structure thousands deep, would overflow the stack.
const MAX_DEPTH: usize = 32;
/// The most values a scenario's tables hold: 100 000 segments of ten keys; an endless iterable
/// (`itertools.count()`) would grow until the interpreter aborts.
const MAX_VALUES: usize = 2_000_000;

/// A Python object as a TOML value; `at` names the key in messages. Nesting deeper than 32 levels
/// (a list that holds itself) and more than two million values (an endless iterator) are refused.
pub(crate) fn from_py(o: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    let mut budget = MAX_VALUES;
    from_py_within(o, at, 0, &mut budget)
}

fn from_py_within(
    o: &Bound<'_, PyAny>,
    at: &str,
    depth: usize,
    budget: &mut usize,
) -> PyResult<toml::Value> {
    use pyo3::types::{PyBool, PyFloat, PyInt, PyString};
    if depth > MAX_DEPTH {
        return Err(value_error(format!(
            "`{}`: nested deeper than {MAX_DEPTH} levels (a list or dict that holds itself?); a scenario \
             nests at most four",
            short(at)
        )));
    }
    if *budget == 0 {
        return Err(value_error(format!(
            "`{}`: more than {MAX_VALUES} values (an endless iterator?); a scenario of 100 000 segments \
             holds about a million",
            short(at)
        )));
    }
    *budget -= 1;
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
            t.insert(key, from_py_within(&v, &inner, depth + 1, budget)?);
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
            a.push(from_py_within(
                &x?,
                &format!("{at}[{i}]"),
                depth + 1,
                budget,
            )?);
        }
        return Ok(toml::Value::Array(a));
    }
    Err(value_error(format!(
        "`{at}`: {} has no TOML form; allowed: numbers, strings, booleans, lists and dicts",
        o.get_type().name()?
    )))
}

/// A key path for a message: its first 80 characters.
fn short(at: &str) -> String {
    let mut s: String = at.chars().take(80).collect();
    if at.chars().count() > 80 {
        s.push('…');
    }
    s
}
