//! Planning: segments → phases, checking what needs the vehicle's state (speed, bank, pitch, height).

use super::phase::{Blend, Phase, PhasePart, Sway};
use super::segment::{
    InitialState, Segment, SegmentKind, SegmentMotion, SpeedChangeEnd, TurnDirection,
};
use crate::attitude::{wrap_pi, Euler, EulerRates};
use crate::motion::MotionState;
use std::fmt;

/// A segment that cannot be flown from the state the segments before it leave.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionError {
    /// 1-based segment number.
    pub segment: usize,
    /// The segment's line in its file, when it came from one.
    pub line: Option<usize>,
    /// The segment's kind.
    pub kind: SegmentKind,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for MotionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use crate::names::Named;
        write!(
            f,
            "segment {}: ({}) {}",
            self.segment,
            self.kind.name(),
            self.message
        )
    }
}

impl std::error::Error for MotionError {}

impl MotionError {
    /// The error of `seg`, segment `index` (0-based): it names its number, line and kind.
    fn at(index: usize, seg: &Segment, message: String) -> Self {
        MotionError {
            segment: index + 1,
            line: seg.line,
            kind: seg.motion.kind(),
            message,
        }
    }
}

/// Longest phase [s] (about 30 years).
pub const MAX_PHASE_S: f64 = 1e9;

/// Largest bank angle of a coordinated turn [deg] (exclusive).
pub const MAX_BANK_DEG: f64 = 80.0;

/// Largest Euler-angle rate of any phase [rad/s] (≈ 5730 °/s; keeps the quadrature's step count finite).
pub const MAX_EULER_RATE: f64 = 100.0;

/// Largest along-track acceleration [m/s²] (about 100 g).
pub const MAX_ACCEL: f64 = 1000.0;

/// Largest speed [m/s].
pub const MAX_SPEED: f64 = 10_000.0;

/// Height range of the trajectory [m] (as for the initial height).
pub const MIN_HEIGHT: f64 = -10_000.0;
/// See [`MIN_HEIGHT`].
pub const MAX_HEIGHT: f64 = 100_000.0;

/// Speeds below this [m/s] count as standing still (rounding of decelerations to zero).
const SPEED_EPS: f64 = 1e-9;

/// What the timeline says about one segment (for `sinsim check` and summaries).
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentSummary {
    /// 1-based segment number.
    pub number: usize,
    /// The segment's kind.
    pub kind: SegmentKind,
    /// Its label, if any.
    pub label: Option<String>,
    /// Start time [s].
    pub t_start: f64,
    /// End time [s].
    pub t_end: f64,
    /// Speed at start and end [m/s].
    pub speed: (f64, f64),
    /// Yaw at start and end [deg] (not wrapped: a 360° turn shows as such).
    pub yaw_deg: (f64, f64),
    /// Pitch at end [deg].
    pub pitch_end_deg: f64,
    /// Roll at end [deg].
    pub roll_end_deg: f64,
    /// Height at start and end [m].
    pub height: (f64, f64),
    /// Bank angle of a coordinated turn [deg] (signed: right turn positive).
    pub bank_deg: Option<f64>,
    /// Distance travelled [m].
    pub distance_m: f64,
}

/// The scenario's motion as a sequence of phases, with its initial position.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionPlan {
    /// Initial latitude [rad].
    pub lat0: f64,
    /// Initial longitude [rad].
    pub lon0: f64,
    /// Initial ellipsoidal height [m].
    pub height0: f64,
    /// The phases in time order; contiguous, the first starting at 0.
    pub phases: Vec<Phase>,
    /// One summary per scenario segment.
    pub segments: Vec<SegmentSummary>,
    /// The planner's state at the start of each segment and at the end (one more than `segments`), so
    /// that the plan can be extended or its last segments replaced without planning it again.
    cursors: Vec<Cursor>,
    /// Whether the phase boundaries are smoothed (such a plan is not extended: a new boundary would
    /// change the motion before it).
    smoothed: bool,
}

