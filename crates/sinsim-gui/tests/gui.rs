//! The window driven headless through its accessibility tree (egui_kittest): what a user clicks and types,
//! and what the window then shows.

use egui::{Key, Modifiers};
use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;
use sinsim::scenario::Scenario;
use sinsim::sim::{ErrorTable, Simulation, TABLE_ROWS};
use sinsim::{Named, SegmentKind};
use sinsim_gui::app::{cell, table_rows};
use sinsim_gui::draft::Draft;
use sinsim_gui::SinsimApp;

mod common;
use common::{example, harness, retype, row, settle};

/// Every kind from the "Add segment" menu, in a flyable order: decelerate to rest (its end changed from
/// a duration to a final speed in the editor), static, sway (at rest too, with its default amplitudes
/// and periods), accelerate, then the others.
#[test]
fn adding_one_segment_of_each_kind_through_the_menu() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    let before = h.state().draft.segments.len();
    let order = [
        "Decelerate",
        "Static",
        "Sway",
        "Accelerate",
        "Uniform",
        "Turn",
        "Climb",
        "Dive",
        "Custom",
    ];
    for label in order {
        h.get_by_label("Add segment").click();
        h.run_steps(2);
        h.get_by_label(label).click();
        h.run_steps(2);
        if label == "Decelerate" {
            retype(&mut h, "Duration (or)", "");
            retype(&mut h, "To speed (or)", "0");
            h.key_press(Key::Enter);
            h.run_steps(2);
        }
    }
    let app = h.state_mut();
    let kinds: Vec<&str> = app.draft.segments[before..]
        .iter()
        .map(|s| s.kind.as_str())
        .collect();
    let want: Vec<&str> = order
        .iter()
        .map(|l| {
            SegmentKind::ALL
                .iter()
                .find(|(_, k)| k.label() == *l)
                .unwrap()
                .0
        })
        .collect();
    assert_eq!(kinds, want);
    assert_eq!(want.len(), SegmentKind::ALL.len());
    assert!(app.validate(), "{:?}", app.error);
    let s = app.scenario.as_ref().unwrap();
    assert_eq!(s.segments.len(), before + SegmentKind::ALL.len());
    // The scenario the library made of them plans and has the expected kinds in order.
    let plan = s.plan().unwrap();
    let planned: Vec<&str> = plan.segments[before..]
        .iter()
        .map(|s| s.kind.name())
        .collect();
    assert_eq!(planned, want);
    // The decelerate segment ends at rest, as typed.
    assert_eq!(plan.segments[before].speed.1, 0.0);
}

#[test]
fn editing_a_parameter_changes_the_plotted_trajectory() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    let end_before = *h
        .state()
        .result
        .as_ref()
        .unwrap()
        .track
        .last()
        .unwrap()
        .1
        .last()
        .unwrap();
    let yaw_before = h.state().result.as_ref().unwrap().attitude[2]
        .last()
        .unwrap()[1];
    row(&h, 2).click();
    h.run_steps(2);
    retype(&mut h, "Heading change", "180");
    assert_eq!(h.state().draft.segments[1].values["angle_deg"], "180");
    settle(&mut h);
    let r = h.state().result.as_ref().unwrap();
    let end_after = *r.track.last().unwrap().1.last().unwrap();
    let yaw_after = r.attitude[2].last().unwrap()[1];
    // A left turn of 180° instead of 90°: the final yaw (counter-clockwise) grows by 90°.
    assert!(
        (yaw_after - yaw_before - 90.0).abs() < 1e-6,
        "{yaw_before} → {yaw_after}"
    );
    let moved =
        ((end_after[0] - end_before[0]).powi(2) + (end_after[1] - end_before[1]).powi(2)).sqrt();
    assert!(moved > 100.0, "the track's end moved {moved} m");
}

#[test]
fn an_invalid_value_shows_its_message_and_does_not_run() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    let samples = h.state().result.as_ref().unwrap().samples;
    row(&h, 2).click();
    h.run_steps(2);
    retype(&mut h, "Heading change", "ninety");
    h.run_steps(3);
    assert!(!h.state().running());
    // The banner names the segment and the field; under its red row in the list and under the
    // field the message is whole, in the field's words.
    h.get_by_label("Not valid: segment 2, Heading change");
    assert_eq!(
        h.query_all_by_label_contains("Heading change = \"ninety\" is not a number")
            .count(),
        2
    );
    assert!(h.query_by_label_contains("`angle_deg`").is_none());
    // A value the number parser accepts but the scenario rules refuse: the library's message.
    retype(&mut h, "Heading change", "-10");
    h.run_steps(3);
    assert!(!h.state().running());
    let e = h.state().error.clone().expect("an error");
    assert_eq!(e.segment(), Some(2));
    assert!(
        e.message().contains("`angle_deg` = -10 is out of range"),
        "{e}"
    );
    assert!(
        h.query_all_by_label_contains("Heading change = -10 is out of range")
            .count()
            >= 1,
        "{e}"
    );
    // The last result stays on screen.
    assert_eq!(h.state().result.as_ref().unwrap().samples, samples);
}

