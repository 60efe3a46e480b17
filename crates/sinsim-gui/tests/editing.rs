//! Protected, clear editing: undo and redo, the confirmations of Delete and Open, rejections at their
//! segment, the rows' start times, a turn's bank and rate.

use egui::{Key, Modifiers};
use egui_kittest::kittest::Queryable;
use sinsim_gui::jobs::Series;
use sinsim_gui::SinsimApp;

mod common;
use common::{example, harness, retype, row, row_text, settle};

/// Typing is one undo step per pause, a structural edit one of its own; Ctrl+Z takes them back in
/// order (even with the focus in a text field), Ctrl+Shift+Z and the Redo button make them again.
#[test]
fn undo_and_redo_take_back_typing_and_structural_edits() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    retype(&mut h, "Name", "flight-a");
    assert_eq!(h.state().draft.name, "flight-a");
    // A pause of two seconds (8 frames of 1/4 s), then a segment duplicated.
    h.run_steps(8);
    row(&h, 1).click();
    h.run_steps(2);
    h.get_by_label("copy").click();
    h.run_steps(2);
    assert_eq!(h.state().draft.segments.len(), 4);
    // The focus is still in Name; Ctrl+Z is the window's, not the field's.
    h.get_by_label("Name").click();
    h.run_steps(1);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(1);
    assert_eq!(h.state().draft.segments.len(), 3);
    assert_eq!(h.state().draft.name, "flight-a");
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(1);
    assert_eq!(h.state().draft.name, "gui-scenario");
    assert!(!h.state().history.can_undo());
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.run_steps(1);
    assert_eq!(h.state().draft.name, "flight-a");
    h.get_by_label("Redo").click();
    h.run_steps(1);
    assert_eq!(h.state().draft.segments.len(), 4);
    assert!(!h.state().history.can_redo());
    // The undone draft is simulated again like any edit.
    settle(&mut h);
    assert!(h.state().error.is_none());
    assert_eq!(h.state().scenario.as_ref().unwrap().segments.len(), 4);
}

/// *Delete* asks; *Cancel* keeps the segment, *Delete* removes it, and Ctrl+Z brings it back.
#[test]
fn delete_asks_and_undo_brings_the_segment_back() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    let before = h.state().draft.segments.clone();
    row(&h, 2).click();
    h.run_steps(2);
    h.get_by_label("delete").click();
    h.run_steps(3);
    h.get_by_label_contains("Segment 2: turn left 90°, 30 s goes");
    h.get_by_label("Cancel").click();
    h.run_steps(10);
    assert_eq!(h.state().draft.segments, before);
    row(&h, 2).click();
    h.run_steps(2);
    h.get_by_label("delete").click();
    h.run_steps(3);
    h.get_by_label("Delete").click();
    h.run_steps(10);
    let kinds: Vec<_> = h
        .state()
        .draft
        .segments
        .iter()
        .map(|s| s.kind.clone())
        .collect();
    assert_eq!(kinds, ["uniform", "uniform"]);
    assert!(h.state().status.contains("deleted segment 2"));
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(1);
    assert_eq!(h.state().draft.segments, before);
}

/// *Open* without unsaved changes opens at once; the editor then counts as saved until an edit.
#[test]
fn open_without_unsaved_changes_does_not_ask() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/car.toml");
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    assert!(!h.state().unsaved());
    retype(&mut h, "File", path);
    h.get_by_label("Open").click();
    h.run_steps(3);
    assert!(h.state().confirm.is_none());
    assert!(
        h.state().status.starts_with("opened"),
        "{}",
        h.state().status
    );
    assert!(!h.state().unsaved());
    assert!(h.query_by_label("(unsaved)").is_none());
    retype(&mut h, "Seed", "7");
    assert!(h.state().unsaved());
    h.run_steps(1);
    h.get_by_label("(unsaved)");
}

/// A turn too tight for its speed is refused by the planner with the bank it would need; the refusal is
/// at its red row and under its fields, the plots say they are stale, and nothing runs. The bank is
/// tan γ = v·ω/g (paper eq. 3): 50 m/s at 90° in 1 s is 90 °/s, γ = 82.9° (the limit is 80°).
#[test]
fn a_turn_over_the_bank_limit_is_refused_at_its_row() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    row(&h, 2).click();
    h.run_steps(2);
    retype(&mut h, "Steady turn", "1");
    h.run_steps(3);
    assert!(!h.state().running());
    let e = h.state().error.clone().expect("refused");
    assert_eq!(e.segment(), Some(2));
    let g = sinsim::earth::gravity(34f64.to_radians(), 100.0);
    let bank = (50.0 * 90f64.to_radians() / g).atan().to_degrees();
    let needs = format!("needs a bank of {bank:.2}°");
    assert!(e.message().contains(&needs), "{}", e.message());
    // The row and the fields say it whole; the banner says where.
    assert_eq!(h.query_all_by_label_contains(&needs).count(), 2);
    h.get_by_label_contains("Not valid: segment 2");
    h.get_by_label_contains("stale: the plots show the last valid scenario");
    // Mended: the message and the stale mark go.
    retype(&mut h, "Steady turn", "30");
    settle(&mut h);
    assert!(h.state().error.is_none());
    assert!(h.query_by_label_contains("stale:").is_none());
    assert!(h.query_by_label_contains("needs a bank").is_none());
}

/// A static segment while the vehicle moves is refused at its row, not only in the status line.
#[test]
fn a_static_segment_while_moving_is_refused_at_its_row() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    row(&h, 3).click();
    h.run_steps(1);
    h.get_by_label("Add segment").click();
    h.run_steps(2);
    h.get_by_label("Static").click();
    h.run_steps(2);
    assert_eq!(h.state().draft.segments[3].kind, "static");
    let e = h.state().error.clone().expect("refused");
    assert_eq!(e.segment(), Some(4));
    let row_text = row_text(&h, 4);
    assert!(row_text.contains("static"), "{row_text}");
    // Whole under its row and in its editor; the banner names the segment.
    assert_eq!(h.query_all_by_label_contains(&e.message()).count(), 2);
    h.get_by_label_contains("Not valid: segment 4");
}

