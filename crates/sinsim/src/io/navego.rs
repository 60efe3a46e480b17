//! NaveGo's IMU CSV (its synthetic data set's `imu2.csv`): `t_s, fb_x_mps2, fb_y_mps2, fb_z_mps2,
//! wb_x_radps, wb_y_radps, wb_z_radps` — specific force and angular rate (not increments) at each time
//! stamp, body forward-right-down. Read as increments over (t_{k−1}, t_k] by the trapezoid rule
//! ((ω_{k−1} + ω_k)/2·Δt, second order in Δt), in sinsim's right-forward-up axes.

use super::ReadError;
use crate::frames::BodyVec;
use crate::records::ImuIncrement;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

/// The columns, by name.
pub const COLUMNS: [&str; 7] = [
    "t_s",
    "fb_x_mps2",
    "fb_y_mps2",
    "fb_z_mps2",
    "wb_x_radps",
    "wb_y_radps",
    "wb_z_radps",
];

/// Whether a header line names NaveGo's IMU columns.
pub fn is_header(line: &str) -> bool {
    COLUMNS
        .iter()
        .all(|c| line.split(',').any(|f| f.trim() == *c))
}

/// A streaming reader of NaveGo's IMU CSV.
pub struct NavegoImu<R: BufRead> {
    input: R,
    origin: String,
    index: [usize; 7],
    line_no: usize,
    line: String,
    prev: Option<[f64; 7]>,
    done: bool,
}

/// Opens `path`.
pub fn open(path: &Path) -> Result<NavegoImu<BufReader<File>>, ReadError> {
    let (r, origin) = super::open_buffered(path)?;
    NavegoImu::new(r, &origin)
}

/// Right-forward-up from forward-right-down.
fn rfu(x: f64, y: f64, z: f64) -> BodyVec {
    BodyVec::new(y, x, -z)
}

impl<R: BufRead> NavegoImu<R> {
    /// A reader of `input` (named `origin`); reads the header.
    pub fn new(mut input: R, origin: &str) -> Result<Self, ReadError> {
        let err = |line, message: String| ReadError {
            origin: origin.to_string(),
            line,
            message,
        };
        let mut header = String::new();
        input
            .read_line(&mut header)
            .map_err(|e| err(None, format!("cannot read: {e}")))?;
        let names: Vec<&str> = super::strip_bom(header.trim_end())
            .split(',')
            .map(str::trim)
            .collect();
        let mut index = [0; 7];
        for (i, c) in COLUMNS.iter().enumerate() {
            index[i] = names.iter().position(|n| n == c).ok_or_else(|| {
                err(
                    Some(1),
                    format!(
                        "NaveGo IMU CSV without column `{c}`; needs {}",
                        COLUMNS.join(", ")
                    ),
                )
            })?;
        }
        Ok(Self {
            input,
            origin: origin.to_string(),
            index,
            line_no: 1,
            line: String::new(),
            prev: None,
            done: false,
        })
    }

    fn row(&mut self) -> Result<Option<[f64; 7]>, ReadError> {
        loop {
            self.line.clear();
            let n = self
                .input
                .read_line(&mut self.line)
                .map_err(|e| ReadError {
                    origin: self.origin.clone(),
                    line: None,
                    message: format!("cannot read: {e}"),
                })?;
            if n == 0 {
                return Ok(None);
            }
            self.line_no += 1;
            if self.line.trim().is_empty() {
                continue;
            }
            let f: Vec<&str> = self.line.trim_end().split(',').map(str::trim).collect();
            let mut v = [0.0; 7];
            for (i, &c) in self.index.iter().enumerate() {
                v[i] = f
                    .get(c)
                    .and_then(|s| s.parse::<f64>().ok())
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| ReadError {
                        origin: self.origin.clone(),
                        line: Some(self.line_no),
                        message: format!("column {} is not a finite number", c + 1),
                    })?;
            }
            return Ok(Some(v));
        }
    }

    /// The time of the first row, read (and kept) if not yet: the start of the first interval.
    pub fn start_time(&mut self) -> Result<f64, ReadError> {
        if self.prev.is_none() {
            self.prev = self.row()?;
        }
        self.prev.map(|p| p[0]).ok_or_else(|| ReadError {
            origin: self.origin.clone(),
            line: None,
            message: "no data rows".into(),
        })
    }
}

impl<R: BufRead> Iterator for NavegoImu<R> {
    type Item = Result<ImuIncrement, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let step = (|| -> Result<Option<ImuIncrement>, ReadError> {
            if self.prev.is_none() {
                self.prev = self.row()?;
            }
            let Some(p) = self.prev else { return Ok(None) };
            let Some(v) = self.row()? else {
                return Ok(None);
            };
            let dt = v[0] - p[0];
            if dt <= 0.0 {
                return Err(ReadError {
                    origin: self.origin.clone(),
                    line: Some(self.line_no),
                    message: format!(
                        "time {} s does not increase (previous row {} s)",
                        v[0], p[0]
                    ),
                });
            }
            let mean = |i: usize| 0.5 * (p[i] + v[i]) * dt;
            self.prev = Some(v);
            Ok(Some(ImuIncrement {
                t: v[0],
                dt,
                dtheta: rfu(mean(4), mean(5), mean(6)),
                dvel: rfu(mean(1), mean(2), mean(3)),
            }))
        })();
        match step {
            Ok(Some(s)) => Some(Ok(s)),
            Ok(None) => {
                self.done = true;
                None
            }
            Err(e) => {
                self.done = true;
                Some(Err(e))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_become_trapezoid_increments_in_rfu() {
        let text = "t_s,fb_x_mps2,fb_y_mps2,fb_z_mps2,wb_x_radps,wb_y_radps,wb_z_radps\n\
                    0,1,2,-9.8,0.1,0.2,0.3\n0.01,3,2,-9.8,0.3,0.2,0.1\n";
        let mut r = NavegoImu::new(text.as_bytes(), "t").unwrap();
        assert_eq!(r.start_time().unwrap(), 0.0);
        let s: Vec<ImuIncrement> = r.map(Result::unwrap).collect();
        assert_eq!(s.len(), 1);
        // Forward (x_frd) 2 m/s² mean over 10 ms is y_rfu 0.02 m/s; down −9.8 is up +0.098.
        let dv = s[0].dvel.to_array();
        assert!((dv[1] - 0.02).abs() < 1e-15 && (dv[0] - 0.02).abs() < 1e-15);
        assert!((dv[2] - 0.098).abs() < 1e-15);
        let w = s[0].dtheta.to_array();
        assert!((w[1] - 0.002).abs() < 1e-15 && (w[2] + 0.002).abs() < 1e-15);
    }
}
