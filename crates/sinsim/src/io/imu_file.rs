//! One IMU file layer for every command: the formats by name, detection from the content, and a
//! streaming reader — an iterator over a [`BufRead`] that holds one row at a time — so that navigating
//! or corrupting a file of any size runs in constant memory.
//!
//! The whole-file parsers of the sibling modules stay as the plain statement of each format; the reader
//! here gives the same increments (checked by property tests on random files).

use super::psins::PSINS_G0;
use super::ReadError;
use crate::frames::BodyVec;
use crate::imu::units::ARCSEC;
use crate::names::Named;
use crate::records::ImuIncrement;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

/// The IMU increment file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImuFileFormat {
    /// sinsim's IMU CSV (`t_s,dtheta_*_rad,dv_*_mps`, columns by name), also the psins-fog-mems set.
    Csv,
    /// PSINS `[wm, vm, t]` text: Δθ x y z, Δv x y z, t; right-forward-up.
    Psins,
    /// PSINS's count log (`.imu`): three header lines (initial state, interval, scale factors), then
    /// integer counts.
    PsinsLog,
    /// KF-GINS text: t, Δθ x y z, Δv x y z; forward-right-down (converted to right-forward-up).
    KfGins,
}

impl Named for ImuFileFormat {
    const ALL: &'static [(&'static str, Self)] = &[
        ("csv", ImuFileFormat::Csv),
        ("psins", ImuFileFormat::Psins),
        ("psins-log", ImuFileFormat::PsinsLog),
        ("kfgins", ImuFileFormat::KfGins),
    ];
}

impl ImuFileFormat {
    /// The format named `name`, also by the spellings earlier versions used (`own` for `csv`, `psins` for
    /// the count log where the command read only that, with `legacy_psins_is_log`).
    pub fn parse(name: &str, legacy_psins_is_log: bool) -> Result<Self, String> {
        match name {
            "own" => Ok(ImuFileFormat::Csv),
            "psins" if legacy_psins_is_log => Ok(ImuFileFormat::PsinsLog),
            _ => Self::from_name(name).ok_or_else(|| {
                format!(
                    "IMU file format `{name}` is unknown; allowed: {}",
                    Self::allowed()
                )
            }),
        }
    }

    /// The format of a file from its first lines (comments included): a header naming sinsim's columns
    /// is `csv`; `%` comments followed by three numeric header lines of 6+ numbers and rows of 6–7
    /// numbers is a count log; rows of 7 numbers are `kfgins` when the first column is the time and
    /// `psins` when the last is (the time increases by a step constant to 5 %, and more nearly constant
    /// than the other candidate's). `None` when it cannot tell.
    pub fn detect(head: &[String]) -> Option<Self> {
        let data: Vec<&str> = head
            .iter()
            .map(|l| l.trim())
            .filter(|l| !l.is_empty() && !l.starts_with('%') && !l.starts_with('#'))
            .collect();
        let first = data.first()?;
        if super::imu_csv::COLUMNS
            .iter()
            .all(|c| first.split(',').any(|f| f.trim() == *c))
        {
            return Some(ImuFileFormat::Csv);
        }
        let rows: Vec<Vec<f64>> = data
            .iter()
            .map(|l| {
                l.split(|c: char| c == ',' || c.is_whitespace())
                    .filter(|f| !f.is_empty())
                    .map(|f| f.parse::<f64>())
                    .collect::<Result<Vec<_>, _>>()
            })
            .skip_while(|r| r.is_err()) // a header line of another tool
            .map_while(Result::ok)
            .collect();
        if rows.len() < 3 {
            return None;
        }
        // A count log: the third header line holds the scale factors and the data rows are integers.
        let counts = rows[3..]
            .iter()
            .all(|r| (6..=7).contains(&r.len()) && r.iter().all(|x| x.fract() == 0.0));
        if rows.len() >= 4 && rows[..3].iter().all(|r| r.len() >= 6) && counts {
            return Some(ImuFileFormat::PsinsLog);
        }
        if rows.iter().all(|r| r.len() >= 7) {
            // The time column increases by a (nearly) constant step; of the two candidates, the one whose
            // step varies least (a data column can rise steadily for a while too, but not to rounding).
            let spread = |c: usize| {
                let d: Vec<f64> = rows.windows(2).map(|w| w[1][c] - w[0][c]).collect();
                if !d.iter().all(|x| *x > 0.0) {
                    return f64::INFINITY;
                }
                let (lo, hi) = d
                    .iter()
                    .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(*x), b.max(*x)));
                (hi - lo) / lo
            };
            let (first, last) = (spread(0), spread(6));
            if first.min(last) <= 0.05 {
                return Some(if first <= last {
                    ImuFileFormat::KfGins
                } else {
                    ImuFileFormat::Psins
                });
            }
        }
        None
    }
}