/// The Table 2 view shows what `sinsim run` prints for the same scenario: the errors at the first update
/// at or after each output time and at the end, formatted `{:.3e}`, computed here independently with the
/// library's pipeline.
#[test]
fn table_2_view_shows_the_numbers_of_sinsim_run() {
    let text = include_str!("../../../examples/car.toml");
    let mut h = harness(SinsimApp::new(Draft::from_toml(text, "car.toml").unwrap()));
    settle(&mut h);
    h.get_by_label("Table 2").click();
    h.run_steps(2);

    let s = Scenario::from_toml_str(text, "car.toml").unwrap();
    let p = Simulation::new(&s).run().unwrap();
    let mut table = ErrorTable::new(&s.output.times_s, p.initial_error());
    let mut last = None;
    for step in p {
        if let Some(u) = step.unwrap().update {
            if table.due(u.nav.t) {
                table.record(u.nav.t, u.error());
            }
            last = Some(u);
        }
    }
    table.last = last.unwrap().error();
    assert!(table.at.len() >= 5);
    // The rows `sinsim run` prints, and the height error.
    assert_eq!(table_rows().len(), TABLE_ROWS.len() + 1);
    for (label, f) in table_rows() {
        assert!(h.query_by_label(label).is_some(), "{label}");
        for e in table.at.iter().chain([&table.last]) {
            let c = cell(f(e));
            assert!(
                !h.query_all_by_label(&c).collect::<Vec<_>>().is_empty(),
                "{label} at {} s: {c} not shown",
                e.t
            );
        }
    }
    assert_eq!(
        h.state().result.as_ref().unwrap().table.as_ref(),
        Some(&table)
    );
}