/// Segments planned to replace a plan's last ones, not yet in the plan ([`MotionPlan::plan_from`]).
#[derive(Debug, Clone)]
pub struct PlanTail {
    from: usize,
    first_phase: usize,
    end: f64,
    plan: MotionPlan,
}

impl PlanTail {
    /// The index in the plan's `phases` of the first phase the tail replaces.
    pub fn first_phase(&self) -> usize {
        self.first_phase
    }

    /// The tail's phases, which take the plan's from [`PlanTail::first_phase`] on.
    pub fn phases(&self) -> &[Phase] {
        &self.plan.phases
    }

    /// The end of the plan with the tail [s].
    pub fn end(&self) -> f64 {
        self.end
    }
}

/// The planner's running state between segments.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cursor {
    t: f64,
    speed: f64,
    euler: Euler,
    height: f64,
    distance: f64,
}

impl MotionPlan {
    /// Plans `segments` from the initial state `initial`. Fails, naming the segment and its line, when a
    /// segment cannot be flown from the state the previous ones leave (speed, bank, pitch limits).
    pub fn new(initial: &InitialState, segments: &[Segment]) -> Result<Self, MotionError> {
        let i = initial;
        let mut plan = MotionPlan {
            lat0: i.lat_deg.to_radians(),
            lon0: i.lon_deg.to_radians(),
            height0: i.height_m,
            phases: Vec::new(),
            segments: Vec::with_capacity(segments.len()),
            cursors: vec![Cursor {
                t: 0.0,
                speed: i.speed_mps,
                euler: Euler::from_degrees(i.pitch_deg, i.roll_deg, i.yaw_deg),
                height: i.height_m,
                distance: 0.0,
            }],
            smoothed: false,
        };
        plan.replace_from(0, segments)?;
        Ok(plan)
    }

    /// Replaces the segments from the `from`-th (0-based) on by `segments`, planned from the state the
    /// earlier ones leave; `from` = the number of segments appends. The cost is that of the new segments
    /// alone, so a plan that grows while it is flown (the window's live mode) costs the same per change
    /// however long it is. On an error the plan is unchanged.
    pub fn replace_from(&mut self, from: usize, segments: &[Segment]) -> Result<(), MotionError> {
        let tail = self.plan_from(from, segments)?;
        self.splice(tail);
        Ok(())
    }

    /// Plans `segments` to replace the segments from the `from`-th on (see [`MotionPlan::replace_from`]),
    /// without changing the plan: a caller that streams the plan checks the tail against what it has
    /// flown, then [`MotionPlan::splice`]s it. Fails on a smoothed plan (a new boundary would change the
    /// motion before it).
    pub fn plan_from(&self, from: usize, segments: &[Segment]) -> Result<PlanTail, MotionError> {
        let from = from.min(self.segments.len());
        if let (true, Some(seg)) = (self.smoothed, segments.first()) {
            return Err(MotionError::at(
                from,
                seg,
                "cannot be added to a smoothed plan (`[motion] smoothing_s` > 0): a new boundary would \
                 change the motion before it; plan the whole scenario again"
                    .into(),
            ));
        }
        let mut tail = MotionPlan {
            lat0: self.lat0,
            lon0: self.lon0,
            height0: self.height0,
            phases: Vec::new(),
            segments: Vec::with_capacity(segments.len()),
            cursors: Vec::with_capacity(segments.len()),
            smoothed: false,
        };
        let mut cur = self.cursors[from];
        for (k, seg) in segments.iter().enumerate() {
            tail.plan_segment(from + k, seg, &mut cur)?;
            tail.cursors.push(cur);
        }
        Ok(PlanTail {
            from,
            first_phase: self.phases.partition_point(|p| p.segment < from),
            end: cur.t,
            plan: tail,
        })
    }