/// The header of a PSINS count log: the initial state it records.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PsinsLogHeader {
    /// Initial [pitch, roll, yaw] [deg] (PSINS marks it "maybe inaccurate").
    pub attitude_deg: [f64; 3],
    /// Initial velocity [E, N, U] [m/s].
    pub velocity_mps: [f64; 3],
    /// Latitude, longitude [deg], height [m].
    pub position: [f64; 3],
    /// Time of the start [s].
    pub t0: f64,
    /// Sampling interval [s].
    pub interval_s: f64,
    /// Local gravity written in the header [m/s²].
    pub gravity_mps2: f64,
    /// Gyro scale [rad/count] and accelerometer scale [m/s per count].
    scales: [f64; 6],
}

/// How a format's rows become increments.
#[derive(Debug, Clone)]
enum Rows {
    /// sinsim's CSV: the header's column indices of the seven values, and the header's field count.
    Csv { index: [usize; 7], fields: usize },
    /// A text layout (PSINS `[wm, vm, t]` or KF-GINS).
    Text(ImuFileFormat),
    /// A count log: its header and the number of rows read.
    Log(PsinsLogHeader, u64),
}

/// A streaming reader of an IMU file: an iterator over its increments, one row held at a time.
///
/// The interval of each row is the time since the previous row; the first row's interval is the one
/// the whole-file parsers give (held back until the second row is read).
pub struct ImuReader<R: BufRead> {
    input: R,
    origin: String,
    format: ImuFileFormat,
    rows: Rows,
    line_no: usize,
    line: String,
    /// Lines read ahead (for detection) that are still to be parsed.
    pending: std::collections::VecDeque<String>,
    /// The first row, held until the second gives its interval.
    first: Option<(f64, [f64; 6])>,
    /// The second row's increment, given out after the first's.
    queued: Option<ImuIncrement>,
    prev_t: Option<f64>,
    /// The second row's time minus the first's: the reference for gaps.
    first_interval: Option<f64>,
    count: u64,
    done: bool,
    header_skipped: bool,
}

/// Lines read ahead to detect a format.
const DETECT_LINES: usize = 40;

use super::finite_numbers as numbers;

/// Opens `path` as an IMU file, in `format` or (when `None`) the one its content shows.
pub fn open(
    path: &Path,
    format: Option<ImuFileFormat>,
) -> Result<ImuReader<BufReader<File>>, ReadError> {
    let (r, origin) = super::open_buffered(path)?;
    ImuReader::new(r, &origin, format)
}

impl<R: BufRead> ImuReader<R> {
    /// A reader of `input` (named `origin` in messages) in `format`, or the detected one.
    pub fn new(
        mut input: R,
        origin: &str,
        format: Option<ImuFileFormat>,
    ) -> Result<Self, ReadError> {
        let err = |line: Option<usize>, message: String| ReadError {
            origin: origin.to_string(),
            line,
            message,
        };
        let mut pending = std::collections::VecDeque::new();
        let format = match format {
            Some(f) => f,
            None => {
                let mut s = String::new();
                while pending.len() < DETECT_LINES {
                    s.clear();
                    let n = input
                        .read_line(&mut s)
                        .map_err(|e| err(None, format!("cannot read: {e}")))?;
                    if n == 0 {
                        break;
                    }
                    if pending.is_empty() && super::cr_only(&s) {
                        return Err(err(None, super::CR_ONLY.into()));
                    }
                    let l = s.trim_end_matches(['\n', '\r']);
                    let l = if pending.is_empty() {
                        super::strip_bom(l)
                    } else {
                        l
                    };
                    pending.push_back(l.to_string());
                }
                let head: Vec<String> = pending.iter().cloned().collect();
                ImuFileFormat::detect(&head).ok_or_else(|| {
                    err(
                        None,
                        format!(
                            "cannot tell the IMU file format from its first lines; give --format ({})",
                            ImuFileFormat::allowed()
                        ),
                    )
                })?
            }
        };
        let mut r = Self {
            input,
            origin: origin.to_string(),
            format,
            rows: Rows::Text(format),
            line_no: 0,
            line: String::new(),
            pending,
            first: None,
            queued: None,
            prev_t: None,
            first_interval: None,
            count: 0,
            done: false,
            header_skipped: false,
        };
        r.rows = match format {
            ImuFileFormat::Csv => r.csv_header()?,
            ImuFileFormat::PsinsLog => Rows::Log(r.log_header()?, 0),
            f => Rows::Text(f),
        };
        Ok(r)
    }

    /// The format being read.
    pub fn format(&self) -> ImuFileFormat {
        self.format
    }

    /// The header of a PSINS count log (the initial state it records), for that format.
    pub fn psins_header(&self) -> Option<&PsinsLogHeader> {
        match &self.rows {
            Rows::Log(h, _) => Some(h),
            _ => None,
        }
    }