/// Validation messages are at their field, whole, in the field's words: latitude 95 was reported only
/// in the banner (cut with "…", two identical tooltips), and a turn's messages named the file's keys
/// (`angle_deg`) instead of the labels shown (Heading change).
#[test]
fn messages_are_at_their_field_in_its_words() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    retype(&mut h, "Latitude", "95");
    h.run_steps(3);
    let e = h.state().error.clone().expect("refused");
    assert!(e.message().contains("lat_deg"), "{}", e.message());
    h.get_by_label_contains("Not valid: Latitude (Initial state)");
    // Under the Latitude field, in words, whole.
    let at_field = h.get_by_label_contains("Latitude = 95");
    let field = h.get_by_label("Latitude");
    assert!(at_field.rect().top() >= field.rect().bottom() - 1.0);
    assert!(h.query_by_label_contains("`lat_deg`").is_none());
    retype(&mut h, "Latitude", "34");
    settle(&mut h);
    assert!(h.state().error.is_none());
    // A turn's heading change out of range: at the field, named as the field is.
    row(&h, 2).click();
    h.run_steps(2);
    retype(&mut h, "Heading change", "-5");
    h.run_steps(3);
    let e = h.state().error.clone().expect("refused");
    assert_eq!(e.segment(), Some(2));
    h.get_by_label_contains("Not valid: segment 2, Heading change");
    assert!(
        h.query_by_label_contains("`angle_deg`").is_none(),
        "a file key shown"
    );
    let said: Vec<_> = h.query_all_by_label_contains("Heading change =").collect();
    assert!(!said.is_empty(), "{}", e.message());
    retype(&mut h, "Heading change", "90");
    settle(&mut h);
    // A field of another section: the IMU rate, its message under it.
    h.get_by_label("IMU errors").click();
    h.run_steps(2);
    retype(&mut h, "IMU rate", "0");
    h.run_steps(3);
    let e = h.state().error.clone().expect("refused");
    assert!(e.message().contains("`rate_hz` = 0"), "{}", e.message());
    h.get_by_label("Not valid: IMU rate (see the field)");
    let at_field = h.get_by_label_contains("IMU rate = 0 is out of range");
    assert!(at_field.rect().top() >= h.get_by_label("IMU rate").rect().bottom() - 1.0);
}

/// The rows show where each segment starts (the default: 10 s cruise, 30 s turn with 2 s roll-in and
/// roll-out, 10 s cruise: starts at 0, 10 and 44 s) and its label.
#[test]
fn rows_show_start_times_and_labels() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    let starts: Vec<f64> = (1..=3)
        .map(|n| {
            let l = row_text(&h, n);
            let t = l.split_whitespace().nth(1).unwrap();
            t.parse().unwrap()
        })
        .collect();
    let roll = h.state().draft.segments[1].values["roll_s"]
        .parse::<f64>()
        .unwrap();
    assert_eq!(starts, [0.0, 10.0, 40.0 + 2.0 * roll]);
    row(&h, 2).click();
    h.run_steps(1);
    retype(&mut h, "Label", "first turn");
    h.run_steps(1);
    assert!(row_text(&h, 2).ends_with("\u{2014} first turn"));
}

/// A turn's readout gives its bank and rate: 90° in 30 s is 3 °/s, and at 50 m/s the bank is
/// atan(v·ω/g) (paper eq. 3) with the normal gravity at 34° and 100 m.
#[test]
fn a_turn_shows_its_bank_and_rate() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    row(&h, 2).click();
    h.run_steps(2);
    let g = sinsim::earth::gravity(34f64.to_radians(), 100.0);
    let bank = (50.0 * 3f64.to_radians() / g).atan().to_degrees();
    h.get_by_label_contains(&format!(
        "bank {bank:.2}°, turn rate 3.000 °/s, at 50.0 m/s"
    ));
}

/// The duration set from a turn rate (90° at 4.5 °/s: 20 s) and from a bank (20°: ω = g·tan γ / v,
/// duration = 90° / ω, rounded to the millisecond), after which the planner's bank is the one asked
/// for to the rounding.
#[test]
fn a_turns_duration_is_set_from_a_rate_or_a_bank() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    row(&h, 2).click();
    h.run_steps(2);
    retype(&mut h, "Turn rate", "4.5");
    h.get_by_label("set duration from turn rate").click();
    h.run_steps(2);
    assert_eq!(h.state().draft.segments[1].values["duration_s"], "20");
    settle(&mut h);
    retype(&mut h, "Bank", "20");
    h.get_by_label("set duration from bank").click();
    h.run_steps(2);
    let g = sinsim::earth::gravity(34f64.to_radians(), 100.0);
    let rate = (g * 20f64.to_radians().tan() / 50.0).to_degrees();
    let want = ((90.0 / rate) * 1e3).round() / 1e3;
    let got: f64 = h.state().draft.segments[1].values["duration_s"]
        .parse()
        .unwrap();
    assert_eq!(got, want);
    settle(&mut h);
    let plan = h.state().plan.clone().unwrap();
    let b = plan.segments[1].bank_deg.unwrap().abs();
    assert!((b - 20.0).abs() < 2e-3, "bank {b}");
    // A bank at or over the limit is refused: the duration stays.
    retype(&mut h, "Bank", "80");
    h.get_by_label("set duration from bank").click();
    h.run_steps(2);
    let again: f64 = h.state().draft.segments[1].values["duration_s"]
        .parse()
        .unwrap();
    assert_eq!(again, want);
    // Another segment selected: the bank typed for this turn is gone.
    row(&h, 1).click();
    h.run_steps(2);
    assert_eq!(h.state().turn_by.bank, "");
}

/// Every sensor term is editable, in any of its units: the gyro scale factors typed as 300, −200,
/// 150 ppm are 3e-4, −2e-4, 1.5e-4 in the model the library makes (1 ppm = 1e-6), the preset's other
/// terms stay, a bias given in °/s is written under `bias_dps`, and a term half given is refused.
#[test]
fn every_sensor_term_is_editable_in_any_of_its_units() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    h.get_by_label("IMU errors").click();
    h.run_steps(2);
    let fields = |h: &egui_kittest::Harness<'static, SinsimApp>, label: &str| {
        h.get_all_by_label(label).count()
    };
    // Three fields for a per-axis term, six for the misalignment, nine for the g-sensitivity.
    assert_eq!(fields(&h, "Gyro scale-factor error"), 3);
    assert_eq!(fields(&h, "Gyro misalignment"), 6);
    assert_eq!(fields(&h, "Gyro g-sensitivity"), 9);
    for (i, v) in ["300", "-200", "150"].iter().enumerate() {
        h.get_all_by_label("Gyro scale-factor error")
            .nth(i)
            .unwrap()
            .click();
        h.run_steps(1);
        h.get_all_by_label("Gyro scale-factor error")
            .nth(i)
            .unwrap()
            .type_text(v);
        h.run_steps(1);
    }
    settle(&mut h);
    let s = h.state().scenario.clone().unwrap();
    let scale = s.imu.errors.gyro.scale;
    for (got, want) in scale.iter().zip([300e-6, -200e-6, 150e-6]) {
        assert!((got - want).abs() < 1e-18, "{scale:?}");
    }
    // The preset's other terms stay (the tactical gyro's turn-on bias σ: 4 °/h).
    let turn_on = s.imu.errors.gyro.turn_on_sigma[0];
    assert!((turn_on - 4f64.to_radians() / 3600.0).abs() < 1e-18);
    // The constant gyro bias in °/s instead of °/h: the key written is bias_dps.
    let d = &mut h.state_mut().draft.sensor.gyro[0];
    assert_eq!(d.key, "bias_dph");
    d.key = "bias_dps".into();
    d.texts = vec!["0.01".into(); 3];
    h.state_mut().edited(100.0);
    let text = h.state().draft.to_toml().unwrap();
    assert!(text.contains("bias_dps = [0.01, 0.01, 0.01]"), "{text}");
    let b = h.state().scenario.as_ref().unwrap().imu.errors.gyro.bias[2];
    assert!((b - 0.01f64.to_radians()).abs() < 1e-18);
    // A term half given is refused with what it needs.
    h.state_mut().draft.sensor.gyro[0].texts[1].clear();
    h.state_mut().edited(101.0);
    let e = h.state().error.clone().unwrap();
    assert!(e.message().contains("give all 3 values or none"), "{e}");
}

