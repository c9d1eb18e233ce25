//! The locomotion task as a batched, `VecEnv`-style environment over Burn
//! tensors on the simulation's device (legged_gym's `LeggedRobot`): the
//! step pipeline, the observations, the episode statistics and curricula,
//! and checkpoint snapshots.

mod episode_log;
mod log_sums;
mod observe;
mod pipeline;
mod setup;
mod snapshot;

pub use episode_log::EpisodeLog;
pub use pipeline::{StepResult, VecEnv};
