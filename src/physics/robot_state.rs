//! The generalized coordinates and velocities of one robot.

use glam::{Quat, Vec3};

use crate::model::{Robot, RobotModel};
use crate::spatial::{Motion, Pose};

/// Position and velocity of one robot.
///
/// The generalized velocity is ordered `[ω_body (3), v_body (3), q̇ (n)]`:
/// the base twist in base-frame coordinates (angular velocity, velocity of the
/// base origin), then the joint rates. Its time derivative is the base's
/// spatial acceleration in base coordinates and `q̈`.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotState {
    /// Base origin in the world (m).
    pub base_pos: Vec3,
    /// Base orientation, world from body (unit quaternion).
    pub base_quat: Quat,
    /// Base twist in base coordinates.
    pub base_vel: Motion,
    /// Joint angles (rad), `[num_joints]`.
    pub q: Vec<f32>,
    /// Joint rates (rad/s), `[num_joints]`.
    pub qd: Vec<f32>,
}

impl RobotState {
    /// At rest at the origin with all joints at zero.
    pub fn zeros(model: &RobotModel) -> Self {
        let n = model.num_joints();
        Self {
            base_pos: Vec3::ZERO,
            base_quat: Quat::IDENTITY,
            base_vel: Motion::ZERO,
            q: vec![0.0; n],
            qd: vec![0.0; n],
        }
    }

    /// Base pose in the world.
    pub fn base_pose(&self) -> Pose {
        Pose::from_quat(self.base_quat, self.base_pos)
    }

    /// The generalized velocity `[ω_body, v_body, q̇]` (`[6 + n]`; `[n]` for a
    /// fixed base).
    pub fn velocity_vector(&self, fixed_base: bool) -> Vec<f32> {
        let mut v = Vec::with_capacity(6 + self.qd.len());
        if !fixed_base {
            v.extend_from_slice(&self.base_vel.ang.to_array());
            v.extend_from_slice(&self.base_vel.lin.to_array());
        }
        v.extend_from_slice(&self.qd);
        v
    }

    /// Base linear velocity of the base origin in the world frame (m/s).
    pub fn base_lin_vel_world(&self) -> Vec3 {
        (self.base_quat * self.base_vel.lin).into()
    }

    /// Base angular velocity in the world frame (rad/s).
    pub fn base_ang_vel_world(&self) -> Vec3 {
        (self.base_quat * self.base_vel.ang).into()
    }

    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.base_pos.is_finite()
            && self.base_quat.is_finite()
            && self.base_vel.is_finite()
            && self.q.iter().chain(&self.qd).all(|x| x.is_finite())
    }
}

/// The robot's standing state, here rather than in `model` so that the
/// model layer does not depend on the physics.
impl Robot {
    /// At rest in the standing pose with the base `height` m above the origin.
    pub fn standing_state(&self, height: f32) -> RobotState {
        RobotState {
            base_pos: Vec3::new(0.0, 0.0, height),
            base_quat: Quat::IDENTITY,
            q: self.standing_joint_angles(),
            ..RobotState::zeros(&self.model)
        }
    }
}
