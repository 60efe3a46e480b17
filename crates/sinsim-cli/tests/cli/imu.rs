//! `sinsim imu` and `sinsim allan`: the error model applied to increment files, and the Allan deviation.

use super::*;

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
    let summary: serde_json::Value = summary_json(&a);
    assert_eq!(summary["imu_errors"]["preset"], "tactical");
    assert_eq!(summary["imu_errors"]["seed"], 0);

    // `sinsim imu` on the ideal file reproduces run's imu.csv byte for byte.
    let again = dir.join("again.csv");
    sinsim_ok(&[
        "imu",
        a.join("imu_ideal.csv").to_str().unwrap(),
        "--scenario",
        &path,
        "--out",
        again.to_str().unwrap(),
    ]);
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
    sinsim_ok(&[
        "allan",
        out.join("imu.csv").to_str().unwrap(),
        "--out",
        al.to_str().unwrap(),
    ]);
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
        skipped(&format!("{} not present", data.display()));
        return;
    }
    let dir = tmp("real");
    for (name, file) in [("rlg", &rlg), ("mems", &mems)] {
        let out = dir.join(name);
        sinsim_ok(&[
            "allan",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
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

/// The error model in effect (the preset with the file's keys) is shown by `check`, as keys, and written
/// to `summary.json`: the paper preset's 0.1 °/√h ARW replaced by the file's 0.2.
#[test]
fn effective_sensor_terms_in_check_and_summary() {
    let dir = tmp("effective");
    let text = BASE.replace(
        "rate_hz = 100.0",
        "rate_hz = 100.0\npreset = \"paper\"\n[imu.gyro]\narw_dpsh = 0.2",
    );
    let path = write(&dir, &text);
    let o = sinsim_ok(&["check", &path]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("IMU errors: preset paper with the file's keys, in effect:"),
        "{out}"
    );
    assert!(
        out.contains("[imu.gyro] bias_dph = [0.85, -0.5, 0.75]; arw_dpsh = [0.2, 0.2, 0.2]"),
        "{out}"
    );
    assert!(out.contains("[imu.accel] bias_mg = [1, 0.8, 1.2]"), "{out}");
    let run = dir.join("run");
    sinsim_ok(&["run", &path, "--no-plots", "--out", run.to_str().unwrap()]);
    let effective = &summary_json(&run)["imu_errors"]["effective"];
    assert_eq!(
        effective["gyro"]["arw_dpsh"],
        serde_json::json!([0.2, 0.2, 0.2])
    );
    assert_eq!(
        effective["accel"]["vrw_mg_psqrthz"],
        serde_json::json!([0.1, 0.1, 0.1])
    );
    fs::remove_dir_all(&dir).unwrap();
}
