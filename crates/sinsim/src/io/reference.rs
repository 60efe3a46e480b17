//! Reference trajectories to compare a navigation solution with, read by their header's column names:
//! sinsim's `truth.csv` (degrees, ENU), a PSINS `avp` CSV such as `psins-fog-mems/fog_mems_fogavp.csv`
//! (radians, ENU, yaw counter-clockwise), a NED reference such as NaveGo's `ref.csv` (radians, NED
//! velocity, body forward-right-down, yaw clockwise; converted), or any CSV whose header names
//! `t_s`, `lat_deg`/`lat_rad`, `lon_deg`/`lon_rad`, `h_m` and optionally a velocity (`vE_mps, vN_mps,
//! vU_mps` or `vN_mps, vE_mps, vD_mps`) and an attitude (`pitch_*, roll_*, yaw_*` in `deg` or `rad`, in
//! the convention of the velocity's frame). Also KF-GINS's `.nav` text (`week t lat lon h vN vE vD roll
//! pitch yaw`, degrees, no header), as `sinsim gnss --format kfgins` writes it.
//!
//! A reference need not be sampled where the solution is: [`ReferenceTrack`] interpolates it to any
//! time inside its span.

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

/// What a reference gives besides the position.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Parts {
    /// A velocity.
    pub velocity: bool,
    /// An attitude.
    pub attitude: bool,
}

/// Parses a whole reference file (layout from its header).
pub fn parse(text: &str, origin: &str) -> Result<Vec<TruthState>, ReadError> {
    ReferenceReader::new(text.as_bytes(), origin)?.collect()
}

/// Opens a reference file for streaming.
pub fn open(path: &Path) -> Result<ReferenceReader<BufReader<File>>, ReadError> {
    let (r, origin) = super::open_buffered(path)?;
    ReferenceReader::new(r, &origin)
}

/// Where the values are: the column of each, and the units and frame.
#[derive(Debug, Clone, Copy)]
struct Layout {
    time: usize,
    /// Latitude, longitude, height.
    position: [usize; 3],
    /// Whether latitude and longitude are in degrees.
    position_deg: bool,
    /// Velocity columns in the file's frame order (E, N, U or N, E, D).
    velocity: Option<[usize; 3]>,
    /// Pitch, roll, yaw.
    attitude: Option<[usize; 3]>,
    attitude_deg: bool,
    /// NED velocity and a forward-right-down body with yaw clockwise.
    ned: bool,
    /// KF-GINS `.nav` text: whitespace-separated, no header.
    text: bool,
}

/// What the header must name, for messages.
const EXPECTED: &str = "a header naming t_s, lat_deg or lat_rad, lon_deg or lon_rad, h_m, optionally vE_mps, \
vN_mps, vU_mps (ENU) or vN_mps, vE_mps, vD_mps (NED) and pitch, roll, yaw as *_deg or *_rad (sinsim's \
truth.csv, a PSINS avp CSV, NaveGo's ref.csv), or KF-GINS .nav rows (week t lat lon h vN vE vD roll pitch yaw)";

