//! 3-vectors and 3×3 matrices of eight envs side by side, one env per lane
//! of a `wide::f32x8` (struct of arrays: `x` holds the eight envs' x
//! components): the [`Vector3`] / [`Matrix3`] the CPU stepper's lanes run
//! the spatial algebra on. Each operation is glam's `Vec3A` / `Mat3A`
//! operation lane by lane, in glam's order.

use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

use glam::{Mat3A, Vec3A};
use wide::f32x8;

use super::{ArticulatedInertia, Force, Matrix3, Motion, Pose, Vector3};

/// Envs side by side in one [`Vec3x8`].
pub const LANES: usize = 8;

/// Eight 3-vectors, one per lane.
#[derive(Clone, Copy, Debug, Default)]
pub struct Vec3x8 {
    /// The lanes' x components.
    pub x: f32x8,
    /// The lanes' y components.
    pub y: f32x8,
    /// The lanes' z components.
    pub z: f32x8,
}

/// Eight 3×3 matrices, one per lane, by columns.
#[derive(Clone, Copy, Debug, Default)]
pub struct Mat3x8 {
    /// First column.
    pub x_axis: Vec3x8,
    /// Second column.
    pub y_axis: Vec3x8,
    /// Third column.
    pub z_axis: Vec3x8,
}

/// Lane `l` of `v`.
#[inline(always)]
fn at(v: f32x8, l: usize) -> f32 {
    v.as_array()[l]
}

impl Vec3x8 {
    /// `vs[l]` in lane `l`; lanes past `vs.len()` repeat lane 0, so that
    /// the arithmetic of unused lanes stays that of a real env.
    pub fn from_lanes(vs: &[Vec3A]) -> Self {
        let mut c = [[0.0f32; LANES]; 3];
        for l in 0..LANES {
            let v = vs.get(l).or(vs.first()).copied().unwrap_or_default();
            [c[0][l], c[1][l], c[2][l]] = v.to_array();
        }
        Self::new(c[0].into(), c[1].into(), c[2].into())
    }

    /// The vector of lane `l`.
    #[inline]
    pub fn lane(&self, l: usize) -> Vec3A {
        Vec3A::new(at(self.x, l), at(self.y, l), at(self.z, l))
    }
}

impl Mat3x8 {
    /// `ms[l]` in lane `l`; lanes past `ms.len()` repeat lane 0.
    pub fn from_lanes(ms: &[Mat3A]) -> Self {
        let col = |k: usize| {
            let mut c = [Vec3A::ZERO; LANES];
            for (c, m) in c.iter_mut().zip(ms) {
                *c = m.col(k);
            }
            Vec3x8::from_lanes(&c[..ms.len().min(LANES)])
        };
        Self::from_cols(col(0), col(1), col(2))
    }

    /// The matrix of lane `l`.
    #[inline]
    pub fn lane(&self, l: usize) -> Mat3A {
        Mat3A::from_cols(
            self.x_axis.lane(l),
            self.y_axis.lane(l),
            self.z_axis.lane(l),
        )
    }
}

/// `x[l]` of each lane `l`; lanes past `x.len()` repeat lane 0.
pub fn lanes_of(x: &[f32]) -> f32x8 {
    f32x8::from(std::array::from_fn::<f32, LANES, _>(|l| {
        x.get(l).or(x.first()).copied().unwrap_or_default()
    }))
}

/// The angular and linear parts of `n ≤ LANES` lanes' 6-vectors `parts(l)`
/// side by side; lanes past `n` repeat lane 0.
fn six_from_lanes(n: usize, parts: impl Fn(usize) -> (Vec3A, Vec3A)) -> (Vec3x8, Vec3x8) {
    let (mut ang, mut lin) = ([Vec3A::ZERO; LANES], [Vec3A::ZERO; LANES]);
    let n = n.min(LANES);
    for l in 0..n {
        (ang[l], lin[l]) = parts(l);
    }
    (Vec3x8::from_lanes(&ang[..n]), Vec3x8::from_lanes(&lin[..n]))
}

impl Motion<Vec3x8> {
    /// `ms[l]` in lane `l`; lanes past `ms.len()` repeat lane 0.
    pub fn from_lanes(ms: &[Motion]) -> Self {
        let (ang, lin) = six_from_lanes(ms.len(), |l| (ms[l].ang, ms[l].lin));
        Motion { ang, lin }
    }

    /// The motion of lane `l`.
    #[inline]
    pub fn lane(&self, l: usize) -> Motion {
        Motion {
            ang: self.ang.lane(l),
            lin: self.lin.lane(l),
        }
    }
}

impl Force<Vec3x8> {
    /// `fs[l]` in lane `l`; lanes past `fs.len()` repeat lane 0.
    pub fn from_lanes(fs: &[Force]) -> Self {
        let (ang, lin) = six_from_lanes(fs.len(), |l| (fs[l].ang, fs[l].lin));
        Force { ang, lin }
    }

    /// The force of lane `l`.
    #[inline]
    pub fn lane(&self, l: usize) -> Force {
        Force {
            ang: self.ang.lane(l),
            lin: self.lin.lane(l),
        }
    }
}

