//! The locomotion task layer over Burn tensors (runs on the simulation's
//! device): commands so far.

pub mod commands;

pub use commands::{CommandRanges, Commands};
