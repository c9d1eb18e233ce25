//! legged_gym's terrain curriculum, over Burn tensors so it runs on the
//! simulation's device: at reset, an env that walked more than half a tile
//! goes up a level, one that covered less than half the distance its command
//! asked for goes down (never below 0), and one that goes past the top level
//! is sent to a random level.

use burn::tensor::{Bool, Int, Tensor};

/// The rule's constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TerrainCurriculum {
    /// Difficulty levels (grid rows).
    pub num_levels: i64,
    /// Tile side (m).
    pub tile_size: f32,
    /// Episode length (s).
    pub episode_seconds: f32,
}

impl TerrainCurriculum {
    /// New levels `[num_envs]`.
    ///
    /// * `levels` — current level per env.
    /// * `distance` — distance walked from the env's origin this episode (m).
    /// * `command_speed` — norm of the commanded planar velocity (m/s).
    /// * `reset` — envs whose episode ended; the others keep their level.
    /// * `random_level` — a level in `[0, num_levels)` per env, used for the
    ///   envs that solved the top level.
    pub fn update(
        &self,
        levels: Tensor<1, Int>,
        distance: Tensor<1>,
        command_speed: Tensor<1>,
        reset: Tensor<1, Bool>,
        random_level: Tensor<1, Int>,
    ) -> Tensor<1, Int> {
        let up = distance.clone().greater_elem(0.5 * self.tile_size);
        let short = distance.lower(command_speed.mul_scalar(0.5 * self.episode_seconds));
        let down = short.bool_and(up.clone().bool_not());
        let moved = levels.clone() + up.int() - down.int();
        let solved = moved.clone().greater_equal_elem(self.num_levels);
        let next = moved.clamp_min(0).mask_where(solved, random_level);
        levels.mask_where(reset, next)
    }
}
