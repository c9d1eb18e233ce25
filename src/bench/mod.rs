//! Throughput benchmarks (`pronk bench`, the measurement of `pronk sim`)
//! and, with the `rapier` feature, the rapier3d reference world they
//! compare against.

pub mod physics_rate;
#[cfg(feature = "rapier")]
pub mod rapier_world;
pub mod task_step;
pub mod throughput;
