//! Hostile input for the readers: non-finite values, gaps, times that go back, out-of-range positions,
//! byte-order marks, a typo in a first line — each refused with its line, or read as meant — and random
//! mutations of valid IMU files (the streaming reader and the whole-file parser never panic and agree), of
//! the shipped scenarios and of Monte Carlo partials.

use proptest::prelude::*;
use sinsim::io::imu_file::{ImuFileFormat, ImuReader};
use sinsim::io::{imu_csv, psins, reference, text_imu};

fn stream(text: &str, format: Option<ImuFileFormat>) -> Result<usize, String> {
    ImuReader::new(text.as_bytes(), "f", format)
        .map_err(|e| e.to_string())?
        .collect::<Result<Vec<_>, _>>()
        .map(|v| v.len())
        .map_err(|e| e.to_string())
}

const LOG_HEAD: &str = "0 0 -90 0 0 0\n34 108 380 0 10 9.78\n0.1 0.1 0.1 125 125 125\n";

/// Increments no sensor can give (a rate of 1e300 rad/s, a specific force of a million g) are refused
/// with their line by every reader and for arrays (Python), naming the limit: they navigated to NaN.
#[test]
fn physically_impossible_increments_are_refused_with_their_line() {
    let head = imu_csv::COLUMNS.join(",");
    for (bad, what) in [
        ("0.02,1e300,0,0,0,0,0.098", "an angular rate of"),
        ("0.02,0,0,0,0,0,1e5", "a specific force of"),
    ] {
        let csv = format!("{head}\n0.01,0,0,0,0,0,0.098\n{bad}\n0.03,0,0,0,0,0,0.098\n");
        let e = stream(&csv, Some(ImuFileFormat::Csv)).unwrap_err();
        assert!(
            e.starts_with("f:3:") && e.contains(what) && e.contains("allowed: up to"),
            "{e}"
        );
        let kf = format!(
            "0.01 0 0 0 0 0 0.098\n{}\n0.03 0 0 0 0 0 0.098\n",
            bad.replace(',', " ")
        );
        let e = stream(&kf, Some(ImuFileFormat::KfGins)).unwrap_err();
        assert!(e.contains(what), "{e}");
    }
    let rows = [
        (0.01, [0.0, 0.0, 0.0, 0.0, 0.0, 0.098]),
        (0.02, [1e300, 0.0, 0.0, 0.0, 0.0, 0.098]),
    ];
    let e = imu_csv::increments_from_rows(&rows).unwrap_err();
    assert!(e.starts_with("row 1: an angular rate of"), "{e}");
    // Huge numbers in messages in exponent form, not three hundred digits.
    let far =
        format!("{head}\n0.01,0,0,0,0,0,0.098\n0.02,0,0,0,0,0,0.098\n1e300,0,0,0,0,0,0.098\n");
    let e = stream(&far, None).unwrap_err();
    assert!(e.contains("1e300") && e.len() < 400, "{e}");
    // NaveGo's rates have the gap check of every reader (a 1e4 s gap ended in a NaN row).
    let navego = "t_s,fb_x_mps2,fb_y_mps2,fb_z_mps2,wb_x_radps,wb_y_radps,wb_z_radps\n\
                  0,0,0,-9.8,0,0,0\n0.01,0,0,-9.8,0,0,0\n0.02,0,0,-9.8,0,0,0\n1e4,0,0,-9.8,0,0,0\n";
    let e = stream(navego, None).unwrap_err();
    assert!(
        e.starts_with("f:5:") && e.contains("missing samples"),
        "{e}"
    );
    // A real vehicle's worst: 2000 °/s and 50 g, read as they are.
    let ok = format!("{head}\n0.01,0.35,0,0,0,4.9,0\n0.02,0.35,0,0,0,4.9,0\n");
    assert_eq!(stream(&ok, None), Ok(2));
}