/// *Copy as CSV* in the Table 2 view puts the table on the clipboard: a header of the times and a row
/// per quantity (the height row too), every number reading back as the very f64 of the run's table.
#[test]
fn table_2_copies_as_csv_to_full_precision() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    h.get_by_label("Table 2").click();
    h.run_steps(2);
    h.get_by_label("Copy as CSV").click();
    h.run_steps(1);
    let copied: Vec<String> = h
        .output()
        .platform_output
        .commands
        .iter()
        .filter_map(|c| match c {
            egui::OutputCommand::CopyText(t) => Some(t.clone()),
            _ => None,
        })
        .collect();
    let table = h.state().result.as_ref().unwrap().table.clone().unwrap();
    assert_eq!(copied, [sinsim_gui::app::table_csv(&table)]);
    let text = &copied[0];
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + sinsim_gui::app::table_rows().len());
    assert!(
        lines[0].ends_with(&format!(",end {} s", table.last.t)),
        "{}",
        lines[0]
    );
    let height = lines
        .iter()
        .find(|l| l.starts_with("\"height [m]\""))
        .unwrap();
    let values: Vec<f64> = height
        .split(',')
        .skip(1)
        .map(|v| v.parse().unwrap())
        .collect();
    let want: Vec<f64> = table
        .at
        .iter()
        .chain([&table.last])
        .map(|e| e.position[2])
        .collect();
    assert_eq!(values, want);
    assert!(h.state().status.starts_with("copied Table 2 as CSV"));
}

/// The IMU tab's error view plots measured − ideal. For the paper's preset (Table 1: accelerometer
/// bias 1, 0.8, 1.2 mg and white noise 0.1 mg/√Hz, nothing else) the mean of the plotted errors is the
/// bias: each point is one sample's rate, whose noise at 200 Hz is 0.1 mg/√Hz · √200 Hz = 1.41 mg, so
/// the mean of N points is checked to 5 · 1.41 mg / √N (0.11 mg for 4000 points).
#[test]
fn the_imu_error_view_shows_the_table_1_biases() {
    let mut h = example("paper");
    settle(&mut h);
    h.get_by_label("IMU").click();
    h.run_steps(1);
    h.get_by_label("errors (measured − ideal)").click();
    h.run_steps(2);
    assert!(h.state().imu_errors);
    let r = h.state().result.clone().unwrap();
    let e = sinsim_gui::app::imu_error(
        &r.accel_measured,
        &r.accel_ideal,
        1.0 / sinsim::imu::units::MILLI_G,
    );
    for (k, bias) in [1.0, 0.8, 1.2].into_iter().enumerate() {
        let n = e[k].len() as f64;
        assert!(n > 1000.0, "{n} points");
        let mean = e[k].iter().map(|p| p[1]).sum::<f64>() / n;
        let tol = 5.0 * 0.1 * 200f64.sqrt() / n.sqrt();
        assert!(
            (mean - bias).abs() < tol,
            "axis {k}: {mean} mg, Table 1: {bias} mg (± {tol})"
        );
    }
}

/// The selected segment is marked on every plot over time from its start to its end: segment 9 of the
/// paper scenario is a turn of 17 s steady with 3 s roll-in and roll-out, 23 s from the start its row
/// shows.
#[test]
fn the_selected_segment_is_marked_from_its_start_to_its_end() {
    let mut h = example("paper");
    settle(&mut h);
    assert_eq!(h.state().selected_span(), None);
    row(&h, 9).click();
    h.run_steps(2);
    let start: f64 = row_text(&h, 9)
        .split_whitespace()
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    let seg = &h.state().draft.segments[8];
    assert_eq!(seg.kind, "turn");
    let steady: f64 = seg.values["duration_s"].parse().unwrap();
    let roll: f64 = seg.values["roll_s"].parse().unwrap();
    let (a, b) = h.state().selected_span().unwrap();
    assert!((a - start).abs() < 0.05, "{a} vs the row's {start}");
    assert!((b - a - (steady + 2.0 * roll)).abs() < 1e-9, "{a}..{b}");
    // On every tab over time the plots draw with the mark (no panic, the span kept).
    for tab in ["Attitude & velocity", "IMU", "Errors"] {
        h.get_by_label(tab).click();
        h.run_steps(1);
    }
    assert_eq!(h.state().selected_span(), Some((a, b)));
}

/// *Examples* opens the built-in scenarios without a file (so *Save* asks for a name), asks before
/// replacing unsaved changes, and the opened example is the bottom of the undo history.
#[test]
fn examples_open_from_the_menu_and_ask_over_unsaved_changes() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    h.get_by_label("Examples").click();
    h.run_steps(2);
    h.get_by_label("car").click();
    h.run_steps(2);
    let car =
        sinsim_gui::draft::Draft::from_toml(include_str!("../../../examples/car.toml"), "car")
            .unwrap();
    assert_eq!(h.state().draft, car);
    assert_eq!(h.state().path, "");
    assert!(!h.state().unsaved());
    settle(&mut h);
    assert!(h.state().error.is_none());
    h.state_mut().save();
    assert!(
        h.state().status.contains("type a file name"),
        "{}",
        h.state().status
    );
    // An edit, then another example: asked first.
    retype(&mut h, "Name", "my-car");
    h.get_by_label("Examples").click();
    h.run_steps(2);
    h.get_by_label("ship").click();
    h.run_steps(3);
    assert_eq!(h.state().draft.name, "my-car");
    h.get_by_label("Open anyway").click();
    h.run_steps(10);
    let ship =
        sinsim_gui::draft::Draft::from_toml(include_str!("../../../examples/ship.toml"), "ship")
            .unwrap();
    assert_eq!(h.state().draft, ship);
    assert!(!h.state().history.can_undo());
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(1);
    assert_eq!(h.state().draft, ship);
}

