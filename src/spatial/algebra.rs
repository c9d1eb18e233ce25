//! Spatial (6-D) algebra in Featherstone's convention.
//!
//! A motion vector is `(angular, linear)`: angular velocity `ω` and the
//! velocity of the point that coincides with the frame origin. A force vector
//! is `(angular, linear)`: the moment about the frame origin and the force.
//! Both are expressed in the coordinates of one frame; the frame is named by
//! the variable (`v_body`, `f_world`).
//!
//! A [`Pose`] is the placement of a frame B in a frame A
//! (`p_A = rot · p_B + trans`), the URDF `<origin>` convention. Its methods
//! move motion and force vectors between the two frames' coordinates.
//!
//! Every type is generic over its 3-vector ([`Vector3`]): glam's `Vec3A` /
//! `Mat3A` by default (one 4-lane SIMD register per vector or column, the
//! fourth lane unused: the ABA and contact passes are chains of these small
//! products, criterion ABA stage 1.76 → 1.11 µs against scalar `Vec3` /
//! `Mat3`, 2-core dev VM), or [`super::Vec3x8`] for eight envs side by side.
//! Both evaluate in the scalar operation order (a matrix times a vector as
//! `c₀x + c₁y + c₂z`, dot products left to right).

use glam::{Mat3, Mat3A, Quat, Vec3, Vec3A};

use super::{Matrix3, Real, Vector3};

/// The scalar of vector type `V`.
type S<V> = <V as Vector3>::Scalar;

/// Spatial motion vector (velocity, acceleration): `(ang, lin)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion<V = Vec3A> {
    /// Angular part ω (rad/s or rad/s²).
    pub ang: V,
    /// Linear part: velocity (acceleration) of the point at the frame origin.
    pub lin: V,
}

/// Spatial force vector (wrench, momentum): `(ang, lin)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force<V = Vec3A> {
    /// Moment about the frame origin (N·m).
    pub ang: V,
    /// Force (N).
    pub lin: V,
}

impl Motion {
    /// The zero motion.
    pub const ZERO: Motion = Motion {
        ang: Vec3A::ZERO,
        lin: Vec3A::ZERO,
    };

    /// Build from angular and linear parts.
    #[inline]
    pub fn new(ang: impl Into<Vec3A>, lin: impl Into<Vec3A>) -> Self {
        Self {
            ang: ang.into(),
            lin: lin.into(),
        }
    }

    /// True when every component is finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.ang.is_finite() && self.lin.is_finite()
    }
}

impl<V: Vector3> Motion<V> {
    /// The zero motion.
    #[inline(always)]
    pub fn zero() -> Self {
        Motion {
            ang: V::ZERO,
            lin: V::ZERO,
        }
    }

    /// Spatial cross product for motions, `self ×ₘ m`.
    #[inline]
    pub fn cross_motion(&self, m: &Motion<V>) -> Motion<V> {
        Motion {
            ang: self.ang.cross(m.ang),
            lin: self.ang.cross(m.lin) + self.lin.cross(m.ang),
        }
    }

    /// Spatial cross product for forces, `self ×* f`.
    #[inline]
    pub fn cross_force(&self, f: &Force<V>) -> Force<V> {
        Force {
            ang: self.ang.cross(f.ang) + self.lin.cross(f.lin),
            lin: self.ang.cross(f.lin),
        }
    }

    /// Power pairing `self · f` (W when velocity and force).
    #[inline]
    pub fn dot(&self, f: &Force<V>) -> S<V> {
        self.ang.dot(f.ang) + self.lin.dot(f.lin)
    }

    /// `self * s`.
    #[inline]
    pub fn scale(&self, s: S<V>) -> Motion<V> {
        Motion {
            ang: self.ang * s,
            lin: self.lin * s,
        }
    }

    /// Where every component is finite.
    #[inline]
    pub fn finite(&self) -> <S<V> as Real>::Mask {
        self.ang.finite() & self.lin.finite()
    }
}

