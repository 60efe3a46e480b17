//! Real data as users bring it, made from a simulation whose truth is known: an IMU file in undocumented
//! axes, on a clock offset from the reference's, with samples missing; a reference at 2 Hz; GNSS fixes
//! on a third clock, from an antenna away from the IMU. Each test checks one thing the files do not
//! say against the value the simulation put in.

use super::*;

/// A ground vehicle that parks 20 s, pulls away, turns both ways with bank, climbs and dives: every
/// axis of rotation and specific force moves, so the axes and clocks are observable. An industrial
/// MEMS IMU at 200 Hz, fixes at 10 Hz (σ 0.3 m white) from an antenna 0.3 m right, 0.8 m behind and
/// 1.2 m above the IMU.
const VEHICLE: &str = r#"name = "user-files"
seed = 21
[initial]
lat_deg = 45.5
lon_deg = -73.4
height_m = 30.0
yaw_deg = 30.0
[motion]
smoothing_s = 0.5
[imu]
rate_hz = 200.0
preset = "industrial"
[gnss]
rate_hz = 10.0
position_sigma_m = 0.3
lever_arm_m = [0.3, -0.8, 1.2]
[fusion]
smoother = true
[[segment]]
kind = "static"
duration_s = 20.0
[[segment]]
kind = "accelerate"
accel_mps2 = 1.0
to_speed_mps = 8.0
[[segment]]
kind = "uniform"
duration_s = 10.0
[[segment]]
kind = "turn"
direction = "right"
angle_deg = 90.0
duration_s = 10.0
roll_s = 1.0
[[segment]]
kind = "climb"
angle_deg = 3.0
pitch_s = 2.0
duration_s = 8.0
[[segment]]
kind = "dive"
angle_deg = 3.0
pitch_s = 2.0
duration_s = 8.0
[[segment]]
kind = "turn"
direction = "left"
angle_deg = 120.0
duration_s = 12.0
roll_s = 1.0
[[segment]]
kind = "decelerate"
accel_mps2 = 1.0
to_speed_mps = 4.0
[[segment]]
kind = "uniform"
duration_s = 10.0
[[segment]]
kind = "turn"
direction = "right"
angle_deg = 60.0
duration_s = 8.0
roll_s = 1.0
[[segment]]
kind = "uniform"
duration_s = 20.0
"#;

/// The filter's settings for `fuse`: the vehicle's, with the stored rows at 10 Hz (the run itself keeps
/// every sample, as an IMU file has them).
fn model_text() -> String {
    format!("{VEHICLE}[output]\nrate_hz = 10.0\n")
}

/// The undocumented facts the users' files hide.
const AXES: &str = "left,down,backward"; // where the file's x, y, z point on the vehicle
const IMU_OFFSET_S: f64 = 2.345; // reference time = IMU file time + this
const GNSS_OFFSET_S: f64 = -0.8; // reference time = fix time + this

/// The simulation's files and the users' versions of them.
struct Files {
    dir: PathBuf,
    /// `sinsim run`'s output: imu.csv, gnss.csv, truth.csv (200 Hz).
    run: PathBuf,
    /// The IMU file in the hidden axes, on its clock, every 50th sample missing from 60 s on.
    imu: PathBuf,
    /// The reference: truth.csv at 2 Hz.
    reference: PathBuf,
    /// The fixes on their clock.
    gnss: PathBuf,
}

fn csv_rows(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn write_rows(path: &Path, header: &str, rows: &[Vec<f64>]) {
    let mut s = format!("{header}\n");
    for r in rows {
        s += &r
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(",");
        s.push('\n');
    }
    fs::write(path, s).unwrap();
}

/// The signed permutation of `AXES`: the file's component i is the body's component `src[i]` times
/// `sign[i]` (the inverse of "file x points left": x_file = −x_body).
fn hidden_axes() -> ([usize; 3], [f64; 3]) {
    let mut src = [0; 3];
    let mut sign = [0.0; 3];
    for (i, w) in AXES.split(',').enumerate() {
        let (a, s) = match w {
            "right" => (0, 1.0),
            "left" => (0, -1.0),
            "forward" => (1, 1.0),
            "backward" => (1, -1.0),
            "up" => (2, 1.0),
            _ => (2, -1.0),
        };
        src[i] = a;
        sign[i] = s;
    }
    (src, sign)
}

fn files(name: &str) -> Files {
    let dir = tmp(name);
    let scenario = dir.join("vehicle.toml");
    fs::write(&scenario, VEHICLE).unwrap();
    fs::write(dir.join("model.toml"), model_text()).unwrap();
    let run = dir.join("run");
    sinsim_ok(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
        "--no-plots",
    ]);
    let (header, rows) = csv_rows(&run.join("imu.csv"));
    let (src, sign) = hidden_axes();
    let imu: Vec<Vec<f64>> = rows
        .iter()
        .enumerate()
        // Every 50th sample after 60 s lost by the logger (2 %, single samples).
        .filter(|(k, r)| !(r[0] > 60.0 && k % 50 == 0))
        .map(|(_, r)| {
            let mut o = vec![r[0] - IMU_OFFSET_S];
            for base in [1, 4] {
                for i in 0..3 {
                    o.push(sign[i] * r[base + src[i]]);
                }
            }
            o
        })
        .collect();
    let imu_path = dir.join("imu.csv");
    write_rows(&imu_path, &header, &imu);
    let (th, truth) = csv_rows(&run.join("truth.csv"));
    let reference: Vec<Vec<f64>> = truth.into_iter().step_by(100).collect();
    let reference_path = dir.join("reference.csv");
    write_rows(&reference_path, &th, &reference);
    let (gh, fixes) = csv_rows(&run.join("gnss.csv"));
    let fixes: Vec<Vec<f64>> = fixes
        .into_iter()
        .map(|mut r| {
            r[0] -= GNSS_OFFSET_S;
            r
        })
        .collect();
    let gnss_path = dir.join("gnss.csv");
    write_rows(&gnss_path, &gh, &fixes);
    Files {
        dir,
        run,
        imu: imu_path,
        reference: reference_path,
        gnss: gnss_path,
    }
}