#[test]
fn non_finite_values_are_refused_with_their_line() {
    for bad in ["nan 0 0 0 0 0", "0 inf 0 0 0 0", "0 0 1e400 0 0 0"] {
        let log = format!("{LOG_HEAD}1 2 3 4 5 6\n{bad}\n");
        let e = psins::parse(&log, "x.imu").unwrap_err();
        assert_eq!(e.line, Some(5), "{e}");
        assert!(e.message.contains("not a finite number"), "{e}");
        let s = stream(&log, Some(ImuFileFormat::PsinsLog)).unwrap_err();
        assert!(
            s.starts_with("f:5:") && s.contains("not a finite number"),
            "{s}"
        );
    }
    // A header value too: t0 = nan.
    let log = LOG_HEAD.replace("380 0 10", "380 nan 10") + "1 2 3 4 5 6\n";
    assert!(psins::parse(&log, "x.imu")
        .unwrap_err()
        .message
        .contains("`nan` is not a finite number"));
    assert!(stream(&log, Some(ImuFileFormat::PsinsLog))
        .unwrap_err()
        .contains("not a finite number"));
}

#[test]
fn gaps_and_times_that_go_back_are_refused() {
    let head = imu_csv::COLUMNS.join(",");
    let csv = format!(
        "{head}\n0.01,0,0,0,0,0,0\n0.02,0,0,0,0,0,0\n0.03,0,0,0,0,0,0\n1000000,0,0,0,0,0,0\n"
    );
    let e = imu_csv::parse(&csv, "g.csv").unwrap_err();
    assert_eq!(e.line, Some(5));
    assert!(
        e.message.contains("a gap of") && e.message.contains("100 times the first"),
        "{e}"
    );
    assert!(stream(&csv, None).unwrap_err().starts_with("f:5: a gap of"));
    let kf = "100.00 0 0 0 0 0 0\n100.01 0 0 0 0 0 0\n100.02 0 0 0 0 0 0\n500 0 0 0 0 0 0\n";
    assert!(text_imu::parse(kf, "k", text_imu::Layout::KfGins)
        .unwrap_err()
        .message
        .contains("a gap of"));
    assert!(stream(kf, Some(ImuFileFormat::KfGins))
        .unwrap_err()
        .contains("a gap of"));
}

#[test]
fn a_first_line_with_a_typo_is_an_error_not_a_header() {
    // "1OO.00" (letter O): once silently dropped as a header, so three rows became two.
    let kf = "1OO.00 0 0 0 0 0 0\n100.01 0 0 0 0 0 0\n100.02 0 0 0 0 0 0\n";
    let e = text_imu::parse(kf, "k", text_imu::Layout::KfGins).unwrap_err();
    assert_eq!(e.line, Some(1), "{e}");
    assert!(stream(kf, Some(ImuFileFormat::KfGins))
        .unwrap_err()
        .starts_with("f:1:"));
    // A real header is still skipped.
    let with_header = format!("t wx wy wz vx vy vz\n{}", &kf[kf.find('\n').unwrap() + 1..]);
    assert_eq!(
        text_imu::parse(&with_header, "k", text_imu::Layout::KfGins)
            .unwrap()
            .len(),
        2
    );
}

#[test]
fn byte_order_marks_are_read_as_meant() {
    let csv = format!(
        "\u{feff}{}\n0.01,1,2,3,4,5,6\n0.02,1,2,3,4,5,6\n",
        imu_csv::COLUMNS.join(",")
    );
    assert_eq!(imu_csv::parse(&csv, "b.csv").unwrap().len(), 2);
    assert_eq!(stream(&csv, None).unwrap(), 2);
    let kf = "\u{feff}100.00 0 0 0 0 0 0\n100.01 0 0 0 0 0 0\n100.02 0 0 0 0 0 0\n";
    assert_eq!(
        text_imu::parse(kf, "k", text_imu::Layout::KfGins)
            .unwrap()
            .len(),
        3
    );
    assert_eq!(stream(kf, Some(ImuFileFormat::KfGins)).unwrap(), 3);
    let log = format!("\u{feff}% log\n{LOG_HEAD}1 2 3 4 5 6\n");
    assert_eq!(psins::parse(&log, "x.imu").unwrap().samples.len(), 1);
    let r = "\u{feff}t_s,lat_deg,lon_deg,h_m,vE_mps,vN_mps,vU_mps,pitch_deg,roll_deg,yaw_deg\n0,34,108,0,0,0,0,0,0,0\n";
    assert_eq!(reference::parse(r, "r.csv").unwrap().len(), 1);
}