impl Force {
    /// The zero force.
    pub const ZERO: Force = Force {
        ang: Vec3A::ZERO,
        lin: Vec3A::ZERO,
    };

    /// Build from moment and force.
    #[inline]
    pub fn new(ang: impl Into<Vec3A>, lin: impl Into<Vec3A>) -> Self {
        Self {
            ang: ang.into(),
            lin: lin.into(),
        }
    }
}

impl<V: Vector3> Force<V> {
    /// The zero force.
    #[inline(always)]
    pub fn zero() -> Self {
        Force {
            ang: V::ZERO,
            lin: V::ZERO,
        }
    }

    /// `self * s`.
    #[inline]
    pub fn scale(&self, s: S<V>) -> Force<V> {
        Force {
            ang: self.ang * s,
            lin: self.lin * s,
        }
    }

    /// The six components `[ang, lin]`.
    #[inline]
    pub fn to_array(&self) -> [S<V>; 6] {
        let ([a, b, c], [d, e, f]) = (self.ang.xyz(), self.lin.xyz());
        [a, b, c, d, e, f]
    }
}

/// `+`, `-`, `+=` and `-=` of a spatial 6-vector type, component-wise on
/// its angular and linear parts.
macro_rules! six_vector_ops {
    ($t:ident) => {
        impl<V: Vector3> std::ops::Add for $t<V> {
            type Output = $t<V>;
            #[inline]
            fn add(self, o: $t<V>) -> $t<V> {
                $t {
                    ang: self.ang + o.ang,
                    lin: self.lin + o.lin,
                }
            }
        }

        impl<V: Vector3> std::ops::Sub for $t<V> {
            type Output = $t<V>;
            #[inline]
            fn sub(self, o: $t<V>) -> $t<V> {
                $t {
                    ang: self.ang - o.ang,
                    lin: self.lin - o.lin,
                }
            }
        }

        impl<V: Vector3> std::ops::AddAssign for $t<V> {
            #[inline]
            fn add_assign(&mut self, o: $t<V>) {
                self.ang += o.ang;
                self.lin += o.lin;
            }
        }

        impl<V: Vector3> std::ops::SubAssign for $t<V> {
            #[inline]
            fn sub_assign(&mut self, o: $t<V>) {
                self.ang -= o.ang;
                self.lin -= o.lin;
            }
        }
    };
}

six_vector_ops!(Motion);
six_vector_ops!(Force);

/// Placement of frame B in frame A: `p_A = rot · p_B + trans`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose<V: Vector3 = Vec3A> {
    /// Rotation taking B coordinates to A coordinates.
    pub rot: V::Mat,
    /// Origin of B in A coordinates (m).
    pub trans: V,
}

impl<V: Vector3> Default for Pose<V> {
    #[inline]
    fn default() -> Self {
        Pose {
            rot: V::Mat::splat(Mat3A::IDENTITY),
            trans: V::ZERO,
        }
    }
}

impl Pose {
    /// B coincides with A.
    pub const IDENTITY: Pose = Pose {
        rot: Mat3A::IDENTITY,
        trans: Vec3A::ZERO,
    };

    /// Build from rotation and translation.
    #[inline]
    pub fn new(rot: impl Into<Mat3A>, trans: impl Into<Vec3A>) -> Self {
        Self {
            rot: rot.into(),
            trans: trans.into(),
        }
    }

    /// From a unit quaternion and translation.
    #[inline]
    pub fn from_quat(q: Quat, trans: Vec3) -> Self {
        Self {
            rot: Mat3A::from_quat(q),
            trans: trans.into(),
        }
    }

