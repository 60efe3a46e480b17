#![allow(dead_code)]
//! Helpers shared by the integration tests.

use sinsim::motion::MotionPlan;
use sinsim::records::Sample;
use sinsim::scenario::Scenario;
use sinsim::trajectory::TruthGenerator;

/// Parses a scenario written in a test.
pub fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
}

/// Plans a scenario and generates all its samples.
pub fn run(text: &str) -> (MotionPlan, Vec<Sample>) {
    let s = scenario(text);
    let plan = s.plan().unwrap_or_else(|e| panic!("{e}"));
    let samples = TruthGenerator::new(&plan, s.imu.rate_hz)
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    (plan, samples)
}
