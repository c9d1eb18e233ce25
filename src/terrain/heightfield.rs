//! A regular grid of terrain heights, sampled bilinearly. Flat ground is a
//! heightfield too.

use glam::Vec3;

/// Heights on a regular `nx × ny` grid; outside the grid the edge values
/// extend (clamped).
#[derive(Clone, Debug, PartialEq)]
pub struct Heightfield {
    /// World x, y of sample `(0, 0)` (m).
    pub origin: [f32; 2],
    /// Distance between samples along x and y (m).
    pub spacing: f32,
    /// Samples along x.
    pub nx: usize,
    /// Samples along y.
    pub ny: usize,
    /// Heights (m), row-major `[ny, nx]`: `heights[iy * nx + ix]`.
    pub heights: Vec<f32>,
}

impl Heightfield {
    /// Flat ground at height 0 everywhere.
    pub fn flat() -> Self {
        Self {
            origin: [-1.0, -1.0],
            spacing: 2.0,
            nx: 2,
            ny: 2,
            heights: vec![0.0; 4],
        }
    }

    /// A plane `z = x · tan(angle)` over `[-half, half]²` (exact under
    /// bilinear interpolation), for incline tests.
    pub fn incline_x(angle: f32, half: f32) -> Self {
        let t = angle.tan();
        Self {
            origin: [-half, -half],
            spacing: 2.0 * half,
            nx: 2,
            ny: 2,
            heights: vec![-half * t, half * t, -half * t, half * t],
        }
    }

    /// Build from a row-major `[ny, nx]` height array; `None` if sizes do not
    /// match, fewer than 2 samples per axis, spacing not positive, or a
    /// height is not finite.
    pub fn from_heights(
        origin: [f32; 2],
        spacing: f32,
        nx: usize,
        ny: usize,
        heights: Vec<f32>,
    ) -> Option<Self> {
        (nx >= 2
            && ny >= 2
            && spacing > 0.0
            && heights.len() == nx * ny
            && heights.iter().all(|h| h.is_finite()))
        .then_some(Self {
            origin,
            spacing,
            nx,
            ny,
            heights,
        })
    }

    /// Bilinear height at world `(x, y)` and the true surface normal of
    /// that height function there (unit, pointing up): beyond an edge,
    /// where the edge's heights extend, the surface is flat across the edge.
    pub fn height_and_normal(&self, x: f32, y: f32) -> (f32, Vec3) {
        let (gx, gy) = (
            (x - self.origin[0]) / self.spacing,
            (y - self.origin[1]) / self.spacing,
        );
        let fx = gx.clamp(0.0, (self.nx - 1) as f32);
        let fy = gy.clamp(0.0, (self.ny - 1) as f32);
        let ix = (fx as usize).min(self.nx - 2);
        let iy = (fy as usize).min(self.ny - 2);
        let u = fx - ix as f32;
        let v = fy - iy as f32;
        let h = |i: usize, j: usize| self.heights[j * self.nx + i];
        let (h00, h10, h01, h11) = (h(ix, iy), h(ix + 1, iy), h(ix, iy + 1), h(ix + 1, iy + 1));
        let height =
            h00 * (1.0 - u) * (1.0 - v) + h10 * u * (1.0 - v) + h01 * (1.0 - u) * v + h11 * u * v;
        // Beyond an edge the height is the edge's, so the surface is flat
        // across it: no slope along that axis there.
        let (inside_x, inside_y) = ((gx == fx) as u8 as f32, (gy == fy) as u8 as f32);
        let dhdx = inside_x * ((h10 - h00) * (1.0 - v) + (h11 - h01) * v) / self.spacing;
        let dhdy = inside_y * ((h01 - h00) * (1.0 - u) + (h11 - h10) * u) / self.spacing;
        (height, Vec3::new(-dhdx, -dhdy, 1.0).normalize())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn incline_is_exact_plane() {
        let hf = Heightfield::incline_x(0.3, 10.0);
        let (h, n) = hf.height_and_normal(2.0, -3.0);
        assert!((h - 2.0 * 0.3f32.tan()).abs() < 1e-5);
        let expect = Vec3::new(-0.3f32.sin(), 0.0, 0.3f32.cos());
        assert!((n - expect).length() < 1e-5);
    }

    #[test]
    fn bilinear_interpolates_corners() {
        let hf =
            Heightfield::from_heights([0.0, 0.0], 1.0, 2, 2, vec![0.0, 1.0, 2.0, 3.0]).unwrap();
        assert!((hf.height_and_normal(0.5, 0.5).0 - 1.5).abs() < 1e-6);
        assert!((hf.height_and_normal(1.0, 0.0).0 - 1.0).abs() < 1e-6);
    }
}
