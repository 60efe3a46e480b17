//! Bad input: exit code 2, the place and the rule, and nothing half-written.

use super::*;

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
        &[
            ":18:1: segment 2:",
            "key `bank_deg` does not apply to a `turn` segment; its keys are: kind, label, direction",
        ],
    );
    bad(
        "missing",
        &BASE.replace("angle_deg = 30.0\n", ""),
        &[":12: segment 2", "needs `angle_deg`"],
    );
    bad(
        "type",
        &BASE.replace("duration_s = 3.0", "duration_s = \"3\""),
        &[
            ":16:",
            "(turn) `duration_s` must be a number, not the string \"3\"",
        ],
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
    assert!(
        err.contains("segment 1: the trajectory reaches latitude 89.99"),
        "{err}"
    );
    assert!(!out.exists(), "output directory left behind");
    // `check` refuses it too, before anything runs (at the first of its 1 Hz samples past the limit).
    let c = sinsim(&["check", &path]);
    assert_eq!(c.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&c.stderr)
        .contains("segment 1: the trajectory reaches latitude 89.99"));
    // So is a scenario shorter than one sample interval.
    let short = write(
        &dir,
        "[initial]\nlat_deg = 10\nlon_deg = 0\n[imu]\nrate_hz = 100\n[[segment]]\nkind = \"static\"\nduration_s = 0.005\n",
    );
    for cmd in ["run", "check"] {
        let o = sinsim(
            &[cmd, &short, "--out", out.to_str().unwrap()][..if cmd == "run" { 4 } else { 2 }],
        );
        assert_eq!(o.status.code(), Some(2), "{cmd}");
        assert!(String::from_utf8_lossy(&o.stderr)
            .contains("lasts 0.005 s, shorter than one IMU sample interval (1/100 s)"));
    }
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

