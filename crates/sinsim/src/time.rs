//! Time scales: the UTC instant a scenario's t = 0 stands for (`start_utc`), and what the GNSS, the
//! magnetic model and message time stamps need of it — GPS time with its week and time of week, the
//! leap seconds between UTC and GPS time, Galileo and BeiDou system time. The calendar and the leap
//! seconds are hifitime's (a maintained crate whose leap-second table follows IERS Bulletin C); this
//! module only fixes the forms a scenario file writes and the messages for bad ones.

use hifitime::{Epoch, TimeScale};
use std::str::FromStr;

/// The UTC instant of a run's t = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartTime {
    utc: Epoch,
}

/// Seconds in a GNSS week.
pub const WEEK_S: f64 = 604_800.0;

impl StartTime {
    /// Reads `text` as an RFC 3339 UTC instant, `YYYY-MM-DDTHH:MM:SS[.fff]Z`; a message saying what is
    /// allowed otherwise. The year must lie in 1980 … 2100: GPS time starts on 1980-01-06, and the
    /// leap seconds of a later century are not known.
    pub fn parse(text: &str) -> Result<Self, String> {
        let allowed =
            "allowed: a UTC time such as \"2026-03-01T06:00:00Z\" (RFC 3339, ending in Z), \
                       from 1980-01-06 to 2100";
        let t = text.trim();
        let Some(body) = t.strip_suffix('Z').or_else(|| t.strip_suffix('z')) else {
            return Err(format!(
                "`start_utc` = \"{t}\" does not end in Z (UTC); {allowed}"
            ));
        };
        let shape_ok = body.len() >= 19
            && body.as_bytes()[4] == b'-'
            && body.as_bytes()[7] == b'-'
            && matches!(body.as_bytes()[10], b'T' | b't')
            && body.as_bytes()[13] == b':'
            && body.as_bytes()[16] == b':';
        if !shape_ok {
            return Err(format!(
                "`start_utc` = \"{t}\" is not a date and time; {allowed}"
            ));
        }
        let utc = Epoch::from_str(&format!("{} UTC", body.replace('t', "T")))
            .map_err(|e| format!("`start_utc` = \"{t}\" is not a valid time ({e}); {allowed}"))?;
        let start = Self { utc };
        let year = utc.to_gregorian_utc().0;
        if !(1980..=2100).contains(&year) || start.gps_seconds(0.0) < 0.0 {
            return Err(format!("`start_utc` = \"{t}\" is out of range; {allowed}"));
        }
        Ok(start)
    }

    /// The instant `t_s` seconds after the start, in UTC, as a scenario file writes it.
    pub fn utc_text(&self, t_s: f64) -> String {
        let (y, mo, d, h, mi, s, ns) = self.at(t_s).to_gregorian_utc();
        let frac = if ns == 0 {
            String::new()
        } else {
            format!(".{:09}", ns).trim_end_matches('0').to_string()
        };
        format!("{y:04}-{mo:02}-{d:02}T{h:02}:{mi:02}:{s:02}{frac}Z")
    }

    fn at(&self, t_s: f64) -> Epoch {
        self.utc + hifitime::Duration::from_seconds(t_s)
    }

    /// GPS time − UTC [s] at the start (18 s since 2017-01-01).
    pub fn gps_minus_utc_s(&self) -> f64 {
        self.utc.leap_seconds(true).unwrap_or(19.0) - 19.0
    }

    /// Seconds of GPS time since the GPS epoch (1980-01-06T00:00:00 GPST) at `t_s` after the start.
    pub fn gps_seconds(&self, t_s: f64) -> f64 {
        self.at(t_s)
            .to_time_scale(TimeScale::GPST)
            .to_gpst_seconds()
    }

    /// The GPS week (counted from 1980-01-06, not rolled over at 1024) and the time of week [s] at
    /// `t_s` after the start.
    pub fn gps_week_tow(&self, t_s: f64) -> (u32, f64) {
        let s = self.gps_seconds(t_s);
        let week = (s / WEEK_S).floor();
        (week as u32, s - week * WEEK_S)
    }
}

/// BeiDou time − GPS time [s]: BDT began at 2006-01-01T00:00:00 UTC, when GPS time was 14 s ahead of
/// UTC, and has no leap seconds since (BDS SIS ICD, §5.2).
pub const BDT_MINUS_GPST_S: f64 = -14.0;

/// Galileo system time − GPS time [s]: GST is steered to GPS time; the residual (a few ns, broadcast
/// as the GGTO) is left out (Galileo OS SIS ICD, §5.1.5).
pub const GST_MINUS_GPST_S: f64 = 0.0;

#[cfg(test)]
mod tests {
    use super::*;

    /// 2026-03-01T06:00:00Z, worked by hand: from 1980-01-06 to 2026-03-01 are 16 856 days = 2408
    /// weeks exactly (2026-03-01 is a Sunday, a week's first day); GPS − UTC = 18 s (the leap seconds
    /// since 1980, IERS Bulletin C 52: TAI − UTC = 37 s, TAI − GPS = 19 s); so week 2408, time of week
    /// 6 h + 18 s = 21 618 s.
    #[test]
    fn a_start_in_gps_time() {
        let s = StartTime::parse("2026-03-01T06:00:00Z").unwrap();
        assert_eq!(s.gps_minus_utc_s(), 18.0);
        assert_eq!(s.gps_week_tow(0.0), (2408, 21_618.0));
        // A day later: one day more of the same week.
        assert_eq!(s.gps_week_tow(86_400.0), (2408, 21_618.0 + 86_400.0));
        assert_eq!(s.utc_text(0.0), "2026-03-01T06:00:00Z");
        assert_eq!(s.utc_text(90.25), "2026-03-01T06:01:30.25Z");
        // Before the 2017 leap second GPS − UTC was 17 s.
        let old = StartTime::parse("2016-06-01T00:00:00Z").unwrap();
        assert_eq!(old.gps_minus_utc_s(), 17.0);
        // The GPS epoch itself: week 0, second 0.
        let epoch = StartTime::parse("1980-01-06T00:00:00Z").unwrap();
        assert_eq!(epoch.gps_week_tow(0.0), (0, 0.0));
    }

    #[test]
    fn bad_times_are_refused_with_what_is_allowed() {
        for (text, says) in [
            ("2026-03-01 06:00:00", "does not end in Z"),
            ("2026-03-01T06:00:00+01:00", "does not end in Z"),
            ("yesterday Z", "is not a date and time"),
            ("2026-13-01T06:00:00Z", "is not a valid time"),
            ("1970-01-01T00:00:00Z", "out of range"),
            ("2200-01-01T00:00:00Z", "out of range"),
        ] {
            let e = StartTime::parse(text).unwrap_err();
            assert!(
                e.contains(says) && e.contains("allowed: a UTC time"),
                "{text}: {e}"
            );
        }
    }
}
