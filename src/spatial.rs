//! Spatial (6-D) algebra in Featherstone's convention, f32.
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
//! Vectors and 3×3 blocks are glam's `Vec3A` / `Mat3A` (one 4-lane SIMD
//! register per vector or column, the fourth lane unused): the ABA and
//! contact passes are chains of these small products (criterion ABA stage
//! 1.76 → 1.11 µs against scalar `Vec3` / `Mat3`, 2-core dev VM).
//! glam evaluates them in the scalar operation order (a matrix times a
//! vector as `c₀x + c₁y + c₂z`, dot products left to right).

use glam::{Mat3, Mat3A, Quat, Vec3, Vec3A};

/// Spatial motion vector (velocity, acceleration): `(ang, lin)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Angular part ω (rad/s or rad/s²).
    pub ang: Vec3A,
    /// Linear part: velocity (acceleration) of the point at the frame origin.
    pub lin: Vec3A,
}

/// Spatial force vector (wrench, momentum): `(ang, lin)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// Moment about the frame origin (N·m).
    pub ang: Vec3A,
    /// Force (N).
    pub lin: Vec3A,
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

    /// Spatial cross product for motions, `self ×ₘ m`.
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            ang: self.ang.cross(m.ang),
            lin: self.ang.cross(m.lin) + self.lin.cross(m.ang),
        }
    }

    /// Spatial cross product for forces, `self ×* f`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            ang: self.ang.cross(f.ang) + self.lin.cross(f.lin),
            lin: self.ang.cross(f.lin),
        }
    }

    /// Power pairing `self · f` (W when velocity and force).
    #[inline]
    pub fn dot(&self, f: &Force) -> f32 {
        self.ang.dot(f.ang) + self.lin.dot(f.lin)
    }

    /// `self * s`.
    #[inline]
    pub fn scale(&self, s: f32) -> Motion {
        Motion {
            ang: self.ang * s,
            lin: self.lin * s,
        }
    }

    /// True when every component is finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.ang.is_finite() && self.lin.is_finite()
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    #[inline]
    fn add(self, o: Motion) -> Motion {
        Motion {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }
}

impl std::ops::Sub for Motion {
    type Output = Motion;
    #[inline]
    fn sub(self, o: Motion) -> Motion {
        Motion {
            ang: self.ang - o.ang,
            lin: self.lin - o.lin,
        }
    }
}