    fn err(&self, line: Option<usize>, message: String) -> ReadError {
        ReadError {
            origin: self.origin.clone(),
            line,
            message,
        }
    }

    /// The next line (1-based number and text), or `None` at the end.
    fn next_line(&mut self) -> Result<Option<(usize, String)>, ReadError> {
        self.line_no += 1;
        if let Some(l) = self.pending.pop_front() {
            let l = if self.line_no == 1 {
                super::strip_bom(&l).to_string()
            } else {
                l
            };
            return Ok(Some((self.line_no, l)));
        }
        self.line.clear();
        let n = self
            .input
            .read_line(&mut self.line)
            .map_err(|e| self.err(None, format!("cannot read: {e}")))?;
        if n == 0 {
            return Ok(None);
        }
        if self.line_no == 1 && super::cr_only(&self.line) {
            return Err(self.err(None, super::CR_ONLY.into()));
        }
        let l = self.line.trim_end_matches(['\n', '\r']);
        let l = if self.line_no == 1 {
            super::strip_bom(l)
        } else {
            l
        };
        Ok(Some((self.line_no, l.to_string())))
    }

    fn csv_header(&mut self) -> Result<Rows, ReadError> {
        let Some((_, header)) = self.next_line()? else {
            return Err(self.err(None, "empty file; expected a header row".into()));
        };
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let cols = super::imu_csv::COLUMNS;
        let mut index = [0usize; 7];
        for (i, col) in cols.iter().enumerate() {
            index[i] = names.iter().position(|n| n == col).ok_or_else(|| {
                self.err(
                    Some(1),
                    format!(
                        "missing column `{col}`; an IMU CSV needs the columns {}",
                        cols.join(",")
                    ),
                )
            })?;
        }
        Ok(Rows::Csv {
            index,
            fields: names.len(),
        })
    }