impl Pose<Vec3x8> {
    /// `ps[l]` in lane `l`; lanes past `ps.len()` repeat lane 0.
    pub fn from_lanes(ps: &[Pose]) -> Self {
        let (mut rot, mut trans) = ([Mat3A::ZERO; LANES], [Vec3A::ZERO; LANES]);
        for (l, p) in ps.iter().take(LANES).enumerate() {
            (rot[l], trans[l]) = (p.rot, p.trans);
        }
        let n = ps.len().min(LANES);
        Pose {
            rot: Mat3x8::from_lanes(&rot[..n]),
            trans: Vec3x8::from_lanes(&trans[..n]),
        }
    }

    /// The pose of lane `l`.
    #[inline]
    pub fn lane(&self, l: usize) -> Pose {
        Pose {
            rot: self.rot.lane(l),
            trans: self.trans.lane(l),
        }
    }
}

impl ArticulatedInertia<Vec3x8> {
    /// `is[l]` in lane `l`; lanes past `is.len()` repeat lane 0.
    pub fn from_lanes(is: &[ArticulatedInertia]) -> Self {
        let block = |f: fn(&ArticulatedInertia) -> Mat3A| {
            let mut m = [Mat3A::ZERO; LANES];
            for (m, i) in m.iter_mut().zip(is) {
                *m = f(i);
            }
            Mat3x8::from_lanes(&m[..is.len().min(LANES)])
        };
        ArticulatedInertia {
            ang: block(|i| i.ang),
            cross: block(|i| i.cross),
            lin: block(|i| i.lin),
        }
    }
}

impl Vector3 for Vec3x8 {
    type Scalar = f32x8;
    type Mat = Mat3x8;
    const ZERO: Self = Vec3x8 {
        x: f32x8::ZERO,
        y: f32x8::ZERO,
        z: f32x8::ZERO,
    };
    #[inline(always)]
    fn splat(v: Vec3A) -> Self {
        Self::new(f32x8::splat(v.x), f32x8::splat(v.y), f32x8::splat(v.z))
    }
    #[inline(always)]
    fn new(x: f32x8, y: f32x8, z: f32x8) -> Self {
        Self { x, y, z }
    }
    #[inline(always)]
    fn xyz(self) -> [f32x8; 3] {
        [self.x, self.y, self.z]
    }
    #[inline(always)]
    fn dot(self, o: Self) -> f32x8 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    fn cross(self, o: Self) -> Self {
        Self {
            x: self.y * o.z - o.y * self.z,
            y: self.z * o.x - o.z * self.x,
            z: self.x * o.y - o.x * self.y,
        }
    }
    #[inline(always)]
    fn finite(self) -> f32x8 {
        self.x.is_finite() & self.y.is_finite() & self.z.is_finite()
    }
}

impl Add for Vec3x8 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl Sub for Vec3x8 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl Neg for Vec3x8 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}

impl Mul<f32x8> for Vec3x8 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: f32x8) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
}

impl AddAssign for Vec3x8 {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl SubAssign for Vec3x8 {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl Matrix3<Vec3x8> for Mat3x8 {
    const ZERO: Self = Mat3x8 {
        x_axis: Vec3x8::ZERO,
        y_axis: Vec3x8::ZERO,
        z_axis: Vec3x8::ZERO,
    };
    #[inline(always)]
    fn splat(m: Mat3A) -> Self {
        Self::from_cols(
            Vec3x8::splat(m.x_axis),
            Vec3x8::splat(m.y_axis),
            Vec3x8::splat(m.z_axis),
        )
    }
    #[inline(always)]
    fn from_cols(x_axis: Vec3x8, y_axis: Vec3x8, z_axis: Vec3x8) -> Self {
        Self {
            x_axis,
            y_axis,
            z_axis,
        }
    }
    #[inline(always)]
    fn cols(&self) -> [Vec3x8; 3] {
        [self.x_axis, self.y_axis, self.z_axis]
    }
    #[inline(always)]
    fn transpose(&self) -> Self {
        let [a, b, c] = self.cols();
        Self::from_cols(
            Vec3x8::new(a.x, b.x, c.x),
            Vec3x8::new(a.y, b.y, c.y),
            Vec3x8::new(a.z, b.z, c.z),
        )
    }
}

impl Mul<Vec3x8> for Mat3x8 {
    type Output = Vec3x8;
    #[inline(always)]
    fn mul(self, v: Vec3x8) -> Vec3x8 {
        let mut res = self.x_axis * v.x;
        res = res + self.y_axis * v.y;
        res + self.z_axis * v.z
    }
}

impl Mul for Mat3x8 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self::from_cols(self * o.x_axis, self * o.y_axis, self * o.z_axis)
    }
}

impl Mul<f32x8> for Mat3x8 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: f32x8) -> Self {
        Self::from_cols(self.x_axis * s, self.y_axis * s, self.z_axis * s)
    }
}

impl Add for Mat3x8 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::from_cols(
            self.x_axis + o.x_axis,
            self.y_axis + o.y_axis,
            self.z_axis + o.z_axis,
        )
    }
}

impl Sub for Mat3x8 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::from_cols(
            self.x_axis - o.x_axis,
            self.y_axis - o.y_axis,
            self.z_axis - o.z_axis,
        )
    }
}