impl Layout {
    /// The layout a header names, or what is missing.
    fn from_header(names: &[&str]) -> Result<Self, String> {
        let col = |n: &str| names.iter().position(|x| *x == n);
        let one_of = |a: &str, b: &str| -> Option<(usize, bool)> {
            col(a)
                .map(|i| (i, true))
                .or_else(|| col(b).map(|i| (i, false)))
        };
        let time = col("t_s").ok_or("no `t_s` column")?;
        let (lat, lat_deg) =
            one_of("lat_deg", "lat_rad").ok_or("no `lat_deg` or `lat_rad` column")?;
        let (lon, lon_deg) =
            one_of("lon_deg", "lon_rad").ok_or("no `lon_deg` or `lon_rad` column")?;
        if lat_deg != lon_deg {
            return Err("latitude and longitude in different units".into());
        }
        let h = col("h_m").ok_or("no `h_m` column")?;
        let enu = [col("vE_mps"), col("vN_mps"), col("vU_mps")];
        let ned = [col("vN_mps"), col("vE_mps"), col("vD_mps")];
        let (velocity, is_ned) = if let [Some(a), Some(b), Some(c)] = enu {
            (Some([a, b, c]), false)
        } else if let [Some(a), Some(b), Some(c)] = ned {
            (Some([a, b, c]), true)
        } else {
            if enu.iter().chain(&ned).any(Option::is_some) {
                return Err(
                    "an incomplete velocity: vE_mps, vN_mps with vU_mps (ENU) or vD_mps (NED)"
                        .into(),
                );
            }
            (None, false)
        };
        let deg = [col("pitch_deg"), col("roll_deg"), col("yaw_deg")];
        let rad = [col("pitch_rad"), col("roll_rad"), col("yaw_rad")];
        let (attitude, attitude_deg) = if let [Some(a), Some(b), Some(c)] = deg {
            (Some([a, b, c]), true)
        } else if let [Some(a), Some(b), Some(c)] = rad {
            (Some([a, b, c]), false)
        } else {
            if deg.iter().chain(&rad).any(Option::is_some) {
                return Err(
                    "an incomplete attitude: pitch, roll and yaw, all *_deg or all *_rad".into(),
                );
            }
            (None, false)
        };
        if attitude.is_some() && velocity.is_none() {
            return Err(
                "an attitude without a velocity: the velocity's columns say the frame (vU_mps: ENU, body \
                 right-forward-up, yaw counter-clockwise; vD_mps: NED, forward-right-down, yaw clockwise)"
                    .into(),
            );
        }
        Ok(Layout {
            time,
            position: [lat, lon, h],
            position_deg: lat_deg,
            velocity,
            attitude,
            attitude_deg,
            ned: is_ned,
            text: false,
        })
    }

    /// KF-GINS `.nav`: week t lat lon h vN vE vD roll pitch yaw.
    fn kfgins_nav() -> Self {
        Layout {
            time: 1,
            position: [2, 3, 4],
            position_deg: true,
            velocity: Some([5, 6, 7]),
            attitude: Some([9, 8, 10]),
            attitude_deg: true,
            ned: true,
            text: true,
        }
    }

    fn width(&self) -> usize {
        let mut m = self.time.max(self.position.into_iter().max().unwrap_or(0));
        for c in self.velocity.iter().chain(&self.attitude) {
            m = m.max(c.iter().copied().max().unwrap_or(0));
        }
        m + 1
    }
}