    fn log_header(&mut self) -> Result<PsinsLogHeader, ReadError> {
        let mut lines = Vec::new();
        let whats = [
            ("pitch, roll, yaw, VE, VN, VU", 6),
            ("lat, lon, height, t0, interval [ms], g", 6),
            ("the six scale factors", 6),
        ];
        for (what, len) in whats {
            let (n, l) = loop {
                match self.next_line()? {
                    None => {
                        return Err(
                            self.err(None, format!("ends before the header line with {what}"))
                        )
                    }
                    Some((_, l)) if l.trim_start().starts_with('%') || l.trim().is_empty() => {}
                    Some(x) => break x,
                }
            };
            let v = numbers(&l).map_err(|m| self.err(Some(n), m))?;
            if v.len() < len {
                return Err(self.err(
                    Some(n),
                    format!(
                        "header line with {what} has {} numbers; expected {len}",
                        v.len()
                    ),
                ));
            }
            lines.push(v);
        }
        let (h1, h2, h3) = (&lines[0], &lines[1], &lines[2]);
        let dt = h2[4] * 1e-3;
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(self.err(None, format!("sampling interval {} ms must be > 0", h2[4])));
        }
        let ug_s = 1e-6 * PSINS_G0;
        Ok(PsinsLogHeader {
            attitude_deg: [h1[0], h1[1], h1[2]],
            velocity_mps: [h1[3], h1[4], h1[5]],
            position: [h2[0], h2[1], h2[2]],
            t0: h2[3],
            interval_s: dt,
            gravity_mps2: h2[5],
            scales: [
                h3[0] * ARCSEC,
                h3[1] * ARCSEC,
                h3[2] * ARCSEC,
                h3[3] * ug_s,
                h3[4] * ug_s,
                h3[5] * ug_s,
            ],
        })
    }

    /// The next data row as (time, six values in right-forward-up), or `None` at the end.
    fn next_row(&mut self) -> Result<Option<(f64, [f64; 6])>, ReadError> {
        loop {
            let Some((n, line)) = self.next_line()? else {
                return Ok(None);
            };
            let t = line.trim();
            match &mut self.rows {
                Rows::Csv { index, fields } => {
                    if t.is_empty() {
                        continue;
                    }
                    let f: Vec<&str> = line.split(',').map(str::trim).collect();
                    if f.len() != *fields {
                        let m = format!("{} fields, but the header has {fields}", f.len());
                        return Err(self.err(Some(n), m));
                    }
                    let mut v = [0.0; 7];
                    let cols = super::imu_csv::COLUMNS;
                    for (i, &ix) in index.iter().enumerate() {
                        v[i] = f[ix].parse::<f64>().map_err(|_| ReadError {
                            origin: self.origin.clone(),
                            line: Some(n),
                            message: format!("`{}` in column `{}` is not a number", f[ix], cols[i]),
                        })?;
                        if !v[i].is_finite() {
                            let m =
                                format!("column `{}` holds {}, not a finite number", cols[i], v[i]);
                            return Err(self.err(Some(n), m));
                        }
                    }
                    return Ok(Some((v[0], [v[1], v[2], v[3], v[4], v[5], v[6]])));
                }
                Rows::Text(layout) => {
                    let layout = *layout;
                    if t.is_empty() || t.starts_with('%') || t.starts_with('#') {
                        continue;
                    }
                    let v = match numbers(t) {
                        Ok(v) => v,
                        Err(_) if n == 1 && !self.header_skipped && super::is_header(t) => {
                            self.header_skipped = true;
                            continue; // a header
                        }
                        Err(m) => return Err(self.err(Some(n), format!("{m}: `{t}`"))),
                    };
                    if v.len() < 7 {
                        let cols = if layout == ImuFileFormat::KfGins {
                            "t, Δθ x y z, Δv x y z"
                        } else {
                            "Δθ x y z, Δv x y z, t"
                        };
                        let m = format!("{} fields; a row has 7 ({cols})", v.len());
                        return Err(self.err(Some(n), m));
                    }
                    return Ok(Some(if layout == ImuFileFormat::KfGins {
                        (v[0], [v[2], v[1], -v[3], v[5], v[4], -v[6]])
                    } else {
                        (v[6], [v[0], v[1], v[2], v[3], v[4], v[5]])
                    }));
                }
                Rows::Log(h, k) => {
                    if t.is_empty() || t.starts_with('%') {
                        continue;
                    }
                    *k += 1;
                    let (h, k, dt) = (*h, *k, h.interval_s);
                    let v = numbers(t).map_err(|m| self.err(Some(n), m))?;
                    if v.len() < 6 {
                        let m = format!(
                            "{} columns; a sample row has 6 counts (gyro x y z, accel x y z)",
                            v.len()
                        );
                        return Err(self.err(Some(n), m));
                    }
                    let s = h.scales;
                    let time = h.t0 + k as f64 * dt;
                    return Ok(Some((
                        time,
                        [
                            v[0] * s[0],
                            v[1] * s[1],
                            v[2] * s[2],
                            v[3] * s[3],
                            v[4] * s[4],
                            v[5] * s[5],
                        ],
                    )));
                }
            }
        }
    }

    fn increment(t: f64, dt: f64, d: [f64; 6]) -> ImuIncrement {
        ImuIncrement {
            t,
            dt,
            dtheta: BodyVec::new(d[0], d[1], d[2]),
            dvel: BodyVec::new(d[3], d[4], d[5]),
        }
    }

    fn step(&mut self) -> Result<Option<ImuIncrement>, ReadError> {
        if let Some(q) = self.queued.take() {
            return Ok(Some(q));
        }
        if let Rows::Log(h, _) = &self.rows {
            // Every interval of a count log is the header's.
            let dt = h.interval_s;
            return match self.next_row()? {
                Some((t, d)) => {
                    self.count += 1;
                    Ok(Some(Self::increment(t, dt, d)))
                }
                None if self.count == 0 => {
                    Err(self.err(None, "no sample rows after the header".into()))
                }
                None => Ok(None),
            };
        }
        let Some((t, d)) = self.next_row()? else {
            if self.count < 2 {
                let m = format!("{} data rows; at least 2 are needed", self.count);
                return Err(self.err(None, m));
            }
            return Ok(None);
        };
        if let Some(p) = self.prev_t {
            if let Some(first) = self.first_interval {
                if let Some(m) = super::gap(t, t - p, first) {
                    return Err(self.err(Some(self.line_no), m));
                }
            }
            if t <= p {
                let m = format!("time {t} s does not increase (previous row {p} s)");
                return Err(self.err(Some(self.line_no), m));
            }
        }
        self.count += 1;
        let prev = self.prev_t.replace(t);
        match (self.count, prev) {
            (1, _) => {
                // Held until the second row gives the spacing.
                self.first = Some((t, d));
                self.step()
            }
            (2, Some(t0)) => {
                let (_, d0) = self.first.take().expect("the first row is held");
                let spacing = t - t0;
                self.first_interval = Some(spacing);
                // A CSV that starts at its own spacing began at t = 0 (as sinsim's files do).
                let first_dt = match self.format {
                    ImuFileFormat::Csv if (t0 - spacing).abs() <= 1e-6 * spacing => t0,
                    _ => spacing,
                };
                self.queued = Some(Self::increment(t, spacing, d));
                Ok(Some(Self::increment(t0, first_dt, d0)))
            }
            (_, Some(p)) => Ok(Some(Self::increment(t, t - p, d))),
            (_, None) => unreachable!("a row before the second has a time"),
        }
    }
}

impl<R: BufRead> Iterator for ImuReader<R> {
    type Item = Result<ImuIncrement, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        match self.step() {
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
