//! Live mode: the vehicle moves in (scaled) real time under the user's commands — cruise, turn left or
//! right, climb, dive, throttle up or down — and every command held becomes a motion segment.
//!
//! A worker thread (in a browser page: the frame itself) runs the library's pipeline (truth, sensor
//! errors, navigator, receiver, filter) for the flight and extends it as it grows ([`sinsim::sim::Run::replace_segments_from`]): each frame the
//! segment being flown is replaced by its longer self, and a command that ends becomes a finished
//! segment. A frame therefore costs the frame's samples, and the points kept for the plots stay bounded
//! ([`crate::collect`]), however long the flight. Stopping hands the recorded segments to the editor:
//! simulated again, they give the flight that was flown.

use crate::collect::Collector;
use crate::draft::SegmentDraft;
use crate::jobs::SimResult;
use sinsim::motion::{MotionPlan, Segment, SegmentMotion, SpeedChangeEnd, TurnDirection};
use sinsim::scenario::Scenario;
use sinsim::sim::{Run, Simulation};
use sinsim::TruthState;
#[cfg(not(target_arch = "wasm32"))]
use std::sync::mpsc::{channel, Receiver, Sender, TryRecvError};
use std::sync::{Arc, Condvar, Mutex};
#[cfg(not(target_arch = "wasm32"))]
use std::thread::JoinHandle;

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
/// Roll-in / pull-up time of live turns and climbs [s]; the roll-out and the level-off after the
/// command ends take as long.
pub const TRANSITION_S: f64 = 1.0;
/// A command held for less than this [s] records nothing.
pub const MIN_HELD_S: f64 = 0.05;
/// The shortest steady part of a turn or climb [s] (a command released during its roll-in).
const MIN_STEADY_S: f64 = 0.01;

/// Milliseconds: what a recorded number keeps, so that the editor shows "12.345", and the segment the
/// worker flies has exactly the number the editor's segment will have.
fn ms(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// The segment that holding `command` for `held_s` seconds records, for the library and for the editor
/// (the same numbers), and the time its end lies after the end of the part still growing (the roll-out
/// of a turn, the level-off of a climb). A turn or climb lasts `held_s` plus its roll-out.
pub fn segment_for(command: &str, held_s: f64) -> (Segment, SegmentDraft, f64) {
    let num = |x: f64| format!("{x}");
    let steady = ms((held_s - TRANSITION_S).max(MIN_STEADY_S));
    let held = ms(held_s);
    let (motion, mut d, tail) = match command {
        "Turn left" | "Turn right" => {
            let left = command == "Turn left";
            let angle = ms(TURN_RATE_DPS * steady);
            let mut d = SegmentDraft::new("turn");
            d.values.insert(
                "direction".into(),
                if left { "left" } else { "right" }.into(),
            );
            d.values.insert("angle_deg".into(), num(angle));
            d.values.insert("duration_s".into(), num(steady));
            d.values.insert("roll_s".into(), num(TRANSITION_S));
            let m = SegmentMotion::Turn {
                direction: if left {
                    TurnDirection::Left
                } else {
                    TurnDirection::Right
                },
                angle_deg: angle,
                duration_s: steady,
                roll_s: TRANSITION_S,
            };
            (m, d, TRANSITION_S)
        }
        "Climb" | "Dive" => {
            let climb = command == "Climb";
            let mut d = SegmentDraft::new(if climb { "climb" } else { "dive" });
            d.values.insert("angle_deg".into(), num(CLIMB_DEG));
            d.values.insert("pitch_s".into(), num(TRANSITION_S));
            d.values.insert("duration_s".into(), num(steady));
            let (angle_deg, pitch_s, duration_s) = (CLIMB_DEG, TRANSITION_S, steady);
            let m = if climb {
                SegmentMotion::Climb {
                    angle_deg,
                    pitch_s,
                    duration_s,
                }
            } else {
                SegmentMotion::Dive {
                    angle_deg,
                    pitch_s,
                    duration_s,
                }
            };
            (m, d, TRANSITION_S)
        }
        "Throttle up" | "Throttle down" => {
            let up = command == "Throttle up";
            let mut d = SegmentDraft::new(if up { "accelerate" } else { "decelerate" });
            d.values.insert("accel_mps2".into(), num(THROTTLE_MPS2));
            d.values.insert("duration_s".into(), num(held));
            d.values.insert("to_speed_mps".into(), String::new());
            let (accel_mps2, end) = (THROTTLE_MPS2, SpeedChangeEnd::Duration(held));
            let m = if up {
                SegmentMotion::Accelerate { accel_mps2, end }
            } else {
                SegmentMotion::Decelerate { accel_mps2, end }
            };
            (m, d, 0.0)
        }
        _ => {
            let mut d = SegmentDraft::new("uniform");
            d.values.insert("duration_s".into(), num(held));
            (SegmentMotion::Uniform { duration_s: held }, d, 0.0)
        }
    };
    d.label = format!("live: {command}");
    let segment = Segment {
        motion,
        label: Some(d.label.clone()),
        line: None,
    };
    (segment, d, tail)
}

/// What the worker was asked to fly: the segments from `from` on (the finished ones it does not have in
/// their final form, then the one being flown), and the time to stream up to.
struct Fly {
    from: usize,
    segments: Vec<Segment>,
    until: f64,
}

/// How much work the frames took, for tests and the benchmark: the most over the frames since
/// [`Live::take_work`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LiveWork {
    /// Frames (messages) the worker took in.
    pub frames: u64,
    /// The most samples one frame streamed.
    pub max_samples: u64,
    /// The most segments one frame sent.
    pub max_segments: usize,
    /// The most points a plotted series held.
    pub max_points: usize,
}

