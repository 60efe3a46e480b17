//! Motion: segments → phases with constant Euler-angle rates and constant along-track
//! acceleration.
//!
//! Within a phase the Euler angles and the speed are linear in time, so attitude, velocity and acceleration
//! are closed-form functions of time (paper, module 1). The velocity points along the body's forward axis
//! with roll excluded: vⁿ = v·[−sin ψ cos θ, cos ψ cos θ, sin θ], so pitching climbs and yawing turns.
//! The model of each segment kind is in `docs/scenario.md`; the checks that need the vehicle's state
//! (speed, bank) are made here.

mod phase;
mod plan;
mod segment;

pub use phase::{Blend, MotionState, Phase, PhasePart, Sway};
pub use plan::{
    MotionError, MotionPlan, PlanTail, SegmentSummary, MAX_ACCEL, MAX_BANK_DEG, MAX_EULER_RATE,
    MAX_HEIGHT, MAX_SPEED, MIN_HEIGHT,
};
pub use segment::{
    coordinated_bank, coordinated_rate, InitialState, ParamSpec, ParamValue, Segment, SegmentKind,
    SegmentMotion, SpeedChangeEnd, TurnDirection,
};