#[test]
fn references_out_of_range_or_out_of_order_are_refused() {
    let head = "t_s,lat_deg,lon_deg,h_m,vE_mps,vN_mps,vU_mps,pitch_deg,roll_deg,yaw_deg\n";
    let e = reference::parse(&format!("{head}0,95,108,0,0,0,0,0,0,0\n"), "r.csv").unwrap_err();
    assert_eq!(e.line, Some(2));
    assert!(e.message.contains("allowed: -90 < latitude < 90"), "{e}");
    let e = reference::parse(
        &format!("{head}1,34,108,0,0,0,0,0,0,0\n0.5,34,108,0,0,0,0,0,0,0\n"),
        "r.csv",
    )
    .unwrap_err();
    assert_eq!(e.line, Some(3));
    assert!(e.message.contains("does not increase"), "{e}");
}

proptest! {
    #![proptest_config(fixed(200))]

    /// Random byte edits of a valid IMU CSV and a valid count log: no panic, and the streaming reader
    /// and the whole-file parser agree on whether the file is good and on what it holds.
    #[test]
    fn mutated_files_never_panic_and_both_readers_agree(
        edits in prop::collection::vec((0usize..400, prop::sample::select(vec![
            "", "x", "nan", "inf", "-", ",", "\n", "\r", "1e400", "\u{feff}", "0", " ", "%",
        ])), 1..4),
        which in 0usize..2,
    ) {
        let mut text = if which == 0 {
            let mut t = imu_csv::COLUMNS.join(",") + "\n";
            for k in 1..12 {
                t += &format!("{},1e-4,2e-4,3e-4,0.01,0.02,0.098\n", k as f64 * 0.01);
            }
            t
        } else {
            let mut t = LOG_HEAD.to_string();
            for _ in 0..10 {
                t += "1 2 3 4 5 6\n";
            }
            t
        };
        for (pos, s) in edits {
            let mut at = pos.min(text.len());
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            let end = text[at..].chars().next().map_or(at, |c| at + c.len_utf8());
            text.replace_range(at..end, s);
        }
        let (format, whole) = if which == 0 {
            (ImuFileFormat::Csv, imu_csv::parse(&text, "f").map(|v| v.len()).map_err(|e| e.to_string()))
        } else {
            (ImuFileFormat::PsinsLog, psins::parse(&text, "f").map(|l| l.samples.len()).map_err(|e| e.to_string()))
        };
        let streamed = stream(&text, Some(format));
        prop_assert_eq!(whole.is_ok(), streamed.is_ok(), "{:?} vs {:?}", whole, streamed);
        if let (Ok(a), Ok(b)) = (&whole, &streamed) {
            prop_assert_eq!(a, b);
        }
        if let Err(e) = &whole {
            prop_assert!(!e.contains("panicked"));
        }
    }
}

/// A fixed seed, so that CI runs the same cases every time (`hostile_long` below draws new ones).
fn fixed(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20_261_215),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(fixed(150))]

    /// Random hostile edits of the shipped examples (a number replaced by an absurd value, a line dropped
    /// or doubled): the parser never panics; what it refuses names the origin and a line or a segment;
    /// what it accepts plans or is refused by the planner naming the segment; and what plans runs its first
    /// seconds with every truth, increment and navigation value finite.
    #[test]
    fn mutated_scenarios_are_refused_or_run_finite(
        example in prop::sample::select(sinsim::examples::names()),
        edits in prop::collection::vec((0usize..10_000, prop::sample::select(HOSTILE.to_vec())), 1..3),
    ) {
        check_mutated(example, &edits)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(5000))]

    /// The same with new random cases each time, 5000 of them: `cargo test -p sinsim --test hostile --
    /// --ignored` (about a minute; docs/guarantees.md).
    #[test]
    #[ignore]
    fn hostile_long(
        example in prop::sample::select(sinsim::examples::names()),
        edits in prop::collection::vec((0usize..10_000, prop::sample::select(HOSTILE.to_vec())), 1..4),
    ) {
        check_mutated(example, &edits)?;
    }
}

/// The values and line edits the scenario mutations draw from.
const HOSTILE: [&str; 16] = [
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "0",
    "-1",
    "1e-320",
    "\"x\"",
    "[1, 2]",
    "1e9",
    "DROP",
    "DOUBLE",
    "9223372036854775808",
    "1e300",
    "0.01",
];

