//! Spatial (6-D) algebra in Featherstone's convention
//! ([`algebra`]), over one env's glam vectors or eight envs' lanes
//! ([`lanes`]), and the number type both are written over ([`Real`]).

pub mod algebra;
pub mod lanes;
pub mod real;
pub mod vector;

pub use algebra::{outer, skew, ArticulatedInertia, Cholesky6, Force, Motion, Pose};
pub use lanes::{lanes_of, Mat3x8, Vec3x8, LANES};
pub use real::Real;
pub use vector::{Matrix3, Vector3};
