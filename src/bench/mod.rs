//! Throughput benchmarks (`pronk bench`) and, with the `rapier` feature,
//! the rapier3d reference world they compare against.

#[cfg(feature = "rapier")]
pub mod rapier_world;
pub mod task_step;
pub mod throughput;