#[test]
fn save_and_open_round_trip_and_the_file_runs_in_the_cli_format() {
    let dir = std::env::temp_dir().join(format!("sinsim-gui-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("saved.toml");
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    row(&h, 3).click();
    h.run_steps(2);
    retype(&mut h, "Duration", "42.5");
    retype(&mut h, "File", path.to_str().unwrap());
    h.get_by_label("Save").click();
    h.run_steps(1);
    assert!(
        h.state().status.starts_with("saved"),
        "{}",
        h.state().status
    );
    let saved = h.state().draft.clone();
    // The saved file is a scenario the CLI's parser reads, equal to what the editor holds.
    let text = std::fs::read_to_string(&path).unwrap();
    let from_file = Scenario::from_toml_str(&text, "saved.toml").unwrap();
    let mut in_editor = saved.scenario().unwrap();
    in_editor.origin = from_file.origin.clone();
    for s in in_editor.segments.iter_mut() {
        s.line = None;
    }
    let mut f = from_file.clone();
    for s in f.segments.iter_mut() {
        s.line = None;
    }
    assert_eq!(f.segments, in_editor.segments);
    assert_eq!(f.segments[2].motion, in_editor.segments[2].motion);
    // Change something, then open the file again: the saved draft comes back (numbers as the file
    // writes them: "34.0" reads back as "34", the same scenario).
    retype(&mut h, "Name", "changed");
    assert_eq!(h.state().draft.name, "changed");
    // The change is unsaved: Open asks first.
    h.get_by_label("Open").click();
    h.run_steps(3);
    assert_eq!(h.state().draft.name, "changed");
    h.get_by_label("Open anyway").click();
    h.run_steps(3);
    assert!(
        h.state().status.starts_with("opened"),
        "{}",
        h.state().status
    );
    assert_eq!(h.state().draft.name, "gui-scenario");
    assert_eq!(h.state().draft.to_toml(), saved.to_toml());
    assert_eq!(h.state().draft.segments[2].values["duration_s"], "42.5");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Steps the window until the live vehicle's clock has advanced by `seconds`.
fn fly(h: &mut Harness<'static, SinsimApp>, seconds: f64) {
    let until = h.state().live.as_ref().unwrap().t + seconds;
    for _ in 0..10_000 {
        if h.state().live.as_ref().unwrap().t >= until {
            return;
        }
        h.step();
    }
    panic!("the live clock did not advance");
}

/// Waits until the live worker has flown everything asked of it, and lets the window take its snapshot.
fn settle_live(h: &mut Harness<'static, SinsimApp>) {
    h.state().live.as_ref().unwrap().wait();
    h.step();
    h.state().live.as_ref().unwrap().wait();
    h.step();
}

/// Live mode: a few simulated seconds of cruise, a left turn from its button, a right turn from the
/// arrow key, cruise again; stopping puts the flight into the editor as segments, which make a valid
/// scenario whose final heading is the sum of the turns.
#[test]
fn live_mode_records_the_turns_flown_as_segments() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    h.get_by_label("Live").click();
    h.run_steps(1);
    assert!(h.state().live.is_some());
    fly(&mut h, 2.0);
    h.get_by_label("Turn left (ArrowLeft)").click();
    h.step();
    fly(&mut h, 8.0);
    // A key flies its command while held.
    h.event(key_down(Key::ArrowRight));
    h.step();
    fly(&mut h, 4.0);
    h.get_by_label("Cruise (Space)").click();
    h.step();
    fly(&mut h, 2.0);
    // The errors are on screen while flying (the worker's newest snapshot).
    settle_live(&mut h);
    assert!(h.state().result.as_ref().unwrap().err_horizontal.len() > 10);
    h.get_by_label("Stop live").click();
    h.run_steps(3);
    h.get_by_label("Replace the segments").click();
    h.run_steps(3);
    let app = h.state_mut();
    assert!(app.live.is_none());
    let segs = app.draft.segments.clone();
    let kinds: Vec<(&str, &str)> = segs
        .iter()
        .map(|s| {
            (
                s.kind.as_str(),
                s.values.get("direction").map_or("", String::as_str),
            )
        })
        .collect();
    assert_eq!(
        kinds,
        [
            ("uniform", ""),
            ("turn", "left"),
            ("turn", "right"),
            ("uniform", "")
        ]
    );
    assert!(app.validate(), "{:?}", app.error);
    let s = app.scenario.as_ref().unwrap();
    let plan = s.plan().unwrap();
    let (l, r): (f64, f64) = (
        segs[1].values["angle_deg"].parse().unwrap(),
        segs[2].values["angle_deg"].parse().unwrap(),
    );
    assert!(l > 30.0 && r > 5.0, "{l} {r}");
    let yaw_end = plan.segments.last().unwrap().yaw_deg.1;
    assert!((yaw_end - (l - r)).abs() < 1e-6, "{yaw_end} vs {l} − {r}");
}

/// Monte Carlo from the Errors tab: the runs typed, the statistics those of the library's `monte_carlo`
/// for the same scenario (bit for bit: the runs' seeds are fixed), shown as σ envelopes; an edit clears
/// them.
#[test]
fn monte_carlo_envelopes_from_the_errors_tab() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    h.get_by_label("Errors").click();
    h.run_steps(1);
    retype(&mut h, "Runs", "6");
    h.get_by_label("Monte Carlo").click();
    h.run_steps(1);
    h.state_mut().wait_for_monte_carlo();
    h.run_steps(1);
    assert!(
        h.query_all_by_label("Monte Carlo mean ± σ of 6 runs")
            .count()
            == 3
    );
    let s = h.state().scenario.clone().unwrap();
    let got = h.state().mc.clone().unwrap();
    let plan = s.plan().unwrap();
    let updates = (plan.duration() * s.imu.rate_hz) as u64 / s.nav.config.subsamples as u64;
    let every = (updates / (sinsim_gui::jobs::POINTS / 8)).max(1);
    let want =
        sinsim::analysis::montecarlo::monte_carlo(&s, s.imu.rate_hz, 6, every, &|| {}).unwrap();
    assert_eq!(got, want);
    assert!(got.std.last().unwrap()[6] > 0.0);
    // Bad run counts are refused with a message.
    retype(&mut h, "Runs", "1");
    h.get_by_label("Monte Carlo").click();
    h.run_steps(1);
    assert!(h.state().status.contains("allowed an integer >= 2"));
    // Editing the scenario clears the statistics of the old one.
    retype(&mut h, "Seed", "2");
    assert!(h.state().mc.is_none());
}

/// Export: the CLI's files for the scenario in the editor, written in-process by the library's report
/// layer (no `sinsim` process), whose final error is the one the Table 2 view shows.
#[test]
fn export_writes_the_cli_files() {
    let dir = std::env::temp_dir().join(format!("sinsim-gui-export-{}", std::process::id()));
    let text = include_str!("../../../examples/car.toml");
    let mut h = harness(SinsimApp::new(Draft::from_toml(text, "car.toml").unwrap()));
    settle(&mut h);
    retype(&mut h, "Export to", dir.to_str().unwrap());
    h.get_by_label("Export").click();
    h.run_steps(1);
    h.state_mut().wait_for_export();
    let status = h.state().status.clone();
    assert!(status.starts_with("exported"), "{status}");
    for f in [
        "scenario.toml",
        "truth.csv",
        "imu_ideal.csv",
        "imu.csv",
        "nav.csv",
        "errors.csv",
        "summary.json",
        "trajectory.png",
        "errors.svg",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let cli_final = summary["final"]["pos_horizontal_m"].as_f64().unwrap();
    let gui_final = h
        .state()
        .result
        .as_ref()
        .unwrap()
        .table
        .as_ref()
        .unwrap()
        .last
        .horizontal;
    assert_eq!(cli_final, gui_final);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The Table 2 view at times the user chooses: typed in the Scenario section, written as
/// `[output] times_s`, and shown as the table's columns.
#[test]
fn table_2_at_chosen_times() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    retype(&mut h, "Table 2 times", "3, 12.5, 40");
    settle(&mut h);
    let s = h.state().scenario.clone().unwrap();
    assert_eq!(s.output.times_s, [3.0, 12.5, 40.0]);
    h.get_by_label("Table 2").click();
    h.run_steps(2);
    let t = h.state().result.as_ref().unwrap().table.clone().unwrap();
    assert_eq!(t.at.len(), 3);
    for (e, want) in t.at.iter().zip([3.0, 12.5, 40.0]) {
        // The first update at or after each time (updates every 20 ms here).
        assert!(
            e.t >= want - 1e-9 && e.t < want + 0.02 + 1e-9,
            "{} for {want}",
            e.t
        );
        assert!(h.query_by_label(&format!("{} s", e.t)).is_some());
    }
    retype(&mut h, "Table 2 times", "3, soon");
    h.run_steps(2);
    assert!(h
        .state()
        .error
        .as_ref()
        .unwrap()
        .message()
        .contains("`times_s` = \"soon\" is not a number"));
}

/// Typing a whole value, one key per frame, into a field while the error banner above comes and goes
/// (an emptied field is invalid, a full one valid again) keeps the focus in that field: "17.0" into
/// *Steady turn* stays there (it used to put "7.0" into *Roll-in*), and "2,77" into *Table 2 times* too.
#[test]
fn typing_keeps_the_focus_while_the_error_banner_comes_and_goes() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    row(&h, 2).click();
    h.run_steps(2);
    let type_slowly = |h: &mut Harness<'static, SinsimApp>, label: &str, text: &str| {
        h.get_by_label(label).click();
        h.run_steps(1);
        h.key_press_modifiers(Modifiers::COMMAND, Key::A);
        h.run_steps(1);
        h.key_press(Key::Backspace);
        h.run_steps(2);
        for c in text.chars() {
            h.event(egui::Event::Text(c.to_string()));
            h.run_steps(2);
        }
    };
    type_slowly(&mut h, "Steady turn", "17.0");
    let app = h.state();
    assert_eq!(app.draft.segments[1].values["duration_s"], "17.0");
    assert_eq!(app.draft.segments[1].values["roll_s"], "3");
    type_slowly(&mut h, "Table 2 times", "2,77");
    assert_eq!(h.state().draft.times, "2,77");
    assert!(h.state().error.is_none(), "{:?}", h.state().error);
}

