//! A run whose motion grows while it streams (the window's live mode): the same stream as the run of the
//! final scenario planned at once, and changes that would rewrite the past refused.

use sinsim::motion::{Segment, SegmentMotion, SpeedChangeEnd, TurnDirection};
use sinsim::scenario::Scenario;
use sinsim::sim::{Run, SimError, Simulation, Step};

const BASE: &str = r#"
name = "grow"
seed = 5
[initial]
lat_deg = 30.5
lon_deg = 114.3
height_m = 25.0
speed_mps = 15.0
[imu]
rate_hz = 100.0
preset = "tactical"
[gnss]
preset = "rtk"
rate_hz = 1.0
lever_arm_m = [0.2, 0.8, 1.5]
outages = [[12.0, 20.0]]
[fusion]
"#;

fn uniform(d: f64) -> Segment {
    SegmentMotion::Uniform { duration_s: d }.into()
}

/// A coordinated turn at 6 °/s held for `d` seconds of steady turn (its angle grows with it, as a held
/// turn in live mode does).
fn turn(d: f64) -> Segment {
    SegmentMotion::Turn {
        direction: TurnDirection::Left,
        angle_deg: 6.0 * d,
        duration_s: d,
        roll_s: 1.0,
    }
    .into()
}

fn accelerate(d: f64) -> Segment {
    SegmentMotion::Accelerate {
        accel_mps2: 0.5,
        end: SpeedChangeEnd::Duration(d),
    }
    .into()
}

fn scenario(segments: Vec<Segment>) -> Scenario {
    let mut s = Scenario::from_toml_str(
        &format!("{BASE}[[segment]]\nkind = \"uniform\"\nduration_s = 1.0\n"),
        "grow",
    )
    .unwrap();
    s.segments = segments;
    s
}

/// Streams `run` up to time `t` (every sample whose end is at or before it).
fn stream_to(run: &mut Run, t: f64, out: &mut Vec<Step>) {
    while (run.samples_taken() + 1) as f64 / run.rate_hz() <= t + 1e-9 {
        match run.next() {
            Some(step) => out.push(step.unwrap()),
            None => break,
        }
    }
}

/// The segments of the final flight: cruise 7.3 s, a turn held 9.6 s (plus its roll-out), speed up 4 s.
fn final_segments() -> Vec<Segment> {
    vec![uniform(7.3), turn(9.6 - 1.0), accelerate(4.0)]
}

/// Grows the flight as live mode does, in frames of 0.37 s: each frame replaces the segment being flown
/// by its longer version and streams up to where that segment's growing phase ends.
fn flown_live() -> (Vec<Step>, Run) {
    let s = scenario(vec![uniform(0.37)]);
    let mut run = Simulation::new(&s).run().unwrap();
    let mut steps = Vec::new();
    let frame = 0.37;
    let mut t = 0.0;
    // (segment index, its start, the segment held for h seconds, how long it is held)
    type Grow = (usize, f64, fn(f64) -> Segment, f64);
    let plan: [Grow; 3] = [
        (0, 0.0, uniform, 7.3),
        (1, 7.3, |h| turn((h - 1.0).max(0.01)), 9.6),
        (2, 7.3 + 9.6 + 1.0, accelerate, 4.0),
    ];
    for (idx, start, seg, held) in plan {
        loop {
            t += frame;
            let h = (t - start).min(held);
            if h <= 0.0 {
                // The previous segment's roll-out is being flown.
                stream_to(&mut run, t, &mut steps);
                continue;
            }
            run.replace_segments_from(idx, &[seg(h)]).unwrap();
            // The growing phase of a turn ends before its roll-out; a straight segment's at its end.
            let roll_out = if idx == 1 { 1.0 } else { 0.0 };
            let end = run.plan().segments[idx].t_end - roll_out;
            // Short of the growing phase's end, so that no sample is cut there (it may still grow).
            stream_to(&mut run, (end - 1e-6).min(t), &mut steps);
            if h >= held {
                break;
            }
        }
    }
    for step in run.by_ref() {
        steps.push(step.unwrap());
    }
    (steps, run)
}

