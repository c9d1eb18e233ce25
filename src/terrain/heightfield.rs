//! A regular grid of terrain heights, sampled bilinearly. Flat ground is a
//! heightfield too.

use glam::Vec3;

use crate::spatial::Real;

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
        let (h, [nx, ny, nz]) = self.height_and_normal_of(x, y);
        (h, Vec3::new(nx, ny, nz))
    }

    /// [`Self::height_and_normal`] at one point per lane (the same
    /// operations, lane by lane); the normal as `[x, y, z]`.
    pub fn height_and_normal_of<R: Real>(&self, x: R, y: R) -> (R, [R; 3]) {
        let spacing = R::splat(self.spacing);
        let (gx, gy) = (
            (x - R::splat(self.origin[0])) / spacing,
            (y - R::splat(self.origin[1])) / spacing,
        );
        let fx = clamp(gx, (self.nx - 1) as f32);
        let fy = clamp(gy, (self.ny - 1) as f32);
        let mut at = [0usize; 8];
        for (l, at) in at.iter_mut().enumerate().take(R::LANES) {
            let ix = (fx.lane(l) as usize).min(self.nx - 2);
            let iy = (fy.lane(l) as usize).min(self.ny - 2);
            *at = iy * self.nx + ix;
        }
        let corner = |di: usize| R::from_lanes(|l| self.heights[at[l] + di]);
        let (h00, h10) = (corner(0), corner(1));
        let (h01, h11) = (corner(self.nx), corner(self.nx + 1));
        let u = fx - R::from_lanes(|l| (at[l] % self.nx) as f32);
        let v = fy - R::from_lanes(|l| (at[l] / self.nx) as f32);
        let one = R::splat(1.0);
        let height =
            h00 * (one - u) * (one - v) + h10 * u * (one - v) + h01 * (one - u) * v + h11 * u * v;
        // Beyond an edge the height is the edge's, so the surface is flat
        // across it: no slope along that axis there.
        let inside = |g: R, f: R| R::select(g.eq(f), one, R::splat(0.0));
        let (inside_x, inside_y) = (inside(gx, fx), inside(gy, fy));
        let dhdx = inside_x * ((h10 - h00) * (one - v) + (h11 - h01) * v) / spacing;
        let dhdy = inside_y * ((h01 - h00) * (one - u) + (h11 - h10) * u) / spacing;
        // glam's `Vec3::normalize`: times the reciprocal of the length.
        let (nx, ny, nz) = (-dhdx, -dhdy, one);
        let inv = one / (nx * nx + ny * ny + nz * nz).sqrt();
        (height, [nx * inv, ny * inv, nz * inv])
    }
}

/// `x` clamped to `[0, hi]` as `f32::clamp` does (NaN stays NaN).
#[inline(always)]
fn clamp<R: Real>(x: R, hi: f32) -> R {
    let (lo, hi) = (R::splat(0.0), R::splat(hi));
    let x = R::select(x.lt(lo), lo, x);
    R::select(x.gt(hi), hi, x)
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