/// In live mode the keys fly the vehicle only while no text field has the focus: "w" typed into
/// *Export to* is a letter of the path, not a throttle command; outside the field W throttles up.
#[test]
fn live_keys_do_not_fire_while_typing() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    h.get_by_label("Live").click();
    h.run_steps(2);
    h.get_by_label("Export to").click();
    h.run_steps(1);
    h.key_press(Key::W);
    h.event(egui::Event::Text("w".into()));
    h.run_steps(2);
    assert_eq!(h.state().live.as_ref().unwrap().command, "Cruise");
    assert_eq!(h.state().export_dir, "outw");
    // Away from the field (Escape leaves it), W is the throttle again.
    h.key_press(Key::Escape);
    h.run_steps(1);
    h.event(key_down(Key::W));
    h.run_steps(1);
    assert_eq!(h.state().live.as_ref().unwrap().command, "Throttle up");
}

/// A key pressed and held (no release yet).
fn key_down(key: Key) -> egui::Event {
    egui::Event::Key {
        key,
        physical_key: None,
        pressed: true,
        repeat: false,
        modifiers: Modifiers::NONE,
    }
}

/// The GNSS / fusion section: ticking the receiver and the filter, typing a lever arm and an outage,
/// the GNSS/INS tab shows the filter's errors, and the draft writes the `[gnss]` and `[fusion]` tables
/// the library reads.
#[test]
fn gnss_and_fusion_from_the_editor() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    h.get_by_label("GNSS / fusion").click();
    h.run_steps(1);
    h.get_by_label("GNSS receiver").click();
    h.run_steps(1);
    h.get_by_label("GNSS/INS filter").click();
    h.run_steps(1);
    assert_eq!(
        h.state().draft.scenario().unwrap().fusion.unwrap().states,
        15
    );
    h.get_by_label("Estimate scale factors (21 states)").click();
    h.run_steps(1);
    retype(&mut h, "Outages", "10-20");
    settle(&mut h);
    let s = h.state().draft.scenario().unwrap();
    let g = s.gnss.as_ref().expect("a receiver");
    assert_eq!(g.outages, vec![[10.0, 20.0]]);
    assert_eq!(g.preset, Some(sinsim::gnss::GnssPreset::Rtk));
    assert_eq!(s.fusion.as_ref().expect("a filter").states, 21);
    h.get_by_label("GNSS/INS").click();
    h.run_steps(2);
    let fixes = Simulation::new(&s)
        .run()
        .unwrap()
        .filter(|st| st.as_ref().unwrap().fix().is_some())
        .count();
    let text = format!("{fixes} GNSS fixes; errors with ±3σ");
    assert!(
        h.query_by_label_contains(&text).is_some(),
        "the tab says how many fixes: {text}"
    );
    // A malformed outage is refused with the field named, and the run is not started.
    retype(&mut h, "Outages", "10 to 20");
    h.run_steps(3);
    assert!(h
        .query_by_label_contains("outage \"10 to 20\" is not start-end")
        .is_some());
}

/// A link into the window (the page address's query in a browser) opens the example, shows the tab
/// and starts the Monte Carlo it names; live mode at the speed-up given. A key or value it does not
/// know is refused in the status line with what is allowed, and what it names after that is not done.
#[test]
fn a_link_opens_the_example_tab_and_monte_carlo_it_names() {
    use sinsim_gui::app::Tab;
    let mut app = SinsimApp::default();
    app.follow_link("?example=car-gnss&tab=gnss&montecarlo=3");
    assert_eq!(app.draft.name, "car-gnss");
    assert_eq!(app.tab, Tab::Fusion);
    app.wait_for_monte_carlo();
    let m = app.mc.as_ref().expect("the Monte Carlo ran");
    assert_eq!(m.runs, 3);
    assert!(m.fusion.is_some());
    assert_eq!(
        app.status,
        "Monte Carlo of 3 runs: σ envelopes in Errors, the filter's NEES in GNSS/INS"
    );

    let mut app = SinsimApp::default();
    app.follow_link("live=5");
    assert_eq!(app.live.as_ref().expect("flying").speedup, 5.0);

    for (link, says) in [
        ("?colour=red", "link: no key `colour`; allowed: example="),
        (
            "?example=boat",
            "link: example `boat` is not one; allowed: paper, car",
        ),
        (
            "?tab=map&montecarlo=3",
            "link: tab `map` is not one; allowed: trajectory",
        ),
        (
            "?live=100",
            "link: live `100` is not a speed-up; allowed: a number from 0.25 to 20",
        ),
        (
            "?montecarlo=1",
            "Monte Carlo runs \"1\": allowed an integer >= 2",
        ),
    ] {
        let mut app = SinsimApp::default();
        app.follow_link(link);
        assert!(app.status.starts_with(says), "{link}: {}", app.status);
        assert!(app.mc.is_none() && !app.running_monte_carlo(), "{link}");
        assert!(app.live.is_none(), "{link}");
    }
}

