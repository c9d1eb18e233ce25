//! legged_gym's height scan: terrain heights at a grid of points around each
//! base (x forward, y left, turned with the base's yaw only), observed as
//! `clip(z_base − offset − h, ±clip) · scale`. Heights are bilinear, as the
//! contact model samples them (legged_gym takes the lowest of the nearest
//! samples instead).

use burn::tensor::{Device, Int, Tensor, TensorData};
use serde::{Deserialize, Serialize};

use crate::terrain::Heightfield;

/// Where and how to scan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HeightScanConfig {
    /// Append the scan to the policy and critic observations.
    pub enabled: bool,
    /// Forward offsets of the grid, base yaw frame (m).
    pub x: Vec<f32>,
    /// Lateral offsets of the grid, base yaw frame (m).
    pub y: Vec<f32>,
    /// Height below the base the scan is measured from (m).
    pub offset: f32,
    /// Clip of `z_base − offset − h` (m).
    pub clip: f32,
    /// Observation scale.
    pub scale: f32,
    /// Half-width of the uniform noise before scaling (m).
    pub noise: f32,
}

fn range(lo: f32, step: f32, n: usize) -> Vec<f32> {
    (0..n).map(|i| lo + step * i as f32).collect()
}

impl Default for HeightScanConfig {
    /// legged_gym: 17 × 11 points, 0.1 m apart, over 1.6 m × 1.0 m.
    fn default() -> Self {
        Self {
            enabled: false,
            x: range(-0.8, 0.1, 17),
            y: range(-0.5, 0.1, 11),
            offset: 0.5,
            clip: 1.0,
            scale: 5.0,
            noise: 0.1,
        }
    }
}

impl HeightScanConfig {
    /// Points in the scan (0 when disabled).
    pub fn num_points(&self) -> usize {
        if self.enabled {
            self.x.len() * self.y.len()
        } else {
            0
        }
    }

    /// Reject empty grids and non-positive scales, naming the key.
    pub fn validate(&self) -> Result<(), String> {
        if self.enabled && (self.x.is_empty() || self.y.is_empty()) {
            return Err("keys `observations.height_scan.x` and `.y` must not be empty".into());
        }
        let finite = self.x.iter().chain(&self.y).all(|v| v.is_finite());
        if !finite || !(self.clip > 0.0 && self.scale > 0.0 && self.noise >= 0.0) {
            return Err("key `observations.height_scan`: offsets must be finite, clip and scale positive, noise >= 0".into());
        }
        Ok(())
    }
}

/// The terrain on the device and the scan grid.
#[derive(Clone, Debug)]
pub struct HeightScan {
    heights: Tensor<1>,
    origin: [f32; 2],
    spacing: f32,
    nx: usize,
    ny: usize,
    /// Grid offsets, `[1, P]` each (x-major: point `i·|y| + j`).
    px: Tensor<2>,
    py: Tensor<2>,
    /// The configuration.
    pub cfg: HeightScanConfig,
}

impl HeightScan {
    /// Upload `terrain` and the grid of `cfg` to `device`.
    pub fn new(terrain: &Heightfield, cfg: &HeightScanConfig, device: &Device) -> Self {
        let (xs, ys): (Vec<f32>, Vec<f32>) = cfg
            .x
            .iter()
            .flat_map(|x| cfg.y.iter().map(move |y| (*x, *y)))
            .unzip();
        let p = xs.len();
        let row = |v: Vec<f32>| Tensor::<2>::from_data(TensorData::new(v, [1, p]), device);
        let n = terrain.heights.len();
        Self {
            heights: Tensor::<1>::from_data(TensorData::new(terrain.heights.clone(), [n]), device),
            origin: terrain.origin,
            spacing: terrain.spacing,
            nx: terrain.nx,
            ny: terrain.ny,
            px: row(xs),
            py: row(ys),
            cfg: cfg.clone(),
        }
    }

    /// Bilinear terrain height at world points `x, y` (`[N, P]` each).
    pub fn terrain_height(&self, x: Tensor<2>, y: Tensor<2>) -> Tensor<2> {
        let [n, p] = x.dims();
        let cell = |v: Tensor<2>, o: f32, count: usize| {
            let g = v
                .sub_scalar(o)
                .div_scalar(self.spacing)
                .clamp(0.0, (count - 1) as f32);
            let i = g.clone().floor().clamp_max((count - 2) as f32);
            (g - i.clone(), i.int())
        };
        let (fx, ix) = cell(x, self.origin[0], self.nx);
        let (fy, iy) = cell(y, self.origin[1], self.ny);
        let base: Tensor<2, Int> = iy.mul_scalar(self.nx as i64) + ix;
        let at = |d: i64| {
            let idx = base.clone().add_scalar(d).reshape([n * p]);
            self.heights.clone().select(0, idx).reshape([n, p])
        };
        let nx = self.nx as i64;
        let (h00, h10, h01, h11) = (at(0), at(1), at(nx), at(nx + 1));
        let one = |f: &Tensor<2>| f.clone().neg().add_scalar(1.0);
        let lo = h00 * one(&fx) + h10 * fx.clone();
        let hi = h01 * one(&fx) + h11 * fx;
        lo * one(&fy) + hi * fy
    }

    /// Height of each base above the terrain under it (m), `[N]`, for
    /// bases at `base_pos` `[N, 3]` (world frame).
    pub fn height_above_terrain(&self, base_pos: Tensor<2>) -> Tensor<1> {
        let x = base_pos.clone().narrow(1, 0, 1);
        let y = base_pos.clone().narrow(1, 1, 1);
        let z = base_pos.narrow(1, 2, 1);
        (z - self.terrain_height(x, y)).squeeze_dim::<1>(1)
    }

    /// The scan observation `[N, P]` for bases at `base_pos` `[N, 3]` with
    /// headings `yaw` `[N]`, before noise.
    pub fn observe(&self, base_pos: Tensor<2>, yaw: Tensor<1>) -> Tensor<2> {
        let n = yaw.dims()[0];
        let (c, s) = (yaw.clone().cos().reshape([n, 1]), yaw.sin().reshape([n, 1]));
        let bx = base_pos.clone().narrow(1, 0, 1);
        let by = base_pos.clone().narrow(1, 1, 1);
        let bz = base_pos.narrow(1, 2, 1);
        let wx = bx + c.clone() * self.px.clone() - s.clone() * self.py.clone();
        let wy = by + s * self.px.clone() + c * self.py.clone();
        let h = self.terrain_height(wx, wy);
        let k = &self.cfg;
        (bz.sub_scalar(k.offset) - h)
            .clamp(-k.clip, k.clip)
            .mul_scalar(k.scale)
    }
}
