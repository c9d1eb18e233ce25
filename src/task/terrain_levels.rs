//! legged_gym's terrain curriculum wired to the envs: each env has a level
//! (grid row) and a terrain type (grid column, fixed); at a reset the
//! [`TerrainCurriculum`] rule moves its level and the env restarts at the
//! centre of its new tile.

use burn::tensor::{Bool, Device, Distribution, Int, Tensor, TensorData};
use serde::{Deserialize, Serialize};

use crate::terrain::TerrainCurriculum;

/// The curriculum's switches.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TerrainLevelsConfig {
    /// Move envs between difficulty levels (needs `terrain = "grid"`).
    pub enabled: bool,
    /// Envs start at a random level in `[0, max_init_level]`.
    pub max_init_level: i64,
}

impl Default for TerrainLevelsConfig {
    /// legged_gym: on, starting levels 0–5.
    fn default() -> Self {
        Self {
            enabled: false,
            max_init_level: 5,
        }
    }
}

/// Levels, types and the table of tile centres, on the device.
#[derive(Clone, Debug)]
pub struct TerrainLevels {
    /// Level (row) per env, `[N]`.
    pub levels: Tensor<1, Int>,
    types: Tensor<1, Int>,
    /// Ground point at each tile's centre, `[rows · cols, 3]`, row-major.
    table: Tensor<2>,
    cols: usize,
    rule: TerrainCurriculum,
}

fn random_ints(n: usize, below: i64, device: &Device) -> Tensor<1, Int> {
    Tensor::<1>::random([n], Distribution::Uniform(0.0, below as f64), device)
        .floor()
        .clamp_max((below - 1) as f32)
        .int()
}

impl TerrainLevels {
    /// `n` envs over a `rows × cols` grid whose tile centres (ground points)
    /// are `centres` (`[rows · cols, 3]` row-major); env `e` has type `e % cols`.
    pub fn new(
        cfg: &TerrainLevelsConfig,
        rule: TerrainCurriculum,
        cols: usize,
        centres: Vec<f32>,
        n: usize,
        device: &Device,
    ) -> Self {
        let tiles = centres.len() / 3;
        let types: Vec<i64> = (0..n).map(|e| (e % cols) as i64).collect();
        let top = cfg.max_init_level.clamp(0, rule.num_levels - 1);
        Self {
            levels: random_ints(n, top + 1, device),
            types: Tensor::<1, Int>::from_data(TensorData::new(types, [n]), device),
            table: Tensor::<2>::from_data(TensorData::new(centres, [tiles, 3]), device),
            cols,
            rule,
        }
    }

    /// Each env's tile centre, `[N, 3]`.
    pub fn origins(&self) -> Tensor<2> {
        let idx = self.levels.clone().mul_scalar(self.cols as i64) + self.types.clone();
        self.table.clone().select(0, idx)
    }

    /// Apply the rule to the envs in `reset`: `base_xy` `[N, 2]` where the
    /// bases are now, `command_speed` `[N]` their planar command.
    pub fn update(&mut self, base_xy: Tensor<2>, command_speed: Tensor<1>, reset: Tensor<1, Bool>) {
        let n = command_speed.dims()[0];
        let start = self.origins().narrow(1, 0, 2);
        let distance = (base_xy - start).square().sum_dim(1).sqrt().reshape([n]);
        let random = random_ints(n, self.rule.num_levels, &command_speed.device());
        self.levels = self
            .rule
            .update(self.levels.clone(), distance, command_speed, reset, random);
    }

    /// Mean level, `[1]`.
    pub fn mean_level(&self) -> Tensor<1> {
        self.levels.clone().float().mean()
    }
}
