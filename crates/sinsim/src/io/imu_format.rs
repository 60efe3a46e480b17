//! The IMU file formats by name, and telling them from a file's first lines without guessing: where
//! two formats could read a file, detection refuses and names them.

use crate::axes::SensorAxes;
use crate::names::{shown_number, Named};

/// The IMU file formats: increments (sinsim's CSV, PSINS, KF-GINS) or rates (NaveGo).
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
    /// NaveGo's CSV of specific force and angular rate (`t_s, fb_{x,y,z}_mps2, wb_{x,y,z}_radps`, by
    /// name; without a header in that order), forward-right-down: rates, not increments, integrated over
    /// each interval by the trapezoid rule.
    Navego,
}

impl Named for ImuFileFormat {
    const ALL: &'static [(&'static str, Self)] = &[
        ("csv", ImuFileFormat::Csv),
        ("psins", ImuFileFormat::Psins),
        ("psins-log", ImuFileFormat::PsinsLog),
        ("kfgins", ImuFileFormat::KfGins),
        ("navego", ImuFileFormat::Navego),
    ];
}

/// NaveGo's IMU columns, by name.
pub const NAVEGO_COLUMNS: [&str; 7] = [
    "t_s",
    "fb_x_mps2",
    "fb_y_mps2",
    "fb_z_mps2",
    "wb_x_radps",
    "wb_y_radps",
    "wb_z_radps",
];

/// Mean specific force [m/s²] a file's first rows may show under a reading: 0.1 g to 20 g. Gravity
/// dominates the mean for any vehicle that is not in free fall, and rates read as increments (or the
/// reverse) miss this band by the sample rate, a factor of 100 or more.
const PLAUSIBLE_FORCE_MPS2: (f64, f64) = (1.0, 200.0);
/// Mean angular rate [rad/s] a reading may show: 2000 °/s, a MEMS gyro's full range.
const PLAUSIBLE_RATE_RADPS: f64 = 35.0;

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

    /// The axes the format's x, y, z columns are in when the file does not say otherwise.
    pub fn default_axes(self) -> SensorAxes {
        match self {
            ImuFileFormat::KfGins | ImuFileFormat::Navego => SensorAxes::FRD,
            _ => SensorAxes::RFU,
        }
    }

    /// What a row holds, for messages.
    fn describe(self) -> &'static str {
        match self {
            ImuFileFormat::Csv => "sinsim's increment CSV",
            ImuFileFormat::Psins => "PSINS increments Δθ, Δv, t",
            ImuFileFormat::PsinsLog => "a PSINS count log",
            ImuFileFormat::KfGins => "KF-GINS increments t, Δθ, Δv",
            ImuFileFormat::Navego => "NaveGo rates t, specific force, angular rate",
        }
    }

    /// The format of a file from its first lines (comments included), or why it cannot be told.
    ///
    /// A header naming sinsim's or NaveGo's columns decides. `%` comments followed by three numeric
    /// header lines of 6+ numbers and integer rows is a count log. Rows of 7 numbers have several
    /// readings — KF-GINS increments and NaveGo rates with the time first, PSINS increments with the time
    /// last — and a reading is kept only when its time column increases by a step constant to 5 % and the
    /// values it gives are physical (a mean specific force of 0.1–20 g, rates under 2000 °/s): rates read
    /// as increments, or the reverse, are off by the sample rate. One reading left is the format; none
    /// or several is an error naming them, never a guess.
    pub fn detect(head: &[String]) -> Result<Self, String> {
        let data: Vec<&str> = head
            .iter()
            .map(|l| l.trim())
            .filter(|l| !l.is_empty() && !l.starts_with('%') && !l.starts_with('#'))
            .collect();
        let Some(first) = data.first() else {
            return Err("the file has no data lines".into());
        };
        let names = |cols: &[&str]| {
            cols.iter()
                .all(|c| first.split(',').any(|f| super::unquoted(f) == *c))
        };
        if names(&super::imu_csv::COLUMNS) {
            return Ok(ImuFileFormat::Csv);
        }
        if names(&NAVEGO_COLUMNS) {
            return Ok(ImuFileFormat::Navego);
        }
        if super::is_header(first) {
            // A header sinsim does not know (a typo, another tool's names): read by position it could
            // be anything, so it is refused with the headers that are read by name.
            return Err(format!(
                "its first line `{}` is a header of no format sinsim knows; a header must name sinsim's \
                 columns ({}) or NaveGo's ({}); the text formats (psins, kfgins) have none, or read one \
                 with --format",
                shorten(first),
                super::imu_csv::COLUMNS.join(","),
                NAVEGO_COLUMNS.join(",")
            ));
        }
        let rows: Vec<Vec<f64>> = data
            .iter()
            .map(|l| {
                l.split(|c: char| c == ',' || c.is_whitespace())
                    .filter(|f| !f.is_empty())
                    .map(|f| f.parse::<f64>())
                    .collect::<Result<Vec<_>, _>>()
            })
            .map_while(Result::ok)
            .collect();
        if rows.len() < 3 {
            return Err(format!(
                "{} numeric rows among its first lines; at least 3 are needed to tell the format",
                rows.len()
            ));
        }
        // A count log: the third header line holds the scale factors and the data rows are integers.
        let counts = rows[3..]
            .iter()
            .all(|r| (6..=7).contains(&r.len()) && r.iter().all(|x| x.fract() == 0.0));
        if rows.len() >= 4 && rows[..3].iter().all(|r| r.len() >= 6) && counts {
            return Ok(ImuFileFormat::PsinsLog);
        }
        if !rows.iter().all(|r| r.len() >= 7) {
            return Err(format!(
                "its rows have {} numbers; the text formats have 7 (a time and six values)",
                rows.iter().map(Vec::len).min().unwrap_or(0)
            ));
        }
        let mut kept = Vec::new();
        let mut why = Vec::new();
        for f in [
            ImuFileFormat::KfGins,
            ImuFileFormat::Navego,
            ImuFileFormat::Psins,
        ] {
            match plausible(f, &rows) {
                Ok(()) => kept.push(f),
                Err(m) => why.push(format!("not {} ({}): {m}", f.name(), f.describe())),
            }
        }
        match kept.as_slice() {
            [one] => Ok(*one),
            [] => Err(format!(
                "no reading fits its first rows: {}",
                why.join("; ")
            )),
            several => Err(format!(
                "its first rows read equally well as {}; give --format {}",
                several
                    .iter()
                    .map(|f| format!("{} ({})", f.name(), f.describe()))
                    .collect::<Vec<_>>()
                    .join(" or as "),
                several
                    .iter()
                    .map(|f| f.name())
                    .collect::<Vec<_>>()
                    .join(" or --format ")
            )),
        }
    }
}