/// Zoomed in on the IMU tab, the plots show every sample: the 600 s car-gnss run at 200 Hz keeps one
/// sample in 30 for the whole run, and once the view stays on a stretch for a moment the stretch is
/// run again with every sample kept. The points shown in the stretch are then exactly the library's
/// measured gyro rate at each sample (read here from the library's own stream, dθ/dt in °/s), and
/// outside it the whole run's thinned points, unchanged.
#[test]
fn zoomed_in_the_plots_show_every_sample() {
    let mut h = example("car-gnss");
    settle(&mut h);
    h.get_by_label("IMU").click();
    h.run_steps(2);
    let full = h.state().view.expect("a plot over time");
    assert!(full.1 - full.0 > 500.0, "{full:?}");
    // Zoom in (as a pinch or Ctrl+wheel does) with the pointer on the gyro plot.
    h.event(egui::Event::PointerMoved(egui::pos2(900.0, 250.0)));
    for _ in 0..6 {
        h.event(egui::Event::Zoom(2.0));
        h.run_steps(1);
    }
    h.run_steps(4); // the view settles (the zoom takes a frame to land)
    let ctx = h.ctx.clone();
    h.state_mut().wait_for_zoom(&ctx);
    h.run_steps(1);
    let app = h.state();
    let view = app.view.unwrap();
    assert!(view.1 - view.0 < 20.0, "zoomed to {view:?}");
    let d = app
        .detail
        .as_ref()
        .expect("the stretch in view was run again");
    assert_eq!(d.every, 1, "every sample in a stretch of {:?}", d.window);
    assert!(d.window.0 <= view.0.max(0.0) && d.window.1 >= view.1);
    let shown = app.shown().unwrap();
    let base = app.result.clone().unwrap();
    // The library's stream, sample by sample.
    let s = app.scenario.clone().unwrap();
    let mut gyro_x = Vec::new();
    for st in Simulation::new(&s).run().unwrap() {
        let st = st.unwrap();
        let t = st.sample.truth.t;
        if t > d.window.1 {
            break;
        }
        if t >= d.window.0 {
            let rate = st.measured.dtheta.to_array()[0] / st.sample.imu.dt;
            gyro_x.push([t, rate.to_degrees()]);
        }
    }
    let inside: Vec<[f64; 2]> = shown.gyro_measured[0]
        .iter()
        .filter(|p| p[0] >= d.window.0 && p[0] <= d.window.1)
        .copied()
        .collect();
    assert!(
        inside.len() > 2000,
        "{} samples in the stretch",
        inside.len()
    );
    assert_eq!(inside.len(), gyro_x.len());
    for (a, b) in inside.iter().zip(&gyro_x) {
        assert_eq!(a[0], b[0]);
        assert!(
            (a[1] - b[1]).abs() <= 1e-12 * b[1].abs().max(1.0),
            "{a:?} vs {b:?}"
        );
    }
    let outside = |r: &sinsim_gui::jobs::SimResult| -> Vec<[f64; 2]> {
        r.gyro_measured[0]
            .iter()
            .filter(|p| p[0] < d.window.0 || p[0] > d.window.1)
            .copied()
            .collect()
    };
    assert_eq!(outside(&shown), outside(&base));
}

/// The GNSS/INS tab's numbers are the run's (the library's tallies over every update, as in
/// `summary.json`), not the plotted points': they read 0.812 m, then 1.586 m after a Ctrl+wheel zoom
/// spliced a full-rate stretch into the curves. Here they equal `summary.json`'s of the same scenario
/// (`fusion.filter.rms_with_gnss`, `…smoother_errors…`, the pure inertial error at the end) and do not
/// change when the view zooms in and the stretch in view is run again.
#[test]
fn the_fusion_numbers_are_the_runs_not_the_plots() {
    let mut h = example("car-gnss");
    settle(&mut h);
    h.get_by_label("GNSS/INS").click();
    h.run_steps(2);
    // What the tab says (the label shown is this text).
    let said = |h: &Harness<'static, SinsimApp>| {
        let app = h.state();
        let r = app.shown().unwrap();
        let text = sinsim_gui::app::fusion_numbers(
            r.fused.as_ref().unwrap(),
            r.table.as_ref().map(|t| t.last.horizontal),
        );
        h.get_by_label(&text);
        text
    };
    let before = said(&h);
    // The library's summary of the same scenario.
    let s = h.state().scenario.clone().unwrap();
    let (_, mem) = sinsim::report::run_in_memory(&s, Default::default(), &mut |_, _| true).unwrap();
    let summary: serde_json::Value = serde_json::from_slice(&mem.files["summary.json"]).unwrap();
    let f = &summary["fusion"];
    let filtered = f["filter"]["rms_with_gnss"]["horizontal_m"]
        .as_f64()
        .unwrap();
    assert!(
        before.contains(&format!("with GNSS {filtered:.3} m filtered")),
        "{before} vs {filtered}"
    );
    if let Some(smoothed) = f["smoother_errors"]["rms_with_gnss"]["horizontal_m"].as_f64() {
        assert!(
            before.contains(&format!("{smoothed:.3} m smoothed")),
            "{before}"
        );
    }
    let inertial = summary["final"]["pos_horizontal_m"].as_f64().unwrap();
    assert!(
        before.contains(&format!("{inertial:.3} m pure inertial")),
        "{before}"
    );
    // Zoom in on the horizontal error plot; the stretch in view is run again at full rate.
    h.event(egui::Event::PointerMoved(egui::pos2(900.0, 250.0)));
    for _ in 0..6 {
        h.event(egui::Event::Zoom(2.0));
        h.run_steps(1);
    }
    h.run_steps(4);
    let ctx = h.ctx.clone();
    h.state_mut().wait_for_zoom(&ctx);
    h.run_steps(2);
    assert!(h.state().detail.is_some(), "the zoom ran the stretch again");
    let after = said(&h);
    assert_eq!(before, after);
}

/// `scripts/build-web.sh` reads the wasm file from the target directory cargo builds into: with
/// `CARGO_TARGET_DIR` set (as users and CI caches do) it read `target/…` and failed with "No such file".
#[test]
fn the_web_build_reads_cargos_target_directory() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scripts/build-web.sh");
    let elsewhere = std::env::temp_dir().join("sinsim-elsewhere-target");
    let o = std::process::Command::new("bash")
        .args([script, "--wasm-path"])
        .env("CARGO_TARGET_DIR", &elsewhere)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let path = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        path.trim(),
        elsewhere
            .join("wasm32-unknown-unknown/web/sinsim-gui.wasm")
            .to_string_lossy()
    );
}

