//! Terrain: heightfields the contacts collide with, their generators (tiles
//! and Wang et al.'s courses), the
//! legged_gym-style grid of tiles by type and difficulty, and its curriculum.

pub mod course;
pub mod curriculum;
pub mod generators;
pub mod grid;
pub mod heightfield;
pub mod presets;

pub use curriculum::TerrainCurriculum;
pub use grid::{terrain_grid, TerrainGrid, TileKind};
pub use heightfield::Heightfield;
pub use presets::TerrainPreset;
