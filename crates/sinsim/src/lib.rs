//! # sinsim — strapdown inertial navigation simulation
//!
//! The library behind the `sinsim` command. Data flows one way:
//! [`scenario`] (a parsed, validated scenario file) → [`motion`] (segments planned into phases with
//! constant Euler-angle rates and along-track acceleration, so the attitude and velocity are closed-form
//! functions of time) → [`trajectory`] (the exact truth on WGS-84 and the exact ideal IMU increments,
//! streamed sample by sample).
//!
//! ```
//! use sinsim::motion::MotionPlan;
//! use sinsim::scenario::Scenario;
//! use sinsim::trajectory::TruthGenerator;
//!
//! let text = r#"
//! [initial]
//! lat_deg = 34.0
//! lon_deg = 101.0
//! speed_mps = 100.0
//! [[segment]]
//! kind = "turn"
//! direction = "left"
//! angle_deg = 90.0
//! duration_s = 30.0
//! roll_s = 3.0
//! "#;
//! let scenario = Scenario::from_toml_str(text, "inline.toml")?;
//! let plan = MotionPlan::new(&scenario)?;
//! let mut last = None;
//! for sample in TruthGenerator::new(&plan, scenario.imu.rate_hz) {
//!     let s = sample.expect("stays away from the poles");
//!     // s.imu.dtheta, s.imu.dvel: the exact increments over (t − dt, t]; s.truth: the state at t.
//!     last = Some(s.truth);
//! }
//! let end = last.unwrap();
//! assert!((end.t - 36.0).abs() < 1e-12);                      // 30 s + 2 × 3 s at 200 Hz
//! assert!((end.attitude.yaw.to_degrees() - 90.0).abs() < 1e-9); // yaw is counter-clockwise
//! # Ok::<(), sinsim::scenario::ScenarioError>(())
//! ```
//!
//! Frames are in the types ([`frames`]): a vector in the navigation frame (ENU) and one in the body frame
//! (right-forward-up) cannot be mixed by accident.

pub mod analysis;
pub mod attitude;
pub mod earth;
pub mod frames;
pub mod imu;
pub mod io;
pub mod motion;
pub mod names;
pub mod nav;
pub mod records;
pub mod scenario;
pub mod sim;
pub mod trajectory;
pub mod validation;

pub use attitude::{Euler, EulerRates};
pub use frames::{Body, BodyVec, Nav, NavVec};
pub use motion::{InitialState, MotionPlan, Segment, SegmentKind, SegmentMotion, TurnDirection};
pub use names::Named;
pub use records::{Geodetic, ImuIncrement, NavError, NavState, Sample, TruthState};
pub use scenario::{Scenario, ScenarioError};
pub use sim::{Recorder, Run, SimError, Simulation, Step, Update};
