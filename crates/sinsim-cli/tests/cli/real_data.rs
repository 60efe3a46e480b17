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
[output]
rate_hz = 10.0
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

/// The undocumented facts the users' files hide.
const AXES: &str = "left,down,backward"; // where the file's x, y, z point on the vehicle
const IMU_OFFSET_S: f64 = 2.345; // reference time = IMU file time + this
const GNSS_OFFSET_S: f64 = -0.8; // reference time = fix time + this

/// The simulation's files and the users' versions of them.
struct Files {
    dir: PathBuf,
    /// `sinsim run`'s output: imu.csv, gnss.csv, truth.csv (10 Hz).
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
    let reference: Vec<Vec<f64>> = truth.into_iter().step_by(5).collect();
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
    let model = f.dir.join("vehicle.toml");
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