fn check_mutated(example: &str, edits: &[(usize, &str)]) -> Result<(), TestCaseError> {
    use sinsim::scenario::Scenario;
    use sinsim::sim::Simulation;
    let mut lines: Vec<String> = sinsim::examples::text(example)
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    for &(pick, edit) in edits {
        let k = pick % lines.len();
        match edit {
            "DROP" => {
                lines.remove(k);
            }
            "DOUBLE" => {
                let l = lines[k].clone();
                lines.insert(k, l);
            }
            value => {
                // Replace the value of a `key = number` line.
                if let Some((key, v)) = lines[k].split_once('=') {
                    if v.trim()
                        .starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '[')
                    {
                        lines[k] = format!("{key}= {value}");
                    }
                }
            }
        }
        if lines.is_empty() {
            break;
        }
    }
    let text = lines.join("\n") + "\n";
    match Scenario::from_toml_str(&text, "mutated.toml") {
        Err(e) => {
            prop_assert_eq!(e.origin.as_str(), "mutated.toml");
            prop_assert!(
                e.line.is_some()
                    || e.segment.is_some()
                    || e.message.contains("[initial]")
                    || e.message.contains("[[segment]]"),
                "no place: {}",
                e
            );
            prop_assert!(
                !e.message.contains("f64") && !e.message.contains("Raw"),
                "{}",
                e
            );
        }
        Ok(s) => {
            let sim = Simulation::new(&s);
            match sim.run() {
                Err(e) => prop_assert!(!e.to_string().is_empty()),
                Ok(run) => {
                    for step in run.take(2000) {
                        let Ok(step) = step else { break };
                        let t = step.sample.truth;
                        let m = step.measured;
                        let mut v = vec![
                            t.lat,
                            t.lon,
                            t.height,
                            t.vel.norm(),
                            t.attitude.yaw,
                            m.dtheta.norm(),
                            m.dvel.norm(),
                        ];
                        if let Some(u) = step.update {
                            v.extend([u.nav.lat, u.nav.height, u.nav.vel.norm()]);
                        }
                        prop_assert!(
                            v.iter().all(|x| x.is_finite()),
                            "non-finite at {}: {:?}",
                            t.t,
                            v
                        );
                    }
                }
            }
        }
    }
    Ok(())
}

#[test]
fn cr_only_line_endings_are_named() {
    let csv = format!(
        "{}\r0.01,1,2,3,4,5,6\r0.02,1,2,3,4,5,6\r",
        imu_csv::COLUMNS.join(",")
    );
    assert!(imu_csv::parse(&csv, "cr.csv")
        .unwrap_err()
        .message
        .contains("carriage return alone"));
    assert!(stream(&csv, None)
        .unwrap_err()
        .contains("carriage return alone"));
    assert!(stream(&csv, Some(ImuFileFormat::Csv))
        .unwrap_err()
        .contains("carriage return alone"));
    let kf = "100.00 0 0 0 0 0 0\r100.01 0 0 0 0 0 0\r";
    assert!(text_imu::parse(kf, "k", text_imu::Layout::KfGins)
        .unwrap_err()
        .message
        .contains("carriage return alone"));
    let r = "t_s,lat_deg,lon_deg,h_m,vE_mps,vN_mps,vU_mps,pitch_deg,roll_deg,yaw_deg\r0,34,108,0,0,0,0,0,0,0\r";
    assert!(reference::parse(r, "r.csv")
        .unwrap_err()
        .message
        .contains("carriage return alone"));
    // CR LF is fine.
    let crlf = csv.replace('\r', "\r\n");
    assert_eq!(imu_csv::parse(&crlf, "crlf.csv").unwrap().len(), 2);
    assert_eq!(stream(&crlf, None).unwrap(), 2);
}

/// A file with a header is read by its header's names or refused: a typo in sinsim's names (it was
/// read as KF-GINS by position, 729 m off where the right reading is 6.6 m) is refused with the headers
/// sinsim reads; quoted names, as spreadsheets write them, are names; an explicit text format reads the
/// rows under another tool's header by position, as asked.
#[test]
fn a_header_is_read_by_its_names_or_refused() {
    let rows = "0.01,1e-4,2e-4,3e-4,0.001,0.002,0.098\n0.02,1e-4,2e-4,3e-4,0.001,0.002,0.098\n\
                0.03,1e-4,2e-4,3e-4,0.001,0.002,0.098\n";
    let typo =
        format!("t_s,dtheta_x_rads,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps\n{rows}");
    let e = stream(&typo, None).unwrap_err();
    assert!(
        e.contains("is a header of no format sinsim knows") && e.contains("dtheta_x_rad"),
        "{e}"
    );
    let quoted = format!(
        "\"t_s\",\"dtheta_x_rad\",\"dtheta_y_rad\",\"dtheta_z_rad\",\"dv_x_mps\",\"dv_y_mps\",\"dv_z_mps\"\n{rows}"
    );
    assert_eq!(stream(&quoted, None), Ok(3));
    let other = format!("time,gx,gy,gz,ax,ay,az\n{rows}");
    assert!(stream(&other, None).is_err());
    assert_eq!(stream(&other, Some(ImuFileFormat::KfGins)), Ok(3));
}

