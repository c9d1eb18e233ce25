//! The locomotion task layer over Burn tensors (runs on the simulation's
//! device): a view of the physics state, velocity commands and their
//! curricula, the gait director and legged_gym's standard reward terms, so
//! far.

pub mod command_curriculum;
pub mod commands;
pub mod gait;
pub mod rewards;
pub mod state_view;

pub use command_curriculum::{CommandCurriculum, CurriculumRule};
pub use commands::{CommandRanges, Commands};
pub use gait::{gait_director, Gait};
pub use rewards::{RewardInputs, RewardSet, RewardTerm};
pub use state_view::StateView;
