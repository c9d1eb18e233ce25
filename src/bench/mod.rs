//! Throughput benchmarks (`pronk bench`, the measurement of `pronk sim`),
//! against the rapier3d world of [`crate::rapier`] with the `rapier`
//! feature.

pub mod physics_rate;
pub mod soak;
pub mod task_step;
pub mod throughput;
