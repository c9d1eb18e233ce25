//! The locomotion task layer over Burn tensors (runs on the simulation's
//! device): a view of the physics state, velocity commands and their
//! curricula, the gait director, legged_gym's observation, standard reward
//! terms and episode ends, so far.

pub mod command_curriculum;
pub mod commands;
pub mod gait;
pub mod observations;
pub mod rewards;
pub mod state_view;
pub mod terminations;

pub use command_curriculum::{CommandCurriculum, CurriculumRule};
pub use commands::{CommandRanges, Commands};
pub use gait::{gait_director, Gait};
pub use observations::{legged_gym_obs, ObsScales};
pub use rewards::{RewardInputs, RewardSet, RewardTerm};
pub use state_view::StateView;
pub use terminations::{episode_ends, TerminationLimits};