/// At most 80 characters of a line, for a message.
fn shorten(line: &str) -> String {
    let mut s: String = line.chars().take(80).collect();
    if line.chars().count() > 80 {
        s.push('…');
    }
    s
}

/// Whether rows of 7 numbers make sense as `format`: a steadily increasing time column, and values that
/// a vehicle's IMU gives (see [`ImuFileFormat::detect`]).
fn plausible(format: ImuFileFormat, rows: &[Vec<f64>]) -> Result<(), String> {
    let time = |r: &Vec<f64>| {
        if format == ImuFileFormat::Psins {
            r[6]
        } else {
            r[0]
        }
    };
    let d: Vec<f64> = rows.windows(2).map(|w| time(&w[1]) - time(&w[0])).collect();
    if !d.iter().all(|x| *x > 0.0) {
        return Err("its time column does not increase".into());
    }
    let (lo, hi) = d
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(*x), b.max(*x)));
    if (hi - lo) / lo > 0.05 {
        return Err(format!(
            "its time column steps by {} to {} s, not at a steady rate",
            shown_number(lo),
            shown_number(hi)
        ));
    }
    let norm = |a: &[f64]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let (mut force, mut rate) = (0.0, 0.0);
    for (r, dt) in rows[1..].iter().zip(&d) {
        let (gyro, accel, per) = match format {
            ImuFileFormat::KfGins => (&r[1..4], &r[4..7], *dt),
            ImuFileFormat::Psins => (&r[0..3], &r[3..6], *dt),
            _ => (&r[4..7], &r[1..4], 1.0),
        };
        force += norm(accel) / per;
        rate += norm(gyro) / per;
    }
    let n = d.len() as f64;
    let (force, rate) = (force / n, rate / n);
    if !(PLAUSIBLE_FORCE_MPS2.0..=PLAUSIBLE_FORCE_MPS2.1).contains(&force) {
        return Err(format!(
            "the mean specific force would be {} m/s², where gravity alone gives 9.8",
            shown_number(force)
        ));
    }
    if rate > PLAUSIBLE_RATE_RADPS {
        return Err(format!(
            "the mean angular rate would be {} rad/s, beyond any gyro's range",
            shown_number(rate)
        ));
    }
    Ok(())
}