    /// URDF `<origin xyz rpy>`: rotation `Rz(yaw)·Ry(pitch)·Rx(roll)`.
    #[inline]
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let r = Mat3A::from_rotation_z(rpy[2] as f32)
            * Mat3A::from_rotation_y(rpy[1] as f32)
            * Mat3A::from_rotation_x(rpy[0] as f32);
        Self {
            rot: r,
            trans: Vec3A::new(xyz[0] as f32, xyz[1] as f32, xyz[2] as f32),
        }
    }

    /// A in B.
    #[inline]
    pub fn inverse(&self) -> Pose {
        let rt = self.rot.transpose();
        Pose {
            rot: rt,
            trans: -(rt * self.trans),
        }
    }

    /// A point given in B, in A coordinates.
    #[inline]
    pub fn point(&self, p_b: Vec3) -> Vec3 {
        (self.rot * Vec3A::from(p_b) + self.trans).into()
    }
}

impl<V: Vector3> Pose<V> {
    /// Composition: `self` is B in A, `child` is C in B; returns C in A.
    #[inline]
    pub fn then(&self, child: &Pose<V>) -> Pose<V> {
        Pose {
            rot: self.rot * child.rot,
            trans: self.rot * child.trans + self.trans,
        }
    }

    /// Motion in B coordinates → A coordinates.
    #[inline]
    pub fn motion_to_parent(&self, m: &Motion<V>) -> Motion<V> {
        let ang = self.rot * m.ang;
        Motion {
            ang,
            lin: self.rot * m.lin + self.trans.cross(ang),
        }
    }

    /// Motion in A coordinates → B coordinates.
    #[inline]
    pub fn motion_from_parent(&self, m: &Motion<V>) -> Motion<V> {
        let rt = self.rot.transpose();
        Motion {
            ang: rt * m.ang,
            lin: rt * (m.lin - self.trans.cross(m.ang)),
        }
    }

    /// Force in B coordinates → A coordinates.
    #[inline]
    pub fn force_to_parent(&self, f: &Force<V>) -> Force<V> {
        let lin = self.rot * f.lin;
        Force {
            ang: self.rot * f.ang + self.trans.cross(lin),
            lin,
        }
    }

    /// Force in A coordinates → B coordinates.
    #[inline]
    pub fn force_from_parent(&self, f: &Force<V>) -> Force<V> {
        let rt = self.rot.transpose();
        Force {
            ang: rt * (f.ang - self.trans.cross(f.lin)),
            lin: rt * f.lin,
        }
    }

    /// An inertia about B's origin in B coordinates → about A's origin in A
    /// coordinates (`Xᵀ I X`).
    ///
    /// With the blocks rotated into A (`a`, `b`, `c`) and `t = [trans]×`,
    /// the shift is `ang = a − b t + t bᵀ − t c t`, `cross = b + t c`.
    /// Since `tᵀ = −t`, `t bᵀ = −(b t)ᵀ`, and `t c t` is symmetric, so with
    /// `e = t c` and `f = (b + e/2) t` the rotational block is
    /// `a − f − fᵀ`: two products with `t` instead of five. This uses the
    /// symmetry of `lin` (exact for spatial inertias; the rotated float
    /// block is symmetric to rounding, so the two forms differ by rounding).
    #[inline]
    pub fn inertia_to_parent(&self, i: &ArticulatedInertia<V>) -> ArticulatedInertia<V> {
        let r = self.rot;
        let rt = r.transpose();
        let a = r * i.ang * rt;
        let b = r * i.cross * rt;
        let c = r * i.lin * rt;
        let t = self.trans;
        let e = skew_mul(t, &c);
        let f = mul_skew(&(b + e * S::<V>::splat(0.5)), t);
        ArticulatedInertia {
            ang: a - f - f.transpose(),
            cross: b + e,
            lin: c,
        }
    }
}

/// `[v]× m`, column by column (`v × m_k`).
#[inline]
fn skew_mul<V: Vector3>(v: V, m: &V::Mat) -> V::Mat {
    let [x, y, z] = m.cols();
    V::Mat::from_cols(v.cross(x), v.cross(y), v.cross(z))
}

/// `m [v]×`: column `k` is `m` times column `k` of `[v]×`.
#[inline]
fn mul_skew<V: Vector3>(m: &V::Mat, v: V) -> V::Mat {
    let [mx, my, mz] = m.cols();
    let [x, y, z] = v.xyz();
    V::Mat::from_cols(my * z - mz * y, mz * x - mx * z, mx * y - my * x)
}

