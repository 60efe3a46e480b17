//! Live mode: the vehicle moves in (scaled) real time under the user's commands — cruise, turn left or
//! right, climb, dive, throttle up or down — and every command held becomes a motion segment. The
//! scenario so far (the editor's initial state and settings, the recorded segments and the one being
//! flown) is re-simulated through the full pipeline as it grows, so the INS runs alongside and its errors
//! grow on screen; stopping hands the recorded segments to the editor, to be saved as a scenario.

use crate::draft::{Draft, SegmentDraft};

/// The commands: button label and key ([`segment_for`] says what segment each records).
pub const COMMANDS: [(&str, egui::Key); 7] = [
    ("Cruise", egui::Key::Space),
    ("Turn left", egui::Key::ArrowLeft),
    ("Turn right", egui::Key::ArrowRight),
    ("Climb", egui::Key::ArrowUp),
    ("Dive", egui::Key::ArrowDown),
    ("Throttle up", egui::Key::W),
    ("Throttle down", egui::Key::S),
];

/// Turn rate of a live turn [°/s].
pub const TURN_RATE_DPS: f64 = 6.0;
/// Flight-path angle of a live climb or dive [°].
pub const CLIMB_DEG: f64 = 5.0;
/// Acceleration of the throttle commands [m/s²].
pub const THROTTLE_MPS2: f64 = 1.0;
/// Roll-in / pull-up time of live turns and climbs [s].
pub const TRANSITION_S: f64 = 1.0;

/// The segment that holding `command` for `held_s` seconds records (its total time is `held_s`).
pub fn segment_for(command: &str, held_s: f64) -> SegmentDraft {
    let num = |x: f64| format!("{}", (x * 1000.0).round() / 1000.0);
    let steady = (held_s - 2.0 * TRANSITION_S).max(0.01);
    let mut s = match command {
        "Turn left" | "Turn right" => {
            let mut s = SegmentDraft::new("turn");
            let dir = if command == "Turn left" {
                "left"
            } else {
                "right"
            };
            s.values.insert("direction".into(), dir.into());
            s.values
                .insert("angle_deg".into(), num(TURN_RATE_DPS * steady));
            s.values.insert("duration_s".into(), num(steady));
            s.values.insert("roll_s".into(), num(TRANSITION_S));
            s
        }
        "Climb" | "Dive" => {
            let mut s = SegmentDraft::new(if command == "Climb" { "climb" } else { "dive" });
            s.values.insert("angle_deg".into(), num(CLIMB_DEG));
            s.values.insert("pitch_s".into(), num(TRANSITION_S));
            s.values.insert("duration_s".into(), num(steady));
            s
        }
        "Throttle up" | "Throttle down" => {
            let kind = if command == "Throttle up" {
                "accelerate"
            } else {
                "decelerate"
            };
            let mut s = SegmentDraft::new(kind);
            s.values.insert("accel_mps2".into(), num(THROTTLE_MPS2));
            s.values.insert("duration_s".into(), num(held_s));
            s.values.insert("to_speed_mps".into(), String::new());
            s
        }
        _ => {
            let mut s = SegmentDraft::new("uniform");
            s.values.insert("duration_s".into(), num(held_s));
            s
        }
    };
    s.label = format!("live: {command}");
    s
}

/// A live session.
#[derive(Debug, Clone, PartialEq)]
pub struct Live {
    /// Simulated time [s].
    pub t: f64,
    /// Simulated seconds per wall-clock second.
    pub speedup: f64,
    /// The segments recorded so far.
    pub recorded: Vec<SegmentDraft>,
    /// The command being flown and when it started [s].
    pub command: &'static str,
    /// Start of the current command [s].
    pub since: f64,
}

impl Live {
    /// A session starting to cruise at t = 0.
    pub fn new() -> Self {
        Self {
            t: 0.0,
            speedup: 1.0,
            recorded: Vec::new(),
            command: "Cruise",
            since: 0.0,
        }
    }

    /// Switches to `command`, recording the one being flown (if it lasted at least 0.05 s).
    pub fn command(&mut self, command: &'static str) {
        if command == self.command {
            return;
        }
        self.close();
        self.command = command;
    }

    fn close(&mut self) {
        let held = self.t - self.since;
        if held >= 0.05 {
            self.recorded.push(segment_for(self.command, held));
        }
        self.since = self.t;
    }

    /// The scenario flown so far: `base`'s initial state and settings with the recorded segments and the
    /// current one.
    pub fn draft(&self, base: &Draft) -> Draft {
        let mut d = base.clone();
        d.segments = self.recorded.clone();
        let held = self.t - self.since;
        if held >= 0.05 {
            d.segments.push(segment_for(self.command, held));
        }
        d
    }

    /// Ends the session: the recorded segments, the current command included.
    pub fn finish(mut self) -> Vec<SegmentDraft> {
        self.close();
        self.recorded
    }
}

impl Default for Live {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Held commands become segments whose total time is the time held.
    #[test]
    fn commands_record_segments_of_the_time_held() {
        let base = Draft::default();
        let mut l = Live::new();
        l.t = 5.0;
        l.command("Turn left");
        l.t = 13.0;
        l.command("Cruise");
        l.t = 15.0;
        let segs = l.clone().finish();
        assert_eq!(
            segs.iter().map(|s| s.kind.as_str()).collect::<Vec<_>>(),
            ["uniform", "turn", "uniform"]
        );
        assert_eq!(segs[1].values["angle_deg"], "36"); // 6 °/s over the 6 s steady part
        let s = l.draft(&base).scenario().unwrap();
        let plan = s.plan().unwrap();
        assert!((plan.duration() - 15.0).abs() < 1e-9, "{}", plan.duration());
    }
}
