//! The number type the physics is written over: one env's `f32`, or one
//! `f32` per env lane in a `wide::f32x8` (the CPU stepper's lanes). Code
//! over [`Real`] is branch-free (both cases computed, one selected), so a
//! lane does the same IEEE operations in the same order as one env alone.

use std::ops::{Add, BitAnd, Div, Mul, Neg, Not, Sub};

use wide::f32x8;

/// `f32` arithmetic, comparisons to masks and selection by mask.
pub trait Real:
    Copy
    + std::fmt::Debug
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The result of a comparison, per lane.
    type Mask: Copy + std::fmt::Debug + BitAnd<Output = Self::Mask> + Not<Output = Self::Mask>;
    /// Lanes: 1 for `f32`.
    const LANES: usize;
    /// `x` in every lane.
    fn splat(x: f32) -> Self;
    /// Lane `l`'s value.
    fn lane(self, l: usize) -> f32;
    /// Lane `l` from `f(l)`.
    fn from_lanes(f: impl FnMut(usize) -> f32) -> Self;
    /// `|self|`.
    fn abs(self) -> Self;
    /// `self >= other`.
    fn ge(self, other: Self) -> Self::Mask;
    /// `self == other`.
    fn eq(self, other: Self) -> Self::Mask;
    /// The larger of the two, the other where one is NaN.
    fn max(self, other: Self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// `self > other`.
    fn gt(self, other: Self) -> Self::Mask;
    /// `self < other`.
    fn lt(self, other: Self) -> Self::Mask;
    /// `self <= other`.
    fn le(self, other: Self) -> Self::Mask;
    /// `if_true` where `mask` holds, else `if_false`.
    fn select(mask: Self::Mask, if_true: Self, if_false: Self) -> Self;
    /// Bit `l` set where lane `l` of `mask` holds (bit 0 for `f32`).
    fn mask_bits(mask: Self::Mask) -> u32;
    /// `(sin, cos)` of the angle in radians: `wide`'s vector sine and
    /// cosine (reduction by π/2 in three parts, then minimax polynomials),
    /// for `f32` its lane 0, so that one env gets a lane's bits and neither
    /// calls libm per lane. Within 2 ulp of the correctly rounded values
    /// (1e-7 where they are near zero) for |angle| ≤ 1000
    /// (`sin_cos_is_within_two_ulp`).
    fn sin_cos(self) -> (Self, Self);
}

