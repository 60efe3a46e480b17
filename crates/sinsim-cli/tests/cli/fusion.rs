//! GNSS and fusion through the command: the files a user gets, `sinsim gnss` in both file sets, and
//! bad `[gnss]`/`[fusion]` input (exit 2, the place, nothing written).

use super::*;

/// BASE (7 s at 100 m/s, 100 Hz) with a receiver and a filter.
/// The truth's latitude at t = 0 [deg].
fn y_lat0(run: &Path) -> f64 {
    csv(&run.join("truth.csv")).1[0][1]
}

fn aided(gnss: &str, fusion: &str) -> String {
    format!("{BASE}\n[gnss]\n{gnss}\n[fusion]\n{fusion}\n")
}

#[test]
fn run_with_gnss_and_fusion_writes_the_aided_files() {
    let dir = tmp("fusion-run");
    let path = write(
        &dir,
        &aided(
            "preset = \"rtk\"\nrate_hz = 10.0\nvelocity_sigma_mps = 0.05\nlever_arm_m = [0.0, 1.0, 1.0]\n\
             outages = [[2.0, 3.0]]",
            "smoother = true",
        ),
    );
    let out = dir.join("out");
    let o = sinsim_ok(&["run", &path, "--out", out.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("GNSS/INS: 61 fixes used"), "{text}");
    assert!(
        text.contains("outage 2–3 s: largest horizontal drift"),
        "{text}"
    );
    // 10 Hz over 7 s is 70 fixes, less the 9 strictly inside (2, 3); the one at 7 s is the last sample.
    let (head, rows) = csv(&out.join("gnss.csv"));
    assert_eq!(
        head,
        "t_s,lat_deg,lon_deg,h_m,vE_mps,vN_mps,vU_mps,sigma_E_m,sigma_N_m,sigma_U_m"
            .split(',')
            .collect::<Vec<_>>()
    );
    assert_eq!(rows.len(), 61);
    assert!(rows.iter().all(|r| !(r[0] > 2.0 && r[0] < 3.0)));
    // The antenna is 1 m up: while the vehicle is level its height is the IMU's plus 1 m, to the RTK
    // noise (σ_U = 2 cm; 6σ); banked 60.7° in the turn, cos 60.7° = 0.489 m.
    let (_, truth) = csv(&out.join("truth.csv"));
    for r in &rows {
        let k = (r[0] * 100.0).round() as usize;
        let up = truth[k][8].to_radians().cos() * truth[k][7].to_radians().cos();
        assert!(
            (r[3] - (truth[k][3] + up)).abs() < 0.12,
            "{r:?} vs {:?}",
            truth[k]
        );
    }
    let (fh, fused) = csv(&out.join("fused.csv"));
    assert_eq!(fh.len(), 16);
    assert_eq!(
        &fh[10..],
        ["bg_x_dph", "bg_y_dph", "bg_z_dph", "ba_x_ug", "ba_y_ug", "ba_z_ug"]
    );
    let (eh, errors) = csv(&out.join("fused_errors.csv"));
    assert_eq!(eh.len(), 23);
    assert_eq!(eh[22], "sigma_pos_U_m");
    assert_eq!(fused.len(), errors.len());
    // An ideal IMU and RTK: the fused position error stays within a few of the filter's σ.
    for r in &errors {
        for (e, s) in [(r[7], r[20]), (r[8], r[21]), (r[9], r[22])] {
            assert!(e.abs() < 5.0 * s + 1e-3, "t = {}: error {e} vs σ {s}", r[0]);
        }
    }
    let (_, smoothed) = csv(&out.join("smoothed_errors.csv"));
    assert_eq!(smoothed.len(), errors.len());
    let s = summary_json(&out);
    assert_eq!(s["fusion"]["fixes_used"], 61);
    assert_eq!(
        s["fusion"]["filter"]["outages"].as_array().unwrap().len(),
        1
    );
    assert!(s["fusion"]["smoother_errors"].is_object());
    for f in ["gnss.csv", "fused.csv", "smoothed_errors.csv", "fusion.png"] {
        assert!(s["files"].as_array().unwrap().iter().any(|x| x == f), "{f}");
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// `states = 21` and a single-point receiver: the scale-factor columns in fused.csv and smoothed.csv,
/// the summary's final scale factors against the realized ones (the fixed part plus the run's turn-on
/// draw), and the receiver-error estimate.
#[test]
fn scale_factor_states_and_receiver_error_reach_the_files() {
    let dir = tmp("fusion-21");
    let text = format!(
        "{}\n[imu.gyro]\nscale_ppm = 200\nturn_on_scale_ppm = 500\n[imu.accel]\nturn_on_scale_ppm = 300\n",
        aided("preset = \"spp\"\nrate_hz = 5.0", "states = 21\nsmoother = true")
    );
    let path = write(&dir, &text);
    let out = dir.join("out");
    sinsim_ok(&["run", &path, "--out", out.to_str().unwrap(), "--no-plots"]);
    let scale_columns = [
        "sg_x_ppm", "sg_y_ppm", "sg_z_ppm", "sa_x_ppm", "sa_y_ppm", "sa_z_ppm",
    ];
    for f in ["fused.csv", "smoothed.csv"] {
        let (head, rows) = csv(&out.join(f));
        assert_eq!(head.len(), 22, "{f}");
        assert_eq!(&head[16..], scale_columns, "{f}");
        assert!(rows.iter().all(|r| r.iter().all(|x| x.is_finite())), "{f}");
    }
    let s = summary_json(&out);
    let f = &s["fusion"];
    assert_eq!(
        f["states"], 24,
        "21 states and three for the SPP receiver's correlated error"
    );
    assert_eq!(f["receiver_error_estimate_m"].as_array().unwrap().len(), 3);
    let sf = &f["final_scale_factors"];
    let num = |k: &str, i: usize| sf[k][i].as_f64().unwrap();
    for i in 0..3 {
        // The truth is 200 ppm plus a draw of σ 500 ppm: within 5σ of 200.
        assert!((num("gyro_true_ppm", i) - 200.0).abs() < 2500.0, "{sf}");
        assert!(
            num("gyro_true_ppm", i) != 200.0,
            "the turn-on draw is added"
        );
        // The filter's σ starts at √(200² + 500²) = 538.5 ppm and cannot grow (a random constant).
        assert!(num("gyro_sigma_ppm", i) <= 538.6, "{sf}");
        assert!(num("accel_sigma_ppm", i) <= 300.01, "{sf}");
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn gnss_command_writes_sinsim_and_kfgins_files() {
    let dir = tmp("gnss-cmd");
    let path = write(
        &dir,
        &format!("{BASE}\n[gnss]\npreset = \"dgnss\"\nrate_hz = 2.0\n"),
    );
    let a = dir.join("a");
    let o = sinsim_ok(&["gnss", &path, "--out", a.to_str().unwrap(), "--seed", "4"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("14 GNSS fixes"));
    let (head, rows) = csv(&a.join("gnss.csv"));
    assert_eq!(
        head.len(),
        7,
        "no velocity columns without velocity_sigma_mps"
    );
    assert_eq!(rows.len(), 14);
    // The same fixes as `run` with the same seed: the receiver's streams do not depend on the command.
    let r = dir.join("r");
    sinsim_ok(&[
        "run",
        &path,
        "--out",
        r.to_str().unwrap(),
        "--seed",
        "4",
        "--no-plots",
    ]);
    assert_eq!(read(&a.join("gnss.csv")), read(&r.join("gnss.csv")));
    let k = dir.join("k");
    sinsim_ok(&[
        "gnss",
        &path,
        "--out",
        k.to_str().unwrap(),
        "--format",
        "kfgins",
        "--seed",
        "4",
    ]);
    let pos = fs::read_to_string(k.join("gnss.pos")).unwrap();
    let lines: Vec<Vec<f64>> = pos
        .lines()
        .map(|l| l.split(' ').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(lines.len(), 14);
    for (p, c) in lines.iter().zip(&rows) {
        // t lat lon h σN σE σU against t lat lon h σE σN σU.
        assert_eq!(&p[..4], &c[..4]);
        assert_eq!((p[4], p[5], p[6]), (c[5], c[4], c[6]));
    }
    // imu.txt is the measured increments at 100 Hz, truth.nav the reference from t = 0.
    let imu = fs::read_to_string(k.join("imu.txt")).unwrap();
    assert_eq!(imu.lines().count(), 700);
    let truth = fs::read_to_string(k.join("truth.nav")).unwrap();
    assert_eq!(truth.lines().count(), 701);
    // Heading: the BASE vehicle flies north (yaw 0), then turns left 30°: NED heading 330°.
    let last: Vec<f64> = truth
        .lines()
        .last()
        .unwrap()
        .split(' ')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((last[10] - 330.0).abs() < 1e-6, "{last:?}");
    // A scenario without [gnss]: exit 2, nothing written.
    let plain = write(&dir, BASE);
    let n = dir.join("n");
    let o = sinsim(&["gnss", &plain, "--out", n.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("has no [gnss] table"));
    assert!(!n.exists());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_gnss_and_fusion_input_exits_2_with_the_place() {
    let g = |body: &str| format!("{BASE}\n[gnss]\n{body}\n");
    bad(
        "g-sigma",
        &g("position_sigma_m = 0.0"),
        &[":19:", "[gnss] `position_sigma_m` E = 0", "0 < σ"],
    );
    bad(
        "g-sigma-neg",
        &g("preset = \"spp\"\nposition_sigma_m = [1, -1, 1]"),
        &["`position_sigma_m` N = -1"],
    );
    bad(
        "g-rate",
        &g("preset = \"rtk\"\nrate_hz = 0"),
        &["`rate_hz` = 0", "the IMU rate (100 Hz)"],
    );
    bad(
        "g-rate-high",
        &g("preset = \"rtk\"\nrate_hz = 200"),
        &["`rate_hz` = 200"],
    );
    bad(
        "g-reversed",
        &g("preset = \"rtk\"\noutages = [[3.0, 2.0]]"),
        &["`outages` window 1 = [3, 2] ends before it starts"],
    );
    bad(
        "g-overlap",
        &g("preset = \"rtk\"\noutages = [[1.0, 3.0], [2.0, 4.0]]"),
        &[
            "window 2 = [2, 4] starts before window 1 ends",
            "do not overlap",
        ],
    );
    bad(
        "g-lever",
        &g("preset = \"rtk\"\nlever_arm_m = [0, 120, 0]"),
        &["`lever_arm_m` forward = 120 m", "100 m"],
    );
    bad(
        "g-preset",
        &g("preset = \"rtkk\""),
        &["unknown preset `rtkk`", "did you mean `rtk`"],
    );
    bad("g-none", &g("rate_hz = 1"), &["needs `preset`"]);
    bad("g-key", &g("preset = \"rtk\"\nlatency = 1"), &["latency"]);
    bad(
        "g-shape",
        &g("position_sigma_m = [1, 2]"),
        &["a number (all axes) or an array of three numbers"],
    );
    bad(
        "f-alone",
        &format!("{BASE}\n[fusion]\nsmoother = true\n"),
        &["[fusion] needs a GNSS receiver", "[gnss]"],
    );
    bad(
        "f-states",
        &aided("preset = \"rtk\"", "states = 12"),
        &["[fusion] `states` = 12 is not available; allowed: 15"],
    );
    bad(
        "f-sigma",
        &aided("preset = \"rtk\"", "initial_sigma_position_m = 0"),
        &["`initial_sigma_position_m` = 0 is out of range"],
    );
    bad(
        "f-noise",
        &aided("preset = \"rtk\"", "[fusion.noise]\narw_dph = 0.1"),
        &["[fusion.noise] has no key `arw_dph`", "arw_dpsh"],
    );
    bad(
        "f-gate",
        &aided("preset = \"rtk\"", "gate_probability = 0.1"),
        &["`gate_probability` = 0.1", "0.5 <= p <= 1"],
    );
    bad(
        "files",
        &format!("{BASE}\n[output]\nfiles = [\"nav\", \"fused\"]\n"),
        &["[output] `files` names `fused`, which needs a [fusion] filter"],
    );
}

/// A car whose sensor errors the 15-state filter models exactly (turn-on and Gauss–Markov biases, white
/// noise), RTK at 1 Hz with a lever arm and a 40 s outage, the filter starting from a drawn error.
const CONSISTENT_CAR: &str = r#"name = "consistent-car"
seed = 5
[initial]
lat_deg = 34.0
lon_deg = 108.0
height_m = 400.0
speed_mps = 20.0
[motion]
smoothing_s = 0.5
[imu]
rate_hz = 100.0
[imu.gyro]
turn_on_bias_dph = 4.0
bias_instability_dph = 0.5
correlation_s = 3600.0
arw_dpsh = 0.15
[imu.accel]
turn_on_bias_ug = 750.0
bias_instability_ug = 50.0
correlation_s = 3600.0
vrw_mps_psqrth = 0.07
[gnss]
preset = "rtk"
position_sigma_m = [0.05, 0.05, 0.1]
lever_arm_m = [0.3, 1.2, 1.5]
outages = [[90.0, 130.0]]
[fusion]
draw_initial_error = true
[[segment]]
kind = "uniform"
duration_s = 30.0
[[segment]]
kind = "turn"
direction = "left"
angle_deg = 90.0
duration_s = 15.0
roll_s = 1.0
[[segment]]
kind = "uniform"
duration_s = 60.0
[[segment]]
kind = "turn"
direction = "right"
angle_deg = 180.0
duration_s = 20.0
roll_s = 1.0
[[segment]]
kind = "uniform"
duration_s = 50.0
"#;

/// `sinsim montecarlo` on a scenario with fusion: nees.csv and nis.csv, with the run-averaged NEES of
/// every block inside the two-sided 95 % χ²(3N)/N band at ≥ 90 % of the times and the NIS inside its
/// band at ≥ 90 % of the fix epochs (the band from χ² quantiles: for N = 24, [2.101, 4.056]).
#[test]
fn montecarlo_of_a_fusion_scenario_proves_the_covariance_honest() {
    let dir = tmp("mc-fusion");
    let path = write(&dir, CONSISTENT_CAR);
    let out = dir.join("mc");
    let o = sinsim_ok(&[
        "montecarlo",
        &path,
        "--runs",
        "24",
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("filter consistency over 24 runs"), "{text}");
    let (head, rows) = csv(&out.join("nees.csv"));
    assert_eq!(
        head,
        ["t_s", "nees_pos", "nees_vel", "nees_att", "nees_lo", "nees_hi"]
    );
    let (lo, hi) = (rows[0][4], rows[0][5]);
    assert!(
        (lo - 2.101).abs() < 1e-3 && (hi - 4.056).abs() < 1e-3,
        "{lo} {hi}"
    );
    for b in 1..=3 {
        let inside = rows.iter().filter(|r| r[b] >= lo && r[b] <= hi).count();
        assert!(
            inside as f64 >= 0.9 * rows.len() as f64,
            "column {b}: {inside} of {}",
            rows.len()
        );
    }
    let (nh, nis) = csv(&out.join("nis.csv"));
    assert_eq!(nh, ["t_s", "nis", "dof", "nis_lo", "nis_hi"]);
    // 179 s of 1 Hz fixes (turns take their roll-in and roll-out seconds too) less the 39 inside (90, 130).
    assert_eq!(nis.len(), 179 - 39);
    let inside = nis.iter().filter(|r| r[1] >= r[3] && r[1] <= r[4]).count();
    assert!(
        inside as f64 >= 0.9 * nis.len() as f64,
        "NIS: {inside} of {}",
        nis.len()
    );
    // The filter's error statistics beside the pure inertial ones: at the end (179 s, GNSS on), the
    // fused horizontal σ is centimetres, the inertial one metres.
    let (fh, fused) = csv(&out.join("mc_fused_stats.csv"));
    let (ih, inertial) = csv(&out.join("mc_stats.csv"));
    assert_eq!(fh, ih);
    let c = fh.iter().position(|h| h == "pos_E_m_std").unwrap();
    let (f_end, i_end) = (fused.last().unwrap()[c], inertial.last().unwrap()[c]);
    assert!(
        f_end < 0.1 && i_end > 1.0,
        "fused σ_E {f_end} m, inertial {i_end} m"
    );
    let s: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("mc_summary.json")).unwrap()).unwrap();
    let c = &s["fusion_consistency"];
    assert_eq!(
        c["fixes_used"].as_u64().unwrap() + c["fixes_rejected"].as_u64().unwrap(),
        24 * 140
    );
    fs::remove_dir_all(&dir).unwrap();
}

/// `sinsim fuse` on the files `sinsim gnss --format kfgins` writes, with the scenario as the model,
/// reproduces `sinsim run`'s fused solution: the same filter on the same increments and fixes, read back
/// from text (differences at the rounding of the text's degrees, below a micrometre), from its first
/// row on, where the filter starts off the truth by its drawn initial error.
#[test]
fn fuse_on_kfgins_files_reproduces_the_run() {
    let dir = tmp("fuse-kfgins");
    let path = write(
        &dir,
        &aided(
            "preset = \"rtk\"\nrate_hz = 10.0\nlever_arm_m = [0.0, 1.0, 1.0]\noutages = [[2.0, 3.0]]",
            "draw_initial_error = true",
        ),
    );
    let (k, r, f) = (dir.join("k"), dir.join("r"), dir.join("f"));
    sinsim_ok(&[
        "gnss",
        &path,
        "--format",
        "kfgins",
        "--out",
        k.to_str().unwrap(),
    ]);
    sinsim_ok(&["run", &path, "--no-plots", "--out", r.to_str().unwrap()]);
    let o = sinsim_ok(&[
        "fuse",
        "--imu",
        k.join("imu.txt").to_str().unwrap(),
        "--gnss",
        k.join("gnss.pos").to_str().unwrap(),
        "--truth",
        r.join("truth.csv").to_str().unwrap(),
        "--model",
        &path,
        "--out",
        f.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("61 used, 0 rejected"), "{text}");
    let (ha, a) = csv(&f.join("fused.csv"));
    let (hb, b) = csv(&r.join("fused.csv"));
    assert_eq!(ha, hb);
    assert_eq!(a.len(), b.len());
    assert!(
        (a[0][1] - y_lat0(&r)).abs() > 1e-9,
        "row 0 is the filter's drawn start, not the truth"
    );
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x[0], y[0]);
        // Latitude and longitude [deg]: 1e-11° is a micrometre; height and velocities to 1e-8.
        assert!(
            (x[1] - y[1]).abs() < 1e-11 && (x[2] - y[2]).abs() < 1e-11,
            "{x:?} {y:?}"
        );
        for c in 3..10 {
            assert!((x[c] - y[c]).abs() < 1e-7, "column {c}: {x:?} {y:?}");
        }
    }
    let (he, _) = csv(&f.join("fused_errors.csv"));
    assert_eq!(he.len(), 23);
    let s = summary_json(&f);
    assert_eq!(s["fixes_used"], 61);
    // Bad input: a fix file without σ and no --gnss-sigma; no initial state; an unknown format.
    let nav = dir.join("navego-gnss.csv");
    fs::write(
        &nav,
        "t_s,lat_rad,lon_rad,h_m,vN_mps,vE_mps,vD_mps\n0.1,0.5,1.7,100,0,0,0\n",
    )
    .unwrap();
    for (args, expect) in [
        (
            vec![
                "--gnss",
                nav.to_str().unwrap(),
                "--init",
                "30,100,0,0,0,0,0,0,0",
            ],
            "give --gnss-sigma",
        ),
        (
            vec![
                "--gnss",
                k.join("gnss.pos").to_str().unwrap().to_string().leak(),
                "--align",
                "gnss",
                "--init",
                "30,100,0,0,0,0,0,0,0",
            ],
            "--init and --align both give the start",
        ),
        (
            vec![
                "--gnss",
                k.join("gnss.pos").to_str().unwrap().to_string().leak(),
                "--format",
                "imr",
                "--init",
                "30,100,0,0,0,0,0,0,0",
            ],
            "IMU file format `imr` is unknown",
        ),
    ] {
        let bad = dir.join("bad");
        let mut all = vec![
            "fuse",
            "--imu",
            k.join("imu.txt").to_str().unwrap().to_string().leak(),
        ];
        all.extend(args);
        all.extend(["--out", bad.to_str().unwrap().to_string().leak()]);
        let o = sinsim(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(expect), "{expect}: {err}");
        assert!(!bad.exists());
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// NaveGo's synthetic data set (`../shared/data/navego-synthetic`, skipped when absent): its IMU (rates of
/// a simulated ADIS16488), its 5 Hz GNSS (σ 5/5/10 m, 0.05 m/s per its README) and its reference. The
/// filter's RMS errors against the reference stay well below the fixes' own noise, and the smoother's
/// below the filter's.
#[test]
fn fuse_on_navego_synthetic_data() {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/navego-synthetic");
    if !d.join("imu2.csv").exists() {
        skipped(&format!("{} not present", d.display()));
        return;
    }
    let dir = tmp("fuse-navego");
    let model = dir.join("model.toml");
    fs::write(
        &model,
        "[imu.gyro]\nturn_on_bias_dps = 0.2\narw_dpsh = 0.3\nbias_instability_dph = 6.5\ncorrelation_s = 100.0\n\
         [imu.accel]\nturn_on_bias_mg = 16.0\nvrw_mps_psqrth = 0.029\nbias_instability_mg = 0.1\n\
         correlation_s = 100.0\n[fusion]\nsmoother = true\ninitial_sigma_position_m = 5.0\n\
         initial_sigma_velocity_mps = 0.5\ninitial_sigma_attitude_arcsec = [3600, 3600, 7200]\n",
    )
    .unwrap();
    let out = dir.join("nv");
    sinsim_ok(&[
        "fuse",
        "--imu",
        d.join("imu2.csv").to_str().unwrap(),
        "--format",
        "navego",
        "--gnss",
        d.join("gnss.csv").to_str().unwrap(),
        "--gnss-sigma",
        "5,5,10",
        "--gnss-velocity-sigma",
        "0.05",
        "--truth",
        d.join("ref.csv").to_str().unwrap(),
        "--model",
        model.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let s = summary_json(&out);
    assert_eq!(s["fixes_used"], 2187);
    let f = &s["rms_filter"];
    let sm = &s["rms_smoother"];
    let h = f["horizontal_m"].as_f64().unwrap();
    let hs = sm["horizontal_m"].as_f64().unwrap();
    // The fixes' horizontal noise is 5·√2 = 7.1 m RMS: the filter, with 0.05 m/s velocities, does far
    // better, and the smoother better again.
    assert!(h < 1.0, "filter horizontal RMS {h} m");
    assert!(hs < h, "smoother {hs} vs filter {h}");
    let yaw = f["attitude_deg"][2].as_f64().unwrap();
    assert!(yaw < 1.0, "filter yaw RMS {yaw}°");
    fs::remove_dir_all(&dir).unwrap();
}

/// `sinsim montecarlo --shard K/M --partial FILE` and `sinsim montecarlo merge`: 7 runs of a car with a
/// filter split into 3 shards, and into 9 (two of them empty), merge into files identical byte for byte
/// to the unsharded run's (the sums are exact, so their grouping cannot change a bit); a shard given
/// twice, a missing shard, a shard of another seed, a bad --shard and a file that is no partial exit 2.
#[test]
fn sharded_montecarlo_merges_to_the_same_bytes() {
    let dir = tmp("mc-shards");
    let path = write(&dir, CONSISTENT_CAR);
    let base = |extra: &[&str]| {
        let mut a = vec![
            "montecarlo",
            path.as_str(),
            "--runs",
            "7",
            "--stat-rate-hz",
            "2",
        ];
        a.extend_from_slice(extra);
        a.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let run = |extra: &[&str]| {
        let args = base(extra);
        sinsim_ok(&args.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let full = dir.join("full");
    run(&["--no-plots", "--out", full.to_str().unwrap(), "--seed", "0"]);
    let shard_files = |m: u64, seed: &str| -> Vec<String> {
        (0..m)
            .map(|k| {
                let f = dir.join(format!("s{seed}-{k}of{m}.part"));
                let shard = format!("{k}/{m}");
                run(&[
                    "--shard",
                    &shard,
                    "--partial",
                    f.to_str().unwrap(),
                    "--seed",
                    seed,
                ]);
                f.display().to_string()
            })
            .collect()
    };
    let seed = "0";
    for m in [3, 9] {
        let files = shard_files(m, seed);
        let out = dir.join(format!("merged{m}"));
        // In reverse order: the order of the files does not matter either.
        let mut args = vec!["montecarlo", "merge"];
        args.extend(files.iter().rev().map(String::as_str));
        args.extend(["--no-plots", "--out", out.to_str().unwrap()]);
        let o = sinsim_ok(&args);
        assert!(String::from_utf8_lossy(&o.stdout)
            .contains(&format!("7 runs merged from {m} partial files")));
        for f in ["mc_stats.csv", "mc_fused_stats.csv", "nees.csv", "nis.csv"] {
            assert_eq!(
                read(&full.join(f)),
                read(&out.join(f)),
                "{f} with {m} shards"
            );
        }
        let (a, b) = (summary_at(&full), summary_at(&out));
        assert_eq!(a, b, "mc_summary.json at_times with {m} shards");
    }
    let three = shard_files(3, seed);
    let other_seed = shard_files(3, "5");
    let merge_fails = |files: &[&str], expect: &str| {
        let out = dir.join("bad");
        let mut args = vec!["montecarlo", "merge"];
        args.extend_from_slice(files);
        args.extend(["--out", out.to_str().unwrap()]);
        let o = sinsim(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(expect), "`{expect}` not in {err}");
        assert!(!out.exists(), "nothing written on failure");
    };
    merge_fails(
        &[&three[0], &three[1], &three[1], &three[2]],
        "are in two partials",
    );
    merge_fails(&[&three[0], &three[2]], "are in no partial");
    merge_fails(
        &[&three[0], &three[1], &other_seed[2]],
        "belong to different Monte Carlos",
    );
    merge_fails(&[&path], "does not start with `sinsim-mc-partial 2`");
    for bad in ["3/3", "a/b", "1"] {
        let args = base(&["--shard", bad, "--partial", "x.part"]);
        let o = sinsim(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(o.status.code(), Some(2), "--shard {bad}");
        assert!(String::from_utf8_lossy(&o.stderr)
            .contains("allowed K/M with whole numbers 0 <= K < M"));
    }
    let o = sinsim(
        &base(&["--shard", "0/2"])
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert_eq!(o.status.code(), Some(2), "--shard needs --partial");
    fs::remove_dir_all(&dir).unwrap();
}

/// `mc_summary.json`'s statistics at the output times.
fn summary_at(dir: &Path) -> serde_json::Value {
    let j: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("mc_summary.json")).unwrap()).unwrap();
    j["at_times"].clone()
}

/// A `[fusion.noise]` value no sensor has (1e300) is refused by `check` (it passed, and `run` failed
/// with exit 1); an outage that runs past the end of the run reports the filter's 3σ at the end (it
/// printed NaN), with a warning.
#[test]
fn absurd_noise_and_an_outage_past_the_end() {
    let dir = tmp("noise-outage");
    let path = write(
        &dir,
        &aided(
            "preset = \"rtk\"\nrate_hz = 10.0\n",
            "[fusion.noise]\narw_dpsh = 1e300",
        ),
    );
    let o = sinsim(&["check", &path]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("`arw_dpsh` = 1e300 is out of range") && e.contains("at most 1000000"),
        "{e}"
    );
    // BASE lasts 7 s: an outage from 5 to 20 s runs past its end.
    let path = write(
        &dir,
        &aided(
            "preset = \"rtk\"\nrate_hz = 10.0\noutages = [[5.0, 20.0]]",
            "",
        ),
    );
    let out = dir.join("o");
    let o = sinsim_ok(&["run", &path, "--no-plots", "--out", out.to_str().unwrap()]);
    let (text, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(err.contains("runs past the run's end"), "{err}");
    assert!(!text.contains("NaN"), "{text}");
    let s = summary_json(&out);
    let d = &s["fusion"]["filter"]["outages"][0];
    assert!(
        d["end_sigma_horizontal_m"]
            .as_f64()
            .is_some_and(|x| x > 0.0),
        "{d}"
    );
    fs::remove_dir_all(&dir).unwrap();
}
