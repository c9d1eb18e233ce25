//! legged_gym's terrain grid: rows are difficulty levels, columns terrain
//! types in given proportions; every tile is generated for its level and the
//! tiles are laid out in one heightfield. Difficulty `d = row / rows`:
//! slope `0.4 d`, stair step `0.05 + 0.18 d` m, obstacle height
//! `0.05 + 0.2 d` m, rough noise ±0.05 m on the rough slopes.

use super::generators::{discrete_obstacles, pyramid_slope, pyramid_stairs, random_uniform, Tile};
use super::Heightfield;
use crate::rng::Rng;

/// The tile types of the grid, in column order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TileKind {
    /// Pyramid slope, alternately up and down.
    SmoothSlope,
    /// Pyramid slope with ±5 cm random noise.
    RoughSlope,
    /// Pyramid stairs up.
    StairsUp,
    /// Pyramid stairs down.
    StairsDown,
    /// Discrete obstacles.
    Obstacles,
}

/// The grid and where each tile's centre is.
#[derive(Clone, Debug)]
pub struct TerrainGrid {
    /// All tiles in one heightfield, tile (row r, col c) at x = r·size, y = c·size.
    pub heightfield: Heightfield,
    /// Number of difficulty levels (rows).
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// Tile side (m).
    pub tile_size: f32,
    /// Kind of each column.
    pub kinds: Vec<TileKind>,
}

impl TerrainGrid {
    /// World x, y of the centre of tile (row, col).
    pub fn tile_center(&self, row: usize, col: usize) -> [f32; 2] {
        [
            (row as f32 + 0.5) * self.tile_size,
            (col as f32 + 0.5) * self.tile_size,
        ]
    }
}

/// Build a `rows × cols` grid with the column kinds spread by `proportions`
/// (smooth slope, rough slope, stairs up, stairs down, obstacles; they need
/// not sum to 1), seeded by `seed`.
pub fn terrain_grid(
    rows: usize,
    cols: usize,
    tile: &Tile,
    proportions: [f32; 5],
    seed: u64,
) -> TerrainGrid {
    let total: f32 = proportions.iter().sum();
    let kinds_all = [
        TileKind::SmoothSlope,
        TileKind::RoughSlope,
        TileKind::StairsUp,
        TileKind::StairsDown,
        TileKind::Obstacles,
    ];
    let kinds: Vec<TileKind> = (0..cols)
        .map(|c| {
            let u = (c as f32 + 0.5) / cols as f32 * total;
            let mut acc = 0.0;
            for (k, p) in kinds_all.iter().zip(proportions) {
                acc += p;
                if u < acc {
                    return *k;
                }
            }
            TileKind::Obstacles
        })
        .collect();
    let n = tile.samples() - 1;
    let (nx, ny) = (rows * n + 1, cols * n + 1);
    let mut heights = vec![0.0f32; nx * ny];
    let mut rng = Rng::new(seed);
    for r in 0..rows {
        let d = r as f32 / rows as f32;
        for (c, kind) in kinds.iter().enumerate() {
            let o = [r as f32 * tile.size, c as f32 * tile.size];
            let t = match kind {
                TileKind::SmoothSlope => pyramid_slope(tile, o, 0.4 * d, c % 2 == 0),
                TileKind::RoughSlope => {
                    let mut t = pyramid_slope(tile, o, 0.4 * d, c % 2 == 0);
                    let noise = random_uniform(tile, o, &mut rng, -0.05, 0.05, 0.005);
                    t.heights
                        .iter_mut()
                        .zip(&noise.heights)
                        .for_each(|(h, e)| *h += e);
                    t
                }
                TileKind::StairsUp => pyramid_stairs(tile, o, 0.31, 0.05 + 0.18 * d, true),
                TileKind::StairsDown => pyramid_stairs(tile, o, 0.31, 0.05 + 0.18 * d, false),
                TileKind::Obstacles => {
                    discrete_obstacles(tile, o, &mut rng, 0.05 + 0.2 * d, 1.0, 2.0, 20)
                }
            };
            for iy in 0..=n {
                for ix in 0..=n {
                    heights[(c * n + iy) * nx + r * n + ix] = t.heights[iy * t.nx + ix];
                }
            }
        }
    }
    TerrainGrid {
        heightfield: Heightfield {
            origin: [0.0, 0.0],
            spacing: tile.spacing,
            nx,
            ny,
            heights,
        },
        rows,
        cols,
        tile_size: tile.size,
        kinds,
    }
}