impl Real for f32 {
    type Mask = bool;
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(x: f32) -> Self {
        x
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f32 {
        self
    }
    #[inline(always)]
    fn from_lanes(mut f: impl FnMut(usize) -> f32) -> Self {
        f(0)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline(always)]
    fn ge(self, other: Self) -> bool {
        self >= other
    }
    #[inline(always)]
    fn eq(self, other: Self) -> bool {
        self == other
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f32::max(self, other)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn select(mask: bool, if_true: Self, if_false: Self) -> Self {
        if mask {
            if_true
        } else {
            if_false
        }
    }
    #[inline(always)]
    fn mask_bits(mask: bool) -> u32 {
        mask as u32
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = f32x8::splat(self).sin_cos();
        (s.lane(0), c.lane(0))
    }
}

impl Real for f32x8 {
    type Mask = f32x8;
    const LANES: usize = 8;
    #[inline(always)]
    fn splat(x: f32) -> Self {
        f32x8::splat(x)
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f32 {
        self.as_array()[l]
    }
    #[inline(always)]
    fn from_lanes(f: impl FnMut(usize) -> f32) -> Self {
        f32x8::from(std::array::from_fn::<f32, 8, _>(f))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f32x8::abs(self)
    }
    #[inline(always)]
    fn ge(self, other: Self) -> f32x8 {
        self.simd_ge(other)
    }
    #[inline(always)]
    fn eq(self, other: Self) -> f32x8 {
        self.simd_eq(other)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f32x8::max(self, other)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32x8::sqrt(self)
    }
    #[inline(always)]
    fn gt(self, other: Self) -> f32x8 {
        self.simd_gt(other)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> f32x8 {
        self.simd_lt(other)
    }
    #[inline(always)]
    fn le(self, other: Self) -> f32x8 {
        self.simd_le(other)
    }
    #[inline(always)]
    fn select(mask: f32x8, if_true: Self, if_false: Self) -> Self {
        mask.select(if_true, if_false)
    }
    #[inline(always)]
    fn mask_bits(mask: f32x8) -> u32 {
        mask.to_bitmask()
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        f32x8::sin_cos(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units of the last place between `x` and `want`
    /// (rounded to f32).
    fn ulps(x: f32, want: f64) -> u32 {
        let w = want as f32;
        let key = |v: f32| {
            let b = v.to_bits() as i32;
            if b < 0 {
                i32::MIN - b
            } else {
                b
            }
        };
        key(x).abs_diff(key(w))
    }

    /// Against f64's sine and cosine on a dense grid out to ±1000 rad
    /// (a joint angle that wound up far), every 1e-4 rad near zero, and
    /// the quadrant boundaries; each lane of f32x8 gives f32's bits.
    #[test]
    fn sin_cos_is_within_two_ulp() {
        let mut angles: Vec<f32> = (-10_000..=10_000).map(|i| i as f32 * 1e-4).collect();
        angles.extend((-200_000..=200_000).map(|i| i as f32 * 5e-3));
        for k in -40..=40 {
            let b = k as f32 * std::f32::consts::FRAC_PI_2;
            angles.extend([b.next_down(), b, b.next_up()]);
        }
        for &a in &angles {
            let (s, c) = Real::sin_cos(a);
            let (ws, wc) = (a as f64).sin_cos();
            // Absolute 1e-7 where the value is near zero (ulps explode there).
            let ok = |x: f32, w: f64| ulps(x, w) <= 2 || (x as f64 - w).abs() < 1e-7;
            assert!(
                ok(s, ws) && ok(c, wc),
                "{a}: ({s}, {c}) against ({ws}, {wc})"
            );
        }
        for chunk in angles.chunks_exact(8) {
            let (s, c) = f32x8::from(<[f32; 8]>::try_from(chunk).unwrap()).sin_cos();
            for (l, &a) in chunk.iter().enumerate() {
                let (ss, sc) = Real::sin_cos(a);
                assert_eq!(s.lane(l).to_bits(), ss.to_bits(), "{a}");
                assert_eq!(c.lane(l).to_bits(), sc.to_bits(), "{a}");
            }
        }
    }

    /// Lane by lane, the f32x8 operations give the f32 ones' bits (NaN
    /// and the signed zeros of `max` aside, which the row math never
    /// feeds them), and a mask selects per lane.
    #[test]
    fn f32x8_lanes_are_f32_operations() {
        let a = [1.5f32, -2.0, 0.25, 3.0e-8, -7.0, 1.0e6, 0.1, -0.3];
        let b = [0.5f32, 4.0, -0.25, 1.0, 2.0, -1.0e-6, 0.7, -0.3];
        let (x, y) = (f32x8::from(a), f32x8::from(b));
        let ops: [(fn(f32, f32) -> f32, f32x8); 5] = [
            (|a, b| a + b, x + y),
            (|a, b| a * b, x * y),
            (|a, b| a / b, x / y),
            (|a, b| a.max(b), Real::max(x, y)),
            (|a, _| a.abs().sqrt(), Real::sqrt(x.abs())),
        ];
        for (scalar, lanes) in ops {
            for l in 0..8 {
                assert_eq!(lanes.to_array()[l].to_bits(), scalar(a[l], b[l]).to_bits());
            }
        }
        let picked = <f32x8 as Real>::select(x.gt(y), x, y).to_array();
        for l in 0..8 {
            let want = if a[l] > b[l] { a[l] } else { b[l] };
            assert_eq!(picked[l], want);
            assert_eq!(x.le(y).to_array()[l] != 0.0, a[l] <= b[l]);
        }
    }
}