/// The plot named `name`'s memory: its bounds and its plot area on screen.
fn plot_memory(h: &Harness<'static, SinsimApp>, name: &str) -> egui_plot::PlotMemory {
    egui_plot::PlotMemory::load(&h.ctx, sinsim_gui::app::plot_id(name))
        .unwrap_or_else(|| panic!("no plot {name}"))
}

/// Ctrl+wheel zooms time only (it zoomed y too, leaving one 3σ line in view), the plain wheel pans in
/// time and stops at the run's ends (it panned into empty time), a double click resets the view; and
/// stacked plots' areas start at the same pixel (their time axes were offset by up to 14 px, so the
/// outage boxes and the shared cursor did not line up).
#[test]
fn time_zoom_and_pan_stay_on_time_and_inside_the_run() {
    // Frames of 1/20 s, so that two clicks fall within a double click's 0.3 s.
    let text = sinsim_gui::examples::example("car-gnss").unwrap();
    let draft = Draft::from_toml(text, "car-gnss.toml").unwrap();
    let mut h = common::harness_dt(SinsimApp::new(draft), 0.05);
    h.run_steps(20);
    h.state_mut().wait_for_simulation();
    h.run_steps(2);
    h.get_by_label("IMU").click();
    h.run_steps(3);
    let duration = h.state().result.as_ref().unwrap().duration_s;
    let gyro = plot_memory(&h, "gyro");
    let accel = plot_memory(&h, "accel");
    let (g, a) = (
        gyro.transform().frame().left(),
        accel.transform().frame().left(),
    );
    assert!((g - a).abs() < 0.5, "plot areas start at {g} and {a}");
    let y_before = gyro.bounds().range_y();
    let centre = gyro.transform().frame().center();
    h.event(egui::Event::PointerMoved(centre));
    for _ in 0..3 {
        h.event(egui::Event::Zoom(2.0));
        h.run_steps(1);
    }
    h.run_steps(2);
    let zoomed = plot_memory(&h, "gyro");
    let x = zoomed.bounds().range_x();
    assert!(x.end() - x.start() < 0.3 * duration, "time zoomed to {x:?}");
    assert_eq!(zoomed.bounds().range_y(), y_before, "y kept its fit");
    // Pan far to the right with the wheel: the view stops at the run's end, its width kept.
    let width = x.end() - x.start();
    for _ in 0..60 {
        h.event(egui::Event::MouseWheel {
            unit: egui::MouseWheelUnit::Point,
            delta: egui::vec2(-400.0, 0.0),
            modifiers: Modifiers::NONE,
            phase: egui::TouchPhase::Move,
            source: egui::MouseWheelSource::Wheel,
        });
        h.run_steps(1);
    }
    h.run_steps(2);
    let (a, b) = h.state().view.unwrap();
    assert!(
        b <= 1.05 * duration + 1e-6,
        "panned to {a}..{b} past the end {duration}"
    );
    assert!(
        (b - a - width).abs() < 1e-6 * duration,
        "the width changed: {}",
        b - a
    );
    // A double click resets to the whole run.
    for pressed in [true, false, true, false] {
        h.event(egui::Event::PointerButton {
            pos: centre,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: Modifiers::NONE,
        });
        h.step();
    }
    h.run_steps(3);
    let (a, b) = h.state().view.unwrap();
    assert!(b - a > 0.9 * duration, "after a double click: {a}..{b}");
}

/// A view is moved, not resized, into the run's limits; one wider than the run is the whole run.
#[test]
fn views_are_clamped_to_the_run() {
    use sinsim_gui::app::clamped_view;
    assert_eq!(clamped_view((10.0, 20.0), (0.0, 100.0)), (10.0, 20.0));
    assert_eq!(clamped_view((95.0, 125.0), (0.0, 100.0)), (70.0, 100.0));
    assert_eq!(clamped_view((-30.0, -10.0), (0.0, 100.0)), (0.0, 20.0));
    assert_eq!(clamped_view((-50.0, 300.0), (0.0, 100.0)), (0.0, 100.0));
}

/// Hovering a plot over time reads out, beside the pointer, the time, the segment flown then (from the
/// library's plan), and the nearest point's value of each series with its unit (docs/gui.md says so;
/// nothing was shown).
#[test]
fn hovering_a_plot_reads_out_time_segment_and_values() {
    let mut h = example("car-gnss");
    settle(&mut h);
    h.get_by_label("IMU").click();
    h.run_steps(3);
    let gyro = plot_memory(&h, "gyro");
    let at = gyro.transform().frame().center();
    let t = gyro.transform().value_from_position(at).x;
    h.event(egui::Event::PointerMoved(at));
    h.run_steps(2);
    let plan = h.state().plan.clone().unwrap();
    let seg = plan
        .segments
        .iter()
        .position(|s| s.t_start <= t && t < s.t_end)
        .unwrap();
    let kind = plan.segments[seg].kind.name();
    h.get_by_label_contains(&format!("segment {} ({kind})", seg + 1));
    // The nearest plotted point of the measured x gyro, found by a plain scan.
    let r = h.state().shown().unwrap();
    let p = r.gyro_measured[0]
        .iter()
        .min_by(|a, b| (a[0] - t).abs().total_cmp(&(b[0] - t).abs()))
        .unwrap();
    let expected =
        sinsim_gui::app::readout_text(&r, t, &[("x measured", &r.gyro_measured[0])], "°/s");
    let line = expected.lines().nth(1).unwrap().to_string();
    assert!(
        line.starts_with("x measured: ") && line.ends_with(" °/s"),
        "{line}"
    );
    let shown: f64 = line["x measured: ".len()..line.len() - " °/s".len()]
        .parse()
        .unwrap();
    assert!(
        (shown - p[1]).abs() <= 1e-3 * p[1].abs().max(1e-3),
        "{shown} vs {}",
        p[1]
    );
    h.get_by_label_contains(&line);
}

