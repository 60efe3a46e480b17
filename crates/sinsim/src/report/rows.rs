//! The rows of the series files: the columns and units every writer and reader of sinsim's files share.

use crate::attitude::wrap_pi;
use crate::fusion::{FusedSigma, SensorEstimates};
use crate::imu::units::{DEG_PER_HOUR, MICRO_G, PPM};
use crate::records::{GnssFix, ImuIncrement, NavError, TruthState};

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

/// Columns of `gnss.csv` with velocity; without it, the same less the three velocity columns.
pub const GNSS_COLUMNS: [&str; 10] = [
    "t_s",
    "lat_deg",
    "lon_deg",
    "h_m",
    "vE_mps",
    "vN_mps",
    "vU_mps",
    "sigma_E_m",
    "sigma_N_m",
    "sigma_U_m",
];

/// The columns of `gnss.csv` for a receiver that does (or does not) report velocity.
pub fn gnss_columns(velocity: bool) -> Vec<&'static str> {
    GNSS_COLUMNS
        .iter()
        .copied()
        .filter(|c| velocity || !c.starts_with('v'))
        .collect()
}

/// One row of `gnss.csv` (the antenna's position; velocity columns only when `velocity`).
pub fn gnss_row(f: &GnssFix, velocity: bool) -> Vec<f64> {
    let p = &f.position;
    let mut r = vec![
        f.t,
        p.lat.to_degrees(),
        wrap_pi(p.lon).to_degrees(),
        p.height,
    ];
    if velocity {
        let v = f.velocity.map_or([f64::NAN; 3], |v| v.to_array());
        r.extend(v);
    }
    r.extend(f.sigma_position);
    r
}

/// The extra columns of `fused.csv` and `smoothed.csv` after nav.csv's: the bias estimates.
pub const BIAS_COLUMNS: [&str; 6] = [
    "bg_x_dph", "bg_y_dph", "bg_z_dph", "ba_x_ug", "ba_y_ug", "ba_z_ug",
];

/// The extra columns of `fused_errors.csv` and `smoothed_errors.csv` after errors.csv's: the 1σ.
pub const SIGMA_COLUMNS: [&str; 9] = [
    "sigma_att_pitch_deg",
    "sigma_att_roll_deg",
    "sigma_att_yaw_deg",
    "sigma_vel_E_mps",
    "sigma_vel_N_mps",
    "sigma_vel_U_mps",
    "sigma_pos_E_m",
    "sigma_pos_N_m",
    "sigma_pos_U_m",
];

/// Columns `a` then `b`.
pub fn joined(a: &[&'static str], b: &[&'static str]) -> Vec<&'static str> {
    a.iter().chain(b).copied().collect()
}

/// The scale-factor columns of `fused.csv` and `smoothed.csv` with the 21-state filter [ppm].
pub const SCALE_COLUMNS: [&str; 6] = [
    "sg_x_ppm", "sg_y_ppm", "sg_z_ppm", "sa_x_ppm", "sa_y_ppm", "sa_z_ppm",
];

/// The columns of `fused.csv` and `smoothed.csv`: nav.csv's, the biases, and with `scales` the scale
/// factors.
pub fn fused_columns(scales: bool) -> Vec<&'static str> {
    let mut c = joined(&TRUTH_COLUMNS, &BIAS_COLUMNS);
    if scales {
        c.extend(SCALE_COLUMNS);
    }
    c
}

/// One row of `fused.csv`: the solution in nav.csv's columns, then the sensor estimates.
pub fn fused_row(s: &TruthState, e: &SensorEstimates) -> Vec<f64> {
    let mut r = truth_row(s).to_vec();
    r.extend(e.gyro_bias.map(|b| b / DEG_PER_HOUR));
    r.extend(e.accel_bias.map(|b| b / MICRO_G));
    if let Some((g, a)) = e.scale_factors {
        r.extend(g.map(|x| x / PPM));
        r.extend(a.map(|x| x / PPM));
    }
    r
}

/// One row of `fused_errors.csv`: the errors in errors.csv's columns, then the filter's 1σ.
pub fn fused_error_row(e: &NavError, sigma: &FusedSigma) -> Vec<f64> {
    let mut r = error_row(e).to_vec();
    r.extend(sigma.attitude.map(f64::to_degrees));
    r.extend(sigma.velocity);
    r.extend(sigma.position);
    r
}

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
