//! Initial states for reset envs (legged_gym's `reset_root_states` and
//! `reset_dofs`): the base at the env's origin plus the standing height,
//! upright, with small random velocities; joints at the standing pose
//! scaled by a random factor, at rest.

use std::collections::BTreeMap;

use burn::tensor::{Distribution, Tensor};
use serde::{Deserialize, Serialize};

use crate::gpu::GpuLayout;

/// Randomness of the initial state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitNoise {
    /// Range of the factor on the standing joint angles (legged_gym: 0.5–1.5).
    pub joint_pos_scale: [f32; 2],
    /// Half-width of the uniform base linear and angular velocity (m/s, rad/s).
    pub base_vel: f32,
    /// Half-width of the uniform horizontal offset from the env's origin (m).
    pub base_xy: f32,
    /// Standing joint angles (rad) by joint-name fragment, as legged_gym's
    /// `init_state.default_joint_angles`, over the robot's: the pose the
    /// envs start in and the joint actions are offsets from.
    pub joint_angles: BTreeMap<String, f32>,
    /// Standing base height above the terrain (m) in place of the robot's;
    /// 0 keeps the robot's.
    pub base_height: f32,
}

impl Default for InitNoise {
    fn default() -> Self {
        Self {
            joint_pos_scale: [0.5, 1.5],
            base_vel: 0.5,
            base_xy: 0.0,
            joint_angles: BTreeMap::new(),
            base_height: 0.0,
        }
    }
}

impl InitNoise {
    /// Reject inverted or negative ranges, naming the key.
    pub fn validate(&self) -> Result<(), String> {
        let [lo, hi] = self.joint_pos_scale;
        if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi) {
            return Err(format!(
                "key `init.joint_pos_scale` must be [low, high] with 0 <= low <= high, got [{lo}, {hi}]"
            ));
        }
        let h = [
            ("base_vel", self.base_vel),
            ("base_xy", self.base_xy),
            ("base_height", self.base_height),
        ];
        for (key, v) in h {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("key `init.{key}` must be finite and >= 0, got {v}"));
            }
        }
        Ok(())
    }

    /// Fresh states for every env, field-major `[state_width, N]`:
    /// `origins` `[N, 3]` is the ground point under each env's start,
    /// `base_height` the standing height above it, `stand` `[1, nj]` the
    /// standing joint angles.
    pub fn sample(
        &self,
        layout: &GpuLayout,
        origins: Tensor<2>,
        base_height: f32,
        stand: Tensor<2>,
    ) -> Tensor<2> {
        let [n, _] = origins.dims();
        let nj = layout.nj as usize;
        let device = origins.device();
        let sym = |h: f32, cols: usize| {
            if h == 0.0 {
                Tensor::<2>::zeros([n, cols], &device)
            } else {
                Tensor::<2>::random(
                    [n, cols],
                    Distribution::Uniform(-h as f64, h as f64),
                    &device,
                )
            }
        };
        let xy = sym(self.base_xy, 2);
        let pos = origins + Tensor::cat(vec![xy, Tensor::zeros([n, 1], &device)], 1);
        let pos = pos.add(Tensor::<2>::from_floats([[0.0, 0.0, base_height]], &device));
        let quat = Tensor::<2>::from_floats([[0.0, 0.0, 0.0, 1.0]], &device).expand([n, 4]);
        let [lo, hi] = self.joint_pos_scale;
        let factor = if lo == hi {
            Tensor::<2>::ones([n, nj], &device).mul_scalar(lo)
        } else {
            Tensor::<2>::random(
                [n, nj],
                Distribution::Uniform(lo as f64, hi as f64),
                &device,
            )
        };
        let fields = [
            ("S_POS", pos),
            ("S_QUAT", quat),
            ("S_ANG", sym(self.base_vel, 3)),
            ("S_LIN", sym(self.base_vel, 3)),
            ("S_Q", stand.expand([n, nj]) * factor),
            ("S_QD", Tensor::zeros([n, nj], &device)),
        ];
        for ((name, at), (want, _)) in layout.state_offsets().iter().zip(&fields) {
            debug_assert_eq!(name, want, "state field order at offset {at}");
        }
        Tensor::cat(fields.map(|(_, t)| t).to_vec(), 1).transpose()
    }
}