fn json_file(p: &Path) -> serde_json::Value {
    serde_json::from_str(&fs::read_to_string(p).unwrap()).unwrap()
}

/// `sinsim diagnose` finds what the files hide: the axes exactly, the IMU's clock offset within 3σ and
/// 2 ms, no mounting rotation left (under 0.05°), the GNSS clock offset within 3σ and 20 ms, the lever
/// arm within 5 cm; and its flags, given to `fuse`, give the errors of `fuse` on the simulation's own
/// files (within 10 % or 2 cm).
#[test]
fn diagnose_recovers_axes_clocks_and_lever_arm() {
    let f = files("diagnose");
    let out = f.dir.join("dg");
    let o = sinsim_ok(&[
        "diagnose",
        "--imu",
        f.imu.to_str().unwrap(),
        "--reference",
        f.reference.to_str().unwrap(),
        "--gnss",
        f.gnss.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("gap") && stderr.contains("bridged"),
        "the dropped samples are reported: {stderr}"
    );
    let j = json_file(&out.join("diagnose.json"));
    assert_eq!(j["imu_axes"], AXES, "{stdout}");
    let (tau, s) = (
        j["imu_time_offset_s"].as_f64().unwrap(),
        j["imu_time_offset_sigma_s"].as_f64().unwrap(),
    );
    assert!(
        (tau - IMU_OFFSET_S).abs() < (3.0 * s).max(0.002) && (tau - IMU_OFFSET_S).abs() < 0.002,
        "IMU clock {tau} ± {s} vs {IMU_OFFSET_S}"
    );
    for m in j["mounting_deg"].as_array().unwrap() {
        assert!(m.as_f64().unwrap().abs() < 0.05, "mounting {m}°");
    }
    // The biases the simulation drew (its summary's truth), in the body axes the file's map back to.
    let truth = &summary_json(&f.run)["fusion"]["final_biases"];
    for i in 0..3 {
        let (a, at) = (
            j["accel_bias_mps2"][i].as_f64().unwrap() / 9.80665e-6,
            truth["accel_true_ug"][i].as_f64().unwrap(),
        );
        assert!(
            (a - at).abs() < 500.0,
            "accelerometer bias {i}: {a} µg vs {at} µg"
        );
        let (g, gt) = (
            j["gyro_bias_dph"][i].as_f64().unwrap(),
            truth["gyro_true_dph"][i].as_f64().unwrap(),
        );
        assert!((g - gt).abs() < 20.0, "gyro bias {i}: {g} °/h vs {gt} °/h");
    }
    let g = &j["gnss"];
    let (tg, sg) = (
        g["time_offset_s"].as_f64().unwrap(),
        g["time_offset_sigma_s"].as_f64().unwrap(),
    );
    assert!(
        (tg - GNSS_OFFSET_S).abs() < (3.0 * sg).max(0.02) && (tg - GNSS_OFFSET_S).abs() < 0.02,
        "GNSS clock {tg} ± {sg} vs {GNSS_OFFSET_S}"
    );
    for (l, want) in g["lever_arm_m"]
        .as_array()
        .unwrap()
        .iter()
        .zip([0.3, -0.8, 1.2])
    {
        assert!(
            (l.as_f64().unwrap() - want).abs() < 0.05,
            "lever arm {l} vs {want}"
        );
    }
    assert!(out.join("diagnose.png").exists());
    // The printed flags, given to fuse on the users' files.
    let flags: Vec<String> = j["flags"]
        .as_str()
        .unwrap()
        .split_whitespace()
        .map(String::from)
        .collect();
    let model = f.dir.join("model.toml");
    let fused = f.dir.join("fu");
    let mut args: Vec<String> = [
        "fuse",
        "--imu",
        f.imu.to_str().unwrap(),
        "--gnss",
        f.gnss.to_str().unwrap(),
        "--truth",
        f.reference.to_str().unwrap(),
        "--model",
        model.to_str().unwrap(),
        "--out",
        fused.to_str().unwrap(),
        "--no-plots",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.extend(flags);
    sinsim_ok(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let original = f.dir.join("orig");
    sinsim_ok(&[
        "fuse",
        "--imu",
        f.run.join("imu.csv").to_str().unwrap(),
        "--gnss",
        f.run.join("gnss.csv").to_str().unwrap(),
        "--truth",
        f.run.join("truth.csv").to_str().unwrap(),
        "--model",
        model.to_str().unwrap(),
        "--out",
        original.to_str().unwrap(),
        "--no-plots",
    ]);
    let (a, b) = (summary_json(&fused), summary_json(&original));
    for key in ["rms_filter", "rms_smoother"] {
        let (x, y) = (
            a[key]["horizontal_m"].as_f64().unwrap(),
            b[key]["horizontal_m"].as_f64().unwrap(),
        );
        assert!(
            (x - y).abs() < (0.1 * y).max(0.02),
            "{key}: the users' files {x} m, the simulation's {y} m"
        );
    }
    assert!(
        a["integrity"]["ok"].as_bool().unwrap(),
        "{}",
        a["integrity"]
    );
    fs::remove_dir_all(&f.dir).unwrap();
}

/// `fuse` with its arguments, the model the vehicle's scenario; returns the output's summary.json and
/// the command's standard error.
fn fuse(f: &Files, out: &str, extra: &[&str]) -> (serde_json::Value, String) {
    let model = f.dir.join("model.toml");
    let out = f.dir.join(out);
    let mut args = vec![
        "fuse",
        "--model",
        model.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ];
    args.extend_from_slice(extra);
    let o = sinsim_ok(&args);
    (
        summary_json(&out),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn rms(s: &serde_json::Value, key: &str) -> f64 {
    s[key]["horizontal_m"].as_f64().unwrap()
}

/// The reference at 2 Hz, interpolated to every stored row (10 Hz) by cubic Hermite through its
/// positions and velocities and slerp of its attitude, gives the errors the 200 Hz truth gives: the
/// same rows compared and the RMS within 1 % (the interpolation's error on this smooth motion is
/// millimetres, the filter's errors decimetres). A reference only over 40–90 s is compared only there,
/// by the filter and the smoother alike; one that does not overlap gives no RMS and a warning.
#[test]
fn a_sparse_reference_is_interpolated_and_compared_only_in_its_span() {
    let f = files("reference");
    let imu = f.run.join("imu.csv");
    let gnss = f.run.join("gnss.csv");
    let truth = f.run.join("truth.csv");
    let base = [
        "--imu",
        imu.to_str().unwrap(),
        "--gnss",
        gnss.to_str().unwrap(),
    ];
    let with = |name: &str, reference: &Path| {
        let mut a = base.to_vec();
        a.extend(["--truth", reference.to_str().unwrap()]);
        fuse(&f, name, &a)
    };
    let (full, _) = with("full", &truth);
    let (sparse, _) = with("sparse", &f.reference);
    let (n_full, n_sparse) = (
        full["rows_compared"].as_u64().unwrap(),
        sparse["rows_compared"].as_u64().unwrap(),
    );
    // The 2 Hz rows end up to 0.5 s before the 200 Hz ones: up to 5 stored rows fewer.
    assert!(
        n_full - n_sparse <= 5 && n_sparse > 1300,
        "{n_full} vs {n_sparse}"
    );
    for key in ["rms_filter", "rms_smoother"] {
        let (a, b) = (rms(&full, key), rms(&sparse, key));
        assert!(
            (a - b).abs() < 0.01 * a,
            "{key}: {a} m at 10 Hz, {b} m at 2 Hz"
        );
    }
    // Only 40–90 s.
    let (h, rows) = csv_rows(&f.reference);
    let part: Vec<Vec<f64>> = rows
        .into_iter()
        .filter(|r| r[0] >= 40.0 && r[0] <= 90.0)
        .collect();
    let part_path = f.dir.join("part.csv");
    write_rows(&part_path, &h, &part);
    let (s, _) = with("part", &part_path);
    for file in ["fused_errors.csv", "smoothed_errors.csv"] {
        let (_, e) = csv_rows(&f.dir.join("part").join(file));
        assert!(
            e.iter().all(|r| r[0] >= 40.0 - 1e-9 && r[0] <= 90.0 + 1e-9),
            "{file} holds rows outside the reference"
        );
        assert_eq!(e.len(), 501, "{file}: 40 to 90 s at 10 Hz");
    }
    assert_eq!(s["rms_filter"]["rows"], 501);
    assert_eq!(s["rms_smoother"]["rows"], 501);
    assert_eq!(s["rows_compared_smoother"], 501);
    // A reference a day later.
    let late: Vec<Vec<f64>> = part
        .iter()
        .map(|r| {
            let mut r = r.clone();
            r[0] += 86_400.0;
            r
        })
        .collect();
    let late_path = f.dir.join("late.csv");
    write_rows(&late_path, &h, &late);
    let mut a = base.to_vec();
    a.extend([
        "--truth",
        late_path.to_str().unwrap(),
        "--init",
        "45.5,-73.4,30,0,0,0,0,0,30",
    ]);
    let (s, err) = fuse(&f, "late", &a);
    assert!(s["rms_filter"].is_null() && s["rows_compared"] == 0);
    assert!(
        err.contains("warning: the reference") && err.contains("at 0 stored rows"),
        "{err}"
    );
    fs::remove_dir_all(&f.dir).unwrap();
}

/// Samples lost by the logger (every 50th after 60 s) are bridged at the neighbours' rates: inside a
/// 20 s outage the filter drifts as on the complete file (within 20 % + 5 cm at the outage's end), where
/// reading each sample after a gap as one over the whole gap turned metres into hundreds. Both outage
/// sources apply: the model's and `--gnss-outages`, the fixes inside counted. A gap of 12 samples is
/// refused with its line.
#[test]
fn dropped_samples_are_bridged_and_outages_apply() {
    let f = files("gaps");
    let gnss = f.run.join("gnss.csv");
    let reference = f.run.join("truth.csv");
    // The users' IMU file back in body axes and on the reference's clock, gaps and all.
    let offset = IMU_OFFSET_S.to_string();
    let users = [
        "--imu",
        f.imu.to_str().unwrap(),
        "--imu-axes",
        AXES,
        "--imu-time-offset-s",
        offset.as_str(),
    ];
    let complete = [
        "--imu",
        f.run.join("imu.csv").to_str().unwrap().to_string().leak(),
    ];
    let common = [
        "--gnss",
        gnss.to_str().unwrap(),
        "--truth",
        reference.to_str().unwrap(),
        "--gnss-outages",
        "70,90",
    ];
    let (a, err) = fuse(&f, "users", &[&users[..], &common[..]].concat());
    let (b, _) = fuse(&f, "complete", &[&complete[..], &common[..]].concat());
    assert!(err.contains("bridged with"), "{err}");
    let dropped = (csv_rows(&f.run.join("imu.csv")).1.len() - csv_rows(&f.imu).1.len()) as u64;
    assert!(dropped > 250, "{dropped}");
    assert_eq!(a["imu_samples_bridged"], dropped);
    let end = |s: &serde_json::Value| s["outage_drift"][0]["end_horizontal_m"].as_f64().unwrap();
    let (x, y) = (end(&a), end(&b));
    assert!(
        (x - y).abs() < 0.2 * y + 0.05,
        "at the outage's end: {x} m with the gaps, {y} m without"
    );
    // 10 Hz fixes strictly inside 70–90 s: 199.
    assert_eq!(b["fixes_in_outages"], 199);
    // The model's outage besides the flag's.
    let model = f.dir.join("model.toml");
    let text = fs::read_to_string(&model).unwrap().replace(
        "lever_arm_m = [0.3, -0.8, 1.2]",
        "lever_arm_m = [0.3, -0.8, 1.2]\noutages = [[30.0, 40.0]]",
    );
    fs::write(&model, text).unwrap();
    let (c, _) = fuse(&f, "both", &[&complete[..], &common[..]].concat());
    assert_eq!(c["fixes_in_outages"], 199 + 99);
    assert_eq!(
        c["outages"],
        serde_json::json!([[30.0, 40.0], [70.0, 90.0]])
    );
    // Twelve samples in a row missing: refused at the line after the gap.
    let (h, rows) = csv_rows(&f.run.join("imu.csv"));
    let holed: Vec<Vec<f64>> = rows
        .into_iter()
        .enumerate()
        .filter(|(k, _)| !(1000..1012).contains(k))
        .map(|(_, r)| r)
        .collect();
    let holed_path = f.dir.join("holed.csv");
    write_rows(&holed_path, &h, &holed);
    let out = f.dir.join("holed-out");
    let o = sinsim(&[
        "fuse",
        "--imu",
        holed_path.to_str().unwrap(),
        "--gnss",
        gnss.to_str().unwrap(),
        "--truth",
        reference.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("holed.csv:1002:") && e.contains("12 missing samples") && e.contains("up to 10"),
        "{e}"
    );
    assert!(!out.exists());
    fs::remove_dir_all(&f.dir).unwrap();
}

/// A filter told a navigation-grade IMU and centimetre fixes about an industrial MEMS IMU and 0.3 m
/// fixes rejects most fixes: it says so on a `warning:` line and in `summary.json`'s `integrity`; the
/// right model gives no warning.
#[test]
fn a_filter_that_lost_track_says_so() {
    let f = files("integrity");
    let imu = f.run.join("imu.csv");
    let gnss = f.run.join("gnss.csv");
    let truth = f.run.join("truth.csv");
    let base = [
        "--imu",
        imu.to_str().unwrap(),
        "--gnss",
        gnss.to_str().unwrap(),
        "--truth",
        truth.to_str().unwrap(),
    ];
    let (good, err) = fuse(&f, "good", &base);
    assert!(!err.contains("warning:"), "{err}");
    assert_eq!(good["integrity"]["ok"], true);
    let wrong = f.dir.join("wrong.toml");
    fs::write(
        &wrong,
        "[imu]\npreset = \"navigation\"\n[fusion]\nsmoother = true\n",
    )
    .unwrap();
    let out = f.dir.join("bad");
    let mut args = vec![
        "fuse",
        "--model",
        wrong.to_str().unwrap(),
        "--gnss-sigma",
        "0.01",
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ];
    args.extend_from_slice(&base);
    let o = sinsim_ok(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("warning: the filter rejected"), "{err}");
    let s = summary_json(&out);
    let i = &s["integrity"];
    assert_eq!(i["ok"], false);
    assert!(i["rejected_share"].as_f64().unwrap() > 0.05, "{i}");
    assert!(i["longest_rejected_run"].as_u64().unwrap() >= 5, "{i}");
    assert!(!s["warnings"].as_array().unwrap().is_empty());
    fs::remove_dir_all(&f.dir).unwrap();
}

/// NaveGo's CSV of rates (specific force and angular rate, forward-right-down), with its header or
/// without: detected as such, never read as KF-GINS increments, and fused exactly as with `--format
/// navego`; `summary.json` names the format used. A file whose rows read physically both as KF-GINS
/// and as PSINS increments is refused with both names.
#[test]
fn rates_are_detected_and_an_ambiguous_file_is_refused() {
    let f = files("formats");
    let (_, rows) = csv_rows(&f.run.join("imu.csv"));
    // Rates at each sample's end time, in forward-right-down.
    let rates: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| {
            let dt = 0.005;
            vec![
                r[0],
                r[5] / dt,
                r[4] / dt,
                -r[6] / dt,
                r[2] / dt,
                r[1] / dt,
                -r[3] / dt,
            ]
        })
        .collect();
    let named = f.dir.join("imu_rates.csv");
    write_rows(
        &named,
        "t_s,fb_x_mps2,fb_y_mps2,fb_z_mps2,wb_x_radps,wb_y_radps,wb_z_radps",
        &rates,
    );
    let bare = f.dir.join("imu_rates_bare.csv");
    let text = fs::read_to_string(&named).unwrap();
    fs::write(&bare, text.split_once('\n').unwrap().1).unwrap();
    let gnss = f.run.join("gnss.csv");
    let truth = f.run.join("truth.csv");
    let run = |name: &str, imu: &Path, format: Option<&str>| {
        let mut a = vec![
            "--imu",
            imu.to_str().unwrap().to_string().leak() as &str,
            "--gnss",
            gnss.to_str().unwrap().to_string().leak(),
            "--truth",
            truth.to_str().unwrap().to_string().leak(),
        ];
        if let Some(x) = format {
            a.extend(["--format", x]);
        }
        fuse(&f, name, &a).0
    };
    let given = run("given", &named, Some("navego"));
    let detected = run("detected", &named, None);
    let headerless = run("headerless", &bare, None);
    for s in [&given, &detected, &headerless] {
        assert_eq!(s["format"], "navego");
        assert_eq!(s["rms_filter"], given["rms_filter"]);
    }
    // Truly ambiguous rows: time first and last, physical either way.
    let amb = f.dir.join("amb.txt");
    let text: String = (1..=50)
        .map(|k| {
            let t = 0.01 * k as f64;
            format!("{t} 0 0 0 0 0.098 {t}\n")
        })
        .collect();
    fs::write(&amb, text).unwrap();
    let out = f.dir.join("amb-out");
    let o = sinsim(&[
        "nav",
        "--imu",
        amb.to_str().unwrap(),
        "--init",
        "30,100,0,0,0,0,0,0,0",
        "--out",
        out.to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("kfgins") && e.contains("psins") && e.contains("give --format"),
        "{e}"
    );
    fs::remove_dir_all(&f.dir).unwrap();
}

/// Alignment on the users' files. The static methods refuse the whole moving file (exit 2, saying
/// the vehicle moves and pointing to `--gnss`) and take its first 10 s at rest, also on a clock whose
/// interval is a hair short of 5 ms (as the real rover's, 0.004999996 s). In motion, with position-only
/// fixes (`--gnss-sigma` gives their σ) whose first moving ones hold a 3 m jump, the attitude is
/// reported at the end of the window after the track start, within 3σ of the truth there.
#[test]
fn alignment_refuses_motion_and_reports_where_navigation_starts() {
    let f = files("align");
    let imu = f.run.join("imu.csv");
    let model = f.dir.join("model.toml");
    let out = f.dir.join("al");
    let align = |extra: &[&str]| {
        let mut a = vec![
            "align",
            "--imu",
            imu.to_str().unwrap(),
            "--at",
            "45.5,-73.4,30",
            "--model",
            model.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
        ];
        a.extend_from_slice(extra);
        sinsim(&a)
    };
    let o = align(&[]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("the vehicle moves") && e.contains("--gnss"),
        "{e}"
    );
    assert!(!out.exists());
    // The first 10 s, at rest, on a clock of 0.004999996 s.
    let (h, rows) = csv_rows(&imu);
    let short: Vec<Vec<f64>> = rows
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let mut r = r.clone();
            r[0] = (k + 1) as f64 * 0.004_999_995_708_77;
            r
        })
        .collect();
    let short_path = f.dir.join("short.csv");
    write_rows(&short_path, &h, &short);
    let o = sinsim(&[
        "align",
        "--imu",
        short_path.to_str().unwrap(),
        "--at",
        "45.5,-73.4,30",
        "--duration-s",
        "10",
        "--model",
        model.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // In motion: position-only fixes, a 3 m jump east in the first fixes after the car pulls away.
    let (_, fixes) = csv_rows(&f.run.join("gnss.csv"));
    let positions: Vec<Vec<f64>> = fixes
        .iter()
        .map(|r| {
            let mut p = r[..4].to_vec();
            if (21.0..21.15).contains(&r[0]) {
                p[2] +=
                    3.0 / (6_378_137.0 * 45.5f64.to_radians().cos()) * 180.0 / std::f64::consts::PI;
            }
            p
        })
        .collect();
    let pos_path = f.dir.join("positions.csv");
    write_rows(&pos_path, "t_s,lat_deg,lon_deg,h_m", &positions);
    let o = align(&["--gnss", pos_path.to_str().unwrap()]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(e.contains("--gnss-sigma"), "{e}");
    let o = align(&[
        "--gnss",
        pos_path.to_str().unwrap(),
        "--gnss-sigma",
        "0.3",
        "--duration-s",
        "40",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j = json_file(&out.join("align.json"));
    let (start, t) = (j["start_s"].as_f64().unwrap(), j["t_s"].as_f64().unwrap());
    assert!((t - start - 40.0).abs() < 0.02, "{start} → {t}");
    let (_, truth) = csv_rows(&f.run.join("truth.csv"));
    let at = truth
        .iter()
        .min_by(|a, b| (a[0] - t).abs().total_cmp(&(b[0] - t).abs()))
        .unwrap();
    let (yaw, s) = (
        j["yaw_deg"].as_f64().unwrap(),
        j["sigma_yaw_deg"].as_f64().unwrap(),
    );
    let d = (yaw - at[9] + 540.0).rem_euclid(360.0) - 180.0;
    assert!(
        d.abs() < 3.0 * s,
        "yaw {yaw}° vs truth {}° (σ {s}°) at {t} s",
        at[9]
    );
    fs::remove_dir_all(&f.dir).unwrap();
}

/// `fuse` with neither `--init` nor a reference starts from an in-motion alignment on the fixes and
/// says so; it reads the KF-GINS reference (`truth.nav`) that `sinsim gnss --format kfgins` writes.
#[test]
fn fuse_aligns_by_itself_and_reads_kfgins_references() {
    let f = files("fuse-start");
    let kf = f.dir.join("kf");
    sinsim_ok(&[
        "gnss",
        f.dir.join("vehicle.toml").to_str().unwrap(),
        "--format",
        "kfgins",
        "--out",
        kf.to_str().unwrap(),
    ]);
    let imu = f.run.join("imu.csv");
    let gnss = f.run.join("gnss.csv");
    let (s, err) = fuse(
        &f,
        "aligned",
        &[
            "--imu",
            imu.to_str().unwrap(),
            "--gnss",
            gnss.to_str().unwrap(),
            "--truth",
            kf.join("truth.nav").to_str().unwrap(),
            "--align",
            "gnss",
        ],
    );
    assert!(err.contains("aligned in motion"), "{err}");
    let t0 = s["start_s"].as_f64().unwrap();
    assert!(t0 > 20.0 && t0 < 90.0, "starts after the window: {t0}");
    assert!(s["rows_compared"].as_u64().unwrap() > 300);
    assert!(rms(&s, "rms_filter") < 1.0, "{}", s["rms_filter"]);
    let (_, err) = fuse(
        &f,
        "default",
        &[
            "--imu",
            imu.to_str().unwrap(),
            "--gnss",
            gnss.to_str().unwrap(),
        ],
    );
    assert!(
        err.contains("starting from an in-motion alignment"),
        "{err}"
    );
    fs::remove_dir_all(&f.dir).unwrap();
}

/// The real rover (`../shared/data/navego-rover`, skipped when absent): `diagnose` finds its IMU's
/// axes and the IMU clock seconds off the reference's; with its flags, `fuse` on the raw GPS tracks
/// the reference to under 1.5 m horizontal RMS, and the smoother does better.
#[test]
fn the_real_rover() {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/navego-rover");
    if !d.join("imu.csv").exists() {
        skipped(&format!(
            "{} is not present (the shared data sets)",
            d.display()
        ));
        return;
    }
    let dir = tmp("rover");
    let out = dir.join("dg");
    sinsim_ok(&[
        "diagnose",
        "--imu",
        d.join("imu.csv").to_str().unwrap(),
        "--reference",
        d.join("reference.csv").to_str().unwrap(),
        "--gnss",
        d.join("gps.csv").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    let j = json_file(&out.join("diagnose.json"));
    // Gravity on −z and the yaw rate's sign fix z down; the rest follows from the reference.
    assert_eq!(j["imu_axes"], "right,backward,down");
    let tau = j["imu_time_offset_s"].as_f64().unwrap();
    assert!(tau.abs() > 1.0, "the clocks are seconds apart: {tau}");
    let model = dir.join("rover.toml");
    fs::write(
        &model,
        "[imu]\npreset = \"industrial\"\n[imu.gyro]\nturn_on_bias_dps = 0.5\n[imu.accel]\n\
         turn_on_bias_mg = 30.0\n[fusion]\nsmoother = true\ninitial_sigma_position_m = 2.0\n\
         initial_sigma_velocity_mps = 1.0\ninitial_sigma_attitude_arcsec = [7200, 7200, 36000]\n",
    )
    .unwrap();
    let fu = dir.join("fu");
    let mut args: Vec<String> = [
        "fuse",
        "--imu",
        d.join("imu.csv").to_str().unwrap(),
        "--gnss",
        d.join("gps.csv").to_str().unwrap(),
        "--gnss-sigma",
        "1",
        "--truth",
        d.join("reference.csv").to_str().unwrap(),
        "--model",
        model.to_str().unwrap(),
        "--out",
        fu.to_str().unwrap(),
        "--no-plots",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.extend(
        j["flags"]
            .as_str()
            .unwrap()
            .split_whitespace()
            .map(String::from),
    );
    sinsim_ok(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let s = summary_json(&fu);
    let (h, hs) = (rms(&s, "rms_filter"), rms(&s, "rms_smoother"));
    assert!(h < 1.5 && hs < h, "filter {h} m, smoother {hs} m");
    fs::remove_dir_all(&dir).unwrap();
}

/// A MATLAB MAT-file (NaveGo distributes its data so) is refused with the conversion to CSV, as IMU,
/// GNSS or reference file; another binary file is named as one, never "stream did not contain valid
/// UTF-8".
#[test]
fn binary_and_mat_files_are_refused_with_what_to_do() {
    let dir = tmp("mat");
    let mat = dir.join("imu.mat");
    let mut bytes =
        b"MATLAB 5.0 MAT-file, Platform: GLNXA64, Created on: Mon Jan  1 00:00:00 2024".to_vec();
    bytes.resize(128, b' ');
    bytes.extend([0u8, 1, 0xff, 0xfe, 0x80, 0x81, 0x00, 0x0f]);
    fs::write(&mat, &bytes).unwrap();
    let junk = dir.join("junk.bin");
    fs::write(
        &junk,
        [0x00u8, 0xff, 0xfe, 0x80, 0x81, 0x10, 0x0a, 0xc3, 0x28],
    )
    .unwrap();
    let ok_gnss = dir.join("g.csv");
    fs::write(
        &ok_gnss,
        "t_s,lat_deg,lon_deg,h_m\n0,30,114,20\n1,30,114,20\n",
    )
    .unwrap();
    let out = dir.join("out");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "nav",
                "--imu",
                mat.to_str().unwrap(),
                "--init",
                "30,114,0,0,0,0,0,0,0",
            ],
            "MATLAB MAT-file",
        ),
        (
            vec![
                "fuse",
                "--imu",
                junk.to_str().unwrap(),
                "--gnss",
                mat.to_str().unwrap(),
            ],
            "MATLAB MAT-file",
        ),
        (
            vec![
                "nav",
                "--imu",
                junk.to_str().unwrap(),
                "--init",
                "30,114,0,0,0,0,0,0,0",
            ],
            "not a text file",
        ),
        (
            vec![
                "fuse",
                "--imu",
                junk.to_str().unwrap(),
                "--gnss",
                ok_gnss.to_str().unwrap(),
                "--gnss-sigma",
                "1",
            ],
            "not a text file",
        ),
    ];
    for (mut args, expect) in cases {
        args.extend(["--out", out.to_str().unwrap()]);
        let o = sinsim(&args);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(expect), "{args:?}: {e}");
        assert!(!e.contains("valid UTF-8"), "{e}");
        if expect.contains("MAT") {
            assert!(e.contains("writetable"), "the conversion is named: {e}");
        }
        assert!(!out.exists());
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// `nav` starts where the files allow: from an alignment on the log's first minutes (`--align`) or
/// `sinsim align`'s align.json (`--init-from`), the two the same to the last bit; from a PSINS log's
/// header alone only with a warning (its attitude is "maybe inaccurate"). And from a reference that
/// starts after the IMU, at the first IMU sample inside it, saying so.
#[test]
fn nav_starts_from_an_alignment_or_inside_the_reference() {
    let f = files("nav-start");
    let imu = f.run.join("imu.csv");
    let model = f.dir.join("model.toml");
    let al = f.dir.join("al");
    sinsim_ok(&[
        "align",
        "--imu",
        imu.to_str().unwrap(),
        "--at",
        "45.5,-73.4,30",
        "--duration-s",
        "15",
        "--method",
        "analytic",
        "--model",
        model.to_str().unwrap(),
        "--out",
        al.to_str().unwrap(),
        "--no-plots",
    ]);
    let (n1, n2) = (f.dir.join("n1"), f.dir.join("n2"));
    let o = sinsim_ok(&[
        "nav",
        "--imu",
        imu.to_str().unwrap(),
        "--align",
        "analytic",
        "--align-duration-s",
        "15",
        "--at",
        "45.5,-73.4,30",
        "--model",
        model.to_str().unwrap(),
        "--out",
        n1.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("aligned (analytic) on the first 15.0 s"));
    sinsim_ok(&[
        "nav",
        "--imu",
        imu.to_str().unwrap(),
        "--init-from",
        al.join("align.json").to_str().unwrap(),
        "--out",
        n2.to_str().unwrap(),
        "--no-plots",
    ]);
    let (a, b) = (
        csv_rows(&n1.join("nav.csv")).1,
        csv_rows(&n2.join("nav.csv")).1,
    );
    assert_eq!(a, b);
    assert!(
        (a[0][0] - 15.0).abs() < 1e-9,
        "starts at the window's end: {}",
        a[0][0]
    );
    // The level from gravity on a level vehicle: pitch and roll within 3 accelerometer-bias σ (16 mg,
    // 0.92°) of zero.
    assert!(
        a[0][7].abs() < 2.8 && a[0][8].abs() < 2.8,
        "{:?}",
        &a[0][7..10]
    );
    // A reference from 30 s on: the IMU's first 30 s are skipped, with a note.
    let (h, rows) = csv_rows(&f.run.join("truth.csv"));
    let late: Vec<Vec<f64>> = rows.into_iter().filter(|r| r[0] >= 30.0).collect();
    let late_path = f.dir.join("late.csv");
    write_rows(&late_path, &h, &late);
    let n3 = f.dir.join("n3");
    let o = sinsim_ok(&[
        "nav",
        "--imu",
        imu.to_str().unwrap(),
        "--truth",
        late_path.to_str().unwrap(),
        "--out",
        n3.to_str().unwrap(),
        "--no-plots",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("the IMU starts 30 s before the reference"),
        "{err}"
    );
    let n = csv_rows(&n3.join("nav.csv")).1;
    assert!((n[0][0] - 30.0).abs() < 1e-9, "{}", n[0][0]);
    // A PSINS log's header alone: a warning.
    let log = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/psins-lasergyro/lasergyro.imu");
    if log.exists() {
        let n4 = f.dir.join("n4");
        let o = sinsim_ok(&[
            "nav",
            "--imu",
            log.to_str().unwrap(),
            "--out",
            n4.to_str().unwrap(),
            "--no-plots",
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("warning:") && err.contains("maybe inaccurate"),
            "{err}"
        );
    } else {
        println!(
            "skipped the PSINS log part: {} is not present",
            log.display()
        );
    }
    fs::remove_dir_all(&f.dir).unwrap();
}
