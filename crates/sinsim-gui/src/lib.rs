//! `sinsim-gui`: design a trajectory by hand, run it, and see the truth, the IMU outputs and the
//! navigation errors. The GUI only edits scenarios and calls the library; every rule and number comes
//! from `sinsim`.

pub mod aiding_draft;
pub mod align_draft;
pub mod app;
pub mod collect;
pub mod draft;
pub mod examples;
pub mod history;
pub mod jobs;
pub mod live;
pub mod sensor_draft;
#[cfg(target_arch = "wasm32")]
pub mod web;

pub use app::SinsimApp;