#[derive(Default)]
struct Shared {
    /// The newest snapshot, not yet taken by the window.
    result: Option<Arc<SimResult>>,
    /// The truth at the last streamed sample.
    now: Option<TruthState>,
    error: Option<String>,
    /// Messages sent and messages done (taken in and streamed to their time).
    sent: u64,
    done: u64,
    work: LiveWork,
}

/// The live pipeline: the run of the flight so far with its collector, and the time to stream up to.
struct Flight {
    base: Scenario,
    run: Option<(Run, Collector)>,
    until: f64,
}

impl Flight {
    fn new(base: Scenario) -> Self {
        Self {
            base,
            run: None,
            until: 0.0,
        }
    }

    /// Takes in what a frame asked for: the first starts the run, the later ones replace its
    /// segments from where they changed.
    fn take_in(&mut self, f: Fly) -> Result<(), String> {
        match self.run.as_mut() {
            None => {
                let mut s = self.base.clone();
                s.segments = f.segments;
                let mut r = Simulation::new(&s).run().map_err(|e| e.to_string())?;
                let col = Collector::new(&mut r, &s, 0, false);
                self.run = Some((r, col));
            }
            Some((r, _)) => r
                .replace_segments_from(f.from, &f.segments)
                .map_err(|e| e.to_string())?,
        }
        self.until = f.until;
        Ok(())
    }

    /// Whether the run has streamed up to the time asked for (or to its end).
    fn caught_up(&self) -> bool {
        self.run.as_ref().is_none_or(|(r, _)| {
            (r.samples_taken() + 1) as f64 / r.rate_hz() > self.until + 1e-9
                || r.samples_taken() >= r.sample_count()
        })
    }

    /// Streams up to `chunk` samples towards the time asked for; the samples streamed.
    fn stream(&mut self, chunk: u64) -> Result<u64, String> {
        let Some((r, col)) = self.run.as_mut() else {
            return Ok(0);
        };
        let mut n = 0;
        while n < chunk && (r.samples_taken() + 1) as f64 / r.rate_hz() <= self.until + 1e-9 {
            match r.next() {
                Some(Ok(step)) => {
                    col.step(r, &step);
                    n += 1;
                }
                Some(Err(e)) => return Err(e.to_string()),
                None => break,
            }
        }
        Ok(n)
    }

