//! Struct-of-arrays state of many envs of one robot.

use glam::{Quat, Vec3};

use super::robot_state::RobotState;
use crate::model::RobotModel;

/// State of `num_envs` robots, one flat array per field, env-major
/// (`field[env * width + k]`).
#[derive(Clone, Debug, PartialEq)]
pub struct BatchState {
    /// Number of envs.
    pub num_envs: usize,
    /// Joints per robot.
    pub num_joints: usize,
    /// Contact spheres per robot.
    pub num_contacts: usize,
    /// Base position, world (m), `[num_envs, 3]`.
    pub base_pos: Vec<f32>,
    /// Base orientation, world from body, `[num_envs, 4]` as `x, y, z, w`.
    pub base_quat: Vec<f32>,
    /// Base angular velocity, base frame (rad/s), `[num_envs, 3]`.
    pub base_ang_vel: Vec<f32>,
    /// Velocity of the base origin, base frame (m/s), `[num_envs, 3]`.
    pub base_lin_vel: Vec<f32>,
    /// Joint angles (rad), `[num_envs, num_joints]`.
    pub joint_pos: Vec<f32>,
    /// Joint rates (rad/s), `[num_envs, num_joints]`.
    pub joint_vel: Vec<f32>,
    /// Torque applied in the last substep (N·m), `[num_envs, num_joints]`.
    pub joint_torque: Vec<f32>,
    /// World contact force on each sphere in the last substep (N),
    /// `[num_envs, num_contacts, 3]`.
    pub contact_force: Vec<f32>,
    /// World position of each contact sphere's centre after the last step
    /// (m), `[num_envs, num_contacts, 3]`; zero until an env's first step.
    pub sphere_pos: Vec<f32>,
    /// World velocity of each contact sphere's centre after the last step
    /// (m/s), `[num_envs, num_contacts, 3]`; zero until an env's first step.
    pub sphere_vel: Vec<f32>,
    /// 1 where the env produced a non-finite or absurd state and was held at
    /// its last good state; cleared by [`Self::set_env`]. `[num_envs]`.
    pub faulted: Vec<u8>,
}

impl BatchState {
    /// `num_envs` copies of `init`.
    pub fn new(model: &RobotModel, num_envs: usize, init: &RobotState) -> Self {
        let nj = model.num_joints();
        let nc = model.contacts.len();
        let mut s = Self {
            num_envs,
            num_joints: nj,
            num_contacts: nc,
            base_pos: vec![0.0; num_envs * 3],
            base_quat: vec![0.0; num_envs * 4],
            base_ang_vel: vec![0.0; num_envs * 3],
            base_lin_vel: vec![0.0; num_envs * 3],
            joint_pos: vec![0.0; num_envs * nj],
            joint_vel: vec![0.0; num_envs * nj],
            joint_torque: vec![0.0; num_envs * nj],
            contact_force: vec![0.0; num_envs * nc * 3],
            sphere_pos: vec![0.0; num_envs * nc * 3],
            sphere_vel: vec![0.0; num_envs * nc * 3],
            faulted: vec![0; num_envs],
        };
        for e in 0..num_envs {
            s.set_env(e, init);
        }
        s
    }

    /// Overwrite env `e` with `st` and clear its fault flag.
    pub fn set_env(&mut self, e: usize, st: &RobotState) {
        let nj = self.num_joints;
        self.base_pos[e * 3..e * 3 + 3].copy_from_slice(&st.base_pos.to_array());
        self.base_quat[e * 4..e * 4 + 4].copy_from_slice(&st.base_quat.to_array());
        self.base_ang_vel[e * 3..e * 3 + 3].copy_from_slice(&st.base_vel.ang.to_array());
        self.base_lin_vel[e * 3..e * 3 + 3].copy_from_slice(&st.base_vel.lin.to_array());
        self.joint_pos[e * nj..(e + 1) * nj].copy_from_slice(&st.q);
        self.joint_vel[e * nj..(e + 1) * nj].copy_from_slice(&st.qd);
        self.faulted[e] = 0;
    }

    /// Env `e` as a [`RobotState`].
    pub fn env(&self, e: usize) -> RobotState {
        let nj = self.num_joints;
        let v3 = |a: &[f32]| Vec3::from_slice(&a[e * 3..e * 3 + 3]);
        RobotState {
            base_pos: v3(&self.base_pos),
            base_quat: Quat::from_slice(&self.base_quat[e * 4..e * 4 + 4]),
            base_vel: crate::spatial::Motion::new(v3(&self.base_ang_vel), v3(&self.base_lin_vel)),
            q: self.joint_pos[e * nj..(e + 1) * nj].to_vec(),
            qd: self.joint_vel[e * nj..(e + 1) * nj].to_vec(),
        }
    }

    /// Number of envs currently flagged as faulted.
    pub fn num_faulted(&self) -> usize {
        self.faulted.iter().filter(|&&f| f != 0).count()
    }
}
