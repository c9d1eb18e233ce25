//! rapier3d as a second engine (cargo feature `rapier`): the same robots as
//! reduced-coordinate multibodies ([`RapierWorld`]), the cross-check test's
//! and `pronk bench --vs rapier`'s world, and [`RapierEngine`], which steps
//! a batch of envs in it behind the task layer's simulator
//! (`sim.engine = "rapier"`: `pronk eval --engine rapier`, sim-to-sim).

pub mod engine;
pub mod world;

pub use engine::RapierEngine;
pub use world::{RapierWorld, RobotParams};
