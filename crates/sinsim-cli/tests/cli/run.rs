//! `sinsim run`: the files, the summary, thinning, Parquet and bounded memory.

use super::*;

#[test]
fn run_writes_truth_imu_and_summary() {
    let dir = tmp("run");
    let path = write(&dir, BASE);
    let out = dir.join("out");
    sinsim_ok(&["run", &path, "--out", out.to_str().unwrap()]);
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
    let summary: serde_json::Value = summary_json(&out);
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
fn default_run_is_the_paper_scenario_and_examples_check() {
    let dir = tmp("paper");
    let out = dir.join("out");
    let o = sinsim(&["run", "--out", out.to_str().unwrap()]);
    assert!(o.status.success());
    let summary: serde_json::Value = summary_json(&out);
    assert_eq!(summary["segments"], 86);
    assert_eq!(summary["samples"], 156_000);
    assert_eq!(summary["duration_s"], 780.0);
    assert_eq!(summary["initial"]["lat_deg"], 34.0);
    fs::remove_dir_all(&dir).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    for e in fs::read_dir(root).unwrap() {
        let p = e.unwrap().path();
        // Scenario files only (examples/python holds the Python walk-through).
        if p.extension().is_none_or(|x| x != "toml") {
            continue;
        }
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
    sinsim_ok(&[
        "run",
        dec_path.to_str().unwrap(),
        "--no-plots",
        "--out",
        out_dec.to_str().unwrap(),
    ]);
    assert!(!out_dec.join("truth.csv").exists() && !out_dec.join("imu.csv").exists());
    let parse = rows;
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
    let js = |p: &Path| -> serde_json::Value { summary_json(p) };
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
    let summary: serde_json::Value = summary_json(&pq);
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
        skipped("pandas/pyarrow not installed: the pandas cross-check");
    }

    // The scenario key, and a bad format name.
    let by_key = dir.join("key");
    fs::write(
        dir.join("key.toml"),
        format!("{BASE}[output]\nformat = \"parquet\"\nfiles = [\"errors\"]\n"),
    )
    .unwrap();
    sinsim_ok(&[
        "run",
        dir.join("key.toml").to_str().unwrap(),
        "--no-plots",
        "--out",
        by_key.to_str().unwrap(),
    ]);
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
        sinsim_ok(&["run", p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let summary: serde_json::Value = summary_json(&out);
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