/// SIGINT, SIGTERM, SIGHUP and SIGQUIT stop a run that writes as it goes: exit 130, 143, 129 and 131, a
/// line on stderr, and nothing left of this run — neither the partial files nor the directories it
/// created for them (HUP and QUIT left `.partial.*` files and the directory).
#[test]
fn interrupts_stop_and_remove_the_partial_output() {
    if !Path::new("/bin/kill").exists() && !Path::new("/usr/bin/kill").exists() {
        skipped("no kill command");
        return;
    }
    for (signal, code) in [("INT", 130), ("TERM", 143), ("HUP", 129), ("QUIT", 131)] {
        let dir = tmp(&format!("interrupt-{signal}"));
        // Two hours at 1 kHz: seconds of work, so the signal comes mid-run.
        let scen = write(
            &dir,
            "[initial]\nlat_deg = 30\nlon_deg = 100\nspeed_mps = 20\n[imu]\nrate_hz = 1000\n\
             [[segment]]\nkind = \"uniform\"\nduration_s = 7200\n",
        );
        let out = dir.join("nest").join("out");
        let child = Command::new(env!("CARGO_BIN_EXE_sinsim"))
            .args(["run", &scen, "--no-plots", "--out", out.to_str().unwrap()])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Wait until the run is writing its partial files.
        let started = std::time::Instant::now();
        while !out.join(".partial.truth.csv").exists() {
            assert!(
                started.elapsed().as_secs() < 20,
                "the run did not start writing"
            );
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        std::thread::sleep(std::time::Duration::from_millis(200));
        let sent = Command::new("kill")
            .arg(format!("-{signal}"))
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(sent.success());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{signal}: {err}");
        assert!(
            err.contains(&format!("interrupted by SIG{signal}")),
            "{err}"
        );
        assert!(
            !dir.join("nest").exists(),
            "{signal}: the directories it created are left"
        );
        fs::remove_dir_all(&dir).unwrap();
    }
}

/// A SIGINT while `nav` waits for its input (a FIFO whose writer stalls) is not lost when the input
/// then ends: exit 130 and nothing written (it carried on and exited 0 with full outputs).
#[test]
fn a_signal_during_a_stalled_read_is_not_lost() {
    let dir = tmp("fifo-signal");
    let fifo = dir.join("imu.csv");
    if !Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        skipped("no mkfifo here");
        return;
    }
    let out = dir.join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_sinsim"))
        .args([
            "nav",
            "--imu",
            fifo.to_str().unwrap(),
            "--format",
            "csv",
            "--init",
            "30,100,0,0,0,0,0,0,0",
            "--no-plots",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut w = fs::OpenOptions::new().write(true).open(&fifo).unwrap();
    use std::io::Write as _;
    let mut text =
        "t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps\n".to_string();
    for k in 1..=100 {
        text += &format!("{},0,0,0,0,0,0.0980665\n", k as f64 * 0.01);
    }
    w.write_all(text.as_bytes()).unwrap();
    w.flush().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(300));
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    std::thread::sleep(std::time::Duration::from_millis(100));
    let mut rest = String::new();
    for k in 101..=200 {
        rest += &format!("{},0,0,0,0,0,0.0980665\n", k as f64 * 0.01);
    }
    let _ = w.write_all(rest.as_bytes());
    drop(w);
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(!out.exists(), "nothing written");
    fs::remove_dir_all(&dir).unwrap();
}

/// Bad output paths and absurd work are bad arguments (exit 2, one line); a failing run removes every
/// directory it created, not only the last; `--seed` is the seed the summary reports everywhere.
#[test]
fn bad_output_paths_work_ceilings_and_the_seed() {
    let dir = tmp("outpaths");
    let scen = write(&dir, BASE);
    // An existing file, and /dev/null, where the output directory should be.
    let file = dir.join("a-file");
    fs::write(&file, "x").unwrap();
    for out in [file.to_str().unwrap(), "/dev/null"] {
        let o = sinsim(&["run", &scen, "--out", out]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{out}: {err}");
        assert!(err.contains("exists and is not a directory"), "{err}");
    }
    assert_eq!(fs::read_to_string(&file).unwrap(), "x");
    // A run that fails mid-way (the pole) removes nest/a/b/c and the parents it made.
    let pole = write(
        &tmp("outpaths-pole"),
        "[initial]\nlat_deg = 89.98\nlon_deg = 0\nspeed_mps = 300\n[[segment]]\nkind = \"uniform\"\nduration_s = 60\n",
    );
    let nested = dir.join("nest/a/b/c");
    let o = sinsim(&["run", &pole, "--out", nested.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!dir.join("nest").exists());
    // Work beyond any real use is refused before anything is written.
    let endless = write(
        &tmp("outpaths-endless"),
        "[initial]\nlat_deg = 10\nlon_deg = 0\n[[segment]]\nkind = \"static\"\nduration_s = 1e9\n",
    );
    for cmd in ["check", "run"] {
        let o = sinsim(
            &[
                cmd,
                &endless,
                "--out",
                dir.join("endless").to_str().unwrap(),
            ][..if cmd == "run" { 4 } else { 2 }],
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
        assert!(
            err.contains("integration steps; allowed: at most 1e10"),
            "{err}"
        );
    }
    assert!(!dir.join("endless").exists());
    // A phase of 1e308 s is refused by the planner already.
    let forever = write(
        &tmp("outpaths-forever"),
        "[initial]\nlat_deg = 10\nlon_deg = 0\n[[segment]]\nkind = \"static\"\nduration_s = 1e308\n",
    );
    let o = sinsim(&["check", &forever]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("allowed: at most 1e9 s per phase"));
    // A scenario file too large to be one.
    let big = dir.join("big.toml");
    fs::write(&big, " ".repeat(17 << 20)).unwrap();
    let o = sinsim(&["check", big.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("allowed: at most 16 MB"));
    // --seed: one seed in the summary.
    let out = dir.join("seeded");
    sinsim_ok(&[
        "run",
        &scen,
        "--seed",
        "99",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    let s = summary_json(&out);
    assert_eq!(s["seed"], 99);
    assert_eq!(s["imu_errors"]["seed"], 99);
    fs::remove_dir_all(&dir).unwrap();
}

/// Finite but absurd numbers (each once wrote NaN or 1e295 with exit 0) are refused with the range.
#[test]
fn absurd_numbers_are_refused_with_their_range() {
    let with = |extra: &str| format!("{BASE}{extra}");
    bad(
        "tau",
        &with("[nav]\nvertical = \"damped\"\nvertical_time_constant_s = 1e-320\n"),
        &["`vertical_time_constant_s` = 1e-320 is out of range; allowed: 0.1 to 1e6 seconds"],
    );
    bad(
        "initial-attitude",
        &with("[nav.initial_error]\nattitude_arcsec = [1e308, 0, 0]\n"),
        &["`attitude_arcsec` holds 1e308; allowed: each of [E, N, U] within ±648000"],
    );
    bad(
        "scale",
        &BASE.replace(
            "rate_hz = 100.0",
            "rate_hz = 100.0\n[imu.gyro]\nscale_ppm = 1e308",
        ),
        &["[imu.gyro] `scale_ppm` = 1e308 is out of range; allowed: |scale_ppm| <= 100000"],
    );
    let dir = tmp("absurd-flags");
    let imu = dir.join("imu.csv");
    fs::write(
        &imu,
        "t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps\n0.01,0,0,0,0,0,0.098\n0.02,0,0,0,0,0,0.098\n",
    )
    .unwrap();
    let imu = imu.to_str().unwrap();
    let out = dir.join("o");
    let out = out.to_str().unwrap();
    for (flag, value, expect) in [
        ("--init", "34,108,1e308,0,0,0,0,0,0", "height 100000000"),
        ("--init", "34,108,0,1e308,0,0,0,0,0", "velocity"),
        ("--gyro-bias", "1e308,0,0", "allowed: each within ±10 rad/s"),
        (
            "--accel-bias",
            "0,1e308,0",
            "allowed: each within ±1000 m/s²",
        ),
        ("--mount", "1e308,0,0", "allowed: each within ±π rad"),
    ] {
        let mut args = vec!["nav", "--imu", imu, "--out", out];
        if flag != "--init" {
            args.extend(["--init", "34,108,0,0,0,0,0,0,0"]);
        }
        let arg = format!("{flag}={value}");
        args.push(&arg);
        let o = sinsim(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag}: {err}");
        let expect = if expect.starts_with("height") {
            "out of range; allowed -10000 to 100000 m"
        } else {
            expect
        };
        assert!(err.contains(expect), "{flag}: {err}");
        assert!(!dir.join("o").exists());
    }
    for (cmd, args, expect) in [
        (
            "coning",
            vec![
                "--half-angle-deg",
                "1e300",
                "--freq-hz",
                "10",
                "--rate-hz",
                "200",
            ],
            "allowed 0 < half-angle < 90",
        ),
        (
            "sculling",
            vec![
                "--half-angle-deg",
                "2",
                "--freq-hz",
                "1e9",
                "--rate-hz",
                "200",
            ],
            "allowed below",
        ),
        (
            "coning",
            vec![
                "--half-angle-deg",
                "2",
                "--freq-hz",
                "10",
                "--rate-hz",
                "200",
                "--duration-s",
                "1e9",
            ],
            "allowed: at most 1e8",
        ),
    ] {
        let mut a = vec![cmd];
        a.extend(args);
        let o = sinsim(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
        assert!(err.contains(expect), "{cmd}: {err}");
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// A full disk (a 512 kB tmpfs, where the machine lets a root user mount one): exit 1, the file named in
/// the message, and nothing left on the disk.
#[test]
fn a_full_disk_names_the_file_and_leaves_nothing() {
    let dir = tmp("fulldisk");
    let mnt = dir.join("tiny");
    fs::create_dir_all(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args([
            "-t",
            "tmpfs",
            "-o",
            "size=512k",
            "tmpfs",
            mnt.to_str().unwrap(),
        ])
        .output()
        .is_ok_and(|o| o.status.success());
    if !mounted {
        skipped("cannot mount a small tmpfs here (needs root and mount rights)");
        fs::remove_dir_all(&dir).unwrap();
        return;
    }
    let out = mnt.join("out");
    let o = sinsim(&["run", "--no-plots", "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    let left: Vec<_> = fs::read_dir(&mnt).unwrap().collect();
    let _ = Command::new("umount").arg(&mnt).status();
    assert_eq!(o.status.code(), Some(1), "{err}");
    // Which file meets the full disk first depends on how the writes interleave; the message names it.
    assert!(
        ["truth", "imu_ideal", "imu", "nav", "errors"]
            .iter()
            .any(|f| err.contains(&format!(
                "writing {}: No space",
                out.join(format!("{f}.csv")).display()
            ))),
        "{err}"
    );
    assert!(err.contains("No space left on device"), "{err}");
    assert!(left.is_empty(), "left on the disk: {left:?}");
    // The other writers name their file too, in words (they said only "No space left on device", and
    // a figure's backend error was a chain of debug structures).
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let st = dir.join("st");
    sinsim_ok(&[
        "run",
        examples.join("static.toml").to_str().unwrap(),
        "--rate-hz",
        "10",
        "--no-plots",
        "--out",
        st.to_str().unwrap(),
    ]);
    let imu = st.join("imu.csv");
    for (args, file) in [
        (vec!["allan", imu.to_str().unwrap()], "allan"),
        (
            vec![
                "montecarlo",
                examples
                    .join("car.toml")
                    .to_str()
                    .unwrap()
                    .to_string()
                    .leak(),
                "--runs",
                "3",
            ],
            "mc_stats.csv",
        ),
        (
            vec![
                "covariance",
                examples
                    .join("tactical-flight.toml")
                    .to_str()
                    .unwrap()
                    .to_string()
                    .leak(),
            ],
            "cov_stats.csv",
        ),
    ] {
        let mounted = Command::new("mount")
            .args([
                "-t",
                "tmpfs",
                "-o",
                "size=64k",
                "tmpfs",
                mnt.to_str().unwrap(),
            ])
            .status()
            .is_ok_and(|s| s.success());
        assert!(mounted);
        let out = mnt.join("o");
        let mut all = args.clone();
        all.extend(["--out", out.to_str().unwrap()]);
        let o = sinsim(&all);
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        let left: Vec<_> = fs::read_dir(&mnt).unwrap().collect();
        let _ = Command::new("umount").arg(&mnt).status();
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(&format!("{}", out.display())) && err.contains(file),
            "{args:?}: {err}"
        );
        assert!(
            err.contains("No space left on device") && !err.contains("Error("),
            "{err}"
        );
        assert!(left.is_empty(), "{args:?} left: {left:?}");
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// Standard output that cannot be written (`/dev/full`): exit 1, saying that standard output failed.
#[test]
fn a_failed_standard_output_is_said() {
    let Ok(full) = fs::OpenOptions::new().write(true).open("/dev/full") else {
        skipped("no /dev/full here");
        return;
    };
    let dir = tmp("devfull");
    let o = Command::new(env!("CARGO_BIN_EXE_sinsim"))
        .args(["example"])
        .stdout(full)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("writing to standard output"), "{err}");
    fs::remove_dir_all(&dir).unwrap();
}

/// A `sway` segment: a moving vehicle, heave not at rest at the end, amplitudes and periods out of
/// range, and heave without its period are each refused with the segment and the rule.
#[test]
fn bad_sway_segments_exit_2() {
    let at_rest = |seg: &str| {
        format!(
            "name = \"t\"\n[initial]\nlat_deg = 34.0\nlon_deg = 101.0\n[imu]\nrate_hz = 100.0\n\
             [[segment]]\nkind = \"sway\"\n{seg}\n"
        )
    };
    bad(
        "sway-moving",
        &BASE.replace(
            "kind = \"uniform\"\nduration_s = 2.0",
            "kind = \"sway\"\nduration_s = 2.0\namplitude_deg = [1, 1, 1]\nperiod_s = [5, 5, 5]",
        ),
        &["segment 1", "needs the vehicle at rest", "100 m/s"],
    );
    bad(
        "sway-heave",
        &at_rest("duration_s = 10.0\namplitude_deg = [1, 1, 1]\nperiod_s = [5, 5, 5]\nheave_m = 0.5\nheave_period_s = 3.0"),
        &["whole number of heave periods", "e.g. duration_s = 9"],
    );
    bad(
        "sway-amplitude",
        &at_rest("duration_s = 10.0\namplitude_deg = [1, 45, 1]\nperiod_s = [5, 5, 5]"),
        &[
            "`amplitude_deg` roll = 45 is out of range",
            "0 <= amplitude <= 30 deg",
        ],
    );
    bad(
        "sway-period",
        &at_rest("duration_s = 10.0\namplitude_deg = [1, 1, 1]\nperiod_s = [5, 0, 5]"),
        &["`period_s` roll = 0 is out of range"],
    );
    bad(
        "sway-heave-period",
        &at_rest(
            "duration_s = 10.0\namplitude_deg = [1, 1, 1]\nperiod_s = [5, 5, 5]\nheave_m = 0.5",
        ),
        &["`heave_m` needs `heave_period_s`"],
    );
    bad(
        "sway-missing",
        &at_rest("duration_s = 10.0\namplitude_deg = [1, 1, 1]"),
        &["needs `period_s`"],
    );
}

/// A file without line ends (`/dev/zero`, a binary dump) is refused at its first megabyte, as IMU,
/// GNSS, reference or scenario file, with exit 2 and the file's name, instead of reading gigabytes
/// until the allocator aborts; a seed beyond what a scenario file holds is refused by every command at
/// parse (it panicked in `montecarlo`); a fix file with lone carriage returns is refused, not read as
/// one fix.
#[test]
fn endless_lines_and_seeds_out_of_range_are_refused_at_once() {
    let dir = tmp("endless");
    let out = dir.join("o");
    let zero = "/dev/zero";
    let mut cases: Vec<Vec<&str>> = vec![vec!["check", zero], vec!["run", zero]];
    if Path::new(zero).exists() {
        cases.extend([
            vec!["nav", "--imu", zero, "--init", "30,100,0,0,0,0,0,0,0"],
            vec![
                "nav",
                "--imu",
                zero,
                "--format",
                "kfgins",
                "--init",
                "30,100,0,0,0,0,0,0,0",
            ],
            vec!["allan", zero],
            vec!["fuse", "--imu", zero, "--gnss", zero],
            vec!["diagnose", "--imu", zero, "--reference", zero],
        ]);
    } else {
        skipped("no /dev/zero here");
        cases.clear();
    }
    for mut args in cases {
        if args[0] != "check" {
            args.extend(["--out", out.to_str().unwrap()]);
        }
        let o = sinsim(&args);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains("/dev/zero"), "{args:?}: {e}");
        assert!(
            e.contains("a line longer than 1 MiB") || e.contains("larger than 16 MiB"),
            "{args:?}: {e}"
        );
        assert!(!out.exists());
    }
    let scenario = dir.join("s.toml");
    fs::write(&scenario, BASE).unwrap();
    for cmd in ["run", "montecarlo"] {
        let o = sinsim(&[
            cmd,
            scenario.to_str().unwrap(),
            "--seed",
            "9223372036854775808",
            "--out",
            out.to_str().unwrap(),
        ]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {e}");
        assert!(e.contains("9223372036854775807"), "{cmd}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    sinsim_ok(&[
        "run",
        scenario.to_str().unwrap(),
        "--seed",
        "9223372036854775807",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    let cr = dir.join("cr.pos");
    fs::write(&cr, "1 30 114 20 0.2 0.1 0.3\r2 30 114 20 0.2 0.1 0.3\r").unwrap();
    let o = sinsim(&[
        "fuse",
        "--imu",
        out.join("imu.csv").to_str().unwrap(),
        "--gnss",
        cr.to_str().unwrap(),
        "--init",
        "34,101,100,0,100,0,0,0,0",
        "--out",
        dir.join("cr").to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("carriage return"), "{e}");
    fs::remove_dir_all(&dir).unwrap();
}

/// `check` refuses what `run` would refuse from the scenario alone: a smoother over 100 kHz fixes
/// would keep gigabytes (it passed `check` and failed in `run`).
#[test]
fn check_refuses_what_run_would() {
    let dir = tmp("check-run");
    let s = "name = \"fast\"\n[initial]\nlat_deg = 30.0\nlon_deg = 100.0\nspeed_mps = 10.0\n[imu]\n\
             rate_hz = 100000.0\n[gnss]\npreset = \"rtk\"\nrate_hz = 100000.0\n[fusion]\nsmoother = true\n\
             [[segment]]\nkind = \"uniform\"\nduration_s = 60.0\n";
    let path = dir.join("fast.toml");
    fs::write(&path, s).unwrap();
    for cmd in ["check", "run"] {
        let mut args = vec![cmd, path.to_str().unwrap()];
        let out = dir.join("o");
        if cmd == "run" {
            args.extend(["--out", out.to_str().unwrap()]);
        }
        let o = sinsim(&args);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {e}");
        assert!(e.contains("would keep") && e.contains("GB"), "{cmd}: {e}");
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// `imu --out PATH` replaces a regular file only: a symbolic link, a directory or a FIFO at PATH is
/// refused (exit 2) and left as it was.
#[test]
fn imu_out_replaces_only_a_regular_file() {
    let dir = tmp("imu-out");
    let scenario = dir.join("s.toml");
    fs::write(&scenario, BASE).unwrap();
    let run = dir.join("run");
    sinsim_ok(&[
        "run",
        scenario.to_str().unwrap(),
        "--no-plots",
        "--out",
        run.to_str().unwrap(),
    ]);
    let ideal = run.join("imu_ideal.csv");
    let target = dir.join("target.csv");
    fs::write(&target, "keep").unwrap();
    let link = dir.join("link.csv");
    #[cfg(unix)]
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let fifo = dir.join("fifo.csv");
    let made_fifo = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success());
    let mut outs = vec![(dir.clone(), "a directory")];
    if link.exists() {
        outs.push((link.clone(), "a symbolic link"));
    }
    if made_fifo {
        outs.push((fifo.clone(), "a special file"));
    }
    for (out, kind) in outs {
        let o = sinsim(&[
            "imu",
            ideal.to_str().unwrap(),
            "--scenario",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(e.contains(kind), "{e}");
    }
    assert_eq!(fs::read_to_string(&target).unwrap(), "keep");
    // A regular file is replaced.
    let plain = dir.join("plain.csv");
    fs::write(&plain, "old").unwrap();
    sinsim_ok(&[
        "imu",
        ideal.to_str().unwrap(),
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        plain.to_str().unwrap(),
    ]);
    assert!(fs::read_to_string(&plain).unwrap().starts_with("t_s,"));
    fs::remove_dir_all(&dir).unwrap();
}

/// A sway of 0.01 s periods takes 20 000 integration steps a second at any rate: the work ceiling
/// counts them (a long one passed it and `check` then ran for hours), and `check` refuses at once.
#[test]
fn the_work_ceiling_counts_a_fast_sway() {
    let dir = tmp("sway-work");
    let s = "name = \"sway\"\n[initial]\nlat_deg = 30.0\nlon_deg = 100.0\n[imu]\nrate_hz = 100.0\n\
             [[segment]]\nkind = \"sway\"\nduration_s = 1000000.0\namplitude_deg = [1.0, 0.0, 0.0]\n\
             period_s = [0.01, 1.0, 1.0]\n";
    let path = dir.join("sway.toml");
    fs::write(&path, s).unwrap();
    let o = sinsim(&["check", path.to_str().unwrap()]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("integration steps") && e.contains("2.000e10"),
        "{e}"
    );
    // Under the ceiling, `check` does not fly a sway that never leaves its place (2e9 steps, most of
    // an hour, before), and still refuses a start beyond the pole limit.
    let s = s.replace("1000000.0", "100000.0");
    fs::write(&path, &s).unwrap();
    let o = sinsim(&["check", path.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    fs::write(&path, s.replace("30.0", "89.995")).unwrap();
    let o = sinsim(&["check", path.to_str().unwrap()]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("latitude 89.9950° at t = 0 s"), "{e}");
    fs::remove_dir_all(&dir).unwrap();
}

/// The commands that compute first and write at the end stop on a signal too, leaving nothing: a Monte
/// Carlo stopped mid-way exits 130 without the output directory it would have made (it left an empty
/// one), and `allan` stopped while its input stalls exits 143 the same way.
#[test]
fn computing_commands_stop_on_a_signal_and_leave_nothing() {
    if !Path::new("/bin/kill").exists() && !Path::new("/usr/bin/kill").exists() {
        skipped("no kill command");
        return;
    }
    let kill = |signal: &str, child: &std::process::Child| {
        let sent = Command::new("kill")
            .arg(format!("-{signal}"))
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(sent.success());
    };
    let dir = tmp("interrupt-mc");
    let out = dir.join("nest").join("mc");
    let child = Command::new(env!("CARGO_BIN_EXE_sinsim"))
        .args(["montecarlo", "--runs", "100000", "--no-plots", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    kill("INT", &child);
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted by SIGINT"), "{err}");
    assert!(!dir.join("nest").exists(), "the directories are left");

    let fifo = dir.join("imu.csv");
    if !Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        skipped("no mkfifo here");
        return;
    }
    let out = dir.join("allan");
    let child = Command::new(env!("CARGO_BIN_EXE_sinsim"))
        .args([
            "allan",
            fifo.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut w = fs::OpenOptions::new().write(true).open(&fifo).unwrap();
    use std::io::Write as _;
    let mut text =
        "t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps\n".to_string();
    for k in 1..=100 {
        text += &format!("{},0,0,0,0,0,0.0980665\n", k as f64 * 0.01);
    }
    w.write_all(text.as_bytes()).unwrap();
    w.flush().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(300));
    kill("TERM", &child);
    let o = child.wait_with_output().unwrap();
    drop(w);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(143), "{err}");
    assert!(!out.exists(), "the output directory is left");
    fs::remove_dir_all(&dir).unwrap();
}

/// `start_utc` (the UTC instant of t = 0): `check` prints it with GPS time, `run` writes it into
/// summary.json (2026-03-01T06:00:00Z is GPS week 2408, 21 618 s: worked in `time.rs`'s test), and a
/// time without its Z, or not a time, is refused with its line and what is allowed.
#[test]
fn start_utc_is_read_checked_and_reported() {
    let dir = tmp("start-utc");
    let body =
        "[initial]\nlat_deg = 30\nlon_deg = 100\n[[segment]]\nkind = \"static\"\nduration_s = 2\n";
    let good = dir.join("good.toml");
    fs::write(
        &good,
        format!("start_utc = \"2026-03-01T06:00:00Z\"\n{body}"),
    )
    .unwrap();
    let o = sinsim(&["check", good.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        out.contains(
            "starts 2026-03-01T06:00:00Z (GPS week 2408, time of week 21618 s; GPS − UTC 18 s)"
        ),
        "{out}"
    );
    let run = dir.join("run");
    let o = sinsim(&[
        "run",
        good.to_str().unwrap(),
        "--no-plots",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["start"]["utc"], "2026-03-01T06:00:00Z");
    assert_eq!(summary["start"]["gps_week"], 2408);
    assert_eq!(summary["start"]["gps_tow_s"], 21618.0);
    for (value, says) in [
        ("\"2026-03-01 06:00\"", "does not end in Z"),
        ("\"2026-02-30T00:00:00Z\"", "is not a valid time"),
        ("5", "must be a string"),
    ] {
        let bad = dir.join("bad.toml");
        fs::write(&bad, format!("name = \"x\"\nstart_utc = {value}\n{body}")).unwrap();
        let o = sinsim(&["check", bad.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{value}: {err}");
        assert!(
            err.contains("bad.toml:2") && err.contains(says),
            "{value}: {err}"
        );
    }
    fs::remove_dir_all(&dir).unwrap();
}
