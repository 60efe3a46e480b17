//! The figures of a run (like the paper's figures 5 and 6): the trajectory, the IMU outputs and the
//! navigation errors over time, each as PNG and SVG. Series are decimated to a few thousand points while
//! the run streams, so memory stays small.

use super::files::StagedDir;
use super::plot::{figure, Panel};
use super::Result;
use crate::motion::MotionPlan;
use crate::records::{Geodetic, ImuIncrement, NavError, TruthState};

/// Points kept per series.
const POINTS: u64 = 3000;

/// Keeps every other point (the first, the third, …).
fn halve(v: &mut Vec<(f64, f64)>) {
    let mut i = 0;
    v.retain(|_| {
        i += 1;
        i % 2 == 1
    });
}

/// Collects decimated series during a run.
pub struct FigureSeries {
    adaptive: bool,
    every_sample: u64,
    every_update: u64,
    samples: u64,
    updates: u64,
    origin: Geodetic,
    map: [Vec<(f64, f64)>; 1],
    height: Vec<(f64, f64)>,
    gyro: [Vec<(f64, f64)>; 3],
    accel: [Vec<(f64, f64)>; 3],
    att: [Vec<(f64, f64)>; 3],
    vel: [Vec<(f64, f64)>; 3],
    pos: [Vec<(f64, f64)>; 3],
}

impl FigureSeries {
    /// A recorder for a run of `samples` IMU samples and `updates` navigation updates starting at `start`.
    pub fn new(samples: u64, updates: u64, start: &TruthState) -> Self {
        Self::with_strides((samples / POINTS).max(1), (updates / POINTS).max(1), start)
    }

    /// A recorder for a stream of unknown length (an external file): it keeps every point until a series
    /// holds twice [`POINTS`], then drops every other one and keeps every second from then on, so memory
    /// stays bounded whatever the length.
    pub fn streaming(start: &TruthState) -> Self {
        let mut f = Self::with_strides(1, 1, start);
        f.adaptive = true;
        f
    }

    fn with_strides(every_sample: u64, every_update: u64, start: &TruthState) -> Self {
        Self {
            adaptive: false,
            every_sample,
            every_update,
            samples: 0,
            updates: 0,
            origin: start.position(),
            map: Default::default(),
            height: Vec::new(),
            gyro: Default::default(),
            accel: Default::default(),
            att: Default::default(),
            vel: Default::default(),
            pos: Default::default(),
        }
    }

    fn en_km(&self, s: &TruthState) -> (f64, f64) {
        let [e, n, _] = self.origin.enu_to(&s.position());
        (e / 1000.0, n / 1000.0)
    }

    /// Records one sample (truth at its end, measured increments over it).
    pub fn sample(&mut self, truth: &TruthState, imu: &ImuIncrement) {
        if self.samples.is_multiple_of(self.every_sample) {
            let p = self.en_km(truth);
            self.map[0].push(p);
            self.height.push((truth.t, truth.height));
            let (w, f) = (imu.dtheta.to_array(), imu.dvel.to_array());
            for a in 0..3 {
                self.gyro[a].push((imu.t, (w[a] / imu.dt).to_degrees()));
                self.accel[a].push((imu.t, f[a] / imu.dt));
            }
            if self.adaptive && self.height.len() as u64 >= 2 * POINTS {
                for v in self
                    .map
                    .iter_mut()
                    .chain([&mut self.height])
                    .chain(&mut self.gyro)
                    .chain(&mut self.accel)
                {
                    halve(v);
                }
                self.every_sample *= 2;
            }
        }
        self.samples += 1;
    }

    /// Counts one navigation update and says whether its error should be recorded (so that the caller
    /// computes errors only for the kept points).
    pub fn error_due(&mut self) -> bool {
        let due = self.updates.is_multiple_of(self.every_update);
        self.updates += 1;
        due
    }

    /// Records one navigation error (after [`FigureSeries::error_due`] said so).
    pub fn error(&mut self, e: &NavError) {
        for a in 0..3 {
            self.att[a].push((e.t, e.attitude[a].to_degrees()));
            self.vel[a].push((e.t, e.velocity[a]));
            self.pos[a].push((e.t, e.position[a]));
        }
        if self.adaptive && self.att[0].len() as u64 >= 2 * POINTS {
            for v in self
                .att
                .iter_mut()
                .chain(&mut self.vel)
                .chain(&mut self.pos)
            {
                halve(v);
            }
            self.every_update *= 2;
        }
    }

