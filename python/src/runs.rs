//! Simulated runs and Monte Carlo statistics, with the GIL released while they work.

use crate::{files_dict, tables_of, value_error, PyScenario};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sinsim::report::{run_in_memory, RunOptions};
use sinsim::Scenario;

/// Runs `scenario` as `sinsim run` does and returns (tables, summary JSON text): each table a dict of
/// column name → numpy array (handed over without copying), in the file's column order, plus the
/// column order itself under `"__columns__"`. The GIL is released while the run works; every few
/// thousand samples it is taken back to call `progress(done, total)` (if given) and to look for Ctrl-C,
/// which stops the run with KeyboardInterrupt, as an exception raised by `progress` does.
#[pyfunction]
#[pyo3(signature = (scenario, seed=None, rate_hz=None, progress=None))]
pub(crate) fn run<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    seed: Option<u64>,
    rate_hz: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    let seed = crate::checked_seed(seed)?;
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
pub(crate) fn montecarlo<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    runs: u64,
    seed: Option<u64>,
    stat_rate_hz: f64,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let seed = crate::checked_seed(seed)?;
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
pub(crate) fn montecarlo_part<'py>(
    py: Python<'py>,
    toml: &str,
    origin: &str,
    runs: u64,
    k: u64,
    m: u64,
    seed: Option<u64>,
    stat_rate_hz: f64,
) -> PyResult<Bound<'py, pyo3::types::PyBytes>> {
    let seed = crate::checked_seed(seed)?;
    use sinsim::analysis::montecarlo::{monte_carlo_part as part, shard_range};
    use sinsim::report::mc_partial::partial_bytes;
    use sinsim::report::montecarlo::stat_every;
    if m == 0 || k >= m {
        return Err(value_error(format!("shard {k}/{m}; allowed: 0 <= k < m")));
    }
    if runs < 2 {
        return Err(value_error(format!("runs = {runs}; allowed: at least 2")));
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
pub(crate) fn montecarlo_merge<'py>(
    py: Python<'py>,
    parts: Vec<Vec<u8>>,
) -> PyResult<Bound<'py, PyDict>> {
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
