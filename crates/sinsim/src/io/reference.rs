//! Reference trajectories to compare a navigation solution with: sinsim's `truth.csv` (degrees), or a
//! PSINS `avp` CSV such as `psins-fog-mems/fog_mems_fogavp.csv` (`t_s, pitch_rad, roll_rad, yaw_rad, vE_mps,
//! vN_mps, vU_mps, lat_rad, lon_rad, h_m`; ENU, yaw counter-clockwise), or a NED reference such as NaveGo's
//! `ref.csv` (`t_s, lat_rad, lon_rad, h_m, vN_mps, vE_mps, vD_mps, roll_rad, pitch_rad, yaw_rad`; body
//! forward-right-down, yaw clockwise; converted). The layout is found from the header.

use super::ReadError;
use crate::attitude::Euler;
use crate::frames::NavVec;
use crate::records::TruthState;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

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

/// The columns of a PSINS avp CSV, in the order of [`TRUTH_COLUMNS`]' quantities.
const AVP_COLUMNS: [&str; 10] = [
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
];

/// The columns of a NED reference (NaveGo's `ref.csv`: radians, NED velocity, body forward-right-down,
/// yaw clockwise), in the order of [`TRUTH_COLUMNS`]' quantities (the vertical is `vD_mps`).
const NED_COLUMNS: [&str; 10] = [
    "t_s",
    "lat_rad",
    "lon_rad",
    "h_m",
    "vE_mps",
    "vN_mps",
    "vD_mps",
    "pitch_rad",
    "roll_rad",
    "yaw_rad",
];

/// Parses a whole reference file (layout from its header).
pub fn parse(text: &str, origin: &str) -> Result<Vec<TruthState>, ReadError> {
    ReferenceReader::new(text.as_bytes(), origin)?.collect()
}

/// Opens a reference file for streaming.
pub fn open(path: &Path) -> Result<ReferenceReader<BufReader<File>>, ReadError> {
    let (r, origin) = super::open_buffered(path)?;
    ReferenceReader::new(r, &origin)
}

/// The two layouts: the column of each of the ten values, and whether angles are in degrees.
#[derive(Debug, Clone, Copy)]
struct Layout {
    index: [usize; 10],
    degrees: bool,
    ned: bool,
}

/// A streaming reader of a reference trajectory: an iterator over its states, one row held at a time.
pub struct ReferenceReader<R: BufRead> {
    input: R,
    origin: String,
    layout: Layout,
    line_no: usize,
    line: String,
    rows: u64,
    prev_t: Option<f64>,
    done: bool,
}

impl<R: BufRead> ReferenceReader<R> {
    /// A reader of `input` (named `origin` in messages); reads the header.
    pub fn new(mut input: R, origin: &str) -> Result<Self, ReadError> {
        let err = |line: Option<usize>, message: String| ReadError {
            origin: origin.to_string(),
            line,
            message,
        };
        let mut header = String::new();
        let n = input
            .read_line(&mut header)
            .map_err(|e| err(None, format!("cannot read: {e}")))?;
        if n == 0 {
            return Err(err(None, "empty file".into()));
        }
        if super::cr_only(&header) {
            return Err(err(None, super::CR_ONLY.into()));
        }
        let names: Vec<&str> = super::strip_bom(header.trim_end())
            .split(',')
            .map(str::trim)
            .collect();
        let need = |cols: [&str; 10]| -> Option<[usize; 10]> {
            let mut ix = [0usize; 10];
            for (i, c) in cols.iter().enumerate() {
                ix[i] = names.iter().position(|n| n == c)?;
            }
            Some(ix)
        };
        let layout = if let Some(index) = need(TRUTH_COLUMNS) {
            Layout {
                index,
                degrees: true,
                ned: false,
            }
        } else if let Some(index) = need(AVP_COLUMNS) {
            Layout {
                index,
                degrees: false,
                ned: false,
            }
        } else if let Some(index) = need(NED_COLUMNS) {
            Layout {
                index,
                degrees: false,
                ned: true,
            }
        } else {
            return Err(err(
                Some(1),
                "unknown reference layout: expected sinsim truth.csv columns (t_s, lat_deg, lon_deg, h_m, vE_mps, \
                 vN_mps, vU_mps, pitch_deg, roll_deg, yaw_deg), a PSINS avp CSV (t_s, pitch_rad, roll_rad, yaw_rad, \
                 vE_mps, vN_mps, vU_mps, lat_rad, lon_rad, h_m) or a NED reference (t_s, lat_rad, lon_rad, h_m, \
                 vN_mps, vE_mps, vD_mps, roll_rad, pitch_rad, yaw_rad)"
                    .into(),
            ));
        };
        Ok(Self {
            input,
            origin: origin.to_string(),
            layout,
            line_no: 1,
            line: String::new(),
            rows: 0,
            prev_t: None,
            done: false,
        })
    }

    fn err(&self, line: Option<usize>, message: String) -> ReadError {
        ReadError {
            origin: self.origin.clone(),
            line,
            message,
        }
    }

    fn step(&mut self) -> Result<Option<TruthState>, ReadError> {
        loop {
            self.line.clear();
            let n = self
                .input
                .read_line(&mut self.line)
                .map_err(|e| self.err(None, format!("cannot read: {e}")))?;
            if n == 0 {
                if self.rows == 0 {
                    return Err(self.err(None, "no data rows".into()));
                }
                return Ok(None);
            }
            self.line_no += 1;
            if self.line.trim().is_empty() {
                continue;
            }
            let f: Vec<&str> = self.line.trim_end().split(',').map(str::trim).collect();
            let mut v = [0.0; 10];
            for (i, &c) in self.layout.index.iter().enumerate() {
                v[i] = f
                    .get(c)
                    .and_then(|s| s.parse::<f64>().ok())
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        self.err(
                            Some(self.line_no),
                            format!("column {} is not a finite number", c + 1),
                        )
                    })?;
            }
            let deg = self.layout.degrees;
            let a = |x: f64| if deg { x.to_radians() } else { x };
            let lat = a(v[1]);
            if lat.abs() >= std::f64::consts::FRAC_PI_2 {
                return Err(self.err(
                    Some(self.line_no),
                    format!(
                        "latitude {}° out of range; allowed: -90 < latitude < 90",
                        lat.to_degrees()
                    ),
                ));
            }
            if let Some(p) = self.prev_t {
                if v[0] <= p {
                    return Err(self.err(
                        Some(self.line_no),
                        format!("time {} s does not increase (previous row {p} s)", v[0]),
                    ));
                }
            }
            self.prev_t = Some(v[0]);
            self.rows += 1;
            let (vu, attitude) = if self.layout.ned {
                (-v[6], super::kfgins::from_ned_euler(v[8], v[7], v[9]))
            } else {
                (v[6], Euler::new(a(v[7]), a(v[8]), a(v[9])))
            };
            return Ok(Some(TruthState {
                t: v[0],
                lat: a(v[1]),
                lon: a(v[2]),
                height: v[3],
                vel: NavVec::new(v[4], v[5], vu),
                attitude,
            }));
        }
    }
}

impl<R: BufRead> Iterator for ReferenceReader<R> {
    type Item = Result<TruthState, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let r = self.step().transpose();
        if !matches!(r, Some(Ok(_))) {
            self.done = true;
        }
        r
    }
}
