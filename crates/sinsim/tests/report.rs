//! The report layer: what `write_run` leaves on disk, and that a cancelled or failed run leaves nothing.

use sinsim::motion::{InitialState, SegmentMotion, TurnDirection};
use sinsim::report::{write_run, ReportError, RunOptions};
use sinsim::scenario::Scenario;
use sinsim::sim::Simulation;
use sinsim::NavError;
use std::fs;

fn scenario() -> Scenario {
    Scenario::build(
        "report",
        InitialState::at(34.0, 101.0, 100.0).with_speed(50.0),
        [
            SegmentMotion::Uniform { duration_s: 20.0 }.into(),
            SegmentMotion::Turn {
                direction: TurnDirection::Right,
                angle_deg: 45.0,
                duration_s: 10.0,
                roll_s: 2.0,
            }
            .into(),
        ],
    )
    .preset(sinsim::imu::Preset::Tactical)
    .seed(3)
    .finish()
    .unwrap()
}

#[test]
fn a_cancelled_run_leaves_nothing_behind() {
    let dir = std::env::temp_dir().join(format!("sinsim-report-cancel-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    let mut calls = 0;
    let r = write_run(&scenario(), RunOptions::default(), &dir, &mut |_, _| {
        calls += 1;
        false
    });
    assert!(matches!(r, Err(ReportError::Cancelled)), "{r:?}");
    assert_eq!(calls, 1);
    assert!(!dir.exists(), "the directory it created is removed");
}

/// The summary's final error is navigation minus truth at the last update, computed here from the
/// facade's stream without the recorder; the rows of `errors.csv` are one per update plus t = 0.
#[test]
fn summary_and_rows_agree_with_the_stream() {
    let dir = std::env::temp_dir().join(format!("sinsim-report-rows-{}", std::process::id()));
    let s = scenario();
    let mut progress = Vec::new();
    let report = write_run(&s, RunOptions::default(), &dir, &mut |k, n| {
        progress.push((k, n));
        true
    })
    .unwrap();
    let mut last = None;
    for step in Simulation::new(&s).run().unwrap() {
        if let Some(u) = step.unwrap().update {
            last = Some(NavError::new(&u.nav, &u.truth));
        }
    }
    let last = last.unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    // JSON holds the shortest round-trip form; serde_json's reader is within an ulp of it.
    let json = summary["final"]["pos_horizontal_m"].as_f64().unwrap();
    assert!(
        (json - last.horizontal).abs() <= 1e-15 * last.horizontal,
        "{json} vs {}",
        last.horizontal
    );
    assert_eq!(report.summary.table.last, last);
    let rows = fs::read_to_string(dir.join("errors.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 1 + 1 + 34 * 100); // header, t = 0, 34 s of updates at 100 Hz
                                        // Progress ends at the whole run.
    assert_eq!(progress.last(), Some(&(6800, 6800)));
    assert_eq!(
        report.files,
        [
            "truth.csv",
            "imu_ideal.csv",
            "imu.csv",
            "nav.csv",
            "errors.csv",
            "summary.json"
        ]
    );
    fs::remove_dir_all(&dir).unwrap();
}

/// `run_output_names` holds every name a run writes: runs with GNSS, a filter, a smoother and the
/// figures, in both formats, write nothing outside it (a window that clears an earlier run's files by
/// this list would otherwise leave some behind).
#[test]
fn every_file_a_run_writes_is_a_run_output_name() {
    let names = sinsim::report::run_output_names();
    for format in ["csv", "parquet"] {
        let text = include_str!("../../../examples/car-gnss.toml")
            .replace("[output]", &format!("[output]\nformat = \"{format}\""));
        let s = Scenario::from_toml_str(&text, "car-gnss.toml").unwrap();
        let dir =
            std::env::temp_dir().join(format!("sinsim-names-{format}-{}", std::process::id()));
        let options = RunOptions {
            figures: true,
            rate_hz: Some(20.0),
            ..RunOptions::default()
        };
        let r = write_run(&s, options, &dir, &mut |_, _| true).unwrap();
        let on_disk: Vec<String> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(on_disk.len() >= 15, "{on_disk:?}");
        for f in on_disk.iter().chain(&r.files) {
            assert!(names.contains(f), "{f} is not in run_output_names");
        }
        fs::remove_dir_all(&dir).unwrap();
    }
}

/// A non-finite point breaks a figure's line: a ±3σ pair drawn as one closed outline was joined by a
/// vertical line at its end (the smoother's yaw ±3σ in `fusion.png`). Here the SVG holds the series as
/// two lines, and no segment runs from +3σ to −3σ.
#[test]
fn a_broken_series_is_drawn_as_separate_lines() {
    use sinsim::report::plot::{figure, Panel};
    let dir = std::env::temp_dir().join(format!("sinsim-break-{}", std::process::id()));
    fs::create_dir_all(&dir).unwrap();
    let (png, svg) = (dir.join("f.png"), dir.join("f.svg"));
    let pm: Vec<(f64, f64)> = [
        (0.0, 3.0),
        (10.0, 3.0),
        (f64::NAN, f64::NAN),
        (0.0, -3.0),
        (10.0, -3.0),
    ]
    .to_vec();
    let panel = Panel::lines("t", "x", "y", vec![("±3σ".into(), pm)]);
    figure(&png, &svg, "break", &[panel], 1, (400, 300)).unwrap();
    let text = fs::read_to_string(&svg).unwrap();
    // The series' lines: its colour (the first axis colour) at width 1 (the legend swatch is width 2).
    let lines: Vec<Vec<(f64, f64)>> = text
        .lines()
        .filter(|l| l.contains("<polyline") && l.contains("stroke=\"#D62728\" stroke-width=\"1\""))
        .map(|l| {
            let pts = l
                .split("points=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            pts.split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect()
        })
        .collect();
    assert_eq!(lines.len(), 2, "{lines:?}");
    for l in &lines {
        // Each is level (+3σ or −3σ): nothing runs from one to the other.
        assert!(l.iter().all(|p| (p.1 - l[0].1).abs() < 1.0), "{l:?}");
    }
    assert!((lines[0][0].1 - lines[1][0].1).abs() > 50.0);
    fs::remove_dir_all(&dir).unwrap();
}
