//! `sinsim align`'s outputs: `align.json` (the attitude at the end of the data, its σ, the method, the
//! biases, the theoretical limits) and `align.png`/`.svg` (the estimate and its σ over time, the heading
//! σ against the ARW limit).

use super::files::StagedDir;
use super::plot::{figure, Panel};
use super::{Context, Result};
use crate::align::Alignment;
use crate::earth::OMEGA_IE;
use crate::imu::units::{ARCSEC, DEG_PER_HOUR, MICRO_G};
use crate::imu::ImuErrorModel;
use crate::names::Named;
use crate::records::Geodetic;
use crate::sim::AlignedStart;
use serde_json::{json, Value};
use std::io::Write;
use std::path::Path;

/// What the alignment was run on, for the summary.
#[derive(Debug, Clone)]
pub struct AlignInputs {
    /// The IMU file and its format.
    pub imu_file: (String, String),
    /// The site.
    pub site: Geodetic,
    /// Where the site came from ("--at", "the PSINS header").
    pub site_from: String,
    /// The sensor model the σ and the filter use, and where it came from.
    pub model: (ImuErrorModel, String),
    /// Draw the figure.
    pub figures: bool,
}

/// The `align.json` object.
pub fn align_json(a: &Alignment, inputs: &AlignInputs) -> Value {
    let mut v = json!({
        "imu": inputs.imu_file.0,
        "format": inputs.imu_file.1,
        "lat_deg": inputs.site.lat.to_degrees(),
        "lon_deg": inputs.site.lon.to_degrees(),
        "h_m": inputs.site.height,
        "site_from": inputs.site_from,
        "model": inputs.model.1,
    });
    merge(&mut v, alignment_json(a, inputs.site.lat));
    v
}

/// Adds the keys of object `extra` to object `v`.
fn merge(v: &mut Value, extra: Value) {
    if let (Some(o), Value::Object(e)) = (v.as_object_mut(), extra) {
        o.extend(e);
    }
}

/// What an alignment found, in `align.json`'s keys (without the inputs): method, window, attitude and
/// its σ, the coarse attitude, the biases, the limits at latitude `lat` [rad].
fn alignment_json(a: &Alignment, lat: f64) -> Value {
    let r = &a.result;
    let [pitch, roll, yaw] = r.attitude.to_degrees_wrapped();
    let deg = |x: f64| x.to_degrees();
    let limits = a.limits.map(|lim| {
        json!({
            "level_bias_deg": deg(lim.level_bias),
            "heading_bias_deg": deg(lim.heading_bias),
            "level_noise_deg": deg(lim.level_noise),
            "heading_noise_deg": deg(lim.heading_noise),
            "earth_rate_horizontal_dph": OMEGA_IE * lat.cos() / DEG_PER_HOUR,
        })
    });
    let c = a.coarse.to_degrees_wrapped();
    json!({
        "method": a.method.name(),
        "duration_s": a.duration_s,
        "start_s": a.history.first().map(|e| e.t),
        "t_s": r.t,
        "pitch_deg": pitch,
        "roll_deg": roll,
        "yaw_deg": yaw,
        "sigma_pitch_deg": deg(r.sigma[0]),
        "sigma_roll_deg": deg(r.sigma[1]),
        "sigma_yaw_deg": deg(r.sigma[2]),
        "heading_observable": a.heading_observable,
        "coarse_deg": { "pitch": c[0], "roll": c[1], "yaw": c[2] },
        "gyro_bias_dph": r.gyro_bias.map(|b| b.map(|x| x / DEG_PER_HOUR)),
        "accel_bias_ug": r.accel_bias.map(|b| b.map(|x| x / MICRO_G)),
        "limits": limits,
        // In motion: where the aligning filter is at the result, for navigation to go on from.
        "nav": a.nav.map(|n| json!({
            "lat_deg": n.lat.to_degrees(),
            "lon_deg": n.lon.to_degrees(),
            "h_m": n.height,
            "vE_mps": n.vel.x(),
            "vN_mps": n.vel.y(),
            "vU_mps": n.vel.z(),
        })),
    })
}

/// `summary.json`'s `alignment` object of a run that aligned: what [`align_json`] says of the
/// alignment, the attitude navigation started from (at `t_s`), and its error against the truth there.
pub fn run_alignment_json(start: &AlignedStart) -> Value {
    let mut v = alignment_json(&start.alignment, start.truth.lat);
    let [pitch, roll, yaw] = start.nav.euler().to_degrees_wrapped();
    let e = &start.error;
    let deg = |x: f64| x.to_degrees();
    merge(
        &mut v,
        json!({
            "t_s": start.truth.t,
            "pitch_deg": pitch,
            "roll_deg": roll,
            "yaw_deg": yaw,
            "error": {
                "pitch_deg": deg(e.attitude[0]),
                "roll_deg": deg(e.attitude[1]),
                "yaw_deg": deg(e.attitude[2]),
                "misalignment_arcsec": e.misalignment.map(|x| x / ARCSEC),
            },
        }),
    );
    v
}

