//! The locomotion task layer over Burn tensors (runs on the simulation's
//! device): velocity commands and their curricula, and the gait director,
//! so far.

pub mod command_curriculum;
pub mod commands;
pub mod gait;

pub use command_curriculum::{CommandCurriculum, CurriculumRule};
pub use commands::{CommandRanges, Commands};
pub use gait::{gait_director, Gait};
