//! The `sinsim` command as a user runs it: outputs, and bad input giving exit code 2 with one clear message.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sinsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sinsim"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run sinsim")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinsim-cli-test-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

const BASE: &str = r#"name = "t"
[initial]
lat_deg = 34.0
lon_deg = 101.0
height_m = 100.0
speed_mps = 100.0
[imu]
rate_hz = 100.0
[[segment]]
kind = "uniform"
duration_s = 2.0
[[segment]]
kind = "turn"
direction = "left"
angle_deg = 30.0
duration_s = 3.0
roll_s = 1.0
"#;

fn write(dir: &Path, text: &str) -> String {
    let p = dir.join("s.toml");
    fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// Runs a bad scenario and checks: exit code 2, one line on stderr naming the file and `expect`, no panic,
/// and no output directory created.
fn bad(name: &str, text: &str, expect: &[&str]) {
    let dir = tmp(name);
    let path = write(&dir, text);
    let out_dir = dir.join("out");
    let o = sinsim(&["run", &path, "--out", out_dir.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{name}: {err}");
    assert_eq!(err.lines().count(), 1, "{name}: one line expected: {err}");
    assert!(err.starts_with(&format!("error: {path}")), "{name}: {err}");
    for e in expect {
        assert!(err.contains(e), "{name}: `{e}` not in: {err}");
    }
    assert!(!err.contains("panicked"), "{name}: {err}");
    assert!(!out_dir.exists(), "{name}: output directory left behind");
    // `check` reports the same.
    let c = sinsim(&["check", &path]);
    assert_eq!(c.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&c.stderr), err);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_inputs_exit_2_with_location_and_rule() {
    bad(
        "kind",
        &BASE.replace("\"uniform\"", "\"hover\""),
        &[
            ":9: segment 1",
            "unknown kind `hover`",
            "uniform, accelerate",
        ],
    );
    bad(
        "key",
        &BASE.replace("roll_s = 1.0", "roll_s = 1.0\nbank_deg = 20"),
        &[":18:1:", "unknown field `bank_deg`", "expected one of"],
    );
    bad(
        "missing",
        &BASE.replace("angle_deg = 30.0\n", ""),
        &[":12: segment 2", "needs `angle_deg`"],
    );
    bad(
        "type",
        &BASE.replace("duration_s = 3.0", "duration_s = \"3\""),
        &[":16:", "invalid type: string \"3\", expected f64"],
    );
    bad(
        "negative",
        &BASE.replace("duration_s = 2.0", "duration_s = -2.0"),
        &[
            "segment 1",
            "`duration_s` = -2 is out of range; allowed: duration_s > 0",
        ],
    );
    bad(
        "zero",
        &BASE.replace("duration_s = 2.0", "duration_s = 0"),
        &["segment 1", "duration_s > 0"],
    );
    bad(
        "bank",
        // 100° in 3 s at 100 m/s: tan γ = 100 · 0.5818 / 9.796 → γ = 80.45°.
        &BASE.replace(
            "angle_deg = 30.0\nduration_s = 3.0",
            "angle_deg = 100.0\nduration_s = 3.0",
        ),
        &[":12: segment 2", "(turn) needs a bank of 80.4", "below 80°"],
    );
    bad(
        "lat",
        &BASE.replace("lat_deg = 34.0", "lat_deg = -90.0"),
        &[":2:", "-90 < lat_deg < 90"],
    );
    bad(
        "nonfinite",
        &BASE.replace("height_m = 100.0", "height_m = inf"),
        &["`height_m` = inf is not a finite number"],
    );
    bad(
        "nan",
        &BASE.replace("angle_deg = 30.0", "angle_deg = nan"),
        &["segment 2", "`angle_deg` = NaN is not a finite number"],
    );
    bad(
        "static-moving",
        &BASE.replace("\"uniform\"", "\"static\""),
        &[
            "segment 1",
            "(static) needs the vehicle at rest",
            "100 m/s",
            "decelerate",
        ],
    );
    bad(
        "below-zero",
        &BASE.replace(
            "kind = \"uniform\"\nduration_s = 2.0",
            "kind = \"decelerate\"\naccel_mps2 = 10\nduration_s = 11",
        ),
        &[
            "segment 1",
            "would slow below zero",
            "longest allowed duration_s is 10 s",
        ],
    );
    bad(
        "climb-at-rest",
        &BASE
            .replace("speed_mps = 100.0", "speed_mps = 0.0")
            .replace(
                "kind = \"uniform\"\nduration_s = 2.0",
                "kind = \"climb\"\nangle_deg = 5\npitch_s = 1\nduration_s = 2",
            ),
        &["segment 1", "(climb) needs speed > 0"],
    );
    bad(
        "too-low",
        &BASE.replace(
            "kind = \"uniform\"\nduration_s = 2.0",
            "kind = \"dive\"\nangle_deg = 60\npitch_s = 5\nduration_s = 200",
        ),
        &[
            "segment 1",
            "(dive) would take the height to -",
            "allowed: -10000 to 100000 m",
        ],
    );
    bad(
        "roll-rate",
        &BASE.replace("roll_s = 1.0", "roll_s = 1e-9"),
        &[
            "segment 2",
            "(turn) needs a roll rate of",
            "allowed: at most 5730 °/s",
        ],
    );
    bad(
        "too-fast",
        &BASE.replace("speed_mps = 100.0", "speed_mps = 1e5"),
        &[":2:", "0 <= speed_mps <= 10000"],
    );
    bad(
        "no-segments",
        "[initial]\nlat_deg = 1\nlon_deg = 2\n",
        &["no [[segment]]"],
    );
    bad("syntax", "[initial\nlat_deg = 1\n", &[":1:", "invalid"]);
}

#[test]
fn missing_file_and_bad_flags_exit_2() {
    let o = sinsim(&["run", "/nonexistent/x.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/x.toml: cannot read"));
    let o = sinsim(&["run", "--frobnicate"]);
    assert_eq!(o.status.code(), Some(2));
    let o = sinsim(&["example", "nope"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn run_writes_truth_imu_and_summary() {
    let dir = tmp("run");
    let path = write(&dir, BASE);
    let out = dir.join("out");
    let o = sinsim(&["run", &path, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let truth = fs::read_to_string(out.join("truth.csv")).unwrap();
    let imu = fs::read_to_string(out.join("imu_ideal.csv")).unwrap();
    let mut t = truth.lines();
    assert_eq!(
        t.next().unwrap(),
        "t_s,lat_deg,lon_deg,h_m,vE_mps,vN_mps,vU_mps,pitch_deg,roll_deg,yaw_deg"
    );
    assert_eq!(
        t.next().unwrap(),
        "0.0,34.0,101.0,100.0,0.0,100.0,0.0,0.0,0.0,0.0"
    );
    // 2 + 3 + 2·1 = 7 s at 100 Hz: 700 intervals, 701 truth rows.
    assert_eq!(truth.lines().count(), 1 + 701);
    let mut i = imu.lines();
    assert_eq!(
        i.next().unwrap(),
        "t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps"
    );
    assert!(i.next().unwrap().starts_with("0.01,"));
    assert_eq!(imu.lines().count(), 1 + 700);
    // Full precision: every value reads back; the last row is at 7 s, yaw +30° (left turn).
    let last: Vec<f64> = truth
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((last[0] - 7.0).abs() < 1e-12);
    assert!((last[9] - 30.0).abs() < 1e-9);
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["samples"], 700);
    assert_eq!(summary["segments"], 2);
    assert_eq!(summary["imu_rate_hz"], 100.0);
    assert_eq!(summary["duration_s"], 7.0);
    // Distance at constant 100 m/s over 7 s.
    assert!((summary["distance_m"].as_f64().unwrap() - 700.0).abs() < 1e-9);
    assert!(fs::read_dir(&out).unwrap().all(|e| !e
        .unwrap()
        .file_name()
        .to_string_lossy()
        .starts_with(".partial.")));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn failure_mid_run_leaves_nothing_half_written() {
    // Flying north from 89.98°: the pole is reached mid-run (runtime error, after files were started).
    let dir = tmp("pole");
    let path = write(
        &dir,
        "[initial]\nlat_deg = 89.98\nlon_deg = 0\nspeed_mps = 300\n[[segment]]\nkind = \"uniform\"\nduration_s = 60\n",
    );
    let out = dir.join("out");
    let o = sinsim(&["run", &path, "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("reaches latitude 89.99"), "{err}");
    assert!(!out.exists(), "output directory left behind");
    // An existing directory keeps its earlier files and gets no partial ones.
    fs::create_dir_all(&out).unwrap();
    fs::write(out.join("truth.csv"), "old").unwrap();
    let o = sinsim(&["run", &path, "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(fs::read_to_string(out.join("truth.csv")).unwrap(), "old");
    assert_eq!(fs::read_dir(&out).unwrap().count(), 1);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn default_run_is_the_paper_scenario_and_examples_check() {
    let dir = tmp("paper");
    let out = dir.join("out");
    let o = sinsim(&["run", "--out", out.to_str().unwrap()]);
    assert!(o.status.success());
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["segments"], 86);
    assert_eq!(summary["samples"], 156_000);
    assert_eq!(summary["duration_s"], 780.0);
    assert_eq!(summary["initial"]["lat_deg"], 34.0);
    fs::remove_dir_all(&dir).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    for e in fs::read_dir(root).unwrap() {
        let p = e.unwrap().path();
        let o = sinsim(&["check", p.to_str().unwrap()]);
        assert!(
            o.status.success(),
            "{}: {}",
            p.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(String::from_utf8_lossy(&o.stdout).ends_with("ok\n"));
    }
}

#[test]
fn imu_error_keys_through_the_cli() {
    let with_imu =
        |extra: &str| BASE.replace("rate_hz = 100.0", &format!("rate_hz = 100.0\n{extra}"));
    bad(
        "preset",
        &with_imu("preset = \"military\""),
        &[
            ":9:",
            "unknown IMU preset `military`",
            "ideal, consumer, industrial, tactical, navigation, paper",
        ],
    );
    bad(
        "sigma",
        &with_imu("[imu.gyro]\narw_dpsh = -0.1"),
        &[
            ":10:",
            "[imu.gyro] `arw_dpsh` = -0.1 is out of range; allowed: >= 0",
        ],
    );
    bad(
        "tau",
        &with_imu("[imu.accel]\nbias_instability_ug = 50\ncorrelation_s = -5"),
        &["[imu.accel] `correlation_s` = -5 is out of range; allowed: > 0 seconds"],
    );
    bad(
        "two-keys",
        &with_imu("[imu.accel]\nvrw_ug_psqrthz = 50\nvrw_mps_psqrth = 0.03"),
        &["`vrw_mps_psqrth` and `vrw_ug_psqrthz` both give the white noise"],
    );
    bad(
        "length",
        &with_imu("[imu.gyro]\nmisalign_arcsec = [1, 2, 3]"),
        &["[imu.gyro] `misalign_arcsec` has 3 values; allowed: a number or an array of 6 numbers"],
    );
}

fn read(p: &Path) -> Vec<u8> {
    fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn noise_is_reproducible_and_imu_command_matches_run() {
    let dir = tmp("noise");
    let text = BASE.replace(
        "rate_hz = 100.0",
        "rate_hz = 100.0\npreset = \"tactical\"\n[imu.gyro]\nbias_dph = 2\n[imu.accel]\nlsb_mps = 1e-4",
    );
    let path = write(&dir, &text);
    let run = |name: &str, extra: &[&str], threads: &str| {
        let out = dir.join(name);
        let mut args = vec!["run", path.as_str(), "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = Command::new(env!("CARGO_BIN_EXE_sinsim"))
            .args(&args)
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let a = run("a", &[], "1");
    let b = run("b", &[], "2");
    let c = run("c", &["--seed", "99"], "1");
    assert_eq!(read(&a.join("imu.csv")), read(&b.join("imu.csv")));
    assert_ne!(read(&a.join("imu.csv")), read(&c.join("imu.csv")));
    assert_ne!(read(&a.join("imu.csv")), read(&a.join("imu_ideal.csv")));
    assert_eq!(
        read(&a.join("imu_ideal.csv")),
        read(&c.join("imu_ideal.csv"))
    );
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(a.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["imu_errors"]["preset"], "tactical");
    assert_eq!(summary["imu_errors"]["seed"], 0);

    // `sinsim imu` on the ideal file reproduces run's imu.csv byte for byte.
    let again = dir.join("again.csv");
    let o = sinsim(&[
        "imu",
        a.join("imu_ideal.csv").to_str().unwrap(),
        "--scenario",
        &path,
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(read(&again), read(&a.join("imu.csv")));
    // Quantized accelerometer output: every dv is a whole number of 1e-4 m/s.
    let imu = fs::read_to_string(a.join("imu.csv")).unwrap();
    for line in imu.lines().skip(1) {
        for f in line.split(',').skip(4) {
            let q: f64 = f.parse::<f64>().unwrap() / 1e-4;
            assert!((q - q.round()).abs() < 1e-6, "{f}");
        }
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn allan_of_a_simulated_static_hour_recovers_the_data_sheet_noise() {
    // Tactical preset (STIM300): ARW 0.15 °/√h, VRW 0.07 m/s/√h, bias instability 0.5 °/h.
    let dir = tmp("allan");
    let path = write(
        &dir,
        "[initial]\nlat_deg = 34\nlon_deg = 108\n[imu]\nrate_hz = 100\npreset = \"tactical\"\n\
         [[segment]]\nkind = \"static\"\nduration_s = 3600\n",
    );
    let out = dir.join("out");
    assert!(sinsim(&["run", &path, "--out", out.to_str().unwrap()])
        .status
        .success());
    let al = dir.join("allan");
    let o = sinsim(&[
        "allan",
        out.join("imu.csv").to_str().unwrap(),
        "--out",
        al.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(al.join("allan.json")).unwrap()).unwrap();
    for c in ["gyro_x", "gyro_y", "gyro_z"] {
        let arw = j["channels"][c]["random_walk_of_increments"]
            .as_f64()
            .unwrap();
        assert!((arw / 0.15 - 1.0).abs() < 0.05, "{c} ARW {arw}");
    }
    for c in ["accel_x", "accel_y", "accel_z"] {
        let vrw = j["channels"][c]["random_walk_of_increments"]
            .as_f64()
            .unwrap();
        assert!((vrw / 0.07 - 1.0).abs() < 0.05, "{c} VRW {vrw}");
    }
    let png = read(&al.join("allan.png"));
    assert_eq!(&png[1..4], b"PNG");
    assert!(fs::read_to_string(al.join("allan.csv"))
        .unwrap()
        .starts_with("tau_s,gyro_x_radps"));
    fs::remove_dir_all(&dir).unwrap();
}

/// The real data sets (skipped when ../shared/data is absent).
#[test]
fn allan_reads_the_real_data_sets() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data");
    let rlg = data.join("psins-lasergyro/lasergyro.imu");
    let mems = data.join("psins-fog-mems/fog_mems_mimu.csv");
    if !rlg.exists() || !mems.exists() {
        eprintln!("skipped: {} not present", data.display());
        return;
    }
    let dir = tmp("real");
    for (name, file) in [("rlg", &rlg), ("mems", &mems)] {
        let out = dir.join(name);
        let o = sinsim(&[
            "allan",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(out.join("allan.json")).unwrap()).unwrap();
        assert_eq!(j["channels"].as_object().unwrap().len(), 6);
    }
    let j: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("rlg/allan.json")).unwrap()).unwrap();
    // 1847 s at 100 Hz; the vertical ring-laser gyro is the quiet one: σ(1 s) of a few °/h.
    assert_eq!(j["samples"], 184_718);
    let z1 = j["channels"]["gyro_z"]["adev_at_1s"].as_f64().unwrap();
    assert!(z1 > 1.0 && z1 < 30.0, "gyro_z σ(1 s) = {z1} °/h");
    fs::remove_dir_all(&dir).unwrap();
}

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
        &["unknown field `sub_samples`"],
    );
    bad(
        "times",
        &with("[output]\ntimes_s = [1, -5]\n"),
        &["[output] `times_s` holds -5; allowed: finite times >= 0 s"],
    );
    bad(
        "initial-error",
        &with("[nav.initial_error]\nvelocity_mps = [0.1, 0.2]\n"),
        &["invalid length 2, expected an array of length 3"],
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
    let ideal = fs::read_to_string(out.join("imu_ideal.csv")).unwrap();
    let rows: Vec<Vec<f64>> = ideal
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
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
    }
    // --init instead of --truth: same start, same solution.
    let o_dir = dir.join("nav-init");
    let o = sinsim(&[
        "nav",
        "--imu",
        out.join("imu_ideal.csv").to_str().unwrap(),
        "--init",
        "34,101,100,0,100,0,0,0,0",
        "--out",
        o_dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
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
        eprintln!("skipped: {} not present", data.display());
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
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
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

/// `[output] decimate` thins the stored series; the IMU files become exact increment files at the lower
/// rate (sums of the full-rate increments), and the statistics (`final`, `at_times`) are those of the
/// full-rate run, bit for bit.
#[test]
fn decimated_output_keeps_full_rate_statistics() {
    let dir = tmp("decimate");
    let text = BASE.replace("rate_hz = 100.0", "rate_hz = 100.0\npreset = \"tactical\"");
    let full = write(&dir, &text);
    let out_full = dir.join("full");
    assert!(sinsim(&[
        "run",
        &full,
        "--no-plots",
        "--out",
        out_full.to_str().unwrap()
    ])
    .status
    .success());
    let dec_path = dir.join("dec.toml");
    fs::write(
        &dec_path,
        format!("{text}[output]\ndecimate = 10\nfiles = [\"imu_ideal\", \"errors\"]\n"),
    )
    .unwrap();
    let out_dec = dir.join("dec");
    let o = sinsim(&[
        "run",
        dec_path.to_str().unwrap(),
        "--no-plots",
        "--out",
        out_dec.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!out_dec.join("truth.csv").exists() && !out_dec.join("imu.csv").exists());
    let parse = |p: &Path| -> Vec<Vec<f64>> {
        fs::read_to_string(p)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect()
    };
    let (f, d) = (
        parse(&out_full.join("imu_ideal.csv")),
        parse(&out_dec.join("imu_ideal.csv")),
    );
    assert_eq!(d.len(), f.len() / 10);
    for (k, row) in d.iter().enumerate() {
        assert_eq!(row[0], f[10 * k + 9][0]);
        for c in 1..7 {
            let sum: f64 = f[10 * k..10 * k + 10].iter().map(|r| r[c]).sum();
            assert!(
                (row[c] - sum).abs() <= 1e-15 * sum.abs().max(1e-3),
                "{} vs {sum}",
                row[c]
            );
        }
    }
    // errors.csv: the initial row and every 10th of the 350 updates.
    assert_eq!(parse(&out_dec.join("errors.csv")).len(), 1 + 35);
    let js = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&fs::read_to_string(p.join("summary.json")).unwrap()).unwrap()
    };
    assert_eq!(js(&out_full)["final"], js(&out_dec)["final"]);
    assert_eq!(js(&out_full)["at_times"], js(&out_dec)["at_times"]);
    bad(
        "decimate0",
        &format!("{BASE}[output]\ndecimate = 0\n"),
        &["[output] `decimate` = 0 is out of range"],
    );
    bad(
        "both",
        &format!("{BASE}[output]\ndecimate = 2\nrate_hz = 10\n"),
        &["`decimate` and `rate_hz` both thin the stored series"],
    );
    bad(
        "files",
        &format!("{BASE}[output]\nfiles = [\"truth\", \"gps\"]\n"),
        &["[output] `files` names `gps`; allowed: truth, imu_ideal, imu, nav, errors"],
    );
    fs::remove_dir_all(&dir).unwrap();
}

/// `sinsim coning --json`: the measured drift against ρ_N·α²·Ω·(ΩT)^{2N} (docs/conventions.md) within 5 %.
#[test]
fn coning_command_reports_drift_and_theory() {
    for n in ["1", "2", "3"] {
        let rate = match n {
            "1" => "200",
            "2" => "200",
            _ => "300",
        };
        let freq = match n {
            "1" => "5",
            "2" => "10",
            _ => "20",
        };
        let o = sinsim(&[
            "coning",
            "--half-angle-deg",
            "2",
            "--freq-hz",
            freq,
            "--rate-hz",
            rate,
            "--subsamples",
            n,
            "--duration-s",
            "20",
            "--json",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let m = j["measured_drift_radps"].as_f64().unwrap();
        let t = j["theory_drift_radps"].as_f64().unwrap();
        assert!((-m / t - 1.0).abs() < 0.05, "N = {n}: {m} vs {t}");
        assert!(j["true_coning_rate_radps"].as_f64().unwrap() > 0.0);
    }
    let o = sinsim(&[
        "coning",
        "--half-angle-deg=-1",
        "--freq-hz",
        "10",
        "--rate-hz",
        "200",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--half-angle-deg -1: allowed > 0"));
}

/// `sinsim sculling --json`: N = 1 and 2 within 5 % of ρ_N·A·B·(ΩT)^{2N}.
#[test]
fn sculling_command_reports_drift_and_theory() {
    for (n, freq) in [("1", "5"), ("2", "10")] {
        let o = sinsim(&[
            "sculling",
            "--half-angle-deg",
            "2",
            "--freq-hz",
            freq,
            "--rate-hz",
            "200",
            "--subsamples",
            n,
            "--json",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let m = j["measured_drift_mps2"].as_f64().unwrap();
        let t = j["theory_drift_mps2"].as_f64().unwrap();
        assert!((-m / t - 1.0).abs() < 0.05, "N = {n}: {m} vs {t}");
    }
}

/// `sinsim montecarlo`: statistics files, and the same bytes on 1 and 2 threads.
#[test]
fn montecarlo_is_thread_independent() {
    let dir = tmp("mc");
    let path = write(
        &dir,
        &BASE.replace("rate_hz = 100.0", "rate_hz = 100.0\npreset = \"tactical\""),
    );
    let run = |threads: &str| {
        let out = dir.join(format!("mc{threads}"));
        let o = Command::new(env!("CARGO_BIN_EXE_sinsim"))
            .args([
                "montecarlo",
                &path,
                "--runs",
                "10",
                "--no-plots",
                "--out",
                out.to_str().unwrap(),
            ])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let (a, b) = (run("1"), run("2"));
    assert_eq!(read(&a.join("mc_stats.csv")), read(&b.join("mc_stats.csv")));
    let csv = fs::read_to_string(a.join("mc_stats.csv")).unwrap();
    assert!(csv.starts_with("t_s,att_pitch_deg_mean,att_pitch_deg_std,"));
    // 7 s at 1 Hz statistics: t = 0 … 7.
    assert_eq!(csv.lines().count(), 1 + 8);
    let j: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(a.join("mc_summary.json")).unwrap()).unwrap();
    assert_eq!(j["runs"], 10);
    assert!(
        j["at_times"][1]["pos_horizontal_m"]["std"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    let o = sinsim(&["montecarlo", &path, "--runs", "1"]);
    assert_eq!(o.status.code(), Some(2));
    fs::remove_dir_all(&dir).unwrap();
}

/// Reads a Parquet file of f64 columns into (column names, rows) with the parquet crate's own reader.
fn read_parquet(p: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::RowAccessor;
    let reader = SerializedFileReader::new(fs::File::open(p).unwrap()).unwrap();
    let names = reader
        .metadata()
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    let rows = reader
        .get_row_iter(None)
        .unwrap()
        .map(|r| {
            let r = r.unwrap();
            (0..r.len()).map(|i| r.get_double(i).unwrap()).collect()
        })
        .collect();
    (names, rows)
}

/// `[output] format = "parquet"` (and `--format parquet`) writes the same tables as CSV, value for value:
/// same column names, same row count (over more than one row group), bit-identical doubles. When Python
/// has pandas and pyarrow (CI installs them), pandas' own reader must agree too: that is the promise
/// that numpy/pandas/MATLAB read the files without custom code.
#[test]
fn parquet_output_equals_csv_bit_for_bit() {
    let dir = tmp("parquet");
    // 345 s uniform, then the 3 s turn with 1 s roll-in and roll-out: 350 s at 100 Hz, 35 001 truth rows,
    // more than one row group of 32 768.
    let text = BASE
        .replace("rate_hz = 100.0", "rate_hz = 100.0\npreset = \"tactical\"")
        .replace("duration_s = 2.0", "duration_s = 345.0");
    let scen = write(&dir, &text);
    let csv = dir.join("csv");
    let pq = dir.join("pq");
    for (out, extra) in [(&csv, None), (&pq, Some("parquet"))] {
        let mut args = vec!["run", &scen, "--no-plots", "--out", out.to_str().unwrap()];
        if let Some(f) = extra {
            args.extend(["--format", f]);
        }
        let o = sinsim(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for stem in ["truth", "imu_ideal", "imu", "nav", "errors"] {
        assert!(!pq.join(format!("{stem}.csv")).exists());
        let text = fs::read_to_string(csv.join(format!("{stem}.csv"))).unwrap();
        let mut lines = text.lines();
        let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        let (names, prows) = read_parquet(&pq.join(format!("{stem}.parquet")));
        assert_eq!(names, header, "{stem}");
        assert_eq!(prows.len(), rows.len(), "{stem}");
        for (a, b) in prows.iter().zip(&rows) {
            assert!(
                a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()),
                "{stem}: {a:?} vs {b:?}"
            );
        }
    }
    assert_eq!(read_parquet(&pq.join("truth.parquet")).1.len(), 35_001);
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(pq.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["files"][0], "truth.parquet");

    let have_pandas = Command::new("python3")
        .args(["-c", "import pandas, pyarrow"])
        .output()
        .is_ok_and(|o| o.status.success());
    if have_pandas {
        let check = format!(
            "import pandas as pd, sys\n\
             for s in ['truth', 'imu_ideal', 'imu', 'nav', 'errors']:\n\
             \x20   a = pd.read_parquet('{p}/' + s + '.parquet')\n\
             \x20   b = pd.read_csv('{c}/' + s + '.csv', engine='python')\n\
             \x20   assert list(a.columns) == list(b.columns), s\n\
             \x20   assert (a.dtypes == 'float64').all(), s\n\
             \x20   assert a.shape == b.shape and (a.values == b.values).all(), s\n",
            p = pq.display(),
            c = csv.display()
        );
        let o = Command::new("python3")
            .args(["-c", &check])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    } else {
        eprintln!("pandas/pyarrow not installed: skipping the pandas cross-check");
    }

    // The scenario key, and a bad format name.
    let by_key = dir.join("key");
    fs::write(
        dir.join("key.toml"),
        format!("{BASE}[output]\nformat = \"parquet\"\nfiles = [\"errors\"]\n"),
    )
    .unwrap();
    let o = sinsim(&[
        "run",
        dir.join("key.toml").to_str().unwrap(),
        "--no-plots",
        "--out",
        by_key.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // 7 s (2 s, then the 3 s turn with 1 s roll-in and roll-out) at 100 Hz, 2 sub-samples: 350 updates.
    assert_eq!(
        read_parquet(&by_key.join("errors.parquet")).1.len(),
        1 + 350
    );
    bad(
        "format",
        &format!("{BASE}[output]\nformat = \"hdf5\"\n"),
        &["[output] format `hdf5` is unknown; allowed: csv, parquet"],
    );
    fs::remove_dir_all(&dir).unwrap();
}

/// An hour at 200 Hz (720 000 samples, tactical IMU, figures on, series kept at 1 Hz) uses no more memory
/// than six minutes of the same: the pipeline streams, and only the requested outputs are kept. Memory is
/// read as the process's peak RSS (`summary.json` `peak_rss_bytes`, Linux `VmHWM`), the stored rows are
/// counted; nothing is timed.
#[test]
fn an_hour_at_200_hz_runs_in_bounded_memory() {
    let dir = tmp("hour");
    let run = |seconds: f64| {
        let text = BASE
            .replace("rate_hz = 100.0", "rate_hz = 200.0\npreset = \"tactical\"")
            .replace(
                "duration_s = 2.0",
                &format!("duration_s = {}", seconds - 5.0),
            )
            + "[output]\nrate_hz = 1\n";
        let p = dir.join(format!("{seconds}.toml"));
        fs::write(&p, text).unwrap();
        let out = dir.join(format!("out{seconds}"));
        let o = sinsim(&["run", p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let summary: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(summary["samples"], (seconds * 200.0).round() as u64);
        let rows = fs::read_to_string(out.join("errors.csv"))
            .unwrap()
            .lines()
            .count()
            - 1;
        // The initial row and one per second.
        assert_eq!(rows, 1 + seconds as usize, "{seconds} s");
        summary["peak_rss_bytes"].as_u64()
    };
    // Wall clocks and the figures' fixed point budgets make the short run's peak a fair baseline.
    let (short, long) = (run(360.0), run(3600.0));
    match (short, long) {
        (Some(short), Some(long)) => {
            assert!(long < 100 << 20, "peak RSS {long} bytes for one hour");
            assert!(
                long < short + (4 << 20),
                "an hour took {long} bytes at peak, six minutes {short}: memory grows with the run"
            );
        }
        _ => eprintln!("peak RSS not reported on this system: only the stored rows were checked"),
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// `sinsim covariance`: the columns of `cov_stats.csv`, the Monte Carlo beside it, and bad flags. Its
/// numbers are checked against the Monte Carlo and the nonlinear simulation in the library's tests
/// (`crates/sinsim/tests/covariance.rs`); here the turn-on accelerometer bias alone must give the
/// closed form σ_vN(t) = σ_b·t for t ≪ the Schuler period (North accelerometer, level, heading north).
#[test]
fn covariance_command_writes_sigma_and_compares_with_monte_carlo() {
    let dir = tmp("cov");
    let text = "[initial]\nlat_deg = 30.0\nlon_deg = 10.0\n[imu]\nrate_hz = 50.0\n\
                [imu.accel]\nturn_on_bias_ug = [0, 100, 0]\n[nav]\nvertical = \"damped\"\n\
                [[segment]]\nkind = \"static\"\nduration_s = 20\n";
    let path = write(&dir, text);
    let out = dir.join("cov");
    let o = sinsim(&[
        "covariance",
        &path,
        "--runs",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("Monte Carlo σ / covariance σ"));
    assert!(out.join("cov.png").exists() && out.join("cov.svg").exists());
    let csv = fs::read_to_string(out.join("cov_stats.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &header[..3],
        ["t_s", "att_pitch_deg_mean", "att_pitch_deg_std"]
    );
    assert!(header.contains(&"pos_horizontal_rms_m") && header.contains(&"mc_pos_N_m_std"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 21);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let sigma_b = 100e-6 * 9.80665;
    let last = rows.last().unwrap();
    assert!((last[0] - 20.0).abs() < 1e-9);
    let ratio = last[col("vel_N_mps_std")] / (sigma_b * 20.0);
    assert!((ratio - 1.0).abs() < 1e-3, "σ_vN ratio {ratio}");
    // Position: σ_b·t²/2.
    let ratio = last[col("pos_N_m_std")] / (sigma_b * 200.0);
    assert!((ratio - 1.0).abs() < 2e-3, "σ_pN ratio {ratio}");
    assert!(last[col("mc_vel_N_mps_std")] > 0.5 * sigma_b * 20.0);
    for bad in [
        vec!["--runs", "1"],
        vec!["--step-s", "0"],
        vec!["--stat-rate-hz", "0"],
    ] {
        let mut args = vec!["covariance", &path];
        args.extend(bad.iter());
        let o = sinsim(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(bad[0]));
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// `sinsim validate`: the report and its figures are written, every section is there, the closed-form
/// checks pass in the report's own table (relative misfits small), and bad flags are refused.
#[test]
fn validate_writes_the_report() {
    let dir = tmp("validate");
    let out = dir.join("v");
    let o = sinsim(&[
        "validate",
        "--quick",
        "--runs",
        "16",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = fs::read_to_string(out.join("validation.md")).unwrap();
    for section in [
        "## 1. The navigation solution on exact data",
        "## 2. The attitude algorithm under classical coning",
        "## 3. The velocity algorithm under classical sculling",
        "## 4. Inertial error dynamics with closed forms",
        "## 5. Monte Carlo against the linear covariance analysis",
        "| `tactical` |",
        "Earth-rate coupling, Up gyro bias",
    ] {
        assert!(md.contains(section), "missing {section}");
    }
    assert!(!md.contains("NaN") && !md.contains("inf"));
    for f in ["closed_forms.png", "closed_forms.svg", "covariance.png"] {
        assert!(out.join("validation").join(f).exists(), "{f}");
    }
    // The Earth-rate row: relative misfit in the last column, below 1e-5.
    let row = md
        .lines()
        .find(|l| l.contains("Up gyro bias 0.01 °/h: δp_N"))
        .unwrap();
    let rel: f64 = row
        .trim_end_matches(" |")
        .rsplit("| ")
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(rel < 1e-5, "{row}");
    let o = sinsim(&["validate", "--runs", "1", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    fs::remove_dir_all(&dir).unwrap();
}
