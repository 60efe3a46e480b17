//! Live mode: a long flight whose work per frame stays bounded, the flight saved as the scenario that was
//! flown, the start speed, and the confirmation of *Stop live*.

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use sinsim::sim::Simulation;
use sinsim_gui::draft::Draft;
use sinsim_gui::jobs::POINTS;
use sinsim_gui::live::Live;
use sinsim_gui::SinsimApp;

mod common;
use common::{harness_dt as harness, retype, settle};

fn live<'a>(h: &'a Harness<'static, SinsimApp>) -> &'a Live {
    h.state().live.as_ref().expect("live mode")
}

/// A long flight at 20× (two simulated seconds per frame of 0.1 s): turns every minute make dozens of
/// segments, and the points reach their bound many times over. Each frame still streams only its own
/// two seconds (200 samples at 100 Hz), sends at most two segments (a finished one and the one being
/// flown), and the plotted series stay within 2 · POINTS points: the work per frame does not grow with
/// the flight.
#[test]
fn a_long_live_flight_costs_the_same_per_frame() {
    let mut h = harness(SinsimApp::default(), 0.1);
    settle(&mut h);
    h.get_by_label("Live").click();
    h.run_steps(1);
    h.state_mut().live.as_mut().unwrap().speedup = 20.0;
    let rate = 100.0;
    let per_frame = (0.1 * 20.0 * rate) as u64;
    let mut works = Vec::new();
    for minute in 0..30 {
        for _ in 0..30 {
            h.step();
        }
        let l = h.state_mut().live.as_mut().unwrap();
        l.command(if minute % 2 == 0 {
            "Turn left"
        } else {
            "Cruise"
        });
        l.wait();
        works.push(l.take_work());
    }
    let l = live(&h);
    assert!(l.t > 1790.0, "flew {} s", l.t);
    assert!(l.recorded.len() >= 29, "{} segments", l.recorded.len());
    for (k, w) in works.iter().enumerate() {
        assert!(w.frames >= 1, "minute {k}: {w:?}");
        // A frame may also stream the 1 s roll-out the last one left short (100 samples).
        assert!(w.max_samples <= per_frame + 101, "minute {k}: {w:?}");
        assert!(w.max_segments <= 2, "minute {k}: {w:?}");
        assert!(w.max_points <= 2 * POINTS as usize, "minute {k}: {w:?}");
    }
    // The plots show the whole flight, thinned.
    h.step();
    let r = h.state().result.clone().unwrap();
    assert!(r.height.first().unwrap()[0] < 1.0);
    assert!(r.height.last().unwrap()[0] > 1700.0);
    assert!(r.err_horizontal.len() <= 2 * POINTS as usize);
}

/// What the worker flew is the scenario the editor gets: the recorded segments, simulated from scratch,
/// put the vehicle where the live flight had it (a millimetre, against a flight of kilometres).
#[test]
fn the_recorded_flight_simulates_to_where_the_live_vehicle_is() {
    let base = Draft::default().scenario().unwrap();
    let mut l = Live::new(&base);
    for (frames, command) in [
        (40, "Cruise"),
        (75, "Turn right"),
        (30, "Climb"),
        (50, "Throttle up"),
        (60, "Turn left"),
        (40, "Dive"),
        (30, "Cruise"),
    ] {
        l.command(command);
        for _ in 0..frames {
            l.frame(0.1);
        }
    }
    l.wait();
    let now = l.now().expect("the worker flew");
    let d = Draft {
        segments: l.finish(),
        ..Draft::default()
    };
    let s = d.scenario().unwrap();
    let run = Simulation::new(&s).run().unwrap();
    let again = run
        .map(|s| s.unwrap().sample.truth)
        .find(|t| (t.t - now.t).abs() < 1e-9)
        .expect("the replay reaches the live vehicle's time");
    let origin = now.position();
    let [e, n, u] = origin.enu_to(&again.position());
    assert!(
        e.hypot(n) < 1e-3 && u.abs() < 1e-3,
        "{e} {n} {u} m at t = {}",
        now.t
    );
    assert!((again.attitude.yaw - now.attitude.yaw).abs() < 1e-9);
    assert!((again.vel - now.vel).norm() < 1e-6);
    // It went somewhere: kilometres, a climb, a speed-up.
    let start = base.initial;
    assert!(now.vel.norm() > start.speed_mps + 4.0, "{:?}", now.vel);
}

/// *Stop live* asks first. *Keep flying* goes on; *Replace the segments* puts the flight into the editor
/// as a new scenario ("…-live") without a file, so that *Save* cannot overwrite the file it came from;
/// *Discard the flight* leaves the editor as it was.
#[test]
fn stop_live_asks_then_renames_the_scenario_and_forgets_its_file() {
    let mut h = harness(SinsimApp::default(), 1.0 / 30.0);
    settle(&mut h);
    h.state_mut().path = "examples/paper.toml".into();
    let before = h.state().draft.to_toml().unwrap();
    h.get_by_label("Live").click();
    h.run_steps(20);
    h.get_by_label("Stop live").click();
    h.run_steps(3);
    h.get_by_label("Keep flying").click();
    h.run_steps(3);
    assert!(h.state().live.is_some());
    assert!(h.state().stop_live.is_none());
    // Discard: the editor is as it was.
    h.get_by_label("Stop live").click();
    h.run_steps(3);
    h.get_by_label("Discard the flight").click();
    h.run_steps(3);
    assert!(h.state().live.is_none());
    assert_eq!(h.state().draft.to_toml().unwrap(), before);
    assert_eq!(h.state().path, "examples/paper.toml");
    // Replace: a new name, no file, and Save refuses without one.
    h.get_by_label("Live").click();
    h.run_steps(20);
    h.get_by_label("Stop live").click();
    h.run_steps(3);
    h.get_by_label("Replace the segments").click();
    h.run_steps(3);
    let app = h.state_mut();
    assert!(app.live.is_none());
    assert_eq!(app.draft.name, "gui-scenario-live");
    assert_eq!(app.path, "");
    assert_eq!(app.draft.segments.len(), 1);
    app.save();
    assert!(app.status.contains("type a file name"), "{}", app.status);
}