/// A streaming reader of a reference trajectory: an iterator over its states, one row held at a time.
/// Where the file gives no velocity or attitude ([`ReferenceReader::parts`]), the states hold zeros
/// there, and a comparison must leave those parts out.
pub struct ReferenceReader<R: BufRead> {
    input: R,
    origin: String,
    layout: Layout,
    line_no: usize,
    line: String,
    /// A first data row read while telling the layout.
    pending: Option<String>,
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
        let n = super::read_line_capped(&mut input, &mut header)
            .map_err(|e| err(None, super::read_failure(&e)))?;
        if n == 0 {
            return Err(err(None, "empty file".into()));
        }
        if super::cr_only(&header) {
            return Err(err(None, super::CR_ONLY.into()));
        }
        let first = super::strip_bom(header.trim_end());
        let (layout, pending) = match super::finite_numbers(first) {
            Ok(v) if v.len() == 11 && !first.contains(',') => {
                (Layout::kfgins_nav(), Some(first.to_string()))
            }
            _ => {
                let names: Vec<&str> = first.split(',').map(super::unquoted).collect();
                let layout = Layout::from_header(&names).map_err(|why| {
                    err(
                        Some(1),
                        format!("unknown reference layout ({why}); expected {EXPECTED}"),
                    )
                })?;
                (layout, None)
            }
        };
        Ok(Self {
            input,
            origin: origin.to_string(),
            layout,
            line_no: usize::from(pending.is_none()),
            line: String::new(),
            pending,
            rows: 0,
            prev_t: None,
            done: false,
        })
    }

    /// Which parts besides the position the file gives.
    pub fn parts(&self) -> Parts {
        Parts {
            velocity: self.layout.velocity.is_some(),
            attitude: self.layout.attitude.is_some(),
        }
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
            let line = match self.pending.take() {
                Some(l) => l,
                None => {
                    self.line.clear();
                    let n = super::read_line_capped(&mut self.input, &mut self.line)
                        .map_err(|e| self.err(None, super::read_failure(&e)))?;
                    if n == 0 {
                        if self.rows == 0 {
                            return Err(self.err(None, "no data rows".into()));
                        }
                        return Ok(None);
                    }
                    self.line.trim_end().to_string()
                }
            };
            self.line_no += 1;
            if line.trim().is_empty() || line.starts_with('#') || line.starts_with('%') {
                continue;
            }
            let l = self.layout;
            let f: Vec<&str> = if l.text {
                line.split(|c: char| c == ',' || c.is_whitespace())
                    .filter(|x| !x.is_empty())
                    .collect()
            } else {
                line.split(',').map(str::trim).collect()
            };
            if l.text && f.len() < l.width() {
                let m = format!(
                    "{} fields; a KF-GINS .nav row has 11 (week t lat lon h vN vE vD roll pitch yaw)",
                    f.len()
                );
                return Err(self.err(Some(self.line_no), m));
            }
            let value = |c: usize| -> Result<f64, ReadError> {
                f.get(c)
                    .and_then(|s| s.parse::<f64>().ok())
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        self.err(
                            Some(self.line_no),
                            format!("column {} is not a finite number", c + 1),
                        )
                    })
            };
            let t = value(l.time)?;
            let ang = |x: f64, deg: bool| if deg { x.to_radians() } else { x };
            let lat = ang(value(l.position[0])?, l.position_deg);
            let lon = ang(value(l.position[1])?, l.position_deg);
            let height = value(l.position[2])?;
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
                if t <= p {
                    return Err(self.err(
                        Some(self.line_no),
                        format!(
                            "time {} s does not increase (previous row {} s)",
                            crate::names::shown_number(t),
                            crate::names::shown_number(p)
                        ),
                    ));
                }
            }
            let vel = match l.velocity {
                None => NavVec::zeros(),
                Some([a, b, c]) => {
                    let (a, b, c) = (value(a)?, value(b)?, value(c)?);
                    if l.ned {
                        NavVec::new(b, a, -c)
                    } else {
                        NavVec::new(a, b, c)
                    }
                }
            };
            let attitude = match l.attitude {
                None => Euler::new(0.0, 0.0, 0.0),
                Some([p, r, y]) => {
                    let d = l.attitude_deg;
                    let (p, r, y) = (ang(value(p)?, d), ang(value(r)?, d), ang(value(y)?, d));
                    if l.ned {
                        super::kfgins::from_ned_euler(r, p, y)
                    } else {
                        Euler::new(p, r, y)
                    }
                }
            };
            self.prev_t = Some(t);
            self.rows += 1;
            return Ok(Some(TruthState {
                t,
                lat,
                lon,
                height,
                vel,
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

/// The longest interval between reference rows that is interpolated [s]: across a longer one (a gap in
/// the reference) no state is made up.
pub const MAX_INTERPOLATED_GAP_S: f64 = 10.0;

/// A reference as a function of time inside its span, read as the times are asked for (in increasing
/// order), two rows held at a time.
///
/// Between rows a and b (h = t_b − t_a), the position is the cubic Hermite interpolant of the two
/// positions and velocities in local metres at a, and the velocity is its derivative (so both agree);
/// without velocities in the file, the position is linear and the velocity the difference quotient.
/// The attitude is the spherical linear interpolation (slerp) of the two quaternions. Motion whose
/// position is a cubic in time is reproduced exactly.
pub struct ReferenceTrack<I: Iterator<Item = Result<TruthState, ReadError>>> {
    rows: I,
    parts: Parts,
    a: Option<TruthState>,
    b: Option<TruthState>,
    started: bool,
    ended: bool,
}

impl<I: Iterator<Item = Result<TruthState, ReadError>>> ReferenceTrack<I> {
    /// A track over `rows` (in time order) that give the `parts` besides the position.
    pub fn new(rows: I, parts: Parts) -> Self {
        Self {
            rows,
            parts,
            a: None,
            b: None,
            started: false,
            ended: false,
        }
    }

    /// The parts besides the position the reference gives.
    pub fn parts(&self) -> Parts {
        self.parts
    }

    fn pull(&mut self) -> Result<Option<TruthState>, ReadError> {
        if self.ended {
            return Ok(None);
        }
        match self.rows.next() {
            Some(r) => r.map(Some),
            None => {
                self.ended = true;
                Ok(None)
            }
        }
    }

    /// The first row's time, reading it if not yet read; `None` for an empty reference.
    pub fn start(&mut self) -> Result<Option<f64>, ReadError> {
        if !self.started {
            self.started = true;
            self.a = self.pull()?;
            self.b = self.pull()?;
        }
        Ok(self.a.map(|a| a.t))
    }

    /// The reference at `t` (times asked in increasing order), `None` outside its span or inside a gap
    /// longer than [`MAX_INTERPOLATED_GAP_S`].
    pub fn at(&mut self, t: f64) -> Result<Option<TruthState>, ReadError> {
        self.start()?;
        while let Some(b) = self.b {
            if b.t >= t {
                break;
            }
            self.a = Some(b);
            self.b = self.pull()?;
        }
        let Some(a) = self.a else { return Ok(None) };
        const EPS: f64 = 1e-9;
        if t < a.t - EPS {
            return Ok(None);
        }
        if (t - a.t).abs() <= EPS {
            return Ok(Some(TruthState { t, ..a }));
        }
        let Some(b) = self.b else { return Ok(None) };
        if (b.t - t).abs() <= EPS {
            return Ok(Some(TruthState { t, ..b }));
        }
        if b.t - a.t > MAX_INTERPOLATED_GAP_S {
            return Ok(None);
        }
        Ok(Some(interpolate(&a, &b, t, self.parts)))
    }
}

/// The state between reference rows `a` and `b` at `t` (see [`ReferenceTrack`]).
pub fn interpolate(a: &TruthState, b: &TruthState, t: f64, parts: Parts) -> TruthState {
    let h = b.t - a.t;
    let s = (t - a.t) / h;
    let p1 = a.position().enu_to(&b.position());
    let (pos, vel) = if parts.velocity {
        let (v0, v1) = (a.vel.to_array(), b.vel.to_array());
        // Hermite basis on [0, 1] and its derivative.
        let (s2, s3) = (s * s, s * s * s);
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        let d10 = 3.0 * s2 - 4.0 * s + 1.0;
        let d01 = -6.0 * s2 + 6.0 * s;
        let d11 = 3.0 * s2 - 2.0 * s;
        let p: [f64; 3] = std::array::from_fn(|i| h10 * h * v0[i] + h01 * p1[i] + h11 * h * v1[i]);
        let v: [f64; 3] = std::array::from_fn(|i| d10 * v0[i] + d01 * p1[i] / h + d11 * v1[i]);
        (p, NavVec::from_array(v))
    } else {
        let p: [f64; 3] = std::array::from_fn(|i| s * p1[i]);
        let v: [f64; 3] = std::array::from_fn(|i| p1[i] / h);
        (p, NavVec::from_array(v))
    };
    let g = a.position().offset_enu(pos);
    let attitude = if parts.attitude {
        let (qa, qb) = (a.attitude.to_quaternion(), b.attitude.to_quaternion());
        // The shorter way round (q and −q are the same attitude).
        let qb = if qa.coords.dot(&qb.coords) < 0.0 {
            nalgebra::UnitQuaternion::new_unchecked(-qb.into_inner())
        } else {
            qb
        };
        Euler::from_dcm(&crate::attitude::quaternion_to_dcm(&qa.slerp(&qb, s)))
    } else {
        a.attitude
    };
    TruthState {
        t,
        lat: g.lat,
        lon: g.lon,
        height: g.height,
        vel,
        attitude,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: Parts = Parts {
        velocity: true,
        attitude: true,
    };

    #[test]
    fn layouts_by_name() {
        let r = parse(
            "t_s,lat_deg,lon_deg,h_m\n0,45,-73,20\n1,45.00001,-73,21\n",
            "gps-like",
        )
        .unwrap();
        assert_eq!(r.len(), 2);
        let rd =
            ReferenceReader::new("t_s,lat_deg,lon_deg,h_m\n0,45,-73,20\n".as_bytes(), "x").unwrap();
        assert_eq!(
            rd.parts(),
            Parts {
                velocity: false,
                attitude: false
            }
        );
        let e = parse(
            "t_s,lat_deg,lon_deg,h_m,yaw_deg,pitch_deg,roll_deg\n0,1,2,3,4,5,6\n",
            "a",
        )
        .unwrap_err();
        assert!(e.message.contains("an attitude without a velocity"), "{e}");
        let e = parse("time,lat,lon\n0,1,2\n", "b").unwrap_err();
        assert!(
            e.message.contains("no `t_s` column") && e.message.contains("KF-GINS"),
            "{e}"
        );
        // KF-GINS .nav: NED heading 270° is west, sinsim's +90°.
        let k = parse(
            "0 1.5 30 114 20 4 3 -0.5 0 0 270\n0 1.6 30 114 20 4 3 -0.5 0 0 270\n",
            "k.nav",
        )
        .unwrap();
        assert_eq!(k[0].t, 1.5);
        assert_eq!(k[0].vel.to_array(), [3.0, 4.0, 0.5]);
        assert!((k[0].attitude.yaw.to_degrees() - 90.0).abs() < 1e-9);
    }

    #[test]
    fn hermite_reproduces_a_cubic_and_its_derivative() {
        // Along north: y(t) = 2t + 0.3t² − 0.05t³ (metres), sampled at 0 and 2 s with its velocity.
        let base = TruthState {
            t: 0.0,
            lat: 0.7,
            lon: -1.2,
            height: 30.0,
            vel: NavVec::new(0.0, 2.0, 0.0),
            attitude: Euler::new(0.0, 0.0, 0.2),
        };
        let y = |t: f64| 2.0 * t + 0.3 * t * t - 0.05 * t * t * t;
        let vy = |t: f64| 2.0 + 0.6 * t - 0.15 * t * t;
        let at = |t: f64| {
            let g = base.position().offset_enu([0.0, y(t), 0.0]);
            TruthState {
                t,
                lat: g.lat,
                lon: g.lon,
                vel: NavVec::new(0.0, vy(t), 0.0),
                attitude: Euler::new(0.0, 0.0, 0.2 + 0.1 * t),
                ..base
            }
        };
        let (a, b) = (at(0.0), at(2.0));
        for t in [0.3, 1.0, 1.7] {
            let s = interpolate(&a, &b, t, ALL);
            let north = a.position().enu_to(&s.position())[1];
            // To the rounding of a latitude in radians (1e-16 rad is 0.6 nm).
            assert!((north - y(t)).abs() < 1e-8, "{t}: {north} vs {}", y(t));
            assert!(
                (s.vel.y() - vy(t)).abs() < 1e-8,
                "{t}: {} vs {}",
                s.vel.y(),
                vy(t)
            );
            // Yaw at a constant rate about the vertical: slerp is exact.
            assert!((s.attitude.yaw - (0.2 + 0.1 * t)).abs() < 1e-12);
        }
        // A track asked in increasing order, inside and outside the span.
        let rows = vec![Ok(a), Ok(at(1.0)), Ok(b)];
        let mut track = ReferenceTrack::new(rows.into_iter(), ALL);
        assert_eq!(track.at(-0.1).unwrap(), None);
        assert_eq!(track.at(0.0).unwrap().map(|s| s.t), Some(0.0));
        assert!(track.at(1.5).unwrap().is_some());
        assert_eq!(track.at(2.0).unwrap().map(|s| s.t), Some(2.0));
        assert_eq!(track.at(2.1).unwrap(), None);
    }
}
