//! Where `sinsim fuse` starts on real files: a given state, the reference at the first IMU sample
//! inside its span (an IMU that starts earlier has its first samples skipped, and says so), or the end
//! of an in-motion alignment on the fixes.

use super::fuse::{FuseStart, Stream};
use super::{ReportError, Result};
use crate::align::{self, InMotionSettings};
use crate::fusion::ReceiverModel;
use crate::io::imu_file::ImuSource;
use crate::io::reference::ReferenceTrack;
use crate::io::ReadError;
use crate::names::shown_number;
use crate::records::{GnssFix, ImuIncrement, NavState, TruthState};
use crate::scenario::Scenario;
use nalgebra::UnitQuaternion;
use serde_json::json;

fn read_err(e: ReadError) -> ReportError {
    ReportError::Input(e.to_string())
}

/// The IMU stream with one sample of lookahead.
pub(super) struct Samples {
    pub(super) source: Box<dyn ImuSource>,
    pub(super) next: Option<ImuIncrement>,
}

impl Samples {
    pub(super) fn peek(&mut self) -> Result<Option<&ImuIncrement>> {
        if self.next.is_none() {
            self.next = self.source.next().transpose().map_err(read_err)?;
        }
        Ok(self.next.as_ref())
    }

    pub(super) fn take(&mut self) -> Result<Option<ImuIncrement>> {
        self.peek()?;
        Ok(self.next.take())
    }
}

/// What the start gives the filter: its state, the attitude σ when it comes from an alignment, and
/// the alignment's summary.
pub(super) struct Start {
    pub(super) nav: NavState,
    pub(super) aligned_sigma: Option<[f64; 3]>,
    pub(super) how: String,
    pub(super) alignment: Option<serde_json::Value>,
}