/// Live mode starts at the speed typed beside *Live* (the readout shows it, and the recorded scenario
/// starts at it), and the Monte Carlo envelopes of the editor's scenario are cleared.
#[test]
fn live_starts_at_the_chosen_speed_and_clears_the_monte_carlo() {
    let mut h = harness(SinsimApp::default(), 1.0 / 30.0);
    settle(&mut h);
    h.state_mut().mc_runs = "2".into();
    h.state_mut().start_monte_carlo();
    h.state_mut().wait_for_monte_carlo();
    assert!(h.state().mc.is_some());
    h.get_by_label("at").click();
    h.get_by_label("at").type_text("80");
    h.run_steps(1);
    h.get_by_label("Live").click();
    h.run_steps(10);
    assert!(h.state().mc.is_none());
    live(&h).wait();
    h.run_steps(2);
    h.get_by_label_contains("speed 80.0 m/s");
    h.get_by_label_contains("heading 0.0°");
    h.get_by_label("Stop live").click();
    h.run_steps(3);
    h.get_by_label("Replace the segments").click();
    h.run_steps(10);
    assert_eq!(h.state().draft.initial["speed_mps"], "80");
    // A speed out of range is refused with the range, and live mode does not start.
    retype(&mut h, "at", "-3");
    h.get_by_label("Live").click();
    h.run_steps(1);
    assert!(h.state().live.is_none(), "{:?}", h.state().live_speed);
    assert!(
        h.state().status.contains("allowed a speed from 0"),
        "{}",
        h.state().status
    );
}

/// *Replace the segments* of a flight from a scenario with a static `[alignment]` (ship-align: 300 s
/// moored, then under way) gives a valid scenario: the flight starts under way, so the alignment,
/// which needs the vehicle at rest, is turned off and the status says so (the scenario was invalid at
/// once, "…at rest for -0 s only…").
#[test]
fn replacing_the_segments_drops_an_alignment_they_cannot_hold() {
    let text = sinsim_gui::examples::example("ship-align").unwrap();
    let draft = Draft::from_toml(text, "ship-align.toml").unwrap();
    assert!(draft.align.on);
    let mut h = harness(SinsimApp::new(draft), 1.0 / 30.0);
    settle(&mut h);
    retype(&mut h, "at", "5");
    h.get_by_label("Live").click();
    h.run_steps(20);
    h.get_by_label("Stop live").click();
    h.run_steps(3);
    h.get_by_label("Replace the segments").click();
    h.run_steps(3);
    let app = h.state();
    assert!(app.error.is_none(), "{:?}", app.error);
    assert!(!app.draft.align.on);
    assert!(
        app.status.contains("alignment turned off"),
        "{}",
        app.status
    );
    assert!(!format!("{:?}", app.error).contains("-0"));
}

/// A live command's key flies it while held (docs/gui.md): a left turn stopped when the arrow key was
/// let go (it kept turning); a click on a button keeps its command on.
#[test]
fn live_keys_fly_while_held_and_buttons_latch() {
    let mut h = harness(SinsimApp::default(), 1.0 / 30.0);
    settle(&mut h);
    h.get_by_label("Live").click();
    h.run_steps(5);
    let key = |h: &mut Harness<'static, SinsimApp>, pressed: bool| {
        h.event(egui::Event::Key {
            key: egui::Key::ArrowLeft,
            physical_key: None,
            pressed,
            repeat: false,
            modifiers: egui::Modifiers::NONE,
        });
        h.run_steps(3);
    };
    key(&mut h, true);
    assert_eq!(live(&h).command, "Turn left");
    h.run_steps(10);
    assert_eq!(live(&h).command, "Turn left", "held");
    key(&mut h, false);
    assert_eq!(live(&h).command, "Cruise", "let go");
    h.get_by_label("Turn right (ArrowRight)").click();
    h.run_steps(10);
    assert_eq!(live(&h).command, "Turn right", "a click latches");
}

/// In live mode the time plots follow the flight: their view was clamped to the first frame's
/// 0.065 s and stayed there while the vehicle flew on (the plots showed the first instant only).
#[test]
fn live_plots_follow_the_flight() {
    let mut h = harness(SinsimApp::default(), 0.1);
    settle(&mut h);
    h.get_by_label("Live").click();
    h.run_steps(1);
    h.state_mut().live.as_mut().unwrap().speedup = 20.0;
    h.get_by_label("IMU").click();
    for _ in 0..60 {
        h.step();
    }
    let l = h.state_mut().live.as_mut().unwrap();
    l.wait();
    let t = l.t;
    h.run_steps(3);
    let (a, b) = h.state().view.expect("a plot over time");
    assert!(t > 60.0, "flew {t} s");
    assert!(b >= 0.8 * t && a <= 0.1 * t, "the view {a}..{b} at t = {t}");
}
