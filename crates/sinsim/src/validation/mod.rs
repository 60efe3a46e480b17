//! Algorithm benchmarks with analytic truth: motions whose exact IMU increments and exact
//! attitude are known in closed form, so the navigation algorithm's own error can be measured.

pub mod closure;
pub mod coning;
pub mod inertial;
pub mod sculling;