/// Undo cannot go back past the opened file (it showed the built-in scenario while *File* still named
/// the file, and *Save* then replaced the file with it); *Save* asks before replacing a file changed on
/// disk since it was opened, or a file this scenario did not come from, and writes nothing on *Cancel*.
#[test]
fn undo_stops_at_the_opened_file_and_save_asks_before_replacing_changes() {
    let dir = std::env::temp_dir().join(format!("sinsim-gui-overwrite-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("paper.toml");
    let paper = include_str!("../../../examples/paper.toml");
    std::fs::write(&path, paper).unwrap();
    let mut h = harness(SinsimApp::open_path(path.to_str().unwrap()));
    settle(&mut h);
    assert!(!h.state().history.can_undo(), "Undo enabled at start");
    let opened = h.state().draft.clone();
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(1);
    assert_eq!(h.state().draft, opened);
    // An edit, undone: back to the file, no further.
    retype(&mut h, "Name", "edited");
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(1);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(1);
    assert_eq!(h.state().draft, opened);
    // Someone else changes the file; Save asks, Cancel writes nothing.
    retype(&mut h, "Name", "mine");
    std::fs::write(&path, paper.replace("paper", "theirs")).unwrap();
    settle(&mut h);
    h.get_by_label("Save").click();
    h.run_steps(3);
    h.get_by_label_contains("changed on disk since it was opened");
    h.get_by_label("Cancel").click();
    h.run_steps(3);
    assert!(std::fs::read_to_string(&path).unwrap().contains("theirs"));
    // Asked again, Replace writes; saving again after that asks nothing.
    h.get_by_label("Save").click();
    h.run_steps(3);
    h.get_by_label("Replace").click();
    h.run_steps(3);
    assert!(
        h.state().status.starts_with("saved"),
        "{}",
        h.state().status
    );
    assert!(std::fs::read_to_string(&path)
        .unwrap()
        .contains("name = \"mine\""));
    retype(&mut h, "Seed", "9");
    h.get_by_label("Save").click();
    h.run_steps(3);
    assert!(h.state().confirm.is_none());
    assert!(
        h.state().status.starts_with("saved"),
        "{}",
        h.state().status
    );
    // Another existing file in File: asked too.
    let other = dir.join("other.toml");
    std::fs::write(&other, "not mine").unwrap();
    retype(&mut h, "File", other.to_str().unwrap());
    settle(&mut h);
    h.get_by_label("Save").click();
    h.run_steps(3);
    h.get_by_label_contains("is not the file this scenario was opened from");
    h.get_by_label("Cancel").click();
    h.run_steps(3);
    assert_eq!(std::fs::read_to_string(&other).unwrap(), "not mine");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Saving to a file clears the "(unsaved)" mark, and the file is the draft's scenario.
#[test]
fn saving_clears_the_unsaved_mark() {
    let dir = std::env::temp_dir().join(format!("sinsim-gui-save-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("mine.toml");
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    retype(&mut h, "Seed", "42");
    h.run_steps(1);
    h.get_by_label("(unsaved)");
    retype(&mut h, "File", path.to_str().unwrap());
    h.get_by_label("Save").click();
    h.run_steps(2);
    assert!(
        h.state().status.starts_with("saved"),
        "{}",
        h.state().status
    );
    assert!(h.query_by_label("(unsaved)").is_none());
    let text = std::fs::read_to_string(&path).unwrap();
    let s = sinsim::scenario::Scenario::from_toml_str(&text, "mine.toml").unwrap();
    assert_eq!(s.seed, 42);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The egui file dialog: *Browse… → Open a file…* lists the folders and scenario files, walks into a
/// folder, and opens the file clicked; *Save as…* writes the name typed (".toml" added); *Export
/// into…* chooses the directory the export writes into.
#[test]
fn the_file_dialog_opens_saves_and_chooses_the_export_directory() {
    let root = std::env::temp_dir().join(format!("sinsim-gui-dialog-{}", std::process::id()));
    std::fs::create_dir_all(root.join("flights")).unwrap();
    std::fs::write(root.join("notes.txt"), "not a scenario").unwrap();
    std::fs::write(
        root.join("flights/car.toml"),
        include_str!("../../../examples/car.toml"),
    )
    .unwrap();
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    h.state_mut().path = root.join("none.toml").to_string_lossy().into_owned();
    h.get_by_label("Browse…").click();
    h.run_steps(2);
    h.get_by_label("Open a file…").click();
    h.run_steps(3);
    assert!(h.query_by_label("notes.txt").is_none());
    h.get_by_label("flights/").click();
    h.run_steps(2);
    h.get_by_label("car.toml").click();
    h.run_steps(2);
    h.get_by_label("Open the file").click();
    h.run_steps(10);
    assert!(h.state().file_dialog.is_none());
    assert_eq!(h.state().draft.name, "car-block");
    assert!(
        h.state().path.ends_with("flights/car.toml"),
        "{}",
        h.state().path
    );
    // Save as "copy" in the same folder: written as copy.toml.
    h.get_by_label("Browse…").click();
    h.run_steps(2);
    h.get_by_label("Save as…").click();
    h.run_steps(3);
    retype(&mut h, "File name", "copy");
    h.get_by_label("Save the file").click();
    h.run_steps(10);
    let saved = std::fs::read_to_string(root.join("flights/copy.toml")).unwrap();
    let s = sinsim::scenario::Scenario::from_toml_str(&saved, "copy.toml").unwrap();
    assert_eq!(s.name, "car-block");
    // Export into the folder "flights": the export writes there.
    h.state_mut().export_dir = root.to_string_lossy().into_owned();
    h.get_by_label("Browse…").click();
    h.run_steps(2);
    h.get_by_label("Export into…").click();
    h.run_steps(3);
    h.get_by_label("flights/").click();
    h.run_steps(2);
    h.get_by_label("Export here").click();
    h.run_steps(3);
    // The folder holds the two scenario files: asked first, and they stay.
    h.get_by_label_contains("2 other entries are left as they are");
    h.get_by_label("Export anyway").click();
    h.run_steps(3);
    h.state_mut().wait_for_export();
    assert!(root.join("flights/copy.toml").is_file());
    assert!(
        h.state().export_dir.ends_with("flights"),
        "{}",
        h.state().export_dir
    );
    assert!(
        root.join("flights/summary.json").is_file(),
        "{}",
        h.state().status
    );
    std::fs::remove_dir_all(&root).unwrap();
}

/// The top bar keeps one line in a 1400 px window whatever it holds (unsaved mark, a run's progress
/// bar): a bar that wrapped or overflowed would move the fields under the cursor or hide *Live*.
#[test]
fn the_top_bar_keeps_one_line() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    let y = h.get_by_label("File").rect().center().y;
    retype(&mut h, "Seed", "5");
    h.state_mut().start_run();
    h.run_steps(1);
    for label in ["(unsaved)", "Live", "at"] {
        let r = h.get_by_label(label).rect();
        assert!(r.right() <= 1400.0, "{label} ends at {}", r.right());
        assert!(
            (r.center().y - y).abs() < 4.0,
            "{label} at y = {}",
            r.center().y
        );
    }
}

/// A Monte Carlo of a scenario with the GNSS/INS filter adds its NEES to the GNSS/INS tab: the mean over
/// N runs of a 3-degree-of-freedom NEES lies, for an honest covariance, in the χ²(3N)/N band of 95 %
/// (Bar-Shalom et al. §5.4.2); the band shown is computed here from statrs' χ² quantiles, and the shares
/// inside from the run's statistics.
#[test]
fn a_monte_carlo_of_the_filter_shows_its_nees_in_the_chi_square_band() {
    use statrs::distribution::{ChiSquared, ContinuousCDF};
    let mut h = example("car-gnss");
    settle(&mut h);
    let runs = 8u64;
    h.state_mut().mc_runs = runs.to_string();
    h.state_mut().start_monte_carlo();
    h.state_mut().wait_for_monte_carlo();
    h.get_by_label("GNSS/INS").click();
    h.run_steps(2);
    let chi = ChiSquared::new(3.0 * runs as f64).unwrap();
    let (lo, hi) = (
        chi.inverse_cdf(0.025) / runs as f64,
        chi.inverse_cdf(0.975) / runs as f64,
    );
    let m = h.state().mc.clone().unwrap();
    let c = m.fusion.as_ref().expect("the filter's consistency");
    let share = |k: usize| {
        let n = c.nees.iter().filter(|v| v[k] >= lo && v[k] <= hi).count();
        100.0 * n as f64 / c.nees.len() as f64
    };
    let text = format!(
        "NEES of {runs} runs, 95 % band {lo:.2}–{hi:.2}: inside {:.0} % (position), {:.0} % \
         (velocity), {:.0} % (attitude)",
        share(0),
        share(1),
        share(2)
    );
    h.get_by_label(&text);
    // An honest filter: most of the time inside the band.
    assert!(share(0) > 70.0, "{text}");
}

/// The Alignment tab of `examples/ship-align.toml` (5 min on a swaying deck, navigation-grade IMU):
/// the heading σ the alignment reaches cannot beat the white-noise limit of gyrocompassing,
/// ARW / (ω_ie · cos L · √T) (Titterton & Weston §10.2; ARW 0.002 °/√h, L = 36.07°, T = 300 s:
/// 0.033°), and the error where navigation starts lies within its 3σ.
#[test]
fn the_alignment_tab_shows_the_convergence_within_the_physical_limit() {
    let text = include_str!("../../../examples/ship-align.toml");
    let d = sinsim_gui::draft::Draft::from_toml(text, "ship-align.toml").unwrap();
    assert!(d.align.on);
    let mut h = harness(SinsimApp::new(d));
    settle(&mut h);
    h.get_by_label("Alignment").click();
    h.run_steps(2);
    let a = h
        .state()
        .result
        .as_ref()
        .unwrap()
        .alignment
        .clone()
        .unwrap();
    assert_eq!(a.method, "kalman");
    assert!(a.sigma3[2].len() > 100, "{} estimates", a.sigma3[2].len());
    let yaw3 = a.sigma3[2].last().unwrap()[1];
    let omega_ie = 7.292115e-5;
    let arw = 0.002f64.to_radians() / 60.0; // rad/√s
    let limit = (arw / (omega_ie * 36.07f64.to_radians().cos() * 300f64.sqrt())).to_degrees();
    assert!(
        yaw3 / 3.0 > 0.5 * limit,
        "yaw σ {} ° against the limit {limit} °",
        yaw3 / 3.0
    );
    for k in 0..3 {
        let s3 = a.sigma3[k].last().unwrap()[1];
        assert!(
            a.error[k].abs() < s3,
            "axis {k}: error {}° against 3σ {s3}°",
            a.error[k]
        );
    }
    h.get_by_label_contains("kalman alignment; error where navigation starts");
    // The editor's section holds the file's values.
    h.get_by_label("Initial alignment").click();
    h.run_steps(2);
    h.get_by_label("Align before navigating");
    assert_eq!(h.state().draft.align.duration_s, "300.0");
}

/// The receiver's position σ typed per axis reaches the scenario (`[gnss] position_sigma_m`), and the
/// fixes the run makes scatter by it: with 2, 2, 5 m of white noise and no preset (so no correlated
/// part), a vehicle at rest for 600 s at 1 Hz, the sample σ of the fixes' east error is 2 m within its
/// sampling error (σ/√(2n) ≈ 0.06 m, checked to 4 of it); a half-given σ is refused.
#[test]
fn the_receivers_sigma_reaches_its_fixes() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    {
        let a = &mut h.state_mut().draft.aiding;
        a.gnss = true;
        a.preset = String::new();
        a.position_sigma = ["2".into(), "2".into(), "5".into()];
    }
    // Ten minutes at rest, so that the truth at a fix's sample is where the antenna was.
    {
        let d = &mut h.state_mut().draft;
        d.initial.insert("speed_mps".into(), "0".into());
        let mut rest = sinsim_gui::draft::SegmentDraft::new("static");
        rest.values.insert("duration_s".into(), "600".into());
        d.segments = vec![rest];
    }
    h.state_mut().edited(10.0);
    assert!(h.state().error.is_none(), "{:?}", h.state().error);
    let s = h.state().scenario.clone().unwrap();
    let g = s.gnss.as_ref().unwrap();
    assert_eq!(g.position_sigma_m, [2.0, 2.0, 5.0]);
    assert_eq!(g.markov_sigma_m, [0.0; 3]);
    let mut east = Vec::new();
    for st in sinsim::sim::Simulation::new(&s).run().unwrap() {
        let st = st.unwrap();
        if let Some(fix) = st.fix() {
            east.push(st.sample.truth.position().enu_to(&fix.position)[0]);
        }
    }
    let n = east.len() as f64;
    assert!(n > 500.0, "{n} fixes");
    let mean = east.iter().sum::<f64>() / n;
    let sd = (east.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    assert!(
        (sd - 2.0).abs() < 4.0 * 2.0 / (2.0 * n).sqrt(),
        "σ_E = {sd} m over {n} fixes"
    );
    h.state_mut().draft.aiding.position_sigma[1].clear();
    h.state_mut().edited(11.0);
    let e = h.state().error.clone().unwrap();
    assert!(
        e.message().contains("give all three (E, N, U) or none"),
        "{e}"
    );
}

/// The GNSS/INS tab of `examples/car-gnss.toml` (RTK at 1 Hz, three 60 s outages, the RTS smoother)
/// shows the smoother's errors beside the filter's. What an RTS smoother must give (Rauch, Tung and
/// Striebel 1965; Gelb, *Applied Optimal Estimation*, §5.4): its covariance is the filter's less a
/// positive semi-definite term, so its 3σ never exceeds the filter's at the same time; at the last
/// epoch it equals the filter (the backward pass starts there); inside an outage, where the filter
/// drifts on the inertial solution alone, the fixes after it pull the smoothed error far below the
/// filter's, so its 3σ in the middle of an outage is under half the filter's; and an honest 3σ holds the
/// vertical error nearly always.
#[test]
fn the_smoother_shows_beside_the_filter() {
    let mut h = example("car-gnss");
    assert!(
        h.state().draft.aiding.smoother,
        "the example has a smoother"
    );
    settle(&mut h);
    h.get_by_label("GNSS/INS").click();
    h.run_steps(2);
    let f = h.state().result.as_ref().unwrap().fused.clone().unwrap();
    let s = f.smoothed.as_ref().expect("the smoother's curves");
    assert!(s.horizontal.len() > 1000, "{} points", s.horizontal.len());
    // The smoother's points are at its rows (those of smoothed.csv), the filter's at the plotted
    // updates: compared where both have a point.
    let filter_at = |t: f64| f.filter.horizontal_3s.iter().find(|p| p[0] == t).copied();
    let common: Vec<([f64; 2], [f64; 2])> = s
        .horizontal_3s
        .iter()
        .filter_map(|a| filter_at(a[0]).map(|b| (*a, b)))
        .collect();
    assert!(common.len() > 300, "{} common times", common.len());
    for (k, (a, b)) in common.iter().enumerate() {
        assert!(
            a[1] <= b[1] * (1.0 + 1e-9),
            "point {k} at {} s: {} > {}",
            a[0],
            a[1],
            b[1]
        );
    }
    // The smoother's last row is the library's (smoothed_errors of the same scenario), and there it
    // equals the filter (fused_errors at that time).
    let ls = *s.horizontal.last().unwrap();
    let scenario = h.state().scenario.clone().unwrap();
    let (_, mem) =
        sinsim::report::run_in_memory(&scenario, Default::default(), &mut |_, _| true).unwrap();
    let column = |table: &str, name: &str| {
        let t = &mem.tables[table];
        t.columns[t.names.iter().position(|n| n == name).unwrap()].clone()
    };
    let (st, sh) = (
        column("smoothed_errors", "t_s"),
        column("smoothed_errors", "pos_horizontal_m"),
    );
    assert_eq!([*st.last().unwrap(), *sh.last().unwrap()], ls);
    let (ft, fh) = (
        column("fused_errors", "t_s"),
        column("fused_errors", "pos_horizontal_m"),
    );
    let k = ft.iter().position(|t| *t == ls[0]).unwrap();
    let lf = [ft[k], fh[k]];
    assert!(
        (ls[1] - lf[1]).abs() < 1e-9,
        "the last epoch: {ls:?} vs {lf:?}"
    );
    // The middle of the first outage, 120–180 s.
    let at = |c: &Series, t: f64| c.iter().find(|p| p[0] >= t).unwrap()[1];
    let (sm, fm) = (
        at(&s.horizontal_3s, 150.0),
        at(&f.filter.horizontal_3s, 150.0),
    );
    assert!(
        sm < 0.5 * fm,
        "3σ mid-outage: smoothed {sm} m, filter {fm} m"
    );
    let inside = s
        .vertical
        .iter()
        .zip(&s.vertical_3s)
        .filter(|(e, g)| e[1].abs() <= g[1])
        .count() as f64
        / s.vertical.len() as f64;
    assert!(
        inside > 0.95,
        "vertical error inside 3σ {:.1} % of the time",
        100.0 * inside
    );
    h.get_by_label_contains("m filtered,");
    h.get_by_label_contains("m smoothed");
}

/// A dropped file as a window integration hands it over: a path, and its bytes (given, as a browser
/// reads them, or read from the path, as natively).
#[derive(Debug)]
struct Dropped {
    path: std::path::PathBuf,
    bytes: Option<Vec<u8>>,
}

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.path
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        match &self.bytes {
            Some(b) => Ok(b.clone()),
            None => std::fs::read(&self.path).map_err(|e| e.to_string()),
        }
    }
}

/// A scenario file dropped on the window opens as the browser's *Upload…* opens one (both arrive
/// whole): it becomes the draft under its name, asked first over unsaved changes. Several files at
/// once, or one that is not a scenario, are refused with a message and leave the draft as it was.
#[test]
fn a_dropped_scenario_file_opens() {
    let car = include_str!("../../../examples/car.toml");
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    let drop = |h: &mut egui_kittest::Harness<'static, SinsimApp>, f: Vec<Dropped>| {
        h.input_mut().dropped_files = f
            .into_iter()
            .map(|d| std::sync::Arc::new(d) as egui::DroppedFileHandle)
            .collect();
        h.run_steps(3);
    };
    let bytes = |name: &str, text: &str| Dropped {
        path: name.into(),
        bytes: Some(text.as_bytes().to_vec()),
    };
    drop(&mut h, vec![bytes("mine.toml", car)]);
    let expected = sinsim_gui::draft::Draft::from_toml(car, "mine.toml").unwrap();
    assert_eq!(h.state().draft, expected);
    assert_eq!(h.state().path, "mine.toml");
    assert_eq!(h.state().status, "opened mine.toml");
    // Not a scenario: refused with the file, line and what is missing; the draft stays.
    drop(
        &mut h,
        vec![bytes("bad.toml", "[initial]\nspeed_mps = -3\n")],
    );
    assert_eq!(h.state().draft, expected);
    assert!(
        h.state()
            .status
            .starts_with("bad.toml:1: [initial] is missing `lat_deg`"),
        "{}",
        h.state().status
    );
    // Two at once: refused.
    drop(&mut h, vec![bytes("a.toml", car), bytes("b.toml", car)]);
    assert!(
        h.state().status.starts_with("2 files dropped"),
        "{}",
        h.state().status
    );
    // Over unsaved changes it asks first; here the file is read from its path.
    retype(&mut h, "Name", "edited");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/ship.toml");
    drop(
        &mut h,
        vec![Dropped {
            path: path.into(),
            bytes: None,
        }],
    );
    assert_eq!(h.state().draft.name, "edited");
    h.get_by_label_contains("replaces the editor's unsaved changes");
    h.get_by_label("Open anyway").click();
    h.run_steps(10);
    assert_eq!(h.state().draft.name, "ship-1h");
    assert_eq!(h.state().path, path);
}

/// The primary button pressed or released at `pos`.
fn button(pos: egui::Pos2, pressed: bool) -> egui::Event {
    egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: Modifiers::NONE,
    }
}

/// Drags the pointer on the window from `from` to `to` (x pixels at height `y`), a frame per move.
fn drag(h: &mut egui_kittest::Harness<'static, SinsimApp>, y: f32, from: f32, to: f32) {
    let p0 = egui::pos2(from, y);
    h.event(egui::Event::PointerMoved(p0));
    h.run_steps(1);
    h.event(button(p0, true));
    h.run_steps(1);
    drag_on(h, y, from, to);
}

/// The rest of a drag whose button is down at `from`: moves to `to` and releases.
fn drag_on(h: &mut egui_kittest::Harness<'static, SinsimApp>, y: f32, from: f32, to: f32) {
    for k in 1..=5 {
        let x = from + (to - from) * k as f32 / 5.0;
        h.event(egui::Event::PointerMoved(egui::pos2(x, y)));
        h.run_steps(1);
    }
    h.event(button(egui::pos2(to, y), false));
    h.run_steps(1);
}

/// GNSS outages drawn on the GNSS/INS plots: with *Draw outages* on, a drag across the horizontal
/// error plot adds an outage (in whole seconds at this zoom) to the editor's field, and the run made
/// of it loses exactly the fixes the receiver made inside it before (counted here from the library's
/// own stream of the scenario before the edit); dragging its start edge moves the start and not the
/// end; a click inside removes it, and Ctrl+Z brings it back.
#[test]
fn outages_are_drawn_on_the_time_axis() {
    let mut h = example("car-gnss");
    settle(&mut h);
    h.get_by_label("GNSS/INS").click();
    h.run_steps(2);
    h.get_by_label("Draw outages").click();
    h.run_steps(2);
    let before = h.state().scenario.clone().unwrap();
    let fixes_before = h
        .state()
        .result
        .as_ref()
        .unwrap()
        .fused
        .as_ref()
        .unwrap()
        .fixes;
    // From 200 s to 250 s on the horizontal error plot (where its transform puts them).
    let t = egui_plot::PlotMemory::load(&h.ctx, sinsim_gui::app::plot_id("fused_h"))
        .unwrap()
        .transform();
    let (x0, x1) = (
        t.position_from_point_x(200.0),
        t.position_from_point_x(250.0),
    );
    let y = t.frame().center().y;
    // As a hand does it: the first few pixels in the frame the button goes down.
    h.event(egui::Event::PointerMoved(egui::pos2(x0, y)));
    h.run_steps(1);
    h.event(button(egui::pos2(x0, y), true));
    h.event(egui::Event::PointerMoved(egui::pos2(x0 + 9.0, y)));
    h.run_steps(1);
    drag_on(&mut h, y, x0 + 9.0, x1);
    let o = sinsim_gui::aiding_draft::parse_outages(&h.state().draft.aiding.outages).unwrap();
    assert_eq!(o.len(), 4, "{o:?}");
    let [a, b] = o[1];
    assert!(180.0 < a && a < b && b < 300.0 && b - a > 20.0, "{o:?}");
    assert_eq!((a.fract(), b.fract()), (0.0, 0.0), "whole seconds: {o:?}");
    // It starts where the button was pressed, not where the drag was recognised a few pixels on
    // (pressing at 400 s gave 403–439 s), and ends where it was released.
    assert!(
        (a - 200.0).abs() <= 1.0 && (b - 250.0).abs() <= 1.0,
        "{o:?}"
    );
    // The fixes the scenario before the edit made inside the new outage.
    let inside = sinsim::sim::Simulation::new(&before)
        .run()
        .unwrap()
        .filter_map(|st| st.unwrap().fix().map(|f| f.t))
        .filter(|t| *t > a && *t < b)
        .count() as u64;
    assert!(inside > 10, "{inside} fixes in {a}–{b} s");
    settle(&mut h);
    let fixes_after = h
        .state()
        .result
        .as_ref()
        .unwrap()
        .fused
        .as_ref()
        .unwrap()
        .fixes;
    assert_eq!(fixes_after, fixes_before - inside);
    // Its start edge, 12 px (about 8 s) to the left: the start moves, the end stays.
    let px = |t: f64| x0 + ((t - a) / (b - a)) as f32 * (x1 - x0);
    drag(&mut h, y, px(a), px(a) - 12.0);
    let o2 = sinsim_gui::aiding_draft::parse_outages(&h.state().draft.aiding.outages).unwrap();
    assert_eq!(o2.len(), 4, "{o2:?}");
    assert!(o2[1][0] < a - 4.0 && o2[1][1] == b, "{o2:?} (was {a}–{b})");
    // A click inside removes it; Ctrl+Z brings it back.
    let mid = px((o2[1][0] + b) / 2.0);
    h.event(egui::Event::PointerMoved(egui::pos2(mid, y)));
    h.run_steps(1);
    h.get_by_label("Draw outages"); // still on
    h.event(button(egui::pos2(mid, y), true));
    h.run_steps(1);
    h.event(button(egui::pos2(mid, y), false));
    h.run_steps(2);
    assert_eq!(h.state().draft.aiding.outages, "120-180, 300-360, 480-540");
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.run_steps(1);
    assert_eq!(
        sinsim_gui::aiding_draft::parse_outages(&h.state().draft.aiding.outages).unwrap(),
        o2
    );
}

/// The filter's aids from the editor: the non-holonomic constraint and an odometer with their σ typed,
/// ZUPT with the library's σ, the receiver's correlated-error states off, reach `[fusion]` as the
/// library reads it, and survive a save and a reopen. What they do is what observability says: with
/// the body velocity held by NHC and the odometer, a 60 s outage no longer leaves the horizontal
/// position to drift on the integrated velocity error, so the filter's horizontal 3σ at the end of the
/// first outage falls to under a third of what GNSS alone leaves.
#[test]
fn the_filters_aids_from_the_editor() {
    let mut h = example("car-gnss");
    settle(&mut h);
    let at_outage_end = |h: &egui_kittest::Harness<'static, SinsimApp>| {
        let f = h.state().result.as_ref().unwrap().fused.clone().unwrap();
        f.filter
            .horizontal_3s
            .iter()
            .rfind(|p| p[0] < 180.0)
            .unwrap()[1]
    };
    let alone = at_outage_end(&h);
    h.get_by_label("GNSS / fusion").click();
    h.run_steps(2);
    h.get_by_label("Non-holonomic constraint").click();
    h.run_steps(1);
    h.get_by_label("Zero-velocity updates at rest").click();
    h.run_steps(1);
    retype(&mut h, "NHC σ", "0.05");
    retype(&mut h, "Odometer σ", "0.02");
    h.get_by_label("Estimate the receiver's correlated error")
        .click();
    settle(&mut h);
    let s = h.state().scenario.clone().unwrap();
    let f = s.fusion.as_ref().unwrap();
    assert!(f.nhc && f.zupt && !f.gnss_markov_states);
    assert_eq!(f.nhc_sigma_mps, 0.05);
    assert_eq!(
        f.zupt_sigma_mps,
        sinsim::fusion::FusionSettings::default().zupt_sigma_mps
    );
    assert_eq!(f.odometer_sigma_mps, Some(0.02));
    let toml = h.state().draft.to_toml().unwrap();
    let back = sinsim_gui::draft::Draft::from_toml(&toml, "saved.toml").unwrap();
    assert_eq!(back.aiding, h.state().draft.aiding);
    let aided = at_outage_end(&h);
    assert!(
        aided < alone / 3.0,
        "horizontal 3σ at the end of the first outage: {aided} m aided, {alone} m GNSS alone"
    );
}

