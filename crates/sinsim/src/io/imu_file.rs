//! One IMU file layer for every command: the formats by name, detection from the content, and a
//! streaming reader — an iterator over a [`BufRead`] that holds one row at a time — so that navigating
//! or corrupting a file of any size runs in constant memory.
//!
//! The whole-file parsers of the sibling modules stay as the plain statement of each format; the reader
//! here gives the same increments (checked by property tests on random files).

use super::psins::PSINS_G0;
use super::ReadError;
use crate::axes::SensorAxes;
use crate::frames::BodyVec;
use crate::imu::units::ARCSEC;
use crate::names::{shown_number, Named};
use crate::records::ImuIncrement;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

pub use super::imu_format::{ImuFileFormat, NAVEGO_COLUMNS};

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
    /// NaveGo's rates: the columns of the seven values (by the header's names, or in order without
    /// one).
    Rates { index: [usize; 7] },
    /// A count log: its header and the number of rows read.
    Log(PsinsLogHeader, u64),
}

/// The most missing samples in a row that a reader bridges (an interval of up to 11 nominal ones):
/// a logger's dropout of a few samples, not a pause of the recording.
pub const MAX_BRIDGED_SAMPLES: u64 = 10;

/// What a reader did across gaps in the file's time stamps: intervals longer than 1.5 nominal ones
/// (the file's first), filled with samples at the mean of the neighbouring rows' rates.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Bridged {
    /// Gaps bridged.
    pub gaps: u64,
    /// Samples added in them.
    pub samples: u64,
    /// The longest gap [s].
    pub longest_s: f64,
    /// The line that ends the first gap.
    pub first_line: Option<usize>,
}

impl Bridged {
    /// The warning a command prints for the gaps of `origin` (none without gaps).
    pub fn warning(&self, origin: &str) -> Option<String> {
        (self.gaps > 0).then(|| {
            format!(
                "{origin}: {} gap{} in the time stamps (the first ending at line {}, the longest {} s) \
                 bridged with {} sample{} at the mean of the neighbouring rates",
                self.gaps,
                if self.gaps == 1 { "" } else { "s" },
                self.first_line.unwrap_or(0),
                shown_number(self.longest_s),
                self.samples,
                if self.samples == 1 { "" } else { "s" },
            )
        })
    }
}

/// A source of IMU increments a command can run on: a reader of a file or samples in memory, with what
/// was bridged on the way (known once the stream has ended).
pub trait ImuSource: Iterator<Item = Result<ImuIncrement, ReadError>> {
    /// The gaps bridged so far.
    fn bridged(&self) -> Bridged {
        Bridged::default()
    }
}

/// Increments from memory, as an [`ImuSource`].
pub struct InMemory<I>(pub I);

impl<I: Iterator<Item = Result<ImuIncrement, ReadError>>> Iterator for InMemory<I> {
    type Item = Result<ImuIncrement, ReadError>;
    fn next(&mut self) -> Option<Self::Item> {
        self.0.next()
    }
}

impl<I: Iterator<Item = Result<ImuIncrement, ReadError>>> ImuSource for InMemory<I> {}

/// A streaming reader of an IMU file: an iterator over its increments, one row held at a time.
///
/// The interval of each row is the time since the previous row; the first row's interval is the one
/// the whole-file parsers give (held back until the second row is read). A gap of up to
/// [`MAX_BRIDGED_SAMPLES`] missing samples is bridged (see [`Bridged`]); a longer one is refused with
/// its line. The increments come out in the body frame as the file's axes say (the format's usual ones
/// unless [`ImuReader::with_axes`] is told otherwise) and on the clock [`ImuReader::with_time_offset`]
/// sets.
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
    /// Increments made and not yet given out (the second row's, a gap's).
    queued: std::collections::VecDeque<ImuIncrement>,
    /// The previous row: its time, values, and (for increments) its interval.
    prev: Option<(f64, [f64; 6], f64)>,
    /// The second row's time minus the first's: the nominal interval, the reference for gaps.
    first_interval: Option<f64>,
    count: u64,
    done: bool,
    header_skipped: bool,
    gaps_bridged: Bridged,
    /// The mapping from the format's usual axes to the file's real ones, when they differ.
    axes: Option<[[f64; 3]; 3]>,
    time_offset_s: f64,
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

