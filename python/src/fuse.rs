//! The GNSS/INS filter on a user's own data, as `sinsim fuse` runs it.

use crate::{increments, tables_of, truth_of, value_error, PyScenario};
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The GNSS/INS filter (and smoother) on your own data, as `sinsim fuse` runs it: `imu` an (n, 7)
/// array of increments, `gnss` the text of a fix file (a CSV whose header names its columns, or KF-GINS
/// positions), `model` the scenario whose `[imu]`, `[nav]`, `[gnss]`, `[fusion]`, `[output]` set the
/// filter, `init` a truth row at the start of the first IMU interval, `truth` an (m, 10) array of truth
/// rows to compare with (interpolated to the stored rows inside its span), `outages` [start, end] pairs
/// besides the model's, `align` = "gnss" to start from an in-motion alignment (the default without
/// `init` and `truth`), `mount` the IMU's mounting rotation vector in the reference's body [rad].
/// Without `init`, the start is the reference at the first IMU sample inside its span. Returns
/// (tables, summary JSON).
#[pyfunction]
#[pyo3(signature = (imu, gnss, model, init=None, truth=None, outages=None, align=None, mount=None, align_window_s=60.0))]
#[allow(clippy::too_many_arguments)] // sinsim fuse's options, each needed once
pub(crate) fn fuse<'py>(
    py: Python<'py>,
    imu: PyReadonlyArray2<'py, f64>,
    gnss: &str,
    model: &PyScenario,
    init: Option<[f64; 10]>,
    truth: Option<PyReadonlyArray2<'py, f64>>,
    outages: Option<Vec<[f64; 2]>>,
    align: Option<&str>,
    mount: Option<[f64; 3]>,
    align_window_s: f64,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    use sinsim::align::InMotionSettings;
    use sinsim::io::gnss_file::{self, SigmaOverride};
    use sinsim::io::imu_file::InMemory;
    use sinsim::io::reference::Parts;
    use sinsim::report::{fuse_in_memory, FuseInputs, FuseStart, ImuFileInfo, Reference, Stream};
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
            for (k, r) in rows.iter().enumerate() {
                crate::check_truth_row(&format!("truth row {k}"), r)?;
            }
            if let Some(k) = rows.windows(2).position(|w| w[1][0] <= w[0][0]) {
                return Err(value_error(format!(
                    "truth row {}: time {} s does not increase",
                    k + 1,
                    rows[k + 1][0]
                )));
            }
            Some(rows.iter().map(|r| truth_of(r)).collect())
        }
    };
    if let Some(m) = mount {
        if m.iter()
            .any(|x| !(x.is_finite() && x.abs() <= std::f64::consts::PI))
        {
            return Err(value_error(format!(
                "mount = {m:?}; allowed: finite, each within ±π rad"
            )));
        }
    }
    if !(align_window_s.is_finite() && (1.0..=3600.0).contains(&align_window_s)) {
        return Err(value_error(format!(
            "align_window_s = {align_window_s}; allowed: 1 to 3600 s"
        )));
    }
    let aligned = InMotionSettings {
        window_s: Some(align_window_s),
        ..InMotionSettings::default()
    };
    let start = match (init, align, &reference) {
        (Some(_), Some(_), _) => {
            return Err(value_error("init and align both give the start; give one"))
        }
        (Some(r), None, _) => {
            crate::check_truth_row("init", &r)?;
            FuseStart::State(sinsim::NavState::from_truth(&truth_of(&r)))
        }
        (None, Some("gnss"), _) | (None, None, None) => FuseStart::Align(aligned),
        (None, Some(other), _) => {
            return Err(value_error(format!(
                "align = {other:?}; allowed: \"gnss\" (or None)"
            )))
        }
        (None, None, Some(_)) => FuseStart::Reference,
    };
    let model = model.inner.clone();
    let outages = outages.unwrap_or_default();
    let (result, _) = py.detach(move || {
        let imu = Box::new(InMemory(samples.into_iter().map(Ok)));
        let truth = reference.map(|rows| {
            let s: Stream<sinsim::TruthState> = Box::new(rows.into_iter().map(Ok));
            Reference {
                rows: s,
                parts: Parts {
                    velocity: true,
                    attitude: true,
                },
                name: "<truth>".to_string(),
            }
        });
        let inputs = FuseInputs {
            imu,
            imu_file: ImuFileInfo {
                name: "<array>".into(),
                format: "array".into(),
                axes: "right,forward,up".into(),
                time_offset_s: 0.0,
            },
            fixes,
            gnss_file: "<gnss>".into(),
            outages,
            truth,
            start,
            mount,
            remove_bias: ([0.0; 3], [0.0; 3]),
            model,
            figures: false,
        };
        (fuse_in_memory(inputs, &mut |_| true), ())
    });
    let (_, memory) = result.map_err(value_error)?;
    tables_of(py, memory)
}
