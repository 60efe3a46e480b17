//! The rows of the series files: the columns and units every writer and reader of sinsim's files share.

use crate::attitude::wrap_pi;
use crate::records::{ImuIncrement, NavError, TruthState};

/// Columns of `truth.csv` and `nav.csv` (the layout the reference reader accepts).
pub const TRUTH_COLUMNS: [&str; 10] = crate::io::reference::TRUTH_COLUMNS;
/// Columns of `imu_ideal.csv` and `imu.csv` (the layout the IMU CSV reader requires).
pub const IMU_COLUMNS: [&str; 7] = crate::io::imu_csv::COLUMNS;

/// Columns of `errors.csv` (navigation minus truth).
pub const ERROR_COLUMNS: [&str; 14] = [
    "t_s",
    "att_pitch_deg",
    "att_roll_deg",
    "att_yaw_deg",
    "vel_E_mps",
    "vel_N_mps",
    "vel_U_mps",
    "pos_E_m",
    "pos_N_m",
    "pos_U_m",
    "pos_horizontal_m",
    "phi_E_deg",
    "phi_N_deg",
    "phi_U_deg",
];

/// One row of `truth.csv`: degrees, longitude, roll and yaw wrapped to (−180°, 180°].
pub fn truth_row(s: &TruthState) -> [f64; 10] {
    let [pitch, roll, yaw] = s.attitude.to_degrees_wrapped();
    // `+ 0.0` turns −0.0 (e.g. −v·sin ψ at rest) into 0.0 so files do not show "-0.0".
    [
        s.t,
        s.lat.to_degrees(),
        wrap_pi(s.lon).to_degrees(),
        s.height,
        s.vel.x() + 0.0,
        s.vel.y() + 0.0,
        s.vel.z() + 0.0,
        pitch + 0.0,
        roll + 0.0,
        yaw + 0.0,
    ]
}

/// One row of an IMU file.
pub fn imu_row(s: &ImuIncrement) -> [f64; 7] {
    let (w, v) = (s.dtheta.to_array(), s.dvel.to_array());
    [s.t, w[0], w[1], w[2], v[0], v[1], v[2]]
}

/// One row of `errors.csv`.
pub fn error_row(e: &NavError) -> [f64; 14] {
    // `+ 0.0` turns −0.0 into 0.0 (as in truth rows).
    let d = |x: f64| x.to_degrees() + 0.0;
    [
        e.t,
        d(e.attitude[0]),
        d(e.attitude[1]),
        d(e.attitude[2]),
        e.velocity[0] + 0.0,
        e.velocity[1] + 0.0,
        e.velocity[2] + 0.0,
        e.position[0] + 0.0,
        e.position[1] + 0.0,
        e.position[2] + 0.0,
        e.horizontal,
        d(e.misalignment[0]),
        d(e.misalignment[1]),
        d(e.misalignment[2]),
    ]
}

/// An error as a JSON object with the columns of `errors.csv`.
pub fn error_json(e: &NavError) -> serde_json::Value {
    serde_json::Value::Object(
        ERROR_COLUMNS
            .iter()
            .zip(error_row(e))
            .map(|(k, v)| (k.to_string(), serde_json::json!(v)))
            .collect(),
    )
}