/// The seven values of a NaveGo row in column order, when it has none of the header's names.
const IN_ORDER: [usize; 7] = [0, 1, 2, 3, 4, 5, 6];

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
                    let n = super::read_line_capped(&mut input, &mut s)
                        .map_err(|e| err(None, super::read_failure(&e)))?;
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
                ImuFileFormat::detect(&head).map_err(|why| {
                    err(
                        None,
                        format!(
                            "cannot tell the IMU file format from its first lines: {why}; give --format \
                             ({})",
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
            queued: std::collections::VecDeque::new(),
            prev: None,
            first_interval: None,
            count: 0,
            done: false,
            header_skipped: false,
            gaps_bridged: Bridged::default(),
            axes: None,
            time_offset_s: 0.0,
        };
        r.rows = match format {
            ImuFileFormat::Csv => r.csv_header()?,
            ImuFileFormat::PsinsLog => Rows::Log(r.log_header()?, 0),
            ImuFileFormat::Navego => r.navego_header()?,
            f => Rows::Text(f),
        };
        Ok(r)
    }

    /// Says that the file's x, y, z point as `axes` say on the vehicle (instead of the format's usual
    /// axes, [`ImuFileFormat::default_axes`]).
    pub fn with_axes(mut self, axes: SensorAxes) -> Self {
        let usual = self.format.default_axes();
        self.axes = (axes != usual).then(|| axes.relative_to(&usual));
        self
    }

    /// Adds `offset_s` to every time of the file: the IMU's clock onto another's (a reference's, the
    /// GNSS's).
    pub fn with_time_offset(mut self, offset_s: f64) -> Self {
        self.time_offset_s = offset_s;
        self
    }

    /// The gaps bridged so far (all of them once the reader has ended).
    pub fn bridged(&self) -> Bridged {
        self.gaps_bridged
    }

    /// The format being read.
    pub fn format(&self) -> ImuFileFormat {
        self.format
    }

    /// The header of a PSINS count log (the initial state it records; its t0 on the clock the reader
    /// gives), for that format.
    pub fn psins_header(&self) -> Option<PsinsLogHeader> {
        match &self.rows {
            Rows::Log(h, _) => Some(PsinsLogHeader {
                t0: h.t0 + self.time_offset_s,
                ..*h
            }),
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
        let n = super::read_line_capped(&mut self.input, &mut self.line)
            .map_err(|e| self.err(None, super::read_failure(&e)))?;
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
        let names: Vec<&str> = header.split(',').map(super::unquoted).collect();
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

    /// NaveGo's header, when the first line is one; without it the columns are in NaveGo's order.
    fn navego_header(&mut self) -> Result<Rows, ReadError> {
        let first = match self.pending.front() {
            Some(l) => Some(l.clone()),
            None => {
                let got = self.next_line()?;
                if let Some((_, l)) = &got {
                    self.pending.push_front(l.clone());
                    self.line_no -= 1;
                }
                got.map(|(_, l)| l)
            }
        };
        let Some(first) = first else {
            return Err(self.err(None, "empty file".into()));
        };
        let first = super::strip_bom(&first).to_string();
        if numbers(first.trim()).is_ok() {
            return Ok(Rows::Rates { index: IN_ORDER });
        }
        let names: Vec<&str> = first.split(',').map(super::unquoted).collect();
        let mut index = [0usize; 7];
        for (i, col) in NAVEGO_COLUMNS.iter().enumerate() {
            index[i] = names.iter().position(|n| n == col).ok_or_else(|| {
                self.err(
                    Some(1),
                    format!(
                        "NaveGo IMU CSV without column `{col}`; it needs {} (or no header and the \
                         values in that order)",
                        NAVEGO_COLUMNS.join(", ")
                    ),
                )
            })?;
        }
        self.next_line()?; // the header
        Ok(Rows::Rates { index })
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

    /// The next data row as (time, six values in right-forward-up: Δθ and Δv, or for rates ω and f),
    /// or `None` at the end.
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
                Rows::Rates { index } => {
                    if t.is_empty() {
                        continue;
                    }
                    let index = *index;
                    let f: Vec<&str> = t.split(',').map(str::trim).collect();
                    let mut v = [0.0; 7];
                    for (i, &c) in index.iter().enumerate() {
                        v[i] = f
                            .get(c)
                            .and_then(|s| s.parse::<f64>().ok())
                            .filter(|x| x.is_finite())
                            .ok_or_else(|| {
                                self.err(
                                    Some(n),
                                    format!(
                                        "column {} (`{}`) is not a finite number",
                                        c + 1,
                                        NAVEGO_COLUMNS[i]
                                    ),
                                )
                            })?;
                    }
                    // Forward-right-down: rates ω then specific force f in right-forward-up.
                    return Ok(Some((v[0], [v[5], v[4], -v[6], v[2], v[1], -v[3]])));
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

    /// The missing samples in an interval of `dt` after `nominal` ones: `None` for a regular interval
    /// (up to 1.5 nominal), else their count, refused beyond [`MAX_BRIDGED_SAMPLES`].
    fn missing(&mut self, t: f64, dt: f64, nominal: f64) -> Result<Option<u64>, ReadError> {
        if dt <= 1.5 * nominal {
            return Ok(None);
        }
        let k = ((dt / nominal).round() as u64).saturating_sub(1).max(1);
        if k > MAX_BRIDGED_SAMPLES {
            let m = format!(
                "a gap of {} s before t = {} s, {k} missing samples of {} s; allowed: gaps of up to \
                 {MAX_BRIDGED_SAMPLES} missing samples, bridged at the neighbours' rates (split the file \
                 at a longer gap)",
                shown_number(dt),
                shown_number(t),
                shown_number(nominal)
            );
            return Err(self.err(Some(self.line_no), m));
        }
        let b = &mut self.gaps_bridged;
        b.gaps += 1;
        b.samples += k;
        b.longest_s = b.longest_s.max(dt);
        b.first_line.get_or_insert(self.line_no);
        Ok(Some(k))
    }

    fn step(&mut self) -> Result<Option<ImuIncrement>, ReadError> {
        if let Some(q) = self.queued.pop_front() {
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
        let rates = matches!(self.rows, Rows::Rates { .. });
        let Some((t, d)) = self.next_row()? else {
            if self.count < 2 {
                let m = format!("{} data rows; at least 2 are needed", self.count);
                return Err(self.err(None, m));
            }
            return Ok(None);
        };
        if let Some((p, _, _)) = self.prev {
            if t <= p {
                let m = format!(
                    "time {} s does not increase (previous row {} s)",
                    shown_number(t),
                    shown_number(p)
                );
                return Err(self.err(Some(self.line_no), m));
            }
        }
        self.count += 1;
        let prev = self.prev;
        match (self.count, prev) {
            (1, _) => {
                self.prev = Some((t, d, 0.0));
                if rates {
                    // A row of rates starts the first interval.
                    return self.step();
                }
                // Held until the second row gives the spacing.
                self.first = Some((t, d));
                self.step()
            }
            (_, Some((p, dp, dtp))) => {
                let dt = t - p;
                let nominal = *self.first_interval.get_or_insert(dt);
                let missing = self.missing(t, dt, nominal)?;
                if rates {
                    // Trapezoids between rows; across a gap, intervals of equal length at rates
                    // interpolated between its ends (their sum is the gap's trapezoid).
                    let k = missing.unwrap_or(0) + 1;
                    let h = dt / k as f64;
                    let at = |j: u64| -> [f64; 6] {
                        let w = j as f64 / k as f64;
                        std::array::from_fn(|i| dp[i] + (d[i] - dp[i]) * w)
                    };
                    for j in 0..k {
                        let (a, b) = (at(j), at(j + 1));
                        let end = if j + 1 == k {
                            t
                        } else {
                            p + (j + 1) as f64 * h
                        };
                        let inc: [f64; 6] = std::array::from_fn(|i| 0.5 * (a[i] + b[i]) * h);
                        self.queued.push_back(Self::increment(end, h, inc));
                    }
                    self.prev = Some((t, d, dt));
                    return Ok(self.queued.pop_front());
                }
                if self.count == 2 {
                    let (t0, d0) = self.first.take().expect("the first row is held");
                    // A CSV that starts at its own spacing began at t = 0 (as sinsim's files do).
                    let first_dt = match self.format {
                        ImuFileFormat::Csv if (t0 - dt).abs() <= 1e-6 * dt => t0,
                        _ => dt,
                    };
                    self.prev = Some((t, d, dt));
                    self.queued.push_back(Self::increment(t, dt, d));
                    return Ok(Some(Self::increment(t0, first_dt, d0)));
                }
                let own_dt = match missing {
                    None => dt,
                    Some(k) => {
                        // The row's increment is its own nominal interval's; the rest of the gap gets
                        // k samples at the mean of the rates before and after.
                        let span = dt - nominal;
                        let h = span / k as f64;
                        let dtp = if dtp > 0.0 { dtp } else { nominal };
                        let inc: [f64; 6] =
                            std::array::from_fn(|i| 0.5 * (dp[i] / dtp + d[i] / nominal) * h);
                        for j in 1..=k {
                            self.queued
                                .push_back(Self::increment(p + j as f64 * h, h, inc));
                        }
                        nominal
                    }
                };
                self.prev = Some((t, d, own_dt));
                self.queued.push_back(Self::increment(t, own_dt, d));
                Ok(self.queued.pop_front())
            }
            (_, None) => unreachable!("a row after the first has a predecessor"),
        }
    }

    /// `s` in the file's real axes and on the chosen clock.
    fn adjusted(&self, mut s: ImuIncrement) -> ImuIncrement {
        if let Some(m) = &self.axes {
            let map = |v: &BodyVec| {
                let a = v.to_array();
                BodyVec::from_array(std::array::from_fn(|i| {
                    (0..3).map(|k| m[i][k] * a[k]).sum()
                }))
            };
            s.dtheta = map(&s.dtheta);
            s.dvel = map(&s.dvel);
        }
        s.t += self.time_offset_s;
        s
    }
}

impl<R: BufRead> Iterator for ImuReader<R> {
    type Item = Result<ImuIncrement, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        match self.step() {
            Ok(Some(s)) => match super::physical(&s) {
                Ok(()) => Some(Ok(self.adjusted(s))),
                Err(m) => {
                    self.done = true;
                    Some(Err(self.err(Some(self.line_no), m)))
                }
            },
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

impl<R: BufRead> ImuSource for ImuReader<R> {
    fn bridged(&self) -> Bridged {
        self.gaps_bridged
    }
}