    /// Publishes a snapshot of the flight into `g`; `done` (messages taken in, the samples and the
    /// segments of the frame) when it has caught up with them.
    fn publish(&self, g: &mut Shared, done: Option<(u64, (u64, usize))>) {
        let Some((r, col)) = self.run.as_ref() else {
            return;
        };
        let snap = Arc::new(col.snapshot(r));
        g.now = snap.now;
        g.result = Some(snap);
        let w = &mut g.work;
        w.max_points = w.max_points.max(col.points());
        if let Some((taken, (samples, segments))) = done {
            w.frames += taken;
            w.max_samples = w.max_samples.max(samples / taken.max(1));
            w.max_segments = w.max_segments.max(segments);
            g.done += taken;
        }
    }
}

/// Samples streamed between looks for new messages: a fifth of a second at 1 kHz.
const STREAM_CHUNK: u64 = 200;

/// What flies the live pipeline: natively a worker thread; in a browser page (one thread) the frame
/// itself, which streams the frame's samples as it sends them (a frame's share of a flight, which the
/// live benchmark puts at a few milliseconds however long the flight).
struct Worker {
    #[cfg(not(target_arch = "wasm32"))]
    tx: Option<Sender<Fly>>,
    #[cfg(not(target_arch = "wasm32"))]
    handle: Option<JoinHandle<()>>,
    #[cfg(target_arch = "wasm32")]
    flight: std::cell::RefCell<Flight>,
    shared: Arc<(Mutex<Shared>, Condvar)>,
}

impl Worker {
    #[cfg(not(target_arch = "wasm32"))]
    fn start(base: Scenario) -> Self {
        let (tx, rx) = channel::<Fly>();
        let shared = Arc::new((Mutex::new(Shared::default()), Condvar::new()));
        let s = shared.clone();
        let handle = std::thread::Builder::new()
            .name("sinsim-live".into())
            .spawn(move || fly(Flight::new(base), &rx, &s))
            .ok();
        if handle.is_none() {
            shared.0.lock().unwrap_or_else(|e| e.into_inner()).error =
                Some("cannot start the live thread".into());
        }
        Self {
            tx: Some(tx),
            shared,
            handle,
        }
    }