/// Skew-symmetric matrix `[v]×` with `[v]× w = v × w`.
#[inline]
pub fn skew(v: Vec3) -> Mat3A {
    Mat3A::from_cols(
        Vec3A::new(0.0, v.z, -v.y),
        Vec3A::new(-v.z, 0.0, v.x),
        Vec3A::new(v.y, -v.x, 0.0),
    )
}

/// Symmetric 6×6 spatial (articulated or rigid) inertia in block form
/// `[[ang, cross], [crossᵀ, lin]]`, mapping a motion to a force:
/// `n = ang·ω + cross·v`, `f = crossᵀ·ω + lin·v`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArticulatedInertia<V: Vector3 = Vec3A> {
    /// Rotational block (kg·m²), symmetric.
    pub ang: V::Mat,
    /// Coupling block (kg·m).
    pub cross: V::Mat,
    /// Translational block (kg), symmetric.
    pub lin: V::Mat,
}

impl<V: Vector3> Default for ArticulatedInertia<V> {
    #[inline]
    fn default() -> Self {
        Self::zero()
    }
}

impl ArticulatedInertia {
    /// The zero inertia.
    pub const ZERO: ArticulatedInertia = ArticulatedInertia {
        ang: Mat3A::ZERO,
        cross: Mat3A::ZERO,
        lin: Mat3A::ZERO,
    };

    /// Rigid body of `mass` (kg) with centre of mass `com` (m) and rotational
    /// inertia `inertia_com` about the centre of mass (kg·m²), all in the
    /// body frame; the result is about the body-frame origin.
    #[inline]
    pub fn rigid(mass: f32, com: Vec3, inertia_com: Mat3) -> Self {
        let cx = skew(com);
        ArticulatedInertia {
            ang: Mat3A::from(inertia_com) - mass * cx * cx,
            cross: mass * cx,
            lin: Mat3A::from_diagonal(Vec3::splat(mass)),
        }
    }
}

impl<V: Vector3> ArticulatedInertia<V> {
    /// `i` in every lane.
    #[inline]
    pub fn splat(i: &ArticulatedInertia) -> Self {
        ArticulatedInertia {
            ang: V::Mat::splat(i.ang),
            cross: V::Mat::splat(i.cross),
            lin: V::Mat::splat(i.lin),
        }
    }

    /// The zero inertia.
    #[inline(always)]
    pub fn zero() -> Self {
        ArticulatedInertia {
            ang: V::Mat::ZERO,
            cross: V::Mat::ZERO,
            lin: V::Mat::ZERO,
        }
    }

    /// `I · m`.
    #[inline]
    pub fn mul_motion(&self, m: &Motion<V>) -> Force<V> {
        Force {
            ang: self.ang * m.ang + self.cross * m.lin,
            lin: self.cross.transpose() * m.ang + self.lin * m.lin,
        }
    }

    /// `self − u uᵀ / d` for a force-like column `u` (ABA's projection).
    #[inline]
    pub fn sub_outer(&self, u: &Force<V>, d: S<V>) -> Self {
        let inv = S::<V>::splat(1.0) / d;
        ArticulatedInertia {
            ang: self.ang - outer(u.ang, u.ang * inv),
            cross: self.cross - outer(u.ang, u.lin * inv),
            lin: self.lin - outer(u.lin, u.lin * inv),
        }
    }

    /// The full 6×6 matrix, rows and columns ordered `[ang, lin]`.
    #[inline]
    pub fn to_mat6(&self) -> [[S<V>; 6]; 6] {
        let mut m = [[S::<V>::splat(0.0); 6]; 6];
        let (ang, cross, lin) = (self.ang.cols(), self.cross.cols(), self.lin.cols());
        for r in 0..3 {
            for c in 0..3 {
                m[r][c] = ang[c].xyz()[r];
                m[r][c + 3] = cross[c].xyz()[r];
                m[r + 3][c] = cross[r].xyz()[c];
                m[r + 3][c + 3] = lin[c].xyz()[r];
            }
        }
        m
    }
}

