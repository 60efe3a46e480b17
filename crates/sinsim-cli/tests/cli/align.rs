//! `sinsim align`: the real laser-gyro log (when the shared data are here), a simulated swaying base
//! written by `sinsim imu`, and bad input (exit 2, the reason, nothing written).

use super::*;

const LASERGYRO: &str = "../../../shared/data/psins-lasergyro/lasergyro.imu";

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&fs::read_to_string(p).unwrap()).unwrap()
}

/// PSINS's parked laser-gyro log (1847 s, 100 Hz, site in its header, yaw −90.6° "maybe inaccurate"):
/// the sway-robust methods agree with the header's yaw to 0.05°, the analytic one, fooled by the
/// disturbances, is off by about 2°.
#[test]
fn the_laser_gyro_log_aligns_to_its_header_yaw() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(LASERGYRO);
    if !path.exists() {
        skipped(&format!("{} is not here", path.display()));
        return;
    }
    let dir = tmp("align-laser");
    let mut yaw = std::collections::BTreeMap::new();
    for m in ["analytic", "inertial", "kalman"] {
        let out = dir.join(m);
        sinsim_ok(&[
            "align",
            "--imu",
            path.to_str().unwrap(),
            "--method",
            m,
            "--out",
            out.to_str().unwrap(),
        ]);
        let j = json(&out.join("align.json"));
        assert_eq!(j["method"], m);
        assert_eq!(j["site_from"], "the PSINS header");
        assert!((j["lat_deg"].as_f64().unwrap() - 34.246048).abs() < 1e-9);
        assert!(
            (j["t_s"].as_f64().unwrap() - 1847.18).abs() < 0.02,
            "{}",
            j["t_s"]
        );
        yaw.insert(m, j["yaw_deg"].as_f64().unwrap());
        if m == "kalman" {
            assert!(out.join("align.png").exists());
            assert_eq!(j["gyro_bias_dph"].as_array().unwrap().len(), 3);
            let s = j["sigma_yaw_deg"].as_f64().unwrap();
            assert!(s > 0.0 && s < 0.2, "{s}");
        }
    }
    eprintln!("yaw by method: {yaw:?}");
    assert!((yaw["inertial"] + 90.6).abs() < 0.05, "{yaw:?}");
    assert!((yaw["kalman"] + 90.6).abs() < 0.05, "{yaw:?}");
    assert!((yaw["analytic"] + 90.6).abs() > 1.0, "{yaw:?}");
    fs::remove_dir_all(&dir).unwrap();
}