impl std::ops::AddAssign for Motion {
    #[inline]
    fn add_assign(&mut self, o: Motion) {
        self.ang += o.ang;
        self.lin += o.lin;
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

    /// `self * s`.
    #[inline]
    pub fn scale(&self, s: f32) -> Force {
        Force {
            ang: self.ang * s,
            lin: self.lin * s,
        }
    }

    /// The six components `[ang, lin]`.
    #[inline]
    pub fn to_array(&self) -> [f32; 6] {
        [
            self.ang.x, self.ang.y, self.ang.z, self.lin.x, self.lin.y, self.lin.z,
        ]
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    #[inline]
    fn add(self, o: Force) -> Force {
        Force {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }
}

impl std::ops::Sub for Force {
    type Output = Force;
    #[inline]
    fn sub(self, o: Force) -> Force {
        Force {
            ang: self.ang - o.ang,
            lin: self.lin - o.lin,
        }
    }
}

impl std::ops::AddAssign for Force {
    #[inline]
    fn add_assign(&mut self, o: Force) {
        self.ang += o.ang;
        self.lin += o.lin;
    }
}

impl std::ops::SubAssign for Force {
    #[inline]
    fn sub_assign(&mut self, o: Force) {
        self.ang -= o.ang;
        self.lin -= o.lin;
    }
}

/// Placement of frame B in frame A: `p_A = rot · p_B + trans`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Rotation taking B coordinates to A coordinates.
    pub rot: Mat3A,
    /// Origin of B in A coordinates (m).
    pub trans: Vec3A,
}

impl Default for Pose {
    #[inline]
    fn default() -> Self {
        Self::IDENTITY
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

    /// Composition: `self` is B in A, `child` is C in B; returns C in A.
    #[inline]
    pub fn then(&self, child: &Pose) -> Pose {
        Pose {
            rot: self.rot * child.rot,
            trans: self.rot * child.trans + self.trans,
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

    /// Motion in B coordinates → A coordinates.
    #[inline]
    pub fn motion_to_parent(&self, m: &Motion) -> Motion {
        let ang = self.rot * m.ang;
        Motion {
            ang,
            lin: self.rot * m.lin + self.trans.cross(ang),
        }
    }

    /// Motion in A coordinates → B coordinates.
    #[inline]
    pub fn motion_from_parent(&self, m: &Motion) -> Motion {
        let rt = self.rot.transpose();
        Motion {
            ang: rt * m.ang,
            lin: rt * (m.lin - self.trans.cross(m.ang)),
        }
    }

    /// Force in B coordinates → A coordinates.
    #[inline]
    pub fn force_to_parent(&self, f: &Force) -> Force {
        let lin = self.rot * f.lin;
        Force {
            ang: self.rot * f.ang + self.trans.cross(lin),
            lin,
        }
    }

    /// Force in A coordinates → B coordinates.
    #[inline]
    pub fn force_from_parent(&self, f: &Force) -> Force {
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
    pub fn inertia_to_parent(&self, i: &ArticulatedInertia) -> ArticulatedInertia {
        let r = self.rot;
        let rt = r.transpose();
        let a = r * i.ang * rt;
        let b = r * i.cross * rt;
        let c = r * i.lin * rt;
        let t = self.trans;
        let e = skew_mul(t, &c);
        let f = mul_skew(&(b + e * 0.5), t);
        ArticulatedInertia {
            ang: a - f - f.transpose(),
            cross: b + e,
            lin: c,
        }
    }
}

/// `[v]× m`, column by column (`v × m_k`).
#[inline]
fn skew_mul(v: Vec3A, m: &Mat3A) -> Mat3A {
    Mat3A::from_cols(v.cross(m.x_axis), v.cross(m.y_axis), v.cross(m.z_axis))
}

/// `m [v]×`: column `k` is `m` times column `k` of `[v]×`.
#[inline]
fn mul_skew(m: &Mat3A, v: Vec3A) -> Mat3A {
    Mat3A::from_cols(
        m.y_axis * v.z - m.z_axis * v.y,
        m.z_axis * v.x - m.x_axis * v.z,
        m.x_axis * v.y - m.y_axis * v.x,
    )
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
pub struct ArticulatedInertia {
    /// Rotational block (kg·m²), symmetric.
    pub ang: Mat3A,
    /// Coupling block (kg·m).
    pub cross: Mat3A,
    /// Translational block (kg), symmetric.
    pub lin: Mat3A,
}

impl Default for ArticulatedInertia {
    #[inline]
    fn default() -> Self {
        Self::ZERO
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

    /// `I · m`.
    #[inline]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force {
            ang: self.ang * m.ang + self.cross * m.lin,
            lin: self.cross.transpose() * m.ang + self.lin * m.lin,
        }
    }

    /// `self − u uᵀ / d` for a force-like column `u` (ABA's projection).
    #[inline]
    pub fn sub_outer(&self, u: &Force, d: f32) -> Self {
        let inv = 1.0 / d;
        ArticulatedInertia {
            ang: self.ang - outer(u.ang, u.ang * inv),
            cross: self.cross - outer(u.ang, u.lin * inv),
            lin: self.lin - outer(u.lin, u.lin * inv),
        }
    }

    /// The full 6×6 matrix, rows and columns ordered `[ang, lin]`.
    #[inline]
    pub fn to_mat6(&self) -> [[f32; 6]; 6] {
        let mut m = [[0.0; 6]; 6];
        for r in 0..3 {
            for c in 0..3 {
                m[r][c] = self.ang.col(c)[r];
                m[r][c + 3] = self.cross.col(c)[r];
                m[r + 3][c] = self.cross.col(r)[c];
                m[r + 3][c + 3] = self.lin.col(c)[r];
            }
        }
        m
    }
}

impl std::ops::Add for ArticulatedInertia {
    type Output = ArticulatedInertia;
    #[inline]
    fn add(self, o: Self) -> Self {
        ArticulatedInertia {
            ang: self.ang + o.ang,
            cross: self.cross + o.cross,
            lin: self.lin + o.lin,
        }
    }
}

impl std::ops::AddAssign for ArticulatedInertia {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

/// Outer product `a bᵀ`.
#[inline]
pub fn outer(a: Vec3A, b: Vec3A) -> Mat3A {
    Mat3A::from_cols(a * b.x, a * b.y, a * b.z)
}

/// Cholesky factor of a symmetric positive-definite 6×6 matrix, for solving
/// `I a = f` with the base's articulated inertia.
#[derive(Clone, Copy, Debug, Default)]
pub struct Cholesky6 {
    /// `L` below the diagonal, `1 / L_jj` on it (solves multiply).
    l: [[f32; 6]; 6],
}

impl Cholesky6 {
    /// Factor `m = L Lᵀ`; `None` when `m` is not positive definite.
    #[inline]
    pub fn factor(m: &[[f32; 6]; 6]) -> Option<Self> {
        let mut l = [[0.0f32; 6]; 6];
        for j in 0..6 {
            let mut d = m[j][j];
            for k in 0..j {
                d -= l[j][k] * l[j][k];
            }
            if !(d > 0.0) {
                return None;
            }
            let inv = 1.0 / d.sqrt();
            l[j][j] = inv;
            for i in j + 1..6 {
                let mut s = m[i][j];
                for k in 0..j {
                    s -= l[i][k] * l[j][k];
                }
                l[i][j] = s * inv;
            }
        }
        Some(Self { l })
    }

    /// Solve `m x = b`.
    #[inline]
    pub fn solve(&self, b: [f32; 6]) -> [f32; 6] {
        let l = &self.l;
        let mut y = [0.0f32; 6];
        for i in 0..6 {
            let mut s = b[i];
            for k in 0..i {
                s -= l[i][k] * y[k];
            }
            y[i] = s * l[i][i];
        }
        let mut x = [0.0f32; 6];
        for i in (0..6).rev() {
            let mut s = y[i];
            for k in i + 1..6 {
                s -= l[k][i] * x[k];
            }
            x[i] = s * l[i][i];
        }
        x
    }

    /// Solve `I a = f` for a spatial force, returning a motion.
    #[inline]
    pub fn solve_force(&self, f: &Force) -> Motion {
        let x = self.solve(f.to_array());
        Motion {
            ang: Vec3A::new(x[0], x[1], x[2]),
            lin: Vec3A::new(x[3], x[4], x[5]),
        }
    }
}

#[cfg(test)]
#[path = "spatial_tests.rs"]
mod tests;