#[allow(clippy::too_many_arguments)]
pub(super) fn find_start(
    start: FuseStart,
    samples: &mut Samples,
    track: &mut Option<ReferenceTrack<Stream<TruthState>>>,
    reference_name: &str,
    fixes: &[GnssFix],
    m: &Scenario,
    mount: Option<UnitQuaternion<f64>>,
    notes: &mut Vec<String>,
) -> Result<Start> {
    let first = *samples
        .peek()?
        .ok_or_else(|| ReportError::Input("the IMU file has no samples".into()))?;
    let t_first = first.t - first.dt;
    let mounted = |mut n: NavState| {
        if let Some(q) = mount {
            n.q *= q;
        }
        n
    };
    // Skips the samples that end at or before `t`; returns how many.
    let skip_to = |samples: &mut Samples, t: f64| -> Result<u64> {
        let mut n = 0;
        while samples.peek()?.is_some_and(|s| s.t <= t + 1e-9) {
            samples.take()?;
            n += 1;
        }
        Ok(n)
    };
    match start {
        FuseStart::State(s) => {
            let n = skip_to(samples, s.t)?;
            if n > 0 {
                notes.push(format!(
                    "navigation starts at the given state's time {} s; {n} IMU samples before it skipped",
                    shown_number(s.t)
                ));
            }
            Ok(Start {
                nav: mounted(s),
                aligned_sigma: None,
                how: "given".into(),
                alignment: None,
            })
        }
        FuseStart::Reference => {
            let Some(tr) = track.as_mut() else {
                return Err(ReportError::Input(
                    "no initial state: give one, or a reference to start from".into(),
                ));
            };
            let parts = tr.parts();
            if !(parts.velocity && parts.attitude) {
                return Err(ReportError::Input(format!(
                    "{reference_name}: gives no {} to start from; give the initial state (--init) or align in \
                     motion (--align gnss)",
                    if parts.velocity { "attitude" } else { "velocity and attitude" }
                )));
            }
            let r0 = tr
                .start()
                .map_err(read_err)?
                .ok_or_else(|| ReportError::Input(format!("{reference_name}: no rows")))?;
            // The first sample boundary inside the reference's span.
            let (t0, skipped) = if t_first >= r0 - 1e-9 {
                (t_first, 0)
            } else {
                let mut n = 0;
                let mut t = t_first;
                while let Some(s) = samples.peek()? {
                    if s.t - s.dt >= r0 - 1e-9 {
                        t = s.t - s.dt;
                        break;
                    }
                    samples.take()?;
                    n += 1;
                    t = f64::NAN;
                }
                if t.is_nan() {
                    return Err(ReportError::Input(format!(
                        "{reference_name}: starts at {} s, after the IMU's last sample; the IMU and the \
                         reference do not overlap (a clock offset? --imu-time-offset-s)",
                        shown_number(r0)
                    )));
                }
                (t, n)
            };
            let r = tr.at(t0).map_err(read_err)?.ok_or_else(|| {
                ReportError::Input(format!(
                    "{reference_name}: has no state at the IMU's start {} s (its rows begin at {} s, with a \
                     gap there); give --init",
                    shown_number(t0),
                    shown_number(r0)
                ))
            })?;
            if skipped > 0 {
                notes.push(format!(
                    "the IMU starts {} s before the reference: navigation starts at {} s, the first IMU \
                     sample inside the reference's span; {skipped} samples before it skipped",
                    shown_number(r0 - t_first),
                    shown_number(t0)
                ));
            }
            Ok(Start {
                nav: mounted(NavState::from_truth(&r)),
                aligned_sigma: None,
                how: format!("{reference_name} at {} s", shown_number(t0)),
                alignment: None,
            })
        }
        FuseStart::Align(settings) => {
            let receiver = m
                .gnss
                .as_ref()
                .map_or(settings.receiver, ReceiverModel::from);
            let settings = InMotionSettings {
                receiver,
                ..settings
            };
            let window = settings.window_s.unwrap_or(60.0);
            let ts = align::track_start(fixes, &settings).ok_or_else(|| {
                ReportError::Input(format!(
                    "--align gnss: the fixes never show the vehicle moving (a straight stretch of {} s at \
                     {} m/s or more): an in-motion alignment needs it moving; give --init",
                    settings.track_window_s, settings.min_speed_mps
                ))
            })?;
            let end = ts.t + window;
            let mut buf = Vec::new();
            while let Some(s) = samples.peek()? {
                if s.t > end + 1e-9 {
                    break;
                }
                buf.push(samples.take()?.expect("peeked"));
            }
            let settings = InMotionSettings {
                window_s: Some(window),
                ..settings
            };
            let a = align::in_motion(&buf, fixes, &m.imu.errors, &settings)
                .map_err(|e| ReportError::Input(format!("--align gnss: {e}")))?;
            let nav = a
                .nav
                .expect("an in-motion alignment ends with the filter's state");
            let r = a.result;
            let sigma = r.sigma;
            // The filter takes the level σ on E and N (the larger of pitch's and roll's), the yaw's on U.
            let level = sigma[0].max(sigma[1]);
            let [p, ro, y] = r.attitude.to_degrees_wrapped();
            notes.push(format!(
                "aligned in motion from {} s (the track at {:.2} m/s, {} outlying fixes left out) to {} s: \
                 pitch {p:.3}° ± {:.3}°, roll {ro:.3}° ± {:.3}°, yaw {y:.3}° ± {:.3}°; navigation starts there",
                shown_number(ts.t),
                ts.velocity.x().hypot(ts.velocity.y()),
                ts.outliers,
                shown_number(nav.t),
                sigma[0].to_degrees(),
                sigma[1].to_degrees(),
                sigma[2].to_degrees()
            ));
            Ok(Start {
                nav,
                aligned_sigma: Some([level, level, sigma[2]]),
                how: format!(
                    "in-motion alignment on the fixes from {} s",
                    shown_number(ts.t)
                ),
                alignment: Some(json!({
                    "track_start_s": ts.t,
                    "track_speed_mps": ts.velocity.x().hypot(ts.velocity.y()),
                    "track_outliers": ts.outliers,
                    "end_s": nav.t,
                    "attitude_deg": [p, ro, y],
                    "sigma_deg": sigma.map(f64::to_degrees),
                })),
            })
        }
    }
}
