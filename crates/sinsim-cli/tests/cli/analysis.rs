//! The analysis commands: coning, sculling, Monte Carlo, covariance and the validation report.

use super::*;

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
        let o = sinsim_ok(&[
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
        let o = sinsim_ok(&[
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
    let o = sinsim_ok(&[
        "covariance",
        &path,
        "--runs",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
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
    sinsim_ok(&[
        "validate",
        "--quick",
        "--runs",
        "16",
        "--out",
        out.to_str().unwrap(),
    ]);
    let md = fs::read_to_string(out.join("validation.md")).unwrap();
    for section in [
        "## 1. The navigation solution on exact data",
        "## 2. The attitude algorithm under classical coning",
        "## 3. The velocity algorithm under classical sculling",
        "## 4. Inertial error dynamics with closed forms",
        "## 5. Monte Carlo against the linear covariance analysis",
        "| `tactical-flight` |",
        "Earth-rate coupling, Up gyro bias",
        "## 6. GNSS/INS: an honest covariance",
        "### The outage protocol of KF-GINS",
        "## 7. Initial alignment",
        "**A swaying base**",
        "## 8. Monte Carlo bookkeeping",
    ] {
        assert!(md.contains(section), "missing {section}");
    }
    assert!(!md.contains("NaN") && !md.contains("inf"));
    for f in [
        "closed_forms.png",
        "closed_forms.svg",
        "covariance.png",
        "fusion-nees.png",
        "fusion-outages.png",
    ] {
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