/// A simulated swaying base through the files a user has: `sinsim imu` writes the erroneous increments
/// of a sway scenario, `sinsim align --at` aligns on them, and the attitude at the end matches the
/// truth's last row within 3σ.
#[test]
fn a_simulated_swaying_base_aligns_within_its_sigma() {
    let dir = tmp("align-sway");
    let scenario =
        "name = \"moored\"\n[initial]\nlat_deg = 30.0\nlon_deg = 114.0\nheight_m = 5.0\n\
                    yaw_deg = 120.0\n[imu]\nrate_hz = 100.0\npreset = \"navigation\"\n[[segment]]\n\
                    kind = \"sway\"\nduration_s = 300.0\namplitude_deg = [2.0, 4.0, 1.0]\n\
                    period_s = [7.0, 9.0, 12.0]\nheave_m = 0.2\nheave_period_s = 6.0\n";
    let path = write(&dir, scenario);
    let run = dir.join("run");
    sinsim_ok(&["run", &path, "--out", run.to_str().unwrap(), "--no-plots"]);
    let out = dir.join("al");
    sinsim_ok(&[
        "align",
        "--imu",
        run.join("imu.csv").to_str().unwrap(),
        "--at",
        "30,114,5",
        "--base-motion-m",
        "0.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    let j = json(&out.join("align.json"));
    assert_eq!(j["method"], "kalman");
    let last = rows(&run.join("truth.csv")).pop().expect("a data row");
    // truth.csv: t, lat, lon, h, vE, vN, vU, pitch, roll, yaw (deg).
    for (k, name) in [(7, "pitch"), (8, "roll"), (9, "yaw")] {
        let est = j[format!("{name}_deg")].as_f64().unwrap();
        let s = j[format!("sigma_{name}_deg")].as_f64().unwrap();
        assert!(
            (est - last[k]).abs() < 3.0 * s,
            "{name}: {est} vs truth {} (σ {s})",
            last[k]
        );
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// Bad input: a CSV without a site, a vehicle that drives off, too little data, a site beyond 89°,
/// an unknown method — each exit 2 with the reason, and no output directory.
#[test]
fn bad_alignment_input_exits_2() {
    let dir = tmp("align-bad");
    let path = write(&dir, BASE);
    let run = dir.join("run");
    sinsim_ok(&["run", &path, "--out", run.to_str().unwrap(), "--no-plots"]);
    let imu = run.join("imu.csv");
    let imu = imu.to_str().unwrap();
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    for (args, expect) in [
        (
            vec!["align", "--imu", imu, "--out", o],
            "give the site with --at",
        ),
        (
            vec!["align", "--imu", imu, "--at", "34,101,100", "--out", o],
            "at least 10 s",
        ),
        (
            vec!["align", "--imu", imu, "--at", "89.5,0,0", "--out", o],
            "near the pole",
        ),
        (
            vec![
                "align",
                "--imu",
                imu,
                "--at",
                "34,101,100",
                "--method",
                "best",
                "--out",
                o,
            ],
            "allowed: \"auto\", \"analytic\", \"inertial\", \"kalman\" or \"gnss\"",
        ),
    ] {
        let r = sinsim(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: `{expect}` not in {err}");
        assert!(!out.exists(), "{args:?}: output left behind");
    }
    // Driving for 60 s after 15 s at rest: the whole file is refused as moving, its first 15 s align.
    let moving = "name = \"drive\"\n[initial]\nlat_deg = 34.0\nlon_deg = 101.0\n[imu]\nrate_hz = 50.0\n\
                  [[segment]]\nkind = \"static\"\nduration_s = 15.0\n[[segment]]\nkind = \"accelerate\"\n\
                  accel_mps2 = 1.0\nto_speed_mps = 20.0\n[[segment]]\nkind = \"uniform\"\nduration_s = 40.0\n";
    let p2 = dir.join("m.toml");
    fs::write(&p2, moving).unwrap();
    let run2 = dir.join("run2");
    sinsim_ok(&[
        "run",
        p2.to_str().unwrap(),
        "--out",
        run2.to_str().unwrap(),
        "--no-plots",
    ]);
    let imu2 = run2.join("imu.csv");
    let r = sinsim(&[
        "align",
        "--imu",
        imu2.to_str().unwrap(),
        "--at",
        "34,101,0",
        "--out",
        o,
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(err.contains("the IMU moved"), "{err}");
    assert!(!out.exists());
    sinsim_ok(&[
        "align",
        "--imu",
        imu2.to_str().unwrap(),
        "--at",
        "34,101,0",
        "--duration-s",
        "15",
        "--out",
        o,
    ]);
    fs::remove_dir_all(&dir).unwrap();
}

/// In motion: a car that drives off, through the files `sinsim run` writes (imu.csv, gnss.csv with
/// velocity): `sinsim align --gnss` starts from the track once the car moves and ends with a yaw within
/// 3σ of truth.csv's last row.
#[test]
fn in_motion_alignment_from_the_files_of_a_run() {
    let dir = tmp("align-gnss");
    let scenario = "name = \"drive-off\"\nseed = 4\n[initial]\nlat_deg = 34.0\nlon_deg = 108.0\n\
                    height_m = 400.0\nyaw_deg = -60.0\n[imu]\nrate_hz = 100.0\npreset = \"tactical\"\n\
                    [gnss]\npreset = \"rtk\"\nrate_hz = 5.0\nvelocity_sigma_mps = 0.03\n\
                    [[segment]]\nkind = \"static\"\nduration_s = 5.0\n[[segment]]\nkind = \"accelerate\"\n\
                    accel_mps2 = 1.5\nto_speed_mps = 15.0\n[[segment]]\nkind = \"turn\"\n\
                    direction = \"left\"\nangle_deg = 90.0\nduration_s = 10.0\nroll_s = 1.0\n\
                    [[segment]]\nkind = \"uniform\"\nduration_s = 30.0\n[[segment]]\nkind = \"turn\"\n\
                    direction = \"right\"\nangle_deg = 90.0\nduration_s = 10.0\nroll_s = 1.0\n\
                    [[segment]]\nkind = \"uniform\"\nduration_s = 30.0\n";
    let path = write(&dir, scenario);
    let run = dir.join("run");
    sinsim_ok(&["run", &path, "--out", run.to_str().unwrap(), "--no-plots"]);
    let out = dir.join("al");
    let o = sinsim_ok(&[
        "align",
        "--imu",
        run.join("imu.csv").to_str().unwrap(),
        "--gnss",
        run.join("gnss.csv").to_str().unwrap(),
        "--model",
        &path,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("in-motion alignment from t = "));
    let j = json(&out.join("align.json"));
    assert_eq!(j["method"], "gnss");
    assert!(j["limits"].is_null());
    assert!(out.join("align.png").exists());
    // The result is at the end of the 60 s window after the track showed the car moving (it pulls away
    // at 5 s), where navigation would start: the truth's row there.
    let t_end = j["t_s"].as_f64().unwrap();
    let start = j["start_s"].as_f64().unwrap();
    assert!((t_end - start - 60.0).abs() < 0.02, "{start} → {t_end}");
    let last = rows(&run.join("truth.csv"))
        .into_iter()
        .min_by(|a, b| (a[0] - t_end).abs().total_cmp(&(b[0] - t_end).abs()))
        .expect("a data row");
    assert!((last[0] - t_end).abs() < 0.011, "{} vs {t_end}", last[0]);
    let (yaw, s) = (
        j["yaw_deg"].as_f64().unwrap(),
        j["sigma_yaw_deg"].as_f64().unwrap(),
    );
    let d = (yaw - last[9] + 540.0).rem_euclid(360.0) - 180.0;
    assert!(
        d.abs() < 3.0 * s && s < 0.5,
        "yaw {yaw} vs truth {} (σ {s})",
        last[9]
    );
    // A static method with fixes, and gnss without them, are refused.
    let r = sinsim(&[
        "align",
        "--imu",
        run.join("imu.csv").to_str().unwrap(),
        "--method",
        "gnss",
        "--at",
        "34,108,400",
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("give them with --gnss FILE"));
    fs::remove_dir_all(&dir).unwrap();
}

/// The first data row of a CSV file.
fn first_row_of(p: &Path) -> Vec<f64> {
    rows(p).swap_remove(0)
}

/// A swaying base that aligns for two minutes, then drives off (navigation-grade IMU).
const ALIGN_RUN: &str = r#"name = "align-run"
seed = 3
[initial]
lat_deg = 34.0
lon_deg = 108.9
height_m = 400.0
yaw_deg = -30.0
[imu]
rate_hz = 100.0
preset = "navigation"
[alignment]
method = "kalman"
duration_s = 120.0
[[segment]]
kind = "sway"
duration_s = 120.0
amplitude_deg = [0.2, 0.3, 0.1]
period_s = [5.0, 7.0, 11.0]
[[segment]]
kind = "accelerate"
accel_mps2 = 1.0
to_speed_mps = 10.0
[[segment]]
kind = "uniform"
duration_s = 30.0
"#;

/// `[alignment]` in a scenario: `sinsim run` aligns on the first 120 s of its own erroneous data and
/// navigates from there. summary.json's `alignment` has the method, the start time and the attitude
/// error against the truth, within 3σ of the alignment's own σ on each axis; the truth and IMU files
/// start at t = 0, nav.csv and errors.csv at 120 s with that error; the error table's times count from
/// there; `check` says so.
#[test]
fn a_run_with_alignment_navigates_from_it() {
    let dir = tmp("align-run");
    let path = write(&dir, ALIGN_RUN);
    let out = dir.join("out");
    let o = sinsim_ok(&["run", &path, "--out", out.to_str().unwrap(), "--no-plots"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("alignment: kalman on the first 120 s; navigation from 120 s"),
        "{text}"
    );
    let s = summary_json(&out);
    let a = &s["alignment"];
    assert_eq!(a["method"], "kalman");
    assert_eq!(a["t_s"], 120.0);
    for axis in ["pitch", "roll", "yaw"] {
        let e = a["error"][format!("{axis}_deg")].as_f64().unwrap();
        let sg = a[format!("sigma_{axis}_deg")].as_f64().unwrap();
        assert!(sg > 0.0 && e.abs() < 3.0 * sg, "{axis}: {e} vs σ {sg}");
    }
    assert_eq!(first_row_of(&out.join("truth.csv"))[0], 0.0);
    assert_eq!(first_row_of(&out.join("imu.csv"))[0], 0.01);
    let nav = first_row_of(&out.join("nav.csv"));
    assert_eq!(nav[0], 120.0);
    assert!((nav[9] - a["yaw_deg"].as_f64().unwrap()).abs() < 1e-9);
    let errors = first_row_of(&out.join("errors.csv"));
    assert_eq!(errors[0], 120.0);
    assert!((errors[3] - a["error"]["yaw_deg"].as_f64().unwrap()).abs() < 1e-9);
    assert_eq!(s["at_times"][0]["t_s"], 121.0);
    let c = sinsim_ok(&["check", &path]);
    assert!(String::from_utf8_lossy(&c.stdout).contains(
        "alignment: kalman on the first 120 s of the measured data; navigation starts at 120 s"
    ));
    fs::remove_dir_all(&dir).unwrap();
}

/// Bad `[alignment]` tables: exit 2, the place and what is allowed, nothing written.
#[test]
fn bad_alignment_tables_exit_2() {
    let with = |from: &str, to: &str| {
        assert!(ALIGN_RUN.contains(from), "{from}");
        ALIGN_RUN.replace(from, to)
    };
    bad(
        "align-method",
        &with("method = \"kalman\"", "method = \"kalmann\""),
        &[
            "[alignment] `method` = \"kalmann\" is unknown",
            "did you mean `kalman`",
        ],
    );
    bad(
        "align-no-duration",
        &with("duration_s = 120.0\n[[segment]]", "[[segment]]"),
        &["[alignment] is missing `duration_s`"],
    );
    bad(
        "align-short",
        &with(
            "method = \"kalman\"\nduration_s = 120.0",
            "method = \"kalman\"\nduration_s = 5.0",
        ),
        &["`duration_s` = 5 is out of range; allowed: at least 10 s"],
    );
    bad(
        "align-moving",
        &with(
            "duration_s = 120.0\n[[segment]]",
            "duration_s = 150.0\n[[segment]]",
        ),
        &[
            "at rest (static and sway segments from a standing start) for 120 s only",
            "method = \"gnss\"",
        ],
    );
    bad(
        "align-gnss-no-receiver",
        &with("method = \"kalman\"", "method = \"gnss\""),
        &["method `gnss` aligns on the receiver's fixes; add a [gnss] table"],
    );
    bad(
        "align-base-motion",
        &with("method = \"kalman\"", "method = \"analytic\"\nbase_motion_m = 0.1"),
        &["`base_motion_m` is the Kalman alignment's measurement σ; method `analytic` does not use it"],
    );
    bad(
        "align-times",
        &format!("{ALIGN_RUN}[output]\ntimes_s = [60, 200]\n"),
        &[
            "[output] `times_s` holds 60, before navigation starts",
            "allowed: times >= 120 s",
        ],
    );
    bad(
        "align-initial-attitude",
        &format!("{ALIGN_RUN}[nav.initial_error]\nattitude_arcsec = [10, 0, 0]\n"),
        &["[nav.initial_error] `attitude_arcsec` and [alignment] both set the initial attitude"],
    );
    bad(
        "align-pole",
        &with("lat_deg = 34.0", "lat_deg = 89.5"),
        &["cannot find the heading: beyond ±89°"],
    );
    // A window as long as the whole run leaves nothing to navigate.
    let whole = "name = \"w\"\n[initial]\nlat_deg = 34.0\nlon_deg = 108.9\n[imu]\nrate_hz = 100.0\n\
                 [alignment]\nduration_s = 30.0\n[[segment]]\nkind = \"static\"\nduration_s = 30.0\n";
    bad(
        "align-whole-run",
        whole,
        &["[alignment] `duration_s` = 30 s leaves no time to navigate: the scenario lasts 30 s"],
    );
}