impl<V: Vector3> std::ops::Add for ArticulatedInertia<V> {
    type Output = ArticulatedInertia<V>;
    #[inline]
    fn add(self, o: Self) -> Self {
        ArticulatedInertia {
            ang: self.ang + o.ang,
            cross: self.cross + o.cross,
            lin: self.lin + o.lin,
        }
    }
}

impl<V: Vector3> std::ops::AddAssign for ArticulatedInertia<V> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

/// Outer product `a bᵀ`.
#[inline]
pub fn outer<V: Vector3>(a: V, b: V) -> V::Mat {
    let [x, y, z] = b.xyz();
    V::Mat::from_cols(a * x, a * y, a * z)
}

/// Cholesky factor of a symmetric positive-definite 6×6 matrix, for solving
/// `I a = f` with the base's articulated inertia.
#[derive(Clone, Copy, Debug, Default)]
pub struct Cholesky6<R = f32> {
    /// `L` below the diagonal, `1 / L_jj` on it (solves multiply).
    l: [[R; 6]; 6],
}

impl Cholesky6 {
    /// Factor `m = L Lᵀ`; `None` when `m` is not positive definite.
    #[inline]
    pub fn factor(m: &[[f32; 6]; 6]) -> Option<Self> {
        let (ch, ok) = Cholesky6::factor_where(m);
        ok.then_some(ch)
    }
}

impl<R: Real> Cholesky6<R> {
    /// Factor `m = L Lᵀ`, and where (per lane) `m` is positive definite;
    /// elsewhere the factor is not meaningful.
    #[inline]
    pub fn factor_where(m: &[[R; 6]; 6]) -> (Self, R::Mask) {
        let zero = R::splat(0.0);
        let mut l = [[zero; 6]; 6];
        let mut ok = R::splat(1.0).gt(zero);
        for j in 0..6 {
            let mut d = m[j][j];
            for k in 0..j {
                d = d - l[j][k] * l[j][k];
            }
            ok = ok & d.gt(zero);
            let inv = R::splat(1.0) / d.sqrt();
            l[j][j] = inv;
            for i in j + 1..6 {
                let mut s = m[i][j];
                for k in 0..j {
                    s = s - l[i][k] * l[j][k];
                }
                l[i][j] = s * inv;
            }
        }
        (Self { l }, ok)
    }

    /// Solve `m x = b`.
    #[inline]
    pub fn solve(&self, b: [R; 6]) -> [R; 6] {
        let l = &self.l;
        let mut y = [R::splat(0.0); 6];
        for i in 0..6 {
            let mut s = b[i];
            for k in 0..i {
                s = s - l[i][k] * y[k];
            }
            y[i] = s * l[i][i];
        }
        let mut x = [R::splat(0.0); 6];
        for i in (0..6).rev() {
            let mut s = y[i];
            for k in i + 1..6 {
                s = s - l[k][i] * x[k];
            }
            x[i] = s * l[i][i];
        }
        x
    }

    /// Solve `I a = f` for a spatial force, returning a motion.
    #[inline]
    pub fn solve_force<V: Vector3<Scalar = R>>(&self, f: &Force<V>) -> Motion<V> {
        let x = self.solve(f.to_array());
        Motion {
            ang: V::new(x[0], x[1], x[2]),
            lin: V::new(x[3], x[4], x[5]),
        }
    }

    /// This factor with `lane_of` applied to every entry (e.g. one lane of
    /// a factor of lanes).
    pub fn map<T: Copy + Default>(&self, lane_of: impl Fn(R) -> T) -> Cholesky6<T> {
        Cholesky6 {
            l: self.l.map(|row| row.map(&lane_of)),
        }
    }
}

#[cfg(test)]
#[path = "algebra_tests.rs"]
mod tests;
