//! `sinsim-gui`: design a trajectory by hand, run it, and see the truth, the IMU outputs and the
//! navigation errors. The GUI only edits scenarios and calls the library; every rule and number comes
//! from `sinsim`.

pub mod aiding_draft;
pub mod app;
pub mod collect;
pub mod draft;
pub mod history;
pub mod jobs;
pub mod live;
pub mod sensor_draft;

pub use app::SinsimApp;
