//! pronk: batched reduced-coordinate quadruped simulation and learning.
//!
//! Pipeline: [`model`] (URDF → immutable [`model::RobotModel`]) →
//! [`physics`] (Featherstone dynamics, actuators, contacts, the batched CPU
//! stepper) over a [`terrain::Heightfield`].
#![warn(missing_docs)]

pub mod bench;
pub mod cli;
pub mod config;
pub mod gpu;
pub mod host_memory;
pub mod json_file;
pub mod learn;
pub mod model;
pub mod physics;
#[cfg(feature = "rapier")]
pub mod rapier;
pub mod record;
pub mod rng;
pub mod spatial;
pub mod task;
pub mod terrain;
