//! Reference trajectories to compare a navigation solution with: sinsim's `truth.csv` (degrees), or a
//! PSINS `avp` CSV such as `psins-fog-mems/fog_mems_fogavp.csv` (`t_s, pitch_rad, roll_rad, yaw_rad, vE_mps,
//! vN_mps, vU_mps, lat_rad, lon_rad, h_m`; ENU, yaw counter-clockwise). The layout is found from the header.

use super::ReadError;
use crate::attitude::Euler;
use crate::frames::NavVec;
use crate::records::TruthState;

/// The columns of sinsim's `truth.csv`.
pub const TRUTH_COLUMNS: [&str; 10] = [
    "t_s",
    "lat_deg",
    "lon_deg",
    "h_m",
    "vE_mps",
    "vN_mps",
    "vU_mps",
    "pitch_deg",
    "roll_deg",
    "yaw_deg",
];

/// Parses a reference file (layout from its header).
pub fn parse(text: &str, origin: &str) -> Result<Vec<TruthState>, ReadError> {
    let err = |line: Option<usize>, message: String| ReadError {
        origin: origin.to_string(),
        line,
        message,
    };
    let mut lines = text.lines().enumerate();
    let (_, header) = lines.next().ok_or_else(|| err(None, "empty file".into()))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |n: &str| names.iter().position(|c| *c == n);
    enum L {
        Truth([usize; 10]),
        Avp([usize; 10]),
    }
    let need = |cols: [&str; 10]| -> Option<[usize; 10]> {
        let mut ix = [0usize; 10];
        for (i, c) in cols.iter().enumerate() {
            ix[i] = col(c)?;
        }
        Some(ix)
    };
    let layout = if let Some(ix) = need(TRUTH_COLUMNS) {
        L::Truth(ix)
    } else if let Some(ix) = need([
        "t_s",
        "lat_rad",
        "lon_rad",
        "h_m",
        "vE_mps",
        "vN_mps",
        "vU_mps",
        "pitch_rad",
        "roll_rad",
        "yaw_rad",
    ]) {
        L::Avp(ix)
    } else {
        return Err(err(
            Some(1),
            "unknown reference layout: expected sinsim truth.csv columns (t_s, lat_deg, lon_deg, h_m, vE_mps, \
             vN_mps, vU_mps, pitch_deg, roll_deg, yaw_deg) or a PSINS avp CSV (t_s, pitch_rad, roll_rad, yaw_rad, \
             vE_mps, vN_mps, vU_mps, lat_rad, lon_rad, h_m)"
                .into(),
        ));
    };
    let mut out = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let (ix, deg) = match &layout {
            L::Truth(ix) => (ix, true),
            L::Avp(ix) => (ix, false),
        };
        let mut v = [0.0; 10];
        for (i, &c) in ix.iter().enumerate() {
            v[i] = f
                .get(c)
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    err(
                        Some(n + 1),
                        format!("column {} is not a finite number", c + 1),
                    )
                })?;
        }
        let a = |x: f64| if deg { x.to_radians() } else { x };
        out.push(TruthState {
            t: v[0],
            lat: a(v[1]),
            lon: a(v[2]),
            height: v[3],
            vel: NavVec::new(v[4], v[5], v[6]),
            attitude: Euler::new(a(v[7]), a(v[8]), a(v[9])),
        });
    }
    if out.is_empty() {
        return Err(err(None, "no data rows".into()));
    }
    Ok(out)
}
