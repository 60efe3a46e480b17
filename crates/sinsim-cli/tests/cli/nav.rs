//! `sinsim nav`: every IMU file format, the initial state, the real data, streaming in bounded memory.

use super::*;

#[test]
fn nav_and_output_keys_through_the_cli() {
    let with = |extra: &str| format!("{BASE}{extra}");
    bad(
        "subsamples",
        &with("[nav]\nsubsamples = 7\n"),
        &[
            ":18:",
            "[nav] `subsamples` = 7 is out of range; allowed: 1 to 6",
        ],
    );
    bad(
        "variant",
        &with("[nav]\nvariant = \"one-plus-previous\"\n"),
        &["needs `subsamples` = 1 (it is 2)"],
    );
    bad(
        "rotation",
        &with("[nav]\nvelocity_rotation = \"third-order\"\n"),
        &["`velocity_rotation` = \"third-order\" is not allowed; use \"exact\" or \"second-order\""],
    );
    bad(
        "nav-key",
        &with("[nav]\nsub_samples = 2\n"),
        &[
            "unknown key `sub_samples` in [nav]",
            "did you mean `subsamples`?",
        ],
    );
    bad(
        "times",
        &with("[output]\ntimes_s = [1, -5]\n"),
        &["[output] `times_s` holds -5; allowed: finite times >= 0 s"],
    );
    bad(
        "initial-error",
        &with("[nav.initial_error]\nvelocity_mps = [0.1, 0.2]\n"),
        &["`velocity_mps` has 2 values; it needs 3 numbers in [ … ]"],
    );
}