/// Writes `align.json` (and the figure) into `out`, all or nothing; returns the files written.
pub fn write_align(a: &Alignment, inputs: &AlignInputs, out: &Path) -> Result<Vec<String>> {
    let mut dir = StagedDir::create(out)?;
    let mut files = vec!["align.json".to_string()];
    if inputs.figures && a.history.len() > 1 {
        files.extend(draw(&mut dir, a, inputs)?);
    }
    let mut summary = align_json(a, inputs);
    summary["files"] = json!(files);
    let mut f = dir.file("align.json")?;
    serde_json::to_writer_pretty(&mut f, &summary).context("writing align.json")?;
    writeln!(f).context("writing align.json")?;
    f.flush().context("writing align.json")?;
    drop(f);
    dir.commit()?;
    Ok(files)
}

fn draw(dir: &mut StagedDir, a: &Alignment, inputs: &AlignInputs) -> Result<Vec<String>> {
    let panels = align_panels(a, inputs);
    let png = dir.staged_path("align.png")?;
    let svg = dir.staged_path("align.svg")?;
    let name = Path::new(&inputs.imu_file.0)
        .file_name()
        .map_or(inputs.imu_file.0.clone(), |n| {
            n.to_string_lossy().into_owned()
        });
    figure(
        &png,
        &svg,
        &format!("{name}: {} alignment", a.method.name()),
        &panels,
        2,
        (1400, 1000),
    )?;
    Ok(vec!["align.png".into(), "align.svg".into()])
}

/// The panels of `align.png`: pitch, roll and yaw minus their final values with ±1σ, and the heading σ
/// beside the white-noise limit.
pub fn align_panels(a: &Alignment, inputs: &AlignInputs) -> Vec<Panel> {
    let t0 = a.history[0].t - 1.0;
    let end = a.result.attitude.to_degrees_wrapped();
    // Each angle relative to its final value, in arc-minutes, with ±σ: the convergence is then visible
    // whatever the attitude.
    let panel = |i: usize, name: &str| {
        let rel = |e: &crate::align::Estimate| {
            let v = e.attitude.to_degrees_wrapped()[i];
            crate::attitude::wrap_pi((v - end[i]).to_radians()).to_degrees() * 60.0
        };
        let est: Vec<(f64, f64)> = a.history.iter().map(|e| (e.t - t0, rel(e))).collect();
        let up: Vec<(f64, f64)> = a
            .history
            .iter()
            .map(|e| (e.t - t0, rel(e) + e.sigma[i].to_degrees() * 60.0))
            .collect();
        let down: Vec<(f64, f64)> = a
            .history
            .iter()
            .map(|e| (e.t - t0, rel(e) - e.sigma[i].to_degrees() * 60.0))
            .collect();
        Panel {
            title: format!("{name} minus its final {:.4}°", end[i]),
            x_label: "time [s]".into(),
            y_label: "[arcmin]".into(),
            series: vec![
                ("estimate".into(), est),
                ("+1σ".into(), up),
                ("−1σ".into(), down),
            ],
            markers: Vec::new(),
            dots: Vec::new(),
            equal_axes: false,
            shaded: Vec::new(),
        }
    };
    let w = &inputs.model.0.gyro.white;
    let arw = (0.5 * (w[0] * w[0] + w[1] * w[1])).sqrt();
    let wh = OMEGA_IE * inputs.site.lat.cos();
    let static_limit = a.method != crate::align::AlignMethod::Gnss;
    let mut sigma_panel = Panel {
        title: "Heading σ: the filter's and the white-noise limit ARW/(ω_ie cos L √T)".into(),
        x_label: "time [s]".into(),
        y_label: "σ yaw [deg]".into(),
        series: vec![
            (
                "filter σ".into(),
                a.history
                    .iter()
                    .map(|e| (e.t - t0, e.sigma[2].to_degrees()))
                    .collect(),
            ),
            (
                "ARW limit".into(),
                a.history
                    .iter()
                    .map(|e| {
                        let t = (e.t - t0).max(1.0);
                        (e.t - t0, (arw / (wh * t.sqrt())).to_degrees())
                    })
                    .collect(),
            ),
        ],
        markers: Vec::new(),
        dots: Vec::new(),
        equal_axes: false,
        shaded: Vec::new(),
    };
    if !static_limit {
        // In motion the heading comes from the velocity fixes, not from the Earth rate.
        sigma_panel.series.truncate(1);
        sigma_panel.title = "Heading σ of the filter".into();
    }
    vec![
        panel(0, "Pitch"),
        panel(1, "Roll"),
        panel(2, "Yaw"),
        sigma_panel,
    ]
}