#[test]
fn a_run_grown_while_it_streams_is_the_run_of_its_final_scenario() {
    let full = scenario(final_segments());
    let once: Vec<Step> = Simulation::new(&full)
        .run()
        .unwrap()
        .map(|s| s.unwrap())
        .collect();
    let (live, _) = flown_live();
    assert_eq!(live.len(), once.len());
    assert_eq!(
        once.len(),
        ((7.3 + 9.6 + 1.0 + 4.0) * 100.0_f64).round() as usize
    );
    let (mut fixes, mut fused) = (0, 0);
    for (a, b) in live.iter().zip(&once) {
        // The truth to rounding: a held turn's rate is its angle over its duration, which rounds in the
        // last bit differently as it grows (the stream keeps the first; the final plan has the last).
        let (ta, tb) = (a.sample.truth, b.sample.truth);
        assert_eq!(ta.t, tb.t);
        assert!(
            (ta.lat - tb.lat).abs() < 1e-15 && (ta.lon - tb.lon).abs() < 1e-15,
            "{ta:?} {tb:?}"
        );
        assert!((ta.height - tb.height).abs() < 1e-9);
        assert!(
            (ta.attitude.yaw - tb.attitude.yaw).abs() < 1e-13,
            "{ta:?} {tb:?}"
        );
        assert!((ta.attitude.roll - tb.attitude.roll).abs() < 1e-13);
        let size = b.sample.imu.dtheta.norm().max(1e-6);
        let dth = (a.sample.imu.dtheta - b.sample.imu.dtheta).norm();
        assert!(dth < 1e-14 * size, "t = {}: {dth}", ta.t);
        // The sensor errors, the navigator, the receiver and the filter simply continue.
        let dm = (a.measured.dtheta - b.measured.dtheta).norm();
        assert!(dm < 1e-14 * size, "t = {}: {dm}", ta.t);
        match (&a.update, &b.update) {
            (Some(x), Some(y)) => {
                let (ex, ey) = (x.error(), y.error());
                assert!((ex.horizontal - ey.horizontal).abs() < 1e-9, "t = {}", ta.t);
            }
            (None, None) => {}
            _ => panic!("an update in one stream only at t = {}", ta.t),
        }
        assert_eq!(a.fix().is_some(), b.fix().is_some(), "t = {}", ta.t);
        if let (Some(x), Some(y)) = (a.fix(), b.fix()) {
            fixes += 1;
            let (p, q) = (x.position, y.position);
            assert!((p.lat - q.lat).abs() < 1e-14 && (p.height - q.height).abs() < 1e-8);
        }
        if let (Some(x), Some(y)) = (a.fused(), b.fused()) {
            fused += 1;
            let (ex, ey) = (
                sinsim::NavError::new(&x.nav, &x.truth),
                sinsim::NavError::new(&y.nav, &y.truth),
            );
            assert!((ex.horizontal - ey.horizontal).abs() < 1e-8, "t = {}", ta.t);
        }
    }
    // 21.9 s at 1 Hz less the 8 s outage.
    assert!(fixes >= 12, "{fixes} fixes");
    assert!(fused > 1000, "{fused} filter updates");
}

#[test]
fn a_change_that_would_rewrite_the_streamed_motion_is_refused_and_changes_nothing() {
    let s = scenario(vec![uniform(5.0), turn(3.0)]);
    let mut run = Simulation::new(&s).run().unwrap();
    let mut steps = Vec::new();
    stream_to(&mut run, 6.5, &mut steps); // into the turn's roll-in
    let before = run.plan().clone();
    let cases: [(usize, Vec<Segment>, &str); 3] = [
        // The cruise already flown, shortened.
        (0, vec![uniform(4.0), turn(3.0)], "already generated"),
        // The turn being flown, at another rate (so another bank).
        (
            1,
            vec![SegmentMotion::Turn {
                direction: TurnDirection::Left,
                angle_deg: 20.0,
                duration_s: 3.0,
                roll_s: 1.0,
            }
            .into()],
            "changes phase",
        ),
        // The motion cut before now.
        (1, vec![], "already generated"),
    ];
    for (from, segs, expect) in cases {
        let e = run.replace_segments_from(from, &segs).unwrap_err();
        assert!(matches!(e, SimError::Continue { .. }), "{e}");
        assert!(e.to_string().contains(expect), "{e}");
        assert_eq!(run.plan(), &before);
    }
    // A smoothed plan cannot grow: a new boundary would change the motion before it.
    let mut smooth = s.clone();
    smooth.motion.smoothing_s = 0.5;
    let mut r = Simulation::new(&smooth).run().unwrap();
    let e = r.replace_segments_from(2, &[uniform(1.0)]).unwrap_err();
    assert!(e.to_string().contains("smoothed plan"), "{e}");
    // After the refusals the run streams on as the unchanged scenario.
    let rest: Vec<Step> = run.map(|s| s.unwrap()).collect();
    assert_eq!(steps.len() + rest.len(), 1000);
}
