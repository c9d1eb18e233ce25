//! The physics state as `[num_envs, k]` Burn tensors for the task layer,
//! from the field-major state tensor both steppers share
//! (`[state_width, num_envs]`, [`crate::gpu::layout`]), plus the frame
//! conversions observations and rewards need: rotating by the inverse base
//! orientation, projected gravity and yaw.

use burn::tensor::Tensor;

use crate::gpu::GpuLayout;

/// Per-env state, each `[num_envs, k]`; velocities in the base frame.
#[derive(Clone, Debug)]
pub struct StateView {
    /// Base position, world (m), `[N, 3]`.
    pub base_pos: Tensor<2>,
    /// Base orientation quaternion `x, y, z, w`, world from base, `[N, 4]`.
    pub base_quat: Tensor<2>,
    /// Base angular velocity, base frame (rad/s), `[N, 3]`.
    pub base_ang_vel: Tensor<2>,
    /// Velocity of the base origin, base frame (m/s), `[N, 3]`.
    pub base_lin_vel: Tensor<2>,
    /// Joint angles (rad), `[N, nj]`.
    pub joint_pos: Tensor<2>,
    /// Joint rates (rad/s), `[N, nj]`.
    pub joint_vel: Tensor<2>,
}

impl StateView {
    /// Slice the field-major `state` (`[state_width, N]`) into `[N, k]` views.
    pub fn new(state: &Tensor<2>, layout: &GpuLayout) -> Self {
        let nj = layout.nj as usize;
        let rows = |from: usize, len: usize| state.clone().narrow(0, from, len).transpose();
        let off = |name: &str| {
            layout
                .state_offsets()
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, o)| *o as usize)
                .expect("known field")
        };
        Self {
            base_pos: rows(off("S_POS"), 3),
            base_quat: rows(off("S_QUAT"), 4),
            base_ang_vel: rows(off("S_ANG"), 3),
            base_lin_vel: rows(off("S_LIN"), 3),
            joint_pos: rows(off("S_Q"), nj),
            joint_vel: rows(off("S_QD"), nj),
        }
    }

    /// Gravity's direction in the base frame, `[N, 3]` (legged_gym's
    /// `projected_gravity`: `(0, 0, −1)` when level).
    pub fn projected_gravity(&self) -> Tensor<2> {
        let n = self.base_quat.dims()[0];
        let down =
            Tensor::<2>::zeros([n, 3], &self.base_quat.device()).slice_fill([0..n, 2..3], -1.0);
        quat_rotate_inverse(self.base_quat.clone(), down)
    }

    /// Heading (yaw about world z) of each base (rad), `[N]`.
    pub fn yaw(&self) -> Tensor<1> {
        let [x, y, z, w] = quat_parts(self.base_quat.clone());
        let num = (w * z.clone() + x * y.clone()).mul_scalar(2.0);
        let den = (y.clone() * y + z.clone() * z)
            .mul_scalar(-2.0)
            .add_scalar(1.0);
        num.atan2(den).squeeze_dim::<1>(1)
    }

    /// Roll, pitch and yaw (rad, intrinsic z-y-x), `[N, 3]`.
    pub fn euler(&self) -> Tensor<2> {
        let [x, y, z, w] = quat_parts(self.base_quat.clone());
        let sq = |t: &Tensor<2>| t.clone() * t.clone();
        let roll = (w.clone() * x.clone() + y.clone() * z.clone())
            .mul_scalar(2.0)
            .atan2((sq(&x) + sq(&y)).mul_scalar(-2.0).add_scalar(1.0));
        let pitch = (w.clone() * y.clone() - z.clone() * x.clone())
            .mul_scalar(2.0)
            .clamp(-1.0, 1.0)
            .asin();
        let yaw = (w * z.clone() + x * y.clone())
            .mul_scalar(2.0)
            .atan2((sq(&y) + sq(&z)).mul_scalar(-2.0).add_scalar(1.0));
        Tensor::cat(vec![roll, pitch, yaw], 1)
    }

    /// Rates of [`Self::euler`] from the base-frame angular velocity,
    /// `[N, 3]`: `ṙ = ω_x + (sin r ω_y + cos r ω_z) tan p`, `ṗ = cos r ω_y −
    /// sin r ω_z`, `ẏ = (sin r ω_y + cos r ω_z) / cos p`.
    pub fn euler_rates(&self) -> Tensor<2> {
        let e = self.euler();
        let (r, p) = (e.clone().narrow(1, 0, 1), e.narrow(1, 1, 1));
        let w = |k: usize| self.base_ang_vel.clone().narrow(1, k, 1);
        let (sr, cr) = (r.clone().sin(), r.cos());
        let turn = sr.clone() * w(1) + cr.clone() * w(2);
        let cp = p.clone().cos();
        Tensor::cat(
            vec![
                w(0) + turn.clone() * p.sin() / cp.clone(),
                cr * w(1) - sr * w(2),
                turn / cp,
            ],
            1,
        )
    }
}

/// The four `[N, 1]` columns of a `[N, 4]` quaternion tensor.
fn quat_parts(q: Tensor<2>) -> [Tensor<2>; 4] {
    [0, 1, 2, 3].map(|k| q.clone().narrow(1, k, 1))
}

/// Row-wise cross product of `[N, 3]` tensors.
pub fn cross(a: Tensor<2>, b: Tensor<2>) -> Tensor<2> {
    let c = |t: &Tensor<2>, k| t.clone().narrow(1, k, 1);
    let (ax, ay, az) = (c(&a, 0), c(&a, 1), c(&a, 2));
    let (bx, by, bz) = (c(&b, 0), c(&b, 1), c(&b, 2));
    Tensor::cat(
        vec![
            ay.clone() * bz.clone() - az.clone() * by.clone(),
            az * bx.clone() - ax.clone() * bz,
            ax * by - ay * bx,
        ],
        1,
    )
}

/// Rotate `v` (`[N, 3]`) by the inverse of the unit quaternions `q`
/// (`[N, 4]`, `x, y, z, w`): world → base for base orientations.
pub fn quat_rotate_inverse(q: Tensor<2>, v: Tensor<2>) -> Tensor<2> {
    let u = q.clone().narrow(1, 0, 3);
    let w = q.narrow(1, 3, 1);
    let a = v.clone() * (w.clone() * w.clone()).mul_scalar(2.0).sub_scalar(1.0);
    let b = cross(u.clone(), v.clone()) * w.mul_scalar(2.0);
    let c = u.clone() * (u * v).sum_dim(1).mul_scalar(2.0);
    a - b + c
}

/// Rotate `v` (`[N, 3]`) by the unit quaternions `q` (`[N, 4]`, `x, y, z,
/// w`): base → world for base orientations.
pub fn quat_rotate(q: Tensor<2>, v: Tensor<2>) -> Tensor<2> {
    let conj = q.clone().narrow(1, 0, 3).neg();
    quat_rotate_inverse(Tensor::cat(vec![conj, q.narrow(1, 3, 1)], 1), v)
}
