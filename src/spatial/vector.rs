//! The 3-vectors and 3×3 matrices the spatial algebra is written over:
//! glam's `Vec3A` / `Mat3A` for one env, [`super::Vec3x8`] /
//! [`super::Mat3x8`] for one env per lane of eight. Every operation of the
//! lane types does, lane by lane, the IEEE operations of glam's in glam's
//! order (a matrix times a vector as `(c₀x + c₁y) + c₂z`, dot products left
//! to right), so code over [`Vector3`] gives each lane the bits it gives
//! one env.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

use glam::{Mat3A, Vec3, Vec3A};

use super::Real;

/// A 3-vector of [`Self::Scalar`]s.
pub trait Vector3:
    Copy
    + Debug
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Neg<Output = Self>
    + Mul<Self::Scalar, Output = Self>
    + AddAssign
    + SubAssign
{
    /// One component.
    type Scalar: Real;
    /// The 3×3 matrix of the same scalars.
    type Mat: Matrix3<Self>;
    /// The zero vector.
    const ZERO: Self;
    /// `v` in every lane.
    fn splat(v: Vec3A) -> Self;
    /// From components.
    fn new(x: Self::Scalar, y: Self::Scalar, z: Self::Scalar) -> Self;
    /// The components `[x, y, z]`.
    fn xyz(self) -> [Self::Scalar; 3];
    /// `(x x' + y y') + z z'`.
    fn dot(self, o: Self) -> Self::Scalar;
    /// `self × o`.
    fn cross(self, o: Self) -> Self;
    /// Where every component is finite.
    fn finite(self) -> <Self::Scalar as Real>::Mask;
    /// `a` where `mask` holds, else `b`, per lane.
    fn select(mask: <Self::Scalar as Real>::Mask, a: Self, b: Self) -> Self {
        let ([ax, ay, az], [bx, by, bz]) = (a.xyz(), b.xyz());
        let pick = |a, b| Self::Scalar::select(mask, a, b);
        Self::new(pick(ax, bx), pick(ay, by), pick(az, bz))
    }
}

/// A 3×3 matrix acting on `V`, stored by columns.
pub trait Matrix3<V: Vector3>:
    Copy
    + Debug
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Mul<V, Output = V>
    + Mul<V::Scalar, Output = Self>
{
    /// The zero matrix.
    const ZERO: Self;
    /// `m` in every lane.
    fn splat(m: Mat3A) -> Self;
    /// From columns.
    fn from_cols(x: V, y: V, z: V) -> Self;
    /// The columns.
    fn cols(&self) -> [V; 3];
    /// `mᵀ`.
    fn transpose(&self) -> Self;
    /// Rotation by `angle` (rad) about the unit `axis`: glam's formula
    /// (Rodrigues' in glam's order) with [`Real::sin_cos`], so a lane has
    /// one env's bits.
    fn from_axis_angle(axis: Vec3, angle: V::Scalar) -> Self {
        let (sin, cos) = angle.sin_cos();
        let s = V::Scalar::splat;
        let (x, y, z) = (s(axis.x), s(axis.y), s(axis.z));
        let (xsin, ysin, zsin) = (x * sin, y * sin, z * sin);
        let (x2, y2, z2) = (x * x, y * y, z * z);
        let omc = s(1.0) - cos;
        let xyomc = x * y * omc;
        let xzomc = x * z * omc;
        let yzomc = y * z * omc;
        Self::from_cols(
            V::new(x2 * omc + cos, xyomc + zsin, xzomc - ysin),
            V::new(xyomc - zsin, y2 * omc + cos, yzomc + xsin),
            V::new(xzomc + ysin, yzomc - xsin, z2 * omc + cos),
        )
    }
}

impl Vector3 for Vec3A {
    type Scalar = f32;
    type Mat = Mat3A;
    const ZERO: Self = Vec3A::ZERO;
    #[inline(always)]
    fn splat(v: Vec3A) -> Self {
        v
    }
    #[inline(always)]
    fn new(x: f32, y: f32, z: f32) -> Self {
        Vec3A::new(x, y, z)
    }
    #[inline(always)]
    fn xyz(self) -> [f32; 3] {
        self.to_array()
    }
    #[inline(always)]
    fn dot(self, o: Self) -> f32 {
        Vec3A::dot(self, o)
    }
    #[inline(always)]
    fn cross(self, o: Self) -> Self {
        Vec3A::cross(self, o)
    }
    #[inline(always)]
    fn finite(self) -> bool {
        self.is_finite()
    }
}

impl Matrix3<Vec3A> for Mat3A {
    const ZERO: Self = Mat3A::ZERO;
    #[inline(always)]
    fn splat(m: Mat3A) -> Self {
        m
    }
    #[inline(always)]
    fn from_cols(x: Vec3A, y: Vec3A, z: Vec3A) -> Self {
        Mat3A::from_cols(x, y, z)
    }
    #[inline(always)]
    fn cols(&self) -> [Vec3A; 3] {
        [self.x_axis, self.y_axis, self.z_axis]
    }
    #[inline(always)]
    fn transpose(&self) -> Self {
        Mat3A::transpose(self)
    }
}