    /// Puts `tail` (from [`MotionPlan::plan_from`] on this plan) in place of the segments it replaces.
    pub fn splice(&mut self, tail: PlanTail) {
        let PlanTail {
            from,
            first_phase,
            plan: mut t,
            ..
        } = tail;
        self.phases.truncate(first_phase);
        self.phases.append(&mut t.phases);
        self.segments.truncate(from);
        self.segments.append(&mut t.segments);
        self.cursors.truncate(from + 1);
        self.cursors.append(&mut t.cursors);
    }

    /// Plans `segments` like [`MotionPlan::new`], then spreads every jump of the Euler-angle rates and of
    /// the along-track acceleration where two phases meet over a window of `smoothing_s` seconds centred
    /// on the boundary (see [`Phase`]): the attitude and speed after each window are the unsmoothed
    /// ones, exactly. 0 keeps the instantaneous changes. Fails, naming the segment, when a phase is too
    /// short for the windows at its ends.
    pub fn with_smoothing(
        initial: &InitialState,
        segments: &[Segment],
        smoothing_s: f64,
    ) -> Result<Self, MotionError> {
        let mut plan = Self::new(initial, segments)?;
        // Windows narrower than a millisecond would need ever shorter quadrature steps (the scenario
        // parser refuses them; a plan built in code treats them as instantaneous).
        if smoothing_s >= 1e-3 {
            plan.smooth(segments, smoothing_s)?;
            plan.smoothed = true;
        }
        Ok(plan)
    }

    /// The jumps at the boundaries between phases (rates and acceleration), `None` where there is none.
    fn jumps(&self, width: f64) -> Vec<Option<Blend>> {
        self.phases
            .windows(2)
            .map(|w| {
                let (a, b) = (&w[0], &w[1]);
                let rates = EulerRates {
                    pitch: b.rates.pitch - a.rates.pitch,
                    roll: b.rates.roll - a.rates.roll,
                    yaw: b.rates.yaw - a.rates.yaw,
                };
                let accel = b.accel - a.accel;
                // A sway's rates are not constant: its boundaries are not smoothed (its start jumps by
                // A·ω), and `jumps_inside_updates` counts them.
                if a.sway_motion().is_some() || b.sway_motion().is_some() {
                    return None;
                }
                (rates != EulerRates::default() || accel != 0.0).then_some(Blend {
                    rates,
                    accel,
                    width,
                })
            })
            .collect()
    }