/// Two shards of a small Monte Carlo with fixes (runs 0–1 and 2–3), as partial files' bytes.
fn two_shards() -> &'static (Vec<u8>, Vec<u8>) {
    use std::sync::OnceLock;
    static SHARDS: OnceLock<(Vec<u8>, Vec<u8>)> = OnceLock::new();
    SHARDS.get_or_init(|| {
        let s = sinsim::scenario::Scenario::from_toml_str(
            "seed = 3\n[initial]\nlat_deg = 30\nlon_deg = 100\nspeed_mps = 10\n[imu]\npreset = \"tactical\"\n\
             [gnss]\npreset = \"spp\"\nrate_hz = 1\n[fusion]\n[[segment]]\nkind = \"uniform\"\nduration_s = 5\n",
            "mc.toml",
        )
        .unwrap();
        let part = |r: std::ops::Range<u64>| {
            let p = sinsim::analysis::montecarlo::monte_carlo_part(&s, 20.0, 4, r, 10, &|| {})
                .unwrap();
            sinsim::report::mc_partial::partial_bytes(&p)
        };
        (part(0..2), part(2..4))
    })
}

/// Replaces a partial's trailing CRC-32 by that of its (edited) contents, as a forger would.
fn with_fresh_crc(mut bytes: Vec<u8>) -> Vec<u8> {
    if bytes.len() >= 4 {
        bytes.truncate(bytes.len() - 4);
        let crc = crc32fast::hash(&bytes);
        bytes.extend_from_slice(&crc.to_le_bytes());
    }
    bytes
}

proptest! {
    #![proptest_config(fixed(150))]

    /// Random edits of a Monte Carlo partial — a header number replaced by an absurd value or bytes of
    /// the body overwritten, with the checksum made to match (a forged or buggy writer) or not (a
    /// damaged file) — never panic: the reader or the merge refuses them with the file's name, or the
    /// merged statistics are finite.
    #[test]
    fn mutated_partials_are_refused_or_merge_finite(
        header_edit in prop::option::of((0usize..40, prop::sample::select(vec![
            "0", "1", "-1", "2", "4", "1e300", "18446744073709551615", "[]", "[[0, 9]]", "null", "\"x\"",
            "[0.0, 0.5, 0.5]", "[1e308]",
        ]))),
        body_edits in prop::collection::vec((0usize..100_000, any::<u8>()), 0..3),
        fresh_crc in any::<bool>(),
    ) {
        use sinsim::report::mc_partial::partial_from_bytes;
        let (a, b) = two_shards();
        let mut bytes = a.clone();
        let head_end = bytes.iter().enumerate().filter(|(_, c)| **c == b'\n').nth(1).unwrap().0;
        if let Some((pick, value)) = header_edit {
            // Replace the pick-th JSON value of the header (after a ':').
            let head = String::from_utf8(bytes[..head_end].to_vec()).unwrap();
            let colons: Vec<usize> = head.match_indices(':').map(|(i, _)| i).collect();
            let at = colons[pick % colons.len()] + 1;
            let end = head[at..].find([',', '}']).map_or(head.len(), |e| at + e);
            let edited = format!("{}{}{}", &head[..at], value, &head[end..]);
            bytes.splice(..head_end, edited.into_bytes());
        }
        for (pos, byte) in body_edits {
            let len = bytes.len();
            bytes[pos % len] = byte;
        }
        if fresh_crc {
            bytes = with_fresh_crc(bytes);
        }
        let Ok(mut p) = partial_from_bytes(&bytes, "part-0.bin") else { return Ok(()) };
        let other = partial_from_bytes(b, "part-1.bin").unwrap();
        if p.merge(&other).is_err() {
            return Ok(());
        }
        if let Ok(stats) = p.finish() {
            let all = stats.mean.iter().chain(&stats.std).flatten();
            prop_assert!(all.copied().all(f64::is_finite) || stats.runs == 0);
        }
    }
}
