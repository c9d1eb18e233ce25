//! Terrain: heightfields the contacts collide with.

pub mod heightfield;

pub use heightfield::Heightfield;