    fn smooth(&mut self, segments: &[Segment], width: f64) -> Result<(), MotionError> {
        let jumps = self.jumps(width);
        for (k, phase) in self.phases.iter_mut().enumerate() {
            let blend_in = if k > 0 { jumps[k - 1] } else { None };
            let blend_out = jumps.get(k).copied().flatten();
            let needed =
                0.5 * width * (blend_in.is_some() as u8 + blend_out.is_some() as u8) as f64;
            if phase.duration < needed - 1e-12 {
                return Err(MotionError::at(
                    phase.segment,
                    &segments[phase.segment],
                    format!(
                        "its {} lasts {} s, shorter than the {needed} s that `[motion] smoothing_s` = {width} \
                         needs for the smooth changes at its ends; allowed: smoothing_s <= {} here (or \
                         lengthen the segment)",
                        phase.part.describe(),
                        phase.duration,
                        phase.duration * width / needed
                    ),
                ));
            }
            phase.set_blends(blend_in, blend_out);
        }
        // The heights and distances of the timeline, with the smoothed motion.
        let mut height = self.height0;
        let mut k = 0;
        for summary in &mut self.segments {
            summary.height.0 = height;
            summary.distance_m = 0.0;
            while k < self.phases.len() && self.phases[k].segment + 1 == summary.number {
                height += self.phases[k].height_gain();
                summary.distance_m += self.phases[k].distance();
                k += 1;
            }
            summary.height.1 = height;
            if !(MIN_HEIGHT..=MAX_HEIGHT).contains(&height) {
                return Err(MotionError::at(
                    summary.number - 1,
                    &segments[summary.number - 1],
                    format!(
                        "with smoothing, would take the height to {height:.1} m; allowed: {MIN_HEIGHT} to \
                         {MAX_HEIGHT} m (the range of the normal gravity model)"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// How many jumps of the rates or the acceleration fall strictly inside a navigation update of
    /// `update_s` seconds (where the multi-sample algorithms, which assume smooth rates, err). None when
    /// the plan is smoothed.
    pub fn jumps_inside_updates(&self, update_s: f64) -> usize {
        if self.phases.iter().any(Phase::is_blended) {
            return 0;
        }
        self.jumps(1.0)
            .iter()
            .zip(self.phases.windows(2))
            .filter(|(j, w)| {
                let k = w[1].t0 / update_s;
                let sway = w[0].sway_motion().is_some() || w[1].sway_motion().is_some();
                (j.is_some() || sway) && (k - k.round()).abs() > 1e-6
            })
            .count()
    }

    /// Total duration [s].
    pub fn duration(&self) -> f64 {
        self.phases.last().map_or(0.0, Phase::end)
    }

    /// Total distance travelled [m] (∫ speed dt, exact).
    pub fn distance(&self) -> f64 {
        self.segments.iter().map(|s| s.distance_m).sum()
    }

    /// Index of the phase that contains time `t` (the later one at a boundary; clamped to the ends).
    pub fn phase_index(&self, t: f64) -> usize {
        let i = self.phases.partition_point(|p| p.t0 <= t);
        i.saturating_sub(1)
    }

    /// The closed-form motion at time `t` [s].
    pub fn state_at(&self, t: f64) -> MotionState {
        let p = &self.phases[self.phase_index(t)];
        p.state(t - p.t0)
    }

    fn plan_segment(
        &mut self,
        idx: usize,
        seg: &Segment,
        cur: &mut Cursor,
    ) -> Result<(), MotionError> {
        let fail = |message: String| MotionError::at(idx, seg, message);
        let start = (cur.t, cur.speed, cur.euler, cur.height, cur.distance);
        let mut bank_deg = None;
        let zero = EulerRates::default();
        match seg.motion {
            SegmentMotion::Static { duration_s } => {
                if cur.speed > SPEED_EPS {
                    return Err(fail(format!(
                        "needs the vehicle at rest, but its speed is {} m/s; add a `decelerate` segment \
                         before it, or use `uniform`",
                        cur.speed
                    )));
                }
                cur.speed = 0.0;
                self.push(idx, PhasePart::Whole, duration_s, 0.0, zero, cur)
                    .map_err(fail)?;
            }
            SegmentMotion::Sway {
                duration_s,
                amplitude_deg,
                period_s,
                heave_m,
                heave_period_s,
            } => {
                if cur.speed > SPEED_EPS {
                    return Err(fail(format!(
                        "needs the vehicle at rest (a swaying base stays in place), but its speed is {} m/s; \
                         add a `decelerate` segment before it",
                        cur.speed
                    )));
                }
                if heave_m > 0.0 {
                    let periods = duration_s / heave_period_s;
                    if (periods - periods.round()).abs() > 1e-9 * periods.max(1.0) || periods < 0.5
                    {
                        return Err(fail(format!(
                            "lasts {duration_s} s, {periods:.4} heave periods of {heave_period_s} s; allowed: a \
                             whole number of heave periods (the base must be at rest in height at both ends), \
                             e.g. duration_s = {}",
                            (periods.round().max(1.0)) * heave_period_s
                        )));
                    }
                }
                let sway = Sway {
                    amplitude: amplitude_deg.map(f64::to_radians),
                    omega: period_s.map(|t| std::f64::consts::TAU / t),
                    heave: heave_m,
                    heave_omega: std::f64::consts::TAU / heave_period_s,
                };
                for (i, name) in ["pitch", "roll", "yaw"].iter().enumerate() {
                    let r = sway.amplitude[i] * sway.omega[i];
                    if r > MAX_EULER_RATE {
                        return Err(fail(format!(
                            "needs a {name} rate of up to {:.1} °/s; allowed: at most {:.0} °/s — lengthen \
                             its period or lower its amplitude",
                            r.to_degrees(),
                            MAX_EULER_RATE.to_degrees()
                        )));
                    }
                }
                if (cur.euler.pitch.abs() + sway.amplitude[0]) >= 0.5 * std::f64::consts::PI - 1e-6
                {
                    return Err(fail(format!(
                        "would pitch to {:.1}°; allowed: |pitch| < 90°",
                        (cur.euler.pitch.abs() + sway.amplitude[0]).to_degrees()
                    )));
                }
                cur.speed = 0.0;
                if duration_s > MAX_PHASE_S {
                    return Err(fail(format!(
                        "would last {duration_s} s; allowed: at most {MAX_PHASE_S:e} s per phase"
                    )));
                }
                let phase = Phase::sway(idx, cur.t, duration_s, cur.euler, sway);
                cur.t = phase.end();
                cur.height += phase.height_gain();
                cur.euler = phase.euler_at(duration_s);
                self.phases.push(phase);
            }
            SegmentMotion::Uniform { duration_s } => {
                self.push(idx, PhasePart::Whole, duration_s, 0.0, zero, cur)
                    .map_err(fail)?;
            }
            SegmentMotion::Accelerate { accel_mps2, end } => {
                let duration = match end {
                    SpeedChangeEnd::Duration(d) => d,
                    SpeedChangeEnd::ToSpeed(v) => {
                        if v <= cur.speed {
                            return Err(fail(format!(
                                "`to_speed_mps` = {v} m/s must exceed the speed at the segment start, {} m/s",
                                cur.speed
                            )));
                        }
                        (v - cur.speed) / accel_mps2
                    }
                };
                let target = match end {
                    SpeedChangeEnd::ToSpeed(v) => v,
                    SpeedChangeEnd::Duration(d) => cur.speed + accel_mps2 * d,
                };
                self.push(idx, PhasePart::Whole, duration, accel_mps2, zero, cur)
                    .map_err(fail)?;
                cur.speed = target;
            }
            SegmentMotion::Decelerate { accel_mps2, end } => {
                let (duration, target) = match end {
                    SpeedChangeEnd::Duration(d) => (d, cur.speed - accel_mps2 * d),
                    SpeedChangeEnd::ToSpeed(v) => {
                        if v >= cur.speed {
                            return Err(fail(format!(
                                "`to_speed_mps` = {v} m/s must be below the speed at the segment start, {} m/s",
                                cur.speed
                            )));
                        }
                        ((cur.speed - v) / accel_mps2, v)
                    }
                };
                if target < -SPEED_EPS {
                    return Err(fail(format!(
                        "would slow below zero: {} m/s − {accel_mps2} m/s² × {duration} s = {target} m/s; \
                         the longest allowed duration_s is {} s (or use to_speed_mps = 0)",
                        cur.speed,
                        cur.speed / accel_mps2
                    )));
                }
                self.push(idx, PhasePart::Whole, duration, -accel_mps2, zero, cur)
                    .map_err(fail)?;
                cur.speed = if target.abs() <= SPEED_EPS {
                    0.0
                } else {
                    target
                };
            }
            SegmentMotion::Turn {
                direction,
                angle_deg,
                duration_s,
                roll_s,
            } => {
                let sign = match direction {
                    TurnDirection::Left => 1.0,
                    TurnDirection::Right => -1.0,
                };
                let rate = angle_deg.to_radians() / duration_s;
                if roll_s > 0.0 {
                    if cur.speed <= SPEED_EPS {
                        return Err(fail(
                            "a coordinated turn (roll_s > 0) needs speed > 0, but the vehicle is at rest; \
                             use roll_s = 0 to turn on the spot"
                                .into(),
                        ));
                    }
                    // Coordinated turn, paper eq. 3: g·tan γ = v·ω; right turn → right wing down (γ > 0).
                    let bank = super::coordinated_bank(cur.speed, rate, self.lat0, cur.height);
                    if bank.to_degrees() >= MAX_BANK_DEG {
                        return Err(fail(format!(
                            "needs a bank of {:.2}° (speed {} m/s, turn rate {:.4} °/s, tan γ = v·ω/g), \
                             allowed: below {MAX_BANK_DEG}°; lengthen duration_s, slow down first, or use \
                             roll_s = 0 for a flat turn",
                            bank.to_degrees(),
                            cur.speed,
                            rate.to_degrees()
                        )));
                    }
                    let bank = -sign * bank;
                    bank_deg = Some(bank.to_degrees());
                    let roll_in = EulerRates {
                        // The shortest way from the current roll (which a custom roll may have
                        // left at 360°) to the bank.
                        roll: wrap_pi(bank - cur.euler.roll) / roll_s,
                        ..zero
                    };
                    self.push(idx, PhasePart::RollIn, roll_s, 0.0, roll_in, cur)
                        .map_err(fail)?;
                    cur.euler.roll = bank;
                    let turn = EulerRates {
                        yaw: sign * rate,
                        ..zero
                    };
                    self.push(idx, PhasePart::SteadyTurn, duration_s, 0.0, turn, cur)
                        .map_err(fail)?;
                    let roll_out = EulerRates {
                        roll: -bank / roll_s,
                        ..zero
                    };
                    self.push(idx, PhasePart::RollOut, roll_s, 0.0, roll_out, cur)
                        .map_err(fail)?;
                    cur.euler.roll = 0.0;
                } else {
                    let turn = EulerRates {
                        yaw: sign * rate,
                        ..zero
                    };
                    self.push(idx, PhasePart::SteadyTurn, duration_s, 0.0, turn, cur)
                        .map_err(fail)?;
                }
                cur.euler.yaw = start.2.yaw + sign * angle_deg.to_radians();
            }
            SegmentMotion::Climb {
                angle_deg,
                pitch_s,
                duration_s,
            }
            | SegmentMotion::Dive {
                angle_deg,
                pitch_s,
                duration_s,
            } => {
                if cur.speed <= SPEED_EPS {
                    return Err(fail(
                        "needs speed > 0 to change height, but the vehicle is at rest; accelerate first, \
                         or use a `custom` segment to pitch on the spot"
                            .into(),
                    ));
                }
                let target = if matches!(seg.motion, SegmentMotion::Climb { .. }) {
                    angle_deg.to_radians()
                } else {
                    -angle_deg.to_radians()
                };
                let pitch_in = EulerRates {
                    pitch: (target - cur.euler.pitch) / pitch_s,
                    ..zero
                };
                self.push(idx, PhasePart::PitchIn, pitch_s, 0.0, pitch_in, cur)
                    .map_err(fail)?;
                cur.euler.pitch = target;
                self.push(idx, PhasePart::SteadyPitch, duration_s, 0.0, zero, cur)
                    .map_err(fail)?;
                let pitch_out = EulerRates {
                    pitch: -target / pitch_s,
                    ..zero
                };
                self.push(idx, PhasePart::PitchOut, pitch_s, 0.0, pitch_out, cur)
                    .map_err(fail)?;
                cur.euler.pitch = 0.0;
            }
            SegmentMotion::Custom {
                duration_s,
                euler_rate_dps,
                accel_mps2,
            } => {
                let rates = EulerRates {
                    pitch: euler_rate_dps[0].to_radians(),
                    roll: euler_rate_dps[1].to_radians(),
                    yaw: euler_rate_dps[2].to_radians(),
                };
                let end_speed = cur.speed + accel_mps2 * duration_s;
                if end_speed < -SPEED_EPS {
                    return Err(fail(format!(
                        "would slow below zero: {} m/s + ({accel_mps2} m/s²) × {duration_s} s = {end_speed} m/s",
                        cur.speed
                    )));
                }
                let end_pitch = cur.euler.pitch + rates.pitch * duration_s;
                if end_pitch.abs() >= core::f64::consts::FRAC_PI_2 {
                    return Err(fail(format!(
                        "pitch would reach {:.3}°; allowed: -90 < pitch < 90 (lower the pitch rate or the duration)",
                        end_pitch.to_degrees()
                    )));
                }
                self.push(idx, PhasePart::Whole, duration_s, accel_mps2, rates, cur)
                    .map_err(fail)?;
                cur.speed = if end_speed.abs() <= SPEED_EPS {
                    0.0
                } else {
                    end_speed
                };
                cur.euler = Euler::new(
                    end_pitch,
                    start.2.roll + rates.roll * duration_s,
                    start.2.yaw + rates.yaw * duration_s,
                );
            }
        }
        self.segments.push(SegmentSummary {
            number: idx + 1,
            kind: seg.motion.kind(),
            label: seg.label.clone(),
            t_start: start.0,
            t_end: cur.t,
            speed: (start.1, cur.speed),
            yaw_deg: (start.2.yaw.to_degrees(), cur.euler.yaw.to_degrees()),
            pitch_end_deg: cur.euler.pitch.to_degrees(),
            roll_end_deg: cur.euler.roll.to_degrees(),
            height: (start.3, cur.height),
            bank_deg,
            distance_m: cur.distance - start.4,
        });
        Ok(())
    }

    /// Appends a phase starting from the cursor's state and advances the cursor's time, height and
    /// distance (the caller sets the exact end speed and angles, avoiding rounding drift).
    fn push(
        &mut self,
        segment: usize,
        part: PhasePart,
        duration: f64,
        accel: f64,
        rates: EulerRates,
        cur: &mut Cursor,
    ) -> Result<(), String> {
        if duration <= 0.0 {
            return Ok(());
        }
        // A phase of more than 30 years (e.g. reaching a speed at 1e-320 m/s²) is no motion to simulate.
        if duration.is_nan() || duration > MAX_PHASE_S {
            return Err(format!(
                "would last {} s; allowed: at most {MAX_PHASE_S:e} s per phase",
                crate::names::shown_number(duration)
            ));
        }
        for (name, r) in [
            ("pitch", rates.pitch),
            ("roll", rates.roll),
            ("yaw", rates.yaw),
        ] {
            if r.is_nan() || r.abs() > MAX_EULER_RATE {
                return Err(format!(
                    "needs a {name} rate of {:.1} °/s; allowed: at most {:.0} °/s ({MAX_EULER_RATE} rad/s) — \
                     lengthen the segment's times",
                    r.to_degrees(),
                    MAX_EULER_RATE.to_degrees()
                ));
            }
        }
        if accel.is_nan() || accel.abs() > MAX_ACCEL {
            return Err(format!(
                "needs an acceleration of {accel} m/s²; allowed: at most {MAX_ACCEL} m/s²"
            ));
        }
        let phase = Phase::new(
            segment, part, cur.t, duration, cur.speed, accel, cur.euler, rates,
        );
        cur.t = phase.end();
        cur.height += phase.height_gain();
        cur.distance += cur.speed * duration + 0.5 * accel * duration * duration;
        cur.speed = phase.speed_at(duration);
        cur.euler = phase.euler_at(duration);
        if cur.speed.is_nan() || cur.speed > MAX_SPEED {
            return Err(format!(
                "would reach a speed of {} m/s; allowed: at most {MAX_SPEED} m/s",
                cur.speed
            ));
        }
        if !(MIN_HEIGHT..=MAX_HEIGHT).contains(&cur.height) {
            return Err(format!(
                "would take the height to {:.1} m at t = {} s; allowed: {MIN_HEIGHT} to {MAX_HEIGHT} m \
                 (the range of the normal gravity model)",
                cur.height, cur.t
            ));
        }
        self.phases.push(phase);
        Ok(())
    }
}