/// `sinsim nav` on our own ideal increments written in each external format closes on the truth; bad
/// `--init` and malformed files exit 2 naming the line.
#[test]
fn nav_command_reads_every_format_and_closes_on_ideal_data() {
    let dir = tmp("navcmd");
    let path = write(&dir, BASE);
    let out = dir.join("run");
    assert!(
        sinsim(&["run", &path, "--no-plots", "--out", out.to_str().unwrap()])
            .status
            .success()
    );
    let rows = rows(&out.join("imu_ideal.csv"));
    // PSINS [wm, vm, t] and KF-GINS [t, Δθ, Δv] (forward-right-down) versions of the same data.
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:e}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let psins: String = rows
        .iter()
        .map(|r| fmt(&[r[1], r[2], r[3], r[4], r[5], r[6], r[0]]) + "\n")
        .collect();
    let kf: String = rows
        .iter()
        .map(|r| fmt(&[r[0], r[2], r[1], -r[3], r[5], r[4], -r[6]]) + "\n")
        .collect();
    fs::write(dir.join("wmvm.txt"), psins).unwrap();
    fs::write(dir.join("kf.txt"), kf).unwrap();
    let truth = out.join("truth.csv");
    for (format, file) in [
        ("own", out.join("imu_ideal.csv")),
        ("psins", dir.join("wmvm.txt")),
        ("kfgins", dir.join("kf.txt")),
    ] {
        let o_dir = dir.join(format!("nav-{format}"));
        let o = sinsim(&[
            "nav",
            "--imu",
            file.to_str().unwrap(),
            "--format",
            format,
            "--truth",
            truth.to_str().unwrap(),
            "--out",
            o_dir.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{format}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let errors = fs::read_to_string(o_dir.join("errors.csv")).unwrap();
        let last: Vec<f64> = errors
            .lines()
            .last()
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        assert!(
            (last[0] - 7.0).abs() < 1e-9,
            "{format}: ends at {}",
            last[0]
        );
        // Text files carry 16 significant digits (%e): closure to well below a millimetre.
        assert!(last[10] < 1e-4, "{format}: horizontal error {}", last[10]);
        // Without --format the content tells the format: the same errors, byte for byte.
        let auto_dir = dir.join(format!("nav-{format}-detected"));
        let o = sinsim(&[
            "nav",
            "--imu",
            file.to_str().unwrap(),
            "--truth",
            truth.to_str().unwrap(),
            "--out",
            auto_dir.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{format}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(
            fs::read_to_string(auto_dir.join("errors.csv")).unwrap(),
            errors,
            "{format} detected"
        );
    }
    // --init instead of --truth: same start, same solution.
    let o_dir = dir.join("nav-init");
    sinsim_ok(&[
        "nav",
        "--imu",
        out.join("imu_ideal.csv").to_str().unwrap(),
        "--init",
        "34,101,100,0,100,0,0,0,0",
        "--out",
        o_dir.to_str().unwrap(),
    ]);
    let a = fs::read_to_string(o_dir.join("nav.csv")).unwrap();
    let b = fs::read_to_string(dir.join("nav-own/nav.csv")).unwrap();
    assert_eq!(a, b);
    // Bad input: exit 2, one line, naming what is wrong.
    for (args, expect) in [
        (
            vec!["--init", "34,101,100"],
            "--init: expected 9 comma-separated numbers",
        ),
        (
            vec!["--init", "34,101,abc,0,0,0,0,0,0"],
            "`abc` (field 3, h_m) is not a finite number",
        ),
        (
            vec!["--init", "95,101,100,0,0,0,0,0,0"],
            "latitude 95° out of range",
        ),
    ] {
        let imu = out.join("imu_ideal.csv");
        let mut v = vec!["nav", "--imu", imu.to_str().unwrap()];
        v.extend(args);
        let o = sinsim(&v);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(expect), "{err}");
        assert_eq!(err.lines().count(), 1);
    }
    let broken = dir.join("broken.txt");
    fs::write(
        &broken,
        "1 2 3 4 5 6 0.01\n1 2 3 4 5 6 0.02\n1 2 3 x 5 6 0.03\n",
    )
    .unwrap();
    let o = sinsim(&[
        "nav",
        "--imu",
        broken.to_str().unwrap(),
        "--format",
        "psins",
        "--init",
        "34,101,100,0,0,0,0,0,0",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("broken.txt:3:"), "{err}");
    assert!(!err.contains("panicked"));
    fs::remove_dir_all(&dir).unwrap();
}

/// The real MEMS data with its FOG-INS reference (skipped when ../shared/data is absent): removing the
/// biases given with the data cuts the 30 s horizontal error by nearly an order of magnitude.
#[test]
fn nav_on_the_real_mems_data() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/psins-fog-mems");
    if !data.exists() {
        skipped(&format!("{} not present", data.display()));
        return;
    }
    let dir = tmp("mems");
    let run = |extra: &[&str]| -> serde_json::Value {
        let out = dir.join(format!("out{}", extra.len()));
        let imu = data.join("fog_mems_mimu.csv");
        let truth = data.join("fog_mems_fogavp.csv");
        let mut args = vec![
            "nav",
            "--imu",
            imu.to_str().unwrap(),
            "--truth",
            truth.to_str().unwrap(),
            "--times",
            "10,30",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = sinsim(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        summary_json(&out)
    };
    let raw = run(&[]);
    let fixed = run(&[
        "--gyro-bias=-1.03577e-3,7.7050e-4,4.0954e-4",
        "--accel-bias=0.0283322,-0.0709492,-0.0460319",
    ]);
    let h =
        |j: &serde_json::Value, i: usize| j["at_times"][i]["pos_horizontal_m"].as_f64().unwrap();
    // Measured (docs/real-data.md): raw 2.80 m and 47.2 m; biases removed 0.58 m and 5.75 m.
    assert!(
        h(&fixed, 0) < 1.0 && h(&fixed, 1) < 10.0,
        "{} {}",
        h(&fixed, 0),
        h(&fixed, 1)
    );
    assert!(h(&raw, 1) > 5.0 * h(&fixed, 1));
    fs::remove_dir_all(&dir).unwrap();
}

/// A car driving north at 15 m/s for `seconds` at 500 Hz with an ideal IMU: its `imu_ideal.csv` and
/// `truth.csv`.
fn ideal_car(dir: &Path, seconds: f64) -> (PathBuf, PathBuf) {
    let text = format!(
        "name = \"car\"\n[initial]\nlat_deg = 34.0\nlon_deg = 108.0\nheight_m = 400.0\nspeed_mps = 15.0\n\
         [imu]\nrate_hz = 500.0\n[output]\nfiles = [\"truth\", \"imu_ideal\"]\n\
         [[segment]]\nkind = \"turn\"\ndirection = \"left\"\nangle_deg = 90\nduration_s = 20\nroll_s = 2\n\
         [[segment]]\nkind = \"uniform\"\nduration_s = {}\n",
        seconds - 24.0
    );
    let path = write(dir, &text);
    let out = dir.join("run");
    sinsim_ok(&["run", &path, "--no-plots", "--out", out.to_str().unwrap()]);
    (out.join("imu_ideal.csv"), out.join("truth.csv"))
}

/// `sinsim nav` streams its IMU file and its reference: the peak memory of a run on ten times the data
/// (`summary.json` `peak_rss_bytes`, Linux `VmHWM`) stays within 4 MB of the shorter run's, and both end on
/// the truth (ideal data: the navigator's own error, well under a millimetre per minute here). The format
/// is detected: no `--format`.
#[test]
fn nav_streams_in_bounded_memory_and_ends_on_the_truth() {
    let mut peaks = Vec::new();
    for seconds in [60.0, 600.0] {
        let dir = tmp(&format!("navmem-{seconds}"));
        let (imu, truth) = ideal_car(&dir, seconds);
        let out = dir.join("nav");
        sinsim_ok(&[
            "nav",
            "--imu",
            imu.to_str().unwrap(),
            "--init",
            "34,108,400,0,15,0,0,0,0",
            "--truth",
            truth.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let summary: serde_json::Value = summary_json(&out);
        assert_eq!(summary["format"], "csv");
        assert_eq!(summary["updates"], (seconds * 250.0).round() as u64);
        let last = summary["at_times"]
            .as_array()
            .unwrap()
            .last()
            .unwrap()
            .clone();
        assert!(
            (last["t_s"].as_f64().unwrap() - seconds).abs() < 1e-9,
            "{last}"
        );
        assert!(last["pos_horizontal_m"].as_f64().unwrap() < 1e-3, "{last}");
        let nav_rows = fs::read_to_string(out.join("nav.csv"))
            .unwrap()
            .lines()
            .count();
        assert_eq!(nav_rows, 2 + (seconds * 250.0) as usize);
        if let Some(p) = summary["peak_rss_bytes"].as_u64() {
            peaks.push(p);
        }
        fs::remove_dir_all(&dir).unwrap();
    }
    if let [short, long] = peaks[..] {
        assert!(
            long < short + 4 * 1024 * 1024,
            "peak RSS grew with the input: {short} B for 60 s, {long} B for 600 s"
        );
    }
}

/// A PSINS count log carries its initial state and interval in its header: `sinsim nav` needs neither
/// `--format` nor `--init`, starts at the header's position and time, and `--format psins` (which meant the
/// log in `imu` and `allan` before) reads it as `psins-log` with a note.
#[test]
fn nav_takes_a_psins_log_without_format_or_init() {
    let dir = tmp("navlog");
    // At rest, level, facing north at 34°N: the counts of the gyro Up channel carry the Earth rate's Up
    // part ω_ie·sin φ·Δt and the accelerometer Up channel g·Δt (PSINS units: 0.01 arcsec, 1 µg·s).
    let dt = 0.01;
    let lat: f64 = 34.0;
    let up = 7.292115e-5 * lat.to_radians().sin() * dt / (0.01 * std::f64::consts::PI / 648_000.0);
    let north =
        7.292115e-5 * lat.to_radians().cos() * dt / (0.01 * std::f64::consts::PI / 648_000.0);
    let f = 9.7966 * dt / (1e-6 * 9.7803267715);
    let mut log =
        "% synthetic\n0 0 0 0 0 0\n34 108 400 100 10 9.7966\n0.01 0.01 0.01 1 1 1\n".to_string();
    for _ in 0..1000 {
        log += &format!("0 {} {} 0 0 {}\n", north.round(), up.round(), f.round());
    }
    let file = dir.join("static.imu");
    fs::write(&file, log).unwrap();
    let out = dir.join("nav");
    sinsim_ok(&[
        "nav",
        "--imu",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let summary: serde_json::Value = summary_json(&out);
    assert_eq!(summary["format"], "psins-log");
    assert_eq!(summary["start_s"], 100.0);
    assert!((summary["end_s"].as_f64().unwrap() - 110.0).abs() < 1e-9);
    let first = rows(&out.join("nav.csv")).swap_remove(0);
    assert_eq!(&first[..4], &[100.0, 34.0, 108.0, 400.0]);
    let o = sinsim_ok(&[
        "nav",
        "--imu",
        file.to_str().unwrap(),
        "--format",
        "psins",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("read as `--format psins-log`"));
    // An unknown format names the allowed ones.
    let o = sinsim(&["nav", "--imu", file.to_str().unwrap(), "--format", "hdf5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("allowed: csv, psins, psins-log, kfgins"));
    fs::remove_dir_all(&dir).unwrap();
}

/// The real laser-gyro log (when the data set is present): no `--format`, no `--init`.
#[test]
fn nav_runs_the_real_laser_gyro_log_from_its_header() {
    let log = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/psins-lasergyro/lasergyro.imu");
    if !log.is_file() {
        skipped(&format!("{} is absent", log.display()));
        return;
    }
    let dir = tmp("lasergyro");
    let out = dir.join("nav");
    sinsim_ok(&[
        "nav",
        "--imu",
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let summary: serde_json::Value = summary_json(&out);
    assert_eq!(summary["format"], "psins-log");
    // 184 718 samples at 100 Hz: 92 359 updates of two.
    assert_eq!(summary["updates"], 92_359);
    fs::remove_dir_all(&dir).unwrap();
}

/// Samples that do not fill a last update are navigated as a shorter one (and said so), not dropped:
/// 7 s at 500 Hz with 3 sub-samples leaves one sample over. `--variant` selects one-plus-previous, which
/// needs one sub-sample.
#[test]
fn nav_navigates_the_last_samples_and_takes_the_variant() {
    let dir = tmp("navlast");
    let (imu, truth) = ideal_car(&dir, 24.002);
    let out = dir.join("nav");
    let o = sinsim_ok(&[
        "nav",
        "--imu",
        imu.to_str().unwrap(),
        "--truth",
        truth.to_str().unwrap(),
        "--subsamples",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    // 24.002 s at 500 Hz: 12 001 samples = 4 000 updates of 3 and one of 1.
    let summary = summary_json(&out);
    assert_eq!(summary["updates"], 4001);
    assert_eq!(summary["last_update_subsamples"], 1);
    assert!((summary["end_s"].as_f64().unwrap() - 24.002).abs() < 1e-9);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("4001 updates of 3 sub-samples (multi), the last of 1 sub-sample"),
        "{stdout}"
    );
    let last = summary["at_times"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .clone();
    assert!(
        (last["t_s"].as_f64().unwrap() - 24.002).abs() < 1e-9,
        "{last}"
    );
    assert!(last["pos_horizontal_m"].as_f64().unwrap() < 1e-4, "{last}");
    // One-plus-previous with one sub-sample closes too; with two it is refused.
    sinsim_ok(&[
        "nav",
        "--imu",
        imu.to_str().unwrap(),
        "--truth",
        truth.to_str().unwrap(),
        "--subsamples",
        "1",
        "--variant",
        "one-plus-previous",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(summary_json(&out)["variant"], "one-plus-previous");
    let o = sinsim(&[
        "nav",
        "--imu",
        imu.to_str().unwrap(),
        "--variant",
        "one-plus-previous",
        "--init",
        "34,108,400,0,15,0,0,0,0",
        "--out",
        dir.join("refused").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("needs --subsamples 1 (it is 2)"));
    assert!(!dir.join("refused").exists());
    fs::remove_dir_all(&dir).unwrap();
}
