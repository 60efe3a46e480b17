//! Property tests on random inputs: a scenario survives TOML and back; the attitude representations
//! (Euler angles, C^n_b, quaternion, rotation vector) convert into each other and back; the streaming
//! IMU reader gives exactly the whole-file parsers' increments on random files of every format.

use proptest::prelude::*;
use sinsim::attitude::{
    dcm_to_quaternion, quaternion_to_dcm, quaternion_to_rotation_vector,
    rotation_vector_to_quaternion, Euler,
};
use sinsim::io::imu_file::{ImuFileFormat, ImuReader};
use sinsim::io::{imu_csv, psins, text_imu};
use sinsim::motion::{InitialState, Segment, SegmentMotion, SpeedChangeEnd, TurnDirection};
use sinsim::records::ImuIncrement;
use sinsim::scenario::Scenario;

fn segment() -> impl Strategy<Value = SegmentMotion> {
    let d = 0.1f64..100.0;
    prop_oneof![
        d.clone()
            .prop_map(|duration_s| SegmentMotion::Uniform { duration_s }),
        (0.1f64..5.0, d.clone()).prop_map(|(a, t)| SegmentMotion::Accelerate {
            accel_mps2: a,
            end: SpeedChangeEnd::Duration(t)
        }),
        (any::<bool>(), 1.0f64..360.0, d.clone(), 0.0f64..5.0).prop_map(|(l, a, t, r)| {
            SegmentMotion::Turn {
                direction: if l {
                    TurnDirection::Left
                } else {
                    TurnDirection::Right
                },
                angle_deg: a,
                duration_s: t,
                roll_s: r,
            }
        }),
        (1.0f64..60.0, 0.5f64..10.0, 0.0f64..50.0).prop_map(|(a, p, t)| SegmentMotion::Dive {
            angle_deg: a,
            pitch_s: p,
            duration_s: t
        }),
        (d, prop::array::uniform3(-10.0f64..10.0), -2.0f64..2.0).prop_map(|(t, r, a)| {
            SegmentMotion::Custom {
                duration_s: t,
                euler_rate_dps: r,
                accel_mps2: a,
            }
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Any scenario the parser accepts is written back as TOML that reads as the same scenario
    /// (every f64 in its shortest round-trip form).
    #[test]
    fn scenario_toml_round_trip(
        lat in -89.0f64..89.0, lon in -360.0f64..360.0, h in -100.0f64..10_000.0,
        speed in 0.0f64..300.0, yaw in -720.0f64..720.0, seed in 0..=i64::MAX as u64,
        motions in prop::collection::vec(segment(), 1..6),
        label in proptest::option::of("[a-z ]{0,12}"),
    ) {
        let mut segments: Vec<Segment> = motions.into_iter().map(Segment::from).collect();
        segments[0].label = label;
        let initial = InitialState::at(lat, lon, h).with_speed(speed).with_attitude(0.0, 0.0, yaw);
        let built = Scenario::build("random", initial, segments).seed(seed);
        // Not every random sequence can be flown (bank, height limits): those are skipped.
        let s = built.finish();
        prop_assume!(s.is_ok());
        let s = s.unwrap();
        let back = Scenario::from_toml_str(&s.to_toml_string(), &s.origin).unwrap();
        let strip = |mut s: Scenario| { for g in &mut s.segments { g.line = None; } s };
        prop_assert_eq!(strip(back), strip(s));
    }

    /// Euler → C^n_b → quaternion → rotation vector → quaternion → C^n_b → Euler returns the angles
    /// (pitch within ±89°, where the Euler angles are unique).
    #[test]
    fn attitude_round_trips(p in -89.0f64..89.0, r in -179.0f64..179.0, y in -179.0f64..179.0) {
        let e = Euler::from_degrees(p, r, y);
        let c = e.to_dcm();
        let q = dcm_to_quaternion(&c);
        prop_assert!(q.angle_to(&e.to_quaternion()) < 1e-12);
        let v = quaternion_to_rotation_vector(&q);
        let q2 = rotation_vector_to_quaternion(&v);
        prop_assert!(q2.angle_to(&q) < 1e-12);
        let back = Euler::from_dcm(&quaternion_to_dcm(&q2));
        for (a, b) in [(back.pitch, e.pitch), (back.roll, e.roll), (back.yaw, e.yaw)] {
            prop_assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
    }
}

fn read(text: &str, format: Option<ImuFileFormat>) -> Result<Vec<ImuIncrement>, String> {
    ImuReader::new(text.as_bytes(), "f", format)
        .map_err(|e| e.to_string())?
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())
}

/// Random increment rows: times with a random first step and later steps jittered within 0.7 to 1.4
/// of it (below the 1.5 that makes a gap, which the streaming reader bridges and the whole-file
/// parsers do not), values within what a sensor can measure (the readers refuse the rest).
fn rows() -> impl Strategy<Value = Vec<(f64, [f64; 6])>> {
    (
        1e-3f64..0.05,
        prop::collection::vec((0.7f64..1.4, prop::array::uniform6(-1e-3f64..1e-3)), 2..60),
    )
        .prop_map(|(step, v)| {
            let mut t = 0.0;
            v.into_iter()
                .enumerate()
                .map(|(i, (jitter, d))| {
                    t += if i < 2 { step } else { step * jitter };
                    (t, d)
                })
                .collect()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn streaming_reader_equals_whole_file_parsers(rows in rows(), counts in prop::collection::vec(prop::array::uniform6(-5000i64..5000), 1..60)) {
        let line = |v: &[f64]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(" ");
        // sinsim's CSV.
        let mut csv = imu_csv::COLUMNS.join(",") + "\n";
        for (t, d) in &rows {
            csv += &format!("{t},{}\n", d.map(|x| x.to_string()).join(","));
        }
        prop_assert_eq!(read(&csv, Some(ImuFileFormat::Csv)).unwrap(), imu_csv::parse(&csv, "f").unwrap());
        prop_assert_eq!(read(&csv, None).unwrap(), imu_csv::parse(&csv, "f").unwrap());
        // PSINS [wm, vm, t] and KF-GINS text.
        let wmvm: String = rows.iter().map(|(t, d)| format!("{} {t}\n", line(d))).collect();
        let kf: String = rows.iter().map(|(t, d)| format!("{t} {}\n", line(d))).collect();
        prop_assert_eq!(
            read(&wmvm, Some(ImuFileFormat::Psins)).unwrap(),
            text_imu::parse(&wmvm, "f", text_imu::Layout::PsinsWmVm).unwrap()
        );
        prop_assert_eq!(
            read(&kf, Some(ImuFileFormat::KfGins)).unwrap(),
            text_imu::parse(&kf, "f", text_imu::Layout::KfGins).unwrap()
        );
        // A PSINS count log.
        let mut log = "% random log\n1 2 -90 0 0 0\n34 108 380 0 10 9.78\n0.1 0.1 0.1 125 125 125\n".to_string();
        for c in &counts {
            log += &format!("{}\n", c.map(|x| x.to_string()).join(" "));
        }
        prop_assert_eq!(read(&log, Some(ImuFileFormat::PsinsLog)).unwrap(), psins::parse(&log, "f").unwrap().samples);
        prop_assert_eq!(read(&log, None).unwrap(), psins::parse(&log, "f").unwrap().samples);
    }
}

#[test]
fn a_seed_no_file_can_hold_is_refused() {
    let s = Scenario::build(
        "big seed",
        InitialState::at(0.0, 0.0, 0.0),
        [SegmentMotion::Static { duration_s: 1.0 }.into()],
    )
    .seed(u64::MAX)
    .finish()
    .unwrap_err();
    assert!(
        s.message.contains("allowed: 0 to 9223372036854775807"),
        "{s}"
    );
}

#[test]
fn detection_and_errors() {
    // Steady time in the first column is KF-GINS, in the last PSINS [wm, vm, t].
    let kf = "100.00 2e-4 1e-4 -3e-4 0.02 0.01 -0.098\n100.01 2e-4 1e-4 -3e-4 0.02 0.01 -0.098\n\
              100.02 2e-4 1e-4 -3e-4 0.02 0.01 -0.098\n";
    let wmvm = "1e-4 2e-4 3e-4 0.01 0.02 0.098 0.01\n1e-4 2e-4 3e-4 0.01 0.02 0.098 0.02\n\
                1e-4 2e-4 3e-4 0.01 0.02 0.098 0.03\n";
    let head = |t: &str| t.lines().map(String::from).collect::<Vec<_>>();
    assert_eq!(ImuFileFormat::detect(&head(kf)), Ok(ImuFileFormat::KfGins));
    assert_eq!(ImuFileFormat::detect(&head(wmvm)), Ok(ImuFileFormat::Psins));
    assert!(ImuFileFormat::detect(&head("hello\nworld\n")).is_err());
    let e = read("hello\n", None).unwrap_err();
    assert!(e.contains("cannot tell the IMU file format"), "{e}");
    // NaveGo's rates, by their header or (without one) by their values: read as KF-GINS increments
    // they would give a rate of 1960 rad/s (−9.8 m/s² taken as an angle over 5 ms).
    let rates: String = (1..=4)
        .map(|k| format!("{},0.1,0.2,-9.8,0.01,0.02,0.03\n", 0.005 * k as f64))
        .collect();
    assert_eq!(
        ImuFileFormat::detect(&head(&rates)),
        Ok(ImuFileFormat::Navego)
    );
    let named =
        format!("t_s,fb_x_mps2,fb_y_mps2,fb_z_mps2,wb_x_radps,wb_y_radps,wb_z_radps\n{rates}");
    assert_eq!(
        ImuFileFormat::detect(&head(&named)),
        Ok(ImuFileFormat::Navego)
    );
    // Rows that read physically both as KF-GINS (time first) and as PSINS (time last): refused, with
    // both names.
    let both: String = (1..=4)
        .map(|k| {
            let t = 0.01 * k as f64;
            format!("{t} 0 0 0 0 0.098 {t}\n")
        })
        .collect();
    let e = ImuFileFormat::detect(&head(&both)).unwrap_err();
    assert!(
        e.contains("read equally well as kfgins")
            && e.contains("--format kfgins or --format psins"),
        "{e}"
    );
    let e = read(&both, None).unwrap_err();
    assert!(e.contains("give --format"), "{e}");
    // Increments whose magnitude fits no reading (1000 g) are refused with what each reading gives.
    let huge = "0.01 0 0 0 0 0 100\n0.02 0 0 0 0 0 100\n0.03 0 0 0 0 0 100\n";
    let e = ImuFileFormat::detect(&head(huge)).unwrap_err();
    assert!(e.contains("not kfgins") && e.contains("10000 m/s²"), "{e}");
    // The same messages as the whole-file parsers, with the line.
    let bad = format!(
        "{}\n0.1,1,2,3,4,5,6\n0.2,1,2,zz,4,5,6\n",
        imu_csv::COLUMNS.join(",")
    );
    assert!(read(&bad, None)
        .unwrap_err()
        .starts_with("f:3: `zz` in column `dtheta_z_rad`"));
    let one = format!("{}\n0.1,1,2,3,4,5,6\n", imu_csv::COLUMNS.join(","));
    assert!(read(&one, None)
        .unwrap_err()
        .contains("1 data rows; at least 2"));
    // Names, with the older spellings.
    assert_eq!(ImuFileFormat::parse("own", false), Ok(ImuFileFormat::Csv));
    assert_eq!(
        ImuFileFormat::parse("psins-log", false),
        Ok(ImuFileFormat::PsinsLog)
    );
    assert!(ImuFileFormat::parse("hdf5", false)
        .unwrap_err()
        .contains("allowed: csv, psins, psins-log, kfgins, navego"));
}