/// For a GNSS/INS scenario the Errors tab and Table 2 say that they show the pure inertial solution
/// (2092 m at the end of car-gnss while the filter is at centimetres, shown without a word), and offer
/// the filter's errors: its Table 2 at each output time equals `fused_errors.csv`'s row at that time
/// (the library's report of the same scenario), and its end error is the GNSS/INS tab's.
#[test]
fn errors_and_table_say_pure_inertial_and_offer_the_filter() {
    let mut h = example("car-gnss");
    settle(&mut h);
    h.get_by_label("Errors").click();
    h.run_steps(2);
    h.get_by_label_contains("The pure inertial solution's errors");
    // The tab bar keeps one line (the choice sits with the description, not in the bar).
    let (tabs, mc) = (
        h.get_by_label("Trajectory").rect(),
        h.get_by_label("Monte Carlo").rect(),
    );
    assert!(
        (tabs.center().y - mc.center().y).abs() < 2.0,
        "{tabs:?} vs {mc:?}"
    );
    h.get_by_label("GNSS/INS filter").click();
    h.run_steps(2);
    h.get_by_label_contains("The GNSS/INS filter's errors");
    h.get_by_label("Table 2").click();
    h.run_steps(2);
    h.get_by_label_contains("The GNSS/INS filter's error (fused − truth) at the output times");
    let r = h.state().result.clone().unwrap();
    let f = r.fused.as_ref().unwrap();
    let t = f.table.as_ref().unwrap();
    assert_eq!(Some(t.last.horizontal), f.numbers.end_horizontal_m);
    let inertial = r.table.as_ref().unwrap().last.horizontal;
    assert!(
        t.last.horizontal < 1.0 && inertial > 100.0,
        "{} vs {inertial}",
        t.last.horizontal
    );
    // The library's fused_errors at the same times.
    let s = h.state().scenario.clone().unwrap();
    let (_, mem) = sinsim::report::run_in_memory(&s, Default::default(), &mut |_, _| true).unwrap();
    let fe = &mem.tables["fused_errors"];
    let col = |name: &str| &fe.columns[fe.names.iter().position(|n| n == name).unwrap()];
    let (times, horizontal) = (col("t_s"), col("pos_horizontal_m"));
    let mut compared = 0;
    for e in &t.at {
        if let Some(k) = times.iter().position(|x| (x - e.t).abs() < 1e-9) {
            // To 1e-5: the window's smoother also keeps the plotted epochs, and each kept epoch
            // propagates the covariance there, which moves the filter's numbers by ~1e-6 relative.
            let tol = 1e-5 * horizontal[k].abs().max(1e-3);
            assert!(
                (horizontal[k] - e.horizontal).abs() < tol,
                "at {} s: {} vs {}",
                e.t,
                horizontal[k],
                e.horizontal
            );
            compared += 1;
        }
    }
    assert!(
        compared >= 3,
        "{compared} times compared of {:?}",
        t.times()
    );
    // Back to the pure inertial solution.
    h.get_by_label("pure inertial").click();
    h.run_steps(2);
    h.get_by_label_contains("The pure inertial solution's error (never corrected by GNSS)");
}

/// Plot keys sit above their plots, never over the data: the legends inside the plot areas covered the
/// end of every error curve, the third outage, the final yaw 3σ and the map's track. At 1024 × 700,
/// 1400 × 900, 1600 × 1000 and 1920 × 1080, on the map, the IMU, Errors and GNSS/INS tabs of car-gnss,
/// every key entry lies outside every plot area, and no text runs off the window.
#[test]
fn the_window_at_four_sizes_hides_no_data_and_cuts_no_text() {
    for size in [
        [1024.0, 700.0],
        [1400.0, 900.0],
        [1600.0, 1000.0],
        [1920.0, 1080.0],
    ] {
        let mut h = example("car-gnss");
        h.set_size(egui::vec2(size[0], size[1]));
        settle(&mut h);
        for (tab, plots, entries) in [
            ("Trajectory", &["map"][..], &["uniform", "turn"][..]),
            (
                "IMU",
                &["gyro", "accel"][..],
                &["measured (solid)", "ideal (dashed)"][..],
            ),
            (
                "Errors",
                &["err_att", "err_vel", "err_pos"][..],
                &["pitch", "north"][..],
            ),
            (
                "GNSS/INS",
                &["fused_h", "fused_v", "fused_yaw"][..],
                &["filter ±3σ", "smoother ±3σ", "GNSS outage (grey)"][..],
            ),
            ("Table 2", &[][..], &[][..]),
        ] {
            h.get_by_label(tab).click();
            h.run_steps(3);
            // No text runs off the window's right edge; on the plots' side (the editor scrolls) none
            // runs off its bottom either.
            let (w, hgt) = (size[0], size[1]);
            let plots_left = h.get_by_label("Trajectory").rect().left() - 8.0;
            for n in h.query_all(
                egui_kittest::kittest::By::new()
                    .predicate(|n| n.label().is_some_and(|l| !l.is_empty())),
            ) {
                let r = n.rect();
                let below = r.left() >= plots_left && r.bottom() > hgt + 1.0;
                assert!(
                    r.right() <= w + 1.0 && !below && r.left() >= -1.0,
                    "{size:?} {tab}: {:?} at {r:?} runs off the window",
                    n.accesskit_node().label()
                );
            }
            for entry in entries {
                let keys: Vec<egui::Rect> = h.query_all_by_label(entry).map(|n| n.rect()).collect();
                assert!(!keys.is_empty(), "{tab}: no key entry {entry}");
                for name in plots {
                    let frame = *plot_memory(&h, name).transform().frame();
                    for k in &keys {
                        assert!(
                            !frame.intersects(*k),
                            "{size:?} {tab}: the key {entry} at {k:?} covers the plot {name} at {frame:?}"
                        );
                    }
                }
            }
        }
    }
}

