//! The `[alignment]` table: `sinsim run` finds the initial attitude from the first `duration_s` of the
//! erroneous IMU data, as a real system does, instead of starting from the truth. The checks that need
//! only the file are made here: a static method needs the vehicle at rest (or swaying) for the whole
//! window, the GNSS method needs a receiver, and the error table's times must fall after the window.

use super::raw::RawAlignment;
use super::{OutputSettings, PAPER_TIMES_S};
use crate::align::{AlignMethod, AlignSettings, MAX_LAT_DEG, MIN_DURATION_S};
use crate::motion::{InitialState, Segment, SegmentKind, SegmentMotion};
use crate::names::{shown_number, Named};
use crate::nav::NavSettings;

/// How a run aligns before it navigates (`[alignment]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlignmentSettings {
    /// The method (`method`; default `auto`).
    pub method: AlignMethod,
    /// Seconds of data at the start used for the alignment (`duration_s`): navigation starts at the
    /// last navigation update at or before it.
    pub duration_s: f64,
    /// How far the IMU may move about its place [m] (`base_motion_m`; default 0.05; the Kalman
    /// alignment's measurement σ).
    pub base_motion_m: f64,
}

impl AlignmentSettings {
    /// The settings of the library's [`crate::align::align`] call (its window is cut by the run).
    pub fn align_settings(&self) -> AlignSettings {
        AlignSettings {
            method: self.method,
            duration_s: None,
            base_motion_m: self.base_motion_m,
        }
    }

    /// The default error-table times with an alignment: the paper's times counted from the start of
    /// navigation.
    pub fn default_times(&self) -> Vec<f64> {
        PAPER_TIMES_S.iter().map(|t| t + self.duration_s).collect()
    }
}

/// How long the vehicle stays at rest (static or sway segments from a standing start) [s].
fn at_rest_s(initial: &InitialState, segments: &[Segment]) -> f64 {
    if initial.speed_mps != 0.0 {
        return 0.0;
    }
    segments
        .iter()
        .take_while(|s| matches!(s.motion.kind(), SegmentKind::Static | SegmentKind::Sway))
        .map(|s| match s.motion {
            SegmentMotion::Static { duration_s } | SegmentMotion::Sway { duration_s, .. } => {
                duration_s
            }
            _ => 0.0,
        })
        .sum()
}

/// `[alignment]` into settings, checked against the start, the segments and the receiver.
pub(super) fn alignment(
    r: &RawAlignment,
    initial: &InitialState,
    segments: &[Segment],
    has_gnss: bool,
) -> Result<AlignmentSettings, String> {
    let method = match &r.method {
        None => AlignMethod::Auto,
        Some(m) => AlignMethod::from_name(m).ok_or_else(|| {
            format!(
                "`method` = \"{}\" is unknown; allowed: {}{}",
                super::explain::shown(m),
                AlignMethod::allowed(),
                super::explain::suggestion(m, &AlignMethod::names())
            )
        })?,
    };
    let d = r.duration_s.ok_or_else(|| {
        format!(
            "is missing `duration_s` (the seconds of data at the start to align on; at least \
             {MIN_DURATION_S} s)"
        )
    })?;
    if !(d.is_finite() && d >= MIN_DURATION_S) {
        return Err(format!(
            "`duration_s` = {} is out of range; allowed: at least {MIN_DURATION_S} s (the Earth rate \
             and gravity are averaged over the data)",
            shown_number(d)
        ));
    }
    let static_method = method != AlignMethod::Gnss;
    let base = r.base_motion_m.unwrap_or(0.05);
    if r.base_motion_m.is_some() && !matches!(method, AlignMethod::Auto | AlignMethod::Kalman) {
        return Err(format!(
            "`base_motion_m` is the Kalman alignment's measurement σ; method `{}` does not use it \
             (allowed with method auto or kalman)",
            method.name()
        ));
    }
    if !(base.is_finite() && base > 0.0 && base <= 10.0) {
        return Err(format!(
            "`base_motion_m` = {} is out of range; allowed: 0 < base_motion_m <= 10 m",
            shown_number(base)
        ));
    }
    if static_method {
        if initial.lat_deg.abs() > MAX_LAT_DEG {
            return Err(format!(
                "a static alignment at latitude {}° cannot find the heading: beyond ±{MAX_LAT_DEG}° \
                 the Earth rate's horizontal part ω_ie·cos L vanishes; allowed: |lat_deg| <= \
                 {MAX_LAT_DEG}, or method = \"gnss\" (in motion)",
                shown_number(initial.lat_deg)
            ));
        }
        let rest = at_rest_s(initial, segments);
        if d > rest + 1e-9 {
            return Err(format!(
                "method `{}` aligns a vehicle at rest, but the vehicle is at rest (static and sway \
                 segments from a standing start) for {} s only, less than `duration_s` = {} s; \
                 allowed: duration_s <= {} s, or method = \"gnss\" for a vehicle that moves",
                method.name(),
                shown_number(rest),
                shown_number(d),
                shown_number(rest)
            ));
        }
    } else if !has_gnss {
        return Err(
            "method `gnss` aligns on the receiver's fixes; add a [gnss] table (for example \
             `[gnss] preset = \"spp\"`)"
                .into(),
        );
    }
    Ok(AlignmentSettings {
        method,
        duration_s: d,
        base_motion_m: base,
    })
}

/// Fits the other tables to an alignment: `[nav.initial_error]` may not set the attitude, and the
/// error table's times count from the end of the window (by default) or fall after it (when given).
/// An error names the table it is about.
pub(super) fn fit(
    a: &AlignmentSettings,
    nav: &NavSettings,
    output: &mut OutputSettings,
    explicit_times: bool,
) -> Result<(), (&'static str, String)> {
    if nav.initial_error.attitude_arcsec != [0.0; 3] {
        return Err((
            "nav",
            "[nav.initial_error] `attitude_arcsec` and [alignment] both set the initial attitude; \
             with [alignment] the attitude comes from the alignment (keep `position_m` and \
             `velocity_mps`, drop `attitude_arcsec`)"
                .into(),
        ));
    }
    if !explicit_times {
        output.times_s = a.default_times();
    } else if let Some(t) = output.times_s.iter().find(|t| **t < a.duration_s) {
        return Err((
            "output",
            format!(
                "[output] `times_s` holds {}, before navigation starts at the end of [alignment] \
                 `duration_s` = {} s; allowed: times >= {} s",
                shown_number(*t),
                shown_number(a.duration_s),
                shown_number(a.duration_s)
            ),
        ));
    }
    Ok(())
}

/// The raw table that gives `s`.
pub(super) fn raw_alignment(s: &AlignmentSettings) -> RawAlignment {
    RawAlignment {
        method: Some(s.method.name().to_string()),
        duration_s: Some(s.duration_s),
        base_motion_m: matches!(s.method, AlignMethod::Auto | AlignMethod::Kalman)
            .then_some(s.base_motion_m),
    }
}
