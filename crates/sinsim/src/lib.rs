//! # sinsim — strapdown inertial navigation simulation
//!
//! The library behind the `sinsim` command and window. Data flows one way: [`scenario`] (a validated
//! scenario file, or one built in code) → [`motion`] (segments planned into phases with closed-form
//! attitude and velocity) → [`trajectory`] (the exact truth and ideal IMU increments) → [`imu`] (the
//! sensor error model) → [`nav`] (the strapdown navigator), run together by [`sim`] (the facade) and
//! studied by [`analysis`] and [`validation`]; [`report`] writes the files. Every stage passes on the
//! plain types of [`records`], which sit at the bottom. `docs/architecture.md` draws the layers.
//!
//! A researcher's run, narrated: build a scenario in code, stream it through the facade, and keep the
//! navigation error at chosen times.
//!
//! ```
//! use sinsim::imu::Preset;
//! use sinsim::{InitialState, Recorder, Scenario, SegmentMotion, Simulation, TurnDirection};
//!
//! // A car at 34°N 101°E driving north at 20 m/s, then a coordinated 90° left turn.
//! let start = InitialState::at(34.0, 101.0, 100.0).with_speed(20.0);
//! let segments = [
//!     SegmentMotion::Uniform { duration_s: 30.0 }.into(),
//!     SegmentMotion::Turn { direction: TurnDirection::Left, angle_deg: 90.0, duration_s: 20.0, roll_s: 2.0 }
//!         .into(),
//! ];
//! let scenario = Scenario::build("car", start, segments)
//!     .preset(Preset::Tactical) // the STIM300 data sheet's errors
//!     .seed(1)
//!     .finish()?;               // the rules of a scenario file, and a motion plan that flies
//!
//! // The facade plans the motion and streams truth → IMU with errors → navigation, one sample at a time.
//! let run = Simulation::new(&scenario).rate_hz(200.0).run()?;
//! assert_eq!(run.sample_count(), 200 * 54); // 30 s + 2 s + 20 s + 2 s
//! let mut recorder = Recorder::new(&run, &[10.0, 50.0]).samples_every(u64::MAX);
//! for step in run {
//!     recorder.record(&step?);
//! }
//! let summary = recorder.finish();
//! // The truth ends heading west (yaw is counter-clockwise from north) …
//! assert!((summary.last_truth.attitude.yaw.to_degrees() - 90.0).abs() < 1e-9);
//! // … and a tactical IMU drifts metres, not kilometres, in under a minute.
//! let at_50s = summary.table.at[1];
//! assert!(at_50s.horizontal > 0.0 && at_50s.horizontal < 50.0, "{}", at_50s.horizontal);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Frames are in the types ([`frames`]): a vector in the navigation frame (ENU) and one in the body frame
//! (right-forward-up) cannot be mixed by accident.

pub mod align;
pub mod analysis;
pub mod attitude;
pub mod axes;
pub mod earth;
pub mod examples;
pub mod frames;
pub mod fusion;
pub mod gnss;
pub mod imu;
pub mod io;
pub mod motion;
pub mod names;
pub mod nav;
pub mod records;
pub mod report;
pub mod scenario;
pub mod sim;
pub mod time;
pub mod trajectory;
pub mod validation;

pub use attitude::{Euler, EulerRates};
pub use frames::{Body, BodyVec, Nav, NavVec};
pub use motion::{InitialState, MotionPlan, Segment, SegmentKind, SegmentMotion, TurnDirection};
pub use names::Named;
pub use records::{Geodetic, GnssFix, ImuIncrement, NavError, NavState, Sample, TruthState};
pub use scenario::{Scenario, ScenarioError};
pub use sim::{Recorder, Run, SimError, Simulation, Step, Update};