/// A flat height is drawn on an axis of about a metre (it was ±45 km: the axis of its rounding), and
/// the segment boundaries are dashed and coloured, unlike the grid.
#[test]
fn a_flat_height_gets_a_readable_axis() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    let r = h.state().result.clone().unwrap();
    let (lo, hi) = r
        .height
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[1]), b.max(p[1])));
    assert!(
        hi - lo < 1e-3,
        "the default scenario flies level: {lo}..{hi}"
    );
    let y = plot_memory(&h, "height").bounds().range_y();
    let span = y.end() - y.start();
    assert!((1.0..=2.0).contains(&span), "height axis {y:?}");
    assert!(*y.start() <= lo && *y.end() >= hi);
    h.get_by_label("segment boundaries");
    assert_eq!(
        sinsim_gui::app::min_span(&vec![[0.0, 5.0]], 1.0),
        (4.5, 5.5)
    );
    assert_eq!(
        sinsim_gui::app::min_span(&vec![[0.0, 0.0], [1.0, 30.0]], 1.0),
        (0.0, 30.0)
    );
}

/// A long run fills the plots as it streams (ship-24h showed "simulating…" on every tab for minutes):
/// before it ends, the window shows the whole planned route and the points streamed so far with the
/// share done, and *Cancel* stops it. The Monte Carlo, which had a progress bar and no Cancel, stops on *Cancel Monte Carlo*.
#[test]
fn a_long_run_streams_into_the_plots_and_cancels() {
    let text = sinsim_gui::examples::example("ship-24h").unwrap();
    let draft = Draft::from_toml(text, "ship-24h.toml").unwrap();
    let mut h = harness(SinsimApp::new(draft));
    let mut partial = None;
    for _ in 0..2000 {
        h.step();
        if let (None, Some(r)) = (&h.state().result, h.state().shown()) {
            // The first snapshot comes at once, the next a twentieth of the run later.
            if r.height.len() > 2 {
                partial = Some(r);
                break;
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let partial = partial.expect("points shown before the run ended");
    assert!(h.state().running());
    assert!(partial.height.len() > 2);
    let t_end = partial.height.last().unwrap()[0];
    assert!(t_end > 0.0 && t_end < 86_400.0, "streamed up to {t_end} s");
    // The whole planned route is on the map already, reaching far beyond what has streamed.
    let far = |pts: &[[f64; 2]]| pts.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
    let streamed: Vec<[f64; 2]> = partial.track.iter().flat_map(|(_, s)| s.clone()).collect();
    assert!(
        partial.planned.len() > 1000,
        "{} planned points",
        partial.planned.len()
    );
    assert!(
        far(&partial.planned) > 2.0 * far(&streamed),
        "{} vs {}",
        far(&partial.planned),
        far(&streamed)
    );
    h.get_by_label("planned route");
    h.run_steps(1);
    h.get_by_label_contains("simulating:");
    h.get_by_label("Cancel").click();
    h.run_steps(2);
    assert!(!h.state().running());
    assert!(
        h.state().status.contains("cancelled"),
        "{}",
        h.state().status
    );
    // The Monte Carlo of a shorter scenario, cancelled.
    let mut h = example("car-gnss");
    settle(&mut h);
    h.get_by_label("Errors").click();
    h.run_steps(1);
    retype(&mut h, "Runs", "500");
    h.get_by_label("Monte Carlo").click();
    h.run_steps(1);
    assert!(h.state().running_monte_carlo(), "{}", h.state().status);
    h.run_steps(1);
    h.get_by_label("Cancel Monte Carlo").click();
    h.run_steps(2);
    assert!(h.state().mc.is_none());
    assert!(
        h.state().status.contains("Monte Carlo cancelled"),
        "{}",
        h.state().status
    );
    assert!(h.query_by_label("Cancel Monte Carlo").is_none());
}

/// The segment list grows with the window (it kept 260 px at any size, so car-gnss's 14 segments
/// needed scrolling in a 1080 px window): at 1920 × 1080 every row shows above the editor's prompt.
#[test]
fn the_segment_list_grows_with_the_window() {
    let visible = |size: [f32; 2]| {
        let mut h = example("car-gnss");
        h.set_size(egui::vec2(size[0], size[1]));
        settle(&mut h);
        let prompt = h.get_by_label("Select a segment to edit it.").rect().top();
        let n = h.state().draft.segments.len();
        let shown = (1..=n)
            .filter(|k| common::row(&h, *k).rect().bottom() <= prompt + 0.5)
            .count();
        (shown, n)
    };
    let (big, n) = visible([1920.0, 1080.0]);
    assert_eq!(big, n, "{big} of {n} rows at 1080 px");
    let (small, _) = visible([1024.0, 700.0]);
    assert!(small >= 4 && small < n, "{small} of {n} rows at 700 px");
}

/// The Alignment tab's two plots start their plot areas at the same pixel (their y labels differ in
/// length, "0.013" beside "0.30", and the two plot areas began 7 px apart).
#[test]
fn the_alignment_plots_line_up() {
    let mut h = example("ship-align");
    settle(&mut h);
    h.get_by_label("Alignment").click();
    h.run_steps(3);
    let level = plot_memory(&h, "align_level").transform().frame().left();
    let heading = plot_memory(&h, "align_heading").transform().frame().left();
    assert!((level - heading).abs() < 0.5, "{level} vs {heading}");
}
