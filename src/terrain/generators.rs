//! Terrain generators, each deterministic for a seed: flat, random uniform
//! (rough), pyramid slopes and stairs (up or down), discrete obstacles, the
//! Bellegarda random boxes with side walls (Wang's courses are in
//! [`super::course`]). Every generator writes heights on a regular grid of `spacing`
//! metres; `origin` is the world x, y of sample (0, 0).
//!
//! Parameter choices follow legged_gym's terrain module where the papers are
//! silent: 0.1 m samples, 8 m tiles with a flat platform in the middle, slope
//! as rise over run, stairs 0.31 m deep.

use super::Heightfield;
use crate::rng::Rng;

/// A square tile of `size` metres sampled every `spacing` metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tile {
    /// Side (m).
    pub size: f32,
    /// Sample spacing (m).
    pub spacing: f32,
    /// Side of the flat platform in the middle (m).
    pub platform: f32,
}

impl Default for Tile {
    fn default() -> Self {
        Self {
            size: 8.0,
            spacing: 0.1,
            platform: 3.0,
        }
    }
}

impl Tile {
    /// Samples per side.
    pub fn samples(&self) -> usize {
        (self.size / self.spacing).round() as usize + 1
    }

    /// A tile of heights `h(x, y)` (tile-local coordinates, 0 at the corner).
    fn build(&self, origin: [f32; 2], h: impl Fn(f32, f32) -> f32) -> Heightfield {
        let n = self.samples();
        let mut heights = Vec::with_capacity(n * n);
        for iy in 0..n {
            for ix in 0..n {
                heights.push(h(ix as f32 * self.spacing, iy as f32 * self.spacing));
            }
        }
        Heightfield {
            origin,
            spacing: self.spacing,
            nx: n,
            ny: n,
            heights,
        }
    }

    /// Chebyshev distance from the tile centre, minus half the platform
    /// (≤ 0 on the platform).
    fn from_platform(&self, x: f32, y: f32) -> f32 {
        let c = 0.5 * self.size;
        (x - c).abs().max((y - c).abs()) - 0.5 * self.platform
    }
}

/// Flat ground at height 0.
pub fn flat(tile: &Tile, origin: [f32; 2]) -> Heightfield {
    tile.build(origin, |_, _| 0.0)
}

/// Independent uniform heights in `[lo, hi]`, quantised to `step` (m).
pub fn random_uniform(
    tile: &Tile,
    origin: [f32; 2],
    rng: &mut Rng,
    lo: f32,
    hi: f32,
    step: f32,
) -> Heightfield {
    let levels = ((hi - lo) / step).floor() as u64 + 1;
    let mut hf = flat(tile, origin);
    for h in hf.heights.iter_mut() {
        *h = lo + step * (rng.next_u64() % levels) as f32;
    }
    hf
}

/// A pyramid whose sides rise (`up`) or fall towards the central platform
/// with `slope` (rise over run).
pub fn pyramid_slope(tile: &Tile, origin: [f32; 2], slope: f32, up: bool) -> Heightfield {
    let half = 0.5 * (tile.size - tile.platform);
    let sign = if up { 1.0 } else { -1.0 };
    tile.build(origin, |x, y| {
        sign * slope * (half - tile.from_platform(x, y).max(0.0))
    })
}

/// Pyramid stairs of `step_height` per `step_width` rising (`up`) or falling
/// towards the central platform.
pub fn pyramid_stairs(
    tile: &Tile,
    origin: [f32; 2],
    step_width: f32,
    step_height: f32,
    up: bool,
) -> Heightfield {
    let half = 0.5 * (tile.size - tile.platform);
    let steps = (half / step_width).floor();
    let sign = if up { 1.0 } else { -1.0 };
    tile.build(origin, |x, y| {
        let d = tile.from_platform(x, y).max(0.0);
        let below = (d / step_width).floor().min(steps);
        sign * step_height * (steps - below)
    })
}

/// `count` axis-aligned rectangular obstacles of random height in
/// `[-max_height, max_height]` and side in `[min_side, max_side]`, off the
/// central platform.
#[allow(clippy::too_many_arguments)]
pub fn discrete_obstacles(
    tile: &Tile,
    origin: [f32; 2],
    rng: &mut Rng,
    max_height: f32,
    min_side: f32,
    max_side: f32,
    count: usize,
) -> Heightfield {
    let mut hf = flat(tile, origin);
    for _ in 0..count {
        let (w, l) = (rng.range(min_side, max_side), rng.range(min_side, max_side));
        let (cx, cy) = (rng.range(0.0, tile.size), rng.range(0.0, tile.size));
        let h = if rng.uniform() < 0.5 {
            max_height
        } else {
            -max_height
        } * rng.range(0.5, 1.0);
        stamp(&mut hf, |x, y| {
            ((x - cx).abs() <= 0.5 * w
                && (y - cy).abs() <= 0.5 * l
                && tile.from_platform(x, y) > 0.0)
                .then_some(h)
        });
    }
    hf
}

/// Bellegarda et al.'s rough course: `count` boxes up to `max_height` high,
/// up to `max_side` long and wide, randomly rotated, spread over a
/// `length × width` field ahead of the start (x ≥ 0, |y| ≤ width / 2), and
/// walls of `wall_height` at y = ±width / 2.
#[allow(clippy::too_many_arguments)]
pub fn random_boxes(
    rng: &mut Rng,
    length: f32,
    width: f32,
    spacing: f32,
    count: usize,
    max_height: f32,
    max_side: f32,
    wall_height: f32,
) -> Heightfield {
    let margin = 2.0;
    let nx = ((length + 2.0 * margin) / spacing).round() as usize + 1;
    let ny = (width / spacing).round() as usize + 1;
    let origin = [-margin, -0.5 * width];
    let mut hf = Heightfield {
        origin,
        spacing,
        nx,
        ny,
        heights: vec![0.0; nx * ny],
    };
    for _ in 0..count {
        let (w, l) = (rng.range(0.1, max_side), rng.range(0.1, max_side));
        let (cx, cy) = (rng.range(0.0, length), rng.range(-0.5 * width, 0.5 * width));
        let (s, c) = rng.range(0.0, std::f32::consts::PI).sin_cos();
        let h = rng.range(0.0, max_height);
        stamp(&mut hf, |x, y| {
            let (dx, dy) = (x + origin[0] - cx, y + origin[1] - cy);
            let (u, v) = (c * dx + s * dy, -s * dx + c * dy);
            (u.abs() <= 0.5 * w && v.abs() <= 0.5 * l).then_some(h)
        });
    }
    // Walls: the outermost sample rows on both sides.
    for ix in 0..nx {
        hf.heights[ix] = wall_height;
        hf.heights[(ny - 1) * nx + ix] = wall_height;
    }
    hf
}

/// Set every sample where `h(x, y)` is `Some`; `x, y` are field-local
/// (metres from sample (0, 0)).
fn stamp(hf: &mut Heightfield, h: impl Fn(f32, f32) -> Option<f32>) {
    for iy in 0..hf.ny {
        for ix in 0..hf.nx {
            if let Some(v) = h(ix as f32 * hf.spacing, iy as f32 * hf.spacing) {
                hf.heights[iy * hf.nx + ix] = v;
            }
        }
    }
}