    #[cfg(target_arch = "wasm32")]
    fn start(base: Scenario) -> Self {
        Self {
            flight: std::cell::RefCell::new(Flight::new(base)),
            shared: Arc::new((Mutex::new(Shared::default()), Condvar::new())),
        }
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn send(&self, fly: Fly) {
        self.lock().sent += 1;
        if let Some(tx) = &self.tx {
            let _ = tx.send(fly);
        }
    }

    /// Takes in `fly` and streams up to its time at once.
    #[cfg(target_arch = "wasm32")]
    fn send(&self, fly: Fly) {
        let mut g = self.lock();
        g.sent += 1;
        if g.error.is_some() {
            return;
        }
        let mut flight = self.flight.borrow_mut();
        let segments = fly.segments.len();
        let streamed = flight.take_in(fly).and_then(|()| {
            let mut n = 0;
            while !flight.caught_up() {
                n += flight.stream(STREAM_CHUNK)?;
            }
            Ok(n)
        });
        match streamed {
            Ok(n) => flight.publish(&mut g, Some((1, (n, segments)))),
            Err(e) => g.error = Some(e),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Shared> {
        self.shared.0.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Blocks until the worker has flown everything sent (or stopped).
    fn wait(&self) {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let (m, c) = &*self.shared;
            let mut g = m.lock().unwrap_or_else(|e| e.into_inner());
            while g.done < g.sent
                && g.error.is_none()
                && !self.handle.as_ref().is_none_or(JoinHandle::is_finished)
            {
                g = c
                    .wait_timeout(g, std::time::Duration::from_millis(50))
                    .unwrap_or_else(|e| e.into_inner())
                    .0;
            }
        }
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl Drop for Worker {
    fn drop(&mut self) {
        self.tx = None; // the worker's loop ends when the channel closes
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// The worker's loop: takes in every waiting message, streams up to the newest time in chunks (looking
/// for new messages between them, so that it never falls far behind), and publishes a snapshot at most
/// every 40 ms and when it has caught up.
#[cfg(not(target_arch = "wasm32"))]
fn fly(mut flight: Flight, rx: &Receiver<Fly>, shared: &(Mutex<Shared>, Condvar)) {
    let (m, c) = shared;
    let mut taken = 0u64;
    let mut published = std::time::Instant::now();
    let mut frame = (0u64, 0usize);
    let fail = |e: String| {
        m.lock().unwrap_or_else(|e| e.into_inner()).error = Some(e);
        c.notify_all();
    };
    loop {
        let msg = if flight.caught_up() {
            match rx.recv() {
                Ok(f) => Some(f),
                Err(_) => return,
            }
        } else {
            match rx.try_recv() {
                Ok(f) => Some(f),
                Err(TryRecvError::Empty) => None,
                Err(TryRecvError::Disconnected) => return,
            }
        };
        if let Some(f) = msg {
            taken += 1;
            frame.1 = frame.1.max(f.segments.len());
            if let Err(e) = flight.take_in(f) {
                return fail(e);
            }
            continue; // take in every waiting message before streaming
        }
        match flight.stream(STREAM_CHUNK) {
            Ok(n) => frame.0 += n,
            Err(e) => return fail(e),
        }
        let done = flight.caught_up();
        if done || published.elapsed().as_secs_f64() > 0.04 {
            let mut g = m.lock().unwrap_or_else(|e| e.into_inner());
            flight.publish(&mut g, done.then_some((taken, frame)));
            drop(g);
            if done {
                taken = 0;
                frame = (0, 0);
            }
            c.notify_all();
            published = std::time::Instant::now();
        }
    }
}

/// A live session.
pub struct Live {
    /// Simulated time [s].
    pub t: f64,
    /// Simulated seconds per wall-clock second.
    pub speedup: f64,
    /// The command being flown.
    pub command: &'static str,
    /// Start of the current command's segment [s] (after the previous one's roll-out, if any).
    pub since: f64,
    /// The segments recorded so far, for the editor.
    pub recorded: Vec<SegmentDraft>,
    /// The same, for the library.
    segments: Vec<Segment>,
    /// How many of them the worker has in their final form.
    final_sent: usize,
    /// The flight so far, planned here too, so that a command the vehicle cannot fly any further is
    /// found before the worker is asked to fly it.
    plan: MotionPlan,
    /// The last segment the current command made that the plan accepted.
    open: Option<(Segment, SegmentDraft)>,
    /// A message for the status line (a command cut short).
    pub message: Option<String>,
    worker: Worker,
}

impl Live {
    /// A session flying `base` (its initial state and settings; its segments are not flown) from
    /// t = 0, cruising. Smoothing, the alignment and the smoother are left out: a flight that grows
    /// cannot smooth its boundaries before it knows them, align over a window it has not flown yet, or
    /// smooth backwards.
    pub fn new(base: &Scenario) -> Self {
        let mut base = base.clone();
        base.motion.smoothing_s = 0.0;
        base.alignment = None;
        if let Some(f) = base.fusion.as_mut() {
            f.smoother = false;
        }
        let plan = MotionPlan::new(&base.initial, &[]).expect("an empty plan");
        Self {
            t: 0.0,
            speedup: 1.0,
            command: "Cruise",
            since: 0.0,
            recorded: Vec::new(),
            segments: Vec::new(),
            final_sent: 0,
            plan,
            open: None,
            message: None,
            worker: Worker::start(base),
        }
    }

    /// Switches to `command`, recording the one being flown (if it was held at least [`MIN_HELD_S`]).
    pub fn command(&mut self, command: &'static str) {
        if command == self.command {
            return;
        }
        self.close();
        self.command = command;
    }

    /// Records the current command as held up to now, and starts the next at its end.
    fn close(&mut self) {
        self.grow();
        self.commit_open();
    }

    /// Makes the open segment (as last accepted) a recorded one, the next starting at its end; false
    /// when there is none.
    fn commit_open(&mut self) -> bool {
        let Some((seg, draft)) = self.open.take() else {
            return false;
        };
        self.plan
            .replace_from(self.segments.len(), std::slice::from_ref(&seg))
            .expect("accepted before");
        self.segments.push(seg);
        self.recorded.push(draft);
        self.since = self.plan.duration();
        true
    }

    /// The current command's segment as held up to now, if the plan accepts it; otherwise the command
    /// ends where it was last accepted, and the vehicle cruises on.
    fn grow(&mut self) {
        let held = self.t - self.since;
        if held < MIN_HELD_S {
            return;
        }
        let (seg, draft, _) = segment_for(self.command, held);
        match self
            .plan
            .plan_from(self.segments.len(), std::slice::from_ref(&seg))
        {
            Ok(_) => self.open = Some((seg, draft)),
            Err(e) => {
                self.message = Some(format!("{}: {}; cruising", self.command, e.message));
                if !self.commit_open() {
                    self.since = self.t;
                }
                self.command = "Cruise";
            }
        }
    }

    /// Advances the clock by `dt` wall-clock seconds and asks the worker to fly up to the new time.
    pub fn frame(&mut self, dt: f64) {
        self.t += dt * self.speedup;
        self.grow();
        let mut segments = self.segments[self.final_sent..].to_vec();
        let mut until = self.t;
        if let Some((seg, _)) = &self.open {
            let tail = segment_for(self.command, self.t - self.since).2;
            segments.push(seg.clone());
            // Short of the end of the part still growing: no sample is cut there while it may grow.
            let end = self
                .plan
                .plan_from(self.segments.len(), std::slice::from_ref(seg))
                .map_or(self.t, |p| p.end());
            until = until.min(end - tail - 1e-6);
        }
        if self.segments.is_empty() && segments.is_empty() {
            return; // the first 50 ms: nothing to fly yet
        }
        self.worker.send(Fly {
            from: self.final_sent,
            segments,
            until,
        });
        self.final_sent = self.segments.len();
    }

    /// The newest snapshot of the flight, if there is one the window has not taken.
    pub fn take_result(&mut self) -> Option<Arc<SimResult>> {
        self.worker.lock().result.take()
    }

    /// The truth at the newest streamed sample (speed, heading, height, where the vehicle is).
    pub fn now(&self) -> Option<TruthState> {
        self.worker.lock().now
    }

    /// The worker's failure, if it stopped on one.
    pub fn error(&self) -> Option<String> {
        self.worker.lock().error.clone()
    }

    /// Blocks until the worker has flown everything asked of it (tests and the benchmark).
    pub fn wait(&self) {
        self.worker.wait();
    }

    /// The work of the frames since the last call.
    pub fn take_work(&mut self) -> LiveWork {
        std::mem::take(&mut self.worker.lock().work)
    }

    /// The segments flown (the library's), the current command's included.
    pub fn segments(&self) -> Vec<Segment> {
        let mut s = self.segments.clone();
        s.extend(self.open.as_ref().map(|(s, _)| s.clone()));
        s
    }

    /// Ends the session: the recorded segments, the current command included.
    pub fn finish(mut self) -> Vec<SegmentDraft> {
        self.close();
        std::mem::take(&mut self.recorded)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::draft::Draft;

    /// Held commands become segments: cruise for the time held; a turn for the time held plus its
    /// roll-out, at 6 °/s in its steady part; the next command starts after the roll-out.
    #[test]
    fn commands_record_segments_of_the_time_held() {
        let base = Draft::default().scenario().unwrap();
        let mut l = Live::new(&base);
        l.frame(5.0);
        l.command("Turn left");
        l.frame(8.0);
        l.command("Cruise");
        assert!((l.since - 14.0).abs() < 1e-9, "{}", l.since); // 5 + 8 + 1 s of roll-out
        l.frame(3.0);
        let segs = l.finish();
        assert_eq!(
            segs.iter().map(|s| s.kind.as_str()).collect::<Vec<_>>(),
            ["uniform", "turn", "uniform"]
        );
        assert_eq!(segs[1].values["angle_deg"], "42"); // 6 °/s over the 7 s steady part
        assert_eq!(segs[2].values["duration_s"], "2"); // flown from 14 s to 16 s
        let d = Draft {
            segments: segs,
            ..Draft::default()
        };
        let plan = d.scenario().unwrap().plan().unwrap();
        assert!((plan.duration() - 16.0).abs() < 1e-9, "{}", plan.duration());
    }
}
