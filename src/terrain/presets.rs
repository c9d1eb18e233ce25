//! Named terrains for the command line (`--terrain`), each with the points
//! where envs start.

use super::course::{course, wang, Segment};
use super::generators::{
    discrete_obstacles, pyramid_slope, pyramid_stairs, random_boxes, random_uniform, Tile,
};
use super::{terrain_grid, Heightfield};
use crate::rng::Rng;

/// A terrain preset.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
#[value(rename_all = "snake_case")]
pub enum TerrainPreset {
    /// Flat ground.
    Flat,
    /// Random uniform heights ±5 cm in 5 mm steps.
    Rough,
    /// Pyramid slope up, 0.3 rise over run.
    Slopes,
    /// Pyramid stairs up, 0.31 m × 0.1 m steps.
    Stairs,
    /// Discrete obstacles up to ±15 cm.
    Obstacles,
    /// Bellegarda's 100 random boxes up to 2 cm, walls at ±3 m.
    Boxes,
    /// legged_gym's 10 × 20 grid of tiles by difficulty and type.
    Grid,
    /// MASQ's uneven ground: a pyramid slope up (0.2 rise over run) with
    /// random uniform heights ±3 cm (5 mm steps) on top (the paper gives
    /// the combination, not the numbers; these are legged_gym's "rough
    /// slope" at a middle difficulty).
    Uneven,
    /// Wang et al.'s 15° slope: 10 climbs of 1.65 m at 15°, each between
    /// 1 m landings.
    WangSlope15,
    /// The same at 20° (the paper's steeper slope).
    WangSlope20,
    /// Wang et al.'s stairs: 10 flights of three 0.15 m steps (0.55 m
    /// treads) between 1 m landings.
    WangStairs,
    /// Wang et al.'s up-down slope: 10 units of a 15° climb, a 1 m top and a
    /// 15° descent, 1 m apart.
    WangUpDownSlope,
    /// Wang et al.'s up-down stairs: as the up-down slope, with flights of
    /// three 0.15 m steps.
    WangUpDownStairs,
    /// Wang et al.'s upslope-downstairs: a 15° climb, a 1 m top and a
    /// flight of three steps down to where it started, 10 units.
    WangUpslopeDownstairs,
}

impl TerrainPreset {
    /// `(levels, types, tile side in m)` of the presets that are a grid of
    /// tiles (spawn point `level · types + type`).
    pub fn grid_shape(self) -> Option<(usize, usize, f32)> {
        match self {
            TerrainPreset::Grid => Some((10, 20, Tile::default().size)),
            _ => None,
        }
    }

    /// Wang et al.'s course unit of this preset, if it is one.
    fn wang_unit(self) -> Option<Vec<Segment>> {
        let base = |climb| vec![Segment::Flat(wang::L0), climb, Segment::Flat(wang::L1)];
        Some(match self {
            TerrainPreset::WangSlope15 => base(wang::slope(15.0)),
            TerrainPreset::WangSlope20 => base(wang::slope(20.0)),
            TerrainPreset::WangStairs => base(wang::stairs(true)),
            TerrainPreset::WangUpDownSlope => {
                wang::combined(wang::slope(15.0), wang::slope(-15.0)).to_vec()
            }
            TerrainPreset::WangUpDownStairs => {
                wang::combined(wang::stairs(true), wang::stairs(false)).to_vec()
            }
            TerrainPreset::WangUpslopeDownstairs => {
                let up = wang::slope(15.0);
                wang::combined(up, wang::flight(-up.rise())).to_vec()
            }
            _ => return None,
        })
    }

    /// The heightfield and the x, y where envs start (env `e` uses point
    /// `e % len`).
    pub fn build(self, seed: u64) -> (Heightfield, Vec<[f32; 2]>) {
        let tile = Tile::default();
        let mut rng = Rng::new(seed);
        let centre = vec![[4.0, 4.0]];
        match self {
            TerrainPreset::Flat => (Heightfield::flat(), vec![[0.0, 0.0]]),
            TerrainPreset::Rough => (
                random_uniform(&tile, [0.0, 0.0], &mut rng, -0.05, 0.05, 0.005),
                centre,
            ),
            TerrainPreset::Slopes => (pyramid_slope(&tile, [0.0, 0.0], 0.3, true), centre),
            TerrainPreset::Stairs => (pyramid_stairs(&tile, [0.0, 0.0], 0.31, 0.1, true), centre),
            TerrainPreset::Obstacles => (
                discrete_obstacles(&tile, [0.0, 0.0], &mut rng, 0.15, 1.0, 2.0, 20),
                centre,
            ),
            TerrainPreset::Boxes => (
                random_boxes(&mut rng, 20.0, 6.0, 0.05, 100, 0.02, 1.0, 1.0),
                vec![[0.0, 0.0]],
            ),
            TerrainPreset::Uneven => {
                let mut hf = pyramid_slope(&tile, [0.0, 0.0], 0.2, true);
                let bumps = random_uniform(&tile, [0.0, 0.0], &mut rng, -0.03, 0.03, 0.005);
                for (h, b) in hf.heights.iter_mut().zip(bumps.heights) {
                    *h += b;
                }
                (hf, centre)
            }
            TerrainPreset::WangSlope15
            | TerrainPreset::WangSlope20
            | TerrainPreset::WangStairs
            | TerrainPreset::WangUpDownSlope
            | TerrainPreset::WangUpDownStairs
            | TerrainPreset::WangUpslopeDownstairs => {
                let unit = self.wang_unit().unwrap_or_default();
                let hf = course(wang::SPACING, wang::WIDTH, wang::L0, &unit, wang::UNITS);
                // Envs start on the first unit's level ground, facing +x.
                (hf, vec![[0.5 * wang::L0, 0.0]])
            }
            TerrainPreset::Grid => {
                let (rows, cols, _) = self.grid_shape().expect("a grid");
                let g = terrain_grid(rows, cols, &tile, [0.1, 0.1, 0.35, 0.25, 0.2], seed);
                let points = (0..g.rows)
                    .flat_map(|r| (0..g.cols).map(move |c| (r, c)))
                    .map(|(r, c)| g.tile_center(r, c))
                    .collect();
                (g.heightfield, points)
            }
        }
    }
}
