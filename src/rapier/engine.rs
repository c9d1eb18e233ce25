//! A batch of envs stepped in rapier3d instead of pronk's steppers, behind
//! the task layer's simulator (`sim.engine = "rapier"`): one multibody per
//! env in one world on the run's terrain, each with its env's draw of
//! masses, payload, friction and restitution. Each physics step computes
//! every robot's torques with pronk's own actuator model (joint PD or
//! Cartesian PD, effort and torque–speed limits, motor strength) from
//! rapier's joint state, applies them explicitly (rapier has no implicit PD
//! term), adds the env's gravity offset as a force, and steps the world.
//! After a policy step each robot's state is read back in pronk's
//! coordinates, so observations, rewards and terminations are pronk's code
//! on rapier's physics.

use glam::Vec3;

use super::world::{RapierWorld, RobotParams};
use crate::model::RobotModel;
use crate::physics::{Actuators, BatchState, EnvParams, SimParams};
use crate::terrain::Heightfield;

/// Every env of a batch as a rapier multibody.
pub struct RapierEngine {
    world: RapierWorld,
    model: RobotModel,
    acts: Actuators,
    dt: f32,
    decimation: usize,
}

/// Env `e`'s draw of `params` as rapier parameters.
fn robot_params(model: &RobotModel, params: &EnvParams, e: usize) -> RobotParams {
    let nb = model.num_bodies();
    let s = params.mass_scale[e];
    let links = params.link_mass_scale.get(e * nb..(e + 1) * nb);
    RobotParams {
        friction: params.friction[e],
        restitution: params.restitution[e],
        mass_scale: (0..nb).map(|i| s * links.map_or(1.0, |l| l[i])).collect(),
        com_offset: Vec3::from_slice(&params.com_offset[e * 3..e * 3 + 3]),
        payload: params.payload[e * 4..e * 4 + 4]
            .try_into()
            .expect("4 values"),
    }
}

impl RapierEngine {
    /// One robot per env of `batch` on `terrain`, driven by `acts`.
    pub fn new(
        model: &RobotModel,
        acts: Actuators,
        terrain: &Heightfield,
        sim: &SimParams,
        batch: &BatchState,
        params: &EnvParams,
    ) -> Self {
        let mut world = RapierWorld::on_terrain(sim.dt, Vec3::from_array(sim.gravity), terrain);
        for e in 0..batch.num_envs {
            world.add_with(model, &batch.env(e), true, &robot_params(model, params, e));
        }
        Self {
            world,
            model: model.clone(),
            acts,
            dt: sim.dt,
            decimation: sim.decimation,
        }
    }

    /// Rebuild the robots of `envs` from their state in `batch` and their
    /// parameters (an env's reset).
    pub fn set_envs(&mut self, envs: &[usize], batch: &BatchState, params: &EnvParams) {
        for &e in envs {
            let p = robot_params(&self.model, params, e);
            self.world.replace(e, &self.model, &batch.env(e), &p);
        }
    }

    /// One policy step of every env towards `targets` (`[N, nj]`): the
    /// state, last torques and contact forces written into `batch`. An env
    /// whose state turns non-finite is held at its last state and flagged.
    pub fn step(&mut self, batch: &mut BatchState, params: &EnvParams, targets: &[f32]) {
        let (n, nj, nc) = (batch.num_envs, batch.num_joints, batch.num_contacts);
        let (mut tau, mut implicit) = (vec![0.0; nj], vec![0.0; nj]);
        for _ in 0..self.decimation {
            for e in 0..n {
                let (q, qd) = self.world.joints(e);
                self.acts.torques(
                    &self.model,
                    &q,
                    &qd,
                    &targets[e * nj..(e + 1) * nj],
                    params.motor_strength[e],
                    self.dt,
                    &mut tau,
                    &mut implicit,
                );
                self.world.set_torques(e, &self.model, &tau);
                let g = Vec3::from_slice(&params.gravity_offset[e * 3..e * 3 + 3]);
                if g != Vec3::ZERO {
                    self.world.set_gravity_offset(e, g);
                }
                batch.joint_torque[e * nj..(e + 1) * nj].copy_from_slice(&tau);
            }
            self.world.step();
        }
        for e in 0..n {
            let s = self.world.state(e);
            if batch.faulted[e] != 0 || !s.is_finite() {
                batch.faulted[e] = 1;
                continue;
            }
            let f = self.world.contact_forces(e);
            batch.contact_force[e * nc * 3..(e + 1) * nc * 3].copy_from_slice(&f);
            batch.set_env(e, &s);
        }
    }
}