/// Export into a folder that holds another scenario's export asks first, then leaves one run's files:
/// paper exported over car-gnss's left car-gnss's `fused.csv`, `gnss.csv`, `smoothed*.csv` and
/// `fusion.png` beside paper's `summary.json`. Files that are not a run's stay; *Cancel* writes nothing.
#[test]
fn export_over_an_earlier_run_leaves_one_runs_files() {
    let dir = std::env::temp_dir().join(format!("sinsim-gui-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let earlier = [
        "fused.csv",
        "gnss.csv",
        "smoothed.csv",
        "smoothed_errors.csv",
        "fusion.png",
        "truth.csv",
        "summary.json",
    ];
    for f in earlier {
        std::fs::write(dir.join(f), "car-gnss").unwrap();
    }
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let mut h = example("paper");
    settle(&mut h);
    h.state_mut().export_dir = dir.to_string_lossy().into_owned();
    h.get_by_label("Export").click();
    h.run_steps(3);
    h.get_by_label_contains("It holds 7 files of an earlier run");
    h.get_by_label_contains("1 other entry is left as it is");
    h.get_by_label("Cancel").click();
    h.run_steps(3);
    h.state_mut().wait_for_export();
    assert!(!dir.join("imu.csv").exists(), "Cancel exported");
    assert_eq!(
        std::fs::read_to_string(dir.join("summary.json")).unwrap(),
        "car-gnss"
    );
    h.get_by_label("Export").click();
    h.run_steps(3);
    h.get_by_label("Export anyway").click();
    h.run_steps(3);
    h.state_mut().wait_for_export();
    let status = h.state().status.clone();
    assert!(status.contains("removed the earlier run's"), "{status}");
    for f in [
        "fused.csv",
        "gnss.csv",
        "smoothed.csv",
        "smoothed_errors.csv",
        "fusion.png",
    ] {
        assert!(!dir.join(f).exists(), "{f} of the earlier run is left");
    }
    // The new run's own files replaced the earlier ones of the same names.
    assert_ne!(
        std::fs::read_to_string(dir.join("truth.csv")).unwrap(),
        "car-gnss"
    );
    let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(summary.contains("\"name\": \"paper"), "{}", &summary[..200]);
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "mine"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A GNSS field's message is under that field too, named as the editor names it (Position σ, not
/// `position_sigma_m`).
#[test]
fn a_gnss_fields_message_is_at_the_field() {
    let mut h = example("car-gnss");
    settle(&mut h);
    h.get_by_label("GNSS / fusion").click();
    h.run_steps(2);
    // All three σ, one out of range (one alone gets "give all three").
    for (i, v) in ["-1", "1", "1"].iter().enumerate() {
        h.get_all_by_label("Position σ").nth(i).unwrap().click();
        h.run_steps(1);
        h.key_press_modifiers(Modifiers::COMMAND, Key::A);
        h.get_all_by_label("Position σ")
            .nth(i)
            .unwrap()
            .type_text(v);
        h.run_steps(2);
    }
    h.run_steps(3);
    let e = h.state().error.clone().expect("refused");
    assert!(
        e.message().contains("`position_sigma_m` E = -1"),
        "{}",
        e.message()
    );
    h.get_by_label("Not valid: Position σ (see the field)");
    let said = h.get_by_label_contains("Position σ E = -1 is out of range");
    let field = h.get_all_by_label("Position σ").next().unwrap().rect();
    assert!(said.rect().top() >= field.bottom() - 1.0);
    assert!(h.query_by_label_contains("`position_sigma_m`").is_none());
}

/// A sensor term's message is under its row, named as the row is (Gyro scale-factor error, not
/// `scale_ppm`).
#[test]
fn a_sensor_terms_message_is_under_its_row() {
    let mut h = harness(SinsimApp::default());
    settle(&mut h);
    h.get_by_label("IMU errors").click();
    h.run_steps(2);
    for (i, v) in ["1e9", "0", "0"].iter().enumerate() {
        h.get_all_by_label("Gyro scale-factor error")
            .nth(i)
            .unwrap()
            .click();
        h.run_steps(1);
        h.get_all_by_label("Gyro scale-factor error")
            .nth(i)
            .unwrap()
            .type_text(v);
        h.run_steps(1);
    }
    h.run_steps(3);
    let e = h.state().error.clone().expect("refused");
    assert!(e.message().contains("`scale_ppm` = 1e9"), "{}", e.message());
    let said = h.get_by_label_contains("Gyro scale-factor error = 1e9 is out of range");
    let row = h
        .get_all_by_label("Gyro scale-factor error")
        .next()
        .unwrap()
        .rect();
    assert!(said.rect().top() >= row.bottom() - 1.0);
}