    /// Writes trajectory, imu and errors figures (PNG and SVG) into `dir`, with the segment boundaries of
    /// `plan` marked (none for a navigation of external data), and the errors figure only when errors
    /// were recorded.
    pub fn write(
        self,
        dir: &mut StagedDir,
        plan: Option<&MotionPlan>,
        name: &str,
    ) -> Result<Vec<String>> {
        let boundaries: Vec<f64> = plan
            .map(|p| p.segments.iter().skip(1).map(|s| s.t_start).collect())
            .unwrap_or_default();
        let with_errors = !self.att[0].is_empty();
        // Segment boundaries on the map: the recorded point nearest each boundary time.
        let dots: Vec<(f64, f64)> = boundaries
            .iter()
            .filter_map(|t| {
                let i = self.height.partition_point(|(tt, _)| tt < t);
                self.map[0].get(i).copied()
            })
            .collect();
        let xyz = |v: [Vec<(f64, f64)>; 3], names: [&str; 3]| -> Vec<(String, Vec<(f64, f64)>)> {
            names.iter().map(|n| n.to_string()).zip(v).collect()
        };
        let panel = |title: &str, x: &str, y: &str, series, markers: bool| Panel {
            title: title.into(),
            x_label: x.into(),
            y_label: y.into(),
            series,
            markers: if markers {
                boundaries.clone()
            } else {
                Vec::new()
            },
            dots: Vec::new(),
            equal_axes: false,
            shaded: Vec::new(),
        };
        let mut written = Vec::new();
        let mut out = |dir: &mut StagedDir,
                       stem: &str,
                       title: String,
                       panels: Vec<Panel>,
                       rows: usize,
                       size| {
            let png = dir.staged_path(&format!("{stem}.png"))?;
            let svg = dir.staged_path(&format!("{stem}.svg"))?;
            written.push(format!("{stem}.png"));
            written.push(format!("{stem}.svg"));
            figure(&png, &svg, &title, &panels, rows, size)
        };
        let mut map = panel(
            "East–north track (dots: segment boundaries)",
            "East [km]",
            "North [km]",
            vec![(String::new(), self.map[0].clone())],
            false,
        );
        map.dots = dots;
        map.equal_axes = true;
        out(
            dir,
            "trajectory",
            format!("{name}: trajectory"),
            vec![
                map,
                panel(
                    "Height (grey: segment boundaries)",
                    "time [s]",
                    "height [m]",
                    vec![(String::new(), self.height)],
                    true,
                ),
            ],
            1,
            (1500, 650),
        )?;
        out(
            dir,
            "imu",
            format!("{name}: IMU output (mean rates over each sample)"),
            vec![
                panel(
                    "Gyros",
                    "time [s]",
                    "angular rate [°/s]",
                    xyz(self.gyro, ["x", "y", "z"]),
                    true,
                ),
                panel(
                    "Accelerometers",
                    "time [s]",
                    "specific force [m/s²]",
                    xyz(self.accel, ["x", "y", "z"]),
                    true,
                ),
            ],
            2,
            (1500, 900),
        )?;
        if !with_errors {
            return Ok(written);
        }
        out(
            dir,
            "errors",
            format!("{name}: navigation errors (navigation − truth)"),
            {
                // The vertical channel apart: a free one grows to kilometres and would flatten the
                // horizontal curves beside it.
                let [pitch, roll, yaw] = self.att;
                let [ve, vn, vu] = self.vel;
                let [pe, pn, pu] = self.pos;
                let named = |v: Vec<(&str, Vec<(f64, f64)>)>| {
                    v.into_iter().map(|(n, s)| (n.to_string(), s)).collect()
                };
                vec![
                    panel(
                        "Attitude: pitch and roll",
                        "time [s]",
                        "error [°]",
                        named(vec![("pitch", pitch), ("roll", roll)]),
                        true,
                    ),
                    panel(
                        "Attitude: yaw",
                        "time [s]",
                        "error [°]",
                        named(vec![("yaw", yaw)]),
                        true,
                    ),
                    panel(
                        "Velocity: East and North",
                        "time [s]",
                        "error [m/s]",
                        named(vec![("East", ve), ("North", vn)]),
                        true,
                    ),
                    panel(
                        "Velocity: Up",
                        "time [s]",
                        "error [m/s]",
                        named(vec![("Up", vu)]),
                        true,
                    ),
                    panel(
                        "Position: East and North",
                        "time [s]",
                        "error [m]",
                        named(vec![("East", pe), ("North", pn)]),
                        true,
                    ),
                    panel(
                        "Position: Up",
                        "time [s]",
                        "error [m]",
                        named(vec![("Up", pu)]),
                        true,
                    ),
                ]
            },
            3,
            (1600, 1200),
        )?;
        Ok(written)
    }
}
